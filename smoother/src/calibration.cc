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

#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"
#include "wheelins/core/rotation.h"
#include "wheelins/factors/cost.h"
#include "wheelins/factors/wheel_centre_position.h"
#include "wheelins/importers/wheel_geometry.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/hac_covariance.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kDegToRad = M_PI / 180.0;
// The yaw check needs a horizontal extent to mean anything.
constexpr double kMinYawFitExtent = 2.0;  // [m] rms distance from the centroid
constexpr char kTruthMagic[] = "# wheelins-truth";
// A speed window shorter than any sample interval: the EKF takes the latest
// sample (docs/config.md, updates.speed_window).
constexpr double kLatestSampleWindow = 1e-9;  // [s]

// Prior (x - x0) / sigma on an N-vector block.
template <int N>
struct BlockPrior {
  Eigen::Matrix<double, N, 1> x0, sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (x[i] - T(x0[i])) / T(sigma[i]);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Matrix<double, N, 1>& x0,
                                     const Eigen::Matrix<double, N, 1>& sigma) {
    auto* p = new BlockPrior;
    p->x0 = x0;
    p->sigma = sigma;
    return new ceres::AutoDiffCostFunction<BlockPrior, N, N>(p);
  }
};

// Linear interpolation of the reference at t (false outside its span).
bool Interpolate(const TruthSeries& ref, double t, Vec3* p, Vec3* v) {
  if (ref.empty() || t < ref.front().t || t > ref.back().t) return false;
  auto it = std::lower_bound(ref.begin(), ref.end(), t,
                             [](const TruthRecord& a, double x) { return a.t < x; });
  if (it == ref.begin()) {
    *p = it->p_wheel_n;
    *v = it->v_wheel_n;
    return true;
  }
  const TruthRecord& b = *it;
  const TruthRecord& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  *p = (1.0 - w) * a.p_wheel_n + w * b.p_wheel_n;
  *v = (1.0 - w) * a.v_wheel_n + w * b.v_wheel_n;
  return true;
}

std::string Span(double a, double b) {
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "[" << a << ", " << b << "] s";
  return os.str();
}

