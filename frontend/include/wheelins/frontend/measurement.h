// One measurement of one epoch, as every estimator takes it: the front end
// (front_end.h) or a registered source (registry.h) makes it from a model of
// the measurement-model layer (factors/, model_state.h); the EKF linearises
// it (Linearize: r and H at the estimate, factors::Linearize), the batch and
// the sliding window add it as a Ceres factor on a node (NewCost, the one
// adapter factors::ModelCost). Neither estimator names a model type: a new
// model reaches all three through MakeMeasurement and its kind.
//
//   kind       the registered kind (MeasurementKind): its name in messages,
//              its count key in summaries, its gating and inflation policy
//              in the EKF and its robust loss in the smoothers;
//   t          the epoch [s] (the time of the IMU sample it follows);
//   model      any functor of factors/model_state.h with kResidualDim <=
//              kMaxMeasurementDim;
//   shift      subtracted from the first min(3, kResidualDim) residual rows
//              (r' = r - shift): the speed-lag shift of a wheel-speed row
//              (front_end.h), zero for every other kind. The EKF and the
//              smoothers subtract the same number, so both compare the same
//              quantities.
//
// Blocks a measurement touches: the navigation blocks of the node at its
// epoch, p_n, q_n_b, v_n, bg, sg (factors/cost.h order; the EKF's error
// state of factors/error_state.h), with the run's installation held
// constant (NewCostWithInstallation frees it for the calibration).
// A model over the states of two IMUs (the several-wheel runs) is a "pair"
// model of factors/ (factors/rigid_axle.h: operator() over two
// ModelStates and their installations) with its Ceres adapter,
// factors::PairModelCost over both nodes' navigation blocks (the rigid
// axle's RigidAxleTrackCost adds its track-width block), and its EKF
// linearisation factors::LinearizePair; the several-IMU batch
// (smoother/vehicle_batch.h) and the stacked EKF (ekf/vehicle_ekf.h) add it
// between the chains. It
// does not come through this class (one node) nor the registry yet: a
// pair kind would name the two IMUs it joins and the EKF would linearise it
// over both chains' error states of its stacked state.
// Not yet: a model with a state block of its own (a barometer bias, a
// road-slope state): it needs a way for a measurement to name blocks beyond
// the nodes' navigation blocks, and for the EKF to carry extra error states
// (docs/adding_a_factor.md, "Limits").
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wheelins/core/types.h"
#include "wheelins/factors/cost.h"
#include "wheelins/factors/error_state.h"

namespace ceres {
class CostFunction;
}

namespace wheelins {
namespace frontend {

constexpr int kMaxMeasurementDim = 6;
// m x kMaxDim with m <= kMaxMeasurementDim, no heap allocation (the EKF's
// update types).
using MeasJacobian = Eigen::Matrix<double, Eigen::Dynamic, factors::kMaxDim, Eigen::RowMajor,
                                   kMaxMeasurementDim, factors::kMaxDim>;
using MeasVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeasurementDim, 1>;
using MeasCovariance = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0,
                                     kMaxMeasurementDim, kMaxMeasurementDim>;

// How the EKF treats a streak of gate failures of a kind (ekf/
// wheel_ins_filter.h, "consistency inflation"): kAllowed inflates P (the
// wheel-speed/NHC kinds: a P too small for the data), kNever keeps
// rejecting (ZUPT/ZIHR: the stationarity decision is wrong, not P).
enum class Inflation { kAllowed, kNever };
// The smoothers' loss on a kind: the configured robust loss
// (smoother.loss), none, or the measurement's own (Measurement::loss(),
// set by its source from its config section, e.g. gnss.loss).
enum class SmootherLoss { kConfigured, kNone, kOwn };
// A robust loss rho(s) on the whitened squared residual s (Ceres: Huber
// rho = s for s <= c^2, 2 c sqrt(s) - c^2 beyond; Cauchy rho = c^2 log(1 +
// s / c^2)), c = scale in units of the measurement's sigma.
enum class RobustLoss { kNone, kHuber, kCauchy };
struct LossSpec {
  RobustLoss type = RobustLoss::kNone;
  double scale = 1.0;  // c [sigma]
};
std::string RobustLossName(RobustLoss loss);  // "none", "huber", "cauchy"
// The loss named `name` ("none", "huber", "cauchy"); false if unknown.
bool RobustLossFromName(const std::string& name, RobustLoss* loss);
// Words accepted by RobustLossFromName (for ConfigReader::Choice).
const std::vector<std::string>& RobustLossNames();

// A registered kind of measurement (registry.h; the built-in ones below).
// Compared by address: one object per kind.
struct MeasurementKind {
  std::string name;       // in messages and factor labels: "wheel-speed/NHC"
  std::string count_key;  // in summaries and counts: "wheel"
  bool gated = true;      // the EKF's chi-square gate applies
  Inflation inflation = Inflation::kNever;
  SmootherLoss loss = SmootherLoss::kConfigured;
  // Its measurements fix the position in n (an absolute aid, e.g. GNSS):
  // the outputs are then in the aid's frame and a run scores them against
  // the truth without aligning them first.
  bool absolute = false;
};

// The built-in kinds of the Wheel-INS front end (front_end.h).
const MeasurementKind& WheelNhcKind();  // "wheel-speed/NHC", count key "wheel"
const MeasurementKind& OdoNhcKind();    // "odometer/NHC", count key "wheel"
const MeasurementKind& ZuptKind();      // "ZUPT", "zupt"
const MeasurementKind& ZihrKind();      // "ZIHR", "zihr"

// A model whose first residual rows are reduced by a constant (header).
template <class Model>
struct ShiftedModel {
  static constexpr int kResidualDim = Model::kResidualDim;
  Model model;
  Vec3 shift = Vec3::Zero();  // rows 0..min(2, kResidualDim - 1)

