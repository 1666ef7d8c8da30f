// Chi-square distribution helpers for innovation gating and NEES checks.
//
//   P(k, x)      = regularised lower incomplete gamma function gamma(k, x)/Gamma(k)
//   CDF_chi2(d, x) = P(d/2, x/2)
//   Quantile(d, p) = the x with CDF_chi2(d, x) = p (bisection on the CDF,
//                    monotone, to a relative tolerance of 1e-12).
// P(k, x) is evaluated by its power series for x < k + 1 and by the Lentz
// continued fraction for the upper tail otherwise (Numerical Recipes
// approach, written from the formulas).
#pragma once

namespace wheelins {
namespace ekf {

// Regularised lower incomplete gamma P(k, x), k > 0, x >= 0.
double RegularizedLowerGamma(double k, double x);

// CDF of the chi-square distribution with `dof` degrees of freedom at x.
double ChiSquareCdf(int dof, double x);

// Quantile (inverse CDF) of the chi-square distribution, 0 < p < 1.
double ChiSquareQuantile(int dof, double p);

}  // namespace ekf
}  // namespace wheelins
