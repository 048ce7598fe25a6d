// URDF import (issue 18): cross-check against Orocos KDL (an independent dynamics library, test-only),
// hand-derived merges, bad URDFs, and the import-urdf JSON round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>

#include "hstool/analyses/info.hpp"
#include "hstool/core/error.hpp"
#include "hstool/geometry/geometry.hpp"
#include "hstool/model/config.hpp"
#include "hstool/model/urdf.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

std::string dataFile(const std::string& name) { return std::string(HSTOOL_SOURCE_DIR) + "/tests/data/urdf/" + name; }

// ---- urdfdom -> KDL, written here from the URDF spec and KDL's conventions (as ros/kdl_parser does it,
// research-17-18 sec. 4.3), not with any hs-tool code.
KDL::Frame kdlFrame(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Joint kdlJoint(const urdf::Joint& j) {
  const KDL::Frame F = kdlFrame(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::RotAxis);
  if (j.type == urdf::Joint::PRISMATIC) return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::TransAxis);
  return KDL::Joint(j.name, KDL::Joint::None);
}

KDL::RigidBodyInertia kdlInertia(const urdf::InertialSharedPtr& i) {
  if (!i) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame o = kdlFrame(i->origin);
  // KDL's RotationalInertia takes the diagonal first; the tensor is about the CoM in the inertial frame
  const KDL::RotationalInertia I_inertial(i->ixx, i->iyy, i->izz, i->ixy, i->ixz, i->iyz);
  const KDL::RotationalInertia I_link = (o.M * KDL::RigidBodyInertia(0, KDL::Vector::Zero(), I_inertial)).getRotationalInertia();
  return KDL::RigidBodyInertia(i->mass, o.p, I_link);
}

void addChildren(KDL::Tree& tree, const urdf::LinkConstSharedPtr& l) {
  for (const auto& c : l->child_links) {
    const urdf::Joint& j = *c->parent_joint;
    ASSERT_TRUE(tree.addSegment(KDL::Segment(c->name, kdlJoint(j), kdlFrame(j.parent_to_joint_origin_transform), kdlInertia(c->inertial)),
                                l->name));
    addChildren(tree, c);
  }
}

double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / std::max(ref.cwiseAbs().maxCoeff(), 1e-300);
}

struct Worst {
  double M = 0, g = 0, J = 0, p = 0;
};

// 100 random configurations within the joint limits: M(q), g(q), the tool Jacobian and the tool position.
Worst crossCheck(const std::string& file, const std::string& tip) {
  const urdf::ModelInterfaceSharedPtr um = urdf::parseURDFFile(file);
  EXPECT_TRUE(um);
  KDL::Tree tree(um->getRoot()->name);
  addChildren(tree, um->getRoot());
  KDL::Chain chain;
  EXPECT_TRUE(tree.getChain(um->getRoot()->name, tip, chain));
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainFkSolverPos_recursive fk(chain);

  const RobotModel r = loadUrdf(file, UrdfOptions{"", tip});
  EXPECT_EQ(r.dof(), chain.getNrOfJoints());
  EXPECT_TRUE(r.tool.has_value());
  Multibody mb(r);
  std::mt19937 rng(18);
  Worst w;
  const size_t n = r.dof();
  for (int k = 0; k < 100; ++k) {
    Eigen::VectorXd q(n);
    KDL::JntArray qk(n);
    for (size_t i = 0; i < n; ++i) {
      const auto& L = r.joints[i].limits;
      std::uniform_real_distribution<double> d(std::max(L.lower, -M_PI), std::min(L.upper, M_PI));
      q[i] = qk(i) = d(rng);
    }
    mb.setArmQ(q);
    KDL::JntSpaceInertiaMatrix Mk(n);
    KDL::JntArray gk(n);
    KDL::Jacobian Jk(n);
    KDL::Frame Fk;
    EXPECT_EQ(dyn.JntToMass(qk, Mk), 0);
    EXPECT_EQ(dyn.JntToGravity(qk, gk), 0);
    EXPECT_EQ(jac.JntToJac(qk, Jk), 0);
    EXPECT_GE(fk.JntToCart(qk, Fk), 0);
    w.M = std::max(w.M, relDiff(mb.rigidMassMatrix(), Mk.data));
    w.g = std::max(w.g, relDiff(mb.gravityTorques(), gk.data));
    w.J = std::max(w.J, relDiff(mb.frameJacobian(r.tool->link, r.tool->offset.p), Jk.data));
    w.p = std::max(w.p, relDiff(mb.toolInWorld(), Eigen::Vector3d(Fk.p.x(), Fk.p.y(), Fk.p.z())));
  }
  std::printf("KDL cross-check %s -> %s: worst relative difference M %.3g, g %.3g, J %.3g, tool position %.3g\n", file.c_str(), tip.c_str(),
              w.M, w.g, w.J, w.p);
  return w;
}

}  // namespace

