// WGS-84 geodesy; the equations are in wheelins/core/geodesy.h.
#include "wheelins/core/geodesy.h"

#include <cmath>

namespace wheelins {

namespace {
constexpr int kMaxIterations = 10;
constexpr double kLatTolerance = 1e-13;  // [rad]

double PrimeVerticalRadius(double lat) {
  const double s = std::sin(lat);
  return kWgs84A / std::sqrt(1.0 - kWgs84E2 * s * s);
}
}  // namespace

Vec3 GeodeticToEcef(const Geodetic& g) {
  const double N = PrimeVerticalRadius(g.lat);
  const double cl = std::cos(g.lat);
  return Vec3((N + g.h) * cl * std::cos(g.lon), (N + g.h) * cl * std::sin(g.lon),
              (N * (1.0 - kWgs84E2) + g.h) * std::sin(g.lat));
}

Geodetic EcefToGeodetic(const Vec3& x_e) {
  Geodetic g;
  const double p = std::hypot(x_e.x(), x_e.y());
  g.lon = std::atan2(x_e.y(), x_e.x());
  // Fixed-point iteration on the latitude, started from the spherical value
  // corrected by (1 - e2).
  double lat = std::atan2(x_e.z(), p * (1.0 - kWgs84E2));
  for (int i = 0; i < kMaxIterations; ++i) {
    const double N = PrimeVerticalRadius(lat);
    const double h = p / std::cos(lat) - N;
    const double next = std::atan2(x_e.z(), p * (1.0 - kWgs84E2 * N / (N + h)));
    const bool done = std::abs(next - lat) < kLatTolerance;
    lat = next;
    if (done) break;
  }
  g.lat = lat;
  const double N = PrimeVerticalRadius(lat);
  // Height: stable form valid at any latitude.
  g.h = p * std::cos(lat) + x_e.z() * std::sin(lat) - kWgs84A * kWgs84A / N;
  return g;
}

Mat3 RotationNedFromEcef(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Mat3 C_n_e;
  C_n_e << -sl * co, -sl * so, cl,
           -so, co, 0.0,
           -cl * co, -cl * so, -sl;
  return C_n_e;
}

LocalNed::LocalNed(const Geodetic& origin)
    : origin_(origin),
      origin_e_(GeodeticToEcef(origin)),
      C_n_e_(RotationNedFromEcef(origin.lat, origin.lon)) {}

Vec3 LocalNed::ToNed(const Geodetic& g) const { return C_n_e_ * (GeodeticToEcef(g) - origin_e_); }

Geodetic LocalNed::FromNed(const Vec3& p_n) const {
  return EcefToGeodetic(origin_e_ + C_n_e_.transpose() * p_n);
}

}  // namespace wheelins
