// Output files of a run of any estimator; layouts in outputs.h.
#include "wheelins/estimation/outputs.h"

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "wheelins/core/error.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace estimation {
namespace {
constexpr int kTimeDecimals = 9;
constexpr int kValueDecimals = 6;
constexpr int kImuErrorColumns = 12;
constexpr int kStdColumns = 21;
constexpr double kRadPerSecToDegPerHour = 1.0 / kDegPerHourToRadPerSec;
constexpr double kMPerSec2ToMilliGal = 1.0 / kMilliGalToMPerSec2;
constexpr double kToPpm = 1.0 / kPpm;
}  // namespace

RowWriter::RowWriter(const std::string& path, const std::string& header)
    : file_(std::make_unique<BufferedOutputFile>(path)) {
  if (!header.empty()) file_->Append("# " + header + "\n");
}

RowWriter::~RowWriter() = default;  // BufferedOutputFile logs a close error

void RowWriter::Write(double t, const double* values, int n, int decimals) {
  const std::size_t count = static_cast<std::size_t>(n > 0 ? n : 0);
  char* out = file_->Reserve((1 + count) * (kMaxFixedChars + 1));
  out = AppendFixed(out, t, kTimeDecimals);
  // Rows whose values repeat (the IMU errors change only at updates) reuse
  // the text of the previous row after the time.
  const bool repeated = decimals == last_decimals_ && count == last_values_.size() &&
                        std::memcmp(values, last_values_.data(), count * sizeof(double)) == 0;
  if (!repeated) {
    char* tail = out;
    for (std::size_t i = 0; i < count; ++i) {
      *out++ = ' ';
      out = AppendFixed(out, values[i], decimals);
    }
    *out++ = '\n';
    last_tail_.assign(tail, out);
    last_values_.assign(values, values + count);
    last_decimals_ = decimals;
  } else {
    std::memcpy(out, last_tail_.data(), last_tail_.size());
    out += last_tail_.size();
  }
  file_->Commit(out);
}

void RowWriter::Close() { file_->Close(); }

OutputEpoch MakeOutputEpoch(const NavState& nav, const ImuErrors& errors,
                            const std::array<double, factors::kFull>& std,
                            const ImuSample& corrected, const RunConfig& config, Mode mode) {
  OutputEpoch e;
  e.nav = nav;
  e.errors = errors;
  e.std = std;
  e.vehicle = VehiclePoint(nav, errors, corrected, config, mode);
  return e;
}

TrajectoryPoint VehiclePoint(const NavState& nav, const ImuErrors& /*errors*/,
                             const ImuSample& corrected, const RunConfig& config, Mode mode) {
  TrajectoryPoint p;
  p.t = nav.t;
  const Mat3 C_n_b = nav.C_n_b();
  const Vec3 omega_nb_b = corrected.gyro - C_n_b.transpose() * config.mechanization.omega_ie_n();
  const Vec3& l_b = mode == Mode::kWheelImu ? config.installation.lever_arm_b
                                            : config.body.lever_arm_b;
  p.p_n = nav.p_n + C_n_b * l_b;
  p.v_n = nav.v_n + C_n_b * omega_nb_b.cross(l_b);
  Mat3 C_n_v = Mat3::Identity();
  if (mode == Mode::kWheelImu) {
    if (!factors::LevelVehicleFromAxle<double>(C_n_b, config.installation.C_w_b(),
                                               config.installation.axle, &C_n_v)) {
      C_n_v = Mat3::Identity();  // vertical axle: no heading (never while rolling)
    }
  } else {
    C_n_v = C_n_b * config.body.C_v_b.transpose();
  }
  p.q_n_x = Quat(C_n_v).normalized();
  return p;
}

// The background writer: batches of epochs handed over under a mutex.
struct RunOutputs::Writer {
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::vector<OutputEpoch>> queue;
  bool done = false;
  std::exception_ptr error;
  std::thread thread;
};

RunOutputs::RunOutputs(const std::string& dir, bool background) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "", "cannot create the output folder: " + ec.message());
  const std::string d = dir + "/";
  traj_ = std::make_unique<TrajectoryWriter>(d + "traj.txt", TrajectoryFormat::kWheelInsTraj,
                                             /*header=*/false);
  traj_tum_ = std::make_unique<TrajectoryWriter>(d + "traj_tum.txt", TrajectoryFormat::kTum);
  vehicle_ = std::make_unique<TrajectoryWriter>(d + "vehicle.txt", TrajectoryFormat::kWheelInsTraj);
  vehicle_tum_ = std::make_unique<TrajectoryWriter>(d + "vehicle_tum.txt", TrajectoryFormat::kTum);
  imuerror_ = std::make_unique<RowWriter>(
      d + "imuerror.txt", "t bg_x bg_y bg_z [deg/h] ba_x ba_y ba_z [mGal] sg_x sg_y sg_z [ppm] "
                          "sa_x sa_y sa_z [ppm]");
  std_ = std::make_unique<RowWriter>(
      d + "std.txt", "t std: dr_n dr_e dr_d [m] dv_n dv_e dv_d [m/s] phi_n phi_e phi_d [deg] "
                     "bg [deg/h] x3 ba [mGal] x3 sg [ppm] x3 sa [ppm] x3");
  if (!background) return;
  writer_ = std::make_unique<Writer>();
  batch_.reserve(kBatchEpochs);
  writer_->thread = std::thread([this] {
    Writer& w = *writer_;
    for (;;) {
      std::vector<OutputEpoch> work;
      {
        std::unique_lock<std::mutex> lock(w.mutex);
        w.changed.wait(lock, [&w] { return !w.queue.empty() || w.done; });
        if (w.queue.empty()) return;  // done and drained
        work = std::move(w.queue.front());
        w.queue.pop_front();
      }
      w.changed.notify_all();
      try {
        for (const OutputEpoch& e : work) WriteRows(e);
      } catch (...) {
        std::lock_guard<std::mutex> lock(w.mutex);
        w.error = std::current_exception();
        w.queue.clear();
        w.changed.notify_all();
        return;
      }
    }
  });
}

