// Marginalization into a square-root prior (smoother/marginalization.h):
//   - linear-Gaussian chain: marginalising the oldest states one at a time
//     (each prior marginalised again with the next state) and solving the
//     rest reproduces the full batch solution to 1e-9, from a linearisation
//     point away from the solution too (the prior's r0 carries the gradient);
//   - the prior's Jacobians (quaternion block kept, through
//     ceres::EigenQuaternionManifold, away from x0) match numeric
//     differentiation (ceres::GradientChecker);
//   - the quaternion difference is Ceres' Minus;
//   - a robust loss is linearised as Ceres does (prior's minimum = joint);
//   - degenerate input gives a clear MarginalizationError or a documented
//     empty prior, never a NaN.
// Conventions: wheelins/core/conventions.h.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "wheelins/smoother/marginalization.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr int kDim = 3;  // state size of the linear chain
using Vec = Eigen::Matrix<double, kDim, 1>;
using Mat = Eigen::Matrix<double, kDim, kDim>;

// r = S (A x - z) on one state.
class UnaryLinear : public ceres::SizedCostFunction<kDim, kDim> {
 public:
  UnaryLinear(const Mat& S, const Mat& A, const Vec& z) : S_(S), A_(A), z_(z) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Vec> res(r);
    res = S_ * (A_ * Eigen::Map<const Vec>(p[0]) - z_);
    if (J != nullptr && J[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, kDim, kDim, Eigen::RowMajor>> J0(J[0]);
      J0 = S_ * A_;
    }
    return true;
  }

 private:
  Mat S_, A_;
  Vec z_;
};

// r = S (x_j - F x_i - u) between two states.
class BinaryLinear : public ceres::SizedCostFunction<kDim, kDim, kDim> {
 public:
  BinaryLinear(const Mat& S, const Mat& F, const Vec& u) : S_(S), F_(F), u_(u) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Vec> res(r);
    res = S_ * (Eigen::Map<const Vec>(p[1]) - F_ * Eigen::Map<const Vec>(p[0]) - u_);
    if (J != nullptr) {
      using RM = Eigen::Matrix<double, kDim, kDim, Eigen::RowMajor>;
      if (J[0] != nullptr) {
        Eigen::Map<RM> J0(J[0]);
        J0 = -S_ * F_;
      }
      if (J[1] != nullptr) {
        Eigen::Map<RM> J1(J[1]);
        J1 = S_;
      }
    }
    return true;
  }

 private:
  Mat S_, F_;
  Vec u_;
};

struct Chain {
  int n = 0;
  std::vector<Vec> x;  // values (parameter blocks)
  std::vector<std::unique_ptr<ceres::CostFunction>> unary, binary;  // unary[i] on x_i
};

Mat RandomSqrtInfo(std::mt19937* rng, double scale) {
  std::normal_distribution<double> n01;
  Mat S = Mat::Identity() * scale;
  for (int r = 0; r < kDim; ++r)
    for (int c = r; c < kDim; ++c) S(r, c) += 0.3 * scale * n01(*rng);
  return S;
}

// A chain whose states differ in scale by orders of magnitude (the Jacobi
// scaling must cope) with a prior on x0, a transition between neighbours and
// a measurement on every other state.
Chain MakeChain(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  Chain c;
  c.n = n;
  c.x.resize(n);
  for (int i = 0; i < n; ++i) {
    Vec z;
    for (int k = 0; k < kDim; ++k) z(k) = 10.0 * n01(rng);
    Mat A = Mat::Identity();
    A(0, 1) = 0.5;
    const double scale = (i == 0 || i % 2 == 1) ? 1.0 : 0.0;
    c.unary.emplace_back(scale > 0.0
                             ? new UnaryLinear(RandomSqrtInfo(&rng, i == 0 ? 100.0 : 0.5), A, z)
                             : nullptr);
    if (i + 1 < n) {
      Mat F = Mat::Identity();
      F(0, 2) = 0.1;
      F(1, 0) = -0.2;
      Vec u;
      for (int k = 0; k < kDim; ++k) u(k) = n01(rng);
      c.binary.emplace_back(new BinaryLinear(RandomSqrtInfo(&rng, 1e3), F, u));
    }
    for (int k = 0; k < kDim; ++k) c.x[i](k) = n01(rng);
  }
  return c;
}

