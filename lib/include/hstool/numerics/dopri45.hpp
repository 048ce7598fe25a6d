// The Dormand-Prince 5(4) embedded Runge-Kutta pair (Dormand & Prince 1980; Hairer, Norsett & Wanner,
// "Solving ODEs I", Table 5.2): fifth-order solution, fourth-order error estimate, adaptive step.
// A class of its own (Drake's integrators-as-classes), tested on closed-form ODEs in
// tests/unit/test_numerics.cpp; impact's reduced contact-phase integrator uses it.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace hstool {

template <size_t N>
class DormandPrince45 {
 public:
  using State = std::array<double, N>;

  /// Error per component i scaled by rtol (scale_i + max(|y_i|, |y_new_i|)): scale_i sets the size
  /// below which the tolerance is absolute (rtol scale_i).
  DormandPrince45(double rtol, const State& scale, double min_step = 1e-12) : rtol_(rtol), scale_(scale), min_step_(min_step) {}

  enum class Status { Accepted, NonFinite, StepTooSmall };
  struct Step {
    Status status = Status::Accepted;
    double taken = 0;  ///< the accepted step
    double next = 0;   ///< the suggested size of the next trial step
    double error = 0;  ///< the scaled error norm of the accepted (or last tried) step
  };

  /// One accepted step of y' = f(y) from y, trying `h` first and shrinking it until the error is
  /// within tolerance. On Accepted y holds the new state; otherwise y is unchanged and the status
  /// says why (a non-finite error; a step below min_step that still fails).
  template <class F>
  Step step(const F& f, State& y, double h) const {
    Step r;
    for (;;) {
      const State k1 = f(y);
      const State k2 = f(add(y, h, {{a21, &k1}}));
      const State k3 = f(add(y, h, {{a31, &k1}, {a32, &k2}}));
      const State k4 = f(add(y, h, {{a41, &k1}, {a42, &k2}, {a43, &k3}}));
      const State k5 = f(add(y, h, {{a51, &k1}, {a52, &k2}, {a53, &k3}, {a54, &k4}}));
      const State k6 = f(add(y, h, {{a61, &k1}, {a62, &k2}, {a63, &k3}, {a64, &k4}, {a65, &k5}}));
      const State yn = add(y, h, {{b1, &k1}, {b3, &k3}, {b4, &k4}, {b5, &k5}, {b6, &k6}});
      const State k7 = f(yn);
      double err = 0;
      for (size_t i = 0; i < N; ++i) {
        const double ei = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
        const double sc = rtol_ * (scale_[i] + std::max(std::abs(y[i]), std::abs(yn[i])));
        const double q = std::abs(ei) / sc;
        if (!(q <= err)) err = q;  // the larger one, and a NaN propagates (std::max would drop it)
      }
      r.error = err;
      if (!std::isfinite(err)) {
        r.status = Status::NonFinite;
        return r;
      }
      if (err > 1 && h < min_step_) {
        r.status = Status::StepTooSmall;
        return r;
      }
      if (err <= 1) {
        y = yn;
        r.taken = h;
        r.next = h * std::clamp(0.9 * std::pow(std::max(err, 1e-12), -0.2), 0.2, 5.0);
        return r;
      }
      h *= std::clamp(0.9 * std::pow(err, -0.25), 0.1, 0.9);
    }
  }

  // The tableau (public: the tests check its order conditions).
  static constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  static constexpr double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  static constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;

 private:
  struct Term {
    double c;
    const State* k;
  };
  static State add(const State& y, double h, std::initializer_list<Term> ks) {
    State s = y;
    for (const auto& t : ks)
      for (size_t i = 0; i < N; ++i) s[i] += h * t.c * (*t.k)[i];
    return s;
  }
  double rtol_;
  State scale_;
  double min_step_;
};

}  // namespace hstool
