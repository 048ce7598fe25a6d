// The closed-form linear spring-damper and the piecewise Kelvin-Voigt contact (issue 22, analytic
// segments) against closed forms and against DormandPrince45 at tight tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "hstool/analyses/impact.hpp"
#include "hstool/model/config.hpp"
#include "hstool/numerics/dopri45.hpp"
#include "hstool/numerics/linear_segment.hpp"

using namespace hstool;
using St = LinearOscillator::State;

namespace {

/// What a contact's summary needs: the largest force and when, the largest compression, the duration.
struct Summary {
  double peak_N = 0, t_peak = 0, max_x = 0, t_max_x = 0, duration = 0;
};

/// The contact from touch (delta = 0, delta' = v) to the end of contact, piece by piece.
Summary closedForm(const KelvinVoigtContact& law, double v) {
  Summary s;
  St y{0, v};
  double t = 0;
  s.peak_N = law.c * v;  // the force jumps to c v at touch
  for (int n = 0; n < 10; ++n) {
    const ContactPiece p = nextContactPiece(law, t, y, 100.0);
    auto cand = [&](double tc) {
      if (tc < 0) return;
      const St yc = p.at(tc);
      const double F = pieceForce(law, p, yc);
      if (F > s.peak_N) s.peak_N = F, s.t_peak = tc;
      if (yc.x > s.max_x) s.max_x = yc.x, s.t_max_x = tc;
    };
    cand(p.t_force_max);
    cand(p.t_compression_max);
    cand(p.t1);
    y = p.at(p.t1);
    t = p.t1;
    if (p.ends != ContactPiece::Ends::Kink) break;
  }
  s.duration = t;
  return s;
}

/// The same contact on DormandPrince45 (rtol 1e-13): events (the kink, dF/dt = 0, delta' = 0, F = 0)
/// located by bisection on the length of a step taken from the last accepted state, the kink a step
/// boundary where the law switches side.
Summary integrated(const KelvinVoigtContact& law, double v) {
  using DP = DormandPrince45<2>;
  const double xs = v * std::sqrt(law.m / law.k);
  const DP dp(1e-13, DP::State{xs, v}), fixed(1e300, DP::State{1, 1});
  bool hard = false;
  auto F = [&](const DP::State& y) { return law.k * y[0] + law.c * y[1] + (hard ? law.kb * (y[0] - law.db) : 0.0); };
  auto f = [&](const DP::State& y) { return DP::State{y[1], -F(y) / law.m}; };
  auto dF = [&](const DP::State& y) { return (law.k + (hard ? law.kb : 0.0)) * y[1] + law.c * f(y)[1]; };
  auto kink = [&](const DP::State& y) { return hard ? y[0] - law.db : law.db - y[0]; };
  auto locate = [&](const DP::State& y0, double H, auto g, DP::State& ye) {  // g > 0 at y0, <= 0 after H
    double lo = 0, hi = H;
    for (int i = 0; i < 200 && hi - lo > 1e-16 * H; ++i) {
      const double mid = 0.5 * (lo + hi);
      DP::State ym = y0;
      fixed.step(f, ym, mid);
      (g(ym) > 0 ? lo : hi) = mid;
    }
    ye = y0;
    fixed.step(f, ye, hi);
    return hi;
  };
  Summary s;
  s.peak_N = law.c * v;
  DP::State y{0, v};
  double t = 0, h = 1e-4 * xs / v;
  for (int it = 0; it < 10000000; ++it) {
    DP::State yn = y;
    const DP::Step st = dp.step(f, yn, h);
    EXPECT_EQ(st.status, DP::Status::Accepted);
    DP::State ye;
    if (law.hasKink() && kink(y) > 0 && kink(yn) <= 0) {  // retake the step to end on the kink
      const double H = locate(y, st.taken, kink, ye);
      ye[0] = law.db;
      yn = ye;
      h = st.next;
      y = yn;
      t += H;
      hard = !hard;
      continue;
    }
    if (dF(y) > 0 && dF(yn) <= 0) {
      const double H = locate(y, st.taken, dF, ye);
      if (F(ye) > s.peak_N) s.peak_N = F(ye), s.t_peak = t + H;
    }
    if (y[1] > 0 && yn[1] <= 0) {
      const double H = locate(
          y, st.taken, [](const DP::State& z) { return z[1]; }, ye);
      if (ye[0] > s.max_x) s.max_x = ye[0], s.t_max_x = t + H;
    }
    if (F(yn) <= 0) {
      s.duration = t + locate(y, st.taken, F, ye);
      return s;
    }
    y = yn;
    t += st.taken;
    h = st.next;
  }
  ADD_FAILURE() << "no end of contact";
  return s;
}

double rel(double a, double b) { return b == 0 ? std::abs(a) : std::abs(a - b) / std::abs(b); }

}  // namespace

