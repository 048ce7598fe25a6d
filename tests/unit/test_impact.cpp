// impact: the Simbody simulation against closed forms (reduced-mass oscillator, Hertz) and seed 000.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/sweep.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {

// One uniform rod of mass M, length L, pinned at its end (joint j1 about z), covered (k, c).
Scenario singleLink(double M, double L, double k, double c, const std::string& mode, const Json& impact) {
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "one-link",
    "links": [{"name": "link", "mass": 1, "shape": {"type": "rod", "length": 1},
               "cover": {"thickness": 0.5, "stiffness": 1, "damping": 0}}],
    "joints": [{"name": "j1", "parent": "base", "child": "link", "axis": [0, 0, 1]}]})");
  robot["links"][0]["mass"] = M;
  robot["links"][0]["shape"]["length"] = L;
  robot["links"][0]["cover"]["stiffness"] = k;
  robot["links"][0]["cover"]["damping"] = c;
  robot["joints"][0]["mode"] = mode;
  if (mode == "hybrid") robot["joints"][0]["clutch"] = {{"release_time", 0.045}};
  Scenario sc;
  sc.file = "test.json";
  sc.robot = parseRobot(robot, "robot.json");
  sc.state.q = Eigen::VectorXd::Zero(1);
  sc.state.qdot = Eigen::VectorXd::Zero(1);
  sc.blocks["impact"] = impact;
  return sc;
}

Json impactBlock(double l, double m, double v, const std::string& strategy) {
  return Json{{"contact", {{"link", "link"}, {"distance", l}}}, {"human", {{"mass", m}, {"speed", v}}}, {"strategy", strategy}};
}

// closed form: mu s'' + c s' + k s = 0, s(0) = 0, s'(0) = v (seed 000 eq. 4-5 in the relative
// coordinate s = x - l*delta, with mu = m*me/(m+me), me = J/l^2). Returns s, s'.
void oscillator(double mu, double k, double c, double v, double t, double& s, double& sd) {
  double wn = std::sqrt(k / mu), z = c / (2 * std::sqrt(k * mu));
  if (z < 1 - 1e-9) {
    double wd = wn * std::sqrt(1 - z * z), a = z * wn;
    s = v / wd * std::exp(-a * t) * std::sin(wd * t);
    sd = v * std::exp(-a * t) * (std::cos(wd * t) - a / wd * std::sin(wd * t));
  } else if (z > 1 + 1e-9) {
    double r1 = -z * wn + wn * std::sqrt(z * z - 1), r2 = -z * wn - wn * std::sqrt(z * z - 1);
    s = v / (r1 - r2) * (std::exp(r1 * t) - std::exp(r2 * t));
    sd = v / (r1 - r2) * (r1 * std::exp(r1 * t) - r2 * std::exp(r2 * t));
  } else {
    s = v * t * std::exp(-wn * t);
    sd = v * std::exp(-wn * t) * (1 - wn * t);
  }
}

// Peak of F = k s + c s' and of s over the loaded phase, by dense sampling + golden refinement
// of the closed-form solution (independent of the simulation).
void closedFormPeaks(double mu, double k, double c, double v, double& Fmax, double& smax) {
  auto F = [&](double t) {
    double s, sd;
    oscillator(mu, k, c, v, t, s, sd);
    return k * s + c * sd;
  };
  auto S = [&](double t) {
    double s, sd;
    oscillator(mu, k, c, v, t, s, sd);
    return s;
  };
  double T = 2 * M_PI * std::sqrt(mu / k) + 10 * mu / std::max(c, 1e-9);
  auto maximize = [&](auto f) {
    const int N = 200000;
    double best = -1e300, tb = 0;
    for (int i = 0; i <= N; ++i) {
      double t = T * i / N, y = f(t);
      if (y > best) {
        best = y;
        tb = t;
      }
      if (y < 0 && t > 0) break;  // force has reached zero: the loaded phase is over
    }
    double a = std::max(0.0, tb - T / N), b = tb + T / N;
    for (int it = 0; it < 100; ++it) {
      double m1 = b - (b - a) / 1.618034, m2 = a + (b - a) / 1.618034;
      if (f(m1) < f(m2))
        a = m1;
      else
        b = m2;
    }
    return std::max(best, f(0.5 * (a + b)));
  };
  Fmax = maximize(F);
  smax = maximize(S);
}

}  // namespace

struct OscCase {
  double M, L, l, m, v, k, c;
};

class ReducedMassOscillator : public ::testing::TestWithParam<OscCase> {};

TEST_P(ReducedMassOscillator, PeakForceAndCompressionMatchClosedForm) {
  // A single free link (instant release) is a reduced-mass oscillator in the relative coordinate:
  // mu = m*me/(m+me), me = I_joint / l^2, I_joint = M L^2 / 3 (uniform rod about its end).
  const OscCase p = GetParam();
  Scenario sc = singleLink(p.M, p.L, p.k, p.c, "hybrid", impactBlock(p.l, p.m, p.v, "instant"));
  ImpactOptions o = parseImpactOptions(sc);
  ImpactResult r = analyseImpact(sc.robot, sc.state, o);
  double me = p.M * p.L * p.L / 3 / (p.l * p.l);
  double mu = p.m * me / (p.m + me);
  ASSERT_TRUE(r.effective_mass_after_release_kg.has_value());
  EXPECT_NEAR(*r.effective_mass_after_release_kg, me, 1e-9 * me);
  EXPECT_NEAR(*r.reduced_mass_after_release_kg, mu, 1e-9 * mu);
  double Fmax, smax;
  closedFormPeaks(mu, p.k, p.c, p.v, Fmax, smax);
  EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax) << "zeta = " << p.c / (2 * std::sqrt(p.k * mu));
  EXPECT_NEAR(r.max_compression_m, smax, 1e-3 * smax);
}

INSTANTIATE_TEST_SUITE_P(SeveralCases, ReducedMassOscillator,
                         ::testing::Values(OscCase{5, 1, 0.5, 50, 0.5, 800,
                                                   100},  // seed 000 sec. 4.2 link 3 at 0.5 m (underdamped, peak c*v at touch)
                                           OscCase{5, 1, 0.7, 50, 0.5, 800, 100},      // seed 000, 0.7 m
                                           OscCase{20, 1.2, 0.6, 10, 0.3, 5000, 20},   // lightly damped: peak inside the contact
                                           OscCase{20, 1.0, 0.8, 30, 0.2, 2000, 600},  // overdamped
                                           OscCase{40, 1.0, 0.9, 5, 0.4, 3000, 0}      // undamped
                                           ));

