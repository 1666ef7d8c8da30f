// Rotation utilities: round trips and known values (conventions.h).
#include <gtest/gtest.h>

#include "wheelins/core/rotation.h"

namespace wheelins {
namespace {

TEST(Rotation, SkewIsCrossProduct) {
  const Vec3 a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((Skew<double>(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(Rotation, ElementaryKnownValues) {
  // Rz(90 deg) maps x to y: an axle pointing right (w x) is the vehicle's y.
  EXPECT_LT((Rz<double>(kPi / 2) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((Rx<double>(kPi / 2) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_LT((Ry<double>(kPi / 2) * Vec3::UnitZ() - Vec3::UnitX()).norm(), 1e-15);
}

TEST(Rotation, EulerRoundTrip) {
  for (double r : {-3.0, -1.0, 0.0, 0.5, 3.1})
    for (double p : {-1.5, -0.3, 0.0, 0.7, 1.5})
      for (double y : {-3.1, -2.0, 0.0, 1.0, 3.0}) {
        const Vec3 rpy(r, p, y);
        const Vec3 back = MatrixToEuler<double>(EulerToMatrix<double>(rpy));
        EXPECT_LT((back - rpy).norm(), 1e-9) << rpy.transpose();
        const Vec3 viaq = EulerFromQuat(QuatFromEuler(rpy));
        EXPECT_LT((viaq - rpy).norm(), 1e-9);
      }
}

TEST(Rotation, EulerKnownValue) {
  // Yaw 90 deg: body x points east.
  const Mat3 C = EulerToMatrix<double>(Vec3(0, 0, kPi / 2));
  EXPECT_LT((C * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_NEAR(Heading<double>(C), kPi / 2, 1e-15);
  // Pitch up 30 deg: body x points north and up (negative down).
  const Mat3 P = EulerToMatrix<double>(Vec3(0, 30 * kDegToRad, 0));
  EXPECT_NEAR((P * Vec3::UnitX()).z(), -0.5, 1e-15);
}

TEST(Rotation, ExpLogRoundTrip) {
  for (const Vec3& phi : {Vec3(0.1, -0.2, 0.3), Vec3(1e-9, 2e-9, -1e-9), Vec3(2.5, 0.3, -1.0),
                          Vec3::Zero().eval()}) {
    const Mat3 C = ExpSO3<double>(phi);
    EXPECT_LT((C.transpose() * C - Mat3::Identity()).norm(), 1e-14);
    EXPECT_LT((LogSO3(C) - phi).norm(), 1e-9);
    EXPECT_LT((QuatFromRotVec(phi).toRotationMatrix() - C).norm(), 1e-12);
    EXPECT_LT((RotVecFromQuat(QuatFromRotVec(phi)) - phi).norm(), 1e-9);
  }
}

TEST(Rotation, ExpKnownValue) {
  const Mat3 C = ExpSO3<double>(Vec3(0, 0, kPi / 2));
  EXPECT_LT((C - Rz<double>(kPi / 2)).norm(), 1e-15);
}

TEST(Rotation, RightJacobianDefinition) {
  // Exp(phi + d) ~= Exp(phi) Exp(Jr d) to second order in d.
  const Vec3 phi(0.4, -0.7, 0.2);
  const Mat3 Jr = RightJacobianSO3<double>(phi);
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = 1e-6 * Vec3::Unit(i);
    const Mat3 lhs = ExpSO3<double>(phi + d);
    const Mat3 rhs = ExpSO3<double>(phi) * ExpSO3<double>(Vec3(Jr * d));
    EXPECT_LT((lhs - rhs).norm(), 1e-11);
  }
  EXPECT_LT((RightJacobianInverseSO3<double>(phi) * Jr - Mat3::Identity()).norm(), 1e-12);
  const Vec3 small(1e-7, -2e-7, 3e-8);
  EXPECT_LT((RightJacobianInverseSO3<double>(small) * RightJacobianSO3<double>(small) -
             Mat3::Identity()).norm(), 1e-12);
}

TEST(Rotation, WrapPi) {
  EXPECT_NEAR(WrapPi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapPi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapPi(kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapPi(0.3), 0.3, 1e-15);
}

}  // namespace
}  // namespace wheelins
