// Marginalization of the parameter blocks that leave a sliding window into a
// Gaussian prior on the blocks that stay (docs/smoother.md, "Sliding-window
// smoother").
//
// Frames, signs, units: wheelins/core/conventions.h. Parameter blocks follow
// factors/cost.h: a quaternion q_n_b[4] is Eigen storage (x, y, z, w) with
// ceres::EigenQuaternionManifold (left perturbation q <- Exp(d) (x) q,
// tangent d = half the EKF's phi); every other block is Euclidean.
//
// Maths. The residual blocks that touch a leaving block are linearised at
// the current estimate x0 on the tangent spaces,
//   r_i(x0 [+] dx) ~= r_i + J_i dx,  J_i = (d r_i / d x_ambient) PlusJacobian(x0),
// (robust losses: Triggs' correction, as Ceres' own, see LinearizedBlock in
// marginalization.cc), and summed into the Gauss-Newton system
//   H = sum J_i^T J_i,  b = sum J_i^T r_i,  cost ~= 1/2 dx^T H dx + b^T dx + c,
// ordered [m = leaving | k = kept]. Minimising over dx_m (the Schur
// complement) leaves
//   H* = H_kk - H_km H_mm^+ H_mk,   b* = b_k - H_km H_mm^+ b_m,
// the prior's information and gradient at x0_k. It is written in
// square-root form, H* = J*^T J*, r* = J*^-T b* (eigen-decomposition,
// H* = V diag(l) V^T, J* = diag(sqrt l) V^T, r* = diag(1/sqrt l) V^T b*, only
// the eigenvalues above the floor), and becomes the Ceres cost
//   r(x_k) = J* (x_k [-] x0_k) + r*,    1/2 |r|^2 = 1/2 dx^T H* dx + b*^T dx + c'
// with the manifold difference [-] (quaternion: Ceres' EigenQuaternionManifold
// Minus, Log(q q0^-1)); its Jacobian is exact at any x_k (the derivative of
// the Minus is taken by automatic differentiation, not approximated by
// its value at x0).
//
// Numerical robustness (what VINS-Mono's MarginalizationFactor users report,
// issues #22/#40: undocumented maths, #160: residual and the ambient/tangent
// Jacobian of the quaternion, #306/#432: crashes, negative eigenvalues):
//   - H is assembled from J^T J and symmetrised; H_mm^+ and the final
//     eigen-decomposition are taken on the Jacobi-scaled matrix
//     D H D, D = diag(H)^-1/2 (blocks of very different units, e.g. a gyro
//     bias of 1e-5 rad/s and a position of 100 m, would otherwise fall under
//     any absolute or relative floor); eigenvalues of the scaled matrix at
//     or below `eigenvalue_floor` (relative to its largest) are dropped
//     (pseudo-inverse of H_mm, rank-deficient prior), never square-rooted
//     when negative: roundoff cannot produce a NaN.
//   - Every residual and Jacobian is checked to be finite; a failed
//     Evaluate, a non-finite value, a leaving block that no residual
//     touches, a block used with two sizes, an unsupported manifold, or no
//     residual at all throw MarginalizationError naming the residual's label
//     (the caller gives a time and factor name) and the cause.
//   - A prior without any kept block, or whose information is all below the
//     floor, is valid and empty (Prior::empty(), rank 0): the caller simply
//     adds no cost.
//
// Consistency choice: first-estimate Jacobians for the prior. The prior's
// J* and linearisation point x0_k are frozen when it is made (a later
// solve moves x_k, and only the residual follows, through x_k [-] x0_k);
// the prior is never re-linearised, because its information H* belongs to
// x0 and moving it would invent information (the known inconsistency of
// re-linearising a marginal). The factors still in the window are
// re-linearised at each solve by Ceres (as VINS-Mono and OKVIS do), so a
// kept block has two linearisation points: x0_k in the prior and the
// current estimate in its other factors. Options::first_estimates makes the
// NEXT marginalization evaluate the Jacobians of a block that is in the
// current prior at that prior's x0 (the block's first estimate, as in the
// FEJ-EKF of Huang et al.), with the residuals at the current estimate, so
// that the information carried on across marginalizations is computed at
// one point per state; docs/smoother.md measures the NEES with and without.
//
// A square-root (QR) marginalization (Demmel et al., "Square root
// marginalization for sliding-window bundle adjustment", 2021) would avoid
// forming H at all; the scaled eigen-decomposition was chosen because its
// floor is explicit and testable, and measured accurate enough (the linear
// toy of tests/test_smoother_marginalization.cc reproduces the batch
// solution to 1e-9).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ceres {
class Problem;
}

