// Offline installation calibration; the design is in calibration.h.
#include "wheelins/smoother/calibration.h"

#include <ceres/ceres.h>
#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/rotation.h"
#include "wheelins/factors/cost.h"
#include "wheelins/factors/wheel_centre_position.h"
#include "wheelins/estimation/wheel_geometry.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/hac_covariance.h"
#include "calibration_internal.h"

namespace wheelins {
namespace smoother {
using calibration_internal::AddGnssReference;
using calibration_internal::AddReference;
using calibration_internal::BlockPrior;
using calibration_internal::CalibrationGraph;
using calibration_internal::Span;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kDegToRad = M_PI / 180.0;
// A speed window shorter than any sample interval: the EKF takes the latest
// sample (docs/config.md, updates.speed_window).
constexpr double kLatestSampleWindow = 1e-9;  // [s]

WheelInstallation ClosedFormGuess(const RunConfig& run, const ImuData& imu, std::string* notes) {
  WheelInstallation g = run.installation;
  estimation::AxleEstimate axle;
  axle.C_w0_b = g.C_w0_b;
  axle.axle_b = g.C_w0_b.transpose() * Vec3::UnitX();
  axle.direction = g.axle;
  const estimation::ImuStandstill still = estimation::ImuStandstillAtStart(imu.samples);
  const estimation::MountEstimate mount =
      estimation::EstimateMountAngles(imu.samples, axle, still.found ? still.end : 0.0);
  if (!mount.valid) {
    throw InputError(imu.file, "",
                     "nothing observable: the wheel spins faster than 5 rad/s in only " +
                         std::to_string(mount.samples) + " samples (at least " +
                         std::to_string(estimation::kMinMountSamples) +
                         " needed; a stand-still recording?), so neither the mounting angles, "
                         "the lever arm nor the radius can be calibrated");
  }
  g.mount_pitch = mount.mount_pitch;
  g.mount_heading = mount.mount_heading;
  const estimation::LeverArmEstimate lever = estimation::EstimateLeverArm(imu.samples, g.axle_b());
  if (lever.valid) {
    // The centripetal fit sees the wheel plane only: keep the config's axle
    // component.
    const Vec3 a = g.axle_b();
    g.lever_arm_b = lever.lever_arm_b + a * a.dot(run.installation.lever_arm_b);
  } else {
    *notes += "centripetal lever-arm fit not possible (too few fast samples): the config's "
              "lever arm is the guess; ";
  }
  return g;
}

// Step 1: the front end's configuration (the closed-form guess of the
// installation, the factors' gyro window and wheel-plane flag), checked
// against the reference's span before the (long) front end; a config
// without an initial heading takes it from the reference.
RunConfig CalibrationRunConfig(const RunConfig& run_in, const CalibrationOptions& opt,
                               const ImuData& imu, const TruthSeries* reference,
                               const std::string& reference_file, CalibrationResult* res) {
  RunConfig run = run_in;
  // The factors' rotation from the latest gyro sample, not a window average
  // (calibration.h step 2).
  run.speed_window = opt.speed_window_s > 0.0 ? opt.speed_window_s : kLatestSampleWindow;
  // The wheel-plane speed needs the vertical velocity, which only a
  // reference determines (step 2).
  run.wheel_speed_in_wheel_plane = opt.speed_in_wheel_plane == WheelPlaneSpeed::kAuto
                                       ? reference != nullptr
                                       : opt.speed_in_wheel_plane == WheelPlaneSpeed::kOn;
  res->guess = opt.closed_form_guess ? ClosedFormGuess(run_in, imu, &res->notes) : run_in.installation;
  run.installation = res->guess;
  // Reference overlap before the (long) front end.
  if (reference != nullptr) {
    const double r0 = reference->empty() ? 0.0 : reference->front().t;
    const double r1 = reference->empty() ? 0.0 : reference->back().t;
    const double i0 = imu.samples.front().t, i1 = imu.samples.back().t;
    const double overlap = std::min(r1, i1) - std::max(r0, i0);
    if (reference->size() < 2 || !(overlap > opt.min_reference_nodes * run.update_interval)) {
      throw InputError(reference_file, "",
                       "the reference spans " + Span(r0, r1) + " and does not overlap the IMU data " +
                           Span(i0, i1) + " (its times must be on the IMU clock; overlap of at least " +
                           std::to_string(opt.min_reference_nodes) + " update intervals needed)");
    }
  }
  LOG(INFO) << "calibration: guess mount pitch " << res->guess.mount_pitch * kRadToDeg
            << " deg, heading " << res->guess.mount_heading * kRadToDeg << " deg, lever arm "
            << res->guess.lever_arm_b.transpose() << " m; building the batch graph";
  // A config without an initial heading leaves the run's yaw arbitrary:
  // take the vehicle heading from the reference's first metres. The yaw
  // check below then cannot tell a rotated reference (noted).
  if (reference != nullptr && !run.initial.attitude_rpy && !run.initial.vehicle_heading) {
    const estimation::HeadingEstimate h = estimation::InitialHeading(*reference);
    if (h.found) {
      run.initial.vehicle_heading = h.heading;
      res->notes += "the config has no initial heading: it was taken from the reference's first "
                    "metres, so the NED check of the reference's axes is not possible; ";
    }
  }
  return run;
}

// Step 2: the batch graph with the installation blocks free, from the
// guess, and the priors on those blocks.
void BuildCalibrationGraph(const CalibrationOptions& opt, const WheelInstallation& guess,
                           const ImuData& imu, BatchSmoother* smoother, CalibrationGraph* g) {
  InstallationBlocks& blocks = g->blocks;
  Eigen::Map<Vec3>(blocks.lever_arm_b) = guess.lever_arm_b;
  blocks.mount[factors::kMountPitch] = guess.mount_pitch;
  blocks.mount[factors::kMountHeading] = guess.mount_heading;
  blocks.radius_scale[0] = 1.0;
  smoother->SetInstallationBlocks(&blocks);
  smoother->Build(imu);
  ceres::Problem& P = *smoother->problem();
  g->calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<3>::Create(guess.lever_arm_b, Vec3::Constant(opt.prior_lever_arm_std)),
      nullptr, blocks.lever_arm_b));
  g->calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<2>::Create(Eigen::Vector2d(guess.mount_pitch, guess.mount_heading),
                            Eigen::Vector2d::Constant(opt.prior_mount_std_deg * kDegToRad)),
      nullptr, blocks.mount));
  g->calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<1>::Create(Eigen::Matrix<double, 1, 1>(1.0),
                            Eigen::Matrix<double, 1, 1>(opt.prior_radius_scale_std)),
      nullptr, blocks.radius_scale));
}