WheelInstallation ClosedFormGuess(const RunConfig& run, const ImuData& imu, std::string* notes) {
  WheelInstallation g = run.installation;
  importers::AxleEstimate axle;
  axle.C_w0_b = g.C_w0_b;
  axle.axle_b = g.C_w0_b.transpose() * Vec3::UnitX();
  axle.direction = g.axle;
  const importers::ImuStandstill still = importers::ImuStandstillAtStart(imu.samples);
  const importers::MountEstimate mount =
      importers::EstimateMountAngles(imu.samples, axle, still.found ? still.end : 0.0);
  if (!mount.valid) {
    throw InputError(imu.file, "",
                     "nothing observable: the wheel spins faster than 5 rad/s in only " +
                         std::to_string(mount.samples) + " samples (at least " +
                         std::to_string(importers::kMinMountSamples) +
                         " needed; a stand-still recording?), so neither the mounting angles, "
                         "the lever arm nor the radius can be calibrated");
  }
  g.mount_pitch = mount.mount_pitch;
  g.mount_heading = mount.mount_heading;
  const importers::LeverArmEstimate lever = importers::EstimateLeverArm(imu.samples, g.axle_b());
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

// One node matched with the reference (step 3).
struct MatchedNode {
  std::size_t node = 0;
  factors::WheelCentrePositionModel model;  // p_ref_n, v_ref_n at the node's time
  Vec3 wheel_n = Vec3::Zero();              // the front end's wheel centre (before step 3b)
};

// 2-D Procrustes yaw [rad] that turns the centred points a onto b (NED:
// positive from north towards east, i.e. about down), and the rms extent of
// a about its centroid [m].
double ProcrustesYaw(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                     std::size_t from, std::size_t to, double* extent) {
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (std::size_t k = from; k < to; ++k) {
    ca += a[k];
    cb += b[k];
  }
  const double count = static_cast<double>(to - from);
  ca /= count;
  cb /= count;
  double s_dot = 0.0, s_cross = 0.0, spread = 0.0;
  for (std::size_t k = from; k < to; ++k) {
    const Eigen::Vector2d u = a[k] - ca, w = b[k] - cb;
    s_dot += u.dot(w);
    s_cross += u.x() * w.y() - u.y() * w.x();
    spread += u.squaredNorm();
  }
  *extent = std::sqrt(spread / count);
  return std::atan2(s_cross, s_dot);
}

// Step 3b (calibration.h): the front end's horizontal drift against the
// reference, then (apply) every node moved onto the reference. `origin`:
// o^n (reference = wheel centre + o^n). Matched nodes: attitude turned about
// the down axis by the local heading error, position and velocity those of
// the reference's wheel centre through the guessed lever arm. Nodes outside
// the reference's span: moved rigidly with the nearest matched node.
GuessAlignment AlignNodesToReference(const std::vector<MatchedNode>& matched, const Vec3& origin,
                                     const Vec3& lever_arm_b, const ImuData& imu,
                                     const CalibrationOptions& opt, bool apply,
                                     std::vector<Node>* nodes) {
  GuessAlignment g;
  const std::size_t m = matched.size();
  std::vector<Eigen::Vector2d> run_h(m), ref_h(m);
  std::vector<double> s(m, 0.0);  // the reference's path length [m]
  for (std::size_t k = 0; k < m; ++k) {
    run_h[k] = matched[k].wheel_n.head<2>();
    ref_h[k] = matched[k].model.p_ref_n.head<2>();
    if (k > 0) s[k] = s[k - 1] + (ref_h[k] - ref_h[k - 1]).norm();
    g.max_error_m = std::max(g.max_error_m, (run_h[k] + origin.head<2>() - ref_h[k]).norm());
  }
  g.distance_m = m > 0 ? s.back() : 0.0;
  g.drift = g.distance_m > 0.0 ? g.max_error_m / g.distance_m : 0.0;
  if (!apply || m == 0) return g;
  // Local heading error: the turn from the front end's wheel-centre
  // velocity onto the reference's at the same node, averaged (weighted by
  // the product of the speeds) over the nodes within heading_fit_distance / 2
  // of the reference's path; NaN where the reference moves less than
  // kMinYawFitExtent in that window (stand-still). Velocities, not position
  // steps: the front end's updates move its positions across the track (on
  // car-track3 a fit of the position steps turned nodes by up to 5.3 deg
  // where the velocities give 0.7 deg).
  std::vector<double> yaw(m, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> c_dot(m, 0.0), c_cross(m, 0.0);  // cumulative over steps 1..k
  std::vector<Node>& n = *nodes;
  const auto omega_b = [&](const Node& node) {
    return Vec3(imu.samples[std::min(node.sample, imu.samples.size() - 1)].gyro -
                Eigen::Map<const Vec3>(node.bg));
  };
  for (std::size_t k = 1; k < m; ++k) {
    const Node& node = n[matched[k].node];
    const NavState nav = node.Nav();
    const Vec3 v_wheel = nav.v_n + nav.C_n_b() * omega_b(node).cross(lever_arm_b);
    const Eigen::Vector2d u = v_wheel.head<2>(), w = matched[k].model.v_ref_n.head<2>();
    c_dot[k] = c_dot[k - 1] + u.dot(w);
    c_cross[k] = c_cross[k - 1] + u.x() * w.y() - u.y() * w.x();
  }
  const double half = 0.5 * opt.heading_fit_distance;
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < m; ++k) {
    while (s[lo] < s[k] - half) ++lo;
    while (hi + 1 < m && s[hi + 1] <= s[k] + half) ++hi;
    // Steps lo+1..hi.
    if (s[hi] - s[lo] >= kMinYawFitExtent) {
      yaw[k] = std::atan2(c_cross[hi] - c_cross[lo], c_dot[hi] - c_dot[lo]);
    }
  }
  // Unwrapped, and filled in between by linear interpolation (constant
  // beyond the first and last fitted node).
  std::vector<std::size_t> fitted;
  for (std::size_t k = 0; k < m; ++k) {
    if (std::isnan(yaw[k])) continue;
    if (!fitted.empty()) {
      const double prev = yaw[fitted.back()];
      while (yaw[k] - prev > M_PI) yaw[k] -= 2.0 * M_PI;
      while (yaw[k] - prev < -M_PI) yaw[k] += 2.0 * M_PI;
    }
    fitted.push_back(k);
  }
  if (fitted.empty()) {
    std::fill(yaw.begin(), yaw.end(), 0.0);  // no extent anywhere: positions only
  } else {
    for (std::size_t k = 0; k < m; ++k) {
      const auto next = std::lower_bound(fitted.begin(), fitted.end(), k);
      if (next == fitted.end()) {
        yaw[k] = yaw[fitted.back()];
      } else if (*next == k) {
        continue;
      } else if (next == fitted.begin()) {
        yaw[k] = yaw[*next];
      } else {
        const std::size_t a = *(next - 1), b = *next;
        const double w = (s[k] - s[a]) / std::max(s[b] - s[a], 1e-12);
        yaw[k] = (1.0 - w) * yaw[a] + w * yaw[b];
      }
    }
  }
  // The nodes: matched ones onto the reference, the others rigidly with the
  // nearest matched node (the reference's span is one interval of nodes).
  const std::size_t first = matched.front().node, last = matched.back().node;
  const Node first_before = n[first], last_before = n[last];
  for (std::size_t k = 0; k < m; ++k) {
    Node& node = n[matched[k].node];
    const Mat3 R = Rz(yaw[k]);
    const Mat3 C = R * node.Nav().C_n_b();
    Eigen::Map<Vec3>{node.p_n} = matched[k].model.p_ref_n - origin - C * lever_arm_b;
    Eigen::Map<Vec3>{node.v_n} = matched[k].model.v_ref_n - C * omega_b(node).cross(lever_arm_b);
    Eigen::Map<Eigen::Vector4d>{node.q_n_b} = Quat(C).normalized().coeffs();
    g.max_heading_correction = std::max(g.max_heading_correction, std::abs(yaw[k]));
    ++g.aligned;
  }
  const auto rigid = [&](const Node& before, const Node& after, double yaw_rad, Node* node) {
    const Mat3 R = Rz(yaw_rad);
    const Vec3 p = Eigen::Map<const Vec3>(node->p_n), p0 = Eigen::Map<const Vec3>(before.p_n);
    Eigen::Map<Vec3>{node->p_n} = Eigen::Map<const Vec3>(after.p_n) + R * (p - p0);
    Eigen::Map<Vec3>{node->v_n} = R * Eigen::Map<const Vec3>(node->v_n);
    Eigen::Map<Eigen::Vector4d>{node->q_n_b} =
        Quat(R * node->Nav().C_n_b()).normalized().coeffs();
    ++g.aligned;
  };
  for (std::size_t i = 0; i < first; ++i) rigid(first_before, n[first], yaw.front(), &n[i]);
  for (std::size_t i = last + 1; i < n.size(); ++i) rigid(last_before, n[last], yaw.back(), &n[i]);
  return g;
}

}  // namespace

