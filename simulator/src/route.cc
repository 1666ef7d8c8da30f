// Route geometry; the math is in route.h.
#include "wheelins/simulator/route.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "wheelins/core/error.h"
#include "wheelins/core/geodesy.h"

namespace wheelins::simulator {

namespace {
// 4-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 4> kGl4Nodes = {-0.8611363115940526, -0.3399810435848563,
                                             0.3399810435848563, 0.8611363115940526};
constexpr std::array<double, 4> kGl4Weights = {0.3478548451374538, 0.6521451548625461,
                                               0.6521451548625461, 0.3478548451374538};
constexpr double kDuplicatePointDistance = 1e-3;  // [m]
}  // namespace

Route::Route(PiecewiseCubic heading, double lead_length, double loop_length)
    : heading_(std::move(heading)), lead_length_(lead_length), loop_length_(loop_length) {
  if (loop_length_ > 0.0) {
    loop_heading_increment_ =
        heading_.Evaluate(lead_length_ + loop_length_).f - heading_.Evaluate(lead_length_).f;
  }
}

Jet Route::Heading(double s) const {
  if (loop_length_ > 0.0 && s > lead_length_ + loop_length_) {
    const double k = std::floor((s - lead_length_) / loop_length_);
    Jet j = heading_.Evaluate(s - k * loop_length_);
    j.f += k * loop_heading_increment_;
    return j;
  }
  return heading_.Evaluate(s);
}

Vec3 Route::Tangent(double s) const {
  const double psi = Heading(s).f;
  const double theta = pitch_.Evaluate(s).f;
  return Vec3(std::cos(theta) * std::cos(psi), std::cos(theta) * std::sin(psi),
              -std::sin(theta));
}

Vec3 Route::IntegrateTangent(double s0, double s1) const {
  const double half = 0.5 * (s1 - s0);
  const double mid = 0.5 * (s1 + s0);
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < kGl4Nodes.size(); ++i) {
    sum += kGl4Weights[i] * Tangent(mid + half * kGl4Nodes[i]);
  }
  return half * sum;
}

void Route::Prepare(double max_distance) {
  std::vector<double> nodes = {0.0};
  const std::vector<double>& knots = heading_.knots();
  if (loop_length_ > 0.0) {
    for (double x : knots) {
      if (x <= lead_length_ + loop_length_) nodes.push_back(x);
    }
    for (double base = loop_length_; lead_length_ + base < max_distance; base += loop_length_) {
      for (double x : knots) {
        if (x > lead_length_) nodes.push_back(x + base);
      }
    }
  } else {
    nodes.insert(nodes.end(), knots.begin(), knots.end());
  }
  for (const SmoothProfile* p : {&pitch_, &roll_}) {
    const std::vector<double> b = p->Breakpoints();
    nodes.insert(nodes.end(), b.begin(), b.end());
  }
  nodes.push_back(max_distance);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::remove_if(nodes.begin(), nodes.end(),
                             [max_distance](double x) { return x < 0.0 || x > max_distance; }),
              nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());

  table_s_.clear();
  table_p_.clear();
  table_s_.push_back(0.0);
  table_p_.push_back(Vec3::Zero());
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    const double a = nodes[i - 1];
    const double b = nodes[i];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a) / kMaxTableStep)));
    for (int k = 1; k <= steps; ++k) {
      const double s0 = table_s_.back();
      const double s1 = (k == steps) ? b : a + (b - a) * k / steps;
      table_p_.push_back(table_p_.back() + IntegrateTangent(s0, s1));
      table_s_.push_back(s1);
    }
  }
}

Vec3 Route::Position(double s) const {
  if (table_s_.empty()) throw std::logic_error("Route::Position before Prepare");
  const auto it = std::upper_bound(table_s_.begin(), table_s_.end(), s);
  const std::size_t j = (it == table_s_.begin()) ? 0 : (it - table_s_.begin()) - 1;
  return table_p_[j] + IntegrateTangent(table_s_[j], s);
}

RoutePoint Route::Evaluate(double s) const {
  RoutePoint r;
  r.s = s;
  r.p_n = Position(s);
  r.heading = Heading(s);
  r.pitch = pitch_.Evaluate(s);
  r.roll = roll_.Evaluate(s);
  r.lateral = lateral_.Evaluate(s);
  r.vertical = vertical_.Evaluate(s);
  return r;
}

PiecewiseCubic HeadingFromSegments(const std::vector<CurvatureSegment>& segments,
                                   double initial_heading) {
  if (segments.empty()) throw std::invalid_argument("HeadingFromSegments: no segment");
  std::vector<double> x = {0.0}, c0, c1, c2, c3;
  double psi = initial_heading;
  for (const CurvatureSegment& seg : segments) {
    if (!(seg.length > 0.0)) throw std::invalid_argument("curvature segment length must be > 0");
    const double rate = (seg.curvature_end - seg.curvature_begin) / seg.length;
    c0.push_back(psi);
    c1.push_back(seg.curvature_begin);
    c2.push_back(0.5 * rate);
    c3.push_back(0.0);
    psi += seg.curvature_begin * seg.length + 0.5 * rate * seg.length * seg.length;
    x.push_back(x.back() + seg.length);
  }
  return PiecewiseCubic(x, c0, c1, c2, c3);
}

