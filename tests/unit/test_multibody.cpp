// The multibody builder against hand derivations and published check values.
#include <gtest/gtest.h>

#include <cmath>

#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

RobotModel robot(const std::string& text) { return parseRobot(Json::parse(text), "inline.json"); }

// Two uniform rods in the horizontal plane, revolute about z.
const char* kTwoLink = R"({
  "format": "hs-tool/robot/1", "name": "two-link",
  "links": [ {"name": "l1", "mass": 2.0, "shape": {"type": "rod", "length": 0.8}},
             {"name": "l2", "mass": 1.5, "shape": {"type": "rod", "length": 0.6}} ],
  "joints": [ {"name": "j1", "parent": "base", "child": "l1", "axis": [0, 0, 1]},
              {"name": "j2", "parent": "l1", "child": "l2", "origin": {"xyz": [0.8, 0, 0]}, "axis": [0, 0, 1]} ],
  "tool": {"link": "l2", "xyz": [0.6, 0, 0]}
})";

}  // namespace

TEST(Multibody, TwoLinkMassMatrixMatchesHandDerivation) {
  RobotModel r = robot(kTwoLink);
  Multibody mb(r);
  const double m1 = 2.0, l1 = 0.8, m2 = 1.5, l2 = 0.6;
  const double c1 = l1 / 2, c2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  for (double q2 : {0.0, 0.4, 1.3, -2.0, M_PI}) {
    Eigen::VectorXd q(2);
    q << 0.7, q2;
    mb.setArmQ(q);
    Eigen::MatrixXd M = mb.massMatrix();
    // closed form (Spong, Robot Modeling and Control, planar elbow arm):
    //   M11 = m1 c1^2 + m2 (l1^2 + c2^2 + 2 l1 c2 cos q2) + I1 + I2
    //   M12 = m2 (c2^2 + l1 c2 cos q2) + I2,  M22 = m2 c2^2 + I2
    double M11 = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q2)) + I1 + I2;
    double M12 = m2 * (c2 * c2 + l1 * c2 * std::cos(q2)) + I2;
    double M22 = m2 * c2 * c2 + I2;
    EXPECT_NEAR(M(0, 0), M11, 1e-12) << "q2=" << q2;
    EXPECT_NEAR(M(0, 1), M12, 1e-12);
    EXPECT_NEAR(M(1, 0), M12, 1e-12);
    EXPECT_NEAR(M(1, 1), M22, 1e-12);
  }
}

TEST(Multibody, StationJacobianMatchesFiniteDifferenceAndClosedForm) {
  RobotModel r = robot(kTwoLink);
  Multibody mb(r);
  Eigen::VectorXd q(2);
  q << 0.3, -1.1;
  mb.setArmQ(q);
  Eigen::Vector3d p = mb.toolInWorld();
  // closed form: x = l1 cos q1 + l2 cos(q1+q2), y = l1 sin q1 + l2 sin(q1+q2)
  EXPECT_NEAR(p.x(), 0.8 * std::cos(0.3) + 0.6 * std::cos(-0.8), 1e-12);
  EXPECT_NEAR(p.y(), 0.8 * std::sin(0.3) + 0.6 * std::sin(-0.8), 1e-12);
  Eigen::MatrixXd J = mb.frameJacobian("l2", Eigen::Vector3d(0.6, 0, 0));
  ASSERT_EQ(J.rows(), 6);
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    mb.setArmQ(qp);
    Eigen::Vector3d pp = mb.toolInWorld();
    mb.setArmQ(qm);
    Eigen::Vector3d pm = mb.toolInWorld();
    Eigen::Vector3d d = (pp - pm) / (2 * h);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(J(i, k), d[i], 1e-8);  // rows [v; w]: v first
    EXPECT_NEAR(J(5, k), 1.0, 1e-12);                              // w_z = q1dot + q2dot
  }
}

