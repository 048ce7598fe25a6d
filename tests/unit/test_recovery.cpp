// recovery-plan: the lumped passive body (seed 000 eq. 9-10), the plan's reference, and the simulated
// recovery of seed 000 sec. 4.4 Simulation I (arm only) and sec. 4.5's experiment (base assisted).
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "hstool/analyses/recovery.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"
#include "hstool/model/json_reader.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {
const std::string kSrc = HSTOOL_SOURCE_DIR;

RobotModel planar3(const std::vector<Override>& ov = {}) { return loadRobot(kSrc + "/configs/robots/seed000-planar3-fixed.json", ov); }

LumpedBody lumpAt(const RobotModel& r, const std::vector<double>& q_deg, int passive) {
  Multibody mb(r);
  RobotState s;
  s.q = Eigen::VectorXd(static_cast<Eigen::Index>(r.dof()));
  for (size_t j = 0; j < r.dof(); ++j) s.q[static_cast<Eigen::Index>(j)] = q_deg[j] * M_PI / 180;
  s.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(r.dof()));
  mb.setState(s);
  return lumpPassiveBody(mb, passive);
}
}  // namespace

TEST(Recovery, SimulationTwoLumpedBodyMatchesThePaper) {
  // seed 000 sec. 4.4 Simulation II: links 2 and 3 of equal mass (1 m uniform rods), joint 3 blocked
  // at 90 deg, joint 2 passive: "G relative to the second joint is 0.7905m ... K = 1.0541 m".
  // Closed form (link-2 frame): G = ((0.5, 0) + (1, 0.5)) / 2 = (0.75, 0.25), |G| = sqrt(0.625);
  // I_O = 2 (m/12) + m (0.25 + 1.25) so K = (1/6 + 1.5) / (2 sqrt(0.625)) = 1.05409 m.
  RobotModel r = planar3({{"links.1.mass", "5"}});  // m2 = m3 = 5 kg (the paper's numbers need equal masses)
  for (double q2 : {20.0, 40.0}) {
    LumpedBody b = lumpAt(r, {10, q2, 90}, 1);
    EXPECT_NEAR(b.G_distance_m, std::sqrt(0.625), 1e-12);
    EXPECT_NEAR(b.G_distance_m, 0.7905, 1e-4);  // the paper's number (truncated: 0.790569)
    EXPECT_NEAR(b.K_m, (1.0 / 6 + 1.5) / (2 * std::sqrt(0.625)), 1e-12);
    EXPECT_NEAR(b.K_m, 1.0541, 1e-4);  // the paper's number
    EXPECT_NEAR(b.mass_kg, 10, 1e-12);
    EXPECT_NEAR(b.offset_rad, std::atan2(0.25, 0.75), 1e-12);  // G sits 18.43 deg off link 2's axis
    EXPECT_EQ(b.links.size(), 2u);
  }
}

TEST(Recovery, UniformRodCentreOfPercussionIsTwoThirdsOfItsLength) {
  // closed form: K = (m L^2 / 3) / (m L / 2) = 2 L / 3 (seed 000's k = 2/3 m for the 1 m link 3)
  for (double L : {0.3, 1.0, 2.5}) {
    RobotModel r = planar3({{"links.2.shape.length", std::to_string(L)}});
    LumpedBody b = lumpAt(r, {27.76, 113.24, -120.99}, 2);
    EXPECT_NEAR(b.K_m, 2 * L / 3, 1e-12) << "L = " << L;
    EXPECT_NEAR(b.G_distance_m, L / 2, 1e-12);
  }
}

TEST(Recovery, ExperimentLinkHasThePapersCentreOfPercussion) {
  // seed 000 sec. 4.5: "the free link is 0.3m and its mass is 5kg, k=0.185m"; the shipped distribution
  // (3.5 kg uniform rod + 1.5 kg at mid-length): I_O = 3.5 * 0.09 / 3 + 1.5 * 0.0225 = 0.13875 kg m^2,
  // K = 0.13875 / (5 * 0.15) = 0.185 m (hand calculation, eq. 10).
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-experiment-recovery.json");
  Multibody mb(sc.robot);
  mb.setState(sc.state);
  LumpedBody b = lumpPassiveBody(mb, 0);
  EXPECT_NEAR(b.inertia_about_joint_kg_m2, 0.13875, 1e-12);
  EXPECT_NEAR(b.K_m, 0.185, 1e-12);
  EXPECT_NEAR(b.joint_m.x(), 0, 1e-12);  // 0.872 m ahead of the base centre, base heading +y
  EXPECT_NEAR(b.joint_m.y(), 0.872, 1e-12);
}

