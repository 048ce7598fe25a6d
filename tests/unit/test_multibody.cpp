// The multibody builder against hand derivations and published check values.
#include <gtest/gtest.h>

#include <cmath>

#include "hstool/config.hpp"
#include "hstool/multibody.hpp"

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
    EXPECT_NEAR(J(5, k), 1.0, 1e-12);                                   // w_z = q1dot + q2dot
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
  EXPECT_NEAR(g[0], 4 * 9.81, 1e-9);                      // both bodies ride on the slider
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
