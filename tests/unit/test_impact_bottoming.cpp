// impact: a cover that bottoms out (issue 17 part 3). Past the cover's usable compression t_c the
// person meets the link's hard core through their own tissue: F = law(delta, delta') + k_b (delta - delta_b).
// Checked against the piecewise-linear oscillator's energy balance on both integrator paths, and
// against today's law (no kink reachable) below the bottoming speed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {

const std::string kSrc = HSTOOL_SOURCE_DIR;

// seed000-link3-hybrid with the arm held (rigid: nothing yields, mu = the person's 50 kg; the
// reduced path applies) and an undamped cover of the given thickness.
Scenario heldArm(double v, double thickness, const std::string& integrator) {
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json",
                           {{"impact.strategy", "rigid"}, {"impact.integrator", integrator}, {"impact.human.speed", std::to_string(v)}});
  sc.blocks["impact"]["cover"] = {{"thickness", thickness}, {"stiffness", 800.0}, {"damping", 0.0}};
  return sc;
}

ImpactResult run(const Scenario& sc) { return analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)); }

// Hand derivation (energy balance across the kink): a mass mu at speed v against a spring k up to
// x = x_b, then k + k_b. All the kinetic energy is stored at the largest compression x_m:
//   1/2 mu v^2 = 1/2 k x_m^2 + 1/2 k_b (x_m - x_b)^2   (x_m > x_b),
// a quadratic in x_m; the largest force is F_m = k x_m + k_b (x_m - x_b) (no damping: the force is
// largest where the compression is).
void piecewisePeak(double mu, double v, double k, double kb, double xb, double& xm, double& Fm) {
  const double E = 0.5 * mu * v * v;
  xm = std::sqrt(2 * E / k);
  if (xm > xb) {
    const double a = 0.5 * (k + kb), b = -kb * xb, c = 0.5 * kb * xb * xb - E;
    xm = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
  }
  Fm = k * xm + (xm > xb ? kb * (xm - xb) : 0.0);
}

}  // namespace

TEST(ImpactBottoming, UndampedPiecewiseOscillatorMatchesTheEnergyBalanceOnBothIntegrators) {
  // 50 kg at 0.5 and 1 m/s into an 800 N/m, 0.06 m cover on the held arm: the soft spring alone
  // would need 0.125 / 0.25 m; the cover bottoms out at 0.06 m and the default hard body (150 N/mm,
  // the largest K of ISO/TS 15066 Table A.2) or a given 25 N/mm takes the rest.
  for (double v : {0.5, 1.0})
    for (double kb : {150000.0, 25000.0})
      for (const char* integ : {"auto", "simbody"}) {
        Scenario sc = heldArm(v, 0.06, integ);
        if (kb != 150000.0) sc.blocks["impact"]["bottom_stiffness"] = kb;
        const ImpactResult r = run(sc);
        double xm, Fm;
        piecewisePeak(50, v, 800, kb, 0.06, xm, Fm);
        SCOPED_TRACE(std::string(integ) + " v " + std::to_string(v) + " kb " + std::to_string(kb));
        EXPECT_EQ(r.integrator.find("reduced") != std::string::npos, std::string(integ) == "auto");
        EXPECT_NEAR(r.peak_force_N, Fm, 1e-3 * Fm);
        EXPECT_NEAR(r.max_compression_m, xm, 1e-3 * xm);
        EXPECT_TRUE(r.bottomed_out);
        EXPECT_DOUBLE_EQ(r.bottoming_compression_m, 0.06);
        EXPECT_DOUBLE_EQ(r.bottom_stiffness_N_per_m, kb);
        // impulse: the person is sent back at v (no damping): 2 mu v. The impulse is the trapezoid
        // sum over the samples (1/20 of the soft period apart at most, adaptive), which on the short
        // hard hump comes out 0.1-0.3 % low: held to 0.5 %.
        EXPECT_NEAR(r.impulse_Ns, 2 * 50 * v, 5e-3 * 2 * 50 * v);
        EXPECT_EQ(r.pass, false);  // the force, not the flag: Fm > 50 N
        bool warned_default = false;
        for (const auto& w : r.warnings) warned_default = warned_default || w.find("hard default") != std::string::npos;
        EXPECT_EQ(warned_default, kb == 150000.0);
      }
}

TEST(ImpactBottoming, ABodyRegionInSeriesBottomsOutWhereTheCoverItselfIsFull) {
  // Chest (ISO/TS 15066 Table A.2: K = 25 N/mm) in series with the 800 N/m cover: k_s = 1/(1/800 +
  // 1/25000); the cover's own compression k_s delta / k_c reaches t_c = 0.06 m at delta_b = t_c k_c / k_s
  // (the same F_b = k_c t_c as speed-limit's); past it k_s + K. Hand derivation as above with x_b = delta_b.
  for (const char* integ : {"auto", "simbody"}) {
    Scenario sc = heldArm(1.0, 0.06, integ);
    sc.blocks["impact"]["human"] = {{"mass", 50.0}, {"speed", 1.0}, {"region", "chest"}};
    sc.blocks["impact"]["force_limit"] = "seed000-pain";
    const ImpactResult r = run(sc);
    const double ks = 1.0 / (1.0 / 800 + 1.0 / 25000), db = 0.06 * 800 / ks;
    double xm, Fm;
    piecewisePeak(50, 1.0, ks, 25000, db, xm, Fm);
    SCOPED_TRACE(integ);
    EXPECT_NEAR(r.bottoming_compression_m, db, 1e-12);
    EXPECT_NEAR(r.peak_force_N, Fm, 1e-3 * Fm);
    EXPECT_TRUE(r.bottomed_out);
    EXPECT_NE(r.bottom_stiffness_source.find("chest"), std::string::npos);
  }
}

