// manipulability indices against an independent DH computation and hand-derived planar formulas.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "hstool/analyses/manipulability.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

// Geometric Jacobian of the UR3e from its published standard DH table (shared/reference/robots.md),
// written here independently of hs-tool: A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i);
// column i: [z_{i-1} x (p_e - p_{i-1}); z_{i-1}].
Eigen::MatrixXd ur3eJacobian(const Eigen::VectorXd& q) {
  const double a[6] = {0, -0.24355, -0.2132, 0, 0, 0}, d[6] = {0.15185, 0, 0, 0.13105, 0.08535, 0.0921},
               al[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Vector3d> z{Eigen::Vector3d::UnitZ()}, p{Eigen::Vector3d::Zero()};
  for (int i = 0; i < 6; ++i) {
    double c = std::cos(q[i]), s = std::sin(q[i]), ca = std::cos(al[i]), sa = std::sin(al[i]);
    Eigen::Matrix4d A;
    A << c, -s * ca, s * sa, a[i] * c, s, c * ca, -c * sa, a[i] * s, 0, sa, ca, d[i], 0, 0, 0, 1;
    T = T * A;
    z.push_back(T.block<3, 1>(0, 2));
    p.push_back(T.block<3, 1>(0, 3));
  }
  Eigen::MatrixXd J(6, 6);
  for (int i = 0; i < 6; ++i) {
    J.block<3, 1>(0, i) = z[static_cast<size_t>(i)].cross(p[6] - p[static_cast<size_t>(i)]);
    J.block<3, 1>(3, i) = z[static_cast<size_t>(i)];
  }
  return J;
}

Scenario ur3e() {
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  sc.state.q << 0, -2 * M_PI / 3, -M_PI / 2, -5 * M_PI / 6, -M_PI / 2, 0;  // seed 003 q1
  return sc;
}

const char* kTwoLink = R"({"format": "hs-tool/robot/1", "name": "2r",
  "links": [{"name": "l1", "mass": 2.0, "shape": {"type": "rod", "length": 0.8}},
            {"name": "l2", "mass": 1.5, "shape": {"type": "rod", "length": 0.6}}],
  "joints": [{"name": "j1", "parent": "base", "child": "l1", "limits": {"torque": 10}},
             {"name": "j2", "parent": "l1", "child": "l2", "origin": {"xyz": [0.8, 0, 0]}, "limits": {"torque": 5}}],
  "tool": {"link": "l2", "xyz": [0.6, 0, 0]}})";

}  // namespace

TEST(Manipulability, Ur3eYoshikawaEqualsAnIndependentDhComputation) {
  Scenario sc = ur3e();
  for (const Eigen::VectorXd& q : {Eigen::VectorXd(sc.state.q), Eigen::VectorXd(Eigen::VectorXd::LinSpaced(6, 0.3, 1.8))}) {
    sc.state.q = q;
    Eigen::MatrixXd Jdh = ur3eJacobian(q);
    ManipulabilityOptions o = parseManipulabilityOptions(sc);
    ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, o);
    EXPECT_NEAR(r.yoshikawa, std::abs(Jdh.determinant()), 1e-9);  // 6 x 6: |det J|
    o.axes = TaskAxes::Trans;
    r = analyseManipulability(sc.robot, sc.state, o);
    Eigen::MatrixXd Jv = Jdh.topRows(3);
    EXPECT_NEAR(r.yoshikawa, std::sqrt((Jv * Jv.transpose()).determinant()), 1e-9);
  }
}

TEST(Manipulability, Ur3eGravityAtQ1) {
  // shared/reference/robots.md: g(q1) = [0, 11.7135, 5.7644, 0.2636, 0, 0] N m
  Scenario sc = ur3e();
  ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, parseManipulabilityOptions(sc));
  const double ref[6] = {0, 11.7135, 5.7644, 0.2636, 0, 0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.gravity_torques[i], ref[i], 1e-3);
  EXPECT_NEAR(*r.gravity_ratio[1], 11.71352 / 56, 1e-5);  // shoulder limit 56 N m
}

