# Dynamixel servomotors (ROBOTIS), figures from the manufacturer's datasheets (e-manual pages in
# `url`). Units: N m, A, V, rpm, kg, mm. Stall torque and stall current are quoted at
# `stall_voltage`, the no-load speed at `no_load_voltage`. Dimensions are width x height x depth.
# Derived model values (resistance, motor constants, usable limits, friction, inertia) are computed
# in morphdrone.design.catalogs, never stored here.
servomotors:
  - name: XL330-M077-T
    stall_torque: 0.215
    stall_current: 1.47
    stall_voltage: 5.0
    no_load_speed_rpm: 383
    no_load_voltage: 5.0
    mass: 0.018
    dimensions_mm: [20.0, 34.0, 26.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xl330-m077/
  - name: XL330-M288-T
    stall_torque: 0.52
    stall_current: 1.47
    stall_voltage: 5.0
    no_load_speed_rpm: 103
    no_load_voltage: 5.0
    mass: 0.018
    dimensions_mm: [20.0, 34.0, 26.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xl330-m288/
  - name: XC330-M181-T
    stall_torque: 0.6
    stall_current: 1.8
    stall_voltage: 5.0
    no_load_speed_rpm: 129
    no_load_voltage: 5.0
    mass: 0.023
    dimensions_mm: [20.0, 34.0, 26.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xc330-m181/
  - name: XC330-T288-T
    stall_torque: 0.92
    stall_current: 0.8
    stall_voltage: 11.1
    no_load_speed_rpm: 65
    no_load_voltage: 11.1
    mass: 0.023
    dimensions_mm: [20.0, 34.0, 26.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xc330-t288/
  - name: XC330-M288-T
    stall_torque: 0.93
    stall_current: 1.8
    stall_voltage: 5.0
    no_load_speed_rpm: 81
    no_load_voltage: 5.0
    mass: 0.023
    dimensions_mm: [20.0, 34.0, 26.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xc330-m288/
  - name: XL430-W250
    stall_torque: 1.4
    stall_current: 1.4
    stall_voltage: 11.1
    no_load_speed_rpm: 57
    no_load_voltage: 11.1
    mass: 0.0572
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xl430-w250/
  - name: XC430-W240
    stall_torque: 1.9
    stall_current: 1.4
    stall_voltage: 12.0
    no_load_speed_rpm: 70
    no_load_voltage: 12.0
    mass: 0.065
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xc430-w240/
  - name: XW430-T200-R
    stall_torque: 2.3
    stall_current: 1.3
    stall_voltage: 12.0
    no_load_speed_rpm: 53
    no_load_voltage: 12.0
    mass: 0.096
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xw430-t200/
  - name: XM430-W210
    stall_torque: 3.0
    stall_current: 2.3
    stall_voltage: 12.0
    no_load_speed_rpm: 77
    no_load_voltage: 12.0
    mass: 0.082
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xm430-w210/
  - name: MX-28R/T
    stall_torque: 2.5
    stall_current: 1.4
    stall_voltage: 12.0
    no_load_speed_rpm: 55
    no_load_voltage: 12.0
    mass: 0.072
    dimensions_mm: [35.6, 50.6, 35.5]
    url: https://emanual.robotis.com/docs/en/dxl/mx/mx-28-2/
  - name: XH430-W350
    stall_torque: 3.4
    stall_current: 1.3
    stall_voltage: 12.0
    no_load_speed_rpm: 30
    no_load_voltage: 12.0
    mass: 0.082
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xh430-w350/
  - name: XD430-T350-R
    stall_torque: 3.4
    stall_current: 1.3
    stall_voltage: 12.0
    no_load_speed_rpm: 30
    no_load_voltage: 12.0
    mass: 0.085
    dimensions_mm: [28.5, 46.5, 34.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xd430-t350/
  - name: XH540-W150-T/R
    stall_torque: 7.1
    stall_current: 4.9
    stall_voltage: 12.0
    no_load_speed_rpm: 70
    no_load_voltage: 12.0
    mass: 0.165
    dimensions_mm: [33.5, 58.5, 44.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xh540-w150/
  - name: XW540-T260-R
    stall_torque: 9.5
    stall_current: 4.9
    stall_voltage: 12.0
    no_load_speed_rpm: 40
    no_load_voltage: 12.0
    mass: 0.185
    dimensions_mm: [33.5, 58.5, 45.9]
    url: https://emanual.robotis.com/docs/en/dxl/x/xw540-t260/
  - name: XD540-T270-R
    stall_torque: 9.9
    stall_current: 4.9
    stall_voltage: 12.0
    no_load_speed_rpm: 39
    no_load_voltage: 12.0
    mass: 0.170
    dimensions_mm: [33.5, 58.5, 44.0]
    url: https://emanual.robotis.com/docs/en/dxl/x/xd540-t270/
