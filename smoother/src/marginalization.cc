// Marginalization into a square-root-information prior (marginalization.h).
#include "wheelins/smoother/marginalization.h"

#include <ceres/jet.h>
#include <ceres/problem.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace wheelins {
namespace smoother {
namespace {

constexpr int kQuatAmbient = 4;
constexpr int kQuatTangent = 3;
// Eigen quaternion storage (factors/cost.h).
constexpr int kQx = 0;
constexpr int kQy = 1;
constexpr int kQz = 2;
constexpr int kQw = 3;
// |u| of the relative quaternion below which Log is taken to first order
// (u / w): its error is O(|u|^3), and the derivative stays finite at u = 0.
constexpr double kSmallAngle = 1e-10;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Log(x x0^-1) as Ceres' EigenQuaternionManifold::Minus: the tangent
// theta u/|u|, theta = atan2(|u|, w) of the product's vector u and scalar w.
template <typename T>
void QuaternionMinus(const T* x, const double* x0, T* dx) {
  using std::atan2;
  using std::sqrt;
  // x0^-1 = conjugate / |x0|^2 (Ceres divides by the squared norm too).
  const double n2 = x0[kQx] * x0[kQx] + x0[kQy] * x0[kQy] + x0[kQz] * x0[kQz] + x0[kQw] * x0[kQw];
  const double iw = x0[kQw] / n2, ix = -x0[kQx] / n2, iy = -x0[kQy] / n2, iz = -x0[kQz] / n2;
  // Hamilton product x (x) x0^-1.
  const T w = x[kQw] * iw - x[kQx] * ix - x[kQy] * iy - x[kQz] * iz;
  const T ux = x[kQw] * ix + x[kQx] * iw + x[kQy] * iz - x[kQz] * iy;
  const T uy = x[kQw] * iy - x[kQx] * iz + x[kQy] * iw + x[kQz] * ix;
  const T uz = x[kQw] * iz + x[kQx] * iy - x[kQy] * ix + x[kQz] * iw;
  const T u2 = ux * ux + uy * uy + uz * uz;
  T scale;
  if (u2 < T(kSmallAngle * kSmallAngle)) {
    scale = T(1.0) / w;
  } else {
    const T u = sqrt(u2);
    scale = atan2(u, w) / u;
  }
  dx[0] = scale * ux;
  dx[1] = scale * uy;
  dx[2] = scale * uz;
}

int TangentSize(BlockGeometry g, int ambient) {
  return g == BlockGeometry::kEigenQuaternion ? kQuatTangent : ambient;
}

template <int N>
bool IsEuclideanOfSize(const ceres::Manifold* m) {
  return dynamic_cast<const ceres::EuclideanManifold<N>*>(m) != nullptr;
}

bool IsEuclidean(const ceres::Manifold* m) {
  return m == nullptr || IsEuclideanOfSize<ceres::DYNAMIC>(m) || IsEuclideanOfSize<1>(m) ||
         IsEuclideanOfSize<2>(m) || IsEuclideanOfSize<3>(m) || IsEuclideanOfSize<4>(m) ||
         IsEuclideanOfSize<5>(m) || IsEuclideanOfSize<6>(m) || IsEuclideanOfSize<9>(m);
}

// Inverse square roots of a symmetric PSD matrix's diagonal (1 where the
// diagonal is not positive: an unobserved coordinate).
Eigen::VectorXd JacobiScale(const Eigen::MatrixXd& H) {
  Eigen::VectorXd d(H.rows());
  for (int i = 0; i < H.rows(); ++i) d(i) = H(i, i) > 0.0 ? 1.0 / std::sqrt(H(i, i)) : 1.0;
  return d;
}

struct ScaledEigen {
  Eigen::VectorXd d;        // Jacobi scale
  Eigen::VectorXd lambda;   // kept eigenvalues of D H D
  Eigen::MatrixXd V;        // their eigenvectors (columns)
  int dropped = 0;
};

// Eigen-decomposition of D H D keeping the eigenvalues above floor * max.
ScaledEigen DecomposeScaled(const Eigen::MatrixXd& H, double floor) {
  ScaledEigen out;
  out.d = JacobiScale(H);
  const Eigen::MatrixXd S = out.d.asDiagonal() * H * out.d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (S + S.transpose()));
  if (es.info() != Eigen::Success) {
    throw MarginalizationError("marginalization: eigen-decomposition did not converge");
  }
  const Eigen::VectorXd& l = es.eigenvalues();
  const double lmax = l.size() > 0 ? l.maxCoeff() : 0.0;
  std::vector<int> keep;
  for (int i = 0; i < l.size(); ++i) {
    if (lmax > 0.0 && l(i) > floor * lmax) keep.push_back(i);
  }
  out.dropped = static_cast<int>(l.size() - keep.size());
  out.lambda.resize(static_cast<int>(keep.size()));
  out.V.resize(H.rows(), static_cast<int>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) {
    out.lambda(static_cast<int>(j)) = l(keep[j]);
    out.V.col(static_cast<int>(j)) = es.eigenvectors().col(keep[j]);
  }
  return out;
}

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

void BlockMinus(BlockGeometry geometry, int ambient_size, const double* x, const double* x0,
                double* dx) {
  if (geometry == BlockGeometry::kEigenQuaternion) {
    QuaternionMinus(x, x0, dx);
    return;
  }
  for (int i = 0; i < ambient_size; ++i) dx[i] = x[i] - x0[i];
}

std::vector<double*> MarginalPrior::ParameterBlocks() const {
  std::vector<double*> out;
  out.reserve(blocks.size());
  for (const Block& b : blocks) out.push_back(b.values);
  return out;
}

MarginalPriorCost::MarginalPriorCost(MarginalPrior prior) : prior_(std::move(prior)) {
  set_num_residuals(prior_.rank());
  for (const MarginalPrior::Block& b : prior_.blocks) {
    mutable_parameter_block_sizes()->push_back(b.ambient_size);
  }
}

bool MarginalPriorCost::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const int n = prior_.tangent_dim();
  Eigen::VectorXd dx(n);
  for (std::size_t i = 0; i < prior_.blocks.size(); ++i) {
    const MarginalPrior::Block& b = prior_.blocks[i];
    BlockMinus(b.geometry, b.ambient_size, parameters[i], b.x0.data(),
               dx.data() + b.tangent_offset);
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, prior_.rank());
  r = prior_.J * dx + prior_.r0;
  if (jacobians == nullptr) return r.allFinite();
  for (std::size_t i = 0; i < prior_.blocks.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const MarginalPrior::Block& b = prior_.blocks[i];
    Eigen::Map<RowMajor> Ji(jacobians[i], prior_.rank(), b.ambient_size);
    const auto Jb = prior_.J.middleCols(b.tangent_offset, b.tangent_size);
    if (b.geometry == BlockGeometry::kEuclidean) {
      Ji = Jb;
      continue;
    }
    // d(x [-] x0)/dx (3 x 4) by automatic differentiation of the Minus.
    using Jet = ceres::Jet<double, kQuatAmbient>;
    Jet xq[kQuatAmbient], d[kQuatTangent];
    for (int k = 0; k < kQuatAmbient; ++k) xq[k] = Jet(parameters[i][k], k);
    QuaternionMinus(xq, b.x0.data(), d);
    Eigen::Matrix<double, kQuatTangent, kQuatAmbient> D;
    for (int k = 0; k < kQuatTangent; ++k) D.row(k) = d[k].v.transpose();
    Ji = Jb * D;
  }
  return r.allFinite();
}

