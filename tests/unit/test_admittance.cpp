// admittance (seed 003 sec. 3): closed forms of the constant admittance and the z support, the fuzzy
// table at its grid points, eq. 6, the inverse problem, Table 3's ordering.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "hstool/analyses/admittance.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {
const std::string kSrc = HSTOOL_SOURCE_DIR;
AdmittanceInput stepInput(const Eigen::Vector3d& F, double D, double T) {
  AdmittanceInput in;
  for (long k = 0; k <= static_cast<long>(std::llround(D / T)); ++k) {
    in.t.push_back(k * T);
    in.value.push_back(F);
  }
  return in;
}
}  // namespace

TEST(Admittance, ConstantAdmittanceStepIsTheFirstOrderClosedForm) {
  // closed form of M v' + C v = F from rest: v(t) = F/C (1 - exp(-t C / M)) (seed 003 eq. 4-5)
  AdmittanceParams p;
  for (double F : {10.0, -4.0}) {
    AdmittanceMethodResult r = runAdmittance(stepInput({F, 0.5 * F, 0}, 5, p.T_s), AdmittanceMethod::I, p, nullptr);
    const double C = 50, M = 1.25 * 50;
    double worst = 0;
    for (size_t k = 0; k < r.series.t.size(); ++k) {
      const double t = r.series.t[k];
      worst = std::max(worst, std::abs(r.series.v[k].x() - F / C * (1 - std::exp(-t * C / M))));
      worst = std::max(worst, std::abs(r.series.v[k].y() - 0.5 * F / C * (1 - std::exp(-t * C / M))));
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_NEAR(r.C_min, 50, 1e-12);
    EXPECT_NEAR(r.M_max, 62.5, 1e-12);
  }
}

TEST(Admittance, ZAxisSupportIsTheSecondOrderClosedForm) {
  // M z'' + B z' + K z = F_z (eq. 24; 500, 500, 1500): underdamped, zeta = B / (2 sqrt(K M)) = 0.2887,
  // z(t) = F/K (1 - e^(-zeta w t) (cos(wd t) + zeta / sqrt(1 - zeta^2) sin(wd t)))
  AdmittanceParams p;
  AdmittanceMethodResult r = runAdmittance(stepInput({0, 0, 30}, 8, p.T_s), AdmittanceMethod::I, p, nullptr);
  const double w = std::sqrt(1500.0 / 500), z = 500 / (2 * std::sqrt(1500.0 * 500)), wd = w * std::sqrt(1 - z * z);
  double worst = 0;
  for (size_t k = 0; k < r.series.t.size(); ++k) {
    const double t = r.series.t[k];
    const double vz = 30.0 / 1500 * std::exp(-z * w * t) * (w / std::sqrt(1 - z * z)) * std::sin(wd * t);  // d/dt of z(t)
    worst = std::max(worst, std::abs(r.series.v[k].z() - vz));
  }
  EXPECT_LT(worst, 1e-9);
  const double zt = 30.0 / 1500 * (1 - std::exp(-z * w * 8) * (std::cos(wd * 8) + z / std::sqrt(1 - z * z) * std::sin(wd * 8)));
  EXPECT_NEAR(r.series.z_final, zt, 1e-9);
  EXPECT_NEAR(r.series.z_final, 0.02, 2e-3);  // F / K = 2 cm: "the displacement ... 1.7 cm" for ~30 N (sec. 5.4)
}

class FuzzyRow : public ::testing::TestWithParam<int> {};
TEST_P(FuzzyRow, GridPointsGiveTableOnesClass) {
  // seed 003 Table 1 (row v_h, column F_h) with VS..VB at 30, 40, 50, 60, 70 N s/m: at the grid
  // points (peaks 3 N and 0.04 m/s apart) exactly one rule fires fully.
  static const char* rows[7][7] = {{"VS", "VS", "S", "M", "B", "VB", "VB"}, {"VS", "S", "S", "M", "B", "VB", "VB"},
                                   {"S", "S", "M", "B", "VB", "B", "B"},    {"M", "M", "B", "VB", "B", "M", "M"},
                                   {"B", "B", "VB", "B", "M", "S", "S"},    {"VB", "VB", "B", "M", "S", "S", "VS"},
                                   {"VB", "VB", "B", "M", "S", "VS", "VS"}};
  auto value = [](const std::string& c) { return c == "VS" ? 30.0 : c == "S" ? 40.0 : c == "M" ? 50.0 : c == "B" ? 60.0 : 70.0; };
  FuzzyDamping f;
  const int i = GetParam();
  for (int j = 0; j < 7; ++j) {
    const double v = (i - 3) * 0.04, F = (j - 3) * 3.0;
    EXPECT_NEAR(f(v, F), value(rows[i][j]), 1e-12) << "v " << v << " F " << F;
    EXPECT_STREQ(fuzzyClassName(kFuzzyRuleTable[static_cast<size_t>(i)][static_cast<size_t>(j)]), rows[i][j]);
  }
}
INSTANTIATE_TEST_SUITE_P(Table1, FuzzyRow, ::testing::Range(0, 7));

TEST(Admittance, FuzzyBetweenGridPointsIsTheCentroidOfTheFiringRules) {
  // hand calculation: v = 0.02 (ZO 0.5, PS 0.5), F = 0: rules (ZO, ZO) -> VB 0.5, (PS, ZO) -> B 0.5;
  // centroid (0.5 * 70 + 0.5 * 60) / 1 = 65 N s/m. Outside the domain the shoulders hold: v = 1, F = 100 -> VS.
  FuzzyDamping f;
  EXPECT_NEAR(f(0.02, 0), 65, 1e-12);
  EXPECT_NEAR(f(1, 100), 30, 1e-12);
  EXPECT_NEAR(f(-1, 100), 70, 1e-12);
}

TEST(Admittance, VirtualMassOfEquationSix) {
  // eq. 6 by hand with beta 1.25, epsilon 0.2, mu 0.1, C0 50: C = 30 -> 37.5; C = 50 -> 62.5 (continuous);
  // C = 70 -> 1.25 (1 - 0.2 (1 - e^-2)) 70 = 72.36837 kg
  AdmittanceParams p;
  EXPECT_NEAR(virtualMass(30, p), 37.5, 1e-12);
  EXPECT_NEAR(virtualMass(50, p), 62.5, 1e-12);
  EXPECT_NEAR(virtualMass(50 + 1e-9, p), 62.5, 1e-6);
  EXPECT_NEAR(virtualMass(70, p), 1.25 * (1 - 0.2 * (1 - std::exp(-2.0))) * 70, 1e-12);
  EXPECT_NEAR(virtualMass(70, p), 72.36837, 1e-5);
}

TEST(Admittance, InverseProblemRecoversTheForceOfAForwardRun) {
  // forward: a sine force -> v(t); inverse: that v(t) -> the force again (methods I and III)
  AdmittanceParams p;
  AdmittanceInput in;
  for (long k = 0; k <= 2000; ++k) {
    const double t = k * p.T_s;
    in.t.push_back(t);
    in.value.push_back(Eigen::Vector3d(8 * std::sin(2 * M_PI * t / 2), 5 * std::sin(2 * M_PI * t / 1.3), 0));
  }
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json");
  const FeedForwardModel ff = feedForwardModel(sc.robot, sc.state);
  for (auto m : {AdmittanceMethod::I, AdmittanceMethod::III}) {
    AdmittanceMethodResult fw = runAdmittance(in, m, p, &ff);
    AdmittanceInput inv;
    inv.inverse = true;
    inv.t = fw.series.t;
    inv.value = fw.series.v;
    AdmittanceMethodResult bw = runAdmittance(inv, m, p, &ff);
    double worst = 0;
    for (size_t k = 0; k + 1 < bw.series.t.size(); ++k) worst = std::max(worst, (bw.series.F[k] - fw.series.F[k]).norm());
    EXPECT_LT(worst, 1e-6) << toString(m);
    EXPECT_LT(bw.max_inverse_residual_m_s, 1e-9) << toString(m);
  }
  // Method IV: the feed-forward passes force to velocity within one period, so the exact inverse is
  // unstable (it oscillates to hundreds of N); it is refused with that reason
  AdmittanceInput inv;
  inv.inverse = true;
  inv.t = in.t;
  inv.value.assign(in.t.size(), Eigen::Vector3d(0.1, 0, 0));
  EXPECT_THROW(runAdmittance(inv, AdmittanceMethod::IV, p, &ff), AnalysisError);
}

TEST(Admittance, WalkReproducesTableThreesOrdering) {
  // seed 003 Table 3: less force for a similar speed from Method I to IV (max 25.70 > 23.88 > 22.14 > 20.85 N)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json");
  AdmittanceResult r = analyseAdmittance(sc.robot, sc.state, parseAdmittanceOptions(sc));
  ASSERT_EQ(r.methods.size(), 4u);
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_LT(r.methods[i].max_force_N, r.methods[i - 1].max_force_N) << toString(r.methods[i].method);
    EXPECT_LT(r.methods[i].mean_force_N, r.methods[i - 1].mean_force_N) << toString(r.methods[i].method);
    EXPECT_NEAR(r.methods[i].mean_speed_m_s, r.methods[0].mean_speed_m_s, 0.1 * r.methods[0].mean_speed_m_s);
  }
  EXPECT_GT(r.methods[3].max_feedforward_m_s, 0);
}