// Step 4, the solve: the batch's report into the result.
void SolveCalibration(BatchSmoother* smoother, CalibrationResult* res) {
  LOG(INFO) << "calibration: solving " << smoother->mutable_nodes().size() << " nodes ("
            << res->reference_nodes << " with the reference)";
  const SolveReport& report = smoother->Solve();
  LOG(INFO) << "calibration: " << report.brief << "; covariance of the calibration blocks";
  res->initial_cost = report.initial_cost;
  res->final_cost = report.final_cost;
  res->solve_seconds = report.solve_seconds;
  res->iterations = report.iterations;
  res->termination = report.termination;
}

// Step 4, the covariance of the calibration blocks (mount, lever arm,
// radius scale, and the clock offset if `with_td`), in internal units:
// HAC or white (opt.covariance), with the gyro's non-orthogonality added to
// the mount. `hac` is the HAC computation (its white model for std_white).
Eigen::MatrixXd CalibrationCovariance(const RunConfig& run, const SmootherOptions& smoother_options,
                                      const CalibrationOptions& opt, bool with_td,
                                      BatchSmoother* smoother, CalibrationGraph* g,
                                      HacResult* hac, CalibrationResult* res) {
  const auto t_cov = std::chrono::steady_clock::now();
  ceres::Problem& P = *smoother->problem();
  InstallationBlocks& blocks = g->blocks;
  std::vector<double*> cov_blocks = {blocks.mount, blocks.lever_arm_b, blocks.radius_scale};
  if (with_td) cov_blocks.push_back(g->time_offset);
  if (res->antenna_lever_arm_estimated) cov_blocks.push_back(g->antenna_lever_arm);
  std::vector<EpochResidualBlock> tagged;
  for (const BatchSmoother::FactorTag& f : smoother->factor_tags()) {
    tagged.push_back({f.id, f.kind == FactorKind::kPrior ? -1 : static_cast<int>(f.node),
                      FactorKindName(f.kind, f.measurement)});
  }
  for (ceres::ResidualBlockId id : g->calibration_priors) {
    tagged.push_back({id, -1, FactorKindName(FactorKind::kPrior)});
  }
  for (const auto& [node, id] : g->reference_blocks) tagged.push_back({id, static_cast<int>(node), "reference"});
  HacOptions ho;
  ho.threads = smoother_options.threads;
  ho.bandwidth = opt.hac_bandwidth_s / run.update_interval;
  try {
    *hac = ComputeHacCovariance(&P, cov_blocks, tagged, smoother->mutable_nodes().size(), ho);
  } catch (const std::runtime_error& e) {
    throw InputError(run.config_path, "",
                     std::string("the covariance of the calibration blocks cannot be computed (") +
                         e.what() + "; the information is rank deficient at the solution)");
  }
  res->covariance_model = opt.covariance == CovarianceModel::kHac ? "hac" : "white";
  res->hac_bandwidth_s = hac->bandwidth * run.update_interval;
  res->residual_kinds = hac->kinds;
  Eigen::MatrixXd C = opt.covariance == CovarianceModel::kHac ? hac->hac : hac->model;
  // The gyro's axis non-orthogonality tilts the spin axis it measures: a
  // mount error the data cannot tell from the mount (step 4).
  const double s_n = opt.gyro_nonorthogonality_deg * kDegToRad;
  C(kCalMountPitch, kCalMountPitch) += s_n * s_n;
  C(kCalMountHeading, kCalMountHeading) += s_n * s_n;
  res->covariance_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_cov).count();
  return C;
}

