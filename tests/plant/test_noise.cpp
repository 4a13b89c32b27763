// The noise source: the portable logarithm, the normal deviates' moments, seeding.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hil/plant/noise.hpp"

namespace hil::plant {
namespace {

TEST(PlantNoise, PortableLogMatchesLibmToAFewUlp) {
  NoiseSource u(7);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    // Spread over many binades, including the polar method's range (0, 1).
    const double x = std::ldexp(0.5 + u.uniform(), static_cast<int>(u.uniform() * 200.0) - 150);
    worst = std::max(worst, std::abs(portable_log(x) - std::log(x)) / std::max(1.0, std::abs(std::log(x))));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(portable_log(1.0), 0.0);
  EXPECT_TRUE(std::isnan(portable_log(0.0)));
  EXPECT_TRUE(std::isnan(portable_log(-1.0)));
}

TEST(PlantNoise, NormalDeviatesHaveTheMomentsOfAStandardNormal) {
  NoiseSource n(12345);
  const int N = 1000000;
  double m1 = 0.0, m2 = 0.0, m4 = 0.0;
  int beyond3 = 0;
  for (int i = 0; i < N; ++i) {
    const double z = n.normal();
    m1 += z;
    m2 += z * z;
    m4 += z * z * z * z;
    beyond3 += std::abs(z) > 3.0;
  }
  m1 /= N;
  m2 /= N;
  m4 /= N;
  EXPECT_NEAR(m1, 0.0, 5.0 / std::sqrt(N));
  EXPECT_NEAR(m2, 1.0, 5.0 * std::sqrt(2.0 / N));
  EXPECT_NEAR(m4, 3.0, 5.0 * std::sqrt(96.0 / N));  // Var(z⁴) = 105 − 9
  // P(|z| > 3) = 0.0027
  EXPECT_NEAR(beyond3 / static_cast<double>(N), 0.0026998, 5.0 * std::sqrt(0.0027 / N));
}

TEST(PlantNoise, SeedsDetermineTheStream) {
  NoiseSource a(99), b(99), c(100);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs = differs || x != c.normal();
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace hil::plant
