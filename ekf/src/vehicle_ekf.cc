// The stacked several-IMU EKF; the design and the equations are in
// vehicle_ekf.h.
#include "wheelins/ekf/vehicle_ekf.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "wheelins/core/error.h"
#include "wheelins/estimation/vehicle_geometry.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/factors/rigid_axle.h"

namespace wheelins {
namespace ekf {

// Chain i's covariance link (error_state_ekf.h): forwards to the owner.
class VehicleEkf::Link final : public CovarianceLink {
 public:
  Link(VehicleEkf* owner, std::size_t chain) : owner_(owner), chain_(chain) {}
  void Propagated(const ErrorStateEkf&) override { owner_->Propagated(chain_); }
  void Updated(const ErrorStateEkf&, const MeasVector& r, const MeasJacobian& H,
               const MeasCovariance& S, const MeasGain& K) override {
    owner_->Updated(chain_, r, H, S, K);
  }
  void Scaled(const ErrorStateEkf&, double factor) override { owner_->Scaled(chain_, factor); }
  void Decorrelated(const ErrorStateEkf&, int first, int count) override {
    owner_->Decorrelated(chain_, first, count);
  }

 private:
  VehicleEkf* owner_;
  std::size_t chain_;
};

VehicleEkf::VehicleEkf(std::vector<VehicleEkfChain> chains, const VehicleTieOptions& ties)
    : specs_(std::move(chains)), tie_options_(ties) {
  if (specs_.size() < 2) {
    throw InputError(specs_.empty() ? std::string() : specs_.front().run.config_path, "key imus",
                     "a vehicle run needs at least two IMUs (one IMU: run its own config)");
  }
  if (!(ties.position_std > 0.0) || !(ties.axle_std > 0.0) || !(ties.max_lag >= 0.0)) {
    throw InputError(specs_.front().run.config_path, "key vehicle",
                     "the rigid tie's std must be > 0 and its max lag >= 0");
  }
  pairs_ = estimation::AxlePairsOfChains(specs_);
  const std::size_t n = specs_.size();
  for (std::size_t i = 0; i < n; ++i) {
    VehicleEkfChain& s = specs_[i];
    const bool tied = std::any_of(pairs_.begin(), pairs_.end(),
                                  [i](const auto& p) { return p.first == i || p.second == i; });
    if (!tied) {
      throw InputError(s.run.config_path, "key imus." + s.name,
                       "IMU '" + s.name + "' is tied to no other IMU (" +
                           (s.steered ? "a steered wheel" : "no other non-steered wheel on its axle") +
                           "): it would run alone");
    }
    if (ResolveMode(s.options, s.run) != estimation::Mode::kWheelImu) {
      throw InputError(s.run.config_path, "key ekf.mode",
                       "IMU '" + s.name + "': the vehicle EKF runs Wheel-IMU chains only");
    }
    if (s.options.first_estimate_jacobians) {
      throw InputError(s.run.config_path, "key ekf.first_estimate_jacobians",
                       "IMU '" + s.name +
                           "': first-estimate Jacobians are not available in the vehicle EKF");
    }
    s.options.mode = estimation::Mode::kWheelImu;
    s.options.mode_auto = false;
    // The update epochs of the chains coincide within one IMU sample.
    s.run.update_clock_anchor = 0.0;
  }
  cross_.assign(n * n, Covariance::Zero());
  wheel_epoch_.assign(n, EpochMark());
  tied_epochs_.assign(pairs_.size(), {-1, -1});
  reacquisitions_.assign(n, 0);
  holding_.assign(n, false);
  for (const auto& [a, b] : pairs_) {
    VehicleTieCount c;
    c.a = a;
    c.b = b;
    ties_.push_back(c);
  }
  for (std::size_t i = 0; i < n; ++i) {
    chains_.push_back(std::make_unique<WheelInsFilter>(specs_[i].run, specs_[i].options));
    links_.push_back(std::make_unique<Link>(this, i));
    chains_[i]->mutable_ekf().set_covariance_link(links_[i].get());
    chains_[i]->SetMeasurementCallback([this, i](const frontend::AppliedMeasurement& m) {
      if (&m.measurement->kind() == &frontend::WheelNhcKind()) WheelEpoch(i);
    });
  }
}

VehicleEkf::~VehicleEkf() {
  for (auto& c : chains_) c->mutable_ekf().set_covariance_link(nullptr);
}

void VehicleEkf::SetEpochCallback(EpochCallback cb) {
  callback_ = std::move(cb);
  for (std::size_t i = 0; i < chains_.size(); ++i) {
    chains_[i]->SetEpochCallback([this, i](const WheelInsFilter& f) {
      if (callback_ && !holding_[i]) callback_(i, f);
    });
  }
}

Covariance& VehicleEkf::Stored(std::size_t i, std::size_t j) { return cross_[i * size() + j]; }

Covariance VehicleEkf::Cross(std::size_t i, std::size_t j) const {
  return i < j ? cross_[i * size() + j] : Covariance(cross_[j * size() + i].transpose());
}

void VehicleEkf::SetCross(std::size_t i, std::size_t j, const Covariance& P_ij) {
  if (i < j) {
    Stored(i, j) = P_ij;
  } else {
    Stored(j, i) = P_ij.transpose();
  }
}

void VehicleEkf::Propagated(std::size_t i) {
  for (std::size_t j = 0; j < size(); ++j) {
    if (j == i) continue;
    Covariance X = Cross(i, j);
    chains_[i]->ekf().ApplyTransition(&X);
    SetCross(i, j, X);
  }
}

void VehicleEkf::Updated(std::size_t i, const MeasVector& r, const MeasJacobian& H,
                         const MeasCovariance& S, const MeasGain& K_i) {
  const Eigen::LLT<MeasCovariance> llt(S);
  if (llt.info() != Eigen::Success) return;  // the filter accepted it: S is PD
  const std::size_t n = size();
  // K_j = P_ji H^T S^-1 from the cross-covariances before the update.
  std::vector<MeasGain> K(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i) continue;
    const Covariance P_ji = Cross(j, i);
    K[j] = llt.solve(H * P_ji.transpose()).transpose();
  }
  Covariance IKH = Covariance::Identity();
  IKH.noalias() -= K_i * H;
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i) continue;
    SetCross(i, j, IKH * Cross(i, j));
    for (std::size_t k = j + 1; k < n; ++k) {
      if (k == i) continue;
      Stored(j, k) -= K[j] * S * K[k].transpose();
    }
    if (!chains_[j]->initialized()) continue;  // uncorrelated: K_j = 0
    ErrorStateEkf& e = chains_[j]->mutable_ekf();
    e.SetCovariance(e.P() - K[j] * S * K[j].transpose());
    e.Correct(-K[j] * r);
  }
}