ceres::Solver::Options ExactOptions() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 50;
  o.function_tolerance = 1e-20;
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-20;
  o.initial_trust_region_radius = 1e16;
  return o;
}

void AddChain(Chain* c, int first, ceres::Problem* problem) {
  for (int i = first; i < c->n; ++i) {
    if (c->unary[i]) problem->AddResidualBlock(c->unary[i].get(), nullptr, c->x[i].data());
    if (i + 1 < c->n)
      problem->AddResidualBlock(c->binary[i].get(), nullptr, c->x[i].data(), c->x[i + 1].data());
  }
}

ceres::Problem::Options NotOwning() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

TEST(Marginalization, LinearChainReproducesBatch) {
  constexpr int kStates = 12;
  constexpr int kLeaving = 7;  // x0..x6 marginalised one at a time
  constexpr double kTol = 1e-9;
  Chain batch = MakeChain(kStates, 7);
  const std::vector<Vec> start = batch.x;
  {
    ceres::Problem p(NotOwning());
    AddChain(&batch, 0, &p);
    ceres::Solver::Summary s;
    ceres::Solve(ExactOptions(), &p, &s);
    ASSERT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  }
  for (const bool perturb : {false, true}) {
    Chain win = MakeChain(kStates, 7);
    win.x = start;  // linearisation point: the initial values (not the solution)
    if (!perturb) win.x = batch.x;
    std::unique_ptr<MarginalPriorCost> prior;
    for (int i = 0; i < kLeaving; ++i) {
      Marginalizer mz;
      if (prior) mz.AddResidualBlock(prior.get(), nullptr, prior->prior().ParameterBlocks(), "prior");
      if (win.unary[i]) mz.AddResidualBlock(win.unary[i].get(), nullptr, {win.x[i].data()}, "unary");
      mz.AddResidualBlock(win.binary[i].get(), nullptr, {win.x[i].data(), win.x[i + 1].data()},
                          "binary");
      mz.Marginalize(win.x[i].data());
      const MarginalPrior mp = mz.Compute();
      ASSERT_FALSE(mp.empty());
      ASSERT_EQ(mp.blocks.size(), 1u);
      EXPECT_EQ(mp.blocks[0].values, win.x[i + 1].data());
      EXPECT_EQ(mp.rank(), kDim);
      prior = std::make_unique<MarginalPriorCost>(mp);
    }
    ceres::Problem p(NotOwning());
    AddChain(&win, kLeaving, &p);
    p.AddResidualBlock(prior.get(), nullptr, prior->prior().ParameterBlocks());
    ceres::Solver::Summary s;
    ceres::Solve(ExactOptions(), &p, &s);
    ASSERT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
    for (int i = kLeaving; i < kStates; ++i) {
      const double scale = std::max(1.0, batch.x[i].norm());
      EXPECT_LT((win.x[i] - batch.x[i]).norm() / scale, kTol)
          << "state " << i << (perturb ? " (linearised away from the solution)" : "");
    }
  }
}

