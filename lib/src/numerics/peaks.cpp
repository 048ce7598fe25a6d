#include "hstool/numerics/peaks.hpp"

#include <algorithm>
#include <cmath>

namespace hstool {

std::pair<double, double> refinedMaximumAt(const std::vector<double>& T, const std::vector<double>& V, const std::vector<double>& D,
                                           double t_switch, size_t k) {
  std::pair<double, double> best{T[k], V[k]};
  for (size_t a : {k > 0 ? k - 1 : k, k}) {
    size_t b = a + 1;
    if (b >= V.size() || a == b) continue;
    if (!(V[a] > 0 && V[b] > 0) || !(D[a] > 0 && D[b] < 0)) continue;
    if (t_switch >= T[a] && t_switch <= T[b]) continue;  // a kink: no smooth interpolant
    double h = T[b] - T[a];
    // p(x) = h00 V_a + h10 h D_a + h01 V_b + h11 h D_b, x in [0, 1]; p'(x) = A x^2 + B x + C
    double A = 6 * V[a] + 3 * h * D[a] - 6 * V[b] + 3 * h * D[b];
    double B = -6 * V[a] - 4 * h * D[a] + 6 * V[b] - 2 * h * D[b];
    double C = h * D[a];
    double x = -1;
    if (std::abs(A) < 1e-300)
      x = -C / B;
    else {
      double disc = B * B - 4 * A * C;
      if (disc < 0) continue;
      double sq = std::sqrt(disc);
      for (double r : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)})
        if (r > 0 && r < 1 && (x < 0 || r < x)) x = r;  // first root: the maximum (p' goes + to -)
    }
    if (!(x > 0 && x < 1)) continue;
    double x2 = x * x, x3 = x2 * x;
    double p = (2 * x3 - 3 * x2 + 1) * V[a] + (x3 - 2 * x2 + x) * h * D[a] + (-2 * x3 + 3 * x2) * V[b] + (x3 - x2) * h * D[b];
    if (p > best.second) best = {T[a] + x * h, p};
  }
  return best;
}

std::pair<double, double> refinedMaximum(const std::vector<double>& T, const std::vector<double>& V, const std::vector<double>& D,
                                         double t_switch) {
  return refinedMaximumAt(T, V, D, t_switch, static_cast<size_t>(std::max_element(V.begin(), V.end()) - V.begin()));
}

double timeAbove(double a, double b, double lim, double dt) {
  if (a > lim && b > lim) return dt;
  if (a <= lim && b <= lim) return 0.0;
  return dt * (std::max(a, b) - lim) / std::abs(b - a);
}

}  // namespace hstool
