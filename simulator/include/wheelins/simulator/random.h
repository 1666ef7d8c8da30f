// Portable, deterministic random numbers for the simulator.
//
// std::mt19937_64 is fully specified by the C++ standard (same sequence on
// every standard library); std::normal_distribution and
// std::uniform_real_distribution are not. The distributions are therefore
// implemented here:
//   Uniform01(): u = ((x >> 11) + 0.5) * 2^-53, x the next 64-bit output,
//                so u lies in the open interval (0, 1);
//   Gaussian():  Box-Muller, z0 = sqrt(-2 ln u1) cos(2 pi u2),
//                z1 = sqrt(-2 ln u1) sin(2 pi u2) (z1 kept for the next call).
// Gauss-Markov step (first order, correlation time tau, steady-state std):
//   x_k = e^{-dt/tau} x_{k-1} + std sqrt(1 - e^{-2 dt/tau}) n_k, n_k ~ N(0, 1),
// per axis (AdvanceGaussMarkov); GaussianVec3 draws x, y, z in that order.
// Independent streams for the individual error sources are derived from one
// seed with SplitMix64 (DeriveSeed), so that switching one error source on or
// off does not change the random numbers of the others.
#pragma once

#include <cstdint>
#include <random>

#include "wheelins/core/types.h"

namespace wheelins::simulator {

// SplitMix64 hash of (seed, stream): a well-mixed 64-bit seed per stream.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  Rng(std::uint64_t seed, std::uint64_t stream) : engine_(DeriveSeed(seed, stream)) {}

  double Uniform01();                      // in (0, 1)
  double Uniform(double lo, double hi);    // in (lo, hi)
  double Gaussian();                       // N(0, 1)
  double Gaussian(double stddev) { return stddev * Gaussian(); }

 private:
  std::mt19937_64 engine_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

// Three independent N(0, std^2) draws (x, y, z in that order).
Vec3 GaussianVec3(Rng* rng, double std);

// One first-order Gauss-Markov step of every axis of x (formula above); no
// draw when std <= 0.
void AdvanceGaussMarkov(Vec3* x, double std, double tau, double dt, Rng* rng);

}  // namespace wheelins::simulator