TEST(Admittance, BadCsvRowNamesFileAndLine) {
  const std::string path = ::testing::TempDir() + "admittance-bad.csv";
  writeText("t_s,Fx_N,Fy_N,Fz_N\n0,1,2,3\n0.1,1,abc,3\n", path);
  try {
    readAdmittanceCsv(path, false);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": line 3:"), std::string::npos) << e.what();  // the one CSV reader's form
    EXPECT_NE(std::string(e.what()).find("Fy_N"), std::string::npos) << e.what();
  }
  writeText("t_s,Fx_N\n0,1\n0,2\n", path);
  EXPECT_THROW(readAdmittanceCsv(path, false), InputError);  // time does not increase
}

// ---- limits (issue 15; docs/formats.md "Limits"): counts compared as doubles, refused before any work

TEST(Admittance, DurationOverflowingEveryIntegerIsRefusedAtItsPath) {
  // 1e17 s / 0.002 s = 5e19 control periods: above LLONG_MAX (9.2e18), so llround overflowed to a
  // negative count that slipped past the old 2e6 cap and left an empty input (a crash later)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json", {{"admittance.input.duration_s", "1e17"}});
  try {
    parseAdmittanceOptions(sc);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/admittance/input/duration_s") << e.what();
    EXPECT_NE(std::string(e.what()).find("5e+19 control periods"), std::string::npos) << e.what();
  }
  // 2000 s at 500 Hz is exactly the limit (1e6 periods; the division rounds above it): accepted
  Scenario ok = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json", {{"admittance.input.duration_s", "2000"}});
  EXPECT_EQ(parseAdmittanceOptions(ok).input.t.size(), 1000001u);
}

