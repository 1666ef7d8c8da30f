// Shared pieces of the smoother's factor graph (graph_factors.h).
#include "wheelins/smoother/graph_factors.h"

#include <ceres/ceres.h>

#include <sstream>
#include <variant>

#include "wheelins/factors/cost.h"
#include "wheelins/smoother/imu_error_factor.h"
#include "wheelins/smoother/imu_factor.h"
#include "wheelins/smoother/node_factors.h"
#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {
namespace {
constexpr int kBlock = 3;
}  // namespace

std::string GraphTimeString(double t) {
  std::ostringstream os;
  os.precision(6);
  os << std::fixed << "t = " << t << " s";
  return os.str();
}

std::string UpdateModelName(const ekf::UpdateRecord::Model& m) {
  struct Namer {
    std::string operator()(const factors::WheelNhcModel&) const { return "wheel-speed/NHC"; }
    std::string operator()(const factors::OdoNhcModel&) const { return "odometer/NHC"; }
    std::string operator()(const factors::ZuptModel&) const { return "ZUPT"; }
    std::string operator()(const factors::ZihrRateModel&) const { return "ZIHR"; }
  };
  return std::visit(Namer{}, m);
}

ceres::LossFunction* NewMeasurementLoss(const SmootherOptions& o) {
  switch (o.loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(o.loss_scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(o.loss_scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

namespace {
// The measurement factor of an EKF update as Cost (factors::ModelCost or
// factors::ModelCostWithInstallation) of the ShiftedModel.
template <template <class> class Cost>
ceres::CostFunction* MeasurementCost(const ekf::UpdateRecord& r, const RunConfig& run) {
  return std::visit(
      [&](const auto& model) -> ceres::CostFunction* {
        using M = std::decay_t<decltype(model)>;
        ShiftedModel<M> shifted;
        shifted.model = model;
        shifted.shift = r.residual_shift;
        return Cost<ShiftedModel<M>>::Create(shifted, run.installation);
      },
      r.model);
}
}  // namespace

ceres::CostFunction* NewMeasurementCost(const ekf::UpdateRecord& r, const RunConfig& run) {
  return MeasurementCost<factors::ModelCost>(r, run);
}

ceres::CostFunction* NewMeasurementCostWithInstallation(const ekf::UpdateRecord& r,
                                                        const RunConfig& run) {
  return MeasurementCost<factors::ModelCostWithInstallation>(r, run);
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

void AddIntervalFactors(ceres::Problem* P, Node* a, Node* b, std::shared_ptr<Preintegration> pre,
                        double gap_seconds, const RunConfig& run,
                        const factors::ErrorStateLayout& layout, const AddedFactor& added) {
  ceres::LossFunction* gap_weight = nullptr;
  if (gap_seconds > 0.0) {
    const double sv2 =
        pre->covariance().block<kBlock, kBlock>(kPreintVel, kPreintVel).trace() / kBlock;
    const double ga = run.mechanization.gravity * gap_seconds;
    gap_weight = new ceres::ScaledLoss(nullptr, sv2 / (sv2 + ga * ga), ceres::TAKE_OWNERSHIP);
  }
  ceres::CostFunction* imu = ImuFactor::Create(pre);
  P->AddResidualBlock(imu, gap_weight, a->p_n, a->q_n_b, a->v_n, a->bg, a->ba, a->sg, a->sa,
                      b->p_n, b->q_n_b, b->v_n);
  const std::string span = GraphTimeString(a->t) + " .. " + std::to_string(b->t) + " s";
  added(imu, "IMU factor " + span);
  const ImuNoise& nz = run.imu_noise;
  struct Process {
    bool estimated;
    double* x_i;
    double* x_j;
    ImuErrorKind kind;
    const char* name;
  };
  const Process processes[] = {
      {layout.has_bias, a->bg, b->bg, ImuErrorKind::kGyroBias, "gyro-bias process"},
      {layout.has_bias, a->ba, b->ba, ImuErrorKind::kAccelBias, "accel-bias process"},
      {layout.has_scale, a->sg, b->sg, ImuErrorKind::kGyroScale, "gyro-scale process"},
      {layout.has_scale, a->sa, b->sa, ImuErrorKind::kAccelScale, "accel-scale process"}};
  for (const Process& pr : processes) {
    if (!pr.estimated) continue;
    ceres::CostFunction* c =
        ImuErrorFactor::Create(a->t, b->t, nz.corr_time, GaussMarkovStd(nz, pr.kind));
    P->AddResidualBlock(c, nullptr, pr.x_i, pr.x_j);
    added(c, std::string(pr.name) + " factor " + span);
  }
}

}  // namespace smoother
}  // namespace wheelins
