// The sliding window's marginals (sliding_window.h): the prior that the
// oldest node leaves when it is marginalised (Leave), and the covariance of
// the newest node (NewestCovariance): a sparse
// Cholesky factor of the window's information in chain order, or, when that
// fails or window.covariance_by_elimination is set, an elimination along the
// chain with pseudo-inverses (docs/smoother.md). The rest of the window is in
// sliding_window.cc, the run over a whole file in window_run.cc.
#include <ceres/ceres.h>

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/marginalization.h"
#include "wheelins/smoother/sliding_window.h"
#include "window_node.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr int kBlock = 3;  // a 3-vector block

// Puts the tangent covariance T of the node blocks a, b (their rows and
// columns at offsets ta, tb) at their error states in P (kNodeBlocks,
// graph_factors.h); blocks that are not x's are skipped.
void PlaceNodeBlock(const Node& x, const double* a, const double* b, const Eigen::MatrixXd& T,
                    Eigen::Index ta, Eigen::Index tb, NodeCovariance* P) {
  const int ia = NodeBlockIndex(x, a), ib = NodeBlockIndex(x, b);
  if (ia < 0 || ib < 0) return;
  const NodeBlock& ba = kNodeBlocks[ia];
  const NodeBlock& bb = kNodeBlocks[ib];
  P->block<kBlock, kBlock>(ba.error_index, bb.error_index) =
      ba.error_per_tangent * bb.error_per_tangent * T.block(ta, tb, kBlock, kBlock);
}

}  // namespace

void SlidingWindowSmoother::Leave(bool marginalize) {
  WNode& old = *nodes_.front();
  EmitSmoothed(old);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double*> blocks = Blocks(&old);
  if (marginalize) {
    Marginalizer mz;
    mz.AddFromProblem(*problem_, blocks, [this](const ceres::CostFunction* c) {
      const auto it = labels_.find(c);
      return it == labels_.end() ? std::string("a factor") : it->second;
    });
    if (window_.first_estimates) {
      for (const auto& fe : prior_x0_) mz.SetFirstEstimate(fe.first, fe.second);
    }
    MarginalizationOptions mo;
    mo.first_estimates = window_.first_estimates;
    const MarginalPrior mp = mz.Compute(mo);
    for (double* b : blocks) problem_->RemoveParameterBlock(b);
    if (prior_cost_ != nullptr) labels_.erase(prior_cost_);
    prior_cost_ = nullptr;
    prior_x0_.clear();
    if (!mp.empty()) {
      auto* cost = new MarginalPriorCost(mp);
      problem_->AddResidualBlock(cost, nullptr, mp.ParameterBlocks());
      labels_[cost] = "marginalization prior (from the node at " + GraphTimeString(old.node.t) + ")";
      prior_cost_ = cost;
      for (const MarginalPrior::Block& b : mp.blocks) prior_x0_[b.values] = b.x0;
    }
    ++stats_.marginalizations;
    stats_.marginalization_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } else {
    for (double* b : blocks) problem_->RemoveParameterBlock(b);
    ++stats_.dropped_nodes;
    // Gauge of the window: the new oldest node is held at its estimate.
    WNode& next = *nodes_[1];
    for (double* b : Blocks(&next)) problem_->SetParameterBlockConstant(b);
    next.held_constant = true;
  }
  for (const ceres::CostFunction* c : old.costs) labels_.erase(c);
  nodes_.pop_front();
}

NodeCovariance SlidingWindowSmoother::NewestCovariance() {
  if (!window_.covariance_by_elimination) {
    NodeCovariance P;
    if (NewestCovarianceByCholesky(&P)) return P;
  }
  return NewestCovarianceByElimination();
}