TEST(Impact, Seed000Link3AtHalfMetreInstantRelease) {
  // seed 000 sec. 4.2 parameters on the shipped robot; closed form: mu = 5.882 kg, peak = c*v = 50.0 N
  // at first touch, max compression 19.21 mm (issue 3 acceptance values, from the oscillator above).
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-fixed.json");
  sc.blocks["impact"] = impactBlock(0.5, 50, 0.5, "instant");
  sc.blocks["impact"]["contact"]["link"] = "link3";
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  EXPECT_NEAR(*r.reduced_mass_after_release_kg, 5.882, 0.0005);
  EXPECT_NEAR(r.peak_force_N, 50.0, 0.05);
  EXPECT_NEAR(r.time_of_peak_s, 0.0, 1e-12);
  EXPECT_NEAR(r.max_compression_m, 0.01921, 0.00002);
  EXPECT_EQ(r.released_joint, "j3");
  // j3 released: it transmits nothing; j1, j2 held
  EXPECT_EQ(r.joints[2].role, "released");
  EXPECT_EQ(r.joints[2].peak_torque, 0.0);
  EXPECT_EQ(r.joints[0].role, "held");
}

TEST(Impact, RigidArmIsTheFullHumanMassOscillatorAndHeldTorqueIsForceTimesLever) {
  // Immovable robot: mu = m (closed form); the held joint carries exactly F*l at every instant
  // (the locked link does not accelerate: moment balance about the joint).
  const double l = 0.6, m = 50, v = 0.5, k = 800, c = 100;
  Scenario sc = singleLink(5, 1, k, c, "active", impactBlock(l, m, v, "rigid"));
  sc.blocks["impact"]["cover"] = {{"thickness", 0.2}};  // thick enough not to bottom out
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  EXPECT_FALSE(r.effective_mass_after_release_kg.has_value());
  EXPECT_NEAR(*r.reduced_mass_after_release_kg, m, 1e-12);
  double Fmax, smax;
  closedFormPeaks(m, k, c, v, Fmax, smax);
  EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax);
  EXPECT_NEAR(r.max_compression_m, smax, 1e-3 * smax);
  EXPECT_NEAR(r.joints[0].peak_torque, r.peak_force_N * l, 2e-3 * r.peak_force_N * l);
  EXPECT_EQ(r.ended_by, "separation");
  // closed form: the loaded phase ends when k s + c s' = 0, i.e. tan(wd t) = -c wd / (k - c sigma)
  double wn = std::sqrt(k / m), z = c / (2 * std::sqrt(k * m)), sg = z * wn, wd = wn * std::sqrt(1 - z * z);
  double t_end = (M_PI - std::atan(c * wd / (k - c * sg))) / wd;  // 0.6807 s
  EXPECT_NEAR(r.contact_duration_s, t_end, 1e-3 * t_end);
}

TEST(Impact, HuntCrossleyUndampedMatchesHertzClosedForm) {
  // closed form (energy): 0.5 mu v^2 = k d^(n+1)/(n+1) -> d_max = ((n+1) mu v^2 / (2k))^(1/(n+1)),
  // F_max = k d_max^n; no force jump at first touch.
  const double M = 5, L = 1, l = 0.5, m = 50, v = 0.5, kH = 2.0e5, n = 1.5;
  Scenario sc = singleLink(M, L, 800, 0, "passive", impactBlock(l, m, v, "rigid"));
  sc.blocks["impact"]["law"] = "hunt-crossley";
  sc.blocks["impact"]["hc_stiffness"] = kH;
  sc.blocks["impact"]["hc_damping"] = 0.0;
  sc.blocks["impact"]["exponent"] = n;
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  double me = M * L * L / 3 / (l * l), mu = m * me / (m + me);
  double dmax = std::pow((n + 1) * mu * v * v / (2 * kH), 1 / (n + 1));
  EXPECT_NEAR(r.max_compression_m, dmax, 1e-3 * dmax);
  EXPECT_NEAR(r.peak_force_N, kH * std::pow(dmax, n), 1e-3 * kH * std::pow(dmax, n));
  EXPECT_EQ(r.series.force.front(), 0.0);
}

TEST(Impact, HybridReleaseLiesBetweenInstantAndRigidAtEverySeed000Point) {
  // seed 000 sec. 4.2: contact points 0.3, 0.5, 0.7 m on link 3; 0.045 s release (sec. 4.1).
  Scenario base = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-fixed.json");
  for (double l : {0.3, 0.5, 0.7}) {
    double F[3], d[3];
    const char* strategies[3] = {"instant", "hybrid", "rigid"};
    for (int s = 0; s < 3; ++s) {
      Scenario sc = base;
      sc.blocks["impact"] = impactBlock(l, 50, 0.5, strategies[s]);
      sc.blocks["impact"]["contact"]["link"] = "link3";
      sc.blocks["impact"]["cover"] = {{"thickness", 0.2}};
      ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
      F[s] = r.peak_force_N;
      d[s] = r.max_compression_m;
    }
    EXPECT_LE(F[0], F[1]) << "l = " << l;
    EXPECT_LE(F[1], F[2]) << "l = " << l;
    EXPECT_LT(d[0], d[1]) << "l = " << l;
    EXPECT_LT(d[1], d[2]) << "l = " << l;
  }
}