void Marginalizer::AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                    const std::vector<double*>& blocks, const std::string& label) {
  residuals_.push_back({cost, loss, blocks, label});
}

void Marginalizer::SetManifold(const double* block, const ceres::Manifold* manifold) {
  manifolds_[block] = manifold;
}

void Marginalizer::SetConstant(const double* block) { constant_[block] = true; }

void Marginalizer::Marginalize(const double* block) { leaving_[block] = true; }

void Marginalizer::SetFirstEstimate(const double* block, const Eigen::VectorXd& x0) {
  first_estimates_[block] = x0;
}

void Marginalizer::AddFromProblem(const ceres::Problem& problem, const std::vector<double*>& leaving,
                                  const Labeler& labels) {
  std::map<ceres::ResidualBlockId, bool> seen;
  for (double* block : leaving) {
    Marginalize(block);
    if (!problem.HasParameterBlock(block)) continue;  // reported by Compute (untouched)
    std::vector<ceres::ResidualBlockId> ids;
    problem.GetResidualBlocksForParameterBlock(block, &ids);
    for (ceres::ResidualBlockId id : ids) {
      if (seen[id]) continue;
      seen[id] = true;
      std::vector<double*> blocks;
      problem.GetParameterBlocksForResidualBlock(id, &blocks);
      const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
      const std::string label = labels ? labels(cost) : std::string("residual block");
      AddResidualBlock(cost, problem.GetLossFunctionForResidualBlock(id), blocks, label);
      for (double* b : blocks) {
        SetManifold(b, problem.GetManifold(b));
        if (problem.IsParameterBlockConstant(b)) SetConstant(b);
      }
    }
  }
}