Route RouteFromSegments(const std::vector<CurvatureSegment>& lead,
                        const std::vector<CurvatureSegment>& loop, double initial_heading) {
  std::vector<CurvatureSegment> all = lead;
  all.insert(all.end(), loop.begin(), loop.end());
  double lead_length = 0.0, loop_length = 0.0;
  for (const auto& s : lead) lead_length += s.length;
  for (const auto& s : loop) loop_length += s.length;
  return Route(HeadingFromSegments(all, initial_heading), lead_length, loop_length);
}

Route RouteFromPolyline(const std::vector<Eigen::Vector2d>& points_ne,
                        const PolylineSmoothing& smoothing, double target_length,
                        double* polyline_length) {
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : points_ne) {
    if (pts.empty() || (p - pts.back()).norm() > kDuplicatePointDistance) pts.push_back(p);
  }
  if (pts.size() < 2) throw std::invalid_argument("RouteFromPolyline: fewer than 2 distinct points");
  std::vector<double> chord(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) chord[i] = chord[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double length = chord.back();
  if (polyline_length) *polyline_length = length;

  // Uniform arc-length resampling (linear along the polyline).
  const std::size_t n = std::max<std::size_t>(
      3, static_cast<std::size_t>(std::ceil(length / smoothing.resample_step)) + 1);
  const double step = length / static_cast<double>(n - 1);
  std::vector<double> north(n), east(n);
  std::size_t seg = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double c = std::min(length, step * static_cast<double>(j));
    while (seg + 2 < pts.size() && chord[seg + 1] < c) ++seg;
    const double w = (c - chord[seg]) / (chord[seg + 1] - chord[seg]);
    const Eigen::Vector2d p = (1.0 - w) * pts[seg] + w * pts[seg + 1];
    north[j] = p.x();
    east[j] = p.y();
  }
  north = GaussianSmooth(north, smoothing.smoothing_sigma / step);
  east = GaussianSmooth(east, smoothing.smoothing_sigma / step);

  // Heading from central differences, unwrapped, smoothed again.
  std::vector<double> heading(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t a = (j == 0) ? 0 : j - 1;
    const std::size_t b = (j + 1 == n) ? n - 1 : j + 1;
    heading[j] = std::atan2(east[b] - east[a], north[b] - north[a]);
    if (j > 0) heading[j] = heading[j - 1] + WrapPi(heading[j] - heading[j - 1]);
  }
  heading = GaussianSmooth(heading, smoothing.heading_sigma / step);

  const double scale = (target_length > 0.0) ? target_length / length : 1.0;
  std::vector<double> s(n);
  for (std::size_t j = 0; j < n; ++j) s[j] = scale * step * static_cast<double>(j);
  return Route(NaturalCubicSpline(s, heading), s.back(), 0.0);
}

std::vector<Eigen::Vector2d> ReadKmlLineString(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the KML file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  auto line_of = [&text](std::size_t pos) {
    return "line " + std::to_string(1 + std::count(text.begin(), text.begin() + pos, '\n'));
  };
  const std::size_t ls = text.find("<LineString>");
  if (ls == std::string::npos) throw InputError(path, "", "no <LineString> element");
  const std::size_t open = text.find("<coordinates>", ls);
  const std::size_t close = text.find("</coordinates>", ls);
  if (open == std::string::npos || close == std::string::npos || close < open) {
    throw InputError(path, line_of(ls), "<LineString> without <coordinates>...</coordinates>");
  }
  std::vector<Eigen::Vector2d> out;
  std::size_t pos = open + std::string("<coordinates>").size();
  while (pos < close) {
    while (pos < close && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    if (pos >= close) break;
    std::size_t end = pos;
    while (end < close && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    const std::string token = text.substr(pos, end - pos);
    double lon = 0.0, lat = 0.0;
    char comma = 0;
    std::istringstream ts(token);
    if (!(ts >> lon >> comma >> lat) || comma != ',' || !std::isfinite(lon) ||
        !std::isfinite(lat) || std::abs(lat) > 90.0 || std::abs(lon) > 360.0) {
      throw InputError(path, line_of(pos), "coordinate '" + token + "' is not lon,lat[,alt] in degrees");
    }
    out.emplace_back(lon, lat);
    pos = end;
  }
  if (out.size() < 2) throw InputError(path, line_of(open), "fewer than 2 coordinates in the LineString");
  return out;
}

std::vector<Eigen::Vector2d> LonLatToNorthEast(const std::vector<Eigen::Vector2d>& lonlat_deg) {
  std::vector<Eigen::Vector2d> out;
  if (lonlat_deg.empty()) return out;
  Geodetic origin;
  origin.lon = lonlat_deg.front().x() * kDegToRad;
  origin.lat = lonlat_deg.front().y() * kDegToRad;
  const LocalNed ned(origin);
  for (const auto& p : lonlat_deg) {
    Geodetic g;
    g.lon = p.x() * kDegToRad;
    g.lat = p.y() * kDegToRad;
    const Vec3 p_n = ned.ToNed(g);
    out.emplace_back(p_n.x(), p_n.y());
  }
  return out;
}

}  // namespace wheelins::simulator
