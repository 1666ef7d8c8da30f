// One-dimensional smooth profiles used to build motions: piecewise cubic
// polynomials (splines of heading and speed) and sums of analytic terms
// (road pitch/roll, hills, road roughness).
//
// PiecewiseCubic: on [x_i, x_{i+1}], with u = x - x_i,
//   f(x) = c0_i + c1_i u + c2_i u^2 + c3_i u^3.
// Outside [x_0, x_n] it continues linearly with the end value and slope
// (f'' = 0). Integral(x) = int_{x_0}^x f, exact (quartic per piece).
// Builders:
//   NaturalCubicSpline: interpolating, C2, f'' = 0 at both ends.
//   Pchip: monotone piecewise cubic Hermite (Fritsch-Carlson), C1; keeps
//     flat stretches flat and never overshoots (speeds stay >= 0, stops stay
//     stops).
//   HermiteWithSlopes: cubic Hermite through (x_i, y_i) with slopes m_i.
// SmoothProfile: f(s) = sum of terms, each with analytic f, f', f'':
//   Bump (a hill or a valley) on [s0, s0 + L], u = (s - s0) / L:
//     f = A g(u) / max g,  g(u) = sin(2 pi u) sin^2(pi u),
//     zero with its first two derivatives at both ends (C2) and of zero mean,
//     so that a pitch bump climbs and descends back to the same height.
//   Sinusoid: f = A sin(2 pi s / lambda + phase).
#pragma once

#include <vector>

namespace wheelins::simulator {

// Value and first two derivatives of a scalar function.
struct Jet {
  double f = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
};

class PiecewiseCubic {
 public:
  PiecewiseCubic() = default;
  // knots x (strictly increasing, >= 2), coefficients per piece
  // (size knots - 1 each).
  PiecewiseCubic(std::vector<double> x, std::vector<double> c0, std::vector<double> c1,
                 std::vector<double> c2, std::vector<double> c3);

  bool empty() const { return x_.empty(); }
  Jet Evaluate(double x) const;
  double Integral(double x) const;  // int_{x_0}^{x} f
  double x_begin() const { return x_.front(); }
  double x_end() const { return x_.back(); }
  const std::vector<double>& knots() const { return x_; }
  // Third derivative on the piece containing x (constant per piece).
  double ThirdDerivative(double x) const;

 private:
  std::size_t Piece(double x) const;  // index i with x_i <= x < x_{i+1}
  std::vector<double> x_, c0_, c1_, c2_, c3_;
  std::vector<double> cumulative_;  // int_{x_0}^{x_i} f
};

PiecewiseCubic NaturalCubicSpline(const std::vector<double>& x, const std::vector<double>& y);
PiecewiseCubic Pchip(const std::vector<double>& x, const std::vector<double>& y);
PiecewiseCubic HermiteWithSlopes(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& m);

class SmoothProfile {
 public:
  void AddBump(double s0, double length, double amplitude);
  void AddSinusoid(double amplitude, double wavelength, double phase);
  Jet Evaluate(double s) const;
  bool empty() const { return bumps_.empty() && sines_.empty(); }
  // Points where a term is only C2 (bump ends), for integration tables.
  std::vector<double> Breakpoints() const;

 private:
  struct Bump {
    double s0, length, amplitude;
  };
  struct Sine {
    double amplitude, wavelength, phase;
  };
  std::vector<Bump> bumps_;
  std::vector<Sine> sines_;
};

// Bump shape g(u) = sin(2 pi u) sin^2(pi u) normalised to a maximum of 1, with
// derivatives in u (0 outside [0, 1]).
Jet UnitBump(double u);

// Discrete Gaussian smoothing of uniformly spaced samples (std `sigma`
// samples, ends mirrored).
std::vector<double> GaussianSmooth(const std::vector<double>& y, double sigma);

}  // namespace wheelins::simulator
