# Native wheelins layout with every section (docs/config.md).
imu:
  path: imu_small.txt
  format: text
  rate: 200
  start_time: 0.0
  end_time: -1
  time_offset: 0.25
  max_gap: 0.2
  increments: false
  non_finite: drop
truth:
  path: truth.txt
odometer:
  path: odo.bin
output:
  dir: ~/wheelins_out
installation:
  axle_axis: "+z"
  axle_direction: left
  mount_pitch: 2.5       # deg
  mount_heading: -4.5    # deg
  lever_arm: [0.01, -0.02, 0.03]
  wheel_radius: 0.29
imu_noise:
  arw: 0.6         # deg/sqrt(h)
  vrw: 3           # m/s/sqrt(h)
  gb_std: 36       # deg/h
  ab_std: 1000     # mGal
  gs_std: 100      # ppm
  as_std: 200      # ppm
  corr_time: 2     # h
initial:
  position: [1, 2, 3]
  position_std: [0.1, 0.2, 0.3]
  velocity_std: [0.01, 0.02, 0.03]
  attitude_std: [1, 2, 3]          # deg
  attitude_rpy: [10, 20, 30]       # deg
  vehicle_heading: 45              # deg
  static_duration: 5
mechanization:
  gravity: 9.8
  earth_rotation: true
  latitude: 30                     # deg
updates:
  wheel_speed_std: [0.05, 0.03, 0.04]
  interval: 0.25
  speed_window: 0.2
  wheel_speed_gyro_compensation: false
ekf:
  anything: 1
