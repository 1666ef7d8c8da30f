// The IMU factor between nodes i and j of the smoother, on a Preintegration
// (preintegration.h: the deltas, their covariance, the first-order error
// correction, Earth rotation and the re-integration rule).
//
// Frames, signs, units: wheelins/core/conventions.h. Parameter blocks follow
// factors/cost.h: quaternions are Eigen storage (x, y, z, w), q_n_b rotates b
// to n, used with ceres::EigenQuaternionManifold (left perturbation, tangent
// = half the EKF's phi).
//
// Parameter blocks, in this order (indices kImuBlock*):
//   p_i[3] q_i[4] v_i[3]  bg_i[3] ba_i[3] sg_i[3] sa_i[3]  p_j[3] q_j[4] v_j[3]
// The IMU errors are node i's, constant over the interval. A layout that does
// not estimate sg, sa (15 states) or any IMU error (9 states) holds those
// blocks constant (SetParameterBlockConstant), as with factors/cost.h.
//
// Residual (9, rows kPreintPos, kPreintVel, kPreintAtt of preintegration.h),
// with R_i = C_n_b(q_i), e = (bg_i, ba_i, sg_i, sa_i), E = Exp(-omega_ie^n Dt)
// and the first-order corrected deltas dp(e), dv(e), dR(e):
//   r_p   = R_i^T (p_j - p_i - v_i Dt - g^n Dt^2/2 + w x (R_i Yp + v_i Dt^2 + 2 g^n S1)) - dp(e)
//   r_v   = R_i^T (v_j - v_i - g^n Dt + w x (R_i Yv + 2 v_i Dt + 2 g^n s1)) - dv(e)
//   r_phi = Log(dR(e)^T R_i^T E^T R_j)
//   residual = S [r_p; r_v; r_phi],  S^T S = Sigma^-1 (Sigma = the
//   preintegrated covariance; S = L^-1 with Sigma = L L^T, Cholesky)
// (w = omega_ie^n, zero when Earth rotation is off). Jacobians by automatic
// differentiation (ceres::Jet) of this residual: about 24 us per Evaluate with
// Jacobians, 0.12 us per sample of a 1 s interval at 200 Hz
// (benchmarks/bench_smoother, docs/smoother.md).
//
// Re-integration: before each Evaluate the factor compares node i's errors
// with the Preintegration's linearisation point and re-integrates past the
// threshold (preintegration.h). The Preintegration is shared (shared_ptr)
// and mutated: every Evaluate of one factor holds that factor's mutex, so
// Ceres may evaluate residual blocks in several threads; one Preintegration
// must belong to one factor only.
//
// Bad input: Create() throws wheelins::InputError for a Preintegration
// without samples or with a non-positive-definite covariance (naming the
// interval's times). Evaluate() returns false (Ceres then rejects the step),
// with a logged reason naming the interval, when the parameter blocks give a
// non-finite residual.
#pragma once

#include <ceres/sized_cost_function.h>

#include <memory>
#include <mutex>

#include "wheelins/smoother/preintegration.h"

namespace wheelins {
namespace smoother {

// Parameter-block indices of ImuFactor.
constexpr int kImuBlockPi = 0;
constexpr int kImuBlockQi = 1;
constexpr int kImuBlockVi = 2;
constexpr int kImuBlockBg = 3;
constexpr int kImuBlockBa = 4;
constexpr int kImuBlockSg = 5;
constexpr int kImuBlockSa = 6;
constexpr int kImuBlockPj = 7;
constexpr int kImuBlockQj = 8;
constexpr int kImuBlockVj = 9;
constexpr int kImuNumBlocks = 10;

class ImuFactor : public ceres::SizedCostFunction<kPreintDim, 3, 4, 3, 3, 3, 3, 3, 3, 4, 3> {
 public:
  explicit ImuFactor(std::shared_ptr<Preintegration> preintegration);
  ~ImuFactor() override;

  static ceres::CostFunction* Create(std::shared_ptr<Preintegration> preintegration);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The unwhitened residual [r_p, r_v, r_phi] at the given blocks (tests,
  // diagnostics); same re-integration as Evaluate.
  bool UnwhitenedResidual(double const* const* parameters, double* residual9) const;

  const Preintegration& preintegration() const { return *preint_; }
  // How many automatic re-integrations this factor has made.
  int num_reintegrations() const { return num_reintegrations_; }

 private:
  void MaybeReintegrate(double const* const* parameters) const;
  void UpdateSqrtInformation() const;

  std::shared_ptr<Preintegration> preint_;
  std::unique_ptr<ceres::CostFunction> autodiff_;  // the templated residual (imu_factor.cc)
  mutable std::mutex mutex_;
  mutable PreintCovariance sqrt_information_;
  mutable int num_reintegrations_ = 0;
};

}  // namespace smoother
}  // namespace wheelins
