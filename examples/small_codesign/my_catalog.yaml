# A user catalog (layout: docs/design.md, "Catalogs"). Its entries extend the shipped ones; a name
# that is already shipped is refused. The figures below are ILLUSTRATIVE, not those of a product:
# replace them with your component's datasheet (servomotor) or thrust-stand test (propulsion).
servomotors:
  - name: my-servo-light
    stall_torque: 0.45          # N m, at stall_voltage
    stall_current: 1.2          # A, at stall_voltage
    stall_voltage: 5.0          # V
    no_load_speed_rpm: 150      # at no_load_voltage
    no_load_voltage: 5.0        # V
    mass: 0.015                 # kg
    dimensions_mm: [18.0, 30.0, 24.0]
propulsion_units:
  - name: my-propulsion-4N
    mass: 0.035                 # kg
    voltage: 11.1               # V, of the test
    max_thrust: 4.0             # N, u_max
    max_power: 114.4            # W, at max_thrust (c0 + c1 u_max + c2 u_max^2)
    power_coefficients: [0.0, 21.0, 1.9]   # W_p = c0 + c1 u + c2 u^2 [W], u in N
    torque_thrust_ratio: 0.011  # m: reaction torque = k_u u about the thrust axis