TEST(Recovery, ReferenceIsConsistentAndEndsAtTheGoal) {
  // Each phase's reference: O' and O'' agree with central differences of O; P is fixed while the body
  // rotates; P'' is along the body's line (the flatness condition, by construction); the stop phase ends
  // at rest; the last phase ends at the goal.
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.control", "open-loop"}});
  RecoveryOptions o = parseRecoveryOptions(sc);
  o.simulate = false;
  RecoveryResult r = planRecovery(sc.robot, sc.state, o);
  ASSERT_EQ(r.phases.size(), 4u);
  EXPECT_EQ(r.phases[0].kind, RecoveryPhaseKind::Stop);
  const double K = r.body.K_m, h = 1e-4;
  for (const auto& ph : r.phases) {
    for (double f : {0.13, 0.37, 0.61, 0.89}) {
      double t = ph.start_s + f * ph.duration_s;
      RecoveryReference a = recoveryReference(r.phases, K, t - h), b = recoveryReference(r.phases, K, t),
                        c = recoveryReference(r.phases, K, t + h);
      EXPECT_NEAR(((c.O - a.O) / (2 * h) - b.Od).norm(), 0, 1e-6) << toString(ph.kind) << " t " << t;
      EXPECT_NEAR(((c.O - 2 * b.O + a.O) / (h * h) - b.Odd).norm(), 0, 2e-4) << toString(ph.kind) << " t " << t;
      EXPECT_NEAR((c.theta - a.theta) / (2 * h) - b.thetad, 0, 1e-6);
      Eigen::Vector2d tl(std::cos(b.theta), std::sin(b.theta));
      EXPECT_NEAR(tl.x() * b.Pdd.y() - tl.y() * b.Pdd.x(), 0, 1e-9);
      if (ph.kind == RecoveryPhaseKind::Rotate) {
        EXPECT_NEAR((b.P - ph.P_from).norm(), 0, 1e-12);
      }
    }
  }
  RecoveryReference end_stop = recoveryReference(r.phases, K, r.phases[0].duration_s - 1e-12);
  EXPECT_NEAR(end_stop.Od.norm(), 0, 1e-6);
  EXPECT_NEAR(end_stop.thetad, 0, 1e-9);
  RecoveryReference end = recoveryReference(r.phases, K, r.plan_time_s + 1);
  EXPECT_NEAR((end.O - r.O_target).norm(), 0, 1e-9);
  EXPECT_NEAR(std::remainder(end.theta - r.body.offset_rad - r.angle_target, 2 * M_PI), 0, 1e-9);
}

TEST(Recovery, SimulationOneArmOnlyReturnsTheToolAndFollowsTheFlatOutput) {
  // seed 000 sec. 4.4 Simulation I: the tool must return to (1.49, 1.67) m; below 1 cm (issue).
  // the nominal run only (robustness off: its perturbed runs are PerturbedRunsTurnANominalRecoveryIntoNotRecovered's)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.robustness", "false"}});
  RecoveryOptions o = parseRecoveryOptions(sc);
  RecoveryResult r = planRecovery(sc.robot, sc.state, o);
  EXPECT_EQ(r.kind, RecoveryCase::ArmOnly);
  EXPECT_NEAR(r.tool0.x(), 1.3163, 1e-3);  // the paper's pushed-off tool position
  EXPECT_NEAR(r.tool0.y(), 1.9708, 1e-3);
  EXPECT_NEAR(r.rate0, 0.47, 1e-6);
  ASSERT_TRUE(r.simulated);
  const auto& last = r.series.back();
  EXPECT_LT((last.tool - Eigen::Vector2d(1.49, 1.67)).norm(), 0.01);
  EXPECT_TRUE(r.nominal_recovered) << r.verdict;  // the robustness check is the next test's
  // De Luca & Oriolo: theta = atan2(y_P'', x_P'') (mod pi) wherever P'' != 0. Checked here from the
  // simulated positions only: P = O + K t(theta) with K = 2/3 m (closed form for the 1 m rod, not the
  // program's K), P'' by central differences of the 0.01 s samples.
  const double K = 2.0 / 3;
  int checked = 0;
  double worst = 0;
  auto P = [&](const RecoverySample& x) { return Eigen::Vector2d(x.O + K * Eigen::Vector2d(std::cos(x.angle), std::sin(x.angle))); };
  for (size_t i = 2; i + 2 < r.series.size(); ++i) {
    const auto& b = r.series[i];
    const double h = b.t - r.series[i - 1].t;
    bool uniform = h > 1e-3;
    for (size_t k = i - 2; k < i + 2; ++k) uniform = uniform && std::abs(r.series[k + 1].t - r.series[k].t - h) < 1e-9;
    if (!uniform) continue;
    // fourth-order central difference (error h^4 P^(6) / 90)
    Eigen::Vector2d Pdd =
        (-P(r.series[i + 2]) + 16 * P(r.series[i + 1]) - 30 * P(b) + 16 * P(r.series[i - 1]) - P(r.series[i - 2])) / (12 * h * h);
    if (Pdd.norm() < 0.03) continue;  // P'' ~ 0 (the rotations about a fixed P): no direction
    const double dev = std::asin(std::min(1.0, std::abs(std::cos(b.angle) * Pdd.y() - std::sin(b.angle) * Pdd.x()) / Pdd.norm()));
    worst = std::max(worst, dev);
    ++checked;
  }
  EXPECT_GT(checked, 300);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(r.max_flatness_deviation_rad, 1e-3);  // the program's own check (accelerations from Simbody)
  EXPECT_LT(r.max_angle_tracking_error_rad, 1e-3);
}

