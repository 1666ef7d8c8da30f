# smoke: a short (~60 s) procedural dataset for tests: figure-eight with a
# hill, stop-and-go speed, MEMS errors. Keys: docs/datasets.md.
name: smoke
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
vehicle:
  wheel_side: right
  slip_gain: 0.01
  odometer_point: [0, -0.25, 0]
wheel_imu:
  axle_direction: right
  mount_pitch: 1.5
  mount_heading: -2.0
  lever_arm: [-0.01, 0.008, 0.004]
  wheel_radius: 0.1
  sensor: mems
body_imu:
  enabled: true
  rpy_v_b: [0, 0, 0]
  lever_arm: [-0.1, 0.05, 0.2]
  sensor: mems
odometer:
  rate: 20
  noise_std: 0.02
  scale: 0.003
gnss:
  rate: 1
  class: rtk_fixed
  lever_arm: [0.1, -0.25, -0.4]   # wheel centre -> antenna on a short mast over the axle centre, in v [m]
  origin: [30.53, 114.35, 25.0]   # lat, lon [deg], height [m] of n