void VehicleEkf::Scaled(std::size_t i, double factor) {
  const double s = std::sqrt(factor);
  for (std::size_t j = 0; j < size(); ++j) {
    if (j != i) SetCross(i, j, s * Cross(i, j));
  }
}

void VehicleEkf::Decorrelated(std::size_t i, int first, int count) {
  for (std::size_t j = 0; j < size(); ++j) {
    if (j == i) continue;
    Covariance X = Cross(i, j);
    X.middleRows(first, count).setZero();
    SetCross(i, j, X);
  }
}

void VehicleEkf::WheelEpoch(std::size_t i) {
  EpochMark& mark = wheel_epoch_[i];
  mark.valid = true;
  mark.t = chains_[i]->ekf().nav().t;
  ++mark.count;
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const auto [a, b] = pairs_[p];
    if (a != i && b != i) continue;
    const EpochMark& ma = wheel_epoch_[a];
    const EpochMark& mb = wheel_epoch_[b];
    if (!ma.valid || !mb.valid || std::abs(ma.t - mb.t) > tie_options_.max_lag) continue;
    if (tied_epochs_[p].first == ma.count || tied_epochs_[p].second == mb.count) continue;
    tied_epochs_[p] = {ma.count, mb.count};
    if (std::find(due_.begin(), due_.end(), p) == due_.end()) due_.push_back(p);
  }
}

void VehicleEkf::AddImu(std::size_t chain, const ImuSample& raw, bool after_gap) {
  WheelInsFilter& f = *chains_.at(chain);
  f.AddImu(raw, after_gap);
  std::vector<std::size_t> due;
  due.swap(due_);
  for (std::size_t p : due) Tie(p);
  if (f.stats().reacquisitions > reacquisitions_[chain]) {
    // Re-acquired (header, "Gaps and faults"): the bridge ties, now, with
    // the other chains at their last sample.
    reacquisitions_[chain] = f.stats().reacquisitions;
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [a, b] = pairs_[p];
      if (a != chain && b != chain) continue;
      const double lag = chains_[b]->ekf().nav().t - chains_[a]->ekf().nav().t;
      if (std::abs(lag) <= tie_options_.max_lag && Tie(p)) ++ties_[p].bridges;
    }
  }
  holding_[chain] = f.reacquiring();
}

void VehicleEkf::Finish() {
  // A re-acquisition still buffering ends here, with no other chain to
  // bridge it: its epochs are written.
  std::fill(holding_.begin(), holding_.end(), false);
  for (auto& c : chains_) c->Finish();
}

