// Issue 17: drive inertia behind the clutch and payloads, against closed forms derived here by hand.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/impedance.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/analyses/recovery.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

// A 1-DOF link: a uniform rod of mass 3 kg and length 1 m about z, so I_O = m L^2 / 3 = 1 kg m^2;
// its drive: rotor 1e-4 kg m^2 at ratio 100, reflected n^2 I_r = 1 kg m^2.
const char* kOneLink = R"({
  "format": "hs-tool/scenario/1", "name": "one-link",
  "robot": {
    "format": "hs-tool/robot/1", "name": "one-link",
    "links": [ {"name": "l1", "mass": 3.0, "shape": {"type": "rod", "length": 1.0},
                "cover": {"thickness": 0.2, "stiffness": 800, "damping": 0}} ],
    "joints": [ {"name": "j1", "parent": "base", "child": "l1", "mode": "hybrid", "clutch": {"release_time": 0.02},
                 "drive": {"rotor_inertia": 1e-4, "gear_ratio": 100, "source": "test value"}} ]
  },
  "q": [0],
  "impact": {"contact": {"link": "l1", "distance": 0.5}, "human": {"mass": 50, "speed": 0.5},
             "strategy": "hybrid", "detection_delay": 0, "held_joints": "backdriven", "duration": 1}
})";

// A file per test (ctest runs the tests as parallel processes: a shared name would race).
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "hstool-" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-" + name;
  std::ofstream(path) << text;
  return path;
}

Scenario oneLink(const std::vector<Override>& ov = {}) { return loadConfig(writeTemp("one-link.json", kOneLink), ov); }

std::string errorOf(const std::vector<Override>& ov, const std::string& text = kOneLink) {
  try {
    const Scenario sc = loadConfig(writeTemp("one-link-bad.json", text), ov);
    parseImpactOptions(sc);
  } catch (const InputError& e) {
    return e.pointer() + ": " + e.message();
  }
  return "";
}

}  // namespace

TEST(Drive, ReflectedInertiaIsRatioSquaredTimesRotor) {
  const Scenario sc = oneLink();
  ASSERT_TRUE(sc.robot.joints[0].drive.has_value());
  EXPECT_NEAR(sc.robot.joints[0].drive->reflected_inertia, 100.0 * 100.0 * 1e-4, 1e-15);  // n^2 I_r
}

TEST(Drive, EffectiveMassHeldAndAfterTheRelease) {
  // closed form: a point at distance l on a link turning about its joint, m_e = I / l^2 with
  // I = I_O + n^2 I_r while the drive is engaged and I_O once the clutch has opened
  const double I_O = 3.0 * 1.0 / 3, B = 1.0, l = 0.5;
  const Scenario sc = oneLink();
  Multibody mb(sc.robot);
  mb.setState(sc.state);
  const auto held = mb.effectiveMassAt("l1", Eigen::Vector3d(l, 0, 0), Eigen::Vector3d::UnitY(), {}, false);
  ASSERT_TRUE(held.has_value());
  EXPECT_NEAR(*held, (I_O + B) / (l * l), 1e-9);
  EXPECT_NEAR(mb.massMatrix()(0, 0), I_O + B, 1e-12);
  EXPECT_NEAR(mb.rigidMassMatrix()(0, 0), I_O, 1e-12);
  // impact with the clutch closed until 20 ms, the joint backdriven meanwhile
  const ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
  ASSERT_TRUE(r.effective_mass_at_touch_kg && r.effective_mass_after_release_kg);
  EXPECT_NEAR(*r.effective_mass_at_touch_kg, (I_O + B) / (l * l), 1e-9);
  EXPECT_NEAR(*r.effective_mass_after_release_kg, I_O / (l * l), 1e-9);
  // a drive not engaged (a released clutch): none on M's diagonal
  const std::vector<bool> none{false};
  EXPECT_NEAR(mb.massMatrix(none)(0, 0), I_O, 1e-12);
}

