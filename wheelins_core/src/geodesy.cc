// WGS-84 geodesy through GeographicLib; the equations and the ENU -> NED
// convention are in wheelins/core/geodesy.h.
#include "wheelins/core/geodesy.h"

#include <vector>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>

namespace wheelins {

namespace {

constexpr std::size_t kRotationElements = 9;  // Geocentric::Forward's 3x3 M

// The NED axes from GeographicLib's ENU ones: north = y, east = x, down = -z.
Vec3 NedFromEnu(double x_east, double y_north, double z_up) { return Vec3(y_north, x_east, -z_up); }

Geodetic FromDegrees(double lat_deg, double lon_deg, double h) {
  Geodetic g;
  g.lat = lat_deg * kDegToRad;
  g.lon = lon_deg * kDegToRad;
  g.h = h;
  return g;
}

}  // namespace

Vec3 GeodeticToEcef(const Geodetic& g) {
  Vec3 x_e;
  GeographicLib::Geocentric::WGS84().Forward(g.lat * kRadToDeg, g.lon * kRadToDeg, g.h, x_e.x(),
                                             x_e.y(), x_e.z());
  return x_e;
}

Geodetic EcefToGeodetic(const Vec3& x_e) {
  double lat = 0.0, lon = 0.0, h = 0.0;
  GeographicLib::Geocentric::WGS84().Reverse(x_e.x(), x_e.y(), x_e.z(), lat, lon, h);
  return FromDegrees(lat, lon, h);
}

Mat3 RotationNedFromEcef(double lat, double lon) {
  // Geocentric::Forward's M (row-major) rotates ENU into ECEF: x_e = M v_enu,
  // so C_n_e = P M^T with P the ENU -> NED permutation.
  double x = 0.0, y = 0.0, z = 0.0;
  std::vector<double> m(kRotationElements);
  GeographicLib::Geocentric::WGS84().Forward(lat * kRadToDeg, lon * kRadToDeg, 0.0, x, y, z, m);
  Mat3 C_e_enu;
  C_e_enu << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  Mat3 C_ned_enu;
  C_ned_enu << 0.0, 1.0, 0.0,
               1.0, 0.0, 0.0,
               0.0, 0.0, -1.0;
  return C_ned_enu * C_e_enu.transpose();
}

LocalNed::LocalNed(const Geodetic& origin)
    : origin_(origin),
      C_n_e_(RotationNedFromEcef(origin.lat, origin.lon)),
      enu_(std::make_shared<const GeographicLib::LocalCartesian>(
          origin.lat * kRadToDeg, origin.lon * kRadToDeg, origin.h,
          GeographicLib::Geocentric::WGS84())) {}

Vec3 LocalNed::ToNed(const Geodetic& g) const {
  double x = 0.0, y = 0.0, z = 0.0;
  enu_->Forward(g.lat * kRadToDeg, g.lon * kRadToDeg, g.h, x, y, z);
  return NedFromEnu(x, y, z);
}

Geodetic LocalNed::FromNed(const Vec3& p_n) const {
  // ENU = (east, north, up) = (p_n.y, p_n.x, -p_n.z).
  double lat = 0.0, lon = 0.0, h = 0.0;
  enu_->Reverse(p_n.y(), p_n.x(), -p_n.z(), lat, lon, h);
  return FromDegrees(lat, lon, h);
}

}  // namespace wheelins