TEST(Impact, BadBlocksAreInputErrorsWithPaths) {
  auto err = [](Json blk) {
    Scenario sc = singleLink(5, 1, 800, 100, "hybrid", blk);
    try {
      parseImpactOptions(sc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Json b = impactBlock(1.5, 50, 0.5, "instant");
  EXPECT_EQ(err(b), "test.json: /impact/contact/distance: the contact point is beyond the link: 1.5 m > length 1 m");
  b = impactBlock(0.5, 50, 0.5, "instant");
  b["contact"]["link"] = "lnk";
  EXPECT_EQ(err(b), "test.json: /impact/contact/link: unknown link 'lnk'; did you mean 'link'?");
  b = impactBlock(0.5, -50, 0.5, "instant");
  EXPECT_EQ(err(b), "test.json: /impact/human/mass: must be > 0 (got -50)");
  b = impactBlock(0.5, 50, 0, "instant");
  EXPECT_EQ(err(b), "test.json: /impact/human/speed: must be > 0 (got 0)");
  b = impactBlock(0.5, 50, 0.5, "instant");
  b["strategy"] = "hybird";
  EXPECT_NE(err(b).find("/impact/strategy: unknown value 'hybird'"), std::string::npos);
}

TEST(Sweep, RangesListsAndGridOrder) {
  SweepAxis a = parseSweep("impact.human.speed=0.1:0.5:0.1");
  ASSERT_EQ(a.values.size(), 5u);
  EXPECT_EQ(a.values[2], "0.3");  // not 0.30000000000000004
  EXPECT_EQ(a.values[4], "0.5");
  SweepAxis b = parseSweep("impact.contact.distance=0.3,0.5");
  auto g = sweepGrid({a, b});
  ASSERT_EQ(g.size(), 10u);
  EXPECT_EQ(g[1][0].value, "0.1");
  EXPECT_EQ(g[1][1].value, "0.5");                    // last axis fastest
  EXPECT_THROW(parseSweep("x=1:0:0.1"), InputError);  // empty range
  EXPECT_THROW(parseSweep("x=1:2:0"), InputError);
  EXPECT_THROW(parseSweep("x="), InputError);
}

TEST(Sweep, ParallelResultsDoNotDependOnThreadCount) {
  Scenario base = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-fixed.json");
  auto run = [&](int jobs) {
    std::vector<double> peaks(6);
    parallelFor(6, jobs, [&](size_t i) {
      Scenario sc = base;
      sc.blocks["impact"] = impactBlock(0.3 + 0.1 * static_cast<double>(i), 50, 0.5, "hybrid");
      sc.blocks["impact"]["contact"]["link"] = "link3";
      peaks[i] = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)).peak_force_N;
    });
    return peaks;
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(Impact, GravityDoesNotPullThePersonAlongAVerticalApproach) {
  // review finding: with gravity on and a vertical approach the person must still be the 50 kg
  // oscillator of the rigid closed form (81.07 N), not free-fall onto the link.
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "v", "gravity": [0, 0, -9.81],
    "links": [{"name": "l1", "mass": 5, "shape": {"type": "rod", "length": 1},
               "cover": {"thickness": 0.2, "stiffness": 800, "damping": 100}}],
    "joints": [{"name": "j1", "parent": "base", "child": "l1", "axis": [0, 1, 0]}]})");
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(robot, "r.json");
  sc.state.q = Eigen::VectorXd::Zero(1);
  sc.state.qdot = Eigen::VectorXd::Zero(1);
  sc.blocks["impact"] = Json{{"contact", {{"link", "l1"}, {"distance", 0.5}, {"normal_world", {0, 0, 1}}}},
                             {"human", {{"mass", 50}, {"speed", 0.5}}},
                             {"strategy", "rigid"}};
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  double Fmax, smax;
  closedFormPeaks(50, 800, 100, 0.5, Fmax, smax);
  EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax);
  EXPECT_EQ(r.ended_by, "separation");
}

TEST(Impact, AMovingHeldJointKeepsItsRateAndTheApproachSpeedIsTheSimulatedOne) {
  // review finding: a hybrid joint moving at 1 rad/s is servoed (velocity lock) until its clutch opens;
  // the approach speed is v_person + l * qdot = 0.01 + 0.5 = 0.51 m/s, and the Kelvin-Voigt force at
  // first touch is c * 0.51 = 51 N (closed form).
  Scenario sc = singleLink(5, 1, 800, 100, "hybrid", impactBlock(0.5, 50, 0.01, "hybrid"));
  sc.state.qdot[0] = 1.0;
  // the person comes from +y; the link turning at +1 rad/s moves its point toward +y: approaching
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  EXPECT_NEAR(r.approach_speed_m_per_s, 0.51, 1e-12);
  EXPECT_NEAR(r.series.force.front(), 100 * 0.51, 1e-9);
  EXPECT_NEAR(r.series.qdot[1][0], 1.0, 1e-9);  // still turning before the release
}

// ---------------------------------------------------------------- issue 14: safe-side physics

namespace {
const std::string kSrc = HSTOOL_SOURCE_DIR;

// Yaw inertia about the base origin of seed000-planar3-diffdrive at q = 0 (arm stretched along x),
// by hand: base box 20 (0.5^2 + 0.4^2) / 12; link 1 a 3 kg rod of 1.5 m about its end, 3 (1.5^2) / 3;
// link 2 a 3 kg 1 m rod centred at 2 m, 3 / 12 + 3 (2^2); link 3 a 5 kg 1 m rod centred at 3 m,
// 5 / 12 + 5 (3^2).
const double kIyawSeed000 = 20 * (0.25 + 0.16) / 12 + 3 * 2.25 / 3 + (3.0 / 12 + 3 * 4) + (5.0 / 12 + 5 * 9);

Scenario seed000DiffDrive(const std::string& base_mode, const std::string& link, double distance) {
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", {{"robot", "../robots/seed000-planar3-diffdrive.json"},
                                                                                   {"impact.base", base_mode},
                                                                                   {"impact.strategy", "rigid"},
                                                                                   {"impact.contact.link", link},
                                                                                   {"impact.contact.distance", std::to_string(distance)}});
  sc.blocks["impact"]["cover"] = {{"thickness", 0.3}};  // no bottoming out: the linear law throughout
  return sc;
}
}  // namespace

TEST(Impact, FreeDiffDriveBaseDoesNotSlideSidewaysAtTouch) {
  // Issue 14 item 1. Hand derivation: the arm held and stretched along the heading, hit sideways at
  // d = 0.1 m on link 1. The base can only roll forward (v) and yaw (w); a point (x, 0) on the
  // heading line moves at (v, w x), with no v-w coupling in the kinetic energy (every mass lies on
  // that line), so the sideways effective mass is I_yaw / d^2 = 6060 kg (a sliding planar base gave
  // 23.8 kg). The person (50 kg) then meets nearly the immovable arm: the reduced-mass oscillator
  // (closed form) with mu = 50 m_e / (50 + m_e), within 1 % of the braked base's 81.07 N.
  Scenario sc = seed000DiffDrive("free", "link1", 0.1);
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  const double me = kIyawSeed000 / (0.1 * 0.1), mu = 50 * me / (50 + me);
  ASSERT_TRUE(r.effective_mass_at_touch_kg.has_value());
  EXPECT_NEAR(*r.effective_mass_at_touch_kg, me, 1e-9 * me);
  EXPECT_NEAR(*r.reduced_mass_at_touch_kg, mu, 1e-9 * mu);
  double Fmax, smax;
  closedFormPeaks(mu, 800, 100, 0.5, Fmax, smax);
  EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax);  // the Simbody run keeps the no-slip constraint
  Scenario braked = seed000DiffDrive("braked", "link1", 0.1);
  ImpactResult rb = analyseImpact(braked.robot, braked.state, parseImpactOptions(braked));
  closedFormPeaks(50, 800, 100, 0.5, Fmax, smax);
  EXPECT_NEAR(rb.peak_force_N, Fmax, 1e-3 * Fmax);
  EXPECT_LT(std::abs(r.peak_force_N - rb.peak_force_N), 0.01 * rb.peak_force_N);
}

