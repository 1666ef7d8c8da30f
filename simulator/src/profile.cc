// Smooth 1-D profiles; the formulas are in profile.h.
#include "wheelins/simulator/profile.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wheelins/core/conventions.h"

namespace wheelins::simulator {

PiecewiseCubic::PiecewiseCubic(std::vector<double> x, std::vector<double> c0,
                               std::vector<double> c1, std::vector<double> c2,
                               std::vector<double> c3)
    : x_(std::move(x)), c0_(std::move(c0)), c1_(std::move(c1)), c2_(std::move(c2)),
      c3_(std::move(c3)) {
  const std::size_t pieces = x_.size() - 1;
  if (x_.size() < 2 || c0_.size() != pieces || c1_.size() != pieces ||
      c2_.size() != pieces || c3_.size() != pieces) {
    throw std::invalid_argument("PiecewiseCubic: inconsistent sizes");
  }
  cumulative_.assign(x_.size(), 0.0);
  for (std::size_t i = 0; i < pieces; ++i) {
    const double h = x_[i + 1] - x_[i];
    if (!(h > 0.0)) throw std::invalid_argument("PiecewiseCubic: knots must increase");
    cumulative_[i + 1] = cumulative_[i] + h * (c0_[i] + h * (c1_[i] / 2.0 +
                                                  h * (c2_[i] / 3.0 + h * c3_[i] / 4.0)));
  }
}

std::size_t PiecewiseCubic::Piece(double x) const {
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  std::size_t i = (it == x_.begin()) ? 0 : static_cast<std::size_t>(it - x_.begin()) - 1;
  return std::min(i, x_.size() - 2);
}

Jet PiecewiseCubic::Evaluate(double x) const {
  Jet j;
  const std::size_t last = x_.size() - 1;
  if (x < x_.front() || x > x_.back()) {  // linear continuation
    const bool before = x < x_.front();
    const Jet end = Evaluate(before ? x_.front() : x_.back());
    const double dx = x - (before ? x_.front() : x_[last]);
    j.f = end.f + end.d1 * dx;
    j.d1 = end.d1;
    j.d2 = 0.0;
    return j;
  }
  const std::size_t i = Piece(x);
  const double u = x - x_[i];
  j.f = c0_[i] + u * (c1_[i] + u * (c2_[i] + u * c3_[i]));
  j.d1 = c1_[i] + u * (2.0 * c2_[i] + u * 3.0 * c3_[i]);
  j.d2 = 2.0 * c2_[i] + 6.0 * c3_[i] * u;
  return j;
}

double PiecewiseCubic::ThirdDerivative(double x) const {
  if (x < x_.front() || x > x_.back()) return 0.0;
  return 6.0 * c3_[Piece(x)];
}

double PiecewiseCubic::Integral(double x) const {
  if (x <= x_.front()) {
    const Jet e = Evaluate(x_.front());
    const double dx = x - x_.front();
    return e.f * dx + 0.5 * e.d1 * dx * dx;
  }
  if (x >= x_.back()) {
    const Jet e = Evaluate(x_.back());
    const double dx = x - x_.back();
    return cumulative_.back() + e.f * dx + 0.5 * e.d1 * dx * dx;
  }
  const std::size_t i = Piece(x);
  const double u = x - x_[i];
  return cumulative_[i] +
         u * (c0_[i] + u * (c1_[i] / 2.0 + u * (c2_[i] / 3.0 + u * c3_[i] / 4.0)));
}

PiecewiseCubic HermiteWithSlopes(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& m) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n || m.size() != n) {
    throw std::invalid_argument("HermiteWithSlopes: need >= 2 points of equal sizes");
  }
  std::vector<double> c0(n - 1), c1(n - 1), c2(n - 1), c3(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = x[i + 1] - x[i];
    const double delta = (y[i + 1] - y[i]) / h;
    c0[i] = y[i];
    c1[i] = m[i];
    c2[i] = (3.0 * delta - 2.0 * m[i] - m[i + 1]) / h;
    c3[i] = (m[i] + m[i + 1] - 2.0 * delta) / (h * h);
  }
  return PiecewiseCubic(x, c0, c1, c2, c3);
}