CalibrationOptions ReadCalibrationOptions(const ConfigReader& c) {
  constexpr double kMaxBandwidth = 1.0e6;  // [s]
  CalibrationOptions o;
  o.covariance = c.Choice("covariance", "hac", {"hac", "white"}) == "hac" ? CovarianceModel::kHac
                                                                            : CovarianceModel::kWhite;
  o.hac_bandwidth_s = c.Number("hac_bandwidth", o.hac_bandwidth_s, 0.0, kMaxBandwidth);
  o.speed_window_s = c.Number("speed_window", o.speed_window_s, 0.0, kMaxBandwidth);
  const std::string plane = c.Choice("speed_in_wheel_plane", "auto", {"auto", "true", "false"});
  o.speed_in_wheel_plane = plane == "auto" ? WheelPlaneSpeed::kAuto
                                           : (plane == "true" ? WheelPlaneSpeed::kOn : WheelPlaneSpeed::kOff);
  constexpr double kMaxNonorthogonality = 10.0;  // [deg]
  o.weak_lever_arm_std = c.Number("weak_lever_arm_std", o.weak_lever_arm_std, 0.0, 1.0);
  o.weak_mount_std_deg = c.Number("weak_mount_std", o.weak_mount_std_deg, 0.0, 90.0);
  o.weak_radius_std = c.Number("weak_radius_std", o.weak_radius_std, 0.0, 1.0);
  o.gyro_nonorthogonality_deg = c.Number("gyro_nonorthogonality", o.gyro_nonorthogonality_deg,
                                         0.0, kMaxNonorthogonality);
  return o;
}

TruthSeries ReadWheelCentreReference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the reference file");
  std::string first;
  std::getline(in, first);
  if (first.rfind(kTruthMagic, 0) == 0) {
    const TruthDescription d = ReadTruthDescription(path);
    if (d.point != TruthDescription().point) {
      throw InputError(path, "line '# point: " + d.point + "'",
                       "the reference must be the wheel centre's trajectory, this truth file holds "
                       "the " + d.point + " (its offset from the wheel would be taken into the "
                       "lever arm)");
    }
    return ReadTruth(path);
  }
  const Trajectory tum = ReadTrajectory(path, TrajectoryFormat::kTum);
  if (tum.size() < 2) throw InputError(path, "", "the TUM reference has fewer than 2 rows");
  TruthSeries out(tum.size());
  for (std::size_t i = 0; i < tum.size(); ++i) {
    out[i].t = tum[i].t;
    out[i].p_wheel_n = tum[i].p_n;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, out.size() - 1);
    out[i].v_wheel_n = (out[b].p_wheel_n - out[a].p_wheel_n) / (out[b].t - out[a].t);
  }
  return out;
}

