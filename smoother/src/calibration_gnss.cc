// Step 3g of the calibration (calibration.h): a GNSS reference. The front
// end applies the fixes as position updates (the source the caller opened,
// wrapped here to record them); the reference factors are the GNSS position
// model with the antenna lever arm as a block (factors::GnssLeverArmCost).
// Frames, signs, units: wheelins/core/conventions.h.
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "calibration_internal.h"
#include "wheelins/core/error.h"
#include "wheelins/factors/cost.h"

namespace wheelins {
namespace smoother {
namespace calibration_internal {
namespace {

using factors::GnssPositionModel;
using GnssMeasurement = frontend::ModelMeasurement<GnssPositionModel>;

// Two node times closer than this are the same epoch [s].
constexpr double kSameEpoch = 1e-9;

// A GNSS measurement as the calibration's front end takes it: the EKF's
// covariance R + inflation^2 I (inflation: the antenna lever arm's prior
// std while it is estimated, else 0), the batch's own factor at
// kGnssGraphWeight (the reference factors of AddGnssReference carry it).
class FrontEndGnssMeasurement final : public frontend::Measurement {
 public:
  FrontEndGnssMeasurement(const GnssMeasurement& inner, double inflation)
      : Measurement(inner.kind(), inner.t()), inner_(inner.model()), inflation_(inflation) {
    set_loss(inner.loss());
  }
  int dim() const override { return GnssPositionModel::kResidualDim; }
  bool Linearize(const NavState& nav, const ImuErrors& errors, const WheelInstallation& inst,
                 const factors::ErrorStateLayout& layout, frontend::MeasVector* r,
                 frontend::MeasJacobian* H, frontend::MeasCovariance* R) const override {
    const GnssMeasurement m(kind(), t(), inner_, Vec3::Zero());
    if (!m.Linearize(nav, errors, inst, layout, r, H, R)) return false;
    *R += frontend::MeasCovariance::Identity(dim(), dim()) * (inflation_ * inflation_);
    return true;
  }
  ceres::CostFunction* NewCost(const WheelInstallation& installation) const override {
    return factors::ModelCost<GnssPositionModel>::Create(Negligible(), installation);
  }
  ceres::CostFunction* NewCostWithInstallation(const WheelInstallation& nominal) const override {
    return factors::ModelCostWithInstallation<GnssPositionModel>::Create(Negligible(), nominal);
  }

 private:
  GnssPositionModel Negligible() const {
    GnssPositionModel m = inner_;
    m.sigma /= kGnssGraphWeight;
    return m;
  }
  GnssPositionModel inner_;
  double inflation_;
};

class RecordingSource final : public frontend::MeasurementSource {
 public:
  RecordingSource(std::shared_ptr<frontend::MeasurementSource> inner, double inflation,
                  std::vector<GnssEpoch>* epochs)
      : inner_(std::move(inner)), inflation_(inflation), epochs_(epochs) {}
  void Poll(const ImuSample& raw,
            std::vector<std::shared_ptr<const frontend::Measurement>>* out) override {
    std::vector<std::shared_ptr<const frontend::Measurement>> polled;
    inner_->Poll(raw, &polled);
    for (const auto& m : polled) {
      const auto* g = dynamic_cast<const GnssMeasurement*>(m.get());
      if (g == nullptr) throw std::logic_error("calibration: the GNSS source gave another model");
      epochs_->push_back({g->t(), g->model()});
      out->push_back(std::make_shared<FrontEndGnssMeasurement>(*g, inflation_));
    }
  }
  const frontend::MeasurementKind& kind() const override { return inner_->kind(); }
  std::string Report() const override { return inner_->Report(); }
  std::vector<TimeInterval> Outages() const override { return inner_->Outages(); }

