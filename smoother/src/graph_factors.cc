// Shared pieces of the smoother's factor graph (graph_factors.h).
#include "wheelins/smoother/graph_factors.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/core/rotation.h"
#include "wheelins/factors/cost.h"
#include "wheelins/smoother/gap_factor.h"
#include "wheelins/smoother/imu_error_factor.h"
#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {
// Floor of a prior's variances (NewNodePrior).
constexpr double kPriorVarianceFloor = 1e-18;
// The quaternion tangent of ceres::EigenQuaternionManifold is phi / 2.
constexpr double kPhiPerQuatTangent = 2.0;
}  // namespace

std::string FactorKindName(FactorKind kind, const frontend::MeasurementKind* measurement) {
  switch (kind) {
    case FactorKind::kPrior:
      return "prior";
    case FactorKind::kImu:
      return "IMU";
    case FactorKind::kImuGap:
      return "IMU gap";
    case FactorKind::kGyroBiasProcess:
      return "gyro-bias process";
    case FactorKind::kAccelBiasProcess:
      return "accel-bias process";
    case FactorKind::kGyroScaleProcess:
      return "gyro-scale process";
    case FactorKind::kAccelScaleProcess:
      return "accel-scale process";
    case FactorKind::kMeasurement:
      break;
  }
  return measurement != nullptr ? measurement->name : std::string("measurement");
}

const NodeBlock kNodeBlocks[kNodeBlockCount] = {
    {"p_n", 3, factors::kPos, 1.0}, {"q_n_b", 4, factors::kAtt, kPhiPerQuatTangent},
    {"v_n", 3, factors::kVel, 1.0}, {"bg", 3, factors::kBg, 1.0},
    {"ba", 3, factors::kBa, 1.0},   {"sg", 3, factors::kSg, 1.0},
    {"sa", 3, factors::kSa, 1.0}};

std::array<double*, kNodeBlockCount> NodeBlocks(Node* n) {
  return {n->p_n, n->q_n_b, n->v_n, n->bg, n->ba, n->sg, n->sa};
}

int NodeBlockIndex(const Node& n, const double* block) {
  const std::array<double*, kNodeBlockCount> blocks = NodeBlocks(const_cast<Node*>(&n));
  for (int k = 0; k < kNodeBlockCount; ++k) {
    if (blocks[static_cast<std::size_t>(k)] == block) return k;
  }
  return -1;
}

ceres::CostFunction* NewNodePrior(const NavState& nav, const ImuErrors& errors,
                                  const frontend::ErrorCovariance& P, int dim,
                                  const std::string& file, const std::string& where,
                                  const std::string& what,
                                  const std::array<bool, factors::kFull>* keep) {
  frontend::ErrorCovariance Ps = 0.5 * (P + P.transpose());
  for (int k = 0; k < dim; ++k) Ps(k, k) = std::max(Ps(k, k), kPriorVarianceFloor);
  NodePrior::SqrtInfo S;
  const bool ok = keep != nullptr ? NodePrior::SqrtInformationOfMarginal(Ps, dim, *keep, &S)
                                  : NodePrior::SqrtInformationFromCovariance(Ps, dim, &S);
  if (!ok) throw InputError(file, where, what);
  return NodePrior::Create(nav, errors, S);
}

void SeedConing(const ImuHistory& coning, const ImuErrors& errors, const NavState& nav,
                Mechanization* mech) {
  NavState scratch = nav;
  const auto push = [&](const ImuSample& s) {
    scratch.t = s.t - s.dt;
    mech->Propagate(errors.Correct(s), &scratch);
  };
  if (coning.size >= 2) push(coning.prev2);
  if (coning.size >= 1) push(coning.prev);
}

std::string GraphTimeString(double t) {
  std::ostringstream os;
  os.precision(6);
  os << std::fixed << "t = " << t << " s";
  return os.str();
}

frontend::LossSpec MeasurementLoss(const SmootherOptions& o, const frontend::Measurement& m) {
  switch (m.kind().loss) {
    case frontend::SmootherLoss::kNone:
      return frontend::LossSpec{};
    case frontend::SmootherLoss::kOwn:
      return m.loss();
    case frontend::SmootherLoss::kConfigured:
      break;
  }
  return frontend::LossSpec{o.loss, o.loss_scale};
}

bool DownWeighted(const ceres::Problem& problem, ceres::ResidualBlockId id, double scale) {
  double cost = 0.0;  // 0.5 |S r|^2 without the loss
  if (!problem.EvaluateResidualBlock(id, /*apply_loss_function=*/false, &cost, nullptr, nullptr)) {
    return false;
  }
  return 2.0 * cost > scale * scale;
}

