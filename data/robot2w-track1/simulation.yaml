# robot2w-track1: robot-track1 (the Wheel-INS paper's Track I, Pioneer 3DX,
# ~1.29 km) with a wheel IMU in BOTH drive wheels (issue 20): the same route,
# speed, seed, sensors and receiver; the route is now the path of the axle
# centre. Keys: docs/datasets.md ("Several wheel IMUs").
name: robot2w-track1
seed: 20201
imu_rate: 200          # Hz
substeps: 2            # Gauss-Legendre sub-intervals per sample
truth_rate: 50         # Hz (truth files; the IMU rate divided by an integer)
start_time: 132010     # s (GPS seconds of week); the first odo record is at 132030
earth_rotation: true   # sensed by the gyros
latitude: 30.53        # deg (Wuhan)
route:
  type: kml
  kml: ../../../shared/data/wheelins-tracks/robot/GINS.kml
  resample_step: 0.25    # m
  smoothing_sigma: 1.0   # m
  heading_sigma: 0.5     # m
  nhc:                   # small lateral/vertical wander of the v origin (breaks NHC a little)
    lateral: 0.002       # m
    vertical: 0.001      # m
    wavelengths: [3.7, 9.1]   # m
speed:
  type: record
  record: ../../../shared/data/wheelins-tracks/robot/odo.bin
  stop_threshold: 0.01   # m/s
  static_start: 20       # s, static before the first record
  static_end: 5          # s
  stops: [200, 10,       # inserted static periods: time after the first record [s], duration [s]
          520, 15]
  max_accel: 0.5         # m/s^2, braking into / out of the inserted stops
vehicle:                 # v origin at the axle centre: the route is its path
  track_width: 0.33      # m: 2 x robot-track1's odometer_point (0.165 m); the paper gives none
  slip_gain: 0.01        # slip = k a / g, every wheel's default
wheel_imus:              # both hubs, mirrored (IMU x along the axle, inward)
  rear_left:
    axle_direction: right  # as robot-track1's single wheel (original program's layout)
    mount_pitch: 2.5     # deg (paper's estimate for Test 1)
    mount_heading: -4.5  # deg
    lever_arm: [-0.015, 0.005, 0.005]   # IMU centre -> wheel centre, in b [m]
    wheel_radius: 0.097  # m
    sensor: mems         # ICM-20602 (paper Table 1)
  rear_right:
    axle_direction: left
    mount_pitch: 2.5
    mount_heading: -4.5
    lever_arm: [-0.015, 0.005, 0.005]
    wheel_radius: 0.097
    sensor: mems
body_imu:
  enabled: true
  rpy_v_b: [0, 0, 0]     # deg
  lever_arm: [-0.05, 0.0, 0.15]   # IMU centre -> v origin (axle centre), in b [m]
  sensor: mems
odometer:
  rate: 20               # Hz
  noise_std: 0.02        # m/s
  scale: 0.005           # -
estimator:
  wheel_speed_std: [0.035, 0.02, 0.02]   # m/s (original ODO_std)
  update_interval: 0.5   # s (original ODO_dt)
gnss:                    # receiver (docs/datasets.md "gnss"); outages and outliers come as variants
  rate: 1                # Hz
  class: rtk_fixed       # 2 cm horizontal, 3 cm vertical
  lever_arm: [-0.1, 0.0, -0.5]   # axle centre -> antenna on a small mast, in v [m]
  origin: [30.550732877, 114.377918386, 25.0]   # lat, lon [deg], height [m] of n (the KML's first point)