TEST(Impact, FreeDiffDriveBaseRollsForwardWithItsWholeMass) {
  // Hand derivation: a hit along the heading at the tip of link 3, (3.5, 0) m: the point moves at v
  // (w moves it sideways only), so m_e = the total mass 20 + 3 + 3 + 5 = 31 kg; the simulated peak is
  // the reduced-mass oscillator's with mu = 50 * 31 / 81.
  Scenario sc = seed000DiffDrive("free", "link3", 1.0);
  sc.blocks["impact"]["contact"]["normal_world"] = {1, 0, 0};
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  ASSERT_TRUE(r.effective_mass_at_touch_kg.has_value());
  EXPECT_NEAR(*r.effective_mass_at_touch_kg, 31.0, 1e-9 * 31);
  const double mu = 50.0 * 31 / 81;
  double Fmax, smax;
  closedFormPeaks(mu, 800, 100, 0.5, Fmax, smax);
  EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax);
}

TEST(Impact, FreeDiffDriveBaseKeepsItsNoSlipAxisInTheBaseFrameAtAnyHeadingPositionAndMount) {
  // Review of issue 14, finding 4: the no-slip constraint was tested at yaw 0 only (a world-fixed axis
  // passed every test). Hand derivation in the base frame (x forward, y left, origin the axle
  // midpoint): the whole robot is one rigid body (joints held) that rolls forward (v) and yaws (w); a
  // body point r moves at v x + w (-r_y, r_x). Kinetic energy 1/2 [v w] M_b [v w]^T with
  //   M_b = [[M, -S], [-S, I_O]],  M = 31 kg,  S = sum m_i y_i,  I_O = sum (I_zz,i + m_i |r_i|^2),
  // and the contact point c moves along u (base-frame components) with j = [u_x, -c_y u_x + c_x u_y]:
  // m_e = 1 / (j^T M_b^-1 j). None of it depends on the heading or the base position; the world
  // normal does (it is the base-frame direction turned by yaw). The simulated peak is the
  // reduced-mass oscillator's (closed form) with mu = 50 m_e / (50 + m_e).
  struct Mount {
    double x, y;
  };
  for (Mount mt : {Mount{0, 0}, Mount{0.3, 0.1}}) {
    // base 20 kg box 0.5 x 0.4 at the origin; rods (m, L) with their centres at mount + (x_c, 0)
    const double ms[3] = {3, 3, 5}, Ls[3] = {1.5, 1, 1}, xc[3] = {0.75, 2.0, 3.0};
    double S = 0, IO = 20 * (0.25 + 0.16) / 12;
    for (int i = 0; i < 3; ++i) {
      const double x = mt.x + xc[i], y = mt.y;
      S += ms[i] * y;
      IO += ms[i] * Ls[i] * Ls[i] / 12 + ms[i] * (x * x + y * y);
    }
    Eigen::Matrix2d Mb;
    Mb << 31, -S, -S, IO;
    const double cx = mt.x + 0.1, cy = mt.y;  // link 1 at 0.1 m
    auto me = [&](double ux, double uy) {
      const Eigen::Vector2d j(ux, -cy * ux + cx * uy);
      return 1 / j.dot(Mb.inverse() * j);
    };
    struct Dir {
      const char* name;
      double ux, uy;
    };
    for (double yaw_deg : {90.0, -135.0})
      for (Dir d : {Dir{"sideways", 0, 1}, Dir{"forward", 1, 0}, Dir{"diagonal", M_SQRT1_2, M_SQRT1_2}}) {
        Scenario sc =
            loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", {{"robot", "../robots/seed000-planar3-diffdrive.json"},
                                                                               {"impact.base", "free"},
                                                                               {"impact.strategy", "rigid"},
                                                                               {"impact.contact.link", "link1"},
                                                                               {"impact.contact.distance", "0.1"},
                                                                               {"robot.base.mount.xyz.0", std::to_string(mt.x)},
                                                                               {"robot.base.mount.xyz.1", std::to_string(mt.y)}});
        sc.blocks["impact"]["cover"] = {{"thickness", 0.3}};
        const double psi = yaw_deg * M_PI / 180;
        sc.state.base_x = 2;
        sc.state.base_y = -1;
        sc.state.base_yaw = psi;
        const double nx = std::cos(psi) * d.ux - std::sin(psi) * d.uy, ny = std::sin(psi) * d.ux + std::cos(psi) * d.uy;
        sc.blocks["impact"]["contact"]["normal_world"] = {nx, ny, 0};
        ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
        const std::string what = std::string(d.name) + " at yaw " + std::to_string(yaw_deg) + ", mount (" + std::to_string(mt.x) + ", " +
                                 std::to_string(mt.y) + ")";
        const double m_e = me(d.ux, d.uy), mu = 50 * m_e / (50 + m_e);
        ASSERT_TRUE(r.effective_mass_at_touch_kg.has_value()) << what;
        EXPECT_NEAR(*r.effective_mass_at_touch_kg, m_e, 1e-9 * m_e) << what;
        double Fmax, smax;
        closedFormPeaks(mu, 800, 100, 0.5, Fmax, smax);
        EXPECT_NEAR(r.peak_force_N, Fmax, 1e-3 * Fmax) << what;
      }
    // the reviewer's hand values: identity mount 6060 / 31 / 61.684 kg; mount (0.3, 0.1) 472.57 /
    // 30.947 / 59.265 kg
    if (mt.x == 0) {
      EXPECT_NEAR(me(0, 1), 6060, 1e-6);
      EXPECT_NEAR(me(1, 0), 31, 1e-9);
      EXPECT_NEAR(me(M_SQRT1_2, M_SQRT1_2), 61.684, 5e-4);
    } else {
      EXPECT_NEAR(me(0, 1), 472.57, 5e-3);
      EXPECT_NEAR(me(1, 0), 30.947, 5e-4);
      EXPECT_NEAR(me(M_SQRT1_2, M_SQRT1_2), 59.265, 5e-4);
    }
  }
}

TEST(Impact, DiffDriveBaseThatSlidesSidewaysIsAnInputError) {
  Scenario sc = seed000DiffDrive("free", "link1", 0.1);
  sc.state.base_vy = 0.1;  // sideways at yaw 0
  try {
    parseImpactOptions(sc);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/base");
    EXPECT_NE(std::string(e.what()).find("cannot slide"), std::string::npos) << e.what();
  }
}