CalibrationResult Calibrate(const RunConfig& run_in, const ekf::EkfOptions& ekf_options,
                            const SmootherOptions& smoother_options,
                            const CalibrationOptions& opt, const ImuData& imu,
                            const TruthSeries* reference, const std::string& reference_file,
                            const BatchProgress& progress) {
  CalibrationResult res;
  res.with_reference = reference != nullptr;
  if (ekf::ResolveMode(ekf_options, run_in) != ekf::Mode::kWheelImu) {
    throw InputError(run_in.config_path, "installation",
                     "the calibration needs a wheel-IMU configuration (installation section)");
  }
  // Step 1.
  RunConfig run = run_in;
  // The factors' rotation from the latest gyro sample, not a window average
  // (calibration.h step 2).
  run.speed_window = opt.speed_window_s > 0.0 ? opt.speed_window_s : kLatestSampleWindow;
  // The wheel-plane speed needs the vertical velocity, which only a
  // reference determines (step 2).
  run.wheel_speed_in_wheel_plane = opt.speed_in_wheel_plane == WheelPlaneSpeed::kAuto
                                       ? reference != nullptr
                                       : opt.speed_in_wheel_plane == WheelPlaneSpeed::kOn;
  res.guess = opt.closed_form_guess ? ClosedFormGuess(run_in, imu, &res.notes) : run_in.installation;
  run.installation = res.guess;
  const double nominal_radius = run.installation.wheel_radius;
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
  LOG(INFO) << "calibration: guess mount pitch " << res.guess.mount_pitch * kRadToDeg
            << " deg, heading " << res.guess.mount_heading * kRadToDeg << " deg, lever arm "
            << res.guess.lever_arm_b.transpose() << " m; building the batch graph";
  // A config without an initial heading leaves the run's yaw arbitrary:
  // take the vehicle heading from the reference's first metres. The yaw
  // check below then cannot tell a rotated reference (noted).
  if (reference != nullptr && !run.initial.attitude_rpy && !run.initial.vehicle_heading) {
    const importers::HeadingEstimate h = importers::InitialHeading(*reference);
    if (h.found) {
      run.initial.vehicle_heading = h.heading;
      res.notes += "the config has no initial heading: it was taken from the reference's first "
                   "metres, so the NED check of the reference's axes is not possible; ";
    }
  }
  // Step 2.
  SmootherOptions so = smoother_options;
  so.covariance = false;  // node marginals not needed
  BatchSmoother smoother(run, ekf_options, so);
  smoother.SetProgress(progress);
  InstallationBlocks blocks;
  Eigen::Map<Vec3>(blocks.lever_arm_b) = res.guess.lever_arm_b;
  blocks.mount[factors::kMountPitch] = res.guess.mount_pitch;
  blocks.mount[factors::kMountHeading] = res.guess.mount_heading;
  blocks.radius_scale[0] = 1.0;
  smoother.SetInstallationBlocks(&blocks);
  smoother.Build(imu);
  ceres::Problem& P = *smoother.problem();
  std::vector<Node>& nodes = smoother.mutable_nodes();
  res.nodes = nodes.size();
  std::vector<ceres::ResidualBlockId> calibration_priors;
  calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<3>::Create(res.guess.lever_arm_b, Vec3::Constant(opt.prior_lever_arm_std)),
      nullptr, blocks.lever_arm_b));
  calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<2>::Create(Eigen::Vector2d(res.guess.mount_pitch, res.guess.mount_heading),
                            Eigen::Vector2d::Constant(opt.prior_mount_std_deg * kDegToRad)),
      nullptr, blocks.mount));
  calibration_priors.push_back(P.AddResidualBlock(
      BlockPrior<1>::Create(Eigen::Matrix<double, 1, 1>(1.0),
                            Eigen::Matrix<double, 1, 1>(opt.prior_radius_scale_std)),
      nullptr, blocks.radius_scale));
  std::vector<std::pair<std::size_t, ceres::ResidualBlockId>> reference_blocks;
  // Step 3.
  double origin[3] = {0, 0, 0};
  double time_offset[1] = {0.0};
  if (reference != nullptr) {
    std::vector<MatchedNode> matched;
    std::vector<Eigen::Vector2d> run_h, ref_h;
    double path = 0.0;  // [m] the reference's, for the yaw check and the origin
    Eigen::Vector3d start_offset = Eigen::Vector3d::Zero(), sum_offset = Eigen::Vector3d::Zero();
    int start_nodes = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      MatchedNode mn;
      mn.node = i;
      factors::WheelCentrePositionModel& m = mn.model;
      if (!Interpolate(*reference, nodes[i].t, &m.p_ref_n, &m.v_ref_n)) continue;
      m.sigma = Vec3::Constant(opt.reference_sigma);
      const NavState nav = nodes[i].Nav();
      mn.wheel_n = nav.p_n + nav.q_n_b.toRotationMatrix() * res.guess.lever_arm_b;
      if (!ref_h.empty()) path += (m.p_ref_n.head<2>() - ref_h.back()).norm();
      // The initial run drifts in heading: the yaw check uses its start.
      if (path <= opt.yaw_fit_distance) {
        run_h.push_back(mn.wheel_n.head<2>());
        ref_h.push_back(m.p_ref_n.head<2>());
      }
      // ... and so does the origin offset (step 3b).
      sum_offset += m.p_ref_n - mn.wheel_n;
      if (path <= opt.origin_fit_distance) {
        start_offset += m.p_ref_n - mn.wheel_n;
        ++start_nodes;
      }
      matched.push_back(mn);
    }
    res.reference_nodes = static_cast<int>(matched.size());
    if (res.reference_nodes < opt.min_reference_nodes) {
      throw InputError(reference_file, "",
                       "the reference covers only " + std::to_string(matched.size()) +
                           " of the " + std::to_string(nodes.size()) + " nodes (at least " +
                           std::to_string(opt.min_reference_nodes) + " needed): it does not overlap "
                           "the IMU data " + Span(nodes.front().t, nodes.back().t));
    }
    // Yaw between the initial run and the reference (2-D Procrustes).
    double spread = 0.0;
    const double yaw = ProcrustesYaw(run_h, ref_h, 0, run_h.size(), &spread);
    if (spread >= kMinYawFitExtent) {
      res.yaw_misfit_deg = yaw * kRadToDeg;
      if (std::abs(res.yaw_misfit_deg) > opt.max_yaw_misfit_deg) {
        std::ostringstream os;
        os.precision(2);
        os << std::fixed << "the reference's horizontal axes are rotated by "
           << res.yaw_misfit_deg << " deg against the run's (fit over the first " << run_h.size()
           << " nodes, " << std::min(path, opt.yaw_fit_distance) << " m; more than " << opt.max_yaw_misfit_deg
           << " deg): the reference must be in local NED axes (north, east, down)";
        throw InputError(reference_file, "", os.str());
      }
    }
    // Step 3b. Aligned: the origin from the start, where the front end has
    // not drifted yet; otherwise (the front end's nodes kept) the mean
    // over every matched node.
    const Vec3 o_start = start_offset / static_cast<double>(start_nodes);
    Eigen::Map<Vec3>{origin} =
        opt.align_guess ? o_start : Vec3(sum_offset / static_cast<double>(matched.size()));
    const GuessAlignment a = AlignNodesToReference(matched, o_start, res.guess.lever_arm_b, imu,
                                                   opt, opt.align_guess, &nodes);
    res.guess_alignment = a;
    LOG(INFO) << "calibration: the front end drifted " << 100.0 * a.drift << " % of the "
              << a.distance_m << " m of the reference (largest horizontal error " << a.max_error_m
              << " m)"
              << (opt.align_guess ? "; " + std::to_string(a.aligned) +
                                        " nodes aligned to the reference (largest heading "
                                        "correction " +
                                        std::to_string(a.max_heading_correction * kRadToDeg) + " deg)"
                                  : std::string("; nodes not aligned"));
    for (const MatchedNode& mn : matched) {
      Node& n = nodes[mn.node];
      reference_blocks.emplace_back(
          mn.node, P.AddResidualBlock(factors::ReferencePositionCost::Create(mn.model, run.installation),
                                      nullptr, n.p_n, n.q_n_b, n.v_n, n.bg, n.sg, blocks.lever_arm_b,
                                      blocks.mount, blocks.radius_scale, origin, time_offset));
    }
    if (opt.estimate_time_offset) {
      calibration_priors.push_back(P.AddResidualBlock(
          BlockPrior<1>::Create(Eigen::Matrix<double, 1, 1>(0.0),
                                Eigen::Matrix<double, 1, 1>(opt.prior_time_offset_std)),
          nullptr, time_offset));
    } else {
      P.SetParameterBlockConstant(time_offset);
    }
  }
  // Step 4.
  LOG(INFO) << "calibration: solving " << nodes.size() << " nodes ("
            << res.reference_nodes << " with the reference)";
  const SolveReport& report = smoother.Solve();
  LOG(INFO) << "calibration: " << report.brief << "; covariance of the calibration blocks";
  res.initial_cost = report.initial_cost;
  res.final_cost = report.final_cost;
  res.solve_seconds = report.solve_seconds;
  res.iterations = report.iterations;
  res.termination = report.termination;
  const auto t_cov = std::chrono::steady_clock::now();
  const bool with_td = reference != nullptr && opt.estimate_time_offset;
  const int n = kCalInstallationSize + (with_td ? 1 : 0);
  std::vector<double*> cov_blocks = {blocks.mount, blocks.lever_arm_b, blocks.radius_scale};
  if (with_td) cov_blocks.push_back(time_offset);
  std::vector<EpochResidualBlock> tagged;
  for (const BatchSmoother::FactorTag& f : smoother.factor_tags()) {
    tagged.push_back({f.id, f.kind == "prior" ? -1 : static_cast<int>(f.node), f.kind});
  }
  for (ceres::ResidualBlockId id : calibration_priors) tagged.push_back({id, -1, "prior"});
  for (const auto& [node, id] : reference_blocks) tagged.push_back({id, static_cast<int>(node), "reference"});
  HacOptions ho;
  ho.threads = smoother_options.threads;
  ho.bandwidth = opt.hac_bandwidth_s / run.update_interval;
  HacResult hac;
  try {
    hac = ComputeHacCovariance(&P, cov_blocks, tagged, nodes.size(), ho);
  } catch (const std::runtime_error& e) {
    throw InputError(run.config_path, "",
                     std::string("the covariance of the calibration blocks cannot be computed (") +
                         e.what() + "; the information is rank deficient at the solution)");
  }
  res.covariance_model = opt.covariance == CovarianceModel::kHac ? "hac" : "white";
  res.hac_bandwidth_s = hac.bandwidth * run.update_interval;
  res.residual_kinds = hac.kinds;
  Eigen::MatrixXd C = opt.covariance == CovarianceModel::kHac ? hac.hac : hac.model;
  // The gyro's axis non-orthogonality tilts the spin axis it measures: a
  // mount error the data cannot tell from the mount (step 4).
  const double s_n = opt.gyro_nonorthogonality_deg * kDegToRad;
  C(kCalMountPitch, kCalMountPitch) += s_n * s_n;
  C(kCalMountHeading, kCalMountHeading) += s_n * s_n;
  res.covariance_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_cov).count();
  // Units: rad -> deg, scale -> radius [m].
  Eigen::VectorXd unit = Eigen::VectorXd::Ones(n);
  unit[kCalMountPitch] = unit[kCalMountHeading] = kRadToDeg;
  unit[kCalRadius] = nominal_radius;
  res.names = {"mount_pitch_deg", "mount_heading_deg", "lever_arm_m[0]", "lever_arm_m[1]",
               "lever_arm_m[2]", "radius_m"};
  if (with_td) res.names.push_back("time_offset_s");
  res.value.resize(n);
  res.value << blocks.mount[factors::kMountPitch], blocks.mount[factors::kMountHeading],
      blocks.lever_arm_b[0], blocks.lever_arm_b[1], blocks.lever_arm_b[2], blocks.radius_scale[0],
      Eigen::VectorXd::Constant(n - kCalInstallationSize, time_offset[0]);
  res.value = res.value.cwiseProduct(unit);
  res.std = C.diagonal().cwiseMax(0.0).cwiseSqrt().cwiseProduct(unit);
  res.std_white = hac.model.diagonal().cwiseMax(0.0).cwiseSqrt().cwiseProduct(unit);
  const Eigen::VectorXd sd = C.diagonal().cwiseMax(1e-300).cwiseSqrt();
  res.correlation = sd.cwiseInverse().asDiagonal() * C * sd.cwiseInverse().asDiagonal();
  res.installation = run.installation;
  res.installation.lever_arm_b = Eigen::Map<const Vec3>(blocks.lever_arm_b);
  res.installation.mount_pitch = blocks.mount[factors::kMountPitch];
  res.installation.mount_heading = blocks.mount[factors::kMountHeading];
  res.installation.wheel_radius = blocks.radius_scale[0] * nominal_radius;
  res.time_offset = time_offset[0];
  res.origin_offset = Eigen::Map<const Vec3>(origin);
  // Step 5 (internal units).
  Eigen::VectorXd prior_sd(n);
  prior_sd << opt.prior_mount_std_deg * kDegToRad, opt.prior_mount_std_deg * kDegToRad,
      Vec3::Constant(opt.prior_lever_arm_std), opt.prior_radius_scale_std,
      Eigen::VectorXd::Constant(n - kCalInstallationSize, opt.prior_time_offset_std);
  const Eigen::MatrixXd I = (0.5 * (C + C.transpose())).inverse();
  const Eigen::MatrixXd D = I - Eigen::MatrixXd(prior_sd.cwiseInverse().cwiseAbs2().asDiagonal());
  const Eigen::MatrixXd W = prior_sd.asDiagonal() * D * prior_sd.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (W + W.transpose()));
  res.information_eigenvalues = eig.eigenvalues();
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
    if (flagged[static_cast<std::size_t>(i)]) res.unobservable.push_back(res.names[static_cast<std::size_t>(i)]);
  }
  // Weakly determined (step 6): observable, but the honest std exceeds the
  // accuracy threshold.
  {
    Eigen::VectorXd limit = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    limit[kCalMountPitch] = limit[kCalMountHeading] = opt.weak_mount_std_deg;
    limit.segment<3>(kCalLever).setConstant(opt.weak_lever_arm_std);
    limit[kCalRadius] = opt.weak_radius_std * nominal_radius;
    for (int i = 0; i < n; ++i) {
      if (flagged[static_cast<std::size_t>(i)] || !(res.std[i] > limit[i])) continue;
      res.weakly_determined.push_back(res.names[static_cast<std::size_t>(i)]);
    }
  }
  if (static_cast<int>(res.unobservable.size()) >= kCalInstallationSize) {
    throw InputError(run.config_path, "",
                     "nothing observable: the data's information on every calibration parameter "
                     "is below " + std::to_string(opt.unobservable_ratio) +
                         " x the prior's (a stand-still or too short recording?)");
  }
  if (reference == nullptr) {
    std::ostringstream os;
    os.precision(3);
    os << "self-calibration (no reference): the radius is seen only through the "
          "accelerometers' integrated velocity (weak: its std here is "
       << 100.0 * res.std[kCalRadius] / res.value[kCalRadius]
       << " %), calibrate it with a reference's distance; the lever-arm component along the "
          "axle is not seen by a spin about the axle; ";
    res.notes += os.str();
  }
  return res;
}

