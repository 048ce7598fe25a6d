// configs/robots/ur3e.json's inertias (issue 17 item 4) against a computation done directly in
// ur_description's URDF frames: its own forward kinematics (Eigen only, no hs-tool helper) from
// the URDF joint origins of default_kinematics.yaml and the URDF inertials of
// physical_parameters.yaml (cog xyz in the link frame, inertia in the frame rotated by the yaml's
// rpy). If ur3e.json's tensors or CoMs were moved into hs-tool's DH link frames wrongly (a missing
// or wrong rotation, a CoM measured from the wrong joint), M(q) or g(q) would differ here.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

// URDF <origin rpy>: fixed-axis roll about x, then pitch about y, then yaw about z, R = Rz Ry Rx.
Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

struct UrdfJoint {  // origin of joint i in the parent link frame; every UR joint has <axis xyz="0 0 1"/>
  double x, y, z, roll, pitch, yaw;
};
struct UrdfInertial {  // <inertial>: mass, <origin xyz=cog rpy=rotation>, <inertia .../> in that rotated frame
  double mass;
  double cx, cy, cz;
  double roll, pitch, yaw;
  double ixx, ixy, ixz, iyy, iyz, izz;
};

// ros-industrial/universal_robot ur_description/config/ur3e/default_kinematics.yaml @ 6485dfa6444f769f854d8135c123d4baf6796f44
// (shoulder, upper_arm, forearm, wrist_1, wrist_2, wrist_3), verbatim; parent of the first is base_link_inertia,
// which is UR's controller base frame = DH frame 0 = hs-tool's arm base frame for a fixed base at the identity mount.
const std::array<UrdfJoint, 6> kJoints = {{
    {0, 0, 0.15185, -0.0, 0, -0.0},
    {0, 0, 0, 1.570796327, 0, -0.0},
    {-0.24355, 0, 0, -0.0, 0, -0.0},
    {-0.2132, 0, 0.13105, -0.0, 0, -0.0},
    {0, -0.08535, -1.750557762378351e-11, 1.570796327, 0, -0.0},
    {0, 0.0921, -1.8890025766262e-11, 1.570796326589793, 3.141592653589793, 3.141592653589793},
}};

// UniversalRobots/Universal_Robots_ROS2_Description config/ur3e/physical_parameters.yaml
// @ 3426d67483649aae5515acadce69bfe471f2c935 (masses, center_of_mass, rotation, tensor), verbatim.
const double kHalfPi = 1.570796326794897;  // as written in the yaml
const std::array<UrdfInertial, 6> kInertials = {{
    {1.98, 0.0, 0.0, -0.02, kHalfPi, 0, 0, 0.0027657, 0.0000096, -0.0000149, 0.0021501, 0.0001873, 0.0025626},
    {3.4445, -0.11355, 0.0, 0.1157, 0, 0, 0, 0.0042623, -0.0000409, -0.0014960, 0.0460284, -0.0000129, 0.0448947},
    {1.437, -0.1632, 0.0, 0.0238, 0, 0, 0, 0.0010511, 0.0, -0.0000331, 0.0113396, 0.0000022, 0.0110895},
    {0.871, 0.0, -0.01, 0.0, kHalfPi, 0, 0, 0.0008174, -0.0000005, 0.0000021, 0.0006844, 0.0000617, 0.0005497},
    {0.805, 0.0, 0.01, 0.0, -kHalfPi, 0, 0, 0.0006059, -0.0000006, -0.0000006, 0.0005837, -0.0000271, 0.0003831},
    {0.261, 0.0, 0.0, -0.02, 0, 0, 0, 0.0001080, -0.0000001, -0.0000001, 0.0001086, -0.0000002, 0.0001371},
}};

struct Reference {
  Eigen::MatrixXd M;      // joint-space mass matrix, kg m^2
  Eigen::VectorXd g;      // gravity holding torques dV/dq, N m
  Eigen::Vector3d tool0;  // wrist_3_link origin (= tool0, the flange), m
};