// Undamped (c = 0): delta = (v / w) sin(w t), w = sqrt(k / m): the half-sine peak F_max = v sqrt(k m)
// at t = pi / (2 w), compression v / w, contact pi / w (hand calculation); and the ISO/TS 15066 Annex A
// energy relation E = F_max^2 / (2 k) = m v^2 / 2 (eq. A.4 with the reduced mass mu = m).
TEST(LinearSegment, UndampedHalfSine) {
  const double m = 50, k = 800, v = 0.5, w = std::sqrt(k / m);
  const Summary s = closedForm({m, k, 0}, v);
  EXPECT_NEAR(s.peak_N, v * std::sqrt(k * m), 1e-12 * v * std::sqrt(k * m));
  EXPECT_NEAR(s.t_peak, M_PI / (2 * w), 1e-15);
  EXPECT_NEAR(s.max_x, v / w, 1e-16);
  EXPECT_NEAR(s.duration, M_PI / w, 1e-15);
  EXPECT_NEAR(s.peak_N * s.peak_N / (2 * k), 0.5 * m * v * v, 1e-12);
  const LinearOscillator o(m, 0, k);
  const St y = o.at({0, v}, 0.3);
  EXPECT_NEAR(y.x, v / w * std::sin(w * 0.3), 1e-16);
  EXPECT_NEAR(y.v, v * std::cos(w * 0.3), 1e-15);
}

// Critical damping c = 2 sqrt(k m): delta = v t e^{-w t} (hand calculation), largest at t = 1 / w,
// v / (w e); nearly critical damping (c (1 +- 1e-12), both sides) agrees with it to 1e-10: the basis
// sin(wd t) / wd, sinh(b t) / b has no cancellation.
TEST(LinearSegment, CriticalAndNearlyCriticalDamping) {
  const double m = 2, k = 200, v = 1, w = std::sqrt(k / m), cc = 2 * std::sqrt(k * m);
  const LinearOscillator crit(m, cc, k);
  EXPECT_EQ(crit.regime(), 0);
  for (double t : {0.001, 0.05, 0.1, 0.4}) {
    EXPECT_NEAR(crit.at({0, v}, t).x, v * t * std::exp(-w * t), 1e-17);
    EXPECT_NEAR(crit.at({0, v}, t).v, v * (1 - w * t) * std::exp(-w * t), 1e-15);
  }
  const double tx = crit.firstDownCrossing({0, v}, 0, 1, 0, 0, 10);
  EXPECT_NEAR(tx, 1 / w, 1e-16);
  for (double e : {1e-12, -1e-12, 1e-8, -1e-8}) {
    const LinearOscillator near(m, cc * (1 + e), k);
    EXPECT_EQ(near.regime(), e > 0 ? 1 : -1);
    for (double t : {0.001, 0.05, 0.1, 0.4}) EXPECT_NEAR(near.at({0, v}, t).x, crit.at({0, v}, t).x, 2 * std::abs(e) * 0.1 + 1e-17);
    EXPECT_NEAR(near.firstDownCrossing({0, v}, 0, 1, 0, 0, 10), tx, 2 * std::abs(e) / w + 1e-16);
  }
}