TEST(Drive, RigidBackdrivenPeakIsTheUndampedOscillatorsOnBothIntegrators) {
  // closed form: an undamped Kelvin-Voigt contact between the person m_H and the robot's m_e gives the
  // peak F = v sqrt(k mu), mu = m_H m_e / (m_H + m_e) (seed 000 eq. 4-5 with c = 0); the link turns a
  // little during contact, which the formula leaves out (0.1 % tolerance)
  const double I_O = 1.0, B = 1.0, l = 0.5, k = 800, v = 0.5, mH = 50;
  for (const char* integ : {"reduced", "simbody"}) {
    const Scenario sc = oneLink({{"impact.strategy", "rigid"}, {"impact.integrator", integ}});
    const ImpactResult r = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc));
    const double me = (I_O + B) / (l * l), mu = mH * me / (mH + me);
    EXPECT_NEAR(r.first_peak_N, v * std::sqrt(k * mu), 1e-3 * v * std::sqrt(k * mu)) << integ;
    // locked (the default): the robot does not yield, mu = m_H (compression 0.125 m: the 0.2 m cover does not bottom out)
    const Scenario sl = oneLink({{"impact.strategy", "rigid"}, {"impact.integrator", integ}, {"impact.held_joints", "locked"}});
    const ImpactResult rl = analyseImpact(sl.robot, sl.state, parseImpactOptions(sl));
    EXPECT_NEAR(rl.first_peak_N, v * std::sqrt(k * mH), 1e-6 * v * std::sqrt(k * mH)) << integ;
    EXPECT_GT(rl.first_peak_N, r.first_peak_N);
  }
}

TEST(Drive, HybridBackdrivenAgreesOnBothIntegratorsAndLiesBetweenInstantAndRigid) {
  double peak[2] = {0, 0};
  int i = 0;
  for (const char* integ : {"reduced", "simbody"}) {
    const Scenario sc = oneLink({{"impact.integrator", integ}});
    peak[i++] = analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)).first_peak_N;
  }
  EXPECT_NEAR(peak[0], peak[1], 1e-5 * peak[1]);  // the same model written twice
  // closed forms of the two bounds (as above): the instant release meets I_O / l^2, the rigid joint (I_O + B) / l^2
  auto bound = [](double me) { return 0.5 * std::sqrt(800 * 50 * me / (50 + me)); };
  EXPECT_GT(peak[0], bound(4.0) * (1 + 1e-3));
  EXPECT_LT(peak[0], bound(8.0) * (1 - 1e-3));
}

TEST(Drive, BadInputNamesThePath) {
  EXPECT_EQ(errorOf({{"robot.joints.0.drive.rotor_inertia", "-1e-4"}}), "/robot/joints/0/drive/rotor_inertia: must be >= 0 (got -0.0001)");
  EXPECT_EQ(errorOf({{"robot.joints.0.drive.gear_ratio", "0"}}), "/robot/joints/0/drive/gear_ratio: must be > 0 (got 0)");
  EXPECT_EQ(errorOf({{"robot.joints.0.drive.gear_ratio", "-100"}}), "/robot/joints/0/drive/gear_ratio: must be > 0 (got -100)");
  EXPECT_EQ(
      errorOf({{"robot.joints.0.drive.reflected_inertia", "1"}}),
      "/robot/joints/0/drive/reflected_inertia: give either reflected_inertia (joint side) or rotor_inertia with gear_ratio, not both");
  // a passive joint carries no drive (decision, docs/formats.md)
  std::string passive = kOneLink;
  const std::string hybrid = R"("mode": "hybrid", "clutch": {"release_time": 0.02},)";
  passive.replace(passive.find(hybrid), hybrid.size(), R"("mode": "passive",)");
  EXPECT_NE(errorOf({}, passive).find("/robot/joints/0/drive: a passive joint carries no drive"), std::string::npos);
  EXPECT_NE(errorOf({{"impact.held_joints", "free"}}).find("/impact/held_joints: unknown value 'free'"), std::string::npos);
}

namespace {
// A planar 2R arm in a vertical plane (gravity -y): point masses m1 at the end of link 1 (l1) and m2
// at a on link 2; the tool at l2 on link 2 turned by 0.5 rad; a payload mp at p = (0.1, 0) in the
// tool frame with izz_p about its own centre.
const char* k2R = R"({
  "format": "hs-tool/scenario/1", "name": "2r-payload",
  "robot": {
    "format": "hs-tool/robot/1", "name": "2r", "gravity": [0, -9.81, 0],
    "links": [ {"name": "l1", "mass": 2.0, "com": [0.8, 0, 0], "inertia": {}},
               {"name": "l2", "mass": 1.5, "com": [0.3, 0, 0], "inertia": {}} ],
    "joints": [ {"name": "j1", "parent": "base", "child": "l1"},
                {"name": "j2", "parent": "l1", "child": "l2", "origin": {"xyz": [0.8, 0, 0]}} ],
    "tool": {"link": "l2", "xyz": [0.6, 0, 0], "rpy": [0, 0, 0.5]}
  },
  "q": [0.3, 0.7],
  "payload": {"mass": 1.2, "com": [0.1, 0, 0], "inertia": {"ixx": 0.01, "iyy": 0.02, "izz": 0.03}},
  "speed_limit": {"regions": ["chest"], "points": [{"name": "tool", "normal_world": [0, 1, 0]}]}
})";
}  // namespace