  template <typename T>
  bool operator()(const factors::ModelState<T>& x, const factors::ModelInstallation<T>& inst,
                  T* residual) const {
    if (!model(x, inst, residual)) return false;
    for (int i = 0; i < kResidualDim && i < 3; ++i) residual[i] -= T(shift(i));
    return true;
  }
  auto SqrtInformation() const { return model.SqrtInformation(); }
};

class Measurement {
 public:
  Measurement(const MeasurementKind& kind, double t) : kind_(&kind), t_(t) {}
  virtual ~Measurement() = default;

  const MeasurementKind& kind() const { return *kind_; }
  double t() const { return t_; }
  virtual int dim() const = 0;
  // The smoothers' loss when the kind's is SmootherLoss::kOwn (its source
  // sets it from its config section before it hands the measurement out).
  const LossSpec& loss() const { return loss_; }
  void set_loss(const LossSpec& loss) { loss_ = loss; }

  // The EKF's view: r = h(x_hat) - z - shift, H = dr/d dx at dx = 0 (the
  // layout's columns; the others zero) and R = (S^T S)^-1 with S the
  // model's square-root information. false (outputs untouched): the model
  // reported a degenerate geometry.
  virtual bool Linearize(const NavState& nav, const ImuErrors& errors,
                         const WheelInstallation& installation,
                         const factors::ErrorStateLayout& layout, MeasVector* r, MeasJacobian* H,
                         MeasCovariance* R) const = 0;
  // The smoothers' view: a Ceres cost over p_n, q_n_b, v_n, bg, sg of the
  // node at t (factors::ModelCost), installation held constant; and the
  // same with the installation blocks free (factors::ModelCostWithInstallation:
  // + lever_arm_b, mount, radius_scale; the calibration).
  virtual ceres::CostFunction* NewCost(const WheelInstallation& installation) const = 0;
  virtual ceres::CostFunction* NewCostWithInstallation(const WheelInstallation& nominal) const = 0;

 private:
  const MeasurementKind* kind_;
  double t_;
  LossSpec loss_;
};

// The Measurement of a model of the measurement-model layer.
template <class Model>
class ModelMeasurement final : public Measurement {
 public:
  static_assert(Model::kResidualDim <= kMaxMeasurementDim, "residual too large for the EKF");
  ModelMeasurement(const MeasurementKind& kind, double t, const Model& model, const Vec3& shift)
      : Measurement(kind, t) {
    shifted_.model = model;
    shifted_.shift = shift;
  }
  const Model& model() const { return shifted_.model; }
  int dim() const override { return Model::kResidualDim; }

  bool Linearize(const NavState& nav, const ImuErrors& errors, const WheelInstallation& inst,
                 const factors::ErrorStateLayout& layout, MeasVector* r, MeasJacobian* H,
                 MeasCovariance* R) const override {
    constexpr int kM = Model::kResidualDim;
    factors::ResidualVector<Model> rm;
    factors::StateJacobian<Model> Hm;
    if (!factors::Linearize(shifted_.model, nav, errors, inst, layout, &rm, &Hm)) return false;
    for (int i = 0; i < kM && i < 3; ++i) rm(i) -= shifted_.shift(i);
    const Eigen::Matrix<double, kM, kM> L = shifted_.model.SqrtInformation();
    *R = MeasCovariance((L.transpose() * L).inverse());
    *r = MeasVector(rm);
    *H = MeasJacobian::Zero(kM, factors::kMaxDim);
    H->leftCols(layout.dim) = Hm;
    return true;
  }
  ceres::CostFunction* NewCost(const WheelInstallation& installation) const override {
    return factors::ModelCost<ShiftedModel<Model>>::Create(shifted_, installation);
  }
  ceres::CostFunction* NewCostWithInstallation(const WheelInstallation& nominal) const override {
    return factors::ModelCostWithInstallation<ShiftedModel<Model>>::Create(shifted_, nominal);
  }

 private:
  ShiftedModel<Model> shifted_;
};

template <class Model>
std::shared_ptr<const Measurement> MakeMeasurement(const MeasurementKind& kind, double t,
                                                   const Model& model,
                                                   const Vec3& shift = Vec3::Zero()) {
  return std::make_shared<ModelMeasurement<Model>>(kind, t, model, shift);
}

// A measurement as an estimator applied it: the EKF's gate verdict (a
// smoother that runs on the EKF's decisions keeps or drops the rejected
// ones, smoother.use_rejected_updates).
struct AppliedMeasurement {
  std::shared_ptr<const Measurement> measurement;
  bool accepted = false;
};

}  // namespace frontend
}  // namespace wheelins