TEST(Recovery, PlanOnlyPassiveJointLimitsMatchTheSimulatedPassiveAngle) {
  // The plan-only check of the passive joint's limits along the plan measured its angle from the
  // parent link's rotation at the goal instead of the start (found in the issue-16 review), so its
  // predicted angle was off by the parent's turn. Reference: the simulated passive joint angle of
  // Simulation I, q3 = theta_link3 - (q1 + q2) + const for this planar arm (all axes +z), the constant
  // from t = 0 (independent of the plan's prediction). Limits just outside its simulated range pass
  // the plan-only check; an upper limit 0.05 rad inside it is refused.
  const std::string f = kSrc + "/configs/scenarios/seed000-simulation1-recovery.json";
  Scenario sc = loadConfig(f, {{"recovery.robustness", "false"}});  // the nominal simulated angle is the reference
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  ASSERT_TRUE(r.simulated);
  const double c = sc.state.q[2] - (r.series[0].angle - r.series[0].q_active[0] - r.series[0].q_active[1]);
  double lo = 1e9, hi = -1e9;
  for (const auto& x : r.series) {
    const double q3 = x.angle - x.q_active[0] - x.q_active[1] + c;
    lo = std::min(lo, q3);
    hi = std::max(hi, q3);
  }
  ASSERT_GT(hi - lo, 0.1);  // the passive joint does swing
  auto planOnly = [&](double lower, double upper) {
    Scenario s = loadConfig(f, {{"robot.joints.2.limits.lower", fmtNum(lower)}, {"robot.joints.2.limits.upper", fmtNum(upper)}});
    RecoveryOptions o = parseRecoveryOptions(s);
    o.simulate = false;
    planRecovery(s.robot, s.state, o);
  };
  EXPECT_NO_THROW(planOnly(lo - 0.02, hi + 0.02));
  EXPECT_THROW(planOnly(lo - 0.02, hi - 0.05), AnalysisError);
}

