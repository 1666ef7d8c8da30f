// GeographicLib-based geodesy (wheelins/core/geodesy.h) against the closed
// form the project used before (written here, independent of the library):
// geodetic -> ECEF, C_n_e, local NED and the iterative ECEF -> geodetic, to
// 1e-9 m, which is one unit in the last place of an ECEF coordinate
// (2^-30 m = 9.3e-10 m for |x| in [2^22, 2^23) m): the ECEF itself to 1e-9 m,
// NED to two such units, a round trip through geodetic doubles to four (the
// closed form's own round trip has the same floor); and hand-checked points
// on the equator and at the pole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <GeographicLib/Constants.hpp>

#include "wheelins/core/conventions.h"
#include "wheelins/core/geodesy.h"

namespace wheelins {
namespace {

constexpr double kPiLiteral = 3.141592653589793;
constexpr double kDeg = kPiLiteral / 180.0;
// WGS-84 defining constants, literal here (not from conventions.h).
constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;
constexpr double kE2 = kF * (2.0 - kF);
constexpr double kToleranceM = 1e-9;
const double kEcefUlpM = std::ldexp(1.0, -30);  // [m] spacing of doubles near 6.4e6 m
const double kNedToleranceM = 2.0 * kEcefUlpM;
const double kRoundTripToleranceM = 4.0 * kEcefUlpM;

// The previous closed form (wheelins_core/src/geodesy.cc before GeographicLib).
double PrimeVertical(double lat) { return kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat)); }

Vec3 ClosedFormEcef(const Geodetic& g) {
  const double N = PrimeVertical(g.lat);
  return Vec3((N + g.h) * std::cos(g.lat) * std::cos(g.lon), (N + g.h) * std::cos(g.lat) * std::sin(g.lon),
              (N * (1.0 - kE2) + g.h) * std::sin(g.lat));
}

Mat3 ClosedFormCne(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Mat3 C;
  C << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return C;
}

Geodetic ClosedFormGeodetic(const Vec3& x) {
  const double p = std::hypot(x.x(), x.y());
  double lat = std::atan2(x.z(), p * (1.0 - kE2));
  for (int i = 0; i < 10; ++i) {
    const double N = PrimeVertical(lat);
    const double h = p / std::cos(lat) - N;
    lat = std::atan2(x.z(), p * (1.0 - kE2 * N / (N + h)));
  }
  Geodetic g;
  g.lat = lat;
  g.lon = std::atan2(x.y(), x.x());
  g.h = p * std::cos(lat) + x.z() * std::sin(lat) - kA * kA / PrimeVertical(lat);
  return g;
}

// Origins: WID's Haifa trials, i2Nav's Wuhan, southern, high and near-polar.
const std::vector<Geodetic> kOrigins = {{32.7655346 * kDeg, 35.0136362 * kDeg, 457.79},
                                        {30.5278 * kDeg, 114.3556 * kDeg, 20.0},
                                        {-33.9 * kDeg, -70.6 * kDeg, 600.0},
                                        {68.4 * kDeg, -179.9 * kDeg, -30.0},
                                        {89.5 * kDeg, 10.0 * kDeg, 2000.0}};
// Offsets in n up to 10 km horizontally and 500 m vertically.
const std::vector<Vec3> kOffsets = {Vec3(0, 0, 0), Vec3(1.5, -2.0, 0.3), Vec3(-800.0, 1200.0, -25.0),
                                    Vec3(10000.0, -10000.0, 500.0)};

TEST(GeodesyLibrary, ConventionsEllipsoidIsTheLibrarys) {
  EXPECT_EQ(kWgs84A, GeographicLib::Constants::WGS84_a());
  EXPECT_EQ(kWgs84F, GeographicLib::Constants::WGS84_f());
  EXPECT_EQ(kWgs84A, kA);
  EXPECT_EQ(kWgs84E2, kE2);
}