TEST(Payload, TwoLinkMassMatrixAndGravityByHand) {
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  Multibody mb(sc.robot);
  mb.setState(sc.state);
  const double m1 = 2.0, m2 = 1.5, mp = 1.2, l1 = 0.8, a = 0.3, izz = 0.03, g = 9.81, q1 = 0.3, q2 = 0.7;
  // hand derivation: a point mass m at r = l1 e(q1) + R(q1 + q2) p on link 2 (p in the link-2 frame) has
  // M11 = m (l1^2 + |p|^2 + 2 l1 (px c2 - py s2)), M12 = m (|p|^2 + l1 (px c2 - py s2)), M22 = m |p|^2;
  // holding torques m g dy/dq with y = l1 s1 + px s12 + py c12. A body's own izz adds to every entry.
  auto addPoint = [&](double m, double px, double py, Eigen::Matrix2d& M, Eigen::Vector2d& tau) {
    const double p2 = px * px + py * py, x = l1 * (px * std::cos(q2) - py * std::sin(q2));
    M(0, 0) += m * (l1 * l1 + p2 + 2 * x);
    M(0, 1) += m * (p2 + x);
    M(1, 0) += m * (p2 + x);
    M(1, 1) += m * p2;
    const double dy2 = px * std::cos(q1 + q2) - py * std::sin(q1 + q2);
    tau += m * g * Eigen::Vector2d(l1 * std::cos(q1) + dy2, dy2);
  };
  Eigen::Matrix2d M;
  M << m1 * l1 * l1, 0, 0, 0;
  Eigen::Vector2d tau(m1 * g * l1 * std::cos(q1), 0);
  addPoint(m2, a, 0, M, tau);
  addPoint(mp, 0.6 + 0.1 * std::cos(0.5), 0.1 * std::sin(0.5), M, tau);  // the payload's centre in the link-2 frame
  M.array() += izz;
  const Eigen::MatrixXd Mh = mb.massMatrix();
  const Eigen::VectorXd gh = mb.gravityTorques();
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(gh[i], tau[i], 1e-9 * tau.norm()) << i;
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(Mh(i, j), M(i, j), 1e-12) << i << "," << j;
  }
  EXPECT_NEAR(sc.robot.totalMass(), m1 + m2 + mp, 1e-12);
  // ISO/TS 15066 A.3: m_R = M/2 + m_L, M the moving robot (without the payload), m_L the payload
  const SpeedLimitOptions so = parseSpeedLimitOptions(sc);  // the analysis keeps a reference
  SpeedLimitAnalysis sl(sc.robot, so);
  const auto rows = sl.rows(sc.state, 0, false);
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(rows[0].m_R_simple_kg, (m1 + m2) / 2 + mp, 1e-12);
}

TEST(Payload, BadInputNamesThePath) {
  const std::string f = writeTemp("2r.json", k2R);
  auto err = [&](const std::vector<Override>& ov) {
    try {
      loadConfig(f, ov);
    } catch (const InputError& e) {
      return e.pointer() + ": " + e.message();
    }
    return std::string();
  };
  EXPECT_NE(err({{"payload.inertia.izz", "0.5"}}).find("/payload/inertia: principal moments violate the triangle inequality"),
            std::string::npos);
  EXPECT_NE(err({{"payload.mass", "-1"}}).find("/payload/mass: must be > 0"), std::string::npos);
  EXPECT_NE(err({{"payload.inertia.ixx", "-0.01"}}).find("/payload/inertia/ixx: must be >= 0"), std::string::npos);
  EXPECT_NE(err({{"payload.colour", "\"red\""}}).find("/payload"), std::string::npos);
}