TEST(Recovery, ExperimentBaseAssistedEndsWithinOneCentimetreAndOneHundredthRadian) {
  // seed 000 sec. 4.5: the free link 0.1351 rad -> 0, then a 0.40 m translation (issue: 1 cm, 0.01 rad)
  Scenario sc =
      loadConfig(kSrc + "/configs/scenarios/seed000-experiment-recovery.json", {{"recovery.robustness", "false"}});  // the nominal run
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  EXPECT_EQ(r.kind, RecoveryCase::BaseAssisted);
  EXPECT_NEAR(r.angle0 - M_PI / 2, 0.1351, 1e-12);
  ASSERT_TRUE(r.simulated);
  const auto& last = r.series.back();
  EXPECT_LT((last.O - Eigen::Vector2d(0, 1.272)).norm(), 0.01);
  EXPECT_LT(std::abs(last.angle - M_PI / 2), 0.01);
  EXPECT_GT(last.base_y, 0.35);  // the base carried the joint forward (0.40 m)
  // the base kept its nonholonomic constraint: its sideways velocity, from position differences, ~ 0
  double worst = 0;
  for (size_t i = 1; i < r.series.size(); ++i) {
    const auto &a = r.series[i - 1], &b = r.series[i];
    const double h = b.t - a.t;
    if (h < 1e-3) continue;
    const double yaw = 0.5 * (a.base_yaw + b.base_yaw);
    const double lateral = (-(b.base_x - a.base_x) * std::sin(yaw) + (b.base_y - a.base_y) * std::cos(yaw)) / h;
    worst = std::max(worst, std::abs(lateral));
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(Recovery, InfeasibleAndBadInputsSayWhy) {
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json");
  // a hit on link 2 of the fixed-base arm: one active joint left, no base to help (eq. 19)
  {
    Scenario s2 = loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.collision_link", "link2"}});
    RecoveryOptions o = parseRecoveryOptions(s2);
    try {
      planRecovery(s2.robot, s2.state, o);
      FAIL() << "expected infeasible";
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find("fewer than 2 planar degrees of freedom"), std::string::npos) << e.what();
    }
  }
  // a target out of the arm's reach (the arm spans 3.5 m)
  {
    Json doc = readJsonFile(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json");
    doc["robot"] = kSrc + "/configs/robots/seed000-planar3-fixed.json";
    doc["recovery"]["target"] = Json::parse("{\"tool\": [4, 3]}");
    const std::string tmp = ::testing::TempDir() + "recovery-unreachable.json";
    writeText(doc.dump(), tmp);
    Scenario s3 = loadConfig(tmp);
    try {
      planRecovery(s3.robot, s3.state, parseRecoveryOptions(s3));
      FAIL() << "expected infeasible";
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find("out of reach"), std::string::npos) << e.what();
    }
  }
  // a passive joint that is not hybrid; a plan time <= 0
  EXPECT_THROW(
      parseRecoveryOptions(loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"robot.joints.2.mode", "active"}})),
      InputError);
  EXPECT_THROW(
      parseRecoveryOptions(loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.times_s.rotate", "0"}})),
      InputError);
  EXPECT_THROW(
      parseRecoveryOptions(loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.times_s.stop", "-1"}})),
      InputError);
}

TEST(Recovery, HeldTorquesAtTheStartBalanceTheSpinningLinksPull) {
  // t = 0 of Simulation I: joint 3 at rest, link 3 turning at 0.47 rad/s about it. The link pulls its
  // joint outward along O -> G with m a w^2 = 5 * 0.5 * 0.47^2 = 0.55225 N (the centripetal force its
  // pin supplies); joints 1 and 2 (O not accelerating at t = 0: the stop phase starts at rest) hold
  // it with tau = -J_O^T F, J_O's columns by hand: z x (O - p_j).
  Scenario sc =
      loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json", {{"recovery.robustness", "false"}});  // t = 0 only
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  const double q1 = sc.state.q[0], q12 = q1 + sc.state.q[1], th = q12 + sc.state.q[2];
  const Eigen::Vector2d p2(1.5 * std::cos(q1), 1.5 * std::sin(q1)), O = p2 + Eigen::Vector2d(std::cos(q12), std::sin(q12));
  const Eigen::Vector2d F = 5 * 0.5 * 0.47 * 0.47 * Eigen::Vector2d(std::cos(th), std::sin(th));
  auto col = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()); };
  const double tau1 = -col(O).dot(F), tau2 = -col(O - p2).dot(F);
  ASSERT_FALSE(r.series.empty());
  EXPECT_NEAR(r.series[0].tau_active[0], tau1, 1e-6);
  EXPECT_NEAR(r.series[0].tau_active[1], tau2, 1e-6);
  EXPECT_NEAR(std::hypot(tau1, tau2), std::hypot(0.3665, 0.5421), 1e-3);  // the reviewer's statics
}

TEST(Recovery, WheelsPushForwardWhileTheBaseSpeedsUp) {
  // experiment, first half of the translation (eq. 27: constant forward acceleration): the wheels'
  // torques drive the base forward, so their sum is positive (sign check of the motion forces)
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-experiment-recovery.json", {{"recovery.control", "open-loop"}});
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  int checked = 0;
  for (const auto& x : r.series) {
    if (x.phase < 0 || r.phases[static_cast<size_t>(x.phase)].kind != RecoveryPhaseKind::Translate) continue;
    const auto& ph = r.phases[static_cast<size_t>(x.phase)];
    const double f = (x.t - ph.start_s) / ph.duration_s;
    if (f < 0.1 || f > 0.4) continue;
    EXPECT_GT(x.wheel_torque_L + x.wheel_torque_R, 0) << "t " << x.t;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Recovery, TargetEqualToTheStartHolds) {
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-simulation1-recovery.json",
                           {{"qdot_deg.2", "0"}, {"recovery.target.q_deg.2", "-101"}, {"recovery.control", "open-loop"}});
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  ASSERT_EQ(r.phases.size(), 1u);
  EXPECT_EQ(r.phases[0].kind, RecoveryPhaseKind::Hold);
  EXPECT_TRUE(r.recovered);
  EXPECT_LT(r.final_tool_error_m, 1e-9);
}