TEST(GeodesyLibrary, EcefMatchesTheClosedForm) {
  double worst = 0.0;
  for (const Geodetic& g : kOrigins) {
    const Vec3 d = GeodeticToEcef(g) - ClosedFormEcef(g);
    worst = std::max(worst, d.cwiseAbs().maxCoeff());
    EXPECT_LT(d.cwiseAbs().maxCoeff(), kToleranceM) << g.lat / kDeg;
    EXPECT_LT((RotationNedFromEcef(g.lat, g.lon) - ClosedFormCne(g.lat, g.lon)).cwiseAbs().maxCoeff(),
              1e-15);
  }
  std::printf("GeographicLib vs closed form: ECEF %.3g m\n", worst);
}

TEST(GeodesyLibrary, LocalNedMatchesTheClosedForm) {
  double worst_ned = 0.0, worst_back = 0.0;
  for (const Geodetic& o : kOrigins) {
    const LocalNed ned(o);
    const Mat3 C = ClosedFormCne(o.lat, o.lon);
    for (const Vec3& p : kOffsets) {
      // The point at p by the closed form, then back through GeographicLib.
      const Geodetic g = ClosedFormGeodetic(ClosedFormEcef(o) + C.transpose() * p);
      const Vec3 expected = C * (ClosedFormEcef(g) - ClosedFormEcef(o));
      const Vec3 got = ned.ToNed(g);
      worst_ned = std::max(worst_ned, (got - expected).cwiseAbs().maxCoeff());
      EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), kNedToleranceM) << o.lat / kDeg << " " << p.transpose();
      // FromNed: the closed-form geodetic point, compared in metres in n.
      const Vec3 back = ned.ToNed(ned.FromNed(p)) - p;
      const Vec3 against_closed = C * (ClosedFormEcef(ned.FromNed(p)) - ClosedFormEcef(g));
      worst_back = std::max(worst_back, std::max(back.cwiseAbs().maxCoeff(), against_closed.cwiseAbs().maxCoeff()));
      EXPECT_LT(back.cwiseAbs().maxCoeff(), kRoundTripToleranceM);
      EXPECT_LT(against_closed.cwiseAbs().maxCoeff(), kRoundTripToleranceM);
    }
  }
  std::printf("GeographicLib vs closed form: ToNed %.3g m, FromNed %.3g m\n", worst_ned, worst_back);
}

TEST(GeodesyLibrary, NedAxesAreNorthEastDown) {
  // Hand-checked: on the equator at lon 0, north is +z_e, east +y_e, down -x_e.
  const LocalNed ned({0.0, 0.0, 0.0});
  const Geodetic north = EcefToGeodetic(Vec3(kA, 0.0, 1.0));
  const Geodetic east = EcefToGeodetic(Vec3(kA, 1.0, 0.0));
  const Geodetic up = {0.0, 0.0, 1.0};
  EXPECT_LT((ned.ToNed(up) - Vec3(0.0, 0.0, -1.0)).norm(), kToleranceM);
  EXPECT_LT((ned.ToNed(east) - Vec3(0.0, 1.0, 0.0)).norm(), kToleranceM);
  EXPECT_NEAR(ned.ToNed(north).x(), 1.0, kToleranceM);
  EXPECT_NEAR(ned.ToNed(north).y(), 0.0, kToleranceM);
  // The pole: z_e = b = a (1 - f) exactly.
  EXPECT_NEAR(GeodeticToEcef({kPiLiteral / 2, 0.0, 0.0}).z(), kA * (1.0 - kF), kToleranceM);
}

TEST(GeodesyLibrary, CopiesShareTheFrame) {
  const LocalNed a(kOrigins.front());
  const LocalNed b = a;
  const Geodetic g = a.FromNed(Vec3(100.0, -50.0, 2.0));
  EXPECT_EQ(a.ToNed(g), b.ToNed(g));
  EXPECT_EQ(b.origin().lat, kOrigins.front().lat);
}

}  // namespace
}  // namespace wheelins
