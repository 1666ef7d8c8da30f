imu:
  path: imu.bin
