// The first-order Gauss-Markov process of one 3-vector IMU error (gyro bias
// bg, accel bias ba, gyro scale sg or accel scale sa; conventions.h, "IMU
// errors", and the EKF's model in ekf/error_state_ekf.h) between consecutive
// smoother nodes i and j, dt = t_j - t_i apart:
//   x_j = exp(-dt / T) x_i + w,  w ~ N(0, sigma_d^2 I),
//   sigma_d^2 = sigma^2 (1 - exp(-2 dt / T))
// (exact discretisation; it keeps the steady-state variance at sigma^2),
// T = ImuNoise::corr_time, sigma the GM steady-state std (ImuNoise::gb_std,
// ab_std, gs_std or as_std).
// Residual 3 = (x_j - exp(-dt/T) x_i) / sigma_d; blocks x_i[3], x_j[3];
// analytic Jacobians d_res_d_xi = -exp(-dt/T) / sigma_d I, d_res_d_xj = I / sigma_d.
// Frames, signs, units: wheelins/core/conventions.h.
//
// Bad input: Create() throws wheelins::InputError (naming t_i, t_j) for
// dt <= 0, T <= 0, sigma <= 0 or any non-finite value; a layout that does not
// estimate the error holds its blocks constant and adds no such factor.
#pragma once

#include <ceres/sized_cost_function.h>

#include "wheelins/core/config.h"

namespace wheelins {
namespace smoother {

// Which of ImuNoise's Gauss-Markov std a factor uses.
enum class ImuErrorKind { kGyroBias, kAccelBias, kGyroScale, kAccelScale };
// gb_std, ab_std, gs_std or as_std of `noise`.
double GaussMarkovStd(const ImuNoise& noise, ImuErrorKind kind);

class ImuErrorFactor : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  ImuErrorFactor(double dt, double corr_time, double sigma);

  // t_i, t_j: the node times [s] (dt = t_j - t_i; named in errors).
  static ceres::CostFunction* Create(double t_i, double t_j, double corr_time, double sigma);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  double decay() const { return decay_; }      // exp(-dt / T)
  double sigma_d() const { return sigma_d_; }  // std of the driving noise

 private:
  double decay_;
  double sigma_d_;
};

}  // namespace smoother
}  // namespace wheelins