// Over-damped: the modal form delta = v (e^{l1 t} - e^{l2 t}) / (l1 - l2) (well-separated modes here,
// hand calculation), also far out (b t >> 1, where cosh and sinh alone would overflow).
TEST(LinearSegment, OverdampedModalForm) {
  const double m = 1, k = 100, c = 100, v = 0.3;
  // l1 = -a + b as -w0^2 / (a + b): the difference loses two digits here
  const double a = c / (2 * m), b = std::sqrt(a * a - k / m), l1 = -(k / m) / (a + b), l2 = -a - b;
  const LinearOscillator o(m, c, k);
  EXPECT_EQ(o.regime(), 1);
  for (double t : {1e-4, 0.01, 0.2, 3.0, 50.0}) {
    const double x = v * (std::exp(l1 * t) - std::exp(l2 * t)) / (l1 - l2);
    EXPECT_NEAR(o.at({0, v}, t).x, x, 1e-13 * std::abs(x) + 1e-300);
  }
  // its force k x + c v falls from c v at touch: dF/dt(0) = v (k - c^2 / m) < 0, and reaches zero
  // where (k + c l1) e^{l1 t} = (k + c l2) e^{l2 t} (hand calculation)
  const double tz = std::log((k + c * l2) / (k + c * l1)) / (l1 - l2);
  const Summary s = closedForm({m, k, c}, v);
  EXPECT_EQ(s.t_peak, 0);
  EXPECT_NEAR(s.peak_N, c * v, 1e-13);
  EXPECT_NEAR(s.duration, tz, 1e-13 * tz);
}

// The acceptance line of issue 22: 100 random Kelvin-Voigt contacts (mass, stiffness, damping from
// none through critical to over-damped, speed; a hard core on in half of them, past a compression
// the soft contact reaches) on the closed form against DormandPrince45 at rtol 1e-13: peak force,
// its time, the largest compression and the contact duration within 1e-9 relative.
TEST(LinearSegment, HundredRandomCasesAgainstDormandPrince) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> U(0, 1);
  double worst[4] = {0, 0, 0, 0};
  int kinked = 0;
  for (int n = 0; n < 100; ++n) {
    KelvinVoigtContact law;
    law.m = std::pow(10, U(rng) * 2);      // 1 .. 100 kg
    law.k = std::pow(10, 2 + U(rng) * 3);  // 1e2 .. 1e5 N/m
    const double zeta = n % 10 == 0 ? 0.0 : (n % 10 == 1 ? 1.0 : 2 * U(rng));
    law.c = zeta * 2 * std::sqrt(law.k * law.m);
    const double v = 0.1 + 1.9 * U(rng);
    if (n % 2 == 1) {  // a core past 20-80 % of what the contact would reach without it
      const double x_soft = closedForm(law, v).max_x;
      law.db = (0.2 + 0.6 * U(rng)) * x_soft;
      law.kb = law.k * std::pow(10, U(rng) * 2);
    }
    const Summary a = closedForm(law, v), b = integrated(law, v);
    if (law.hasKink() && a.max_x > law.db) ++kinked;
    const double d[4] = {rel(a.peak_N, b.peak_N), std::abs(a.t_peak - b.t_peak) / std::max(b.t_peak, 1e-300), rel(a.max_x, b.max_x),
                         rel(a.duration, b.duration)};
    for (int i = 0; i < 4; ++i) {
      if (i == 1 && b.t_peak == 0) {
        EXPECT_EQ(a.t_peak, 0) << "case " << n;  // the peak at touch (c^2 > k m)
        continue;
      }
      worst[i] = std::max(worst[i], d[i]);
      EXPECT_LT(d[i], 1e-9) << "case " << n << " quantity " << i << " m " << law.m << " k " << law.k << " c " << law.c << " v " << v;
    }
  }
  EXPECT_GE(kinked, 45);
  std::printf("max relative differences: peak force %.2e, time of peak %.2e, max compression %.2e, duration %.2e\n", worst[0], worst[1],
              worst[2], worst[3]);
}