TEST(Manipulability, Planar2RYoshikawaAndEffectiveMassMatchHandFormulas) {
  // closed forms: w = l1 l2 |sin q2|; effective mass along u: 1 / (u^T J M^-1 J^T u) with the hand-derived
  // planar 2R M(q) (Spong) and J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]]
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(Json::parse(kTwoLink), "r.json");
  const double m1 = 2, l1 = 0.8, m2 = 1.5, l2 = 0.6, c1 = l1 / 2, c2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  for (double q2 : {0.3, 1.2, 2.5, -1.0}) {
    const double q1 = 0.4;
    sc.state.q = Eigen::Vector2d(q1, q2);
    sc.state.qdot = Eigen::Vector2d::Zero();
    Eigen::Vector3d u(std::cos(0.7), std::sin(0.7), 0);
    sc.blocks["manipulability"] = Json{{"axes", "xy"}, {"directions", {{u.x(), u.y(), 0}}}};
    ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, parseManipulabilityOptions(sc));
    EXPECT_NEAR(r.yoshikawa, l1 * l2 * std::abs(std::sin(q2)), 1e-12) << q2;
    Eigen::Matrix2d M, J;
    M << m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q2)) + I1 + I2, m2 * (c2 * c2 + l1 * c2 * std::cos(q2)) + I2,
        m2 * (c2 * c2 + l1 * c2 * std::cos(q2)) + I2, m2 * c2 * c2 + I2;
    double s1 = std::sin(q1), s12 = std::sin(q1 + q2), cq1 = std::cos(q1), c12 = std::cos(q1 + q2);
    J << -l1 * s1 - l2 * s12, -l2 * s12, l1 * cq1 + l2 * c12, l2 * c12;
    Eigen::Vector2d u2 = u.head<2>();
    double me = 1.0 / (u2.transpose() * J * M.inverse() * J.transpose() * u2)(0, 0);
    ASSERT_TRUE(r.effective_masses[0].second.has_value());
    EXPECT_NEAR(*r.effective_masses[0].second, me, 1e-9 * me) << q2;
    ASSERT_TRUE(r.lambda.has_value());  // 2 x 2 operational-space inertia = (J M^-1 J^T)^-1
    EXPECT_NEAR((*r.lambda)(0, 0), (J * M.inverse() * J.transpose()).inverse()(0, 0), 1e-9);
  }
}

TEST(Manipulability, SingularPostureGivesNullNotInfinity) {
  // the stretched 2R (q2 = 0) is singular: w = 0, no condition number, Lambda undefined -> null
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(Json::parse(kTwoLink), "r.json");
  sc.state.q = Eigen::Vector2d(0.2, 0.0);
  sc.state.qdot = Eigen::Vector2d::Zero();
  sc.blocks["manipulability"] = Json{{"axes", "xy"}};
  ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, parseManipulabilityOptions(sc));
  EXPECT_NEAR(r.yoshikawa, 0, 1e-12);
  EXPECT_FALSE(r.condition.has_value());
  EXPECT_FALSE(r.lambda.has_value());
  OJson j = manipulabilityToJson(sc.robot, r);
  EXPECT_TRUE(j["condition_number"].is_null());
  EXPECT_TRUE(j["lambda"].is_null());
  EXPECT_NO_THROW(toJsonText(j));  // no NaN reaches the output
}

TEST(Manipulability, BadInput) {
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(Json::parse(kTwoLink), "r.json");
  sc.state.q = Eigen::Vector2d(0.2, 0.5);
  sc.state.qdot = Eigen::Vector2d::Zero();
  sc.blocks["manipulability"] = Json{{"directions", {{0, 0, 0}}}};
  try {
    parseManipulabilityOptions(sc);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "s.json: /manipulability/directions/0: a zero direction has no effective mass");
  }
  sc.blocks["manipulability"] = Json{{"W_lim", {1, 2, 3}}};
  EXPECT_THROW(parseManipulabilityOptions(sc), InputError);
}

#include "hstool/analyses/speed_limit.hpp"

TEST(Manipulability, EffectiveMassEqualsSpeedLimitsForTheSamePointAndDirection) {
  // issue 4 acceptance: the effective mass speed-limit uses equals manipulability's for the same point
  Scenario sc = ur3e();
  Eigen::Vector3d u = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  sc.blocks["manipulability"] = Json{{"directions", {{u.x(), u.y(), u.z()}}}};
  sc.blocks["speed_limit"] = Json{{"points", Json::array({Json{{"normal_world", {u.x(), u.y(), u.z()}}}})}, {"regions", {"chest"}}};
  ManipulabilityResult m = analyseManipulability(sc.robot, sc.state, parseManipulabilityOptions(sc));
  SpeedLimitResult s = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  ASSERT_TRUE(m.effective_masses[0].second.has_value());
  EXPECT_DOUBLE_EQ(*m.effective_masses[0].second, *s.rows[0].m_R_kg);
}

