// Step 3 of the calibration (calibration.h): the front end's nodes matched
// to the wheel-centre reference, the check of its axes, its origin, the
// alignment of the nodes (step 3b) and the reference factors. The other
// steps are in calibration.cc.
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration_internal.h"
#include "wheelins/core/error.h"
#include "wheelins/core/rotation.h"
#include "wheelins/factors/cost.h"
#include "wheelins/factors/wheel_centre_position.h"

namespace wheelins {
namespace smoother {
namespace calibration_internal {
namespace {

// The yaw check needs a horizontal extent to mean anything.
constexpr double kMinYawFitExtent = 2.0;  // [m] rms distance from the centroid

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

// Step 3: the nodes matched to the reference, the yaw check of its axes,
// the origin offset and the alignment of the nodes (step 3b), and the
// reference factors (with the clock offset's prior, or the offset held).
void AddReference(const RunConfig& run, const CalibrationOptions& opt, const ImuData& imu,
                  const TruthSeries& reference, const std::string& reference_file,
                  BatchSmoother* smoother, CalibrationGraph* g, CalibrationResult* res) {
  ceres::Problem& P = *smoother->problem();
  std::vector<Node>& nodes = smoother->mutable_nodes();
  InstallationBlocks& blocks = g->blocks;
  std::vector<MatchedNode> matched;
  std::vector<Eigen::Vector2d> run_h, ref_h;
  double path = 0.0;  // [m] the reference's, for the yaw check and the origin
  Eigen::Vector3d start_offset = Eigen::Vector3d::Zero(), sum_offset = Eigen::Vector3d::Zero();
  int start_nodes = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    MatchedNode mn;
    mn.node = i;
    factors::WheelCentrePositionModel& m = mn.model;
    if (!Interpolate(reference, nodes[i].t, &m.p_ref_n, &m.v_ref_n)) continue;
    m.sigma = Vec3::Constant(opt.reference_sigma);
    const NavState nav = nodes[i].Nav();
    mn.wheel_n = nav.p_n + nav.q_n_b.toRotationMatrix() * res->guess.lever_arm_b;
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
  res->reference_nodes = static_cast<int>(matched.size());
  if (res->reference_nodes < opt.min_reference_nodes) {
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
    res->yaw_misfit_deg = yaw * kRadToDeg;
    if (std::abs(res->yaw_misfit_deg) > opt.max_yaw_misfit_deg) {
      std::ostringstream os;
      os.precision(2);
      os << std::fixed << "the reference's horizontal axes are rotated by "
         << res->yaw_misfit_deg << " deg against the run's (fit over the first " << run_h.size()
         << " nodes, " << std::min(path, opt.yaw_fit_distance) << " m; more than " << opt.max_yaw_misfit_deg
         << " deg): the reference must be in local NED axes (north, east, down)";
      throw InputError(reference_file, "", os.str());
    }
  }
  // Step 3b. Aligned: the origin from the start, where the front end has
  // not drifted yet; otherwise (the front end's nodes kept) the mean
  // over every matched node.
  const Vec3 o_start = start_offset / static_cast<double>(start_nodes);
  Eigen::Map<Vec3>{g->origin} =
      opt.align_guess ? o_start : Vec3(sum_offset / static_cast<double>(matched.size()));
  const GuessAlignment a = AlignNodesToReference(matched, o_start, res->guess.lever_arm_b, imu,
                                                 opt, opt.align_guess, &nodes);
  res->guess_alignment = a;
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
    g->reference_blocks.emplace_back(
        mn.node, P.AddResidualBlock(factors::ReferencePositionCost::Create(mn.model, run.installation),
                                    nullptr, n.p_n, n.q_n_b, n.v_n, n.bg, n.sg, blocks.lever_arm_b,
                                    blocks.mount, blocks.radius_scale, g->origin, g->time_offset));
  }
  if (opt.estimate_time_offset) {
    g->calibration_priors.push_back(P.AddResidualBlock(
        BlockPrior<1>::Create(Eigen::Matrix<double, 1, 1>(0.0),
                              Eigen::Matrix<double, 1, 1>(opt.prior_time_offset_std)),
        nullptr, g->time_offset));
  } else {
    P.SetParameterBlockConstant(g->time_offset);
  }
}

}  // namespace calibration_internal
}  // namespace smoother
}  // namespace wheelins