TEST(Drive, ImpedanceTaskInertiaCarriesTheDrives) {
  // a horizontal 2R arm of point masses (m1 at l1 on link 1, m2 at l2 on link 2, the tool there) with
  // drives B1, B2: hand derivation M = [m1 l1^2 + m2 (l1^2 + l2^2 + 2 l1 l2 c2), m2 (l2^2 + l1 l2 c2);
  // ., m2 l2^2] + diag(B), J = [-l1 s1 - l2 s12, -l2 s12; l1 c1 + l2 c12, l2 c12], Lambda = (J M^-1 J^T)^-1
  // (seed 002 eq. 4)
  const char* text = R"({
    "format": "hs-tool/scenario/1", "name": "2r-drives",
    "robot": {"format": "hs-tool/robot/1", "name": "2r",
      "links": [ {"name": "l1", "mass": 2.0, "com": [0.8, 0, 0], "inertia": {}},
                 {"name": "l2", "mass": 1.5, "com": [0.6, 0, 0], "inertia": {}} ],
      "joints": [ {"name": "j1", "parent": "base", "child": "l1", "drive": {"reflected_inertia": 0.3}},
                  {"name": "j2", "parent": "l1", "child": "l2", "origin": {"xyz": [0.8, 0, 0]}, "drive": {"reflected_inertia": 0.2}} ],
      "tool": {"link": "l2", "xyz": [0.6, 0, 0]}},
    "q": [0.3, 0.7],
    "impedance": {"axes": "xy", "stiffness_N_per_m": 500, "damping_ratio": 0.7, "step": {"translation_m": [0.01, 0, 0]}, "duration_s": 0.2}
  })";
  const Scenario sc = loadConfig(writeTemp("2r-drives.json", text));
  const ImpedanceOptions o = parseImpedanceOptions(sc);
  const ImpedanceResult r = analyseImpedance(sc.robot, sc.state, o);
  const double m1 = 2, m2 = 1.5, l1 = 0.8, l2 = 0.6, q1 = 0.3, q2 = 0.7, c2 = std::cos(q2);
  Eigen::Matrix2d M, J;
  M << m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2 * l1 * l2 * c2) + 0.3, m2 * (l2 * l2 + l1 * l2 * c2), m2 * (l2 * l2 + l1 * l2 * c2),
      m2 * l2 * l2 + 0.2;
  J << -l1 * std::sin(q1) - l2 * std::sin(q1 + q2), -l2 * std::sin(q1 + q2), l1 * std::cos(q1) + l2 * std::cos(q1 + q2),
      l2 * std::cos(q1 + q2);
  const Eigen::Matrix2d L = (J * M.inverse() * J.transpose()).inverse();
  ASSERT_EQ(r.Lambda.rows(), 2);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(r.Lambda(i, j), L(i, j), 1e-9 * L.norm()) << i << "," << j;
}