bool VehicleEkf::Tie(std::size_t p) {
  const auto [a, b] = pairs_[p];
  VehicleTieCount& count = ties_[p];
  WheelInsFilter& fa = *chains_[a];
  WheelInsFilter& fb = *chains_[b];
  if (!fa.initialized() || !fb.initialized() || fa.reacquiring() || fb.reacquiring()) return false;
  const ErrorStateEkf& ea = fa.ekf();
  const ErrorStateEkf& eb = fb.ekf();
  factors::RigidAxleModel model;
  model.d = (specs_[b].p_v_wheel - specs_[a].p_v_wheel).y();
  model.dt = eb.nav().t - ea.nav().t;
  model.sigma_p = tie_options_.position_std;
  model.sigma_a = tie_options_.axle_std;
  constexpr int kR = factors::RigidAxleModel::kResidualDim;
  factors::ResidualVector<factors::RigidAxleModel> r;
  factors::StateJacobian<factors::RigidAxleModel> H_a, H_b;
  if (!factors::LinearizePair(model, {ea.nav(), ea.errors(), specs_[a].run.installation, ea.layout()},
                              {eb.nav(), eb.errors(), specs_[b].run.installation, eb.layout()}, &r,
                              &H_a, &H_b)) {
    ++count.degenerate;
    return false;
  }
  // The dense joint over the initialised chains (kStateMax columns each).
  std::vector<std::size_t> live;
  for (std::size_t k = 0; k < size(); ++k) {
    if (chains_[k]->initialized()) live.push_back(k);
  }
  const int N = static_cast<int>(live.size()) * kStateMax;
  Eigen::MatrixXd P(N, N);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kR, N);
  for (std::size_t u = 0; u < live.size(); ++u) {
    const int ru = static_cast<int>(u) * kStateMax;
    for (std::size_t w = 0; w < live.size(); ++w) {
      const int cw = static_cast<int>(w) * kStateMax;
      P.block<kStateMax, kStateMax>(ru, cw) =
          u == w ? chains_[live[u]]->ekf().P() : Cross(live[u], live[w]);
    }
    if (live[u] == a) H.block(0, ru, kR, H_a.cols()) = H_a;
    if (live[u] == b) H.block(0, ru, kR, H_b.cols()) = H_b;
  }
  const Eigen::Matrix<double, kR, kR> W = model.SqrtInformation();
  const Eigen::Matrix<double, kR, kR> R = (W.transpose() * W).inverse();
  const Eigen::MatrixXd PHt = P * H.transpose();
  Eigen::Matrix<double, kR, kR> S = H * PHt + R;
  S = (0.5 * (S + S.transpose())).eval();
  const Eigen::LLT<Eigen::Matrix<double, kR, kR>> llt(S);
  const double gate = specs_[a].options.GateThreshold(kR);
  const double nis = llt.info() == Eigen::Success ? r.dot(llt.solve(r)) : -1.0;
  if (llt.info() != Eigen::Success || (gate > 0.0 && !(nis <= gate))) {
    ++count.rejected;
    VLOG(1) << "vehicle EKF: rigid-axle tie " << specs_[a].name << " - " << specs_[b].name
            << " at t = " << ea.nav().t << " s rejected (NIS " << nis << ")";
    return false;
  }
  const Eigen::MatrixXd K = llt.solve(PHt.transpose()).transpose();
  const Eigen::VectorXd dx = -K * r;
  Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(N, N);
  IKH.noalias() -= K * H;
  Eigen::MatrixXd P_new = IKH * P * IKH.transpose();
  P_new.noalias() += K * R * K.transpose();
  for (std::size_t u = 0; u < live.size(); ++u) {
    const int ru = static_cast<int>(u) * kStateMax;
    ErrorStateEkf& e = chains_[live[u]]->mutable_ekf();
    e.SetCovariance(P_new.block<kStateMax, kStateMax>(ru, ru));
    for (std::size_t w = u + 1; w < live.size(); ++w) {
      const int cw = static_cast<int>(w) * kStateMax;
      const Covariance P_uw = 0.5 * (P_new.block<kStateMax, kStateMax>(ru, cw) +
                                     P_new.block<kStateMax, kStateMax>(cw, ru).transpose());
      SetCross(live[u], live[w], P_uw);
    }
    e.Correct(dx.segment<kStateMax>(ru));
  }
  ++count.accepted;
  count.nis_sum += nis;
  count.max_lag = std::max(count.max_lag, std::abs(model.dt));
  return true;
}

}  // namespace ekf
}  // namespace wheelins