PiecewiseCubic Pchip(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n) throw std::invalid_argument("Pchip: need >= 2 points");
  std::vector<double> h(n - 1), delta(n - 1), m(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    delta[i] = (y[i + 1] - y[i]) / h[i];
  }
  // Interior slopes: weighted harmonic mean (Fritsch-Butland), zero at extrema.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0.0) {
      m[i] = 0.0;
    } else {
      const double w1 = 2.0 * h[i] + h[i - 1];
      const double w2 = h[i] + 2.0 * h[i - 1];
      m[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }
  // End slopes: one-sided three-point formula, limited to keep monotonicity.
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (s * d0 <= 0.0) {
      s = 0.0;
    } else if (d0 * d1 <= 0.0 && std::abs(s) > std::abs(3.0 * d0)) {
      s = 3.0 * d0;
    }
    return s;
  };
  if (n == 2) {
    m[0] = m[1] = delta[0];
  } else {
    m[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    m[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
  }
  return HermiteWithSlopes(x, y, m);
}

PiecewiseCubic NaturalCubicSpline(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n) throw std::invalid_argument("NaturalCubicSpline: need >= 2 points");
  // Second derivatives M_i: tridiagonal system, M_0 = M_{n-1} = 0 (Thomas algorithm).
  std::vector<double> M(n, 0.0);
  if (n > 2) {
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = x[i] - x[i - 1];
      const double h1 = x[i + 1] - x[i];
      a[i] = h0;
      b[i] = 2.0 * (h0 + h1);
      c[i] = h1;
      d[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    }
    for (std::size_t i = 1; i < n; ++i) {
      const double w = a[i] / b[i - 1];
      b[i] -= w * c[i - 1];
      d[i] -= w * d[i - 1];
    }
    M[n - 1] = d[n - 1] / b[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) M[i] = (d[i] - c[i] * M[i + 1]) / b[i];
  }
  std::vector<double> c0(n - 1), c1(n - 1), c2(n - 1), c3(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = x[i + 1] - x[i];
    c0[i] = y[i];
    c1[i] = (y[i + 1] - y[i]) / h - h * (2.0 * M[i] + M[i + 1]) / 6.0;
    c2[i] = M[i] / 2.0;
    c3[i] = (M[i + 1] - M[i]) / (6.0 * h);
  }
  return PiecewiseCubic(x, c0, c1, c2, c3);
}

namespace {
// max of sin(2 pi u) sin^2(pi u) on [0, 1], at u = 1/3: (sqrt(3)/2)^3.
const double kBumpMax = std::pow(std::sqrt(3.0) / 2.0, 3);
}  // namespace

Jet UnitBump(double u) {
  Jet j;
  if (u <= 0.0 || u >= 1.0) return j;
  const double two_pi_u = 2.0 * kPi * u;
  const double s1 = std::sin(kPi * u);
  const double s2 = std::sin(two_pi_u);
  const double c2 = std::cos(two_pi_u);
  j.f = s2 * s1 * s1 / kBumpMax;
  j.d1 = (2.0 * kPi * c2 * s1 * s1 + kPi * s2 * s2) / kBumpMax;
  j.d2 = (-4.0 * kPi * kPi * s2 * s1 * s1 + 6.0 * kPi * kPi * s2 * c2) / kBumpMax;
  return j;
}

void SmoothProfile::AddBump(double s0, double length, double amplitude) {
  if (!(length > 0.0)) throw std::invalid_argument("SmoothProfile: bump length must be > 0");
  bumps_.push_back({s0, length, amplitude});
}

void SmoothProfile::AddSinusoid(double amplitude, double wavelength, double phase) {
  if (!(wavelength > 0.0)) throw std::invalid_argument("SmoothProfile: wavelength must be > 0");
  sines_.push_back({amplitude, wavelength, phase});
}

Jet SmoothProfile::Evaluate(double s) const {
  Jet j;
  for (const Bump& b : bumps_) {
    const Jet u = UnitBump((s - b.s0) / b.length);
    j.f += b.amplitude * u.f;
    j.d1 += b.amplitude * u.d1 / b.length;
    j.d2 += b.amplitude * u.d2 / (b.length * b.length);
  }
  for (const Sine& w : sines_) {
    const double k = 2.0 * kPi / w.wavelength;
    const double arg = k * s + w.phase;
    j.f += w.amplitude * std::sin(arg);
    j.d1 += w.amplitude * k * std::cos(arg);
    j.d2 -= w.amplitude * k * k * std::sin(arg);
  }
  return j;
}

std::vector<double> SmoothProfile::Breakpoints() const {
  std::vector<double> p;
  for (const Bump& b : bumps_) {
    p.push_back(b.s0);
    p.push_back(b.s0 + b.length);
  }
  return p;
}

std::vector<double> GaussianSmooth(const std::vector<double>& y, double sigma) {
  const long n = static_cast<long>(y.size());
  if (sigma <= 0.0 || n < 2) return y;
  constexpr double kKernelHalfWidthSigmas = 4.0;
  const long half = static_cast<long>(std::ceil(kKernelHalfWidthSigmas * sigma));
  std::vector<double> w(2 * half + 1);
  double sum = 0.0;
  for (long k = -half; k <= half; ++k) {
    w[k + half] = std::exp(-0.5 * (k / sigma) * (k / sigma));
    sum += w[k + half];
  }
  for (double& v : w) v /= sum;
  std::vector<double> out(n, 0.0);
  for (long i = 0; i < n; ++i) {
    double acc = 0.0;
    for (long k = -half; k <= half; ++k) {
      const long j = i + k;  // odd (point) reflection keeps straight ends straight
      double v;
      if (j < 0) {
        v = 2.0 * y[0] - y[std::min(-j, n - 1)];  // odd reflection at the start
      } else if (j >= n) {
        v = 2.0 * y[n - 1] - y[std::max(2 * (n - 1) - j, 0L)];  // and at the end
      } else {
        v = y[j];
      }
      acc += w[k + half] * v;
    }
    out[i] = acc;
  }
  return out;
}

}  // namespace wheelins::simulator
