#include "hstool/numerics/second_order.hpp"

#include <algorithm>
#include <cmath>

namespace hstool {

double secondOrderStep(double w, double z, double t) {
  if (z < 1) {
    const double wd = w * std::sqrt(1 - z * z);
    return 1 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
  }
  if (z == 1) return 1 - std::exp(-w * t) * (1 + w * t);
  const double r = std::sqrt(z * z - 1), s1 = -w * (z - r), s2 = -w * (z + r);
  return 1 + (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s1 - s2);
}

double secondOrderOffsetDecay(double w, double z, double t) {
  if (z < 1) {
    const double wd = w * std::sqrt(1 - z * z);
    return std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
  }
  if (z == 1) return std::exp(-w * t) * (1 + w * t);
  const double r = std::sqrt(z * z - 1), s1 = -w * (z - r), s2 = -w * (z + r);
  return (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s2 - s1);
}

double secondOrderCrossing(double w, double z, double level) {
  // the response rises monotonically to its first peak (or forever when z >= 1): bisection there
  double hi = z < 1 ? M_PI / (w * std::sqrt(1 - z * z)) : std::max(50.0, 20 * z) / w;
  if (secondOrderStep(w, z, hi) < level) return -1;
  double lo = 0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (secondOrderStep(w, z, mid) < level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace hstool
