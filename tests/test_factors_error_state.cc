// Error-state layout, perturbation convention and autodiff linearisation
// (wheelins/factors/error_state.h).
#include <gtest/gtest.h>

#include <cmath>

#include "wheelins/factors/error_state.h"
#include "wheelins/factors/wheel_nhc.h"

namespace wheelins {
namespace factors {
namespace {

// A model whose Jacobian is known in closed form:
// r = C_n_b^T (v_n - u_n) + bg, for fixed u_n.
struct LinearTestModel {
  static constexpr int kResidualDim = 3;
  Vec3 u_n = Vec3(1.0, -2.0, 0.5);
  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& /*inst*/, T* r) const {
    Eigen::Map<Vec3T<T>> res(r);
    res = x.C_n_b.transpose() * (x.v_n - u_n.cast<T>()) + x.bg;
    return true;
  }
};

NavState TestState() {
  NavState s;
  s.p_n = Vec3(10.0, -3.0, 0.2);
  s.v_n = Vec3(2.0, 1.0, -0.1);
  s.q_n_b = QuatFromEuler(Vec3(0.3, -0.2, 1.1));
  return s;
}

TEST(FactorsErrorStateLayout, PrefixDimensions) {
  EXPECT_EQ(ErrorStateLayout::FromDim(21).dim, kFull);
  EXPECT_TRUE(ErrorStateLayout::FromDim(21).has_scale);
  EXPECT_FALSE(ErrorStateLayout::FromDim(15).has_scale);
  EXPECT_TRUE(ErrorStateLayout::FromDim(15).has_bias);
  EXPECT_FALSE(ErrorStateLayout::FromDim(9).has_bias);
  EXPECT_THROW(ErrorStateLayout::FromDim(12), std::invalid_argument);
}

TEST(FactorsErrorState, PerturbMatchesFeedback) {
  const NavState x_hat = TestState();
  ImuErrors e_hat;
  e_hat.bg = Vec3(1e-3, -2e-3, 5e-4);
  Eigen::VectorXd dx = Eigen::VectorXd::LinSpaced(kFull, -0.05, 0.05);
  const ModelState<double> m = PerturbState<double>(x_hat, e_hat, dx.data(), ErrorStateLayout::Full());
  NavState x = x_hat;
  ImuErrors e = e_hat;
  ApplyCorrection(dx, ErrorStateLayout::Full(), &x, &e);
  EXPECT_LT((m.p_n - x.p_n).norm(), 1e-12);
  EXPECT_LT((m.v_n - x.v_n).norm(), 1e-12);
  EXPECT_LT((m.C_n_b - x.C_n_b()).norm(), 1e-12);
  EXPECT_LT((m.bg - e.bg).norm(), 1e-12);
  EXPECT_LT((m.sa - e.sa).norm(), 1e-12);
  // Left perturbation in n: C_hat = (I - [phi x]) C_true to first order.
  const Vec3 phi = dx.segment<3>(kAtt);
  const Mat3 C_hat_first_order = (Mat3::Identity() - Skew(phi)) * m.C_n_b;
  EXPECT_LT((C_hat_first_order - x_hat.C_n_b()).norm(), 2.0 * phi.squaredNorm());
}

TEST(FactorsErrorState, AutodiffJacobianMatchesClosedForm) {
  const NavState x_hat = TestState();
  ImuErrors e_hat;
  LinearTestModel model;
  WheelInstallation inst;
  for (const ErrorStateLayout& layout :
       {ErrorStateLayout::Full(), ErrorStateLayout::NoScale(), ErrorStateLayout::NavOnly()}) {
    Eigen::Vector3d r;
    const auto H = ErrorStateJacobian(model, x_hat, e_hat, inst, layout, &r);
    ASSERT_EQ(H.cols(), layout.dim);
    const Mat3 C = x_hat.C_n_b();
    const Vec3 dv_n = x_hat.v_n - model.u_n;
    EXPECT_LT((r - C.transpose() * dv_n).norm(), 1e-12);
    EXPECT_LT(((H.block<3, 3>(0, kVel) - C.transpose()).norm()), 1e-12);
    // (Exp(phi) C)^T w = C^T Exp(-phi) w ~= C^T w + C^T [w x] phi.
    EXPECT_LT(((H.block<3, 3>(0, kAtt) - C.transpose() * Skew(dv_n)).norm()), 1e-12);
    EXPECT_LT((H.block<3, 3>(0, kPos).norm()), 1e-15);
    if (layout.has_bias) {
      EXPECT_LT(((H.block<3, 3>(0, kBg) - Mat3::Identity()).norm()), 1e-15);
    }
  }
}

TEST(FactorsErrorState, SeededStateEqualsPerturbStateOfJets) {
  // Linearize seeds the Jets directly; it must equal x_hat (+) dx at dx = 0.
  using J = ceres::Jet<double, kFull>;
  const NavState x_hat = TestState();
  ImuErrors e_hat;
  e_hat.bg = Vec3(1e-3, 2e-3, -3e-3);
  e_hat.sg = Vec3(1e-3, -2e-3, 4e-3);
  for (const ErrorStateLayout& layout :
       {ErrorStateLayout::Full(), ErrorStateLayout::NoScale(), ErrorStateLayout::NavOnly()}) {
    J dx[kFull];
    for (int i = 0; i < kFull; ++i) dx[i] = J(0.0, i);
    const ModelState<J> a = PerturbState<J>(x_hat, e_hat, dx, layout);
    const ModelState<J> b = SeededState<J>(x_hat, e_hat, layout);
    const auto same = [](const J& u, const J& w) {
      return std::abs(u.a - w.a) < 1e-15 && (u.v - w.v).norm() < 1e-15;
    };
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(same(a.p_n(i), b.p_n(i)));
      EXPECT_TRUE(same(a.v_n(i), b.v_n(i)));
      EXPECT_TRUE(same(a.bg(i), b.bg(i)));
      EXPECT_TRUE(same(a.ba(i), b.ba(i)));
      EXPECT_TRUE(same(a.sg(i), b.sg(i)));
      EXPECT_TRUE(same(a.sa(i), b.sa(i)));
      for (int j = 0; j < 3; ++j) EXPECT_TRUE(same(a.C_n_b(i, j), b.C_n_b(i, j)));
    }
  }
}


// The gyro axle-coupling directions (error_state.h): for an axle on an IMU
// axis j, either sign, D_k = e_i e_j^T (d_k is N(i, j)); for any axle, u_k
// orthonormal and perpendicular to it.
TEST(FactorsErrorStateLayout, AxleCouplingDirections) {
  for (int j = 0; j < 3; ++j) {
    for (double sign : {1.0, -1.0}) {
      const AxleCoupling c = AxleCoupling::ForAxle(sign * Vec3::Unit(j));
      EXPECT_EQ(c.axle_axis, j);
      for (int k = 0; k < kNgDim; ++k) {
        EXPECT_NE(c.across_axis[k], j);
        const Mat3 expected = Vec3::Unit(c.across_axis[k]) * Vec3::Unit(j).transpose();
        EXPECT_LT((c.Direction(k) - expected).norm(), 1e-15) << "axis " << j << " sign " << sign;
      }
      EXPECT_LT(c.across_axis[0], c.across_axis[1]);
    }
  }
  const AxleCoupling c = AxleCoupling::ForAxle(Vec3(0.6, -0.7, 0.4));
  EXPECT_EQ(c.axle_axis, 1);
  EXPECT_NEAR(c.axle_b.norm(), 1.0, 1e-15);
  for (int k = 0; k < kNgDim; ++k) {
    EXPECT_NEAR(c.across_b[k].norm(), 1.0, 1e-15);
    EXPECT_NEAR(c.across_b[k].dot(c.axle_b), 0.0, 1e-15);
  }
  EXPECT_NEAR(c.across_b[0].dot(c.across_b[1]), 0.0, 1e-15);
  const ErrorStateLayout l = ErrorStateLayout::WithAxleCoupling(Vec3(0.0, 0.0, -2.0));
  EXPECT_EQ(l.dim, kDimAxleCoupling);
  EXPECT_TRUE(l.has_axle_coupling && l.has_bias && l.has_scale);
  EXPECT_EQ(l.coupling.axle_axis, 2);
}

TEST(FactorsErrorState, AxleCouplingPerturbMatchesFeedbackAndSeeds) {
  const NavState x_hat = TestState();
  ImuErrors e_hat;
  e_hat.sg = Vec3(1e-3, -2e-3, 4e-3);
  e_hat.ng(1, 0) = 1e-3;
  const ErrorStateLayout layout = ErrorStateLayout::WithAxleCoupling(Vec3::UnitX());
  Eigen::VectorXd dx = Eigen::VectorXd::LinSpaced(kDimAxleCoupling, -0.05, 0.05);
  const ModelState<double> m = PerturbState<double>(x_hat, e_hat, dx.data(), layout);
  NavState x = x_hat;
  ImuErrors e = e_hat;
  ApplyCorrection(dx, layout, &x, &e);
  EXPECT_LT((m.ng - e.ng).norm(), 1e-15);
  EXPECT_NEAR(e.ng(1, 0), e_hat.ng(1, 0) + dx(kNg), 1e-15);
  EXPECT_NEAR(e.ng(2, 0), dx(kNg + 1), 1e-15);
  EXPECT_TRUE(m.has_ng);

  using J = ceres::Jet<double, kMaxDim>;
  J dxj[kMaxDim];
  for (int i = 0; i < kMaxDim; ++i) dxj[i] = J(0.0, i);
  const ModelState<J> a = PerturbState<J>(x_hat, e_hat, dxj, layout);
  const ModelState<J> b = SeededState<J>(x_hat, e_hat, layout);
  EXPECT_TRUE(b.has_ng);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.ng(i, j).a, b.ng(i, j).a, 1e-15);
      EXPECT_LT((a.ng(i, j).v - b.ng(i, j).v).norm(), 1e-15);
    }
  }
  // A Jet without the coupling's lanes is refused.
  using Short = ceres::Jet<double, kFull>;
  EXPECT_THROW(SeededState<Short>(x_hat, e_hat, layout), std::logic_error);
}