TEST(Manipulability, OptimizerHoldsThePoseRaisesFAndLowersGravityTorques) {
  // issue 7 acceptance on the UR3e-on-SCOUT from seed 003's q1: tool pose within 1 mm and 1 mrad,
  // F increases, the gravity-torque 2-norm drops (seed 003 Table 4 reports -44 % on measured torques)
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/ur3e-scout-optimize.json");
  OptimizeOptions oo;
  PostureOptimization r = optimizePosture(sc.robot, sc.state, parseManipulabilityOptions(sc), oo);
  EXPECT_LT(r.position_error_m, 1e-3);
  EXPECT_LT(r.orientation_error_rad, 1e-3);
  EXPECT_GT(*r.indices_after.F, *r.indices_before.F);
  EXPECT_LT(r.indices_after.gravity_torques.norm(), r.indices_before.gravity_torques.norm());
}

TEST(Manipulability, Planar3REffectiveMassMatchesHandDerivation) {
  // hand derivation for three uniform rods (m_i, l_i) turning about z: M = sum_i m_i Jc_i^T Jc_i +
  // I_i Jw_i^T Jw_i with the centre Jacobians written from the planar geometry (Jc_i column k =
  // perp(c_i - joint_k) for k <= i), the tool Jacobian likewise; m_e = 1/(u^T J M^-1 J^T u).
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "3r",
    "links": [{"name": "a", "mass": 3, "shape": {"type": "rod", "length": 1.5}},
              {"name": "b", "mass": 3, "shape": {"type": "rod", "length": 1.0}},
              {"name": "c", "mass": 5, "shape": {"type": "rod", "length": 1.0}}],
    "joints": [{"name": "j1", "parent": "base", "child": "a", "limits": {"torque": 10}},
               {"name": "j2", "parent": "a", "child": "b", "origin": {"xyz": [1.5, 0, 0]}, "limits": {"torque": 10}},
               {"name": "j3", "parent": "b", "child": "c", "origin": {"xyz": [1.0, 0, 0]}, "limits": {"torque": 10}}],
    "tool": {"link": "c", "xyz": [1.0, 0, 0]}})");
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(robot, "r.json");
  const double m[3] = {3, 3, 5}, L[3] = {1.5, 1.0, 1.0};
  auto perp = [](Eigen::Vector2d v) { return Eigen::Vector2d(-v.y(), v.x()); };
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0.2, 0.7, -0.4), Eigen::Vector3d(1.0, -1.2, 2.0)}) {
    Eigen::Vector2d jt[3];
    double phi = 0;
    Eigen::Vector2d pos(0, 0), c[3];
    for (int i = 0; i < 3; ++i) {
      jt[i] = pos;
      phi += q[i];
      Eigen::Vector2d e(std::cos(phi), std::sin(phi));
      c[i] = pos + 0.5 * L[i] * e;
      pos += L[i] * e;
    }
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix<double, 2, 3> Jc = Eigen::Matrix<double, 2, 3>::Zero();
      Eigen::RowVector3d Jw = Eigen::RowVector3d::Zero();
      for (int k = 0; k <= i; ++k) {
        Jc.col(k) = perp(c[i] - jt[k]);
        Jw[k] = 1;
      }
      M += m[i] * Jc.transpose() * Jc + m[i] * L[i] * L[i] / 12 * Jw.transpose() * Jw;
    }
    Eigen::Matrix<double, 2, 3> Jt;
    for (int k = 0; k < 3; ++k) Jt.col(k) = perp(pos - jt[k]);
    Eigen::Vector2d u(std::cos(-0.3), std::sin(-0.3));
    double me = 1.0 / (u.transpose() * Jt * M.inverse() * Jt.transpose() * u)(0, 0);
    sc.state.q = q;
    sc.state.qdot = Eigen::Vector3d::Zero();
    sc.blocks["manipulability"] = Json{{"directions", {{u.x(), u.y(), 0}}}};
    ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, parseManipulabilityOptions(sc));
    EXPECT_NEAR(*r.effective_masses[0].second, me, 1e-9 * me);
  }
}