TEST(Drive, RecoveryTorquesCarryTheDrivesInertiaAndFriction) {
  // The recovery's drivers are prescribed (seed 000 eq. 18), so a drive leaves the motion unchanged and
  // adds to each active joint's torque exactly n^2 I_r q'' + viscous q' (+ Coulomb sign q'); checked
  // against q'' and q' by central differences of the sampled joint angle (hand: the drive's torque at
  // the joint is B q'' + c q').
  const std::string f = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-simulation1-recovery.json";
  const double B = 0.4, c = 0.3;
  auto run = [&](bool drive) {
    std::vector<Override> ov = {{"recovery.robustness", "false"}};  // the nominal run's torques are the subject
    if (drive) {
      ov.push_back({"robot.joints.0.drive.reflected_inertia", std::to_string(B)});
      ov.push_back({"robot.joints.0.drive.viscous", std::to_string(c)});
    }
    const Scenario sc = loadConfig(f, ov);
    return planRecovery(sc.robot, sc.state, parseRecoveryOptions(sc));
  };
  const RecoveryResult a = run(false), b = run(true);
  ASSERT_EQ(a.series.size(), b.series.size());
  ASSERT_GT(a.series.size(), 10u);
  int checked = 0;
  auto qdd = [&](size_t i) {
    const auto &p = a.series[i - 1], &x = a.series[i], &n = a.series[i + 1];
    return (n.q_active[0] - 2 * x.q_active[0] + p.q_active[0]) / ((x.t - p.t) * (n.t - x.t));
  };
  for (size_t i = 2; i + 2 < a.series.size(); ++i) {
    const auto &p = a.series[i - 1], &x = a.series[i], &n = a.series[i + 1];
    const double h1 = x.t - p.t, h2 = n.t - x.t;
    if (x.phase != p.phase || x.phase != n.phase || std::abs(h1 - h2) > 1e-12 || h1 <= 0) continue;  // smooth stretches only
    // skip where q'' jumps (the bang-bang switch of eq. 27 inside a translation): differences do not resolve it
    if (std::abs(qdd(i - 1) - qdd(i)) + std::abs(qdd(i + 1) - qdd(i)) > 1e-3 + 0.05 * std::abs(qdd(i))) continue;
    EXPECT_NEAR(b.series[i].q_active[0], x.q_active[0], 1e-9);  // the same prescribed motion
    const double qd = (n.q_active[0] - p.q_active[0]) / (2 * h1);
    const double extra = b.series[i].tau_active[0] - x.tau_active[0];
    EXPECT_NEAR(extra, B * qdd(i) + c * qd, 2e-3 + 1e-2 * std::abs(B * qdd(i) + c * qd)) << "t = " << x.t;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Drive, ACompliantJointsDriveCountsInTheEffectiveMass) {
  // review of issue 17, finding 4: the rotor behind a compliant joint's spring takes part over a
  // contact through a stiff spring; the effective masses count it (the upper bound): (I_O + B) / l^2
  std::string text = kOneLink;
  const std::string hybrid = R"("mode": "hybrid", "clutch": {"release_time": 0.02},)";
  text.replace(text.find(hybrid), hybrid.size(), R"("mode": "compliant", "stiffness": 5000,)");
  const Scenario sc = loadConfig(writeTemp("one-link-compliant.json", text), {{"impact.strategy", "rigid"}});
  Multibody mb(sc.robot);
  mb.setState(sc.state);
  const auto m = mb.effectiveMassAt("l1", Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d::UnitY(), {}, false);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(*m, (1.0 + 1.0) / 0.25, 1e-9);
}

TEST(Drive, ABackdrivenJointsServoHoldsGravityUntilTheClutchOpens) {
  // review of issue 17, finding 1: with gravity_compensation the servo of a backdriven joint cancels
  // g(q) exactly, so the hit is the gravity-free one (the same run with gravity zero), on both paths
  // (rigid: the clutch never opens). The link hangs in a vertical plane (gravity along -x, the link
  // along +x at q = 0 would feel none: turn it to q = 90 deg, along +y, the person along -x).
  for (const char* integ : {"reduced", "simbody"}) {
    auto peak = [&](bool gravity) {
      std::vector<Override> ov = {{"impact.strategy", "rigid"}, {"impact.integrator", integ}, {"q.0", "1.5707963267948966"}};
      if (gravity) ov.insert(ov.end(), {{"robot.gravity.0", "-9.81"}, {"robot.gravity.1", "0"}, {"robot.gravity.2", "0"}});
      const Scenario sc = oneLink(ov);
      EXPECT_EQ(sc.robot.gravity.x(), gravity ? -9.81 : 0.0);
      return analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)).first_peak_N;
    };
    const double with_g = peak(true), without = peak(false);
    EXPECT_NEAR(with_g, without, 1e-6 * without) << integ;
  }
}

TEST(Drive, PassiveSelectIgnoresTheDrivesOfTheJointsItFrees) {
  // review of issue 17, finding 2: a candidate passive joint has no drive (its motor is disconnected)
  // and the active ones are ideal (infinite inertia, seed 004): a drive changes nothing
  const std::string f = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-passive-select.json";
  const Scenario a = loadConfig(f), b = loadConfig(f, {{"robot.joints.2.drive.reflected_inertia", "5"}});
  const PassiveSelectResult ra = analysePassiveSelect(a, parsePassiveSelectOptions(a));
  const PassiveSelectResult rb = analysePassiveSelect(b, parsePassiveSelectOptions(b));
  ASSERT_EQ(ra.candidates.size(), rb.candidates.size());
  for (size_t i = 0; i < ra.candidates.size(); ++i) {
    EXPECT_DOUBLE_EQ(ra.candidates[i].reaction_worst, rb.candidates[i].reaction_worst) << i;
    EXPECT_DOUBLE_EQ(ra.candidates[i].deformation_worst, rb.candidates[i].deformation_worst) << i;
  }
}