// The estimates in output units (deg, m, s) with their std and
// correlation from the covariance C (internal units; `white` the white
// model's), and the calibrated installation.
void FillEstimates(const RunConfig& run, double nominal_radius, bool with_td,
                   const CalibrationGraph& g, const Eigen::MatrixXd& C,
                   const Eigen::MatrixXd& white, CalibrationResult* res) {
  const InstallationBlocks& blocks = g.blocks;
  const int n_td = with_td ? 1 : 0;
  const int n_ant = res->antenna_lever_arm_estimated ? 3 : 0;
  const int n = kCalInstallationSize + n_td + n_ant;
  // Units: rad -> deg, scale -> radius [m].
  Eigen::VectorXd unit = Eigen::VectorXd::Ones(n);
  unit[kCalMountPitch] = unit[kCalMountHeading] = kRadToDeg;
  unit[kCalRadius] = nominal_radius;
  res->names = {"mount_pitch_deg", "mount_heading_deg", "lever_arm_m[0]", "lever_arm_m[1]",
                "lever_arm_m[2]", "radius_m"};
  if (with_td) res->names.push_back("time_offset_s");
  for (int i = 0; i < n_ant; ++i) res->names.push_back("antenna_lever_arm_m[" + std::to_string(i) + "]");
  const Vec3 antenna = Eigen::Map<const Vec3>(g.antenna_lever_arm);
  res->value.resize(n);
  res->value << blocks.mount[factors::kMountPitch], blocks.mount[factors::kMountHeading],
      blocks.lever_arm_b[0], blocks.lever_arm_b[1], blocks.lever_arm_b[2], blocks.radius_scale[0],
      Eigen::VectorXd::Constant(n_td, g.time_offset[0]), antenna.head(n_ant);
  res->value = res->value.cwiseProduct(unit);
  res->std = C.diagonal().cwiseMax(0.0).cwiseSqrt().cwiseProduct(unit);
  res->std_white = white.diagonal().cwiseMax(0.0).cwiseSqrt().cwiseProduct(unit);
  const Eigen::VectorXd sd = C.diagonal().cwiseMax(1e-300).cwiseSqrt();
  res->correlation = sd.cwiseInverse().asDiagonal() * C * sd.cwiseInverse().asDiagonal();
  res->installation = run.installation;
  res->installation.lever_arm_b = Eigen::Map<const Vec3>(blocks.lever_arm_b);
  res->installation.mount_pitch = blocks.mount[factors::kMountPitch];
  res->installation.mount_heading = blocks.mount[factors::kMountHeading];
  res->installation.wheel_radius = blocks.radius_scale[0] * nominal_radius;
  res->time_offset = g.time_offset[0];
  res->origin_offset = Eigen::Map<const Vec3>(g.origin);
  if (res->reference_format == "gnss") res->antenna_lever_arm_v = antenna;
}

