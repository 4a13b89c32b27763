// The one random source of a plant run.
//
// Engine: std::mt19937_64 seeded with the run's seed (its output sequence is fixed by the C++
// standard). Uniform deviates take the engine's top 53 bits. Normal deviates use Marsaglia's polar
// method with a natural logarithm written here from + − × ÷ only (and IEEE sqrt), so the stream is
// bit-identical on every standard library and architecture: std::normal_distribution's algorithm is
// implementation-defined, and libm's log may differ in the last bit between platforms.
#pragma once

#include <cstdint>
#include <random>

namespace hil::plant {

class NoiseSource {
 public:
  explicit NoiseSource(uint64_t seed) : engine_(seed) {}

  // Uniform on [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Standard normal N(0, 1). The polar method yields pairs; the second is kept for the next call.
  double normal();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Natural logarithm of x > 0 (finite) from arithmetic only; relative error below 1e-15.
// Precondition: x finite and > 0 (returns NaN otherwise).
double portable_log(double x);

}  // namespace hil::plant