namespace {
std::string Num(double v) {
  std::ostringstream os;
  os.precision(9);
  os << v;
  return os.str();
}

bool AllFinite(const Vec3& v) { return v.allFinite(); }
}  // namespace

void CheckPlausibleEpoch(const OutputEpoch& epoch) {
  const NavState& nav = epoch.nav;
  std::string what;
  if (!std::isfinite(nav.t)) {
    what = "non-finite time";
  } else if (!AllFinite(nav.p_n) || !AllFinite(nav.v_n) || !nav.q_n_b.coeffs().allFinite()) {
    what = "non-finite navigation state (position, velocity or attitude)";
  } else if (!AllFinite(epoch.errors.bg) || !AllFinite(epoch.errors.ba) ||
             !AllFinite(epoch.errors.sg) || !AllFinite(epoch.errors.sa)) {
    what = "non-finite IMU-error estimate";
  } else if (!AllFinite(epoch.vehicle.p_n) || !AllFinite(epoch.vehicle.v_n) ||
             !epoch.vehicle.q_n_x.coeffs().allFinite()) {
    what = "non-finite vehicle point";
  } else if (nav.v_n.norm() > kMaxPlausibleSpeed) {
    what = "speed " + Num(nav.v_n.norm()) + " m/s, beyond the limit of " +
           Num(kMaxPlausibleSpeed) + " m/s for any vehicle";
  } else {
    for (double s : epoch.std) {
      if (!std::isfinite(s)) {
        what = "non-finite covariance";
        break;
      }
    }
  }
  if (what.empty()) return;
  throw ImplausibleStateError(nav.t, "t = " + Num(nav.t) + " s: the estimate became impossible (" +
                                         what +
                                         "): the run is stopped; check the IMU data (impossible "
                                         "or corrupt records, long gaps) and the configuration");
}

RunOutputs::~RunOutputs() {
  if (writer_ && writer_->thread.joinable()) {
    {
      std::lock_guard<std::mutex> lock(writer_->mutex);
      writer_->done = true;
    }
    writer_->changed.notify_all();
    writer_->thread.join();
  }
}

void RunOutputs::Write(const OutputEpoch& epoch) {
  CheckPlausibleEpoch(epoch);
  ++epochs_;
  if (!writer_) {
    WriteRows(epoch);
    return;
  }
  batch_.push_back(epoch);
  if (batch_.size() >= kBatchEpochs) Hand(false);
}

// Queues the current batch (waiting while kMaxQueuedBatches are queued) and
// rethrows a write error of the writer thread.
void RunOutputs::Hand(bool final) {
  std::unique_lock<std::mutex> lock(writer_->mutex);
  writer_->changed.wait(lock, [this] {
    return writer_->queue.size() < kMaxQueuedBatches || writer_->error;
  });
  if (writer_->error) std::rethrow_exception(writer_->error);
  if (!batch_.empty()) {
    writer_->queue.push_back(std::move(batch_));
    batch_ = std::vector<OutputEpoch>();
    if (!final) batch_.reserve(kBatchEpochs);
  }
  if (final) writer_->done = true;
  lock.unlock();
  writer_->changed.notify_all();
}

void RunOutputs::WriteRows(const OutputEpoch& epoch) {
  const NavState& nav = epoch.nav;
  traj_->Write(nav);
  traj_tum_->Write(nav);
  vehicle_->Write(epoch.vehicle);
  vehicle_tum_->Write(epoch.vehicle);

  const ImuErrors& e = epoch.errors;
  double row[kStdColumns];
  for (int i = 0; i < 3; ++i) {
    row[i] = e.bg[i] * kRadPerSecToDegPerHour;
    row[3 + i] = e.ba[i] * kMPerSec2ToMilliGal;
    row[6 + i] = e.sg[i] * kToPpm;
    row[9 + i] = e.sa[i] * kToPpm;
  }
  imuerror_->Write(nav.t, row, kImuErrorColumns, kValueDecimals);

  // Column blocks of std.txt: the error-state blocks in the paper's order
  // and the unit each is printed in.
  struct Block {
    int index;
    double unit;
  };
  const Block blocks[] = {{factors::kPos, 1.0},
                          {factors::kVel, 1.0},
                          {factors::kAtt, kRadToDeg},
                          {factors::kBg, kRadPerSecToDegPerHour},
                          {factors::kBa, kMPerSec2ToMilliGal},
                          {factors::kSg, kToPpm},
                          {factors::kSa, kToPpm}};
  int column = 0;
  for (const Block& b : blocks) {
    for (int i = 0; i < 3; ++i) {
      const int k = b.index + i;
      row[column++] = epoch.std[k] * b.unit;
    }
  }
  std_->Write(nav.t, row, kStdColumns, kValueDecimals);
}

void RunOutputs::Close() {
  if (closed_) return;
  closed_ = true;
  if (writer_) {
    Hand(/*final=*/true);
    writer_->thread.join();
    if (writer_->error) std::rethrow_exception(writer_->error);
  }
  traj_->Close();
  traj_tum_->Close();
  vehicle_->Close();
  vehicle_tum_->Close();
  imuerror_->Close();
  std_->Close();
}

}  // namespace estimation
}  // namespace wheelins