// Marginal covariance: the window's information on the newest state
// equals the batch's (the prior carries the full information of the past).
TEST(Marginalization, LinearChainMarginalInformationMatchesBatch) {
  constexpr int kStates = 6;
  Chain c = MakeChain(kStates, 11);
  // Batch information of all states, dense.
  const int n = kStates * kDim;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  auto accumulate = [&](ceres::CostFunction* f, std::vector<int> idx) {
    std::vector<Eigen::Matrix<double, kDim, kDim, Eigen::RowMajor>> J(idx.size());
    std::vector<double*> jp;
    std::vector<const double*> pp;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      jp.push_back(J[k].data());
      pp.push_back(c.x[idx[k]].data());
    }
    Vec r;
    f->Evaluate(pp.data(), r.data(), jp.data());
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = 0; b < idx.size(); ++b)
        H.block<kDim, kDim>(idx[a] * kDim, idx[b] * kDim) += J[a].transpose() * J[b];
  };
  for (int i = 0; i < kStates; ++i) {
    if (c.unary[i]) accumulate(c.unary[i].get(), {i});
    if (i + 1 < kStates) accumulate(c.binary[i].get(), {i, i + 1});
  }
  const Eigen::MatrixXd P = H.inverse();
  const Mat P_last = P.bottomRightCorner<kDim, kDim>();

  // Marginalise all but the last in one go.
  Marginalizer mz;
  for (int i = 0; i + 1 < kStates; ++i) {
    if (c.unary[i]) mz.AddResidualBlock(c.unary[i].get(), nullptr, {c.x[i].data()}, "unary");
    mz.AddResidualBlock(c.binary[i].get(), nullptr, {c.x[i].data(), c.x[i + 1].data()}, "binary");
    mz.Marginalize(c.x[i].data());
  }
  const MarginalPrior mp = mz.Compute();
  ASSERT_EQ(mp.blocks.size(), 1u);
  Mat H_last = mp.Information();
  // The last state's own factor is not in the prior.
  if (c.unary[kStates - 1]) {
    Eigen::Matrix<double, kDim, kDim, Eigen::RowMajor> J;
    double* jp[1] = {J.data()};
    const double* pp[1] = {c.x[kStates - 1].data()};
    Vec r;
    c.unary[kStates - 1]->Evaluate(pp, r.data(), jp);
    H_last += J.transpose() * J;
  }
  const Mat P_window = H_last.inverse();
  EXPECT_LT((P_window - P_last).norm() / P_last.norm(), 1e-9);
}

// A nonlinear factor on a quaternion and a vector: r = S [Log-ish(q) - a ; R(q) v - b].
struct RotationFactor {
  Eigen::Vector3d a, b, c;
  template <typename T>
  bool operator()(const T* q, const T* v, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> V(v[0], v[1], v[2]);
    const Eigen::Matrix<T, 3, 1> rv = Q.normalized() * V - b.cast<T>();
    const Eigen::Matrix<T, 3, 1> rq = Q.normalized() * c.cast<T>() - a.cast<T>();
    for (int i = 0; i < 3; ++i) {
      r[i] = rv(i);
      r[3 + i] = T(2.0) * rq(i);
    }
    return true;
  }
};
// r = v_j - v_i - w.
struct VecDiff {
  Eigen::Vector3d w;
  template <typename T>
  bool operator()(const T* vi, const T* vj, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = vj[i] - vi[i] - T(w(i));
    return true;
  }
};
// r = vi - z.
struct VecPrior {
  Eigen::Vector3d z;
  template <typename T>
  bool operator()(const T* v, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(3.0) * (v[i] - T(z(i)));
    return true;
  }
};

struct NonlinearSetup {
  Eigen::Vector4d q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()))
                          .coeffs();
  Eigen::Vector3d v{0.4, -1.0, 2.0};
  Eigen::Vector3d v_old{0.1, 0.2, 0.3};
  std::unique_ptr<ceres::CostFunction> rot{new ceres::AutoDiffCostFunction<RotationFactor, 6, 4, 3>(
      new RotationFactor{Eigen::Vector3d(0.3, -0.2, 0.5), Eigen::Vector3d(1.0, 0.5, -0.3),
                         Eigen::Vector3d(0.2, 0.9, -0.1)})};
  std::unique_ptr<ceres::CostFunction> diff{
      new ceres::AutoDiffCostFunction<VecDiff, 3, 3, 3>(new VecDiff{Eigen::Vector3d(0.3, 0.3, 0.1)})};
  std::unique_ptr<ceres::CostFunction> pri{
      new ceres::AutoDiffCostFunction<VecPrior, 3, 3>(new VecPrior{Eigen::Vector3d(0.0, 0.1, 0.2)})};
  ceres::EigenQuaternionManifold quat;
};

