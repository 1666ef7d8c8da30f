// Output files of an EKF run; layouts in outputs.h.
#include "wheelins/ekf/outputs.h"

#include <cmath>
#include <filesystem>

#include "wheelins/core/error.h"

namespace wheelins {
namespace ekf {
namespace {
constexpr std::size_t kBufferBytes = 1 << 20;
constexpr std::size_t kMaxRowBytes = 64 * 32;  // 32 fields of <= 64 characters
constexpr int kTimeDecimals = 9;
constexpr int kValueDecimals = 6;
constexpr int kImuErrorColumns = 12;
constexpr int kStdColumns = 21;
constexpr double kRadPerSecToDegPerHour = 1.0 / kDegPerHourToRadPerSec;
constexpr double kMPerSec2ToMilliGal = 1.0 / kMilliGalToMPerSec2;
constexpr double kToPpm = 1.0 / kPpm;
}  // namespace

RowWriter::RowWriter(const std::string& path, const std::string& header)
    : path_(path), buffer_(kBufferBytes) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw InputError(path, "", "cannot open for writing");
  if (!header.empty()) {
    const std::string line = "# " + header + "\n";
    std::fwrite(line.data(), 1, line.size(), file_);
  }
}

RowWriter::~RowWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void RowWriter::Write(double t, const double* values, int n, int decimals) {
  if (used_ + kMaxRowBytes > buffer_.size()) Flush();
  char* out = buffer_.data() + used_;
  out = AppendFixed(out, t, kTimeDecimals);
  for (int i = 0; i < n; ++i) {
    *out++ = ' ';
    out = AppendFixed(out, values[i], decimals);
  }
  *out++ = '\n';
  used_ = static_cast<std::size_t>(out - buffer_.data());
}

void RowWriter::Flush() {
  if (file_ == nullptr || used_ == 0) return;
  if (std::fwrite(buffer_.data(), 1, used_, file_) != used_) {
    throw InputError(path_, "", "write failed");
  }
  used_ = 0;
}

void RowWriter::Close() {
  if (file_ == nullptr) return;
  Flush();
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw InputError(path_, "", "close failed");
}

RunOutputs::RunOutputs(const std::string& dir) : dir_(dir) {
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
}

void RunOutputs::Write(const WheelInsFilter& filter) {
  const ErrorStateEkf& ekf = filter.ekf();
  const NavState& nav = ekf.nav();
  traj_->Write(nav);
  traj_tum_->Write(nav);
  const TrajectoryPoint v = filter.Vehicle();
  vehicle_->Write(v);
  vehicle_tum_->Write(v);

  const ImuErrors& e = ekf.errors();
  double row[kStdColumns];
  for (int i = 0; i < 3; ++i) {
    row[i] = e.bg[i] * kRadPerSecToDegPerHour;
    row[3 + i] = e.ba[i] * kMPerSec2ToMilliGal;
    row[6 + i] = e.sg[i] * kToPpm;
    row[9 + i] = e.sa[i] * kToPpm;
  }
  imuerror_->Write(nav.t, row, kImuErrorColumns, kValueDecimals);

  const Covariance& P = ekf.P();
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
      row[column++] = std::sqrt(std::max(0.0, P(k, k))) * b.unit;
    }
  }
  std_->Write(nav.t, row, kStdColumns, kValueDecimals);
  ++epochs_;
}

void RunOutputs::Close() {
  traj_->Close();
  traj_tum_->Close();
  vehicle_->Close();
  vehicle_tum_->Close();
  imuerror_->Close();
  std_->Close();
}

}  // namespace ekf
}  // namespace wheelins