// Steps 5 and 6: the observability verdicts from the covariance C
// (internal units): unobservable (the data's information against the
// prior's, W's eigenvectors), weakly determined (observable, but the std
// above the accuracy thresholds); nothing observable is an error.
void ObservabilityVerdicts(const RunConfig& run, const CalibrationOptions& opt,
                           double nominal_radius, bool with_reference, const Eigen::MatrixXd& C,
                           CalibrationResult* res) {
  const int n = static_cast<int>(C.rows());
  // Step 5 (internal units).
  const int n_ant = res->antenna_lever_arm_estimated ? 3 : 0;
  Eigen::VectorXd prior_sd(n);
  prior_sd << opt.prior_mount_std_deg * kDegToRad, opt.prior_mount_std_deg * kDegToRad,
      Vec3::Constant(opt.prior_lever_arm_std), opt.prior_radius_scale_std,
      Eigen::VectorXd::Constant(n - kCalInstallationSize - n_ant, opt.prior_time_offset_std),
      Eigen::VectorXd::Constant(n_ant, opt.prior_antenna_lever_arm_std);
  const Eigen::MatrixXd I = (0.5 * (C + C.transpose())).inverse();
  const Eigen::MatrixXd D = I - Eigen::MatrixXd(prior_sd.cwiseInverse().cwiseAbs2().asDiagonal());
  const Eigen::MatrixXd W = prior_sd.asDiagonal() * D * prior_sd.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (W + W.transpose()));
  res->information_eigenvalues = eig.eigenvalues();
  std::vector<bool> flagged(static_cast<std::size_t>(n), false);
  for (int k = 0; k < n; ++k) {
    if (eig.eigenvalues()[k] >= opt.unobservable_ratio) continue;
    for (int i = 0; i < n; ++i) {
      if (eig.eigenvectors()(i, k) * eig.eigenvectors()(i, k) > kUnobservableComponent) {
        flagged[static_cast<std::size_t>(i)] = true;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    if (flagged[static_cast<std::size_t>(i)]) res->unobservable.push_back(res->names[static_cast<std::size_t>(i)]);
  }
  // Weakly determined (step 6): observable, but the honest std exceeds the
  // accuracy threshold.
  {
    Eigen::VectorXd limit = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    limit[kCalMountPitch] = limit[kCalMountHeading] = opt.weak_mount_std_deg;
    limit.segment<3>(kCalLever).setConstant(opt.weak_lever_arm_std);
    limit[kCalRadius] = opt.weak_radius_std * nominal_radius;
    for (int i = 0; i < n; ++i) {
      if (flagged[static_cast<std::size_t>(i)] || !(res->std[i] > limit[i])) continue;
      res->weakly_determined.push_back(res->names[static_cast<std::size_t>(i)]);
    }
  }
  if (static_cast<int>(res->unobservable.size()) >= kCalInstallationSize) {
    throw InputError(run.config_path, "",
                     "nothing observable: the data's information on every calibration parameter "
                     "is below " + std::to_string(opt.unobservable_ratio) +
                         " x the prior's (a stand-still or too short recording?)");
  }
  if (!with_reference) {
    std::ostringstream os;
    os.precision(3);
    os << "self-calibration (no reference): the radius is seen only through the "
          "accelerometers' integrated velocity (weak: its std here is "
       << 100.0 * res->std[kCalRadius] / res->value[kCalRadius]
       << " %), calibrate it with a reference's distance; the lever-arm component along the "
          "axle is not seen by a spin about the axle; ";
    res->notes += os.str();
  }
}

}  // namespace

