# Worst-case gyro axle coupling (issue 12 item 7; tests/test_ekf_coupling.cc):
# a car wheel (r 0.35 m) at 10 m/s (29 rad/s of spin) on a figure eight of
# 30 m lobes for 2 min, a gyro whose spin-axis column couples the axle rate
# into the other two axes by -0.2 and +0.15 deg, no other sensor error.
# Keys: docs/datasets.md.
name: strong-spin-coupling
seed: 3
imu_rate: 200
substeps: 2
start_time: 0
earth_rotation: true
latitude: 30.5
route:
  type: figure_eight
  radius: 30
  transition: 10
  lead_in: 10
speed:
  type: phases
  phases: [10.0, 120]
  max_accel: 1.0
  static_start: 10
vehicle:
  wheel_side: right
wheel_imu:
  axle_direction: right
  mount_pitch: 1.0
  mount_heading: 0.5
  lever_arm: [-0.01, 0.01, -0.01]
  wheel_radius: 0.35
  sensor: none
  gyro_nonorthogonality: [[0, 0.05, -0.05], [-0.2, 0, 0.05], [0.15, -0.05, 0]]  # deg