TEST(Multibody, Ur3eFlangeAndGravityAtSeed003q1) {
  // shared/reference/robots.md check value (computed independently of hs-tool):
  // q1 = [0, -2pi/3, -pi/2, -5pi/6, -pi/2, 0] -> flange (0.39851, -0.13105, 0.17082) m,
  // g(q1) = [0, 11.7135, 5.7644, 0.2636, 0, 0] N m.
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  Multibody mb(sc.robot);
  RobotState s = sc.state;
  s.q << 0, -2 * M_PI / 3, -M_PI / 2, -5 * M_PI / 6, -M_PI / 2, 0;
  mb.setState(s);
  Eigen::Vector3d p = mb.worldToArmBase(mb.toolInWorld());
  EXPECT_NEAR(p.x(), 0.39851, 1e-3);
  EXPECT_NEAR(p.y(), -0.13105, 1e-3);
  EXPECT_NEAR(p.z(), 0.17082, 1e-3);
  Eigen::VectorXd g = mb.gravityTorques();
  const double ref[6] = {0, 11.7135, 5.7644, 0.2636, 0, 0};
  ASSERT_EQ(g.size(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(g[i], ref[i], 1e-3) << "joint " << i;
}

TEST(Multibody, JointReactionAxialComponentIsTheHoldingTorque) {
  // Static equilibrium: the moment a joint transmits, projected on its axis, is g_j(q).
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  Multibody mb(sc.robot);
  RobotState s = sc.state;
  s.q << 0.2, -1.9, -1.4, -2.4, -1.3, 0.5;
  mb.setState(s);
  Eigen::VectorXd g = mb.gravityTorques();
  auto W = mb.jointReactions();
  for (size_t j = 0; j < 6; ++j) {
    const Joint& J = sc.robot.joints[j];
    // the joint axis in the world: parent frame * origin * axis
    std::string parent = J.parent;
    Eigen::Matrix3d Rp = mb.linkRotation(parent);
    Eigen::Vector3d axis = Rp * J.origin.R * J.axis;
    double axial = W[j].tail<3>().dot(axis);
    EXPECT_NEAR(axial, g[static_cast<Eigen::Index>(j)], 1e-9) << "joint " << j;
    // total force = weight of the subtree (closed form: sum of masses outboard * 9.81)
    double m = 0;
    for (size_t k = j; k < 6; ++k) m += sc.robot.links[k].mass;
    EXPECT_NEAR(W[j][2], m * 9.81, 1e-9);
  }
}

TEST(Multibody, StandardAndModifiedDhPlanar2RGiveTheSameClosedForm) {
  // planar 2R: standard rows (a = l1, l2); modified rows (a_{i-1} = 0, l1) with the tool at x = l2.
  const char* std_dh = R"({"format": "hs-tool/robot/1", "name": "dh-std",
    "links": [{"name": "a", "mass": 1, "shape": {"type": "sphere", "radius": 0.05}},
              {"name": "b", "mass": 1, "shape": {"type": "sphere", "radius": 0.05}}],
    "joints": [{"name": "j1", "parent": "base", "child": "a"}, {"name": "j2", "parent": "a", "child": "b"}],
    "dh": {"convention": "standard", "rows": [{"a": 0.5, "d": 0, "alpha": 0}, {"a": 0.3, "d": 0, "alpha": 0}]},
    "tool": {"link": "b"}})";
  const char* mod_dh = R"({"format": "hs-tool/robot/1", "name": "dh-mod",
    "links": [{"name": "a", "mass": 1, "shape": {"type": "sphere", "radius": 0.05}},
              {"name": "b", "mass": 1, "shape": {"type": "sphere", "radius": 0.05}}],
    "joints": [{"name": "j1", "parent": "base", "child": "a"}, {"name": "j2", "parent": "a", "child": "b"}],
    "dh": {"convention": "modified", "rows": [{"a": 0, "d": 0, "alpha": 0}, {"a": 0.5, "d": 0, "alpha": 0}]},
    "tool": {"link": "b", "xyz": [0.3, 0, 0]}})";
  for (const char* txt : {std_dh, mod_dh}) {
    RobotModel r = robot(txt);
    Multibody mb(r);
    Eigen::VectorXd q(2);
    q << 0.9, 0.6;
    mb.setArmQ(q);
    Eigen::Vector3d p = mb.toolInWorld();
    EXPECT_NEAR(p.x(), 0.5 * std::cos(0.9) + 0.3 * std::cos(1.5), 1e-12) << r.name;
    EXPECT_NEAR(p.y(), 0.5 * std::sin(0.9) + 0.3 * std::sin(1.5), 1e-12) << r.name;
  }
}

