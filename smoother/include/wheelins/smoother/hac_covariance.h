// Covariance of a few parameter blocks of a solved Ceres problem whose
// residuals are correlated in time: the HAC (heteroskedasticity- and
// autocorrelation-consistent) sandwich estimator, Newey & West (1987) with
// the Bartlett kernel and the bandwidth of Andrews (1991). Used by the
// installation calibration (calibration.h, docs/calibration.md "Honest
// sigmas").
//
// Why: ceres::Covariance is the inverse of the Gauss-Newton information
// H = J^T J of the whitened residuals, right only if every whitened residual
// is white with unit variance. Wheel slip, road roughness and the wander of
// the non-holonomic constraint make the wheel/NHC residuals correlated over
// many nodes (and their level differs from the configured noise): the model
// covariance is then too small by a factor of up to 5 in std.
//
// Estimator: with theta the blocks of interest (tangent size k), E the
// columns of theta in the full tangent space and X = H^-1 E, the linearised
// estimate error is dtheta = U^T e with U = J X (one row per residual) and e
// the whitened noise. Its covariance U^T Cov(e) U is estimated from the
// residuals r at the solution, grouped into epochs (nodes) t:
//   s_t = sum of c_k U_b^T r_b over the residual blocks b of epoch t (k-vector)
//   G_l = sum_t s_t s_{t-l}^T
//   Cov_hac = P + G_0 + sum_{l=1}^{L} (1 - l / S) (G_l + G_l^T),  L < S.
// c_k = sqrt(n_k / (n_k - tr_k)) rescales the residuals of factor kind k
// (e.g. "wheel-speed/NHC", "reference") by their residual degrees of
// freedom: tr_k is the trace of the hat matrix J H^-1 J^T over the kind's
// n_k rows (Hutchinson's estimator, HacOptions::trace_probes Rademacher
// probes of a fixed seed), the part of the noise the fitted parameters
// absorb, so that the residuals at the solution are not taken for the
// (larger) noise. A kind with (n_k - tr_k) / n_k < min_dof_fraction (the
// IMU and IMU-error process factors: almost all absorbed, their residuals
// say nothing about the noise) and the priors (epoch < 0; not data) keep
// their stated covariance, P = sum U_b^T U_b over those blocks.
// Summing within an epoch keeps the correlation between the factors of one
// node (wheel speed, NHC, IMU, reference); the lags keep their correlation
// over time. The bandwidth S [epochs] is fixed (HacOptions::bandwidth > 0)
// or chosen from the data: Andrews' AR(1) plug-in for the Bartlett kernel,
//   S = 1.1447 (alpha T)^(1/3),
//   alpha = sum_a 4 rho_a^2 / ((1 - rho_a)^6 (1 + rho_a)^2)
//           / sum_a 1 / (1 - rho_a)^4,
// rho_a the lag-1 autocorrelation of the a-th (standardised) component of
// s_t, T the number of epochs; S is clamped to [1, T / 2].
// The model covariance E^T H^-1 E is returned too (the same numbers as
// ceres::Covariance).
//
// Frames, signs, units: wheelins/core/conventions.h (this module is
// frame-free: it works on whatever the blocks hold, in tangent space).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ceres {
class Problem;
namespace internal {
class ResidualBlock;
}
}  // namespace ceres

namespace wheelins {
namespace smoother {

struct HacOptions {
  double bandwidth = 0.0;  // [epochs] Bartlett bandwidth S; <= 0: Andrews' plug-in
  int threads = 1;
  int trace_probes = 16;          // Hutchinson probes per kind (tr_k)
  double min_dof_fraction = 0.2;  // below: the kind keeps its stated noise
};

// Every residual block of the problem with its epoch (node index); a prior
// has epoch -1.
struct EpochResidualBlock {
  ceres::internal::ResidualBlock* id = nullptr;
  int epoch = -1;
  std::string kind;  // for the statistics per kind (e.g. "wheel speed/NHC")
};

struct ResidualKindStats {
  std::string kind;
  std::size_t blocks = 0, residuals = 0;
  double mean_square = 0.0;  // of the whitened residuals (1 if the noise model holds)
  double lag1_correlation = 0.0;  // of each component between consecutive blocks
  double hat_trace = 0.0;     // tr_k: residuals absorbed by the fitted parameters
  double dof_fraction = 1.0;  // (n_k - tr_k) / n_k
  bool from_residuals = true; // false: the kind keeps its stated noise
};

struct HacResult {
  Eigen::MatrixXd model;  // E^T H^-1 E (k x k)
  Eigen::MatrixXd hac;    // Cov_hac (k x k)
  double bandwidth = 0.0;  // S used [epochs]
  std::size_t residuals = 0, parameters = 0;
  std::vector<ResidualKindStats> kinds;
};

// `blocks`: the parameter blocks of interest (free, in this order in the
// k x k matrices). `residual_blocks` must hold every residual block of
// `problem`, epochs in [-1, num_epochs). Throws std::runtime_error if the
// Jacobian cannot be evaluated or the information is singular.
HacResult ComputeHacCovariance(ceres::Problem* problem, const std::vector<double*>& blocks,
                               const std::vector<EpochResidualBlock>& residual_blocks,
                               std::size_t num_epochs, const HacOptions& options);

}  // namespace smoother
}  // namespace wheelins
