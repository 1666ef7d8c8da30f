// Geodetic coordinates on the WGS-84 ellipsoid and the local NED frame n
// about an origin, computed by GeographicLib (Debian's libgeographiclib-dev;
// C. F. F. Karney, "Transverse Mercator with an accuracy of a few
// nanometers", J. Geodesy 85 (2011), and the GeographicLib documentation,
// sections "Geocentric coordinates" and "Local Cartesian coordinates").
//
// Geodetic -> ECEF (e frame): GeographicLib::Geocentric::WGS84().Forward,
// the closed form with N = a / sqrt(1 - e2 sin^2(lat)):
//   x_e = (N + h) cos(lat) cos(lon)
//   y_e = (N + h) cos(lat) sin(lon)
//   z_e = (N (1 - e2) + h) sin(lat)
// ECEF -> geodetic: Geocentric::WGS84().Reverse, Vermeille's exact closed
// form (H. Vermeille, J. Geodesy 85 (2011)), accurate to a few nm on Earth.
// a = kWgs84A and f = kWgs84F of wheelins/core/conventions.h, the same as
// GeographicLib's Constants::WGS84_a() and WGS84_f().
//
// Local NED about an origin (lat0, lon0, h0): GeographicLib::LocalCartesian,
// whose axes are EAST, NORTH, UP (ENU). LocalNed converts explicitly:
//   p_n = [north, east, down] = [y_enu, x_enu, -z_enu],
// which equals p_n = C_n_e (x_e - x0_e) with
//   C_n_e = [ -sin(lat0) cos(lon0)  -sin(lat0) sin(lon0)   cos(lat0)
//             -sin(lon0)             cos(lon0)             0
//             -cos(lat0) cos(lon0)  -cos(lat0) sin(lon0)  -sin(lat0) ].
// The conversion is exact (no flat-earth approximation).
// Angles in rad, heights in m above the ellipsoid (GeographicLib takes
// degrees; the conversion is done here).
#pragma once

#include <memory>

#include "wheelins/core/rotation.h"

namespace GeographicLib {
class LocalCartesian;
}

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

// The local NED frame n with its origin at a geodetic point (immutable;
// copies share the GeographicLib::LocalCartesian).
class LocalNed {
 public:
  explicit LocalNed(const Geodetic& origin);
  Vec3 ToNed(const Geodetic& g) const;    // position in n [m]
  Geodetic FromNed(const Vec3& p_n) const;
  const Geodetic& origin() const { return origin_; }
  const Mat3& C_n_e() const { return C_n_e_; }

 private:
  Geodetic origin_;
  Mat3 C_n_e_;
  std::shared_ptr<const GeographicLib::LocalCartesian> enu_;
};

}  // namespace wheelins