// Independent reference: Orocos KDL 1.5.1 (ChainDynParam CRBA/RNE, ChainJntToJacSolver) on a tree built
// from urdfdom's model above.
TEST(Urdf, Ur5MatchesKdl) {
  const Worst w = crossCheck(dataFile("ur5_robot.urdf"), "tool0");
  EXPECT_LT(w.M, 1e-9);
  EXPECT_LT(w.g, 1e-9);
  EXPECT_LT(w.J, 1e-9);
  EXPECT_LT(w.p, 1e-9);
}

TEST(Urdf, PandaMatchesKdl) {
  // to the hand: link8 and panda_hand are fixed (merged into link7, the hand's rpy -pi/4 included)
  for (const char* tip : {"panda_hand", "panda_link8"}) {
    const Worst w = crossCheck(dataFile("panda.urdf"), tip);
    EXPECT_LT(w.M, 1e-9) << tip;
    EXPECT_LT(w.g, 1e-9) << tip;
    EXPECT_LT(w.J, 1e-9) << tip;
    EXPECT_LT(w.p, 1e-9) << tip;
  }
}

TEST(Urdf, Ur5FramesAndLimits) {
  UrdfExtras x;
  const RobotModel r = loadUrdf(dataFile("ur5_robot.urdf"), UrdfOptions{"", "tool0"}, &x);
  ASSERT_EQ(r.dof(), 6u);
  EXPECT_EQ(r.tool->link, "wrist_3_link");
  // tool0 is 0.0823 m along wrist_3's y (ur5_robot.urdf, wrist_3_link-tool0_fixed_joint)
  EXPECT_NEAR(r.tool->offset.p.y(), 0.0823, 1e-15);
  ASSERT_TRUE(x.frames.count("tool0"));
  EXPECT_EQ(x.frames.at("tool0").link, "wrist_3_link");
  EXPECT_EQ(x.frames.at("base_link").link, "base");
  EXPECT_EQ(x.frames.at("world").link, "base");
  // shoulder_pan_joint: +-6.28318530718 rad, 150 N m, 3.15 rad/s (ur5_robot.urdf)
  EXPECT_DOUBLE_EQ(r.joints[0].limits.upper, 6.28318530718);
  EXPECT_DOUBLE_EQ(r.joints[0].limits.torque, 150);
  EXPECT_DOUBLE_EQ(r.joints[0].limits.velocity, 3.15);
  // ee_link (massless, off the chain) leaves nothing out: no mass warning; the only warning is the
  // meshes' (every UR5 link's collision geometry is an STL mesh)
  ASSERT_EQ(x.warnings.size(), 1u);
  EXPECT_EQ(x.warnings[0].find("mesh collision geometry is not used"), 0u) << x.warnings[0];
  EXPECT_EQ(r.links[0].shape.type, ShapeType::None);
}

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  // a file per test and name (ctest runs the tests as parallel processes)
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto p = std::filesystem::temp_directory_path() / ("hstool_urdf_" + test + "_" + name + ".urdf");
  std::ofstream(p) << text;
  return p.string();
}

const char* kInertial =
    "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";

std::string robot(const std::string& body) { return "<robot name=\"r\">" + body + "</robot>"; }
std::string link(const std::string& name, bool inertial = true) {
  return "<link name=\"" + name + "\">" + (inertial ? kInertial : "") + "</link>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& extra = "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child + "\"/>" + extra +
         "</joint>";
}

