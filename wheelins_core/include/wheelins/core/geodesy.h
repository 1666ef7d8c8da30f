// Geodetic coordinates on the WGS-84 ellipsoid (constants kWgs84A, kWgs84E2
// of wheelins/core/conventions.h) and the local NED frame n about an origin.
//
// Geodetic -> ECEF (e frame), with N = a / sqrt(1 - e2 sin^2(lat)):
//   x_e = (N + h) cos(lat) cos(lon)
//   y_e = (N + h) cos(lat) sin(lon)
//   z_e = (N (1 - e2) + h) sin(lat)
// ECEF -> NED at the origin (lat0, lon0): p_n = C_n_e (x_e - x0_e) with
//   C_n_e = [ -sin(lat0) cos(lon0)  -sin(lat0) sin(lon0)   cos(lat0)
//             -sin(lon0)             cos(lon0)             0
//             -cos(lat0) cos(lon0)  -cos(lat0) sin(lon0)  -sin(lat0) ]
// The conversion is exact (no flat-earth approximation); ECEF -> geodetic is
// iterative (Bowring's start, converged to < 1e-12 rad).
// Angles in rad, heights in m above the ellipsoid.
#pragma once

#include "wheelins/core/rotation.h"

namespace wheelins {

struct Geodetic {
  double lat = 0.0;  // [rad]
  double lon = 0.0;  // [rad]
  double h = 0.0;    // [m]
};

Vec3 GeodeticToEcef(const Geodetic& g);
Geodetic EcefToGeodetic(const Vec3& x_e);
// Rotation from ECEF to the NED axes at (lat, lon) (code name C_n_e).
Mat3 RotationNedFromEcef(double lat, double lon);

// The local NED frame n with its origin at a geodetic point.
class LocalNed {
 public:
  explicit LocalNed(const Geodetic& origin);
  Vec3 ToNed(const Geodetic& g) const;    // position in n [m]
  Geodetic FromNed(const Vec3& p_n) const;
  const Geodetic& origin() const { return origin_; }
  const Mat3& C_n_e() const { return C_n_e_; }

 private:
  Geodetic origin_;
  Vec3 origin_e_;
  Mat3 C_n_e_;
};

}  // namespace wheelins
