# car-track3: the Wheel-INS paper's Track III (SUV, campus loop driven about
# twice, ~12.2 km, 2605 s), replayed from the real reference route and
# odometer speeds of ../shared/data/wheelins-tracks/car, with road slopes
# (hills up to 9.5 deg; with the roughness |pitch| <= 10 deg). Keys: docs/datasets.md.
name: car-track3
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
vehicle:
  wheel_side: right
  slip_gain: 0.02
  odometer_point: [0, -0.8, 0]   # right rear wheel centre -> rear axle centre, in v [m]
wheel_imu:
  axle_direction: right  # IMU x along the axle, outward (original program's layout)
  mount_pitch: 1.32      # deg (original config)
  mount_heading: 0.8     # deg
  lever_arm: [-0.01, 0.01, -0.01]   # m
  wheel_radius: 0.3525   # m
  sensor: mems
body_imu:
  enabled: true
  rpy_v_b: [0.3, -0.5, 1.0]   # deg
  lever_arm: [-1.2, 0.3, 0.6]  # IMU centre -> odometer point, in b [m]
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
  lever_arm: [1.0, -0.8, -1.45]   # right rear wheel centre -> roof antenna over the centre line, in v [m]
  origin: [30.550794043, 114.377949886, 25.0]   # lat, lon [deg], height [m] of n (the KML's first point)
