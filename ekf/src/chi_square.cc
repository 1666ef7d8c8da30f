// Chi-square helpers; the formulas are in chi_square.h.
#include "wheelins/ekf/chi_square.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace wheelins {
namespace ekf {
namespace {
constexpr int kMaxIterations = 500;
constexpr double kEps = 1e-15;
constexpr double kTiny = 1e-300;
constexpr double kQuantileRelTol = 1e-12;
}  // namespace

double RegularizedLowerGamma(double k, double x) {
  if (!(k > 0.0) || x < 0.0) throw std::invalid_argument("RegularizedLowerGamma: k > 0, x >= 0");
  if (x == 0.0) return 0.0;
  const double log_prefactor = -x + k * std::log(x) - std::lgamma(k);
  if (x < k + 1.0) {
    // Series: P = e^-x x^k / Gamma(k+1) * sum_n x^n / ((k+1)...(k+n)).
    double term = 1.0 / k;
    double sum = term;
    double a = k;
    for (int n = 0; n < kMaxIterations; ++n) {
      a += 1.0;
      term *= x / a;
      sum += term;
      if (std::abs(term) < std::abs(sum) * kEps) break;
    }
    return sum * std::exp(log_prefactor);
  }
  // Continued fraction for Q = 1 - P (modified Lentz).
  double b = x + 1.0 - k;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < kMaxIterations; ++i) {
    const double an = -i * (i - k);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

double ChiSquareCdf(int dof, double x) {
  if (dof <= 0) throw std::invalid_argument("ChiSquareCdf: dof must be > 0");
  if (x <= 0.0) return 0.0;
  return RegularizedLowerGamma(0.5 * dof, 0.5 * x);
}

double ChiSquareQuantile(int dof, double p) {
  if (dof <= 0) throw std::invalid_argument("ChiSquareQuantile: dof must be > 0");
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("ChiSquareQuantile: 0 < p < 1");
  double lo = 0.0;
  double hi = std::max(1.0, 2.0 * dof);
  while (ChiSquareCdf(dof, hi) < p) hi *= 2.0;
  for (int i = 0; i < kMaxIterations && (hi - lo) > kQuantileRelTol * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (ChiSquareCdf(dof, mid) < p) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace ekf
}  // namespace wheelins