ceres::LossFunction* NewMeasurementLoss(const SmootherOptions& o, const frontend::Measurement& m) {
  const frontend::LossSpec loss = MeasurementLoss(o, m);
  switch (loss.type) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(loss.scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(loss.scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

const ceres::CostFunction* AddMeasurementFactor(ceres::Problem* P, Node* n,
                                                const frontend::Measurement& m,
                                                const RunConfig& run,
                                                const SmootherOptions& options,
                                                InstallationBlocks* ib,
                                                ceres::ResidualBlockId* id) {
  ceres::ResidualBlockId block = nullptr;
  ceres::CostFunction* cost = nullptr;
  if (ib != nullptr) {
    cost = m.NewCostWithInstallation(run.installation);
    block = P->AddResidualBlock(cost, NewMeasurementLoss(options, m), n->p_n, n->q_n_b,
                                n->v_n, n->bg, n->sg, ib->lever_arm_b, ib->mount,
                                ib->radius_scale);
  } else {
    cost = m.NewCost(run.installation);
    block = P->AddResidualBlock(cost, NewMeasurementLoss(options, m), n->p_n, n->q_n_b,
                                n->v_n, n->bg, n->sg);
  }
  if (id != nullptr) *id = block;
  return cost;
}

void CountMeasurement(const frontend::MeasurementKind& kind,
                      std::vector<std::pair<const frontend::MeasurementKind*, std::size_t>>* counts) {
  for (auto& [k, n] : *counts) {
    if (k == &kind) {
      ++n;
      return;
    }
  }
  counts->emplace_back(&kind, 1);
}

void AddNodeBlocks(ceres::Problem* P, Node* n, const factors::ErrorStateLayout& layout,
                   ceres::Manifold* quaternion) {
  P->AddParameterBlock(n->p_n, 3);
  P->AddParameterBlock(n->q_n_b, 4, quaternion);
  P->AddParameterBlock(n->v_n, 3);
  for (double* b : {n->bg, n->ba, n->sg, n->sa}) P->AddParameterBlock(b, 3);
  if (!layout.has_bias) {
    P->SetParameterBlockConstant(n->bg);
    P->SetParameterBlockConstant(n->ba);
  }
  if (!layout.has_scale) {
    P->SetParameterBlockConstant(n->sg);
    P->SetParameterBlockConstant(n->sa);
  }
}

Vec3 GapDirection(const RunConfig& run, estimation::Mode mode) {
  return mode == estimation::Mode::kWheelImu
             ? run.installation.axle_b()
             : Vec3(run.body.C_v_b.transpose() * Vec3::UnitY());
}

double GapHeadingChange(const Mat3& C_n_b_a, const Mat3& C_n_b_b, const Vec3& d1_b) {
  const Vec3 u_a = C_n_b_a * d1_b, u_b = C_n_b_b * d1_b;
  return WrapPi(std::atan2(u_b.y(), u_b.x()) - std::atan2(u_a.y(), u_a.x()));
}

namespace {
// The GapFactor's data for the interval a -> b (gap_factor.h).
GapFactor::Data GapData(const Node& a, const Node& b, const IntervalGap& gap, const RunConfig& run,
                        estimation::Mode mode) {
  GapFactor::Data d;
  d.dt = b.t - a.t;
  d.omega_a_b = gap.gyro_a_b;
  d.omega_b_b = gap.gyro_b_b;
  d.heading_change = gap.heading_change;
  d.d1_b = GapDirection(run, mode);
  if (mode == estimation::Mode::kWheelImu) {
    d.lever_arm_b = run.installation.lever_arm_b;
    d.use_d2 = false;
  } else {
    // A body IMU: the whole attitude continues; d2 = the vehicle's x axis
    // in b (C_v_b rotates b to v).
    d.d2_b = run.body.C_v_b.transpose() * Vec3::UnitX();
    d.use_d2 = true;
  }
  const double speed_a = Eigen::Map<const Vec3>(a.v_n).norm();
  const double speed_b = Eigen::Map<const Vec3>(b.v_n).norm();
  d.distance = 0.5 * (speed_a + speed_b) * d.dt;
  return d;
}
}  // namespace

void AddIntervalFactors(ceres::Problem* P, Node* a, Node* b, std::shared_ptr<Preintegration> pre,
                        const IntervalGap& gap, const RunConfig& run, estimation::Mode mode,
                        const factors::ErrorStateLayout& layout, const AddedFactor& added) {
  const std::string span = GraphTimeString(a->t) + " .. " + std::to_string(b->t) + " s";
  if (gap.split) {
    // Nothing links the navigation states across the gap.
  } else if (gap.seconds > 0.0) {
    ceres::CostFunction* c = GapFactor::Create(GapData(*a, *b, gap, run, mode), GapMotion());
    P->AddResidualBlock(c, nullptr, a->p_n, a->q_n_b, a->v_n, b->p_n, b->q_n_b, b->v_n);
    added(c, FactorKind::kImuGap, FactorKindName(FactorKind::kImuGap) + " factor " + span);
  } else {
    ceres::CostFunction* imu = ImuFactor::Create(pre);
    P->AddResidualBlock(imu, nullptr, a->p_n, a->q_n_b, a->v_n, a->bg, a->ba, a->sg, a->sa,
                        b->p_n, b->q_n_b, b->v_n);
    added(imu, FactorKind::kImu, FactorKindName(FactorKind::kImu) + " factor " + span);
  }
  const ImuNoise& nz = run.imu_noise;
  struct Process {
    bool estimated;
    double* x_i;
    double* x_j;
    ImuErrorKind error;
    FactorKind kind;
  };
  const Process processes[] = {
      {layout.has_bias, a->bg, b->bg, ImuErrorKind::kGyroBias, FactorKind::kGyroBiasProcess},
      {layout.has_bias, a->ba, b->ba, ImuErrorKind::kAccelBias, FactorKind::kAccelBiasProcess},
      {layout.has_scale, a->sg, b->sg, ImuErrorKind::kGyroScale, FactorKind::kGyroScaleProcess},
      {layout.has_scale, a->sa, b->sa, ImuErrorKind::kAccelScale, FactorKind::kAccelScaleProcess}};
  for (const Process& pr : processes) {
    if (!pr.estimated) continue;
    ceres::CostFunction* c =
        ImuErrorFactor::Create(a->t, b->t, nz.corr_time, GaussMarkovStd(nz, pr.error));
    P->AddResidualBlock(c, nullptr, pr.x_i, pr.x_j);
    added(c, pr.kind, FactorKindName(pr.kind) + " factor " + span);
  }
}

}  // namespace smoother
}  // namespace wheelins