// The wheel-speed/NHC model with a non-orthogonality (CorrectedGyro's full
// inverse) against central differences of x_hat (+) dx over all 23 states,
// the coupling columns included: they are non-zero through the spin rate.
TEST(FactorsErrorState, WheelModelJacobianWithAxleCouplingMatchesNumeric) {
  NavState x_hat = TestState();
  ImuErrors e_hat;
  e_hat.bg = Vec3(1e-3, -2e-3, 5e-4);
  e_hat.sg = Vec3(2e-3, -1e-3, 1e-3);
  e_hat.ng(1, 0) = -2e-3;
  e_hat.ng(2, 0) = 1.5e-3;
  e_hat.ng(0, 2) = 5e-4;
  WheelInstallation inst;
  inst.wheel_radius = 0.35;
  inst.lever_arm_b = Vec3(-0.01, 0.02, 0.015);
  inst.mount_pitch = 0.02;
  inst.mount_heading = -0.01;
  WheelNhcModel model;
  model.gyro_raw_b = Vec3(-28.0, 0.6, -0.4);  // spinning about x at 28 rad/s
  model.omega_ie_n = Vec3(6.3e-5, 0.0, -3.7e-5);
  const ErrorStateLayout layout = ErrorStateLayout::WithAxleCoupling(Vec3::UnitX());
  Eigen::Vector3d r0;
  const auto H = ErrorStateJacobian(model, x_hat, e_hat, inst, layout, &r0);
  ASSERT_EQ(H.cols(), kDimAxleCoupling);
  const double h = 1e-6;
  Eigen::MatrixXd H_num(3, kDimAxleCoupling);
  const ModelInstallation<double> q = ModelInstallation<double>::FromInstallation(inst);
  for (int j = 0; j < kDimAxleCoupling; ++j) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(kDimAxleCoupling);
    dx(j) = h;
    Eigen::Vector3d rp, rm;
    ASSERT_TRUE(model(PerturbState<double>(x_hat, e_hat, dx.data(), layout), q, rp.data()));
    dx(j) = -h;
    ASSERT_TRUE(model(PerturbState<double>(x_hat, e_hat, dx.data(), layout), q, rm.data()));
    H_num.col(j) = (rp - rm) / (2 * h);
  }
  EXPECT_LT((H - H_num).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + H_num.cwiseAbs().maxCoeff()))
      << "autodiff\n" << H << "\nnumeric\n" << H_num;
  // The coupling columns matter: 28 rad/s x the lever arm.
  EXPECT_GT((H.block<3, kNgDim>(0, kNg).cwiseAbs().maxCoeff()), 1e-3);
}

}  // namespace
}  // namespace factors
}  // namespace wheelins
