// The numerics layer on closed forms (issue 16: pieces that now stand alone get their own tests).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hstool/numerics/dopri45.hpp"
#include "hstool/numerics/peaks.hpp"
#include "hstool/numerics/second_order.hpp"

using namespace hstool;
using DP1 = DormandPrince45<1>;
using DP2 = DormandPrince45<2>;

// Order conditions of the Dormand-Prince 5(4) tableau (Hairer, Norsett & Wanner I, Table 5.2): the
// fifth-order weights b integrate t^k exactly for k < 5, the rows of a sum to c, and the error
// weights e (b - b_hat) sum to 0.
TEST(DormandPrince45, TableauSatisfiesTheOrderConditions) {
  const double c[7] = {0, DP1::c2, DP1::c3, DP1::c4, DP1::c5, 1, 1};
  const double b[7] = {DP1::b1, 0, DP1::b3, DP1::b4, DP1::b5, DP1::b6, 0};
  for (int k = 0; k < 5; ++k) {
    double s = 0;
    for (int i = 0; i < 7; ++i) s += b[i] * std::pow(c[i], k);
    EXPECT_NEAR(s, 1.0 / (k + 1), 1e-15) << "k = " << k;
  }
  EXPECT_NEAR(DP1::a21, DP1::c2, 1e-15);
  EXPECT_NEAR(DP1::a31 + DP1::a32, DP1::c3, 1e-15);
  EXPECT_NEAR(DP1::a41 + DP1::a42 + DP1::a43, DP1::c4, 1e-15);
  EXPECT_NEAR(DP1::a51 + DP1::a52 + DP1::a53 + DP1::a54, DP1::c5, 1e-14);
  EXPECT_NEAR(DP1::a61 + DP1::a62 + DP1::a63 + DP1::a64 + DP1::a65, 1.0, 1e-14);
  EXPECT_NEAR(DP1::e1 + DP1::e3 + DP1::e4 + DP1::e5 + DP1::e6 + DP1::e7, 0.0, 1e-16);
}

// y' = -y: the local error of one fifth-order step is O(h^6), so halving h divides it by about 64.
TEST(DormandPrince45, LocalErrorIsSixthOrder) {
  DP1 dp(1e3, {1.0});  // a loose tolerance: every trial step is accepted
  auto f = [](const DP1::State& y) { return DP1::State{-y[0]}; };
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const double h = 0.2 / (1 << k);
    DP1::State y{1.0};
    auto s = dp.step(f, y, h);
    ASSERT_EQ(s.status, DP1::Status::Accepted);
    EXPECT_EQ(s.taken, h);
    err[k] = std::abs(y[0] - std::exp(-h));
  }
  EXPECT_GT(err[0] / err[1], 50);
  EXPECT_LT(err[0] / err[1], 80);
}

// The adaptive loop on closed forms: exponential decay and the harmonic oscillator over a period.
TEST(DormandPrince45, AdaptiveStepsMeetTheToleranceOnClosedForms) {
  {
    DP1 dp(1e-10, {1e-3});
    DP1::State y{1.0};
    double t = 0, h = 0.1;
    auto f = [](const DP1::State& x) { return DP1::State{-x[0]}; };
    while (t < 1 - 1e-15) {
      auto s = dp.step(f, y, std::min(h, 1 - t));
      ASSERT_EQ(s.status, DP1::Status::Accepted);
      t += s.taken;
      h = s.next;
    }
    EXPECT_NEAR(y[0], std::exp(-1.0), 1e-9);
  }
  {
    DP2 dp(1e-10, {1e-3, 1e-3});
    DP2::State y{1.0, 0.0};  // x'' = -x from x = 1 at rest: x = cos t
    double t = 0, h = 0.5;
    int steps = 0;
    auto f = [](const DP2::State& x) { return DP2::State{x[1], -x[0]}; };
    while (t < 2 * M_PI - 1e-15) {
      auto s = dp.step(f, y, std::min(h, 2 * M_PI - t));
      ASSERT_EQ(s.status, DP2::Status::Accepted);
      t += s.taken;
      h = s.next;
      ++steps;
    }
    EXPECT_NEAR(y[0], 1.0, 1e-8);
    EXPECT_NEAR(y[1], 0.0, 1e-8);
    EXPECT_GT(steps, 10);  // it did adapt (a single 2 pi step cannot meet 1e-10)
  }
}