TEST(Multibody, PrismaticJointHoldsItsWeightAndNonZAxisRevolute) {
  // A 3 kg slider moving along world z under g = -9.81 z needs 29.43 N; a pin about x then a point
  // at y = 0.2 m rotates into z: closed form p = (0, 0.2 cos q, 0.2 sin q) + slider offset.
  RobotModel r = robot(R"({"format": "hs-tool/robot/1", "name": "pz", "gravity": [0, 0, -9.81],
    "links": [{"name": "s", "mass": 3, "shape": {"type": "box", "size": [0.1, 0.1, 0.1]}},
              {"name": "p", "mass": 1, "com": [0, 0.2, 0], "inertia": {"ixx": 0.01, "iyy": 0.01, "izz": 0.01}}],
    "joints": [{"name": "lift", "type": "prismatic", "parent": "base", "child": "s", "axis": [0, 0, 1]},
               {"name": "roll", "parent": "s", "child": "p", "axis": [1, 0, 0]}],
    "tool": {"link": "p", "xyz": [0, 0.2, 0]}})");
  Multibody mb(r);
  Eigen::VectorXd q(2);
  q << 0.25, 0.5;
  mb.setArmQ(q);
  Eigen::Vector3d p = mb.toolInWorld();
  EXPECT_NEAR(p.x(), 0, 1e-12);
  EXPECT_NEAR(p.y(), 0.2 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(p.z(), 0.25 + 0.2 * std::sin(0.5), 1e-12);
  Eigen::VectorXd g = mb.gravityTorques();
  EXPECT_NEAR(g[0], 4 * 9.81, 1e-9);                        // both bodies ride on the slider
  EXPECT_NEAR(g[1], 1 * 9.81 * 0.2 * std::cos(0.5), 1e-9);  // m g r cos q
}

TEST(Multibody, MovingBaseTranslationBlockIsTotalMass) {
  // planar-free base: the x/y translation block of M is the total mass (closed form: momentum).
  RobotModel r = robot(R"({"format": "hs-tool/robot/1", "name": "mb",
    "base": {"type": "planar-free", "mass": 20, "shape": {"type": "box", "size": [0.5, 0.4, 0.2]}},
    "links": [{"name": "l1", "mass": 3, "shape": {"type": "rod", "length": 1}}],
    "joints": [{"name": "j1", "parent": "base", "child": "l1"}]})");
  Multibody mb(r);
  ASSERT_EQ(mb.nu(), 4);
  EXPECT_EQ(mb.coordinateNames()[0], "base_yaw");
  EXPECT_EQ(mb.coordinateNames()[3], "j1");
  Eigen::MatrixXd M = mb.massMatrix();
  EXPECT_NEAR(M(1, 1), 23, 1e-12);
  EXPECT_NEAR(M(2, 2), 23, 1e-12);
  EXPECT_NEAR(M(1, 2), 0, 1e-12);
  // yaw inertia: base box (m (a^2+b^2)/12) + rod about its end (m L^2 / 3)
  EXPECT_NEAR(M(0, 0), 20 * (0.25 + 0.16) / 12 + 3.0 / 3.0, 1e-12);
}

namespace {

// A wheeled base (box 20 kg, 0.5 x 0.4 m, CoM on the axle midpoint = base frame origin) carrying one
// point mass m at L along the link's x axis (no inertia of its own); joint j1 at the base origin.
RobotModel pointMassOnBase(const std::string& type, double m, double L) {
  Json j = Json::parse(R"({"format": "hs-tool/robot/1", "name": "pm",
    "base": {"type": "diff-drive", "mass": 20, "shape": {"type": "box", "size": [0.5, 0.4, 0.2]},
             "wheel_radius": 0.1, "track": 0.4},
    "links": [{"name": "l1", "mass": 1, "com": [1, 0, 0], "inertia": {"ixx": 0, "iyy": 0, "izz": 0}}],
    "joints": [{"name": "j1", "parent": "base", "child": "l1"}]})");
  j["base"]["type"] = type;
  if (type != "diff-drive") {
    j["base"].erase("wheel_radius");
    j["base"].erase("track");
  }
  j["links"][0]["mass"] = m;
  j["links"][0]["com"][0] = L;
  return parseRobot(j, "inline.json");
}

}  // namespace