// The InputError's text (file + element + message), or "" if the load passed.
std::string loadError(const std::string& name, const std::string& xml, const UrdfOptions& opt = {}) {
  const std::string f = writeTemp(name, xml);
  try {
    loadUrdf(f, opt);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f);
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Urdf, BadUrdfsNameTheElement) {
  const std::string ok = link("b") + link("l1") + joint("j1", "revolute", "b", "l1");
  EXPECT_NE(loadError("malformed", "<robot name=\"r\"><link name=\"a\">").find("invalid URDF"), std::string::npos);
  EXPECT_NE(loadError("noparent", robot(link("b") + link("l1") + joint("j1", "revolute", "zz", "l1"))).find("zz"), std::string::npos);
  EXPECT_NE(
      loadError("loop", robot(link("a") + link("c") + joint("j1", "revolute", "a", "c") + joint("j2", "revolute", "c", "a"))).find("root"),
      std::string::npos);
  EXPECT_NE(loadError("balltype", robot(link("b") + link("l1") + joint("jball", "ball", "b", "l1"))).find("jball"), std::string::npos);
  EXPECT_NE(loadError("floating", robot(link("b") + link("l1") + joint("jf", "floating", "b", "l1", ""))).find("joint[@name='jf']"),
            std::string::npos);
  EXPECT_NE(
      loadError("planar", robot(link("b") + link("l1") + joint("jp", "planar", "b", "l1", "<axis xyz=\"0 0 1\"/>"))).find("planar-free"),
      std::string::npos);
  EXPECT_NE(
      loadError("mimic",
                robot(ok + link("l2") +
                      joint("j2", "revolute", "l1", "l2",
                            "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"j1\"/>")))
          .find("joint[@name='j2']/mimic"),
      std::string::npos);
  EXPECT_NE(loadError("noinertial", robot(link("b") + link("l1", false) + joint("j1", "revolute", "b", "l1"))).find("link[@name='l1']"),
            std::string::npos);
  const std::string bad_tensor =
      "<link name=\"l1\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.5\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link>";
  EXPECT_NE(
      loadError("triangle", robot(link("b") + bad_tensor + joint("j1", "revolute", "b", "l1"))).find("link[@name='l1']/inertial/inertia"),
      std::string::npos);
  const std::string neg_mass =
      "<link name=\"l1\"><inertial><mass value=\"-1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link>";
  EXPECT_NE(loadError("negmass", robot(link("b") + neg_mass + joint("j1", "revolute", "b", "l1"))).find("link[@name='l1']/inertial/mass"),
            std::string::npos);
  const std::string nan_mass = "<link name=\"l1\"><inertial><mass value=\"abc\"/></inertial></link>";
  EXPECT_NE(loadError("badmass", robot(link("b") + nan_mass + joint("j1", "revolute", "b", "l1"))).find("invalid URDF"), std::string::npos);
  EXPECT_NE(loadError("noroot", robot(ok), UrdfOptions{"nope", ""}).find("link[@name='nope']"), std::string::npos);
  EXPECT_NE(loadError("tipnotbelow", robot(ok + link("l2") + joint("j2", "revolute", "b", "l2")), UrdfOptions{"l1", "l2"}).find("l2"),
            std::string::npos);
  EXPECT_NE(loadError("zeroaxis", robot(link("b") + link("l1") +
                                        joint("j1", "revolute", "b", "l1",
                                              "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>")))
                .find("joint[@name='j1']/axis"),
            std::string::npos);
  EXPECT_NE(loadError("lowerupper", robot(link("b") + link("l1") +
                                          joint("j1", "revolute", "b", "l1",
                                                "<axis xyz=\"0 0 1\"/><limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>")))
                .find("joint[@name='j1']/limit"),
            std::string::npos);
  EXPECT_NE(loadError("movingbase", robot(link("w") + link("base") + joint("j1", "revolute", "w", "base"))).find("link[@name='base']"),
            std::string::npos);
  const std::string zero_box =
      std::string("<link name=\"l1\">") + kInertial + "<collision><geometry><box size=\"0.1 0 0.1\"/></geometry></collision></link>";
  EXPECT_NE(
      loadError("zerobox", robot(link("b") + zero_box + joint("j1", "revolute", "b", "l1"))).find("link[@name='l1']/collision[1]/geometry"),
      std::string::npos);
  EXPECT_EQ(loadError("good", robot(ok)), "");
}

