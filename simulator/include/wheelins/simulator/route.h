// Route geometry: a C2 space curve parametrised by its arc length s, with the
// road's pitch and roll and small offsets of the vehicle origin that break the
// non-holonomic constraint (NHC) a little. Frames: wheelins/core/conventions.h
// (n is NED, v is forward-right-down).
//
// The curve is given by its intrinsic angles as functions of s:
//   heading psi(s) (piecewise cubic, C2 => curvature psi' continuous),
//   road pitch theta(s) and roll phi(s) (SmoothProfile, C2),
// and the unit tangent, which is the vehicle's x axis C_n_v e_x with
// C_n_v = Rz(psi) Ry(theta) Rx(phi):
//   t(s) = [cos(theta) cos(psi), cos(theta) sin(psi), -sin(theta)]^T,
//   P(s) = P(0) + int_0^s t(u) du   (P(0) = 0, the origin of n).
// P(s) is tabulated at every knot of psi, every bump end of theta / phi and on
// a grid of at most kMaxTableStep, integrated with 4-point Gauss-Legendre per
// step (smooth inside a step), and evaluated between table nodes the same way.
// Offsets of the vehicle origin from the curve, in v (C2, functions of s so
// that a stopped vehicle stays still): d^v(s) = [0, lateral(s), vertical(s)].
//
// Builders: from a polyline (a KML route) by uniform arc-length resampling,
// Gaussian smoothing, heading from the smoothed points and a natural cubic
// spline of the heading; from curvature segments (clothoids, arcs, straights)
// with an optional loop part repeated without end (circle, figure-eight).
#pragma once

#include <string>
#include <vector>

#include "wheelins/core/rotation.h"
#include "wheelins/simulator/profile.h"

namespace wheelins::simulator {

// Geometry of the route at one arc length: angles with their first and second
// derivatives with respect to s.
struct RoutePoint {
  double s = 0.0;
  Vec3 p_n = Vec3::Zero();  // point of the curve [m]
  Jet heading;              // psi [rad], psi' [rad/m], psi'' [rad/m^2]
  Jet pitch;                // theta
  Jet roll;                 // phi
  Jet lateral;              // offset of the vehicle origin along y_v [m]
  Jet vertical;             // offset along z_v [m]
};

// A piece of a curvature profile: curvature varies linearly from
// curvature_begin to curvature_end over `length` (a clothoid; an arc when
// both are equal; a straight when both are 0). Curvature > 0 turns right
// (heading increases, NED).
struct CurvatureSegment {
  double length = 0.0;           // [m]
  double curvature_begin = 0.0;  // [1/m]
  double curvature_end = 0.0;    // [1/m]
};

class Route {
 public:
  Route() = default;
  // heading: psi(s) on [0, lead_length + loop_length]; with loop_length > 0
  // the part after lead_length repeats forever (psi grows by its increment
  // each loop), otherwise psi continues linearly past the end.
  Route(PiecewiseCubic heading, double lead_length, double loop_length);

  void set_pitch(SmoothProfile p) { pitch_ = std::move(p); }
  void set_roll(SmoothProfile p) { roll_ = std::move(p); }
  void set_lateral(SmoothProfile p) { lateral_ = std::move(p); }
  void set_vertical(SmoothProfile p) { vertical_ = std::move(p); }
  SmoothProfile& pitch() { return pitch_; }
  SmoothProfile& roll() { return roll_; }
  SmoothProfile& lateral() { return lateral_; }
  SmoothProfile& vertical() { return vertical_; }
  const SmoothProfile& pitch() const { return pitch_; }
  const SmoothProfile& roll() const { return roll_; }
  const SmoothProfile& lateral() const { return lateral_; }
  const SmoothProfile& vertical() const { return vertical_; }

  // Builds the position table up to max_distance; call after the profiles
  // are set and before Evaluate / Position.
  void Prepare(double max_distance);

  Jet Heading(double s) const;
  Vec3 Tangent(double s) const;
  Vec3 Position(double s) const;  // P(s), requires Prepare
  RoutePoint Evaluate(double s) const;

  // Length of the defined curve (lead + one loop) [m]; a looped route can be
  // driven for any distance.
  double length() const { return lead_length_ + loop_length_; }
  bool looped() const { return loop_length_ > 0.0; }
  double prepared_distance() const { return table_s_.empty() ? 0.0 : table_s_.back(); }

  static constexpr double kMaxTableStep = 0.5;  // [m]

 private:
  Vec3 IntegrateTangent(double s0, double s1) const;
  PiecewiseCubic heading_;
  double lead_length_ = 0.0;
  double loop_length_ = 0.0;
  double loop_heading_increment_ = 0.0;
  SmoothProfile pitch_, roll_, lateral_, vertical_;
  std::vector<double> table_s_;
  std::vector<Vec3> table_p_;
};

// Heading profile of a sequence of curvature segments, starting at
// `initial_heading`: psi is quadratic on each segment (exact clothoid).
PiecewiseCubic HeadingFromSegments(const std::vector<CurvatureSegment>& segments,
                                   double initial_heading);

// A route from curvature segments: `lead` driven once, then `loop` repeated
// without end (empty loop: the last heading rate continues).
Route RouteFromSegments(const std::vector<CurvatureSegment>& lead,
                        const std::vector<CurvatureSegment>& loop, double initial_heading);

// Smoothing of a polyline route.
struct PolylineSmoothing {
  double resample_step = 0.25;  // uniform arc-length step [m]
  double smoothing_sigma = 1.0; // Gaussian smoothing of the points, std [m]
  double heading_sigma = 0.5;   // extra smoothing of the heading, std [m]
};

// A route through a polyline of north-east points [m]: resampled, smoothed,
// heading splined; the arc length is scaled so that the route is
// `target_length` long (<= 0: keep the polyline's length). Points closer than
// 1 mm to the previous kept one are dropped (a stopped receiver). Throws
// std::invalid_argument if fewer than two distinct points remain.
Route RouteFromPolyline(const std::vector<Eigen::Vector2d>& points_ne,
                        const PolylineSmoothing& smoothing, double target_length,
                        double* polyline_length = nullptr);

// Reads the coordinates of the first LineString of a KML file as
// [lon, lat] in degrees. Throws InputError naming the file (and the line) when
// the file is missing, has no LineString, or a coordinate is not a number.
std::vector<Eigen::Vector2d> ReadKmlLineString(const std::string& path);

// lon/lat [deg] -> local north-east [m] about the first point (WGS-84, exact
// geodesy of wheelins/core/geodesy.h, height 0).
std::vector<Eigen::Vector2d> LonLatToNorthEast(const std::vector<Eigen::Vector2d>& lonlat_deg);

}  // namespace wheelins::simulator
