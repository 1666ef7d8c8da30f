// Per-epoch output files of an EKF run (docs/ekf.md, "Outputs"):
//   traj.txt         IMU in n, Wheel-INS traj.txt layout (t, x y z [m],
//                    vx vy vz [m/s], roll pitch yaw [deg] of C_n_b), no header:
//                    the original program's columns and frame
//   traj_tum.txt     IMU in n, TUM (t x y z qx qy qz qw)
//   vehicle.txt      vehicle point (wheel centre / odometer point), traj layout,
//                    attitude C_n_v
//   vehicle_tum.txt  the same in TUM
//   imuerror.txt     t, b_g [deg/h] x3, b_a [mGal] x3, s_g [ppm] x3, s_a [ppm] x3
//                    (the original's wheelins_IMU_ERR.txt columns)
//   std.txt          t, std of dr [m] x3, dv [m/s] x3, phi [deg] x3, b_g [deg/h]
//                    x3, b_a [mGal] x3, s_g [ppm] x3, s_a [ppm] x3 (the
//                    original's wheelins_STD.txt columns; 0 for states
//                    outside the layout)
// Rows are formatted with AppendFixed (wheelins/core/io.h) into buffers.
#pragma once

#include <memory>
#include <string>

#include "wheelins/core/io.h"
#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {

// Writes fixed-point rows of doubles, buffered.
class RowWriter {
 public:
  RowWriter(const std::string& path, const std::string& header);
  ~RowWriter();
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;
  // Appends one row: t with 9 decimals, then values with `decimals`.
  void Write(double t, const double* values, int n, int decimals);
  void Close();

 private:
  void Flush();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

class RunOutputs {
 public:
  // Creates `dir` if needed; throws InputError if a file cannot be written.
  explicit RunOutputs(const std::string& dir);
  void Write(const WheelInsFilter& filter);
  void Close();
  const std::string& dir() const { return dir_; }
  std::size_t epochs() const { return epochs_; }

 private:
  std::string dir_;
  std::unique_ptr<TrajectoryWriter> traj_, traj_tum_, vehicle_, vehicle_tum_;
  std::unique_ptr<RowWriter> imuerror_, std_;
  std::size_t epochs_ = 0;
};

}  // namespace ekf
}  // namespace wheelins