namespace {
void JsonArray(std::ostringstream& os, const Eigen::VectorXd& v, int from, int count) {
  os << "[";
  for (int i = 0; i < count; ++i) os << (i ? ", " : "") << v[from + i];
  os << "]";
}
// ["a", "b"] (the names are plain identifiers, nothing to escape).
void JsonStrings(std::ostringstream& os, const std::vector<std::string>& v) {
  os << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << "\"" << v[i] << "\"";
  os << "]";
}
}  // namespace

std::string CalibrationJson(const CalibrationResult& r) {
  std::ostringstream os;
  os.precision(10);
  const int n = static_cast<int>(r.names.size());
  os << "{\n";
  const auto scalar = [&](const char* name, int i) {
    os << "  \"" << name << "\": " << r.value[i] << ",\n";
    os << "  \"" << name << "_std\": " << r.std[i] << ",\n";
  };
  scalar("mount_pitch_deg", kCalMountPitch);
  scalar("mount_heading_deg", kCalMountHeading);
  os << "  \"lever_arm_m\": ";
  JsonArray(os, r.value, kCalLever, 3);
  os << ",\n  \"lever_arm_m_std\": ";
  JsonArray(os, r.std, kCalLever, 3);
  os << ",\n";
  scalar("radius_m", kCalRadius);
  if (n > kCalTimeOffset) scalar("time_offset_s", kCalTimeOffset);
  os << "  \"std_white\": ";
  JsonArray(os, r.std_white, 0, static_cast<int>(r.std_white.size()));
  os << ",\n  \"covariance\": \"" << r.covariance_model << "\",\n";
  os << "  \"hac_bandwidth_s\": " << r.hac_bandwidth_s << ",\n";
  os << "  \"residuals\": {";
  for (std::size_t i = 0; i < r.residual_kinds.size(); ++i) {
    const ResidualKindStats& k = r.residual_kinds[i];
    os << (i ? ",\n    " : "\n    ") << "\"" << k.kind << "\": {\"blocks\": " << k.blocks
       << ", \"mean_square\": " << k.mean_square << ", \"dof_fraction\": " << k.dof_fraction
       << ", \"lag1_correlation\": " << k.lag1_correlation << ", \"from_residuals\": "
       << (k.from_residuals ? "true" : "false") << "}";
  }
  os << "},\n";
  os << "  \"parameters\": ";
  JsonStrings(os, r.names);
  os << ",\n  \"correlation\": [";
  for (int i = 0; i < n; ++i) {
    os << (i ? ",\n    " : "\n    ");
    JsonArray(os, r.correlation.row(i).transpose(), 0, n);
  }
  os << "],\n  \"information_eigenvalues\": ";
  JsonArray(os, r.information_eigenvalues, 0, static_cast<int>(r.information_eigenvalues.size()));
  os << ",\n  \"unobservable\": ";
  JsonStrings(os, r.unobservable);
  os << ",\n  \"weakly_determined\": ";
  JsonStrings(os, r.weakly_determined);
  os << ",\n";
  os << "  \"initial_cost\": " << r.initial_cost << ",\n";
  os << "  \"final_cost\": " << r.final_cost << ",\n";
  os << "  \"with_reference\": " << (r.with_reference ? "true" : "false") << ",\n";
  os << "  \"reference_nodes\": " << r.reference_nodes << ",\n";
  os << "  \"yaw_misfit_deg\": " << r.yaw_misfit_deg << ",\n";
  const GuessAlignment& a = r.guess_alignment;
  os << "  \"guess_drift_pct\": " << 100.0 * a.drift << ",\n";
  os << "  \"guess_max_error_m\": " << a.max_error_m << ",\n";
  os << "  \"reference_distance_m\": " << a.distance_m << ",\n";
  os << "  \"aligned_nodes\": " << a.aligned << ",\n";
  os << "  \"max_heading_correction_deg\": " << a.max_heading_correction * kRadToDeg << ",\n";
  os << "  \"origin_offset_m\": [" << r.origin_offset.x() << ", " << r.origin_offset.y() << ", "
     << r.origin_offset.z() << "],\n";
  os << "  \"guess\": {\"mount_pitch_deg\": " << r.guess.mount_pitch * kRadToDeg
     << ", \"mount_heading_deg\": " << r.guess.mount_heading * kRadToDeg
     << ", \"lever_arm_m\": [" << r.guess.lever_arm_b.x() << ", " << r.guess.lever_arm_b.y()
     << ", " << r.guess.lever_arm_b.z() << "], \"radius_m\": " << r.guess.wheel_radius << "},\n";
  os << "  \"nodes\": " << r.nodes << ",\n";
  os << "  \"iterations\": " << r.iterations << ",\n";
  os << "  \"termination\": \"" << r.termination << "\",\n";
  os << "  \"notes\": \"" << r.notes << "\"\n}\n";
  return os.str();
}