 private:
  std::shared_ptr<frontend::MeasurementSource> inner_;
  double inflation_;
  std::vector<GnssEpoch>* epochs_;
};

}  // namespace

std::shared_ptr<frontend::MeasurementSource> RecordingGnssSource(
    const GnssReference& gnss, const CalibrationOptions& opt, std::vector<GnssEpoch>* epochs) {
  const double inflation = !opt.gnss_front_end_updates ? kUnaidedGnssStd
                           : gnss.estimate_lever_arm    ? opt.prior_antenna_lever_arm_std
                                                        : 0.0;
  return std::make_shared<RecordingSource>(gnss.source, inflation, epochs);
}

void AddGnssReference(const RunConfig& run, const CalibrationOptions& opt,
                      const GnssReference& gnss, const std::vector<GnssEpoch>& epochs,
                      const std::string& reference_file, BatchSmoother* smoother,
                      CalibrationGraph* g, CalibrationResult* res) {
  ceres::Problem& P = *smoother->problem();
  std::vector<Node>& nodes = smoother->mutable_nodes();
  InstallationBlocks& blocks = g->blocks;
  Eigen::Map<Vec3>{g->antenna_lever_arm} = gnss.lever_arm_v;
  const factors::ModelInstallation<double> guess = factors::InstallationFromBlocks(
      run.installation, blocks.lever_arm_b, blocks.mount, blocks.radius_scale);
  GuessAlignment& a = res->guess_alignment;
  const Vec3* previous = nullptr;
  for (const GnssEpoch& e : epochs) {
    const auto it = std::lower_bound(nodes.begin(), nodes.end(), e.t - kSameEpoch,
                                     [](const Node& n, double t) { return n.t < t; });
    if (it == nodes.end() || std::abs(it->t - e.t) > kSameEpoch) continue;  // not in the graph
    Node& n = *it;
    GnssPositionModel m = e.model;
    if (gnss.sigma > 0.0) m.sigma = Vec3::Constant(gnss.sigma);
    // The front end's antenna against the fix, at the guess (its drift).
    Vec3 r;
    const factors::ModelState<double> x = factors::StateFromBlocks(n.p_n, n.q_n_b, n.v_n, n.bg, n.sg);
    if (m.Residual(x, guess, gnss.lever_arm_v, r.data())) {
      a.max_error_m = std::max(a.max_error_m, r.head<2>().norm());
    }
    if (previous != nullptr) a.distance_m += (m.p_ant_n - *previous).head<2>().norm();
    previous = &e.model.p_ant_n;
    g->reference_blocks.emplace_back(
        static_cast<std::size_t>(it - nodes.begin()),
        P.AddResidualBlock(factors::GnssLeverArmCost::Create(m, run.installation), nullptr,
                           n.p_n, n.q_n_b, n.v_n, n.bg, n.sg, blocks.lever_arm_b, blocks.mount,
                           blocks.radius_scale, g->antenna_lever_arm));
  }
  a.drift = a.distance_m > 0.0 ? a.max_error_m / a.distance_m : 0.0;
  res->reference_nodes = static_cast<int>(g->reference_blocks.size());
  if (res->reference_nodes < opt.min_reference_nodes) {
    throw InputError(reference_file, "",
                     "only " + std::to_string(res->reference_nodes) + " GNSS epochs of the " +
                         std::to_string(gnss.track.size()) + " reached the graph (at least " +
                         std::to_string(opt.min_reference_nodes) + " needed) inside the IMU data " +
                         Span(nodes.front().t, nodes.back().t));
  }
  if (gnss.estimate_lever_arm) {
    g->calibration_priors.push_back(P.AddResidualBlock(
        BlockPrior<3>::Create(gnss.lever_arm_v, Vec3::Constant(opt.prior_antenna_lever_arm_std)),
        nullptr, g->antenna_lever_arm));
  } else {
    P.SetParameterBlockConstant(g->antenna_lever_arm);
  }
  LOG(INFO) << "calibration: " << res->reference_nodes << " GNSS epochs as reference factors; "
            << "the GNSS-aided front end's largest horizontal antenna error " << a.max_error_m
            << " m over " << a.distance_m << " m; antenna lever arm "
            << (gnss.estimate_lever_arm ? "estimated from " : "held at ")
            << gnss.lever_arm_v.transpose() << " m";
}

}  // namespace calibration_internal
}  // namespace smoother
}  // namespace wheelins