namespace {
// A driven slider base pushes a 2 kg carriage on a compliant prismatic joint (k_j, no damping) into a
// barrier (cover k_c, no damping) at V. Closed form (hand derivation, x = the carriage's travel from
// first touch = the compression): m x'' = -k_j (x - V t) - k_c x, x(0) = 0, x'(0) = V, so with
// K = k_j + k_c, a = k_j / K, w = sqrt(K / m): x = a V t + (1 - a) V sin(w t) / w and the barrier
// force F = k_c x: a transient peak where cos(w t) = -a / (1 - a) (a < 1/2), riding on a ramp —
// seed 001's shape (impulse force, then the push).
struct Push {
  double m = 2, kc = 1e4, kj = 1e4 * 0.4 / 0.6;
  double K() const { return kj + kc; }
  double a() const { return kj / K(); }
  double w() const { return std::sqrt(K() / m); }
  double F(double V, double t) const { return kc * V * (a() * t + (1 - a()) * std::sin(w() * t) / w()); }
  double dF(double V, double t) const { return kc * V * (a() + (1 - a()) * std::cos(w() * t)); }
  double impulse(double V, double T) const { return kc * V * (a() * T * T / 2 + (1 - a()) * (1 - std::cos(w() * T)) / (w() * w())); }
  /// the n-th local maximum (n = 0, 1, ...): w t = 2 pi n + acos(-a / (1 - a))
  double tPeak(int n) const { return (2 * M_PI * n + std::acos(-a() / (1 - a()))) / w(); }
};

Scenario pushScenario(const Push& p, double V, double duration, const Json& force_limit) {
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "push",
    "base": {"type": "slider", "axis": [1, 0, 0], "mass": 10, "inertia": {"ixx": 1, "iyy": 1, "izz": 1}},
    "links": [{"name": "carriage", "mass": 2, "inertia": {"ixx": 0.01, "iyy": 0.01, "izz": 0.01}}],
    "joints": [{"name": "j1", "type": "prismatic", "parent": "base", "child": "carriage", "axis": [1, 0, 0],
                "mode": "compliant", "stiffness": 1, "damping": 0}]})");
  robot["links"][0]["mass"] = p.m;
  robot["joints"][0]["stiffness"] = p.kj;
  Scenario sc;
  sc.file = "push.json";
  sc.robot = parseRobot(robot, "push-robot.json");
  sc.state.q = Eigen::VectorXd::Zero(1);
  sc.state.qdot = Eigen::VectorXd::Zero(1);
  sc.state.base_vx = V;
  sc.blocks["impact"] = Json{{"contact", {{"link", "carriage"}, {"xyz", {0, 0, 0}}, {"normal_world", {1, 0, 0}}}},
                             {"barrier", Json::object()},
                             {"cover", {{"thickness", 0.5}, {"stiffness", p.kc}, {"damping", 0}}},
                             {"base", "driven"},
                             {"duration", duration},
                             {"force_limit", force_limit}};
  return sc;
}
}  // namespace

TEST(Impact, DrivenPushIntoABarrierReportsFirstPeakMeanAndARisingEnd) {
  // Issue 14 item 2, against the closed form of Push.
  const Push p;
  const double V = 0.2;
  ASSERT_LT(p.a(), 0.5);
  // (a) the window ends at 0.093 s while the force still rises toward the second peak (0.0940 s):
  //     the largest force is the end value; the run bounds nothing and the verdict is fail
  {
    const double T = 0.093;
    ASSERT_LT(T, p.tPeak(1));
    Scenario sc = pushScenario(p, V, T, 1000);
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_NEAR(r.time_of_first_peak_s, p.tPeak(0), 1e-4 * p.tPeak(0));
    EXPECT_NEAR(r.first_peak_N, p.F(V, p.tPeak(0)), 1e-4 * p.F(V, p.tPeak(0)));  // 29.96 N at 0.0252 s
    EXPECT_EQ(r.ended_by, "duration");
    EXPECT_TRUE(r.force_rising_at_end);
    EXPECT_TRUE(r.peak_at_end_of_window);
    EXPECT_NEAR(r.peak_force_N, p.F(V, T), 1e-4 * p.F(V, T));
    EXPECT_FALSE(r.pass);  // 85 N < 1000 N, but the force was still rising
    EXPECT_EQ(r.contact_type, "quasi-static");
  }
  // (b) the window ends at 0.1 s on a falling slope after the second peak: the largest force is that
  //     peak; the mean over the contact is the closed-form impulse / T (the force never drops to 0).
  //     The verdict is fail (review of issue 14, finding 1; main passed it): the driven base keeps
  //     closing the gap at V (the closed form's a V t term grows without bound), and the run ended by
  //     duration still in contact (F(T) > 0 in the closed form).
  {
    const double T = 0.1;
    ASSERT_LT(p.dF(V, T), 0);
    ASSERT_GT(p.F(V, T), 0);
    Scenario sc = pushScenario(p, V, T, 1000);
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_FALSE(r.force_rising_at_end);
    EXPECT_FALSE(r.peak_at_end_of_window);
    EXPECT_NEAR(r.time_of_peak_s, p.tPeak(1), 1e-4 * p.tPeak(1));
    EXPECT_NEAR(r.peak_force_N, p.F(V, p.tPeak(1)), 1e-4 * p.F(V, p.tPeak(1)));
    EXPECT_NEAR(r.first_peak_N, p.F(V, p.tPeak(0)), 1e-4 * p.F(V, p.tPeak(0)));
    EXPECT_NEAR(r.contact_duration_s, T, 1e-6);
    EXPECT_NEAR(r.mean_force_N, p.impulse(V, T) / T, 1e-3 * p.impulse(V, T) / T);
    EXPECT_TRUE(r.in_contact_at_end);
    EXPECT_TRUE(r.driven_into_contact);
    EXPECT_NEAR(r.drive_approach_speed_m_per_s, V, 1e-12);  // the slider base at V along the normal (1, 0, 0)
    EXPECT_FALSE(r.pass);
    EXPECT_EQ(r.verdict_basis.rfind("unbounded", 0), 0u) << r.verdict_basis;
  }
}