// M(q) = sum_k m_k Jv_k^T Jv_k + Jw_k^T I_k Jw_k, g(q) = sum_k m_k g0 Jv_k(z row), from the URDF chain:
// link k's frame = link (k-1)'s frame * origin_k * Rz(q_k); its CoM and inertia from <inertial>.
Reference urdfReference(const Eigen::VectorXd& q, bool use_inertia_rotation = true) {
  const double g0 = 9.81;  // gravity along -z of the base (ur3e.json: [0, 0, -9.81])
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> z(6), o(6);
  Reference ref;
  ref.M = Eigen::MatrixXd::Zero(6, 6);
  ref.g = Eigen::VectorXd::Zero(6);
  for (int k = 0; k < 6; ++k) {
    const UrdfJoint& j = kJoints[static_cast<size_t>(k)];
    p = p + R * Eigen::Vector3d(j.x, j.y, j.z);
    R = R * rpy(j.roll, j.pitch, j.yaw) * Eigen::AngleAxisd(q[k], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    z[static_cast<size_t>(k)] = R.col(2);  // the joint axis (z of the joint frame, unchanged by Rz(q))
    o[static_cast<size_t>(k)] = p;
    const UrdfInertial& in = kInertials[static_cast<size_t>(k)];
    Eigen::Vector3d c = p + R * Eigen::Vector3d(in.cx, in.cy, in.cz);
    Eigen::Matrix3d Ri = use_inertia_rotation ? Eigen::Matrix3d(R * rpy(in.roll, in.pitch, in.yaw)) : R;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    Eigen::Matrix3d Iw = Ri * I * Ri.transpose();
    Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(3, 6), Jw = Eigen::MatrixXd::Zero(3, 6);
    for (int i = 0; i <= k; ++i) {
      Jv.col(i) = z[static_cast<size_t>(i)].cross(c - o[static_cast<size_t>(i)]);
      Jw.col(i) = z[static_cast<size_t>(i)];
    }
    ref.M += in.mass * Jv.transpose() * Jv + Jw.transpose() * Iw * Jw;
    ref.g += in.mass * g0 * Jv.row(2).transpose();
  }
  ref.tool0 = p;
  return ref;
}

struct HsTool {
  Eigen::MatrixXd M;
  Eigen::VectorXd g;
  Eigen::Vector3d tool;
};

HsTool hsTool(const Eigen::VectorXd& q) {
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  Multibody mb(sc.robot);
  RobotState s = sc.state;
  s.q = q;
  mb.setState(s);
  return {mb.rigidMassMatrix(), mb.gravityTorques(), mb.worldToArmBase(mb.toolInWorld())};  // the links alone (no drive)
}

std::vector<Eigen::VectorXd> postures() {
  std::vector<Eigen::VectorXd> qs;
  Eigen::VectorXd q(6);
  q << 0, -2 * M_PI / 3, -M_PI / 2, -5 * M_PI / 6, -M_PI / 2, 0;  // seed 003's q1 (Table 2)
  qs.push_back(q);
  q << 0.3, -1.1, 0.8, -2.0, 1.2, 0.7;
  qs.push_back(q);
  q << -1.2, -0.4, 2.1, 0.5, -2.3, 2.9;
  qs.push_back(q);
  q << 2.5, -2.7, -1.9, 1.4, 0.35, -1.6;
  qs.push_back(q);
  return qs;
}

double maxAbs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(Ur3ePublishedInertia, MassMatrixAndGravityEqualADirectUrdfFrameComputation) {
  // Tolerance 1e-9 relative to the largest entry: the yaml's 9-digit pi/2 (1.570796327) and its
  // 1e-11 m offsets move the URDF chain by ~1e-10 from the exact DH one in ur3e.json.
  for (const Eigen::VectorXd& q : postures()) {
    Reference ref = urdfReference(q);
    HsTool hs = hsTool(q);
    ASSERT_EQ(hs.M.rows(), 6);
    ASSERT_EQ(hs.g.size(), 6);
    EXPECT_LT(maxAbs(hs.M - ref.M), 1e-9 * maxAbs(ref.M)) << "q = " << q.transpose() << "\nhs-tool M =\n"
                                                          << hs.M << "\nURDF M =\n"
                                                          << ref.M;
    EXPECT_LT(maxAbs(hs.g - ref.g), 1e-9 * maxAbs(ref.g))
        << "q = " << q.transpose() << "\nhs-tool g = " << hs.g.transpose() << "\nURDF g = " << ref.g.transpose();
    EXPECT_LT((hs.tool - ref.tool0).norm(), 1e-9) << "q = " << q.transpose();  // the same kinematics (flange)
  }
}

TEST(Ur3ePublishedInertia, TheCheckSeesTheInertiaRotations) {
  // The check above can fail: dropping the yaml's inertial rpy (shoulder, wrist_1 and wrist_2 turned
  // by +-pi/2 about x) gives a mass matrix that differs from hs-tool's by far more than its 1e-9.
  Eigen::VectorXd q = postures()[1];
  Reference wrong = urdfReference(q, false);
  HsTool hs = hsTool(q);
  EXPECT_GT(maxAbs(hs.M - wrong.M), 1e-5 * maxAbs(wrong.M));
  // and the flange at q1 is seed 003 Table 2's / robots.md's (0.39851, -0.13105, 0.17082) m
  Reference q1 = urdfReference(postures()[0]);
  EXPECT_NEAR(q1.tool0.x(), 0.39851, 1e-5);
  EXPECT_NEAR(q1.tool0.y(), -0.13105, 1e-5);
  EXPECT_NEAR(q1.tool0.z(), 0.17082, 1e-5);
}
