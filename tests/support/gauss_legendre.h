// The 5-point Gauss-Legendre rule on [-1, 1], shared by the test-support
// generators that average analytic motion over a sample interval.
#pragma once

namespace wheelins {
namespace test {

constexpr int kGaussNodes = 5;
constexpr double kGaussX[kGaussNodes] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                         0.5384693101056831, 0.9061798459386640};
constexpr double kGaussW[kGaussNodes] = {0.2369268850561891, 0.4786286704993665,
                                         0.5688888888888889, 0.4786286704993665,
                                         0.2369268850561891};

}  // namespace test
}  // namespace wheelins