TEST(Admittance, ForceCsvSpanningMoreThanTheLimitIsRefusedBeforeAnyPeriodRuns) {
  // two rows, t = 0 and 1e9 s: 1e9 / 0.002 = 5e11 control periods (the series grew until bad_alloc)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json");
  const std::string path = ::testing::TempDir() + "admittance-long.csv";
  writeText("t_s,Fx_N,Fy_N,Fz_N\n0,1,0,0\n1e9,1,0,0\n", path);
  try {
    parseAdmittanceOptions(sc, path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("t_s spans 1e+09 s = 5e+11 control periods"), std::string::npos) << e.what();
  }
  // the library refuses it too: 2001 s / 0.002 s = 1000500 periods > 1e6 (an AnalysisError, not a run)
  AdmittanceParams p;
  AdmittanceInput in;
  in.t = {0, 2001};
  in.value = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_THROW(runAdmittance(in, AdmittanceMethod::I, p, nullptr), AnalysisError);
  // an empty input is an AnalysisError, not an out-of-range read
  EXPECT_THROW(runAdmittance(AdmittanceInput{}, AdmittanceMethod::I, p, nullptr), AnalysisError);
}

TEST(Admittance, SeriesCsvInPiecesEqualsOneTable) {
  // the series is written in pieces of 4096 rows: the pieces joined are the one-table CSV (built here
  // independently with toCsvText over every row)
  AdmittanceParams p;
  AdmittanceResult r;
  r.methods.push_back(runAdmittance(stepInput({3, 1, 2}, 10, p.T_s), AdmittanceMethod::I, p, nullptr));   // 5001 rows
  r.methods.push_back(runAdmittance(stepInput({3, 1, 2}, 10, p.T_s), AdmittanceMethod::II, p, nullptr));  // 10002 in all
  Table t;
  t.header = {"method",      "t_s",         "Fx_N",  "Fy_N",  "Fz_N",      "vx_m_s",    "vy_m_s",   "vz_m_s",
              "Cx_Ns_per_m", "Cy_Ns_per_m", "Mx_kg", "My_kg", "dvf_x_m_s", "dvf_y_m_s", "dvf_z_m_s"};
  for (const auto& m : r.methods)
    for (size_t k = 0; k < m.series.t.size(); ++k) {
      const auto& s = m.series;
      t.rows.push_back({toString(m.method), s.t[k], s.F[k].x(), s.F[k].y(), s.F[k].z(), s.v[k].x(), s.v[k].y(), s.v[k].z(), s.C[k].x(),
                        s.C[k].y(), s.M[k].x(), s.M[k].y(), s.dvf[k].x(), s.dvf[k].y(), s.dvf[k].z()});
    }
  EXPECT_EQ(t.rows.size(), 10002u);
  EXPECT_EQ(seriesCsv(r), toCsvText(t));
  const std::string path = ::testing::TempDir() + "admittance-series.csv";
  writeSeriesCsv(r, path);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), toCsvText(t));
}