TEST(Multibody, DiffDriveNoSlipEffectiveMassMatchesHandDerivation) {
  // Hand derivation (issue 14 item 1). Base: mass mb, yaw inertia Ib = mb (a^2 + b^2) / 12 about its
  // origin (= its CoM = the axle midpoint); the arm (j1 held) is a point mass m at L along the heading
  // psi. The contact point is on the arm at d from the base origin.
  //  * No-slip (diff-drive: base origin velocity v along the heading, yaw rate w): the point mass moves
  //    at (v, w L) in heading axes, so T = (mb + m) v^2 / 2 + (Ib + m L^2) w^2 / 2 (no coupling); the
  //    contact point at (v, w d). Forward: m_e = mb + m. Sideways: m_e = (Ib + m L^2) / d^2.
  //  * Sliding (planar-free): one rigid body of mass M = mb + m, CoM at x_c = m L / M, inertia about
  //    it I_c = Ib + mb x_c^2 + m (L - x_c)^2: forward m_e = M, sideways 1/m_e = 1/M + (d - x_c)^2 / I_c.
  const double mb = 20, Ib = 20 * (0.25 + 0.16) / 12, m = 5, L = 1, psi = 0.5236;
  const Eigen::Vector3d fwd(std::cos(psi), std::sin(psi), 0), side(-std::sin(psi), std::cos(psi), 0);
  RobotState s;
  s.q = Eigen::VectorXd::Zero(1);
  s.qdot = Eigen::VectorXd::Zero(1);
  s.base_yaw = psi;
  s.base_x = 0.3;
  s.base_y = -0.2;
  const double M = mb + m, xc = m * L / M, Ic = Ib + mb * xc * xc + m * (L - xc) * (L - xc);
  for (double d : {0.1, 0.5, 1.0}) {
    RobotModel dd = pointMassOnBase("diff-drive", m, L), pf = pointMassOnBase("planar-free", m, L);
    Multibody a(dd), b(pf);
    a.setState(s);
    b.setState(s);
    const Eigen::Vector3d p(d, 0, 0);
    EXPECT_NEAR(*a.effectiveMassAt("l1", p, fwd, {0}, true), mb + m, 1e-9 * (mb + m)) << "d = " << d;
    const double side_dd = (Ib + m * L * L) / (d * d);
    EXPECT_NEAR(*a.effectiveMassAt("l1", p, side, {0}, true), side_dd, 1e-9 * side_dd) << "d = " << d;
    EXPECT_NEAR(*b.effectiveMassAt("l1", p, fwd, {0}, true), M, 1e-9 * M) << "d = " << d;
    const double side_pf = 1 / (1 / M + (d - xc) * (d - xc) / Ic);
    EXPECT_NEAR(*b.effectiveMassAt("l1", p, side, {0}, true), side_pf, 1e-9 * side_pf) << "d = " << d;
    // with the base braked both are immovable
    EXPECT_FALSE(a.effectiveMassAt("l1", p, side, {0}, false).has_value());
  }
  // d = 0.1 m, the case of the issue: the no-slip base is ~24x heavier sideways than a sliding one
  // (568 kg against 23.7 kg)
}

TEST(Multibody, DiffDriveNoSlipEffectiveMassWithTheArmAcrossTheHeading) {
  // Hand derivation: the arm turned 90 deg (q1 = pi/2), the point mass at (0, L) in heading axes: its
  // velocity is (v - w L, 0), so T = (mb + m) v^2 / 2 - m L v w + (Ib + m L^2) w^2 / 2, i.e.
  // M_z = [[mb + m, -m L], [-m L, Ib + m L^2]] over z = (v, w). A contact point at (0, d) moves at
  // (v - w d, 0): a forward hit has J_z = (1, -d) and 1/m_e = J_z M_z^-1 J_z^T; a sideways hit (along
  // the arm) meets nothing that moves: immovable.
  const double mb = 20, Ib = 20 * (0.25 + 0.16) / 12, m = 5, L = 1, d = 0.6;
  RobotModel dd = pointMassOnBase("diff-drive", m, L);
  Multibody a(dd);
  RobotState s;
  s.q = Eigen::VectorXd::Constant(1, M_PI / 2);
  s.qdot = Eigen::VectorXd::Zero(1);
  a.setState(s);
  const double m11 = mb + m, m12 = -m * L, m22 = Ib + m * L * L, det = m11 * m22 - m12 * m12;
  const double j1 = 1, j2 = -d;
  const double inv = (j1 * j1 * m22 - 2 * j1 * j2 * m12 + j2 * j2 * m11) / det;
  EXPECT_NEAR(*a.effectiveMassAt("l1", Eigen::Vector3d(d, 0, 0), Eigen::Vector3d::UnitX(), {0}, true), 1 / inv, 1e-9 / inv);
  EXPECT_FALSE(a.effectiveMassAt("l1", Eigen::Vector3d(d, 0, 0), Eigen::Vector3d::UnitY(), {0}, true).has_value());
}