// ---- issue 14 item 4: limits along the plan and the simulation; integrator failures -------------

TEST(Recovery, BaseAssistedRecoveryOverTheBaseLimitsIsInfeasible) {
  // The case (tests/cli/data/recovery-base-assisted.json): on main it said "recovered" with the
  // base at about 4 m/s and the wheels at 43 rad/s. Reference: the base's speed and wheel speeds from
  // finite differences of its simulated path (x, y, yaw every 10 ms) through the unicycle kinematics
  // written here: v = (dx cos(yaw) + dy sin(yaw)) / dt, omega = d(yaw) / dt, wheel = (v -+ omega b / 2) / r
  // (seed 000 eq. 19-20; b = 0.4 m track, r = 0.1 m wheels).
  // the open loop: the closed loop's heading posture (simulate.cpp headingError) keeps the base away
  // from the singular configurations this case is about
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/recovery-base-assisted.json", {{"recovery.control", "open-loop"}});
  const RecoveryOptions o = parseRecoveryOptions(sc);
  RobotModel unlimited = sc.robot;
  unlimited.base.limits = BaseLimits{};  // nothing given: nothing checked, and the output says so
  RecoveryResult r = planRecovery(unlimited, sc.state, o);
  ASSERT_TRUE(r.simulated);
  EXPECT_EQ(r.limits_unchecked.size(), 7u);  // j1 velocity and torque, the five base limits
  EXPECT_TRUE(r.limits_checked.empty());
  double vmax = 0, wheel_max = 0, t_over = -1;
  for (size_t i = 1; i < r.series.size(); ++i) {
    const auto &a = r.series[i - 1], &b = r.series[i];
    const double h = b.t - a.t;
    if (h < 5e-3) continue;  // phase-boundary samples
    const double yaw = 0.5 * (a.base_yaw + b.base_yaw);
    const double v = ((b.base_x - a.base_x) * std::cos(yaw) + (b.base_y - a.base_y) * std::sin(yaw)) / h;
    const double w = (b.base_yaw - a.base_yaw) / h;
    vmax = std::max(vmax, std::abs(v));
    wheel_max = std::max({wheel_max, std::abs(v - w * 0.2) / 0.1, std::abs(v + w * 0.2) / 0.1});
    if (t_over < 0 && std::abs(v) > 1.0) t_over = 0.5 * (a.t + b.t);
  }
  EXPECT_GT(vmax, 3.5);  // the 4 m/s
  EXPECT_NEAR(r.peak_base_speed_m_s, vmax, 0.02 * vmax);
  EXPECT_NEAR(r.peak_wheel_speed_rad_s, wheel_max, 0.03 * wheel_max);
  // with the robot's base.limits (1 m/s, 1 m/s^2, 1 rad/s, 10 rad/s): infeasible, naming the limit,
  // the phase and the time the finite differences put it at
  try {
    planRecovery(sc.robot, sc.state, o);
    FAIL() << "a plan at 4 m/s against a 1 m/s limit was accepted";
  } catch (const AnalysisError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("infeasible: the recovery exceeds 5 limits of", 0), 0u) << m;
    const std::string key = "the base speed exceeds base.limits.speed_m_per_s = 1 m/s first at t = ";
    const auto at = m.find(key);
    ASSERT_NE(at, std::string::npos) << m;
    EXPECT_NEAR(std::stod(m.substr(at + key.size())), t_over, 0.02);
    EXPECT_NE(m.find(" s in the stop phase (0 to 2 s) with ", at), std::string::npos) << m;
    EXPECT_NE(m.find("base.limits.wheel_speed_rad_per_s = 10 rad/s"), std::string::npos) << m;
    EXPECT_NE(m.find("base.limits.acceleration_m_per_s2 = 1 m/s^2"), std::string::npos) << m;
  }
}