// The reduced path uses the closed form while the robot is held (seed 000 link 3, 50 kg at 0.5 m/s on
// k = 800, c = 100, the 0.06 m cover bottoming onto k_b = 150000 N/m): rigid against SciPy's DOP853
// at rtol 1e-13 with the kink and the end of contact as events (tests/cli/expected/
// scipy_seed000_rigid_events.py): 814.7710598 N, contact 0.2764664152 s; at 0.2 m/s
// (no bottoming) 32.42814993 N, 0.6806722125 s. Hybrid: the peak at the release t_r = 0.045 s is the
// held m = 50 kg oscillator's force there, 62.0565993936 N (hand calculation, as
// bench/scipy_impact_careful.py).
TEST(LinearSegment, ReducedPathUsesTheClosedFormWhileTheRobotIsHeld) {
  const std::string cfg = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-link3-hybrid.json";
  auto run = [&](const std::vector<Override>& ov) {
    Scenario sc = loadConfig(cfg, ov);
    return analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  };
  const ImpactResult r5 = run({{"impact.strategy", "rigid"}});
  EXPECT_EQ(r5.integrator.rfind("closed form", 0), 0u) << r5.integrator;
  EXPECT_NEAR(r5.peak_force_N, 814.7710598, 1e-9 * 814.77);
  EXPECT_NEAR(r5.contact_duration_s, 0.2764664152, 1e-9);
  const ImpactResult r2 = run({{"impact.strategy", "rigid"}, {"impact.human.speed", "0.2"}});
  EXPECT_NEAR(r2.peak_force_N, 32.42814993, 1e-9 * 32.43);
  EXPECT_NEAR(r2.contact_duration_s, 0.6806722125, 1e-9);
  const ImpactResult rh = run({});
  EXPECT_EQ(rh.integrator.rfind("closed form to the release", 0), 0u) << rh.integrator;
  EXPECT_NEAR(rh.peak_force_N, 62.0565993936, 1e-9);
  EXPECT_EQ(rh.time_of_peak_s, 0.045);
}

// Review of issue 22 (analytic segments, finding 8): c = 0 (the force starts at zero at touch) and a
// run cut by `duration` mid-contact, on the reduced path's closed form. Hand calculation for the
// person (m = 50 kg, v = 0.2 m/s) on the undamped k = 800 N/m cover against the held link (rigid):
// w = sqrt(k/m) = 4 rad/s, F = v sqrt(k m) sin(w t): peak 40 N at pi/8 s, delta_max = v/w = 0.05 m
// (below the 0.06 m bottoming), contact pi/4 s, impulse 2 m v = 20 N s; cut at 0.3 s the force still
// rises: the window's peak is F(0.3) = 40 sin(1.2), delta = 0.05 sin(1.2), impulse m v (1 - cos 1.2).
TEST(LinearSegment, UndampedCoverAndARunCutMidContact) {
  const std::string cfg = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-link3-hybrid.json";
  auto run = [&](const char* duration) {
    Scenario sc = loadConfig(
        cfg, {{"impact.strategy", "rigid"}, {"impact.cover.damping", "0"}, {"impact.human.speed", "0.2"}, {"impact.duration", duration}});
    return analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  };
  const ImpactResult full = run("1");
  EXPECT_EQ(full.ended_by, "separation");
  EXPECT_NEAR(full.peak_force_N, 40.0, 1e-9 * 40);
  EXPECT_NEAR(full.time_of_peak_s, M_PI / 8, 1e-9);
  EXPECT_NEAR(full.max_compression_m, 0.05, 1e-9 * 0.05);
  EXPECT_NEAR(full.contact_duration_s, M_PI / 4, 1e-9);
  EXPECT_NEAR(full.impulse_Ns, 20.0, 1e-9 * 20);
  EXPECT_FALSE(full.in_contact_at_end);
  const ImpactResult cut = run("0.3");
  EXPECT_EQ(cut.ended_by, "duration");
  EXPECT_TRUE(cut.in_contact_at_end);
  EXPECT_TRUE(cut.force_rising_at_end);
  EXPECT_TRUE(cut.peak_at_end_of_window);
  EXPECT_NEAR(cut.peak_force_N, 40 * std::sin(1.2), 1e-9 * 40);
  EXPECT_NEAR(cut.max_compression_m, 0.05 * std::sin(1.2), 1e-9 * 0.05);
  EXPECT_NEAR(cut.impulse_Ns, 50 * 0.2 * (1 - std::cos(1.2)), 1e-9 * 10);
}