MarginalPrior Marginalizer::Compute(const MarginalizationOptions& options) const {
  return Reduce(options, true);
}

MarginalPrior Marginalizer::Linearize(const MarginalizationOptions& options) const {
  return Reduce(options, false);
}

MarginalPrior Marginalizer::Reduce(const MarginalizationOptions& options, bool need_leaving) const {
  if (residuals_.empty()) {
    throw MarginalizationError("marginalization: no residual block touches the leaving blocks");
  }
  if (need_leaving && leaving_.empty()) {
    throw MarginalizationError("marginalization: no block to marginalise");
  }
  if (!(options.eigenvalue_floor >= 0.0 && options.eigenvalue_floor < 1.0)) {
    throw MarginalizationError("marginalization: eigenvalue_floor must be in [0, 1)");
  }

  // Blocks: sizes, geometry, leaving ones first.
  struct Info {
    int ambient = 0;
    int tangent = 0;
    BlockGeometry geometry = BlockGeometry::kEuclidean;
    int offset = -1;
    bool leaving = false;
  };
  std::map<const double*, Info> info;
  std::vector<double*> order_leaving, order_kept;
  for (const Residual& res : residuals_) {
    const std::vector<int32_t>& sizes = res.cost->parameter_block_sizes();
    if (sizes.size() != res.blocks.size()) {
      throw MarginalizationError("marginalization: " + res.label + ": " +
                                 std::to_string(res.blocks.size()) + " blocks given, the cost has " +
                                 std::to_string(sizes.size()));
    }
    for (std::size_t j = 0; j < sizes.size(); ++j) {
      double* b = res.blocks[j];
      if (b == nullptr) throw MarginalizationError("marginalization: " + res.label + ": null block");
      if (constant_.count(b) != 0) continue;
      auto it = info.find(b);
      if (it != info.end()) {
        if (it->second.ambient != sizes[j]) {
          throw MarginalizationError("marginalization: " + res.label + ": block " +
                                     std::to_string(j) + " used with sizes " +
                                     std::to_string(it->second.ambient) + " and " +
                                     std::to_string(sizes[j]));
        }
        continue;
      }
      Info in;
      in.ambient = sizes[j];
      const auto m = manifolds_.find(b);
      const ceres::Manifold* manifold = m == manifolds_.end() ? nullptr : m->second;
      if (dynamic_cast<const ceres::EigenQuaternionManifold*>(manifold) != nullptr) {
        if (sizes[j] != kQuatAmbient) {
          throw MarginalizationError("marginalization: " + res.label +
                                     ": a quaternion block must have 4 entries");
        }
        in.geometry = BlockGeometry::kEigenQuaternion;
      } else if (!IsEuclidean(manifold)) {
        throw MarginalizationError("marginalization: " + res.label + ": block " +
                                   std::to_string(j) +
                                   " has a manifold other than Euclidean or "
                                   "EigenQuaternionManifold (not supported)");
      }
      in.tangent = TangentSize(in.geometry, in.ambient);
      in.leaving = leaving_.count(b) != 0;
      (in.leaving ? order_leaving : order_kept).push_back(b);
      info[b] = in;
    }
  }
  for (const auto& l : leaving_) {
    if (info.count(l.first) == 0 && constant_.count(l.first) == 0) {
      throw MarginalizationError(
          "marginalization: a leaving block is touched by no residual block (nothing to "
          "marginalise it with)");
    }
  }
  int n = 0;
  for (double* b : order_leaving) {
    info[b].offset = n;
    n += info[b].tangent;
  }
  const int m = n;
  for (double* b : order_kept) {
    info[b].offset = n;
    n += info[b].tangent;
  }
  const int k = n - m;

  // Gauss-Newton system on the tangent spaces.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const Residual& res : residuals_) {
    const int nr = res.cost->num_residuals();
    const std::size_t nb = res.blocks.size();
    const std::vector<int32_t>& sizes = res.cost->parameter_block_sizes();
    // The point of the Jacobians: the current values, or first estimates.
    std::vector<std::vector<double>> fej(nb);
    std::vector<const double*> jac_point(nb);
    bool any_fej = false;
    for (std::size_t j = 0; j < nb; ++j) {
      jac_point[j] = res.blocks[j];
      const auto fe = first_estimates_.find(res.blocks[j]);
      if (options.first_estimates && fe != first_estimates_.end() &&
          fe->second.size() == sizes[j]) {
        fej[j].assign(fe->second.data(), fe->second.data() + sizes[j]);
        jac_point[j] = fej[j].data();
        any_fej = true;
      }
    }
    Eigen::VectorXd r(nr);
    std::vector<RowMajor> Ja(nb);
    std::vector<double*> jptr(nb, nullptr);
    for (std::size_t j = 0; j < nb; ++j) {
      if (info.count(res.blocks[j]) == 0) continue;  // constant
      Ja[j].resize(nr, sizes[j]);
      jptr[j] = Ja[j].data();
    }
    const std::vector<const double*> current(res.blocks.begin(), res.blocks.end());
    bool ok = res.cost->Evaluate(jac_point.data(), r.data(), jptr.data());
    if (ok && any_fej) ok = res.cost->Evaluate(current.data(), r.data(), nullptr);
    if (!ok) {
      throw MarginalizationError("marginalization: " + res.label +
                                 ": the cost function could not be evaluated");
    }
    if (!r.allFinite()) {
      throw MarginalizationError("marginalization: " + res.label + ": non-finite residual");
    }
    // Tangent Jacobians.
    std::vector<Eigen::MatrixXd> Jt(nb);
    for (std::size_t j = 0; j < nb; ++j) {
      if (jptr[j] == nullptr) continue;
      if (!AllFinite(Ja[j].data(), static_cast<int>(Ja[j].size()))) {
        std::ostringstream os;
        os << "marginalization: " << res.label << ": non-finite Jacobian (block " << j << ")";
        throw MarginalizationError(os.str());
      }
      const Info& in = info[res.blocks[j]];
      if (in.geometry == BlockGeometry::kEigenQuaternion) {
        RowMajor P(kQuatAmbient, kQuatTangent);
        ceres::EigenQuaternionManifold().PlusJacobian(jac_point[j], P.data());
        Jt[j] = Ja[j] * P;
      } else {
        Jt[j] = Ja[j];
      }
    }
    // Robust loss: Triggs' correction (as Ceres' Corrector).
    if (res.loss != nullptr) {
      const double s = r.squaredNorm();
      double rho[3];
      res.loss->Evaluate(s, rho);
      if (!(rho[1] > 0.0) || !std::isfinite(rho[1]) || !std::isfinite(rho[2])) {
        throw MarginalizationError("marginalization: " + res.label +
                                   ": the robust loss has a non-positive or non-finite slope");
      }
      const double sqrt_rho1 = std::sqrt(rho[1]);
      double residual_scale = sqrt_rho1, alpha_over_s = 0.0;
      if (s > 0.0 && rho[2] > 0.0) {
        const double D = 1.0 + 2.0 * s * rho[2] / rho[1];
        const double alpha = 1.0 - std::sqrt(D);
        residual_scale = sqrt_rho1 / (1.0 - alpha);
        alpha_over_s = alpha / s;
      }
      for (std::size_t j = 0; j < nb; ++j) {
        if (Jt[j].size() == 0) continue;
        Jt[j] = sqrt_rho1 * (Jt[j] - alpha_over_s * r * (r.transpose() * Jt[j]));
      }
      r *= residual_scale;
    }
    for (std::size_t a = 0; a < nb; ++a) {
      if (Jt[a].size() == 0) continue;
      const int oa = info[res.blocks[a]].offset;
      g.segment(oa, Jt[a].cols()) += Jt[a].transpose() * r;
      for (std::size_t c = 0; c < nb; ++c) {
        if (Jt[c].size() == 0) continue;
        const int oc = info[res.blocks[c]].offset;
        H.block(oa, oc, Jt[a].cols(), Jt[c].cols()) += Jt[a].transpose() * Jt[c];
      }
    }
  }
  H = 0.5 * (H + H.transpose());

  MarginalPrior prior;
  // Schur complement with the scaled pseudo-inverse of H_mm.
  Eigen::MatrixXd Hs = H.bottomRightCorner(k, k);
  Eigen::VectorXd gs = g.tail(k);
  if (m > 0) {
    const ScaledEigen em = DecomposeScaled(H.topLeftCorner(m, m), options.eigenvalue_floor);
    prior.dropped_leaving = em.dropped;
    // H_mm^+ = D V L^-1 V^T D, applied as W = L^-1/2 V^T D.
    const Eigen::MatrixXd W =
        em.lambda.cwiseSqrt().cwiseInverse().asDiagonal() * em.V.transpose() * em.d.asDiagonal();
    const Eigen::MatrixXd WHmk = W * H.topRightCorner(m, k);
    const Eigen::VectorXd Wgm = W * g.head(m);
    Hs -= WHmk.transpose() * WHmk;
    Hs = 0.5 * (Hs + Hs.transpose());
    gs -= WHmk.transpose() * Wgm;
  }
  if (k == 0) return prior;
  if (!Hs.allFinite() || !gs.allFinite()) {
    throw MarginalizationError("marginalization: the Schur complement is not finite");
  }

  // Square-root form of the prior.
  const ScaledEigen ek = DecomposeScaled(Hs, options.eigenvalue_floor);
  prior.dropped_eigenvalues = ek.dropped;
  const Eigen::VectorXd sqrt_l = ek.lambda.cwiseSqrt();
  prior.J = sqrt_l.asDiagonal() * ek.V.transpose() * ek.d.cwiseInverse().asDiagonal();
  prior.r0 = sqrt_l.cwiseInverse().asDiagonal() * ek.V.transpose() * ek.d.asDiagonal() * gs;
  for (double* b : order_kept) {
    const Info& in = info[b];
    MarginalPrior::Block blk;
    blk.values = b;
    blk.geometry = in.geometry;
    blk.ambient_size = in.ambient;
    blk.tangent_size = in.tangent;
    blk.tangent_offset = in.offset - m;
    blk.x0 = Eigen::Map<const Eigen::VectorXd>(b, in.ambient);
    // A kept block with a first estimate keeps it as the linearisation
    // point; r0 moves so that the residual at the current value is unchanged.
    const auto fe = first_estimates_.find(b);
    if (options.first_estimates && fe != first_estimates_.end() &&
        fe->second.size() == in.ambient) {
      Eigen::VectorXd d(in.tangent);
      BlockMinus(in.geometry, in.ambient, b, fe->second.data(), d.data());
      prior.r0 -= prior.J.middleCols(blk.tangent_offset, in.tangent) * d;
      blk.x0 = fe->second;
    }
    prior.blocks.push_back(blk);
  }
  if (prior.J.rows() == 0) prior.blocks.clear();  // no information: empty
  return prior;
}

}  // namespace smoother
}  // namespace wheelins