TEST(Admittance, HugeParametersAreRefusedOrComputedNotNaN) {
  // Table 1 at v = 0 (ZO), F = 0 (ZO) is class VB = C_max; at v = 0.04 m/s (PS), F = 0 it is B, 3/4 of
  // the way from C_min to C_max. With C_max = 1e308 the old (C_max - C_min) * 4 / 4 overflowed to a NaN.
  FuzzyDamping f;
  f.C_max_Ns_per_m = 1e308;
  EXPECT_EQ(f(0, 0), 1e308);
  EXPECT_NEAR(f(0.04, 0) / (30 + (1e308 - 30) * 0.75), 1, 1e-15);
  const std::string sc = kSrc + "/configs/scenarios/ur3e-scout-admittance.json";
  auto pointer = [&](std::vector<Override> ov) {
    try {
      parseAdmittanceOptions(loadConfig(sc, ov));
    } catch (const InputError& e) {
      return e.pointer();
    }
    return std::string("(no error)");
  };
  // eq. 6: M = beta C reaches 1e308 * 70 = inf kg
  EXPECT_EQ(pointer({{"admittance.params.beta", "1e308"}}), "/admittance/params/beta");
  // a walk whose hand velocity overflows: vy = vx A 2 pi / lambda = 1e308 * 10 * pi = inf
  EXPECT_EQ(pointer({{"admittance.input.speed_m_s", "1e308"}, {"admittance.input.amplitude_m", "10"}}), "/admittance/input");
  // the force of a step input above 1e6 N
  try {
    parseAdmittanceOptions(loadConfig(kSrc + "/tests/cli/data/admittance-step.json", {{"admittance.input.force_N.0", "1e17"}}));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/admittance/input/force_N");
  }
  // each method once (a list of 10000 "I" ran it 10000 times)
  EXPECT_EQ(pointer({{"admittance.methods", "[\"I\", \"I\"]"}}), "/admittance/methods/1");
}

namespace {
// the UR3e on the SCOUT at the admittance scenario's q (seed 003's optimized q_m2)
Scenario scoutAtQ2() { return loadConfig(kSrc + "/configs/scenarios/ur3e-scout-admittance.json"); }

// the UR3e flange in its arm base frame from the published standard DH table (shared/reference/robots.md),
// written here independently of hs-tool: A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
Eigen::Vector3d ur3eFlange(const Eigen::VectorXd& q) {
  const double a[6] = {0, -0.24355, -0.2132, 0, 0, 0}, d[6] = {0.15185, 0, 0, 0.13105, 0.08535, 0.0921},
               al[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    double c = std::cos(q[i]), s = std::sin(q[i]), ca = std::cos(al[i]), sa = std::sin(al[i]);
    Eigen::Matrix4d A;
    A << c, -s * ca, s * sa, a[i] * c, s, c * ca, -c * sa, a[i] * s, 0, sa, ca, d[i], 0, 0, 0, 1;
    T = T * A;
  }
  return T.block<3, 1>(0, 3);
}
}  // namespace