// The prior over (q, v) from marginalising v_old; q is a kept quaternion.
MarginalPrior QuaternionPrior(NonlinearSetup* s, const ceres::LossFunction* loss = nullptr) {
  Marginalizer mz;
  mz.AddResidualBlock(s->pri.get(), nullptr, {s->v_old.data()}, "prior on v_old");
  mz.AddResidualBlock(s->diff.get(), nullptr, {s->v_old.data(), s->v.data()}, "v_old -> v");
  mz.AddResidualBlock(s->rot.get(), loss, {s->q.data(), s->v_old.data()}, "rotation");
  mz.SetManifold(s->q.data(), &s->quat);
  mz.Marginalize(s->v_old.data());
  return mz.Compute();
}

TEST(Marginalization, PriorJacobiansMatchNumericDifferentiation) {
  constexpr double kJacobianTol = 1e-8;
  NonlinearSetup s;
  const MarginalPrior mp = QuaternionPrior(&s);
  ASSERT_FALSE(mp.empty());
  ASSERT_EQ(mp.blocks.size(), 2u);
  EXPECT_EQ(mp.tangent_dim(), 6);
  MarginalPriorCost cost(mp);
  // Blocks in the prior's order, each with its manifold.
  std::vector<const ceres::Manifold*> manifolds;
  std::vector<const double*> at_x0;
  Eigen::Vector4d q = s.q;
  const Eigen::Vector3d dq(0.1, -0.15, 0.2);  // away from x0: rotate q by 0.27 rad, move v
  s.quat.Plus(s.q.data(), dq.data(), q.data());
  const Eigen::Vector3d v = s.v + Eigen::Vector3d(0.2, -0.1, 0.05);
  std::vector<const double*> away;
  int quaternions = 0;
  for (const MarginalPrior::Block& b : mp.blocks) {
    const bool is_q = b.values == s.q.data();
    quaternions += is_q ? 1 : 0;
    EXPECT_EQ(b.geometry, is_q ? BlockGeometry::kEigenQuaternion : BlockGeometry::kEuclidean);
    manifolds.push_back(is_q ? &s.quat : nullptr);
    at_x0.push_back(b.values);
    away.push_back(is_q ? q.data() : v.data());
  }
  ASSERT_EQ(quaternions, 1);
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(&cost, &manifolds, nd);
  // Error relative to the Jacobian's largest entry (entries near 1e-13 make
  // the checker's per-entry relative error meaningless).
  const auto check = [&](const std::vector<const double*>& at, const char* where) {
    ceres::GradientChecker::ProbeResults results;
    checker.Probe(at.data(), 1e-7, &results);
    ASSERT_EQ(results.local_jacobians.size(), mp.blocks.size());
    for (std::size_t b = 0; b < mp.blocks.size(); ++b) {
      const Eigen::MatrixXd& ours = results.local_jacobians[b];
      const Eigen::MatrixXd& numeric = results.local_numeric_jacobians[b];
      EXPECT_LT((ours - numeric).cwiseAbs().maxCoeff(), kJacobianTol * ours.cwiseAbs().maxCoeff())
          << where << ", block " << b << "\n" << results.error_log;
    }
  };
  check(away, "away from x0");
  check(at_x0, "at x0 (small-angle branch of the Minus)");
}

TEST(Marginalization, QuaternionMinusIsCeresMinus) {
  ceres::EigenQuaternionManifold m;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector4d x, y;
    for (int i = 0; i < 4; ++i) {
      x(i) = n01(rng);
      y(i) = n01(rng);
    }
    x.normalize();
    y.normalize();
    Eigen::Vector3d ours, theirs;
    BlockMinus(BlockGeometry::kEigenQuaternion, 4, y.data(), x.data(), ours.data());
    m.Minus(y.data(), x.data(), theirs.data());
    EXPECT_LT((ours - theirs).norm(), 1e-12);
  }
}

