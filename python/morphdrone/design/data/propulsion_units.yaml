# Propulsion units (motor + propeller + ESC), measured figures from the public Tyto Robotics /
# RCbenchmark test databases (test pages in `url`). Units: kg, V, N, W.
# `power_coefficients` [c0, c1, c2]: electrical power W_p = c0 + c1 u + c2 u^2 [W] for thrust u [N],
# fitted to the test; `torque_thrust_ratio` k_u [m]: reaction torque = k_u u about the thrust axis.
propulsion_units:
  - name: EMAX Emax 1104 5250KV Babyhawk
    mass: 0.0068
    voltage: 7.65
    max_thrust: 0.682
    max_power: 22.761
    power_coefficients: [0.0, 22.223, 16.192]
    torque_thrust_ratio: 0.0142
    url: https://database.tytorobotics.com/tests/j3qz/emax-emax-1104-5250kv-babyhawk
  - name: T-motor LF40 2305 T-5143 prop
    mass: 0.0297
    voltage: 11.88
    max_thrust: 2.397
    max_power: 89.892
    power_coefficients: [0.0, 24.297, 5.519]
    torque_thrust_ratio: 0.014
    url: https://database.rcbenchmark.com/tests/mny/t-motor-lf40-2305-t-5143-prop
  - name: T-motor LF40 5150 prop
    mass: 0.0312
    voltage: 11.86
    max_thrust: 2.762
    max_power: 103.015
    power_coefficients: [0.0, 21.877, 5.663]
    torque_thrust_ratio: 0.0138
    url: https://database.rcbenchmark.com/tests/eqn/t-motor-lf40-5150-prop
  - name: T-LF40 2450kv T-5150R propeller
    mass: 0.031
    voltage: 11.96
    max_thrust: 4.067
    max_power: 101.614
    power_coefficients: [0.0, 15.053, 2.431]
    torque_thrust_ratio: 0.0092
    url: https://database.rcbenchmark.com/tests/w4x/t-lf40-2450kv-t-5150r-propeller
  - name: Hypetrain Blaster 2207 2450Kv Gemfan 5040
    mass: 0.03996
    voltage: 11.19
    max_thrust: 4.722
    max_power: 129.786
    power_coefficients: [0.0, 20.092, 1.632]
    torque_thrust_ratio: 0.0101
    url: https://database.rcbenchmark.com/tests/9nr/hypetrain-blaster-2207-2450kv-gemfan-5040
  - name: Motor EMAX RS2306 with Turnigy Plush 30 A
    mass: 0.03884
    voltage: 11.69
    max_thrust: 6.142
    max_power: 224.308
    power_coefficients: [0.0, 22.36, 2.367]
    torque_thrust_ratio: 0.0127
    url: https://database.rcbenchmark.com/tests/pdg/test-for-motor-emax-rs2306-with-turnigy-plush-30-a
  - name: DYS Samguk Shu Gemfan 5055 Hulkie
    mass: 0.03859
    voltage: 14.91
    max_thrust: 10.744
    max_power: 464.549
    power_coefficients: [0.0, 16.998, 2.497]
    torque_thrust_ratio: 0.0123
    url: https://database.rcbenchmark.com/tests/gez/dys-samguk-shu-gemfan-5055-hulkie