TEST(Manipulability, NoTorqueLimitsGiveTheIndicesAndANullF) {
  // issue 14 item 5: the seed-000 planar arm has no torque limits; the kinematic and dynamic indices
  // need none, seed 003's F2 and F (W_lim = diag(1/tau_lim), eq. 30) are null with a note.
  const std::string src = HSTOOL_SOURCE_DIR;
  Scenario sc = loadConfig(src + "/configs/robots/seed000-planar3-fixed.json");
  const double q1 = 30 * M_PI / 180, q2 = 60 * M_PI / 180, q3 = -45 * M_PI / 180;
  sc.state.q << q1, q2, q3;
  ManipulabilityOptions o = parseManipulabilityOptions(sc);  // on main: InputError asking for /manipulability/W_lim
  EXPECT_FALSE(o.W_lim);
  o.axes = TaskAxes::Planar;
  ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, o);
  // hand derivation: the planar 3R's [v_x; v_y; w_z] Jacobian has det = l1 l2 sin q2 (l1 = 1.5, l2 = 1 m)
  EXPECT_NEAR(r.yoshikawa, 1.5 * 1.0 * std::sin(q2), 1e-9);
  EXPECT_FALSE(r.F2);
  EXPECT_FALSE(r.F);
  EXPECT_NEAR(r.F3, 0.0, 1e-12);     // no gravity in the horizontal plane: g(q) = 0
  EXPECT_FALSE(r.gravity_ratio[0]);  // no limit: no ratio (was 0, which read as "far from the limit")
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes.back().find("seed003.F2 and seed003.F are null"), std::string::npos);
  EXPECT_NE(r.notes.back().find("joints 'j1', 'j2', 'j3' have no torque limit"), std::string::npos);
  OJson j = manipulabilityToJson(sc.robot, r);
  EXPECT_TRUE(j["seed003"]["F"].is_null());
  EXPECT_TRUE(j["gravity"]["j1"]["ratio_to_limit"].is_null());
  EXPECT_NO_THROW(toJsonText(j));
  // --optimize needs F: refused in the library too
  EXPECT_THROW(optimizePosture(sc.robot, sc.state, o, OptimizeOptions{}), AnalysisError);
  // a robot file has no manipulability block: --set says so instead of naming a pointer it lacks
  try {
    loadConfig(src + "/configs/robots/seed000-planar3-fixed.json", {{"manipulability.W_lim.0", "0.1"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set manipulability.W_lim.0: a robot file has no \"manipulability\" block"), std::string::npos)
        << e.what();
  }
}