void WriteCalibratedConfig(const RunConfig& run, const CalibrationResult& r,
                           const std::string& out_path) {
  YAML::Node root = YAML::LoadFile(run.config_path);
  const WheelInstallation& w = r.installation;
  const auto vec = [](const Vec3& v) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) n.push_back(v[i]);
    n.SetStyle(YAML::EmitterStyle::Flow);
    return n;
  };
  if (run.original_layout) {
    Vec3 misalign(0.0, w.mount_pitch * kRadToDeg, w.mount_heading * kRadToDeg);
    if (root["MisalignAngle"] && root["MisalignAngle"].size() == 3) {
      misalign.x() = root["MisalignAngle"][0].as<double>();
    }
    root["MisalignAngle"] = vec(misalign);
    root["WheelLA"] = vec(w.lever_arm_b);
    root["Wheel_Radius"] = w.wheel_radius;
    root["imupath"] = run.imu.path;
    if (root["outputpath"]) root["outputpath"] = run.output_dir.empty() ? "./" : run.output_dir;
  } else {
    YAML::Node inst = root["installation"];
    inst["mount_pitch"] = w.mount_pitch * kRadToDeg;
    inst["mount_heading"] = w.mount_heading * kRadToDeg;
    inst["lever_arm"] = vec(w.lever_arm_b);
    inst["wheel_radius"] = w.wheel_radius;
    root["imu"]["path"] = run.imu.path;
    if (root["truth"] && root["truth"]["path"]) root["truth"]["path"] = run.truth_path;
    if (root["odometer"] && root["odometer"]["path"]) root["odometer"]["path"] = run.odometer_path;
    if (root["output"] && root["output"]["dir"]) root["output"]["dir"] = run.output_dir;
  }
  // wheelins_run does not know the calibration's own section.
  if (root["calibration"]) root.remove("calibration");
  YAML::Emitter em;
  em.SetDoublePrecision(12);
  em << root;
  WriteTextFile(out_path, "# " + run.config_path + " with the installation from wheelins_calibrate\n" +
                              em.c_str() + "\n");
}

}  // namespace smoother
}  // namespace wheelins
