#include "hil/plant/noise.hpp"

#include <cmath>
#include <limits>

namespace hil::plant {

double portable_log(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
  // x = m · 2^e exactly, then m moved into [√½, √2) so that s = (m − 1)/(m + 1) ∈ [−0.1716, 0.1716].
  int e = 0;
  double m = std::frexp(x, &e);  // m ∈ [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    e -= 1;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // ln m = 2 atanh s = 2 (s + s³/3 + s⁵/5 + …); s² ≤ 0.0295, so terms up to s²³ reach 1e-18.
  double p = 1.0 / 23.0;
  for (int k = 21; k >= 1; k -= 2) p = 1.0 / k + s2 * p;
  const double ln_m = 2.0 * s * p;
  // ln 2 split in two (Cody–Waite) so that e·ln2 keeps its accuracy for large |e|.
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double de = static_cast<double>(e);
  return (de * kLn2Hi + ln_m) + de * kLn2Lo;
}

double NoiseSource::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0;
  double v = 0.0;
  double s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * portable_log(s) / s);
  spare_ = v * factor;
  has_spare_ = true;
  return u * factor;
}

}  // namespace hil::plant
