# robot-track1: the Wheel-INS paper's Test 1 / Track I (Pioneer 3DX robot,
# T-shaped route driven about five times, ~1.27 km, 915 s), replayed from the
# real reference route (GINS.kml) and odometer speeds (odo.bin) of
# ../shared/data/wheelins-tracks/robot (see its README). Keys: docs/datasets.md.
name: robot-track1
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
  nhc:                   # small lateral/vertical wander of the wheel centre (breaks NHC a little)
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
vehicle:
  wheel_side: left
  slip_gain: 0.01        # slip = k a / g
  odometer_point: [0, 0.165, 0]   # wheel centre -> axle centre, in v [m]
wheel_imu:
  axle_direction: right  # IMU x points to the vehicle's right (inward), as in the original program
  mount_pitch: 2.5       # deg (paper's estimate for Test 1)
  mount_heading: -4.5    # deg
  lever_arm: [-0.015, 0.005, 0.005]   # IMU centre -> wheel centre, in b [m]
  wheel_radius: 0.097    # m
  sensor: mems           # ICM-20602 (paper Table 1)
body_imu:
  enabled: true
  rpy_v_b: [0, 0, 0]     # deg
  lever_arm: [-0.05, 0.0, 0.15]   # IMU centre -> odometer point, in b [m]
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
  lever_arm: [-0.1, 0.165, -0.5]   # left wheel centre -> antenna on a small mast over the axle centre, in v [m]
  origin: [30.550732877, 114.377918386, 25.0]   # lat, lon [deg], height [m] of n (the KML's first point)
