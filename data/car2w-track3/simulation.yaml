# car2w-track3: car-track3 (the Wheel-INS paper's Track III, ~12.2 km) with a
# wheel IMU in BOTH rear hubs (issue 20): the same route, speed, seed, sensors
# and receiver; the route is now the path of the rear axle centre. Keys:
# docs/datasets.md ("Several wheel IMUs").
name: car2w-track3
seed: 20203
imu_rate: 200
substeps: 2
truth_rate: 50         # Hz
start_time: 353590     # s; the first odo record is at 353650
earth_rotation: true
latitude: 30.53        # deg
route:
  type: kml
  kml: ../../../shared/data/wheelins-tracks/car/GINS.kml
  resample_step: 0.5     # m
  smoothing_sigma: 3.0   # m
  heading_sigma: 1.0     # m
  hills: [  800, 300,   6,      # start [m], length [m], peak pitch [deg]
           2500, 400,  -8,
           4300, 250, 9.5,
           6400, 500,   4,
           8600, 300, -9.5,
          10800, 350,   7 ]
  roughness:
    pitch: 0.15          # deg per term
    roll: 0.15           # deg per term
    wavelengths: [2.3, 5.7, 13.1]   # m
  nhc:
    lateral: 0.004       # m
    vertical: 0.002      # m
    wavelengths: [7.3, 17.9]   # m
speed:
  type: record
  record: ../../../shared/data/wheelins-tracks/car/odo.bin
  stop_threshold: 0.02   # m/s
  static_start: 60       # s
  static_end: 10         # s
vehicle:                 # v origin at the rear axle centre: the route is its path
  track_width: 1.6       # m, between the rear wheel centres
  wheelbase: 2.8         # m (no front wheel IMU here)
  slip_gain: 0.02        # every wheel's default
wheel_imus:              # both rear hubs, mirrored (IMU x along the axle, outward)
  rear_left:
    axle_direction: left
    mount_pitch: 1.32    # deg
    mount_heading: 0.8   # deg
    lever_arm: [-0.01, 0.01, -0.01]   # m
    wheel_radius: 0.3525 # m
    sensor: mems
  rear_right:
    axle_direction: right  # as car-track3's single wheel (original program's layout)
    mount_pitch: 1.32
    mount_heading: 0.8
    lever_arm: [-0.01, 0.01, -0.01]
    wheel_radius: 0.3525
    sensor: mems
body_imu:
  enabled: true
  rpy_v_b: [0.3, -0.5, 1.0]   # deg
  lever_arm: [-1.2, 0.3, 0.6]  # IMU centre -> v origin (rear axle centre), in b [m]
  sensor: mems
odometer:
  rate: 20
  noise_std: 0.03        # m/s
  scale: -0.004
estimator:
  wheel_speed_std: [0.035, 0.02, 0.02]
  update_interval: 0.5
gnss:                    # receiver (docs/datasets.md "gnss"); outages and outliers come as variants
  rate: 1                # Hz
  class: rtk_fixed       # 2 cm horizontal, 3 cm vertical
  lever_arm: [1.0, 0.0, -1.45]   # rear axle centre -> roof antenna over the centre line, in v [m]
  origin: [30.550794043, 114.377949886, 25.0]   # lat, lon [deg], height [m] of n (the KML's first point)