TEST(Recovery, LimitsAreCheckedBetweenSamplesAndPlanOnlyDoesNotClaimThem) {
  // Review of issue 14, finding 6. (a) The first crossing of the base-speed limit must not depend on
  // the output grid: with 0.5 s samples it is found at the same instant as with 10 ms samples, and no
  // later than the crossing the finite differences of the 10 ms path put it at (the test above).
  // (b) --plan-only (simulate = false) runs no simulation, so the base's limits, which only the
  // simulation checks, are listed as unchecked, with a warning that names them.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/recovery-base-assisted.json");
  auto crossing = [&](double sample_s) {
    RecoveryOptions o = parseRecoveryOptions(sc);
    o.sample_s = sample_s;
    try {
      planRecovery(sc.robot, sc.state, o);
    } catch (const AnalysisError& e) {
      const std::string m = e.what(), key = "the base speed exceeds base.limits.speed_m_per_s = 1 m/s first at t = ";
      const auto at = m.find(key);
      if (at != std::string::npos) return std::stod(m.substr(at + key.size()));
    }
    return -1.0;
  };
  const double fine = crossing(0.01), coarse = crossing(0.5);
  ASSERT_GT(fine, 0);
  EXPECT_NEAR(coarse, fine, 0.011);  // at most one 10 ms internal step apart
  EXPECT_LT(coarse, 0.5);            // on main: the first 0.5 s sample
  RecoveryOptions po = parseRecoveryOptions(sc);
  po.simulate = false;
  RecoveryResult p = planRecovery(sc.robot, sc.state, po);
  EXPECT_FALSE(p.simulated);
  for (const auto& n : p.limits_checked)
    EXPECT_EQ(n.find("base.limits."), std::string::npos) << n << " listed as checked by a plan that ran no simulation";
  EXPECT_EQ(std::count_if(p.limits_unchecked.begin(), p.limits_unchecked.end(),
                          [](const std::string& n) { return n.rfind("base.limits.", 0) == 0; }),
            5);
  bool warned = false;
  for (const auto& w : p.warnings)
    warned = warned ||
             w.find("checked in the simulation alone, which did not run, so not checked: base.limits.speed_m_per_s") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Recovery, JointVelocityAndTorqueLimitsAreChecked) {
  // Simulation I (arm only): unlimited, j1 peaks at 0.97 rad/s and 45.2 N m. A velocity limit below
  // the plan's rate is infeasible along the plan (inverse kinematics on the 10 ms grid); a torque
  // limit below the simulated peak is infeasible in the simulation; limits above both pass.
  const std::string f = kSrc + "/configs/scenarios/seed000-simulation1-recovery.json";
  // the nominal peaks and the two refusals need no perturbed runs; the last case (the margins) keeps them
  Scenario sc = loadConfig(f, {{"recovery.robustness", "false"}});
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  ASSERT_EQ(r.peak_speed.size(), 2u);
  const double v1 = r.peak_speed[0], t1 = r.peak_torque[0];
  {
    Scenario s = loadConfig(f, {{"robot.joints.0.limits.velocity", fmtNum(0.9 * v1)}, {"recovery.robustness", "false"}});
    try {
      planRecovery(s.robot, s.state, parseRecoveryOptions(s));
      FAIL();
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find("infeasible: the planned path turns joint 'j1' at"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("phase ("), std::string::npos) << e.what();
    }
  }
  {
    Scenario s = loadConfig(f, {{"robot.joints.0.limits.torque", fmtNum(0.9 * t1)}, {"recovery.robustness", "false"}});
    try {
      planRecovery(s.robot, s.state, parseRecoveryOptions(s));
      FAIL();
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find("the torque of joint 'j1' exceeds joint 'j1' limits.torque = "), std::string::npos) << e.what();
    }
  }
  Scenario s = loadConfig(f, {{"robot.joints.0.limits.velocity", fmtNum(1.1 * v1)}, {"robot.joints.0.limits.torque", fmtNum(1.1 * t1)}});
  RecoveryResult ok = planRecovery(s.robot, s.state, parseRecoveryOptions(s));
  EXPECT_TRUE(ok.nominal_recovered);
  // the margins: the nominal peaks over the limits are 1/1.1; prescribed motion, so every perturbed
  // run has the same speeds (and its own torques)
  ASSERT_EQ(ok.limit_names.size(), 2u);
  EXPECT_NEAR(ok.limit_ratio[0], 1 / 1.1, 1e-9);
  EXPECT_NEAR(ok.limit_ratio[1], 1 / 1.1, 1e-9);
  EXPECT_EQ(ok.limits_checked.size(), 2u);
}