// The newest node's marginal covariance from one evaluation of the window's
// Jacobian J at the current estimate (on the tangent spaces, robust losses
// corrected as Ceres does), H = J^T J with the nodes in window order and
// the newest last, Jacobi-scaled (D H D, D = diag(H)^-1/2), and a sparse
// Cholesky factor L L^T of it in that natural order: the covariance of the
// last block is (L_bb L_bb^T)^-1 (L is block lower triangular). The window's
// H is block tridiagonal (every factor links a node to the next one; the
// marginalization prior is on the oldest node), so the natural order makes
// no fill-in. Returns false (the caller then eliminates along the chain,
// with pseudo-inverses) when the Cholesky factorisation fails.
bool SlidingWindowSmoother::NewestCovarianceByCholesky(NodeCovariance* P_out) {
  std::vector<double*> blocks;
  std::vector<int> tangent;
  for (const auto& n : nodes_) {
    for (double* b : Blocks(n.get())) {
      if (!problem_->HasParameterBlock(b) || problem_->IsParameterBlockConstant(b)) continue;
      blocks.push_back(b);
      tangent.push_back(problem_->ParameterBlockTangentSize(b));
    }
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = options_.threads;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!problem_->Evaluate(eo, &cost, nullptr, nullptr, &crs) || !std::isfinite(cost)) return false;
  using Sparse = Eigen::SparseMatrix<double>;
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> J(
      crs.num_rows, crs.num_cols, static_cast<Eigen::Index>(crs.values.size()), crs.rows.data(),
      crs.cols.data(), crs.values.data());
  const Sparse J_col = J;
  Sparse H = J_col.transpose() * J_col;
  const Eigen::Index n = H.rows();
  Eigen::VectorXd d(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double h = H.coeff(k, k);
    if (!(h > 0.0) || !std::isfinite(h)) return false;
    d(k) = 1.0 / std::sqrt(h);
  }
  H = d.asDiagonal() * H * d.asDiagonal();
  Eigen::SimplicialLLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> llt(H);
  if (llt.info() != Eigen::Success) return false;
  // The newest node's blocks: the last columns.
  const Node& x = nodes_.back()->node;
  const std::vector<double*> newest = Blocks(nodes_.back().get());
  int m = 0;
  std::vector<std::pair<const double*, int>> offsets;  // block, its column in the last m
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (std::find(newest.begin(), newest.end(), blocks[k]) == newest.end()) continue;
    offsets.push_back({blocks[k], m});
    m += tangent[k];
  }
  const Eigen::MatrixXd L_bb = Eigen::MatrixXd(llt.matrixL()).bottomRightCorner(m, m);
  const Eigen::MatrixXd L_inv =
      L_bb.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd d_b = d.tail(m);
  const Eigen::MatrixXd T = d_b.asDiagonal() * (L_inv.transpose() * L_inv) * d_b.asDiagonal();
  *P_out = NodeCovariance::Zero();
  for (const auto& a : offsets) {
    for (const auto& b : offsets) PlaceNodeBlock(x, a.first, b.first, T, a.second, b.second, P_out);
  }
  return P_out->allFinite();
}

NodeCovariance SlidingWindowSmoother::NewestCovarianceByElimination() {
  const std::size_t N = nodes_.size();
  std::unordered_map<const double*, std::size_t> owner;
  for (std::size_t i = 0; i < N; ++i) {
    for (double* b : Blocks(nodes_[i].get())) owner[b] = i;
  }
  const auto label = [this](const ceres::CostFunction* c) {
    const auto it = labels_.find(c);
    return it == labels_.end() ? std::string("a factor") : it->second;
  };
  // Forward elimination along the chain: node i's factors that touch no
  // older node, with the running prior, are marginalised onto node i + 1.
  std::unique_ptr<MarginalPriorCost> running;
  MarginalPrior last;
  for (std::size_t i = 0; i < N; ++i) {
    Marginalizer mz;
    if (running) {
      mz.AddResidualBlock(running.get(), nullptr, running->prior().ParameterBlocks(),
                          "running marginal");
      for (const MarginalPrior::Block& b : running->prior().blocks) {
        if (b.geometry == BlockGeometry::kEigenQuaternion) {
          mz.SetManifold(b.values, quaternion_manifold_.get());
        }
      }
    }
    std::unordered_set<ceres::ResidualBlockId> seen;
    std::vector<double*> blocks = Blocks(nodes_[i].get());
    for (double* b : blocks) {
      if (problem_->IsParameterBlockConstant(b)) mz.SetConstant(b);
      std::vector<ceres::ResidualBlockId> ids;
      problem_->GetResidualBlocksForParameterBlock(b, &ids);
      for (ceres::ResidualBlockId id : ids) {
        if (!seen.insert(id).second) continue;
        std::vector<double*> pbs;
        problem_->GetParameterBlocksForResidualBlock(id, &pbs);
        bool older = false;
        for (double* p : pbs) {
          const auto it = owner.find(p);
          if (it != owner.end() && it->second < i) older = true;
        }
        if (older) continue;
        const ceres::CostFunction* cost = problem_->GetCostFunctionForResidualBlock(id);
        mz.AddResidualBlock(cost, problem_->GetLossFunctionForResidualBlock(id), pbs, label(cost));
        for (double* p : pbs) {
          mz.SetManifold(p, problem_->GetManifold(p));
          if (problem_->IsParameterBlockConstant(p)) mz.SetConstant(p);
        }
      }
    }
    if (i + 1 == N) {
      if (mz.num_residual_blocks() == 0) break;
      last = mz.Linearize();
      break;
    }
    for (double* b : blocks) mz.Marginalize(b);
    if (mz.num_residual_blocks() == 0) {
      running.reset();
      continue;
    }
    MarginalPrior mp = mz.Compute();
    if (mp.empty()) {
      running.reset();
    } else {
      running = std::make_unique<MarginalPriorCost>(std::move(mp));
    }
  }
  NodeCovariance P = NodeCovariance::Zero();
  if (last.empty()) return P;
  const Eigen::MatrixXd H = last.Information();
  const Eigen::MatrixXd T = H.completeOrthogonalDecomposition().pseudoInverse();
  const Node& x = nodes_.back()->node;
  for (const MarginalPrior::Block& a : last.blocks) {
    for (const MarginalPrior::Block& b : last.blocks) {
      PlaceNodeBlock(x, a.values, b.values, T, a.tangent_offset, b.tangent_offset, &P);
    }
  }
  return P;
}

}  // namespace smoother
}  // namespace wheelins
