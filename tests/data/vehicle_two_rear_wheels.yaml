# The smoke route (data/smoke) driven by a vehicle with a wheel IMU in each of
# its two rear wheels (tests/test_ekf_vehicle.cc: the stacked EKF against
# the two single-wheel EKFs). From vehicle_four_wheels.yaml without the
# front wheels, the body IMU, the odometer and GNSS.
# Keys: docs/datasets.md ("Several wheel IMUs").
name: vehicle-smoke-rear
seed: 7
imu_rate: 200
substeps: 2
start_time: 1000
earth_rotation: true
latitude: 30.53
route:
  type: figure_eight
  radius: 8              # m
  transition: 4          # m (clothoid between the lobes)
  lead_in: 5             # m
  initial_heading: 30    # deg
  hills: [10, 20, 8]     # start [m], length [m], peak pitch [deg]
  nhc:
    lateral: 0.002
    vertical: 0.001
    wavelengths: [3.1, 7.7]
speed:
  type: phases
  phases: [1.5, 15,      # speed [m/s], hold [s]
           0.0, 4,
           2.0, 15,
           0.0, 4]
  max_accel: 0.6         # m/s^2
  static_start: 10       # s
  static_end: 0
vehicle:                 # v origin at the rear axle centre
  track_width: 0.5       # m
  wheelbase: 0.8         # m
  slip_gain: 0.01        # every wheel's default
wheel_imus:
  rear_left:
    axle_direction: left
    mount_pitch: 1.5
    mount_heading: -2.0
    lever_arm: [-0.01, 0.008, 0.004]
    wheel_radius: 0.1
    sensor: mems
  rear_right:
    axle_direction: right
    mount_pitch: 1.5
    mount_heading: -2.0
    lever_arm: [-0.01, 0.008, 0.004]
    wheel_radius: 0.1
    sensor: mems