TEST(Impact, DrivenPushFailsHoweverTheRunEnds) {
  // Review of issue 14, finding 1: a base driven toward the barrier pushes on without end, so the
  // verdict is fail whether the window ends on a falling ripple, while the carriage has bounced off
  // (force 0 at the end, no warning on main), or by "separation" before the base pushes back in.
  // Closed form of Push with a = k_j / (k_j + k_c) = 0.1 < 0.175: the first trough of
  // a t + (1 - a) sin(w t) / w goes below 0, so the carriage leaves the barrier at t_s, the first
  // root after the first peak (found here by bisection on the closed form).
  Push p;
  p.kj = p.kc / 9;  // a = 0.1
  const double V = 0.2;
  auto g = [&](double t) { return p.a() * t + (1 - p.a()) * std::sin(p.w() * t) / p.w(); };
  double lo = p.tPeak(0), hi = 2 * M_PI / p.w();
  ASSERT_LT(g(1.5 * M_PI / p.w()), 0);  // the trough is below zero: a bounce
  for (int it = 0; it < 200; ++it) (g(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  const double t_s = lo;  // 0.0617 s
  // (i) ended by separation (settle_time 1 ms after t_s): main said pass, without a warning
  {
    Scenario sc = pushScenario(p, V, 1.0, 1000);
    sc.blocks["impact"]["settle_time"] = 0.001;
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_EQ(r.ended_by, "separation");
    EXPECT_NEAR(r.contact_duration_s, t_s, 2e-3 * t_s);
    EXPECT_NEAR(r.first_peak_N, p.F(V, p.tPeak(0)), 1e-4 * p.F(V, p.tPeak(0)));
    EXPECT_FALSE(r.in_contact_at_end);
    EXPECT_TRUE(r.driven_into_contact);
    EXPECT_FALSE(r.pass);
    OJson j = toJson(r);
    ASSERT_TRUE(j["warnings"].is_array());
    bool said = false;
    for (const auto& w : j["warnings"]) said = said || w.get<std::string>().find("driven_into_contact") != std::string::npos;
    EXPECT_TRUE(said) << j["warnings"].dump();
    EXPECT_EQ(j["driven_into_contact"], true);
    EXPECT_EQ(j["in_contact_at_end"], false);
  }
  // (ii) the window ends while the carriage is off the barrier (force 0 at the end, t_s + 2 ms)
  {
    Scenario sc = pushScenario(p, V, t_s + 0.002, 1000);
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_EQ(r.ended_by, "duration");
    EXPECT_EQ(r.series.force.back(), 0.0);
    EXPECT_FALSE(r.in_contact_at_end);
    EXPECT_FALSE(r.pass);
  }
  // (iii) the base moving away from the barrier is no drive into it (drive speed -V along the normal)
  {
    Scenario sc = pushScenario(p, V, 0.05, 1000);
    sc.blocks["impact"]["contact"]["normal_world"] = {-1, 0, 0};
    sc.state.qdot[0] = -2 * V;  // the carriage, on its compliant joint, still approaches at V
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_NEAR(r.drive_approach_speed_m_per_s, -V, 1e-12);
    EXPECT_FALSE(r.driven_into_contact);
  }
}

TEST(Impact, ARunEndedByDurationStillInContactFails) {
  // Review of issue 14, finding 1: never pass a run that ended by duration while still in contact.
  // The rigid arm against the 50 kg person (closed form above): the loaded phase lasts 0.6807 s and
  // peaks at 81.07 N at 0.21 s. Against a 100 N limit: a 0.5 s window ends in contact (main: pass,
  // a warning only) -> fail; a 1 s window ends by separation -> pass.
  const double k = 800, c = 100, m = 50;
  const double wn = std::sqrt(k / m), z = c / (2 * std::sqrt(k * m)), sg = z * wn, wd = wn * std::sqrt(1 - z * z);
  const double t_end = (M_PI - std::atan(c * wd / (k - c * sg))) / wd;
  for (double T : {0.5, 1.0}) {
    Scenario sc = singleLink(5, 1, k, c, "active", impactBlock(0.6, m, 0.5, "rigid"));
    sc.blocks["impact"]["cover"] = {{"thickness", 0.2}};
    sc.blocks["impact"]["force_limit"] = 100;
    sc.blocks["impact"]["duration"] = T;
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_FALSE(r.driven_into_contact);
    EXPECT_EQ(r.in_contact_at_end, T < t_end) << T;
    EXPECT_EQ(r.pass, T > t_end) << T;
    EXPECT_EQ(r.ended_by, T < t_end ? "duration" : "separation") << T;
  }
}

TEST(Impact, BarrierPushVerdictUsesTheIsoQuasiStaticLimitAfterTheFirstPeak) {
  // Issue 14 item 2: a push against a barrier is ISO/TS 15066 quasi-static contact. With
  // force_limit iso15066:hand-fingers (Table A.2: F_QS = 140 N, transient 280 N) the first peak is held
  // to 280 N and the force after that transient (here the second peak of the closed form) to 140 N.
  // The transient window ends at the first local minimum of the closed form, w t = 2 pi - acos(-a / (1 - a))
  // (43.6 ms), before the half period pi sqrt(m / k_c) after the first peak (25.2 + 44.4 ms).
  const Push p;
  const double T = 0.1;
  const double t_min = (2 * M_PI - std::acos(-p.a() / (1 - p.a()))) / p.w();
  ASSERT_LT(t_min, p.tPeak(0) + M_PI * std::sqrt(p.m / p.kc));
  // V = 0.4 m/s: first peak 59.9 N, second 170 N: below the transient limit, above F_QS -> fail
  {
    const double V = 0.4;
    Scenario sc = pushScenario(p, V, T, "iso15066:hand-fingers");
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    ASSERT_TRUE(r.quasi_static_force_N.has_value());
    EXPECT_NEAR(*r.quasi_static_force_N, p.F(V, p.tPeak(1)), 1e-4 * p.F(V, p.tPeak(1)));
    EXPECT_GT(*r.quasi_static_force_N, 140);
    EXPECT_LT(r.peak_force_N, 280);
    EXPECT_EQ(r.quasi_static_limit_N, 140);
    EXPECT_EQ(r.force_limit_N, 280);
    EXPECT_NEAR(r.quasi_static_from_s, t_min, r.max_step_s);  // the sampled minimum (not refined between samples)
    EXPECT_FALSE(r.pass);
  }
  // V = 0.3 m/s: second peak 127.5 N < 140 N, first 44.9 N < 280 N: the ISO comparison alone would
  // pass, but the base is driven into the barrier (finding 1 of the review): fail, verdict "unbounded"
  // (the passing quasi-static verdict is tested on a base that is not driven, below)
  {
    const double V = 0.3;
    Scenario sc = pushScenario(p, V, T, "iso15066:hand-fingers");
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    EXPECT_NEAR(*r.quasi_static_force_N, p.F(V, p.tPeak(1)), 1e-4 * p.F(V, p.tPeak(1)));
    EXPECT_LT(*r.quasi_static_force_N, 140);
    EXPECT_TRUE(r.driven_into_contact);
    EXPECT_FALSE(r.pass);
  }
}

namespace {
// A free (not driven) slider base of mass Mb carries a carriage m on a compliant prismatic joint
// (k_j, c_j); both move at V when the carriage touches a barrier (k_c, no damping). The reference is
// written here from the physics, independent of hs-tool: while in contact
//   Mb y1'' = -F_j,  m y2'' = F_j - k_c y2,  F_j = k_j (y1 - y2) + c_j (y1' - y2'),
// y1 the base's travel, y2 the carriage's (= the compression), integrated by classical RK4 with a
// 1e-5 s step (the fastest rate, sqrt(k_c / m) = 447 rad/s, times the step is 0.0045), until F = 0.
// With c_j near 2 sqrt(k_c m) the carriage settles onto the barrier without ringing: the force rises
// to one slow hump (the heavy base compressing the joint) and falls to separation, with no local
// minimum after its peak.
struct FreePush {
  double Mb = 200, m = 0.5, kc = 1e5, kj = 5000, cj = 447;
  std::vector<double> t, F;
  void run(double V) {
    double y[4] = {0, V, 0, V};  // y1, y1', y2, y2'
    auto f = [&](const double* s, double* d) {
      const double Fj = kj * (s[0] - s[2]) + cj * (s[1] - s[3]), Fc = std::max(0.0, kc * s[2]);
      d[0] = s[1];
      d[1] = -Fj / Mb;
      d[2] = s[3];
      d[3] = (Fj - Fc) / m;
    };
    const double h = 1e-5;
    t = {0};
    F = {0};
    for (int n = 1; n < 1000000; ++n) {
      double k1[4], k2[4], k3[4], k4[4], tmp[4];
      f(y, k1);
      for (int i = 0; i < 4; ++i) tmp[i] = y[i] + h / 2 * k1[i];
      f(tmp, k2);
      for (int i = 0; i < 4; ++i) tmp[i] = y[i] + h / 2 * k2[i];
      f(tmp, k3);
      for (int i = 0; i < 4; ++i) tmp[i] = y[i] + h * k3[i];
      f(tmp, k4);
      for (int i = 0; i < 4; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      t.push_back(n * h);
      F.push_back(std::max(0.0, kc * y[2]));
      if (F.back() == 0) break;
    }
  }
  size_t peak() const { return static_cast<size_t>(std::max_element(F.begin(), F.end()) - F.begin()); }
  double at(double tt) const {  // linear interpolation on the 1e-5 s grid
    const size_t k = std::min(F.size() - 1, static_cast<size_t>(tt / 1e-5));
    if (k + 1 >= F.size()) return F.back();
    const double x = (tt - t[k]) / 1e-5;
    return (1 - x) * F[k] + x * F[k + 1];
  }
};

Scenario freePushScenario(const FreePush& p, double V, const Json& force_limit) {
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "free-push",
    "base": {"type": "slider", "axis": [1, 0, 0], "mass": 1, "inertia": {"ixx": 1, "iyy": 1, "izz": 1}},
    "links": [{"name": "carriage", "mass": 1, "inertia": {"ixx": 0.01, "iyy": 0.01, "izz": 0.01}}],
    "joints": [{"name": "j1", "type": "prismatic", "parent": "base", "child": "carriage", "axis": [1, 0, 0],
                "mode": "compliant", "stiffness": 1, "damping": 0}]})");
  robot["base"]["mass"] = p.Mb;
  robot["links"][0]["mass"] = p.m;
  robot["joints"][0]["stiffness"] = p.kj;
  robot["joints"][0]["damping"] = p.cj;
  Scenario sc;
  sc.file = "free-push.json";
  sc.robot = parseRobot(robot, "free-push-robot.json");
  sc.state.q = Eigen::VectorXd::Zero(1);
  sc.state.qdot = Eigen::VectorXd::Zero(1);
  sc.state.base_vx = V;
  sc.blocks["impact"] = Json{{"contact", {{"link", "carriage"}, {"xyz", {0, 0, 0}}, {"normal_world", {1, 0, 0}}}},
                             {"barrier", Json::object()},
                             {"cover", {{"thickness", 0.5}, {"stiffness", p.kc}, {"damping", 0}}},
                             {"base", "free"},
                             {"settle_time", 0.01},
                             {"force_limit", force_limit}};
  return sc;
}
}  // namespace

TEST(Impact, BarrierQuasiStaticForceIsTheLargestAfterTheTransientWindowEvenWithoutAMinimum) {
  // Review of issue 14, finding 7: with no local minimum after the first peak, main took the force at
  // the end of the run (0 once the contact is over) as the quasi-static force, so a slow push that
  // decays from below 2 F_QS was never compared with F_QS. Now the transient window ends half a
  // contact period after the first peak, pi sqrt(m_e / k_c) with m_e = m = 0.5 kg (hand: the carriage
  // alone, its compliant joint free; springs do not enter an effective mass), and the largest force
  // after it, here the force at its end (the hump falls from its peak on), is the quasi-static force.
  // iso15066:hand-fingers: F_QS = 140 N, transient 280 N (Table A.2).
  FreePush p;
  const double V = 0.3;
  p.run(V);
  const size_t kp = p.peak();
  for (size_t k = kp + 1; k + 1 < p.F.size(); ++k)
    ASSERT_FALSE(p.F[k] <= p.F[k - 1] && p.F[k] < p.F[k + 1]) << "a local minimum at " << p.t[k];
  const double t_qs = p.t[kp] + M_PI * std::sqrt(p.m / p.kc);
  const double f_qs = p.at(t_qs);  // 242.6 N: above F_QS; the peak 242.8 N is below the transient limit
  ASSERT_GT(f_qs, 140);
  ASSERT_LT(p.F[kp], 280);
  Scenario sc = freePushScenario(p, V, "iso15066:hand-fingers");
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  ASSERT_TRUE(r.effective_mass_at_touch_kg.has_value());
  EXPECT_NEAR(*r.effective_mass_at_touch_kg, p.m, 1e-9);
  EXPECT_FALSE(r.driven_into_contact);
  EXPECT_EQ(r.ended_by, "separation");
  EXPECT_NEAR(r.contact_duration_s, p.t.back(), 1e-3 * p.t.back());
  EXPECT_NEAR(r.first_peak_N, p.F[kp], 1e-3 * p.F[kp]);
  EXPECT_NEAR(r.time_of_first_peak_s, p.t[kp], 2e-3 * p.t[kp]);
  EXPECT_NEAR(r.quasi_static_from_s, t_qs, 2e-3 * t_qs);
  ASSERT_TRUE(r.quasi_static_force_N.has_value());
  EXPECT_NEAR(*r.quasi_static_force_N, f_qs, 2e-3 * f_qs);
  EXPECT_FALSE(r.pass);  // main: quasi_static_force_N 0, pass
  // half the speed: a linear system, every force halves: 121.4 N peak, 121.3 N after the window -> pass
  FreePush q;
  q.run(V / 2);
  const double fq = q.at(q.t[q.peak()] + M_PI * std::sqrt(q.m / q.kc));
  ASSERT_LT(fq, 140);
  sc = freePushScenario(q, V / 2, "iso15066:hand-fingers");
  r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  EXPECT_NEAR(*r.quasi_static_force_N, fq, 2e-3 * fq);
  EXPECT_TRUE(r.pass);
}

TEST(Impact, SkullOrFaceAgainstABarrierIsHeldToFqsOverTheWholeContact) {
  // Review of issue 14, finding 7: ISO/TS 15066 Table A.2 gives skull/forehead F_QS = 130 N and face
  // 65 N with no transient contact permitted. Against a barrier (clamping, quasi-static contact) the
  // limit is accepted (main refused it) and F_QS holds the whole contact, the first peak included.
  // The FreePush reference: peak 243 N at 0.3 m/s, 121 N at 0.15 m/s.
  for (double V : {0.3, 0.15}) {
    FreePush p;
    p.run(V);
    const double peak = p.F[p.peak()];
    Scenario sc = freePushScenario(p, V, "iso15066:skull-forehead");
    ImpactOptions o = parseImpactOptions(sc);
    EXPECT_EQ(o.force_limit_N, 130);
    EXPECT_EQ(o.quasi_static_limit_N, 130);
    ImpactResult r = analyseImpact(sc.robot, sc.state, o);
    EXPECT_NEAR(r.peak_force_N, peak, 1e-3 * peak);
    EXPECT_EQ(r.quasi_static_limit_N, 130);
    EXPECT_EQ(r.pass, peak <= 130) << V;
  }
  // a person: transient contact with the skull is still refused
  Scenario sc = singleLink(5, 1, 800, 100, "hybrid", impactBlock(0.5, 50, 0.5, "instant"));
  sc.blocks["impact"]["force_limit"] = "iso15066:skull-forehead";
  EXPECT_THROW(parseImpactOptions(sc), InputError);
}

TEST(Impact, FirstPeakAtTouchWhenTheDampingJumpIsTheFirstMaximum) {
  // Review of issue 14, finding 8. Closed form of the reduced-mass oscillator: F(0) = c v and
  // dF/dt(0) = k v + c s''(0) = v (k - c^2 / mu), so the first local maximum is the damping jump at
  // t = 0 exactly when c^2 > k mu. Seed 000 link 3, instant release, k = 800, c = 100:
  // at 0.5 m mu = 5.882 kg, k mu = 4706 < c^2 = 1e4: at touch (50 N at t = 0);
  // at 0.3 m mu = 13.51 kg, k mu = 10811 > 1e4: a later peak (50.14 N at 9.75 ms).
  Scenario base = loadConfig(kSrc + "/configs/robots/seed000-planar3-fixed.json");
  for (double l : {0.5, 0.3}) {
    Scenario sc = base;
    sc.blocks["impact"] = impactBlock(l, 50, 0.5, "instant");
    sc.blocks["impact"]["contact"]["link"] = "link3";
    ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    const double me = (5.0 / 3) / (l * l), mu = 50 * me / (50 + me);
    EXPECT_EQ(r.first_peak_at_touch, 100.0 * 100.0 > 800 * mu) << l;
    if (r.first_peak_at_touch)
      EXPECT_EQ(r.time_of_first_peak_s, 0.0);
    else
      EXPECT_GT(r.time_of_first_peak_s, 0.0);
    EXPECT_EQ(toJson(r)["first_peak_at_touch"], r.first_peak_at_touch);
  }
  // Hunt-Crossley has no jump at touch: F(0) = 0
  Scenario sc = singleLink(5, 1, 800, 0, "passive", impactBlock(0.5, 50, 0.5, "rigid"));
  sc.blocks["impact"]["law"] = "hunt-crossley";
  sc.blocks["impact"]["hc_stiffness"] = 2e5;
  sc.blocks["impact"]["hc_damping"] = 0.5;
  EXPECT_FALSE(analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)).first_peak_at_touch);
}