TEST(Manipulability, SetCreatesTheBlockAndBuildsWLimInOrder) {
  // issue 14 item 5: --set manipulability.W_lim.N on a scenario without the block creates it.
  // Reference, F2 (seed 003 eq. 36 with K = I): 1 / sum_i (J_x,i W_i)^2 for delta = x, with the
  // planar arm's J_x,i = -(y_tool - y_i) written here from the link lengths 1.5, 1, 1 m.
  const std::string src = HSTOOL_SOURCE_DIR;
  Scenario sc = loadConfig(src + "/configs/scenarios/seed000-planar3-posture.json", {{"manipulability.W_lim.0", "0.1"},
                                                                                     {"manipulability.W_lim.1", "0.2"},
                                                                                     {"manipulability.W_lim.2", "0.5"},
                                                                                     {"manipulability.delta", "[1, 0, 0]"}});
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  ASSERT_TRUE(o.W_lim);
  EXPECT_EQ(*o.W_lim, Eigen::Vector3d(0.1, 0.2, 0.5));
  ManipulabilityResult r = analyseManipulability(sc.robot, sc.state, o);
  const double t1 = sc.state.q[0], t2 = t1 + sc.state.q[1], t3 = t2 + sc.state.q[2];
  const double y2 = 1.5 * std::sin(t1), y3 = y2 + std::sin(t2), ye = y3 + std::sin(t3);
  const double s = std::pow(ye * 0.1, 2) + std::pow((ye - y2) * 0.2, 2) + std::pow((ye - y3) * 0.5, 2);
  ASSERT_TRUE(r.F2);
  EXPECT_NEAR(*r.F2, 1 / s, 1e-9 * (1 / s));
  ASSERT_TRUE(r.F);
  EXPECT_NEAR(*r.F, 0.8 / 1600 * (1 / s), 1e-9);  // F1 = det(J J^T) = 0 on the 6 x 3 Jacobian, F3 = 0 (no gravity)
  // out of order: refused with what to do
  try {
    loadConfig(src + "/configs/scenarios/seed000-planar3-posture.json", {{"manipulability.W_lim.1", "0.1"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'1' is not an index of this array of 0 (elements are added in order: the next is 0)"),
              std::string::npos)
        << e.what();
  }
}

namespace {

/// The potential of the arm's weights and of a constant tool force F (world), by forward
/// kinematics only: V = -sum_i m_i g . c_i(q) - F . p_tool(q) (the work of the load's weight m g z).
double potential(Multibody& mb, const RobotState& s, const ManipulabilityOptions& o, const Eigen::Vector3d& F) {
  mb.setState(s);
  const RobotModel& r = mb.model();
  double V = 0;
  for (const auto& l : r.links) V -= l.mass * r.gravity.dot(mb.pointInWorld(l.name, l.com));
  return V - F.dot(mb.pointInWorld(o.link, o.point_link_m));
}

}  // namespace

TEST(Manipulability, LoadedTorquesAreTheGradientOfThePotentialWithTheLoadsWork) {
  // seed 003 Table 4: tau = g(q) - J_v^T F_load holds the arm and a 6 N downward load at the tool;
  // independently, the static holding torque is dV/dq of the potential with the load's work
  // (central differences of forward kinematics, no Jacobian and no gravity routine involved)
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/ur3e-scout-optimize.json");
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  ASSERT_TRUE(o.reference_q_rad);
  EXPECT_NEAR(o.tool_load_N.z(), -6, 0);  // the default: seed 003 sec. 5.3, about 6 N down
  Multibody mb(sc.robot), probe(sc.robot);
  for (const Eigen::VectorXd& q : {Eigen::VectorXd(sc.state.q), *o.reference_q_rad}) {
    RobotState s = sc.state;
    s.q = q;
    LoadedTorques t = loadedTorques(mb, s, o, "x");
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      RobotState a = s, b = s;
      a.q[j] += h;
      b.q[j] -= h;
      double dV0 = (potential(probe, a, o, Eigen::Vector3d::Zero()) - potential(probe, b, o, Eigen::Vector3d::Zero())) / (2 * h);
      double dV = (potential(probe, a, o, o.tool_load_N) - potential(probe, b, o, o.tool_load_N)) / (2 * h);
      EXPECT_NEAR(t.no_load_Nm[j], dV0, 1e-6) << "joint " << j;
      EXPECT_NEAR(t.with_load_Nm[j], dV, 1e-6) << "joint " << j;
    }
  }
}

TEST(Manipulability, RelativeTorqueChangeReproducesTableFoursPercentages) {
  // seed 003 Table 4's measured torques (no load): joints 2-4 fall by 50.78, 28.11, 55.02 %
  Eigen::VectorXd before(6), after(6);
  before << -0.1009, 1.6417, 1.0701, 0.7636, -0.2169, -0.0280;
  after << -0.0565, 0.8080, 0.7693, 0.3435, -0.1486, -0.0188;
  auto r = relativeMagnitudeChange(before, after);
  EXPECT_NEAR(*r[1], -0.5078, 5e-5);
  EXPECT_NEAR(*r[2], -0.2811, 5e-5);
  EXPECT_NEAR(*r[3], -0.5502, 5e-5);
  EXPECT_NEAR(after.norm() / before.norm() - 1, -0.4434, 5e-4);  // the paper's -44.34 % (its norms 2.1169 -> 1.1782)
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  EXPECT_FALSE(relativeMagnitudeChange(zero, after)[0]);  // from 0: no relative change (null, never inf)
}

TEST(Manipulability, OptimizerFlagsF1CollapsingWhileFRises) {
  // the shipped case: F rises (1.89 -> 15.2) while F1 = det(J J^T) falls by ~99 % (Yoshikawa's index
  // 0.0159 -> 0.0012, issue 21): above the 50 % threshold, so a warning and the changes are reported
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/ur3e-scout-optimize.json");
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  PostureOptimization r = optimizePosture(sc.robot, sc.state, o, OptimizeOptions{});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("F1 (det(J J^T), seed 003 eq. 29) fell by"), std::string::npos);
  ASSERT_EQ(r.objective_changes[0].first, "F1");
  EXPECT_LT(*r.objective_changes[0].second, -0.5);
  EXPECT_NEAR(*r.objective_changes[0].second, r.indices_after.F1 / r.indices_before.F1 - 1, 1e-12);
  ASSERT_EQ(r.torques.size(), 3u);  // before, after, the paper's q_m2
  EXPECT_EQ(r.torques[2].name, "seed 003 q_m2");
  EXPECT_NEAR(r.torques[2].q_rad[2], -31 * M_PI / 40, 1e-9);  // seed 003 sec. 5.2's q_m2
  // F1 alone (weights 1, 0, 0): F rises only with F1, which therefore does not fall: no warning
  o.w1 = 1;
  o.w2 = o.w3 = 0;
  OptimizeOptions few;
  few.max_iterations = 50;
  PostureOptimization r1 = optimizePosture(sc.robot, sc.state, o, few);
  EXPECT_GT(r1.indices_after.F1, r1.indices_before.F1);
  EXPECT_TRUE(r1.warnings.empty());
}