TEST(Recovery, AnIntegratorFailureIsAnAnalysisErrorWithoutTheLibrarysText) {
  // The case with a 5 s stop: the drivers (j1 and the base) reach a singular configuration at
  // t = 2.856 s and Simbody's integrator cannot advance. On main the raw "SimTK Exception thrown at
  // AbstractIntegratorRep.cpp:..." escaped; now: what was simulated, when, and a short reason.
  Scenario sc =
      loadConfig(kSrc + "/tests/cli/data/recovery-base-assisted.json", {{"recovery.times_s.stop", "5"}, {"recovery.control", "open-loop"}});
  RobotModel unlimited = sc.robot;
  unlimited.base.limits = BaseLimits{};
  try {
    planRecovery(unlimited, sc.state, parseRecoveryOptions(sc));
    FAIL();
  } catch (const AnalysisError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("the recovery simulation failed while simulating the stop phase (0 to 5 s) at t = 2.856 s: ", 0), 0u) << m;
    EXPECT_NE(m.find("nearly singular"), std::string::npos) << m;
    EXPECT_EQ(m.find("SimTK"), std::string::npos) << m;
    EXPECT_EQ(m.find(".cpp"), std::string::npos) << m;
  }
}

TEST(Recovery, PerturbedRunsTurnANominalRecoveryIntoNotRecovered) {
  // Issue 20: "recovered" must survive the differences between the model and the robot. Simulation I
  // is recovered on its own model (SimulationOne... above); the perturbed runs use the same plan and
  // the same controller (the nominal K, masses, gains).
  const std::string f = kSrc + "/configs/scenarios/seed000-simulation1-recovery.json";
  Scenario sc = loadConfig(f);
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  EXPECT_EQ(r.control, RecoveryControl::ClosedLoop);  // the default
  EXPECT_TRUE(r.nominal_recovered);
  EXPECT_FALSE(r.recovered);
  EXPECT_NE(r.verdict.find("passive-inertia-high"), std::string::npos) << r.verdict;
  ASSERT_EQ(r.perturbed.size(), 6u);
  double friction_error = -1;
  for (const auto& p : r.perturbed) {
    // mass and inertia scaled together leave K = I_O / (m |OG|) (eq. 10) unchanged, and the drivers'
    // motion is prescribed: the passive body moves as planned (closed form: the same equation of motion)
    if (p.name == "mass-high" || p.name == "mass-low") {
      EXPECT_TRUE(p.recovered) << p.verdict;
      EXPECT_LT(p.final_tool_error_m, 1e-6);
    }
    if (p.name == "passive-friction") friction_error = p.final_tool_error_m;
  }
  // the acceptance: Simulation I with 0.1 N m s/rad of passive-joint friction within 1 cm
  EXPECT_GE(friction_error, 0);
  EXPECT_LT(friction_error, 0.01);
  EXPECT_GT(r.worst_perturbed_tool_error_m, 0.01);
  // The friction run is what it says: the same as the scenario on a robot whose passive joint has
  // 0.1 N m s/rad of damping, checked without the robustness check.
  Scenario damped = loadConfig(f, {{"robot.joints.2.damping", "0.1"}, {"recovery.robustness", "false"}});
  RecoveryResult d = planRecovery(damped.robot, damped.state, parseRecoveryOptions(damped));
  EXPECT_TRUE(d.perturbed.empty());
  EXPECT_NEAR(friction_error, d.final_tool_error_m, 1e-9);
  // ... within 1 cm, but the tool still creeps (P's sideways velocity left by the final approach,
  // which nothing can take back at rest): "at rest" is part of the verdict (rest_speed_m_s, 1 mm/s)
  EXPECT_FALSE(d.recovered);
  EXPECT_GT(d.final_tool_speed_m_s, 0.001);
  EXPECT_NE(d.verdict.find("the tool is still moving at"), std::string::npos) << d.verdict;
  EXPECT_FALSE(d.warnings.empty());  // no robustness check ran: said
  // the check can pass: without the friction and the inertia error it is recovered
  Scenario mild = loadConfig(f, {{"recovery.robustness.inertia_error", "0"}, {"recovery.robustness.passive_friction_Nms_per_rad", "0"}});
  RecoveryResult m = planRecovery(mild.robot, mild.state, parseRecoveryOptions(mild));
  EXPECT_TRUE(m.recovered) << m.verdict;
  EXPECT_EQ(m.perturbed.size(), 3u);  // mass +-20 %, the 2 ms delay
}