TEST(DormandPrince45, RejectedStepsShrinkAndFailuresAreReported) {
  DP1 dp(1e-12, {1.0});
  auto f = [](const DP1::State& y) { return DP1::State{-50 * y[0]}; };
  DP1::State y{1.0};
  auto s = dp.step(f, y, 1.0);  // far too large for the tolerance: shrunk until accepted
  ASSERT_EQ(s.status, DP1::Status::Accepted);
  EXPECT_LT(s.taken, 0.05);
  EXPECT_NEAR(y[0], std::exp(-50 * s.taken), 1e-11);
  DP1::State z{1.0};
  auto nan = [](const DP1::State&) { return DP1::State{std::numeric_limits<double>::quiet_NaN()}; };
  EXPECT_EQ(dp.step(nan, z, 0.1).status, DP1::Status::NonFinite);
  EXPECT_EQ(z[0], 1.0);  // unchanged
}

// A cubic is reproduced exactly by the cubic Hermite interpolant: f = 1 + t - t^3 sampled at 0 and
// 1 (f' = 1 - 3 t^2) has its maximum at t = 1/sqrt(3), f = 1 + 2/(3 sqrt(3)), found exactly.
TEST(Peaks, RefinedMaximumIsExactForACubicAndCloseForASine) {
  std::vector<double> T = {0, 1}, V = {1, 1}, D = {1, -2};
  auto [tp, vp] = refinedMaximum(T, V, D, -1);
  EXPECT_NEAR(tp, 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(vp, 1 + 2 / (3 * std::sqrt(3.0)), 1e-12);
  // not across a kink inside the step: the largest sample stays
  auto [tk, vk] = refinedMaximum(T, V, D, 0.2);
  EXPECT_EQ(tk, 0.0);
  EXPECT_EQ(vk, 1.0);
  // sin t sampled 0.6 apart around pi/2: the cubic Hermite interpolant's error bound is
  // h^4 max|f| / 384 = 0.6^4 / 384 = 3.4e-4
  std::vector<double> T2 = {1.2, 1.8}, V2 = {std::sin(1.2), std::sin(1.8)}, D2 = {std::cos(1.2), std::cos(1.8)};
  auto [ts, vs] = refinedMaximum(T2, V2, D2, -1);
  EXPECT_NEAR(ts, M_PI / 2, 2e-3);
  EXPECT_NEAR(vs, 1.0, 3.4e-4);
}

TEST(Peaks, TimeAboveALevelByLinearInterpolation) {
  EXPECT_DOUBLE_EQ(timeAbove(1, 3, 2, 0.1), 0.05);    // crosses halfway
  EXPECT_DOUBLE_EQ(timeAbove(3, 1, 2.5, 0.2), 0.05);  // falling: a quarter of the step
  EXPECT_EQ(timeAbove(3, 4, 2, 0.1), 0.1);
  EXPECT_EQ(timeAbove(0, 1, 2, 0.1), 0.0);
}

// Ogata sec. 5-3: overshoot e^{-pi zeta / sqrt(1 - zeta^2)} at t_p = pi / w_d; 1 - e^{-1} reached at
// the crossing; the three damping cases join continuously at zeta = 1.
TEST(SecondOrder, StepResponseMatchesItsClosedFormFeatures) {
  const double w = 3.0, z = 0.7, wd = w * std::sqrt(1 - z * z);
  EXPECT_NEAR(secondOrderStep(w, z, M_PI / wd) - 1, std::exp(-M_PI * z / std::sqrt(1 - z * z)), 1e-12);
  const double lvl = 1 - std::exp(-1.0), tc = secondOrderCrossing(w, z, lvl);
  EXPECT_NEAR(secondOrderStep(w, z, tc), lvl, 1e-12);
  EXPECT_GT(tc, 0);
  EXPECT_LT(tc, M_PI / wd);
  for (double t : {0.1, 0.5, 2.0}) {
    EXPECT_NEAR(secondOrderStep(w, 1 - 1e-7, t), secondOrderStep(w, 1, t), 1e-6);
    EXPECT_NEAR(secondOrderStep(w, 1 + 1e-7, t), secondOrderStep(w, 1, t), 1e-6);
    EXPECT_NEAR(secondOrderOffsetDecay(w, 1.3, t), 1 - secondOrderStep(w, 1.3, t), 1e-12);
  }
  EXPECT_EQ(secondOrderCrossing(w, z, 2.0), -1);  // never reaches twice the step
}