// The joint optimum, marginalised, is the prior's optimum (gradient r0 J = 0
// there), also with a robust loss linearised with Triggs' correction.
TEST(Marginalization, JointOptimumIsPriorOptimum) {
  for (const bool robust : {false, true}) {
    NonlinearSetup s;
    ceres::CauchyLoss loss(0.5);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem p(po);
    p.AddResidualBlock(s.pri.get(), nullptr, s.v_old.data());
    p.AddResidualBlock(s.diff.get(), nullptr, s.v_old.data(), s.v.data());
    p.AddResidualBlock(s.rot.get(), robust ? &loss : nullptr, s.q.data(), s.v_old.data());
    p.SetManifold(s.q.data(), &s.quat);
    ceres::Solver::Summary sum;
    ceres::Solve(ExactOptions(), &p, &sum);
    ASSERT_TRUE(sum.IsSolutionUsable());
    Marginalizer mz;
    mz.AddFromProblem(p, {s.v_old.data()});
    const MarginalPrior mp = mz.Compute();
    ASSERT_FALSE(mp.empty());
    // The prior's gradient J^T r0 at the joint optimum is the solver's
    // residual gradient (Ceres stops at a relative cost change of 1e-16).
    ASSERT_EQ(mp.rank(), mp.tangent_dim());
    const Eigen::VectorXd grad = mp.J.transpose() * mp.r0;
    EXPECT_LT(grad.norm(), 1e-7 * mp.Information().norm()) << (robust ? "robust" : "plain");
  }
}

TEST(Marginalization, DegenerateInputGivesClearErrors) {
  NonlinearSetup s;
  {
    Marginalizer mz;
    mz.Marginalize(s.v.data());
    EXPECT_THROW(mz.Compute(), MarginalizationError);  // no residual
  }
  {
    Marginalizer mz;
    mz.AddResidualBlock(s.pri.get(), nullptr, {s.v_old.data()}, "prior on v_old");
    mz.Marginalize(s.v.data());  // touched by no residual
    try {
      mz.Compute();
      ADD_FAILURE() << "expected an error";
    } catch (const MarginalizationError& e) {
      EXPECT_NE(std::string(e.what()).find("touched by no residual"), std::string::npos);
    }
  }
  {
    Marginalizer mz;
    Eigen::Vector3d bad(std::nan(""), 0.0, 0.0);
    mz.AddResidualBlock(s.diff.get(), nullptr, {bad.data(), s.v.data()}, "t=12.5 s wheel");
    mz.Marginalize(bad.data());
    try {
      mz.Compute();
      ADD_FAILURE() << "expected an error";
    } catch (const MarginalizationError& e) {
      EXPECT_NE(std::string(e.what()).find("t=12.5 s wheel"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
  }
  {
    Marginalizer mz;  // unsupported manifold
    ceres::SubsetManifold subset(3, {0});
    mz.AddResidualBlock(s.diff.get(), nullptr, {s.v_old.data(), s.v.data()}, "diff");
    mz.SetManifold(s.v.data(), &subset);
    mz.Marginalize(s.v_old.data());
    EXPECT_THROW(mz.Compute(), MarginalizationError);
  }
  {
    Marginalizer mz;  // wrong block count
    mz.AddResidualBlock(s.diff.get(), nullptr, {s.v_old.data()}, "diff");
    mz.Marginalize(s.v_old.data());
    EXPECT_THROW(mz.Compute(), MarginalizationError);
  }
  {
    Marginalizer mz;  // everything leaves: a valid, empty prior
    mz.AddResidualBlock(s.pri.get(), nullptr, {s.v_old.data()}, "prior");
    mz.Marginalize(s.v_old.data());
    const MarginalPrior mp = mz.Compute();
    EXPECT_TRUE(mp.empty());
  }
  {
    // No information reaches the kept block (the link is zero-weighted and
    // the leaving block is unobserved): empty or finite, never NaN.
    Marginalizer mz;
    Chain c = MakeChain(2, 5);
    UnaryLinear zero(Mat::Zero(), Mat::Identity(), Vec::Zero());
    BinaryLinear zero_link(Mat::Zero(), Mat::Identity(), Vec::Zero());
    mz.AddResidualBlock(&zero, nullptr, {c.x[0].data()}, "zero");
    mz.AddResidualBlock(&zero_link, nullptr, {c.x[0].data(), c.x[1].data()}, "zero link");
    mz.Marginalize(c.x[0].data());
    const MarginalPrior mp = mz.Compute();
    EXPECT_TRUE(mp.empty());
    EXPECT_TRUE(mp.J.allFinite());
  }
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
