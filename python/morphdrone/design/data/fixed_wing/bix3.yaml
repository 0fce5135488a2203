# H-King Bixler 3 class fixed-wing drone (the paper's baseline "bix3"), from public figures:
# span 1.55 m, 1.012 kg with sensors, aileron, elevator and rudder on servomotors. Every other
# dimension and mass is an estimate for an airframe of this class (docs/fixed_wing.md says which
# and why). Base frame FLU at the nose, x forward: positions aft of the nose are negative.
kind: fixed_wing
name: bix3
airframe:                      # aerodynamic geometry, metres, x measured AFT of the nose here
  span: 1.55
  wing_root_chord: 0.20        # inner panel (up to the aileron)
  wing_aileron_chord: 0.175
  wing_tip_chord: 0.14
  wing_quarter_chord_x: 0.32   # straight quarter-chord line
  wing_z: 0.04                 # shoulder wing, above the fuselage axis
  wing_airfoil: naca2410
  wing_incidence_deg: 2.0
  aileron_span: [0.30, 0.70]   # from / to, one side
  aileron_hinge: 0.75          # x/c: 25 % chord ailerons
  htail_chord: 0.11
  htail_half_span: 0.24
  htail_le_x: 0.77
  htail_z: 0.0
  htail_incidence_deg: -1.0
  elevator_hinge: 0.6          # 40 % chord elevator
  vtail_chord: 0.15
  vtail_height: 0.17
  vtail_le_x: 0.74
  vtail_z: 0.01
  rudder_hinge: 0.55
  tail_airfoil: naca0009
  fuselage_length: 0.45        # the pod's side (nose to behind the wing); the boom is in drag_buildup
  fuselage_height: 0.09
  fuselage_airfoil: naca0018
mass:
  total: 1.012                 # kg, with sensors (public figure)
  cg: [-0.339, 0.0, 0.022]     # static margin 12 %, the published model's (see docs/fixed_wing.md); the battery balances it
  components:                  # name, mass [kg], centre [m] (base frame), box size [m]
    - {name: wing, mass: 0.300, center: [-0.35, 0.0, 0.04], size: [0.18, 1.55, 0.02]}
    - {name: fuselage, mass: 0.220, center: [-0.40, 0.0, 0.0], size: [0.80, 0.07, 0.09]}
    - {name: horizontal_tail, mass: 0.020, center: [-0.80, 0.0, 0.0], size: [0.066, 0.48, 0.005]}
    - {name: vertical_tail, mass: 0.012, center: [-0.79, 0.0, 0.095], size: [0.08, 0.005, 0.17]}
    - {name: esc, mass: 0.035, center: [-0.25, 0.0, 0.0], size: [0.05, 0.025, 0.01]}
    - {name: avionics_and_sensors, mass: 0.100, center: [-0.30, 0.0, 0.02], size: [0.10, 0.05, 0.03]}
  balance: {name: battery, size: [0.105, 0.035, 0.025]}  # takes the remaining mass
control_surfaces:              # mass of the moving part [kg]; hinge line from the airframe
  aileron: {mass: 0.010}       # both ailerons, one linked joint
  elevator: {mass: 0.008}
  rudder: {mass: 0.005}
servomotor: XL330-M288-T       # the same servo on the three joints (catalog name)
deflection_limit_deg: 20       # |delta| for every surface
propulsion_unit: Motor EMAX RS2306 with Turnigy Plush 30 A
thrust_limit: null             # null: the unit's measured maximum (6.142 N); the paper quotes 7 N
propeller_position: [-0.46, 0.0, 0.08]   # pusher on the pod above the wing
thrust_pitch_deg: 0.0          # thrust line along the body x axis; 25 reproduces the published model
controller_weight: 10
drag_buildup:                  # parts outside the VLM + NeuralFoil database: estimates (docs/fixed_wing.md)
  fuselage: {width: 0.07}                      # pod width at the wing
  tail_boom: {length: 0.44, diameter: 0.035}   # from the pod to the tail
  motor_pod: {length: 0.10, diameter: 0.045, interference: 1.3}   # nacelle within a diameter of the fuselage
  pylon: {chord: 0.08, height: 0.04, thickness_ratio: 0.20, interference: 1.2}
  canopy: {frontal_area: 0.0025, drag_coefficient: 0.07}   # faired canopy bump (Hoerner)
  skid: {frontal_area: 0.0002, drag_coefficient: 0.8}      # belly skid
  interference: {wing_fuselage: 1.1, tail: 1.05}           # shoulder wing without fillet; tail junctions
  surface_finish: {roughness: 1.0e-4, laminar_fraction: 0.0, smooth_laminar_fraction: 0.5}  # EPO foam
  excrescences: {leakage_fraction: 0.05}       # linkages, horns, hatch seams: fraction of the parasite total
  control_surface_gaps: true
drag_calibration:              # a measurement of the whole aircraft the drag is calibrated to (null: none)
  zero_lift_drag: 0.0477       # C_D at zero lift
  drag_slope_per_rad: 0.3346   # growth of C_D with alpha (linear fit)
  airspeed: 10.0
  source: wind-tunnel fit of the published bix3 model (the paper's published data)
aero_model: null               # null: the shipped model built from this airframe