TEST(Urdf, PandaWholeTreeRefusesTheMimicFinger) {
  // the fingers' second joint mimics the first (panda.urdf): refused, with the way out (--tip)
  try {
    loadUrdf(dataFile("panda.urdf"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("panda_finger_joint2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--tip"), std::string::npos);
  }
}

// Hand derivation: link l1 carries 1 kg with I = diag(0.1, 0.2, 0.3) in an inertial frame yawed by
// +90 deg (R = Rz(pi/2): x_in = y_link) at CoM (0, 0, 0); a fixed child l2 at xyz (1, 0, 0) carries a
// point mass of 2 kg at its origin. Merged: m = 3, CoM = (2/3, 0, 0); about that CoM, l1's rotated
// tensor is diag(0.2, 0.1, 0.3) and the parallel-axis terms are m_i d_i^2 on yy and zz with
// d_1 = 2/3, d_2 = 1/3: 1 (4/9) + 2 (1/9) = 2/3. So ixx 0.2, iyy 0.1 + 2/3, izz 0.3 + 2/3.
TEST(Urdf, FixedChildMergedByParallelAxis) {
  const std::string l1 =
      "<link name=\"l1\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 1.5707963267948966\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.1\" iyy=\"0.2\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
  const std::string l2 =
      "<link name=\"l2\"><inertial><mass value=\"2\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link>";
  const std::string f = writeTemp("merge", robot(link("b") + l1 + l2 + joint("j1", "continuous", "b", "l1", "<axis xyz=\"0 0 1\"/>") +
                                                 joint("jf", "fixed", "l1", "l2", "<origin xyz=\"1 0 0\" rpy=\"0 0 0\"/>")));
  UrdfExtras x;
  const RobotModel r = loadUrdf(f, UrdfOptions{"", "l2"}, &x);
  ASSERT_EQ(r.links.size(), 1u);
  const Link& L = r.links[0];
  EXPECT_NEAR(L.mass, 3.0, 1e-15);
  EXPECT_NEAR(L.com.x(), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(L.inertia.ixx, 0.2, 1e-15);
  EXPECT_NEAR(L.inertia.iyy, 0.1 + 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(L.inertia.izz, 0.3 + 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(L.inertia.ixy, 0.0, 1e-15);
  // continuous: no position limits
  EXPECT_LE(r.joints[0].limits.lower, -1e9);
  EXPECT_GE(r.joints[0].limits.upper, 1e9);
  // the tool is l2's frame on l1; l2 alone is a point mass but merged it is not: no warning
  EXPECT_EQ(r.tool->link, "l1");
  EXPECT_NEAR(r.tool->offset.p.x(), 1.0, 1e-15);
  EXPECT_TRUE(x.warnings.empty());
}

TEST(Urdf, PointMassAcceptedWithAWarning) {
  const std::string pm =
      "<link name=\"l1\"><inertial><origin xyz=\"0.3 0.7 -0.2\" rpy=\"0.1 0.2 0.3\"/><mass value=\"2\"/><inertia ixx=\"0\" iyy=\"0\" "
      "izz=\"0\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link>";
  const std::string f = writeTemp(
      "pointmass",
      robot(link("b") + pm +
            joint("j1", "revolute", "b", "l1",
                  "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><dynamics damping=\"0.5\"/>")));
  UrdfExtras x;
  const RobotModel r = loadUrdf(f, {}, &x);
  ASSERT_EQ(x.warnings.size(), 1u);
  EXPECT_NE(x.warnings[0].find("point mass"), std::string::npos);
  // an offset, rotated point mass stays exactly a point mass at its offset
  EXPECT_EQ(r.links[0].inertia.matrix(), Eigen::Matrix3d::Zero());
  EXPECT_DOUBLE_EQ(r.links[0].com.y(), 0.7);
  EXPECT_DOUBLE_EQ(r.joints[0].damping, 0.5);
  EXPECT_DOUBLE_EQ(r.joints[0].limits.torque, 1.0);
}

// Collision primitives (URDF spec: a box centred on its origin, a sphere at it, a cylinder along the
// origin's z, centred) as hs-tool shapes in the body frame; every expected point below is a hand
// calculation from the element's origin.
TEST(Urdf, CollisionPrimitivesBecomeShapes) {
  auto coll = [](const std::string& origin, const std::string& geom) {
    return "<collision><origin " + origin + "/><geometry>" + geom + "</geometry></collision>";
  };
  auto body = [](const std::string& name, const std::string& extra) {
    return "<link name=\"" + name + "\">" + std::string(kInertial) + extra + "</link>";
  };
  const std::string xml = robot(
      link("b") +
      // l1: one box yawed by 90 deg at (0.1, 0.2, 0.3)
      body("l1", coll("xyz=\"0.1 0.2 0.3\" rpy=\"0 0 1.5707963267948966\"", "<box size=\"0.1 0.2 0.3\"/>")) +
      // l2: a cylinder along z, 0.4 long, centred at z = 0.2: its axis runs from the origin to (0, 0, 0.4)
      body("l2", coll("xyz=\"0 0 0.2\" rpy=\"0 0 0\"", "<cylinder length=\"0.4\" radius=\"0.05\"/>")) +
      // l3: a box (0.2 cube at the origin) and a sphere (r 0.1 at x = 0.5): one enclosing box
      body("l3", coll("xyz=\"0 0 0\" rpy=\"0 0 0\"", "<box size=\"0.2 0.2 0.2\"/>") +
                     coll("xyz=\"0.5 0 0\" rpy=\"0 0 0\"", "<sphere radius=\"0.1\"/>")) +
      // l4: no geometry of its own; its fixed child l4c (at z = 1) has a sphere at its origin
      body("l4", "") + body("l4c", coll("xyz=\"0 0 0\" rpy=\"0 0 0\"", "<sphere radius=\"0.05\"/>")) +
      // l5: a mesh only
      body("l5", coll("xyz=\"0 0 0\" rpy=\"0 0 0\"", "<mesh filename=\"package://x/l5.stl\"/>")) + joint("j1", "revolute", "b", "l1") +
      joint("j2", "revolute", "l1", "l2") + joint("j3", "revolute", "l2", "l3") + joint("j4", "revolute", "l3", "l4") +
      joint("jf", "fixed", "l4", "l4c", "<origin xyz=\"0 0 1\" rpy=\"0 0 0\"/>") + joint("j5", "revolute", "l4", "l5"));
  const std::string f = writeTemp("collision", xml);
  UrdfExtras x;
  const RobotModel r = loadUrdf(f, {}, &x);
  ASSERT_EQ(r.links.size(), 5u);
  auto core = [&](int i) { return *shapeCore(r.links[static_cast<size_t>(i)].shape); };
  // l1: the corner (+0.05, +0.1, +0.15) of the box -> Rz(90) (x, y) -> (-y, x): (-0.1, 0.05, 0.15) + (0.1, 0.2, 0.3)
  const ConvexCore c1 = core(0);
  ASSERT_EQ(c1.vertices.size(), 8u);
  EXPECT_EQ(r.links[0].shape.type, ShapeType::Box);
  EXPECT_LT((c1.vertices[7] - Eigen::Vector3d(0.0, 0.25, 0.45)).norm(), 1e-12);
  EXPECT_LT((r.links[0].shape.centroid() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
  // the URDF's inertial, not the shape's, gives the mass properties
  EXPECT_DOUBLE_EQ(r.links[0].inertia.ixx, 0.1);
  EXPECT_EQ(r.links[0].com, Eigen::Vector3d::Zero());
  // l2: a capsule core from (0, 0, 0) to (0, 0, 0.4), radius 0.05
  const ConvexCore c2 = core(1);
  EXPECT_EQ(r.links[1].shape.type, ShapeType::Cylinder);
  EXPECT_LT(c2.vertices[0].norm(), 1e-15);
  EXPECT_LT((c2.vertices[1] - Eigen::Vector3d(0, 0, 0.4)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(c2.radius, 0.05);
  EXPECT_EQ(r.links[1].shape.extentX(), 0.0);  // its axis is not the link's x: points are given as xyz
  // l3: x from -0.1 to 0.6, y and z from -0.1 to 0.1
  EXPECT_EQ(r.links[2].shape.type, ShapeType::Box);
  EXPECT_LT((r.links[2].shape.size - Eigen::Vector3d(0.7, 0.2, 0.2)).norm(), 1e-15);
  EXPECT_LT((r.links[2].shape.origin.p - Eigen::Vector3d(0.25, 0, 0)).norm(), 1e-15);
  // l4: the fixed child's sphere, at (0, 0, 1) in l4
  EXPECT_EQ(r.links[3].shape.type, ShapeType::Sphere);
  EXPECT_LT((core(3).vertices[0] - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  // l5: the mesh is not used
  EXPECT_EQ(r.links[4].shape.type, ShapeType::None);
  ASSERT_EQ(x.warnings.size(), 2u);
  EXPECT_NE(x.warnings[0].find("link 'l3': its 2 collision primitives are enclosed by one box"), std::string::npos) << x.warnings[0];
  EXPECT_NE(x.warnings[1].find("mesh collision geometry is not used"), std::string::npos) << x.warnings[1];
  EXPECT_NE(x.warnings[1].find("'l5'"), std::string::npos) << x.warnings[1];
  // the imported JSON ("shape" with "origin") loads to the same geometry
  const RobotModel j = parseRobot(Json::parse(urdfToRobotJson(f, {}).dump()), "imported.json");
  for (int i = 0; i < 4; ++i) {
    const ConvexCore a = core(i), b = *shapeCore(j.links[static_cast<size_t>(i)].shape);
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    for (size_t k = 0; k < a.vertices.size(); ++k) EXPECT_LT((a.vertices[k] - b.vertices[k]).norm(), 1e-12) << i << " " << k;
    EXPECT_EQ(a.radius, b.radius);
  }
}

// A JSON shape with an origin: centroid and inertia follow it (hand calculation: a rod of 2 m, 3 kg,
// yawed by 90 deg at (1, 0, 0): centroid (1, 0, 0) + Rz(90) (1, 0, 0) = (1, 1, 0); about it the rod's
// iyy = izz = 3 * 4 / 12 = 1 along its own axes become ixx = 1, iyy = 0, izz = 1).
TEST(Urdf, JsonShapeOrigin) {
  Json doc = Json::parse(R"({"format": "hs-tool/robot/1", "name": "r", "gravity": [0, 0, -9.81],
    "links": [{"name": "l1", "mass": 3, "shape": {"type": "rod", "length": 2,
               "origin": {"xyz": [1, 0, 0], "rpy": [0, 0, 1.5707963267948966]}}}],
    "joints": [{"name": "j1", "type": "revolute", "parent": "base", "child": "l1", "axis": [0, 0, 1]}]})");
  const RobotModel r = parseRobot(doc, "origin.json");
  EXPECT_LT((r.links[0].com - Eigen::Vector3d(1, 1, 0)).norm(), 1e-15);
  EXPECT_NEAR(r.links[0].inertia.ixx, 1.0, 1e-15);
  EXPECT_NEAR(r.links[0].inertia.iyy, 0.0, 1e-15);
  EXPECT_NEAR(r.links[0].inertia.izz, 1.0, 1e-15);
  EXPECT_NEAR(r.links[0].inertia.ixy, 0.0, 1e-15);
  doc["links"][0]["shape"]["origin"]["rpy"] = {0, 0};
  try {
    parseRobot(doc, "origin.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/links/0/shape/origin/rpy");
  }
}

// The import-urdf round trip: the written JSON, loaded by the JSON loader, is the same model.
TEST(Urdf, ImportedJsonRoundTrip) {
  for (const auto& [file, tip] : {std::pair<std::string, std::string>{"ur5_robot.urdf", "tool0"}, {"panda.urdf", "panda_link8"}}) {
    const UrdfOptions opt{"", tip};
    const RobotModel a = loadUrdf(dataFile(file), opt);
    const auto out = std::filesystem::temp_directory_path() / ("hstool_roundtrip_" + tip + ".json");
    std::ofstream(out) << urdfToRobotJson(dataFile(file), opt).dump(2);
    const RobotModel b = loadRobot(out.string());
    ASSERT_EQ(a.dof(), b.dof());
    Multibody ma(a), mb(b);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-1, 1);
    for (int k = 0; k < 10; ++k) {
      Eigen::VectorXd q(a.dof());
      for (auto& x : q) x = d(rng);
      ma.setArmQ(q);
      mb.setArmQ(q);
      EXPECT_EQ(relDiff(mb.rigidMassMatrix(), ma.rigidMassMatrix()), 0.0) << file;
      EXPECT_EQ(relDiff(mb.gravityTorques(), ma.gravityTorques()), 0.0) << file;
      EXPECT_EQ(relDiff(mb.toolInWorld(), ma.toolInWorld()), 0.0) << file;
      // and hs-tool info's whole output (M, g, the tool pose and Jacobian, masses) is the same
      RobotState st;
      st.q = q;
      st.qdot = Eigen::VectorXd::Zero(a.dof());
      OJson ia = toJson(a, analyseInfo(a, st)), ib = toJson(b, analyseInfo(b, st));
      for (OJson* j : {&ia, &ib}) j->erase("file");
      EXPECT_EQ(ia.dump(), ib.dump()) << file;
    }
  }
}

// The UR5's kinematics against its standard DH parameters (UR's series-3 DH table: d1 0.089159,
// a2 -0.425, a3 -0.39225, d4 0.10915, d5 0.09465, d6 0.0823; alpha pi/2, 0, 0, pi/2, -pi/2, 0; zero
// joint offsets), written here: T = prod Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i) gives tool0 in UR's `base`
// frame (research-17-18 sec. 5.1). hs-tool's base is base_link; `base` is a merged frame on it.
TEST(Urdf, Ur5ToolMatchesDh) {
  UrdfExtras x;
  const RobotModel r = loadUrdf(dataFile("ur5_robot.urdf"), UrdfOptions{"", "tool0"}, &x);
  const Transform base = x.frames.at("base").offset;  // UR's base frame in base_link (Rz(pi))
  ASSERT_EQ(x.frames.at("base").link, "base");
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823}, a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Multibody mb(r);
  for (const Eigen::VectorXd& q :
       {Eigen::VectorXd(Eigen::VectorXd::Zero(6)), Eigen::VectorXd((Eigen::VectorXd(6) << 0.3, -1.2, 1.7, -0.4, 2.1, -0.9).finished())}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i)
      T = T * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(a[i], 0, d[i]) *
          Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
    mb.setArmQ(q);
    const Eigen::Vector3d p_base = base.inverse().apply(mb.toolInWorld());
    EXPECT_LT((p_base - T.translation()).norm(), 1e-10) << q.transpose();
    const Eigen::Matrix3d R_base = base.R.transpose() * mb.linkRotation(r.tool->link) * r.tool->offset.R;
    EXPECT_LT((R_base - T.rotation()).cwiseAbs().maxCoeff(), 1e-10) << q.transpose();
  }
  // at q = 0 tool0 in `base` is (-0.81725, -0.19145, -0.00549) m (the same table: a2 + a3, -(d4 + d6), d1 - d5)
  mb.setArmQ(Eigen::VectorXd::Zero(6));
  const Eigen::Vector3d p0 = base.inverse().apply(mb.toolInWorld());
  EXPECT_NEAR(p0.x(), -0.81725, 1e-10);
  EXPECT_NEAR(p0.y(), -0.19145, 1e-10);
  EXPECT_NEAR(p0.z(), -0.005491, 1e-10);
}

// ---- the robot overlay on a URDF (docs/formats.md, "Robot overlay on a URDF")

namespace {

std::string shippedFile(const std::string& name) { return std::string(HSTOOL_SOURCE_DIR) + "/configs/" + name; }

/// A test overlay in the temporary directory (its "urdf" an absolute path; the shipped overlays test
/// a relative one).
std::string overlayPath(const std::string& tag) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return (std::filesystem::temp_directory_path() / ("hstool_test_overlay_" + test + "_" + tag + ".json")).string();
}
std::string writeOverlay(const std::string& tag, const Json& overlay) {
  const std::string path = overlayPath(tag);
  std::ofstream(path) << overlay.dump(2);
  return path;
}

Json ur5Overlay() {
  return Json{{"format", "hs-tool/robot/1"}, {"name", "ur5-test"}, {"urdf", shippedFile("robots/urdf/ur5_robot.urdf")}, {"tip", "tool0"}};
}

/// The InputError of loading `overlay`: its file, pointer and message.
InputError overlayError(const std::string& tag, const Json& overlay) {
  const std::string path = writeOverlay(tag, overlay);
  try {
    loadRobot(path);
  } catch (const InputError& e) {
    std::filesystem::remove(path);
    return e;
  }
  std::filesystem::remove(path);
  ADD_FAILURE() << tag << ": no error";
  return InputError("", "", "");
}

}  // namespace

// The shipped UR5 overlay equals import-urdf's JSON with the same edits written by hand here.
TEST(UrdfOverlay, EqualsTheImportWithTheSameEdits) {
  const RobotModel a = loadRobot(shippedFile("robots/ur5.json"));
  OJson doc = urdfToRobotJson(shippedFile("robots/urdf/ur5_robot.urdf"), UrdfOptions{"", "tool0"});
  doc["name"] = "ur5";
  for (auto& j : doc["joints"])
    if (j["name"] == "elbow_joint") j["mode"] = "hybrid", j["clutch"] = OJson{{"release_time", 0.045}};
  for (auto& l : doc["links"])
    if (l["name"] == "forearm_link") l["cover"] = OJson{{"thickness", 0.06}, {"stiffness", 800}, {"damping", 100}};
  const auto out = std::filesystem::temp_directory_path() / "hstool_overlay_ur5_expected.json";
  std::ofstream(out) << doc.dump(2);
  const RobotModel b = loadRobot(out.string());
  ASSERT_EQ(a.dof(), 6u);
  ASSERT_EQ(b.dof(), 6u);
  EXPECT_EQ(a.joints[2].mode, JointMode::Hybrid);
  EXPECT_EQ(a.joints[2].release_time, 0.045);
  ASSERT_TRUE(a.links[2].cover.has_value());
  EXPECT_EQ(a.links[2].cover->stiffness, 800.0);
  EXPECT_EQ(a.file, shippedFile("robots/ur5.json"));
  Multibody ma(a), mb(b);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd q(6);
    for (auto& x : q) x = d(rng);
    ma.setArmQ(q);
    mb.setArmQ(q);
    EXPECT_EQ(relDiff(ma.rigidMassMatrix(), mb.rigidMassMatrix()), 0.0);
    EXPECT_EQ(relDiff(ma.massMatrix(), mb.massMatrix()), 0.0);
    EXPECT_EQ(relDiff(ma.gravityTorques(), mb.gravityTorques()), 0.0);
    EXPECT_EQ(relDiff(ma.toolInWorld(), mb.toolInWorld()), 0.0);
  }
}

// Overlay limits merge key by key over the URDF's (elbow_joint: +-pi, 3.15 rad/s, 150 N m in the URDF).
TEST(UrdfOverlay, LimitsMergeOverTheUrdfs) {
  Json o = ur5Overlay();
  o["joints"]["elbow_joint"]["limits"] = Json{{"upper_deg", 90}, {"torque", 100}};
  const std::string path = writeOverlay("limits", o);
  const RobotModel r = loadRobot(path);
  std::filesystem::remove(path);
  const JointLimits& L = r.joints[2].limits;
  EXPECT_NEAR(L.upper, M_PI / 2, 1e-15);
  EXPECT_EQ(L.torque, 100.0);
  EXPECT_NEAR(L.lower, -M_PI, 1e-12);    // the URDF's lower="-3.14159265359"
  EXPECT_NEAR(L.velocity, 3.15, 1e-12);  // the URDF's velocity="3.15"
}

TEST(UrdfOverlay, ErrorsNameTheOverlayAndItsPath) {
  struct Case {
    std::string tag;
    std::function<void(Json&)> edit;
    std::string pointer, says;
  };
  const std::vector<Case> cases = {
      {"jname", [](Json& o) { o["joints"]["elbow_jiont"]["mode"] = "passive"; }, "/joints/elbow_jiont", "elbow_joint"},
      {"mode", [](Json& o) { o["joints"]["elbow_joint"]["mode"] = "hybird"; }, "/joints/elbow_joint/mode", "hybrid"},
      {"clutch", [](Json& o) { o["joints"]["elbow_joint"]["mode"] = "hybrid"; }, "/joints/elbow_joint/clutch", "release_time"},
      {"key", [](Json& o) { o["joints"]["elbow_joint"]["mdoe"] = "passive"; }, "/joints/elbow_joint/mdoe", "mode"},
      {"limit", [](Json& o) { o["joints"]["elbow_joint"]["limits"]["torqe"] = 1; }, "/joints/elbow_joint/limits/torqe", "torque"},
      {"cname",
       [](Json& o) {
         o["covers"]["forearm_lnik"] = Json{{"thickness", 0.01}};
       },
       "/covers/forearm_lnik", "forearm_link"},
      {"cfixed",
       [](Json& o) {
         o["covers"]["tool0"] = Json{{"thickness", 0.01}};
       },
       "/covers/tool0", "wrist_3_link"},
      {"cvalue",
       [](Json& o) {
         o["covers"]["forearm_link"] = Json{{"thickness", -0.01}, {"stiffness", 800}, {"damping", 100}};
       },
       "/covers/forearm_link/thickness", "> 0"},
      {"tool",
       [](Json& o) {
         o["tool"] = Json{{"link", "tool1"}};
       },
       "/tool/link", "tool0"},
      {"top", [](Json& o) { o["tipp"] = "tool0"; }, "/tipp", "tip"},
      {"links", [](Json& o) { o["links"] = Json::array(); }, "/links", "urdf"},
      {"jlist", [](Json& o) { o["joints"] = Json::array(); }, "/joints", "object"},
      {"nourdf", [](Json& o) { o["urdf"] = "no-such.urdf"; }, "/urdf", "no-such.urdf"},
      {"root", [](Json& o) { o["root"] = "base_lnik"; }, "/root", "did you mean 'base_link'"},
      {"tipname", [](Json& o) { o["tip"] = "tool1"; }, "/tip", "did you mean 'tool0'"},
      {"tipabove",
       [](Json& o) {
         o["root"] = "forearm_link";
         o["tip"] = "upper_arm_link";
       },
       "/tip", "not below the root link 'forearm_link'"},
  };
  for (const auto& c : cases) {
    Json o = ur5Overlay();
    c.edit(o);
    const InputError e = overlayError(c.tag, o);
    EXPECT_EQ(e.file(), overlayPath(c.tag)) << c.tag;
    EXPECT_EQ(e.pointer(), c.pointer) << c.tag << ": " << e.what();
    EXPECT_NE(e.message().find(c.says), std::string::npos) << c.tag << ": " << e.what();
  }
  // the overlay's own keys are refused in a plain JSON robot
  Json plain = Json::parse(urdfToRobotJson(shippedFile("robots/urdf/ur5_robot.urdf"), {}).dump());
  plain["tip"] = "tool0";
  EXPECT_THROW(parseRobot(plain, "plain.json"), InputError);
}

// --set robot.joints.NAME... on a scenario naming the overlay by path, as with a JSON robot.
TEST(UrdfOverlay, SetOverridesThroughAScenario) {
  const std::string sc = shippedFile("scenarios/ur5-speed-limit.json");
  const Scenario s = loadConfig(sc, {parseOverride("robot.joints.shoulder_pan_joint.mode=passive")});
  EXPECT_EQ(s.robot.joints[0].mode, JointMode::Passive);
  EXPECT_EQ(s.robot.joints[2].mode, JointMode::Hybrid);  // the overlay's own entry stays
  const Scenario s2 = loadConfig(sc, {parseOverride("robot.joints.elbow_joint.clutch.release_time=0.1")});
  EXPECT_EQ(s2.robot.joints[2].release_time, 0.1);
  try {
    loadConfig(sc, {parseOverride("robot.joints.elbow_joint.mode=active")});  // the clutch stays: refused
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), shippedFile("robots/ur5.json"));
    EXPECT_EQ(e.pointer(), "/joints/elbow_joint/clutch");
  }
  EXPECT_THROW(loadConfig(sc, {parseOverride("robot.joints.elbow_jiont.mode=passive")}), InputError);
}

// tool on tool0 (a merged fixed frame) with an offset: tool0's pose (the --tip import, tool0's frame as
// the tool) composed with Tz(0.1), computed here from its rotation.
TEST(UrdfOverlay, ToolOnAMergedFrame) {
  Json o = ur5Overlay();
  o.erase("tip");
  o["tool"] = Json{{"link", "tool0"}, {"xyz", {0, 0, 0.1}}};
  const std::string path = writeOverlay("tool0", o);
  const RobotModel a = loadRobot(path);
  std::filesystem::remove(path);
  const RobotModel b = loadUrdf(shippedFile("robots/urdf/ur5_robot.urdf"), UrdfOptions{"", "tool0"});
  ASSERT_TRUE(a.tool && b.tool);
  EXPECT_EQ(a.tool->link, "wrist_3_link");
  const Eigen::Vector3d expect = b.tool->offset.p + b.tool->offset.R * Eigen::Vector3d(0, 0, 0.1);
  EXPECT_LT((a.tool->offset.p - expect).norm(), 1e-12);
  EXPECT_LT((a.tool->offset.R - b.tool->offset.R).norm(), 1e-9);  // rpy round trip
}
