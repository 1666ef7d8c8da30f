// The several-IMU pieces the vehicle batch and the vehicle window share;
// the maths is in vehicle_ties.h.
#include "wheelins/smoother/vehicle_ties.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <string>

#include "wheelins/core/error.h"

namespace wheelins {
namespace smoother {
namespace {

// The prior on a track width block: (w - w0) / sigma.
struct TrackWidthPrior {
  double w0, sigma;
  template <typename T>
  bool operator()(const T* w, T* r) const {
    r[0] = (w[0] - T(w0)) / T(sigma);
    return true;
  }
};

// A scalar held at or above a bound: Plus(x, delta) = max(lo, x + delta),
// Minus(y, x) = y - x, both Jacobians 1 (the step is that of the free
// scalar, clamped: what Ceres does with a parameter bound, without its
// projected line search).
class LowerBounded : public ceres::Manifold {
 public:
  explicit LowerBounded(double lo) : lo_(lo) {}
  int AmbientSize() const override { return 1; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    x_plus_delta[0] = std::max(lo_, x[0] + delta[0]);
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    y_minus_x[0] = y[0] - x[0];
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    jacobian[0] = 1.0;
    return true;
  }

 private:
  double lo_;
};

}  // namespace

void CheckVehicleChains(const std::vector<VehicleChainSpec>& chains, const SmootherOptions& options,
                        const RigidTieOptions& ties) {
  if (chains.size() < 2) {
    throw InputError(chains.empty() ? std::string() : chains.front().run.config_path, "key imus",
                     "a vehicle run needs at least two IMUs (one IMU: run its own config)");
  }
  if (options.decisions == Decisions::kOwn) {
    throw InputError(chains.front().run.config_path, "key smoother.decisions",
                     "own decisions are not available for a vehicle run (the chains run on their "
                     "front ends' decisions): use shared");
  }
  if (!(ties.position_std > 0.0) || !(ties.axle_std > 0.0) || !(ties.max_lag >= 0.0)) {
    throw InputError(chains.front().run.config_path, "key vehicle",
                     "the rigid tie's std must be > 0 and its max lag >= 0");
  }
  const auto pairs = AxlePairs(chains);
  for (std::size_t i = 0; i < chains.size(); ++i) {
    const bool tied = std::any_of(pairs.begin(), pairs.end(),
                                  [i](const auto& p) { return p.first == i || p.second == i; });
    if (!tied) {
      throw InputError(chains[i].run.config_path, "key imus." + chains[i].name,
                       std::string("IMU '") + chains[i].name + "' is tied to no other IMU (" +
                           (chains[i].steered ? "a steered wheel"
                                              : "no other non-steered wheel on its axle") +
                           "): it would run alone");
    }
  }
}

AxleTie MakeAxleTie(const std::vector<VehicleChainSpec>& chains, std::size_t a, std::size_t b,
                    const RigidTieOptions& ties) {
  AxleTie tie;
  tie.a = a;
  tie.b = b;
  tie.model.d = (chains[b].p_v_wheel - chains[a].p_v_wheel).y();
  tie.model.sigma_p = ties.position_std;
  tie.model.sigma_a = ties.axle_std;
  tie.side = tie.model.d > 0.0 ? 1.0 : -1.0;
  tie.track_width = std::abs(tie.model.d);
  tie.inst_a = &chains[a].run.installation;
  tie.inst_b = &chains[b].run.installation;
  return tie;
}

void AddTrackWidthBlock(ceres::Problem* problem, const AxleTie& tie, const RigidTieOptions& ties,
                        double* track, std::vector<std::unique_ptr<ceres::Manifold>>* bounds) {
  *track = tie.track_width;
  problem->AddParameterBlock(track, 1);
  if (ties.track_width_std > 0.0) {
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<TrackWidthPrior, 1, 1>(
                                  new TrackWidthPrior{tie.track_width, ties.track_width_std}),
                              nullptr, track);
    const double lower = 0.5 * tie.track_width;
    if (bounds != nullptr) {
      bounds->push_back(std::make_unique<LowerBounded>(lower));
      problem->SetManifold(track, bounds->back().get());
    } else {
      problem->SetParameterLowerBound(track, 0, lower);
    }
  } else {
    problem->SetParameterBlockConstant(track);
  }
}

const ceres::CostFunction* AddAxleTie(ceres::Problem* problem, AxleTie tie, Node* x, Node* y,
                                      double* track) {
  tie.model.dt = y->t - x->t;
  ceres::CostFunction* cost =
      factors::RigidAxleTrackCost::Create(tie.model, tie.side, *tie.inst_a, *tie.inst_b);
  problem->AddResidualBlock(cost, nullptr, x->p_n, x->q_n_b, x->v_n, y->p_n, y->q_n_b, y->v_n,
                            track);
  return cost;
}

std::unique_ptr<InstallationBlocks> RadiusScaleBlocks(const std::vector<VehicleChainSpec>& chains,
                                                      std::size_t i, const RigidTieOptions& ties) {
  if (!ties.estimate_radius_ratio || i == 0) return nullptr;
  const WheelInstallation& w = chains[i].run.installation;
  auto blocks = std::make_unique<InstallationBlocks>();
  Eigen::Map<Vec3>(blocks->lever_arm_b) = w.lever_arm_b;
  blocks->mount[factors::kMountPitch] = w.mount_pitch;
  blocks->mount[factors::kMountHeading] = w.mount_heading;
  blocks->radius_scale[0] = 1.0;
  return blocks;
}

void HoldInstallation(ceres::Problem* problem, InstallationBlocks* blocks) {
  if (blocks == nullptr) return;
  // A chain with no wheel factor (yet) has none of the blocks.
  for (double* b : {blocks->lever_arm_b, blocks->mount}) {
    if (problem->HasParameterBlock(b) && !problem->IsParameterBlockConstant(b)) {
      problem->SetParameterBlockConstant(b);
    }
  }
}

std::string VehicleChainLines(const std::vector<VehicleChainSpec>& chains,
                              const std::vector<std::string>& nodes,
                              const std::vector<double>& radius_scale,
                              const std::vector<TieCount>& counts, const RigidTieOptions& ties) {
  std::ostringstream os;
  for (std::size_t i = 0; i < chains.size(); ++i) {
    const VehicleChainSpec& s = chains[i];
    os << "  imu " << s.name << ": " << s.run.config_path << ", wheel centre in v ["
       << s.p_v_wheel.x() << ", " << s.p_v_wheel.y() << ", " << s.p_v_wheel.z() << "] m, "
       << nodes[i] << "; outputs in " << s.name << "/";
    if (ties.estimate_radius_ratio && i > 0) {
      os << "; wheel radius scale against " << chains[0].name << " " << std::setprecision(7)
         << radius_scale[i] << std::setprecision(6) << " (estimated)";
    }
    os << "\n";
  }
  for (const TieCount& t : counts) {
    os << "  rigid axle " << chains[t.a].name << " - " << chains[t.b].name << ": " << t.ties
       << " ties (" << t.untied << " nodes of " << chains[t.a].name << " with no node of "
       << chains[t.b].name << " within " << ties.max_lag << " s; largest lag " << t.max_lag
       << " s), std " << ties.position_std << " m, " << ties.axle_std * kRadToDeg
       << " deg; track width " << t.track_width << " m configured, " << std::setprecision(5)
       << *t.estimated_track << std::setprecision(6) << " m "
       << (ties.track_width_std > 0.0
               ? "estimated (prior std " + std::to_string(ties.track_width_std) + " m)"
               : "held")
       << "\n";
  }
  return os.str();
}

}  // namespace smoother
}  // namespace wheelins