namespace wheelins {
namespace smoother {

// A marginalization that cannot be made; the message names the residual
// block (its label: time and factor) and the cause.
class MarginalizationError : public std::runtime_error {
 public:
  explicit MarginalizationError(const std::string& what) : std::runtime_error(what) {}
};

// How a block's difference x [-] x0 is taken.
enum class BlockGeometry { kEuclidean, kEigenQuaternion };

struct MarginalizationOptions {
  // Eigenvalues of the Jacobi-scaled H_mm and H* at or below this fraction
  // of the largest are dropped (header). The scaled matrices have a unit
  // diagonal, so the largest eigenvalue is between 1 and their size.
  double eigenvalue_floor = 1e-12;
  // Evaluate the Jacobians of blocks with a registered first estimate at
  // that estimate (header, "Consistency choice").
  bool first_estimates = false;
};

// The prior over the kept blocks: r(x) = J (x [-] x0) + r0.
struct MarginalPrior {
  struct Block {
    double* values = nullptr;      // the block in the caller's problem
    BlockGeometry geometry = BlockGeometry::kEuclidean;
    int ambient_size = 0;
    int tangent_size = 0;
    int tangent_offset = 0;        // its columns in J
    Eigen::VectorXd x0;            // linearisation point (ambient)
  };
  std::vector<Block> blocks;
  Eigen::MatrixXd J;     // rank x (sum of tangent sizes)
  Eigen::VectorXd r0;    // rank
  int dropped_eigenvalues = 0;    // of H* (below the floor)
  int dropped_leaving = 0;        // of H_mm (unobserved leaving directions)

  bool empty() const { return blocks.empty() || J.rows() == 0; }
  int rank() const { return static_cast<int>(J.rows()); }
  int tangent_dim() const { return static_cast<int>(J.cols()); }
  // The information H* = J^T J and gradient J^T r0 at x0 (tests).
  Eigen::MatrixXd Information() const { return J.transpose() * J; }
  // Parameter-block pointers in the order of the cost's blocks.
  std::vector<double*> ParameterBlocks() const;
};

// Ceres cost of a MarginalPrior (residual J (x [-] x0) + r0, exact
// Jacobians with respect to the ambient parameters; use each block with the
// manifold of its geometry). Holds its own copy of the prior.
class MarginalPriorCost : public ceres::CostFunction {
 public:
  explicit MarginalPriorCost(MarginalPrior prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const MarginalPrior& prior() const { return prior_; }

 private:
  MarginalPrior prior_;
};

// x [-] x0 on a block's tangent space (Ceres' EigenQuaternionManifold::Minus
// for a quaternion, Log(x x0^-1) with the half-angle tangent).
void BlockMinus(BlockGeometry geometry, int ambient_size, const double* x, const double* x0,
                double* dx);

// Collects the residual blocks of one marginalization and computes the prior.
class Marginalizer {
 public:
  // A residual block. `cost` and `loss` (may be null) are not owned and must
  // live until Compute() returns; `label` names it in errors (e.g.
  // "IMU factor 12.50..13.00 s").
  void AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                        const std::vector<double*>& blocks, const std::string& label);
  // A block's manifold: nullptr or a Euclidean manifold, or
  // ceres::EigenQuaternionManifold (anything else: MarginalizationError at
  // Compute). Blocks without one are Euclidean.
  void SetManifold(const double* block, const ceres::Manifold* manifold);
  // A block held constant: not estimated, neither marginalised nor kept.
  void SetConstant(const double* block);
  // A block that leaves (is marginalised).
  void Marginalize(const double* block);
  // A block's first estimate (used with Options::first_estimates).
  void SetFirstEstimate(const double* block, const Eigen::VectorXd& x0);

  // Adds every residual block of `problem` that touches a block in
  // `leaving`, with the problem's manifolds and constant blocks, and marks
  // `leaving` as marginalised. `labels` (may be empty) names residual blocks.
  using Labeler = std::function<std::string(const ceres::CostFunction*)>;
  void AddFromProblem(const ceres::Problem& problem, const std::vector<double*>& leaving,
                      const Labeler& labels = nullptr);

  // Linearises at the blocks' current values and returns the prior on the
  // kept blocks (order: first appearance in the residual blocks). Throws
  // MarginalizationError (header).
  MarginalPrior Compute(const MarginalizationOptions& options = MarginalizationOptions()) const;
  // The whole linearised system in the same square-root form, nothing
  // marginalised (a marginal information: the sliding window's covariance
  // of its newest node). Throws as Compute, except that no block needs to
  // leave.
  MarginalPrior Linearize(const MarginalizationOptions& options = MarginalizationOptions()) const;

  std::size_t num_residual_blocks() const { return residuals_.size(); }

 private:
  struct Residual {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
    std::string label;
  };
  MarginalPrior Reduce(const MarginalizationOptions& options, bool need_leaving) const;
  std::vector<Residual> residuals_;
  std::map<const double*, const ceres::Manifold*> manifolds_;
  std::map<const double*, bool> constant_;
  std::map<const double*, bool> leaving_;
  std::map<const double*, Eigen::VectorXd> first_estimates_;
};

}  // namespace smoother
}  // namespace wheelins
