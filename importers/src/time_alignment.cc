// Cross-correlation time alignment; the method is in time_alignment.h.
#include "wheelins/importers/time_alignment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wheelins {
namespace importers {
namespace {

// Signal on the grid t = k h, k = first .. first + v.size() - 1.
struct Gridded {
  long first = 0;
  std::vector<double> v;
};

Gridded Resample(const ScalarSeries& s, double h) {
  Gridded g;
  if (s.t.size() < 2) return g;
  const long k0 = static_cast<long>(std::ceil(s.t.front() / h));
  const long k1 = static_cast<long>(std::floor(s.t.back() / h));
  g.first = k0;
  std::size_t j = 0;
  for (long k = k0; k <= k1; ++k) {
    const double t = k * h;
    while (j + 2 < s.t.size() && s.t[j + 1] < t) ++j;
    const double t0 = s.t[j], t1 = s.t[j + 1];
    const double a = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
    g.v.push_back((1.0 - a) * s.value[j] + a * s.value[j + 1]);
  }
  return g;
}

std::vector<double> MovingAverage(const std::vector<double>& v, int half_width) {
  if (half_width <= 0) return v;
  std::vector<double> prefix(v.size() + 1, 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) prefix[i + 1] = prefix[i] + v[i];
  std::vector<double> out(v.size());
  const long n = static_cast<long>(v.size());
  for (long i = 0; i < n; ++i) {
    const long a = std::max(0L, i - half_width), b = std::min(n, i + half_width + 1);
    out[i] = (prefix[b] - prefix[a]) / static_cast<double>(b - a);
  }
  return out;
}

// Pearson correlation of s(k) and r(k - m) over sensor grid indices k in
// [k_begin, k_end) (absolute grid indices). Returns NaN if fewer than
// min_points pairs overlap. *pairs receives the count.
double Correlation(const Gridded& s, const Gridded& r, long m, long k_begin, long k_end,
                   long min_points, long* pairs) {
  // Valid k: inside s, and k - m inside r.
  const long lo = std::max({k_begin, s.first, r.first + m});
  const long hi = std::min({k_end, s.first + static_cast<long>(s.v.size()),
                            r.first + static_cast<long>(r.v.size()) + m});
  const long n = hi - lo;
  if (pairs) *pairs = std::max(0L, n);
  if (n < std::max(min_points, 3L)) return std::nan("");
  double ss = 0, sr = 0, sss = 0, srr = 0, ssr = 0;
  for (long k = lo; k < hi; ++k) {
    const double a = s.v[k - s.first], b = r.v[k - m - r.first];
    ss += a;
    sr += b;
    sss += a * a;
    srr += b * b;
    ssr += a * b;
  }
  const double cov = ssr - ss * sr / n;
  const double va = sss - ss * ss / n, vb = srr - sr * sr / n;
  if (va <= 0.0 || vb <= 0.0) return std::nan("");
  return cov / std::sqrt(va * vb);
}

struct Peak {
  double lag_steps = 0.0;  // refined
  double rho = -2.0;
  long m = 0;
  bool found = false;
};

Peak FindPeak(const Gridded& s, const Gridded& r, long m_lo, long m_hi, long k_begin, long k_end,
              long min_points) {
  std::vector<double> rho(m_hi - m_lo + 1, std::nan(""));
  Peak p;
  for (long m = m_lo; m <= m_hi; ++m) {
    const double c = Correlation(s, r, m, k_begin, k_end, min_points, nullptr);
    rho[m - m_lo] = c;
    if (std::isfinite(c) && c > p.rho) {
      p.rho = c;
      p.m = m;
      p.found = true;
    }
  }
  if (!p.found) return p;
  p.lag_steps = static_cast<double>(p.m);
  if (p.m > m_lo && p.m < m_hi) {
    const double ym = rho[p.m - 1 - m_lo], y0 = rho[p.m - m_lo], yp = rho[p.m + 1 - m_lo];
    const double denom = ym - 2.0 * y0 + yp;
    if (std::isfinite(ym) && std::isfinite(yp) && denom < 0.0) {
      const double delta = 0.5 * (ym - yp) / denom;
      p.lag_steps += delta;
      p.rho = y0 - 0.25 * (ym - yp) * delta;
    }
  }
  return p;
}

}  // namespace

AlignmentResult EstimateTimeOffset(const ScalarSeries& sensor, const ScalarSeries& reference,
                                   const AlignmentOptions& o) {
  if (!(o.grid_step > 0.0) || !(o.max_lag > 0.0) || !(o.half_search > 0.0) || o.smoothing < 0.0)
    throw std::invalid_argument("time alignment: grid_step, max_lag, half_search must be > 0");
  const double h = o.grid_step;
  Gridded s = Resample(sensor, h);
  const Gridded r = Resample(reference, h);
  constexpr std::size_t kMinGridPoints = 10;
  if (s.v.size() < kMinGridPoints || r.v.size() < kMinGridPoints)
    throw std::invalid_argument("time alignment: a signal is too short to correlate");
  s.v = MovingAverage(s.v, static_cast<int>(std::lround(0.5 * o.smoothing / h)));

  const long max_m = static_cast<long>(std::ceil(o.max_lag / h));
  const long shorter = static_cast<long>(std::min(s.v.size(), r.v.size()));
  const long min_points = static_cast<long>(o.min_overlap_fraction * shorter);
  const long k_all_begin = s.first, k_all_end = s.first + static_cast<long>(s.v.size());
  const Peak all = FindPeak(s, r, -max_m, max_m, k_all_begin, k_all_end, min_points);
  if (!all.found) throw std::invalid_argument("time alignment: no lag with enough overlap");

  AlignmentResult res;
  res.offset = all.lag_steps * h;
  res.peak_correlation = all.rho;
  // The overlap at the peak, split in two halves.
  const long lo = std::max(s.first, r.first + all.m);
  const long hi = std::min(k_all_end, r.first + static_cast<long>(r.v.size()) + all.m);
  res.overlap = (hi - lo) * h;
  const long mid = (lo + hi) / 2;
  const long half_m = static_cast<long>(std::ceil(o.half_search / h));
  const long half_min = (hi - lo) / 4;
  const Peak first = FindPeak(s, r, all.m - half_m, all.m + half_m, lo, mid, half_min);
  const Peak second = FindPeak(s, r, all.m - half_m, all.m + half_m, mid, hi, half_min);
  res.offset_first_half = first.found ? first.lag_steps * h : std::nan("");
  res.offset_second_half = second.found ? second.lag_steps * h : std::nan("");
  res.peak_first_half = first.found ? first.rho : std::nan("");
  res.peak_second_half = second.found ? second.rho : std::nan("");
  return res;
}

ScalarSeries WheelSpeedMagnitude(const ImuSeries& imu, const Vec3& axle_b, double radius) {
  ScalarSeries s;
  s.t.reserve(imu.size());
  s.value.reserve(imu.size());
  for (const ImuSample& x : imu) {
    s.t.push_back(x.t);
    s.value.push_back(std::abs(axle_b.dot(x.gyro)) * radius);
  }
  return s;
}

ScalarSeries ReferenceHorizontalSpeed(const TruthSeries& reference) {
  ScalarSeries s;
  for (const TruthRecord& r : reference) {
    s.t.push_back(r.t);
    s.value.push_back(r.v_wheel_n.head<2>().norm());
  }
  return s;
}

ScalarSeries AngularRateMagnitude(const ImuSeries& imu) {
  ScalarSeries s;
  for (const ImuSample& x : imu) {
    s.t.push_back(x.t);
    s.value.push_back(x.gyro.norm());
  }
  return s;
}

}  // namespace importers
}  // namespace wheelins
