# Pioneer Robot 
# The original Wheel-INS configuration (i2Nav-WHU/Wheel-INS config/robot.yaml),
# key spellings and value forms unchanged; only the paths point at the test
# fixtures (relative to this file) instead of the authors' machine.

imupath: "imu_small.bin"

outputpath: "~/wheelins_test_output/robot"

imudatalen: 7

imudatarate: 200

starttime: 132030
endtime: -1
 
initposstd: [ 0.05, 0.05, 0.05 ] # m
initvelstd: [ 0.05, 0.05, 0.05 ] # m/s
initattstd: [ 1.0, 1.0, 0.1 ] # deg

imunoise:
  arw: 1.2          # [deg/sqrt(hr)]
  vrw: 6          # [m/s/sqrt(hr)]
  gbstd: 50        # [deg/hr]
  abstd: 2000     # [mGal]
  gsstd: 50  # [ppm]
  asstd: 500  # [ppm]
  corrtime: 1.0                    # [hr]

# Misalignment angle between the up IMU and the vehicle. (unit: degree)
MisalignAngle: [0.5, -3.38, 1.25] 
# Leverarm, wheel center in the imu frame
WheelLA: [-0.015, 0.005, 0.005]

# Velocity measurement standard deviation
ODO_std: [0.035, 0.02, 0.02]
# Velocity update time interval
ODO_dt: 0.5
Wheel_Radius: 0.097

# if use gyro bias to compensate the wheel velocity
ifCompVel: false
