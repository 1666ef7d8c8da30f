imu: {path: imu.bin, rate: 200}
odometer: {path: odo.bin}
ekf: {mode: odo_ins}
updates: {speed_window: 0, interval: 0}
imu: {path: dup.bin}