TEST(Admittance, VelocitySplitForwardForceDrivesThePlatformAtTheHandSpeed) {
  // seed 003 eq. 47-48: the horizontal tool velocity goes to the platform. The tool sits d ahead of the
  // axle midpoint (base frame), so v_tool = v e_x + omega e_z x d (eq. 2): Jh0 = [[1, -d_y], [0, d_x]] (hand),
  // and a forward velocity needs omega = 0, v = the tool's speed: the base moves as the constant
  // admittance's closed form x(t) = F/C (t - M/C (1 - exp(-t C / M))) (eq. 4-5)
  Scenario sc = scoutAtQ2();
  PlatformSplitModel s = platformSplitModel(sc.robot, sc.state);
  const Eigen::Vector2d d = s.tool_offset_m;
  // the tool: the mount 0.3212 m ahead of the axle midpoint (ur3e-scout.json, Table 2) + the DH flange
  const Eigen::Vector3d flange = ur3eFlange(sc.state.q);
  EXPECT_NEAR(d.x(), 0.3212 + flange.x(), 1e-9);
  EXPECT_NEAR(d.y(), flange.y(), 1e-9);
  Eigen::Matrix2d hand;
  hand << 1, -d.y(), 0, d.x();
  EXPECT_LT((s.Jh0 - hand).norm(), 1e-12);
  AdmittanceParams p;
  const double F = 10, D = 5, C = 50, M = 62.5;
  AdmittanceMethodResult r = runAdmittance(stepInput({F, 0, 0}, D, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  ASSERT_TRUE(r.platform);
  const double xD = F / C * (D - M / C * (1 - std::exp(-D * C / M)));
  EXPECT_NEAR(r.platform->final_x_m, xD, 1e-6);
  EXPECT_NEAR(r.platform->final_y_m, 0, 1e-12);
  EXPECT_NEAR(r.platform->final_yaw_rad, 0, 1e-12);
  EXPECT_NEAR(r.platform->max_yaw_rate_rad_s, 0, 1e-12);
  // platform speed = the hand's: over the last period the trapezoid of the exact samples (eq. 4-5's step)
  auto v = [&](double t) { return F / C * (1 - std::exp(-t * C / M)); };
  EXPECT_NEAR(r.platform->max_forward_speed_m_s, 0.5 * (v(D - p.T_s) + v(D)), 1e-9);
  EXPECT_NEAR(r.platform->distance_m, xD, 1e-6);
  EXPECT_LT(r.platform->max_tool_tracking_error_m, 1e-9);
  // the series: a base pose and command per sample, the last pose the summary's
  ASSERT_EQ(r.series.base_pose.size(), r.series.t.size());
  ASSERT_EQ(r.series.base_cmd.size(), r.series.t.size());
  EXPECT_EQ(r.series.base_pose.back().x(), r.platform->final_x_m);
  EXPECT_NEAR(r.series.base_cmd[r.series.t.size() - 2].x(), r.platform->max_forward_speed_m_s, 1e-15);  // speed rises to the end
}

TEST(Admittance, VelocitySplitSidewaysForceTurnsTheNonholonomicPlatform) {
  // a lateral hand velocity: the no-slip base cannot move sideways, so it turns: at yaw 0,
  // omega = v_y / d_x and v = v_y d_y / d_x (the hand inverse of Jh0); the tool still follows the
  // commanded path (its position equals the start + the integrated admittance velocity)
  Scenario sc = scoutAtQ2();
  PlatformSplitModel s = platformSplitModel(sc.robot, sc.state);
  AdmittanceParams p;
  AdmittanceInput short_in = stepInput({0, 5, 0}, p.T_s, p.T_s);  // one control period
  AdmittanceMethodResult r0 = runAdmittance(short_in, AdmittanceMethod::I, p, nullptr, &s);
  const double vy1 = 5.0 / 50 * (1 - std::exp(-p.T_s * 50 / 62.5));  // the velocity after one period (eq. 4-5)
  // the first period's commanded displacement is the trapezoid 0.5 T vy1, over T: 0.5 vy1
  EXPECT_NEAR(r0.platform->max_yaw_rate_rad_s, 0.5 * vy1 / s.tool_offset_m.x(), 1e-12);
  EXPECT_NEAR(r0.platform->max_forward_speed_m_s, std::max(0.0, 0.5 * vy1 * s.tool_offset_m.y() / s.tool_offset_m.x()), 1e-12);
  EXPECT_NEAR(r0.platform->min_forward_speed_m_s, std::min(0.0, 0.5 * vy1 * s.tool_offset_m.y() / s.tool_offset_m.x()), 1e-12);
  AdmittanceMethodResult r = runAdmittance(stepInput({0, 5, 0}, 5, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  EXPECT_GT(std::abs(r.platform->final_yaw_rad), 0.05);  // it turned
  // the sign (hand): a push to the left (+y) with the tool ahead of the axle (d_x > 0) needs omega = v_y / d_x > 0
  EXPECT_GT(s.tool_offset_m.x(), 0);
  EXPECT_GT(r.platform->final_yaw_rad, 0.05);
  EXPECT_LT(r.platform->max_tool_tracking_error_m, 1e-6);
}

TEST(Admittance, VelocitySplitBackwardWalkHoldsTheHeading) {
  // hs-tool's heading treatment: the exact inverse of Jh0 gives psi' = -(u_x / d_x) sin psi, unstable for
  // u_x d_x < 0 (the reviewer's backward walk turned the platform 0 -> 3.14 rad). While the tool trails the
  // axle the platform holds its heading, so a straight backward push reverses it in a straight line: the
  // constant admittance's closed form x(t) = F/C (t - M/C (1 - exp(-t C / M))) (eq. 4-5), F < 0, yaw 0
  Scenario sc = scoutAtQ2();
  PlatformSplitModel s = platformSplitModel(sc.robot, sc.state);
  AdmittanceParams p;
  const double F = -8, D = 5, C = 50, M = 62.5;
  AdmittanceMethodResult r = runAdmittance(stepInput({F, 0, 0}, D, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  ASSERT_TRUE(r.platform);
  EXPECT_NEAR(r.platform->final_x_m, F / C * (D - M / C * (1 - std::exp(-D * C / M))), 1e-6);
  EXPECT_EQ(r.platform->final_yaw_rad, 0);
  EXPECT_EQ(r.platform->max_yaw_rate_rad_s, 0);
  EXPECT_NEAR(r.platform->heading_held_s, D, 1e-9);  // every period reverses
  EXPECT_NEAR(r.platform->max_arm_lateral_offset_m, 0, 1e-12);
  EXPECT_LT(r.platform->max_tool_tracking_error_m, 1e-9);

  // the reviewer's case: 5 N to the left for 2 s, then 8 N backward to 40 s. The sideways part turns the
  // platform left (omega = v_y / d_x > 0); once the tool trails, the heading stays: it never passes
  // 90 degrees (before the fix: 3.14 rad) and stays constant over the backward part
  AdmittanceInput in;
  for (long k = 0; k <= std::llround(40 / p.T_s); ++k) {
    in.t.push_back(k * p.T_s);
    in.value.push_back(k * p.T_s < 2 ? Eigen::Vector3d(0, 5, 0) : Eigen::Vector3d(-8, 0, 0));
  }
  AdmittanceMethodResult b = runAdmittance(in, AdmittanceMethod::I, p, nullptr, &s);
  EXPECT_GT(b.platform->final_yaw_rad, 0);
  EXPECT_LT(b.platform->final_yaw_rad, M_PI / 2);
  const auto& pose = b.series.base_pose;
  EXPECT_EQ(pose[pose.size() / 2].z(), pose.back().z());  // held from 20 s to 40 s
  EXPECT_LT(b.platform->max_tool_tracking_error_m, 1e-6);
  EXPECT_GT(b.platform->heading_held_s, 30);
}

TEST(Admittance, VelocitySplitToolBehindTheAxleWalksForwardWithoutTurning) {
  // the mirror case: a tool 0.6 m behind the axle midpoint (Jh0 = [[1, 0], [0, -0.6]], hand) pushed
  // forward trails the axle: the heading is held (the exact inverse turned the platform to -3.48 rad),
  // and the base moves as the closed form of eq. 4-5
  PlatformSplitModel s;
  s.Jh0 << 1, 0, 0, -0.6;
  s.tool_offset_m = Eigen::Vector2d(-0.6, 0);
  s.arm_per_vz = Eigen::VectorXd::Zero(6);
  s.speed_limit_m_s = 1.5;
  s.yaw_rate_limit_rad_s = 0.5;
  AdmittanceParams p;
  const double F = 8, D = 5, C = 50, M = 62.5;
  AdmittanceMethodResult r = runAdmittance(stepInput({F, 0, 0}, D, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  EXPECT_NEAR(r.platform->final_x_m, F / C * (D - M / C * (1 - std::exp(-D * C / M))), 1e-6);
  EXPECT_EQ(r.platform->final_yaw_rad, 0);
  EXPECT_LT(r.platform->max_tool_tracking_error_m, 1e-9);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Admittance, VelocitySplitRefusesAToolNearTheAxleLineOrNoToolAtParseTime) {
  // omega = v_lateral / d_x (the hand inverse of Jh0 = [[1, -d_y], [0, d_x]]): d_x = -5.5e-6 m gave
  // 6.9e8 rad/s. Shifting the arm's mount by -d_x along the base x puts the tool on the axle line
  // (d_x = 0), by -(d_x - 0.01) 1 cm ahead of it: both below the 5 cm bound, exit 3 naming the key
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-assisted-walk.json");
  const double dx = platformSplitModel(sc.robot, sc.state).tool_offset_m.x();
  auto refused = [&](double shift, const std::string& what) {
    Scenario c = sc;
    c.robot.joints[0].origin.p.x() += shift;
    try {
      parseAdmittanceOptions(c);
    } catch (const InputError& e) {
      EXPECT_EQ(e.pointer(), "/admittance/velocity_split");
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(refused(-dx, "axle line"));
  EXPECT_TRUE(refused(-dx + 0.01, "axle line"));
  EXPECT_FALSE(refused(-dx + 0.06, "axle line"));
  EXPECT_FALSE(refused(-dx - 0.06, "axle line"));  // 6 cm behind: accepted (the heading is held while it trails)
  Scenario none = sc;
  none.robot.tool.reset();
  try {
    parseAdmittanceOptions(none);
    ADD_FAILURE() << "no tool accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/admittance/velocity_split");
    EXPECT_NE(std::string(e.what()).find("/tool"), std::string::npos) << e.what();
  }
}

TEST(Admittance, VelocitySplitSaysWhenTheBaseLimitsAreNotGiven) {
  PlatformSplitModel s;
  s.Jh0 << 1, 0, 0, 0.5;  // a tool 0.5 m ahead of the axle
  s.tool_offset_m = Eigen::Vector2d(0.5, 0);
  s.arm_per_vz = Eigen::VectorXd::Zero(6);
  AdmittanceParams p;
  AdmittanceMethodResult r = runAdmittance(stepInput({8, 0, 0}, 1, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("limits not given (speed, yaw_rate): unchecked"), std::string::npos) << r.warnings[0];
}

TEST(Admittance, VelocitySplitVerticalForceDeflectsTheSupportByFOverK) {
  // the vertical share: the z support M z'' + B z' + K z = F_z settles at F / K (eq. 24-25: 30 N / 1500 N/m
  // = 2 cm; seed 003 sec. 5.4 measures about 1.7 cm under about 30 N); the platform does not move, and the
  // arm's joint rates per unit vertical speed raise the tool straight up (forward kinematics, finite step)
  Scenario sc = scoutAtQ2();
  PlatformSplitModel s = platformSplitModel(sc.robot, sc.state);
  AdmittanceParams p;
  AdmittanceMethodResult r = runAdmittance(stepInput({0, 0, 30}, 30, p.T_s), AdmittanceMethod::I, p, nullptr, &s);
  EXPECT_NEAR(r.series.z_final, 30.0 / 1500, 1e-6);  // e^(-zeta w 30 s) = e^(-15): settled
  EXPECT_NEAR(r.platform->final_z_deflection_m, 30.0 / 1500, 1e-6);
  EXPECT_NEAR(r.platform->distance_m, 0, 1e-12);
  EXPECT_NEAR(r.platform->max_arm_joint_speed_rad_s, s.arm_per_vz.cwiseAbs().maxCoeff() * r.max_z_speed_m_s, 1e-12);
  Multibody mb(sc.robot);
  RobotState a = sc.state, b = sc.state;
  const double h = 1e-6;
  a.q += h * s.arm_per_vz;
  b.q -= h * s.arm_per_vz;
  mb.setState(a);
  Eigen::Vector3d pa = mb.pointInWorld(sc.robot.tool->link, sc.robot.tool->offset.p);
  Eigen::Matrix3d Ra = mb.linkRotation(sc.robot.tool->link);
  mb.setState(b);
  Eigen::Vector3d dp = (pa - mb.pointInWorld(sc.robot.tool->link, sc.robot.tool->offset.p)) / (2 * h);
  EXPECT_NEAR(dp.z(), 1, 1e-6);
  EXPECT_NEAR(dp.head<2>().norm(), 0, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(Ra * mb.linkRotation(sc.robot.tool->link).transpose()).angle() / (2 * h), 0, 1e-6);
  EXPECT_TRUE(s.arm_warning.empty());  // q2 is far from the UR3e's singularities: J_arm J_arm^+ e_z = e_z
}

TEST(Admittance, VelocitySplitIsOffByDefaultAndNeedsADiffDriveBase) {
  Scenario sc = scoutAtQ2();
  EXPECT_FALSE(parseAdmittanceOptions(sc).velocity_split);
  Scenario fixed = loadConfig(kSrc + "/configs/robots/ur3e.json");
  EXPECT_THROW(platformSplitModel(fixed.robot, fixed.state), AnalysisError);
}

TEST(Admittance, AssistedWalkLeanSettlesAtTheLoadOverTheParallelStiffnesses) {
  // the shipped assisted walk: a 30 N lean from 28 s on the z support (K_z = 1500 N/m, eq. 24-25) in
  // parallel with the person's arm (100 N/m): the deflection settles at -30 / 1600 m (hand); after 12 s
  // e^(-B t / 2M) = e^(-520 * 12 / 1000) = 0.002 of the 2.6 cm overshoot is left. The peak vertical
  // speed of that underdamped step (zeta = 520 / (2 sqrt(1600 * 500)) = 0.29, w = sqrt(1600 / 500)) is
  // F/K w / sqrt(1 - zeta^2) e^(-zeta w t*) sin(wd t*), t* = atan(sqrt(1 - zeta^2) / zeta) / wd (hand):
  // 0.0228 m/s (seed 003 sec. 5.4 measures about 0.02 m/s and 1.7 cm under about 30 N)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/ur3e-scout-assisted-walk.json");
  AdmittanceOptions o = parseAdmittanceOptions(sc);
  ASSERT_TRUE(o.velocity_split);
  o.methods = {AdmittanceMethod::I};
  AdmittanceResult r = analyseAdmittance(sc.robot, sc.state, o);
  ASSERT_TRUE(r.methods[0].platform);
  EXPECT_NEAR(r.methods[0].platform->final_z_deflection_m, -30.0 / 1600, 1e-4);
  const double K = 1600, B = 520, M = 500, w = std::sqrt(K / M), zeta = B / (2 * std::sqrt(K * M)), s1 = std::sqrt(1 - zeta * zeta);
  const double wd = w * s1, ts = std::atan(s1 / zeta) / wd;
  EXPECT_NEAR(r.methods[0].max_z_speed_m_s, 30 / K * w / s1 * std::exp(-zeta * w * ts) * std::sin(wd * ts), 2e-4);
  EXPECT_NEAR(r.methods[0].max_z_deflection_m, 30 / K * (1 + std::exp(-M_PI * zeta / s1)), 2e-4);  // the overshoot
  EXPECT_LT(r.methods[0].platform->max_tool_tracking_error_m, 1e-5);
  EXPECT_LT(r.methods[0].platform->max_yaw_rate_rad_s, 0.5235);  // within the SCOUT's yaw-rate limit: no warning
  EXPECT_TRUE(r.methods[0].warnings.empty());
}
