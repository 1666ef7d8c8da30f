// Per-epoch output files of a run of any estimator (EKF, batch, window;
// docs/ekf.md, "Outputs"):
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
// Rows are formatted with AppendFixed into BufferedOutputFile buffers
// (wheelins/core/output_file.h), every write checked.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/core/types.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/factors/error_state.h"

namespace wheelins {
namespace estimation {

// Writes fixed-point rows of doubles, buffered and checked (InputError
// naming the file on a write error).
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
  std::unique_ptr<BufferedOutputFile> file_;
  // The previous row's values and their text (reused when they repeat).
  std::vector<double> last_values_;
  std::string last_tail_;
  int last_decimals_ = -1;
};

// One output epoch of any estimator: the IMU state, its errors, the std of
// every error-state entry (factors/error_state.h indices kPos..kSa, SI
// units; 0 for states the estimator does not hold) and the vehicle point.
struct OutputEpoch {
  NavState nav;
  ImuErrors errors;
  std::array<double, factors::kFull> std{};
  TrajectoryPoint vehicle;
};

// The vehicle-side point of the estimate (the wheel centre for a Wheel-IMU,
// the odometer point for a body IMU) and the vehicle attitude C_n_v.
TrajectoryPoint VehiclePoint(const NavState& nav, const ImuErrors& errors,
                             const ImuSample& corrected, const RunConfig& config, Mode mode);

// The output epoch of a state, its IMU errors and std, with its vehicle
// point (VehiclePoint of the error-corrected sample `corrected`).
OutputEpoch MakeOutputEpoch(const NavState& nav, const ImuErrors& errors,
                            const std::array<double, factors::kFull>& std,
                            const ImuSample& corrected, const RunConfig& config, Mode mode);

// Speed beyond which an estimate is impossible for any vehicle a wheel IMU
// rides on (720 km/h; the wheeled land-speed record, 341 m/s, aside).
constexpr double kMaxPlausibleSpeed = 200.0;  // [m/s]

// An epoch that cannot be a vehicle's state: what() names the time.
class ImplausibleStateError : public std::runtime_error {
 public:
  ImplausibleStateError(double t, const std::string& what) : std::runtime_error(what), t_(t) {}
  double t() const { return t_; }

 private:
  double t_;
};

// Throws ImplausibleStateError when any value of the epoch is NaN or Inf
// (state, IMU errors, std, vehicle point) or the IMU speed |v_n| exceeds
// kMaxPlausibleSpeed, naming the time. RunOutputs::Write calls it before
// writing, so no run writes a non-finite or impossible row.
void CheckPlausibleEpoch(const OutputEpoch& epoch);

// The six files of a run. With `background` (the default) the rows are
// formatted and written by a writer thread: Write() checks the epoch
// (CheckPlausibleEpoch, in the caller's thread, so a bad state stops the run
// at its time) and queues it; at most kMaxQueuedBatches batches of
// kBatchEpochs epochs wait (bounded memory: the caller waits when the
// writer lags). A write error of the writer thread (a full disk) is thrown,
// naming the file, by the next Write() or by Close().
class RunOutputs {
 public:
  // Creates `dir` if needed; throws InputError if a file cannot be written.
  explicit RunOutputs(const std::string& dir, bool background = true);
  ~RunOutputs();
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;
  void Write(const OutputEpoch& epoch);
  // Writes what is queued, stops the writer, closes the files; throws the
  // first write error.
  void Close();
  const std::string& dir() const { return dir_; }
  std::size_t epochs() const { return epochs_; }

  static constexpr std::size_t kBatchEpochs = 2048;
  static constexpr std::size_t kMaxQueuedBatches = 4;

 private:
  struct Writer;
  void WriteRows(const OutputEpoch& epoch);
  void Hand(bool final);
  std::string dir_;
  std::unique_ptr<TrajectoryWriter> traj_, traj_tum_, vehicle_, vehicle_tum_;
  std::unique_ptr<RowWriter> imuerror_, std_;
  std::unique_ptr<Writer> writer_;  // background writer (null: synchronous)
  std::vector<OutputEpoch> batch_;
  std::size_t epochs_ = 0;
  bool closed_ = false;
};

}  // namespace estimation
}  // namespace wheelins
