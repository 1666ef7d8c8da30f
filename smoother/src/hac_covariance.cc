// HAC covariance of a solved problem's blocks; the estimator is in
// hac_covariance.h.
#include "wheelins/smoother/hac_covariance.h"

#include <ceres/ceres.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <unordered_map>

namespace wheelins {
namespace smoother {
namespace {

// Andrews (1991), Bartlett kernel: S = kAndrewsBartlett (alpha T)^(1/3).
constexpr double kAndrewsBartlett = 1.1447;
// Lag-1 correlations are clamped away from 1 so that alpha stays finite.
constexpr double kMaxRho = 0.97;
constexpr std::uint64_t kProbeSeed = 20261217;

double AndrewsBandwidth(const Eigen::MatrixXd& s) {
  const Eigen::Index T = s.rows();
  double num = 0.0, den = 0.0;
  for (Eigen::Index a = 0; a < s.cols(); ++a) {
    const Eigen::VectorXd z = s.col(a);
    const double ss = z.head(T - 1).squaredNorm();
    if (!(ss > 0.0)) continue;
    double rho = z.tail(T - 1).dot(z.head(T - 1)) / ss;
    rho = std::clamp(rho, -kMaxRho, kMaxRho);
    // Standardised component: innovation variance 1 - rho^2, unit variance.
    num += 4.0 * rho * rho / (std::pow(1.0 - rho, 6) * std::pow(1.0 + rho, 2)) *
           std::pow(1.0 - rho * rho, 2);
    den += std::pow(1.0 - rho * rho, 2) / std::pow(1.0 - rho, 4);
  }
  if (!(den > 0.0)) return 1.0;
  return kAndrewsBartlett * std::cbrt(num / den * static_cast<double>(T));
}

}  // namespace

HacResult ComputeHacCovariance(ceres::Problem* problem, const std::vector<double*>& blocks,
                               const std::vector<EpochResidualBlock>& residual_blocks,
                               std::size_t num_epochs, const HacOptions& options) {
  ceres::Problem& P = *problem;
  if (static_cast<int>(residual_blocks.size()) != P.NumResidualBlocks()) {
    throw std::runtime_error("HAC covariance: every residual block must be tagged (" +
                             std::to_string(residual_blocks.size()) + " of " +
                             std::to_string(P.NumResidualBlocks()) + ")");
  }
  // Free parameter blocks and their tangent columns.
  std::vector<double*> all, free;
  P.GetParameterBlocks(&all);
  std::unordered_map<const double*, int> column;
  int cols = 0;
  for (double* b : all) {
    if (P.IsParameterBlockConstant(b)) continue;
    free.push_back(b);
    column[b] = cols;
    cols += P.ParameterBlockTangentSize(b);
  }
  int k = 0;
  std::vector<int> interest_col;
  for (double* b : blocks) {
    const auto it = column.find(b);
    if (it == column.end()) throw std::runtime_error("HAC covariance: a block of interest is not free");
    for (int j = 0; j < P.ParameterBlockTangentSize(b); ++j) interest_col.push_back(it->second + j);
    k += P.ParameterBlockTangentSize(b);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = free;
  eo.residual_blocks.reserve(residual_blocks.size());
  for (const EpochResidualBlock& rb : residual_blocks) eo.residual_blocks.push_back(rb.id);
  eo.apply_loss_function = true;
  eo.num_threads = std::max(1, options.threads);
  double cost = 0.0;
  std::vector<double> r;
  ceres::CRSMatrix crs;
  if (!P.Evaluate(eo, &cost, &r, nullptr, &crs)) {
    throw std::runtime_error("HAC covariance: the Jacobian cannot be evaluated");
  }
  using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  const Eigen::Map<const RowMajor> J_map(crs.num_rows, crs.num_cols,
                                         static_cast<Eigen::Index>(crs.values.size()),
                                         crs.rows.data(), crs.cols.data(), crs.values.data());
  const Eigen::SparseMatrix<double> J = J_map;
  const Eigen::SparseMatrix<double> H = Eigen::SparseMatrix<double>(J.transpose()) * J;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success) {
    throw std::runtime_error("HAC covariance: the information is singular");
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(cols, k);
  for (int j = 0; j < k; ++j) E(interest_col[static_cast<std::size_t>(j)], j) = 1.0;
  const Eigen::MatrixXd X = ldlt.solve(E);
  if (ldlt.info() != Eigen::Success || !X.allFinite()) {
    throw std::runtime_error("HAC covariance: the information is singular");
  }
  HacResult out;
  out.model.resize(k, k);
  for (int j = 0; j < k; ++j) out.model.row(j) = X.row(interest_col[static_cast<std::size_t>(j)]);
  out.model = 0.5 * (out.model + out.model.transpose()).eval();
  const Eigen::MatrixXd U = J * X;  // rows x k

  // Blocks by kind, in order; the priors keep their stated covariance.
  const std::size_t T = num_epochs;
  std::vector<Eigen::Index> offset(residual_blocks.size());
  std::vector<int> size(residual_blocks.size());
  std::map<std::string, std::vector<std::size_t>> by_kind;
  Eigen::Index row = 0;
  for (std::size_t b = 0; b < residual_blocks.size(); ++b) {
    const EpochResidualBlock& rb = residual_blocks[b];
    offset[b] = row;
    size[b] = P.GetCostFunctionForResidualBlock(rb.id)->num_residuals();
    row += size[b];
    if (rb.epoch >= 0 && static_cast<std::size_t>(rb.epoch) >= T) {
      throw std::runtime_error("HAC covariance: epoch out of range");
    }
    if (rb.epoch >= 0) by_kind[rb.kind].push_back(b);
  }
  // Residual degrees of freedom per kind: n_k - tr_k, tr_k the trace of the
  // hat matrix J H^-1 J^T over the kind's rows (Hutchinson's estimator with
  // Rademacher probes of a fixed seed).
  std::mt19937_64 rng(kProbeSeed);
  std::bernoulli_distribution coin(0.5);
  std::map<std::string, double> scale;  // residual factor sqrt(n_k / (n_k - tr_k)); 0: stated
  for (const auto& [name, list] : by_kind) {
    ResidualKindStats ks;
    ks.kind = name;
    ks.blocks = list.size();
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(crs.num_rows, options.trace_probes);
    for (std::size_t b : list) {
      ks.residuals += static_cast<std::size_t>(size[b]);
      const Eigen::Map<const Eigen::VectorXd> rb_r(r.data() + offset[b], size[b]);
      ks.mean_square += rb_r.squaredNorm();
      for (int c = 0; c < size[b]; ++c) {
        for (int q = 0; q < options.trace_probes; ++q) Z(offset[b] + c, q) = coin(rng) ? 1.0 : -1.0;
      }
    }
    const Eigen::MatrixXd W = J.transpose() * Z;
    const Eigen::MatrixXd Y = ldlt.solve(W);
    const double n_k = static_cast<double>(ks.residuals);
    ks.hat_trace = std::clamp(W.cwiseProduct(Y).sum() / options.trace_probes, 0.0, n_k);
    ks.dof_fraction = (n_k - ks.hat_trace) / n_k;
    ks.mean_square /= n_k;
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i + 1 < list.size(); ++i) {
      const int m = std::min(size[list[i]], size[list[i + 1]]);
      for (int c = 0; c < m; ++c) {
        const double a = r[static_cast<std::size_t>(offset[list[i]] + c)];
        num += a * r[static_cast<std::size_t>(offset[list[i + 1]] + c)];
        den += a * a;
      }
    }
    ks.lag1_correlation = den > 0.0 ? num / den : 0.0;
    ks.from_residuals = ks.dof_fraction >= options.min_dof_fraction;
    scale[name] = ks.from_residuals ? std::sqrt(1.0 / ks.dof_fraction) : 0.0;
    out.kinds.push_back(ks);
  }
  // Scores per epoch.
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(T), k);
  Eigen::MatrixXd stated = Eigen::MatrixXd::Zero(k, k);
  for (std::size_t b = 0; b < residual_blocks.size(); ++b) {
    const EpochResidualBlock& rb = residual_blocks[b];
    const auto Ub = U.middleRows(offset[b], size[b]);
    const double c = rb.epoch < 0 ? 0.0 : scale[rb.kind];
    if (c == 0.0) {
      stated += Ub.transpose() * Ub;
    } else {
      const Eigen::Map<const Eigen::VectorXd> rb_r(r.data() + offset[b], size[b]);
      s.row(rb.epoch) += c * (Ub.transpose() * rb_r).transpose();
    }
  }
  // Bandwidth on the standardised scores.
  double S = options.bandwidth;
  if (!(S > 0.0)) {
    Eigen::MatrixXd z = s;
    for (int a = 0; a < k; ++a) {
      const double sd = std::sqrt(z.col(a).squaredNorm() / std::max<double>(1.0, T));
      if (sd > 0.0) z.col(a) /= sd;
    }
    S = T > 2 ? AndrewsBandwidth(z) : 1.0;
  }
  S = std::clamp(S, 1.0, std::max(1.0, 0.5 * static_cast<double>(T)));
  out.bandwidth = S;
  Eigen::MatrixXd G = s.transpose() * s;
  for (Eigen::Index l = 1; static_cast<double>(l) < S && l < static_cast<Eigen::Index>(T); ++l) {
    const double w = 1.0 - static_cast<double>(l) / S;
    const Eigen::MatrixXd Gl =
        s.bottomRows(static_cast<Eigen::Index>(T) - l).transpose() * s.topRows(static_cast<Eigen::Index>(T) - l);
    G += w * (Gl + Gl.transpose());
  }
  out.residuals = static_cast<std::size_t>(crs.num_rows);
  out.parameters = static_cast<std::size_t>(cols);
  out.hac = stated + G;
  out.hac = 0.5 * (out.hac + out.hac.transpose()).eval();
  return out;
}

}  // namespace smoother
}  // namespace wheelins