TEST(ImpactBottoming, BelowTheBottomingSpeedTheResultIsTodays) {
  // No compression reaches t_c: the kink is never met, and the run must be the one of the law without
  // it. Today's law is that of a cover too thick to bottom out (the law does not depend on the
  // thickness; the contact geometry subtracts it): same samples, same peak to 1e-9.
  // The seed-000 scenario (damped 800 N/m, 100 N s/m cover), hybrid and rigid, both integrators.
  for (const char* strategy : {"hybrid", "instant", "rigid"})
    for (const char* integ : {"auto", "simbody"})
      for (double v : {0.2, 0.3}) {
        Scenario a = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json",
                                {{"impact.strategy", strategy}, {"impact.integrator", integ}, {"impact.human.speed", std::to_string(v)}});
        Scenario b = a;
        b.blocks["impact"]["cover"] = {{"thickness", 10.0}};
        const ImpactResult ra = run(a), rb = run(b);
        SCOPED_TRACE(std::string(strategy) + " " + integ + " v " + std::to_string(v));
        EXPECT_FALSE(ra.bottomed_out);
        EXPECT_LT(ra.max_compression_m, 0.06);
        EXPECT_NEAR(ra.peak_force_N, rb.peak_force_N, 1e-9 * rb.peak_force_N);
        EXPECT_NEAR(ra.max_compression_m, rb.max_compression_m, 1e-9 * rb.max_compression_m);
        EXPECT_NEAR(ra.impulse_Ns, rb.impulse_Ns, 1e-9 * rb.impulse_Ns);
        EXPECT_EQ(ra.series.t.size(), rb.series.t.size());
      }
  // and the seed-000 closed form of the 0.045 s release (docs/validation.md): 62.057 N at 0.5 m/s
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", {});
  EXPECT_NEAR(run(sc).peak_force_N, 62.057, 1e-3 * 62.057);
}

TEST(ImpactBottoming, BadBottomingKeysAreInputErrorsWithPaths) {
  auto fails = [](const Json& patch, const std::string& pointer) {
    Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", {});
    for (auto it = patch.begin(); it != patch.end(); ++it) sc.blocks["impact"][it.key()] = it.value();
    try {
      parseImpactOptions(sc);
      ADD_FAILURE() << "no error for " << patch.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(pointer), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("seed000-link3-hybrid.json"), std::string::npos) << e.what();
    }
  };
  fails({{"bottom_stiffness", 0.0}}, "/impact/bottom_stiffness");
  fails({{"bottom_stiffness", -5.0}}, "/impact/bottom_stiffness");
  fails({{"cover", {{"thickness", 0.06}, {"stiffness", 800}, {"usable_compression", 0.0}}}}, "/impact/cover/usable_compression");
  fails({{"cover", {{"thickness", 0.06}, {"stiffness", 800}, {"usable_compression", 0.07}}}}, "/impact/cover/usable_compression");
  fails({{"cover", {{"thickness", 0.06}, {"stiffness", -800}}}}, "/impact/cover/stiffness");
}

TEST(ImpactBottoming, AUsableCompressionBelowTheThicknessMovesTheKink) {
  // t_c = 0.04 m of a 0.06 m cover: the same energy balance with x_b = 0.04 m
  Scenario sc = heldArm(0.5, 0.06, "auto");
  sc.blocks["impact"]["cover"]["usable_compression"] = 0.04;
  const ImpactResult r = run(sc);
  double xm, Fm;
  piecewisePeak(50, 0.5, 800, 150000, 0.04, xm, Fm);
  EXPECT_NEAR(r.peak_force_N, Fm, 1e-3 * Fm);
  EXPECT_DOUBLE_EQ(r.bottoming_compression_m, 0.04);
}

TEST(ImpactBottoming, BothIntegratorsAgreeOnAReleasedLinkThatBottomsOut) {
  // 2 m/s, instant release at 0.5 m on seed 000's link 3: the 0.06 m cover bottoms out (83.7 mm) and the
  // person meets the hard default; the 2-DOF reduced path and Simbody are the same model written twice.
  double peak[2], comp[2];
  int i = 0;
  for (const char* integ : {"reduced", "simbody"}) {
    Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json",
                             {{"impact.strategy", "instant"}, {"impact.integrator", integ}, {"impact.human.speed", "2"}});
    const ImpactResult r = run(sc);
    EXPECT_TRUE(r.bottomed_out);
    peak[i] = r.peak_force_N;
    comp[i++] = r.max_compression_m;
  }
  EXPECT_NEAR(peak[0], peak[1], 1e-4 * peak[1]);
  EXPECT_NEAR(comp[0], comp[1], 1e-5 * comp[1]);
}