TEST(Recovery, ClosedLoopRecoversWhereTheOpenLoopPlanFails) {
  // Simulation I with 0.01 N m s/rad of passive-joint friction. The open loop has no feedback on the
  // passive angle: the unmodelled torque on the free joint turns it away and the tool ends about 0.2 m
  // off. The closed loop feeds back theta and P and ends with a translation along the goal angle,
  // where P's sideways error can be steered: within 1 cm and at rest.
  const std::string f = kSrc + "/configs/scenarios/seed000-simulation1-recovery.json";
  auto with = [&](const char* control, const char* damping) {
    Scenario sc = loadConfig(f, {{"robot.joints.2.damping", damping}, {"recovery.robustness", "false"}, {"recovery.control", control}});
    return planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  };
  RecoveryResult open = with("open-loop", "0.01"), closed = with("closed-loop", "0.01");
  EXPECT_FALSE(open.recovered);
  EXPECT_GT(open.final_tool_error_m, 0.1);
  EXPECT_GT(open.final_angle_error_rad, 0.1);
  EXPECT_TRUE(closed.recovered) << closed.verdict;
  EXPECT_LT(closed.final_tool_error_m, 0.001);
  EXPECT_LT(closed.final_angle_error_rad, 1e-6);                       // the angle is fed back
  EXPECT_EQ(closed.phases.back().kind, RecoveryPhaseKind::Translate);  // the final approach along the goal angle
  // the case, 0.1 N m s/rad: the open loop ends over a metre off (the "1.21 m"); the
  // closed loop ends within 1 cm but still creeping sideways (not "at rest": not recovered)
  RecoveryResult open1 = with("open-loop", "0.1"), closed1 = with("closed-loop", "0.1");
  EXPECT_GT(open1.final_tool_error_m, 1.0);
  EXPECT_LT(closed1.final_tool_error_m, 0.01);
  EXPECT_FALSE(closed1.recovered);
  // without friction the closed loop follows the plan exactly (the model is the robot)
  Scenario nominal = loadConfig(f, {{"recovery.robustness", "false"}});
  RecoveryResult n = planRecovery(nominal.robot, nominal.state, parseRecoveryOptions(nominal));
  EXPECT_TRUE(n.recovered);
  EXPECT_LT(n.final_tool_error_m, 1e-6);
  EXPECT_LT(n.max_angle_tracking_error_rad, 1e-3);
}

TEST(Recovery, SimulationTwoBaseAssistedReturnsTheToolWithinTwentySeconds) {
  // seed 000 sec. 4.4 Simulation II: the tool from (2.5, 2.5) m back to (1.9546, 1.1671) m "within
  // 20s"; the issue: within 1 cm by 20 s. Base-assisted: joint 1 and the differential-drive base.
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-simulation2-recovery.json", {{"recovery.robustness", "false"}});
  RecoveryResult r = planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  EXPECT_EQ(r.kind, RecoveryCase::BaseAssisted);
  EXPECT_NEAR(r.tool0.x(), 2.5, 1e-6);  // the paper's initial tool position
  EXPECT_NEAR(r.tool0.y(), 2.5, 1e-6);
  EXPECT_NEAR(r.body.K_m, 1.0541, 1e-4);  // the paper's K
  EXPECT_NEAR(r.rate0, 0.5, 1e-9);
  ASSERT_TRUE(r.simulated);
  // the run ends at 14 s by the scenario's phase times (the paper's "within 20s"); what can fail is
  // where the tool is then and whether it is at rest
  EXPECT_LE(r.final_time_s, 20 + 1e-9);
  EXPECT_LT((r.series.back().tool - Eigen::Vector2d(1.9546, 1.1671)).norm(), 0.01);
  EXPECT_LT(r.final_tool_speed_m_s, 0.001);
  EXPECT_TRUE(r.recovered) << r.verdict;
  // the base keeps its no-slip constraint (eq. 20): its sideways speed, by central differences of the
  // sampled base path (independent of the program's v), stays near zero
  double worst_vlat = 0;
  for (size_t i = 1; i + 1 < r.series.size(); ++i) {
    const auto &a = r.series[i - 1], &b = r.series[i + 1], &x = r.series[i];
    const double dt = b.t - a.t;
    if (dt < 1e-6) continue;
    const double vx = (b.base_x - a.base_x) / dt, vy = (b.base_y - a.base_y) / dt;
    worst_vlat = std::max(worst_vlat, std::abs(-vx * std::sin(x.base_yaw) + vy * std::cos(x.base_yaw)));
  }
  EXPECT_LT(worst_vlat, 2e-3);
  ASSERT_TRUE(r.settle_time_s.has_value());
  EXPECT_LT(*r.settle_time_s, r.final_time_s);
}