TEST(Impact, HybridHitReportsTheEnergyAtTouchWithTheHeldArm) {
  // Issue 14 item 6. Seed 000 link 3 at 0.5 m, 0.045 s release. At touch the clutch is closed: the arm
  // does not yield (unbounded m_e), so mu = m_H = 50 kg and E = 50 * 0.5^2 / 2 = 6.25 J. After the
  // release link 3 swings about j3: m_e = I / l^2 = (5 / 3) / 0.25 = 6.667 kg, mu = 5.882 kg,
  // E = 0.7353 J (the number main reported as energy_J for the whole hit).
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json");
  ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  EXPECT_FALSE(r.effective_mass_at_touch_kg.has_value());
  EXPECT_NEAR(*r.reduced_mass_at_touch_kg, 50, 1e-12);
  EXPECT_NEAR(*r.energy_at_touch_J, 6.25, 1e-12);
  const double me = (5.0 / 3) / 0.25, mu = 50 * me / (50 + me);
  EXPECT_NEAR(*r.effective_mass_after_release_kg, me, 1e-9 * me);
  EXPECT_NEAR(*r.energy_after_release_J, 0.5 * mu * 0.25, 1e-9);
  OJson j = toJson(r);
  EXPECT_EQ(j["effective_mass_at_touch_kg"], "held: the arm does not yield");
  EXPECT_EQ(j["energy_at_touch_J"], 6.25);
  EXPECT_FALSE(j.contains("energy_J"));
  // the CSV row says the same in the same column
  auto h = csvHeader(r);
  auto c = csvRow(r);
  const size_t k = static_cast<size_t>(std::find(h.begin(), h.end(), "effective_mass_at_touch_kg") - h.begin());
  ASSERT_LT(k, c.size());
  EXPECT_EQ(c[k].text, "held: the arm does not yield");
}