namespace {

// Steps 1-6 with the wheel-centre reference, a GNSS reference (step 3g) or
// neither (both null).
CalibrationResult CalibrateWith(const RunConfig& run_in, const frontend::NavigatorFactory& navigator,
                                const SmootherOptions& smoother_options,
                                const CalibrationOptions& opt, const ImuData& imu,
                                const TruthSeries* reference, const GnssReference* gnss,
                                const std::string& reference_file, const BatchProgress& progress) {
  CalibrationResult res;
  res.with_reference = reference != nullptr || gnss != nullptr;
  if (navigator(run_in)->mode() != estimation::Mode::kWheelImu) {
    throw InputError(run_in.config_path, "installation",
                     "the calibration needs a wheel-IMU configuration (installation section)");
  }
  if (gnss != nullptr) {
    res.reference_format = "gnss";
    res.antenna_lever_arm_estimated = gnss->estimate_lever_arm;
    res.antenna_lever_arm_v = gnss->lever_arm_v;
    if (opt.estimate_time_offset) {
      throw InputError(reference_file, "",
                       "the clock offset is not estimated against a GNSS reference (its times "
                       "must be on the IMU clock)");
    }
  }
  // Steps 1 and 3g: a GNSS reference's span and first metres are those of its fixes.
  const TruthSeries* span = gnss != nullptr ? &gnss->track : reference;
  const RunConfig run = CalibrationRunConfig(run_in, opt, imu, span, reference_file, &res);
  const double nominal_radius = run.installation.wheel_radius;
  SmootherOptions so = smoother_options;
  so.covariance = false;  // node marginals not needed
  // The calibration adds its own factors to the graph it built: one graph,
  // on the navigator's decisions (smoother.decisions own would rebuild it).
  so.decisions = Decisions::kShared;
  BatchSmoother smoother(run, navigator, so);
  smoother.SetProgress(progress);
  std::vector<calibration_internal::GnssEpoch> gnss_epochs;
  if (gnss != nullptr) smoother.AddSource(RecordingGnssSource(*gnss, opt, &gnss_epochs));
  CalibrationGraph graph;
  BuildCalibrationGraph(opt, res.guess, imu, &smoother, &graph);  // step 2
  res.nodes = smoother.mutable_nodes().size();
  if (reference != nullptr) {
    AddReference(run, opt, imu, *reference, reference_file, &smoother, &graph, &res);  // step 3
  } else if (gnss != nullptr) {
    AddGnssReference(run, opt, *gnss, gnss_epochs, reference_file, &smoother, &graph, &res);
  }
  SolveCalibration(&smoother, &res);  // step 4
  const bool with_td = reference != nullptr && opt.estimate_time_offset;
  HacResult hac;
  const Eigen::MatrixXd C = CalibrationCovariance(run, smoother_options, opt, with_td, &smoother,
                                                  &graph, &hac, &res);  // step 4
  FillEstimates(run, nominal_radius, with_td, graph, C, hac.model, &res);
  ObservabilityVerdicts(run, opt, nominal_radius, res.with_reference, C, &res);  // steps 5, 6
  return res;
}

}  // namespace

CalibrationResult Calibrate(const RunConfig& run_in, const frontend::NavigatorFactory& navigator,
                            const SmootherOptions& smoother_options,
                            const CalibrationOptions& opt, const ImuData& imu,
                            const TruthSeries* reference, const std::string& reference_file,
                            const BatchProgress& progress) {
  CalibrationResult res = CalibrateWith(run_in, navigator, smoother_options, opt, imu, reference,
                                        nullptr, reference_file, progress);
  if (reference != nullptr) res.reference_format = "wheel_centre";
  return res;
}

CalibrationResult Calibrate(const RunConfig& run_in, const frontend::NavigatorFactory& navigator,
                            const SmootherOptions& smoother_options,
                            const CalibrationOptions& opt, const ImuData& imu,
                            const GnssReference& gnss, const std::string& reference_file,
                            const BatchProgress& progress) {
  if (gnss.source == nullptr) throw std::invalid_argument("Calibrate: GnssReference without a source");
  return CalibrateWith(run_in, navigator, smoother_options, opt, imu, nullptr, &gnss,
                       reference_file, progress);
}

}  // namespace smoother
}  // namespace wheelins