TEST(Manipulability, LoadedTorquesNameTheJointsOverTheirTorqueLimit) {
  // the review's case: a 200 N downward tool load at the start posture. The holding torques are dV/dq of
  // the potential with the load's work (central differences of forward kinematics, as above); the joints
  // expected over their limit are those whose |dV/dq| exceeds limits.torque (the UR3e's 56/56/28/12/12/12 N m)
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/ur3e-scout-optimize.json");
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  o.tool_load_N = Eigen::Vector3d(0, 0, -200);
  Multibody mb(sc.robot), probe(sc.robot);
  LoadedTorques t = loadedTorques(mb, sc.state, o, "before");
  std::vector<std::string> expected;
  const double h = 1e-6;
  for (int j = 0; j < 6; ++j) {
    RobotState a = sc.state, b = sc.state;
    a.q[j] += h;
    b.q[j] -= h;
    const double tau = (potential(probe, a, o, o.tool_load_N) - potential(probe, b, o, o.tool_load_N)) / (2 * h);
    const double lim = sc.robot.joints[static_cast<size_t>(j)].limits.torque;
    ASSERT_GT(lim, 0);
    if (std::abs(std::abs(tau) - lim) < 1e-3) ADD_FAILURE() << "joint " << j << " too close to its limit for this test";
    if (std::abs(tau) > lim) expected.push_back(sc.robot.joints[static_cast<size_t>(j)].name);
  }
  EXPECT_FALSE(expected.empty());  // 200 N at ~0.4 m from the shoulder: ~80 N m > 56 N m (hand)
  EXPECT_EQ(t.exceeds_torque_limit, expected);
  // the optimizer warns (default 6 N load: none over)
  OptimizeOptions oo;
  oo.max_iterations = 20;
  PostureOptimization r = optimizePosture(sc.robot, sc.state, o, oo);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("posture 'before': holding the tool load") != std::string::npos;
  EXPECT_TRUE(warned);
  o.tool_load_N = Eigen::Vector3d(0, 0, -6);
  EXPECT_TRUE(loadedTorques(mb, sc.state, o, "before").exceeds_torque_limit.empty());
}

TEST(Manipulability, ReferencePostureIsCheckedAndRelativeChangeCutoffIsRelative) {
  // review 10: the reference posture must be within the joint limits and must not take the optimizer's
  // own names; review 9: a joint is "carrying nothing" relative to the posture's torque norm
  const std::string src = HSTOOL_SOURCE_DIR;
  const std::string f = src + "/configs/scenarios/ur3e-scout-optimize.json";
  auto pointer = [&](const std::vector<Override>& set) {
    try {
      parseManipulabilityOptions(loadConfig(f, set));
    } catch (const InputError& e) {
      return e.pointer();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(pointer({{"manipulability.reference_posture.q.1", "1e300"}}), "/manipulability/reference_posture/q");
  EXPECT_EQ(pointer({{"manipulability.reference_posture.name", "\"before\""}}), "/manipulability/reference_posture/name");
  EXPECT_EQ(pointer({{"manipulability.reference_posture.name", "\"after\""}}), "/manipulability/reference_posture/name");
  EXPECT_EQ(pointer({}), "accepted");
  // |a_2| = 1e-4 <= 1e-6 x |a| (~1e3): null (the absolute 1e-9 cutoff gave +9999 = +999900 %); a_1 doubles: +1
  Eigen::Vector2d a(1e3, 1e-4), b(-2e3, 1);
  auto r = relativeMagnitudeChange(a, b);
  ASSERT_TRUE(r[0]);
  EXPECT_DOUBLE_EQ(*r[0], 1.0);  // the magnitude doubled (the sign flip is reported apart, *_sign_changed)
  EXPECT_FALSE(r[1]);
}
