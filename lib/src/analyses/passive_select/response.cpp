// passive-select: the static response to a wrench at the tool with some joints passive (seed 004
// sec. 3.1 and 3.2) and the unit wrenches of the worst case (seed 004 sec. 4.1).
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace passive_select {

const char* const kComponent[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};

/// The base body's orientation in the world (the mount frame is fixed in it).
Eigen::Matrix3d baseRotation(const Multibody& mb, const RobotModel& r) { return mb.linkRotation("base") * r.base.mount.R.transpose(); }

std::string axisName(const char* kind, const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(a[k]) - 1) < 1e-12) return std::string(kind) + "xyz"[k];
  return std::string(kind) + "(" + fmtNum(a.x()) + ", " + fmtNum(a.y()) + ", " + fmtNum(a.z()) + ")";
}

/// Joints on the chain from the base to joint j (j included), nearest first.
std::vector<int> chainToBase(const RobotModel& r, int j) { return r.chainToBase(j); }

}  // namespace passive_select

using passive_select::axisName;
using passive_select::kComponent;

WrenchResponse wrenchResponse(const RobotModel& robot_in, const RobotState& state, const std::vector<int>& passive,
                              const Eigen::Matrix<double, 6, 1>& W) {
  // A fixed (or wheeled) base becomes a free base held still, so that its six mobilities carry the
  // mount's reaction; its mass does not matter (its accelerations are zero).
  RobotModel robot = robot_in;
  const bool floating = robot.base.type == BaseType::FreeFloating;
  if (!floating) {
    Base b;
    b.type = BaseType::FreeFloating;
    b.mass = 1;
    b.inertia.ixx = b.inertia.iyy = b.inertia.izz = 1;
    b.mount = robot.base.mount;
    robot.base = b;
  }
  Multibody mb(robot);
  RobotState s = state;
  s.qdot.setZero();  // the static response
  s.base_vx = s.base_vy = s.base_wz = 0;
  mb.setState(s);
  const Eigen::MatrixXd M = mb.rigidMassMatrix();  // active joints are ideal (infinite inertia), passive ones carry no drive
  const Eigen::MatrixXd J = mb.frameJacobian(robot.tool->link, robot.tool->offset.p);  // rows [v; w]
  const Eigen::VectorXd f = J.transpose() * W;                                         // generalized force of the wrench
  const std::vector<int> bu = mb.baseU();                                              // [wx, wy, wz, vx, vy, vz]
  std::vector<int> U;                                                                  // unknown accelerations
  for (int j : passive) U.push_back(mb.jointU(j));
  if (floating)
    for (int k = 3; k < 6; ++k) U.push_back(bu[static_cast<size_t>(k)]);  // translation free, attitude held
  WrenchResponse r;
  Eigen::VectorXd a = Eigen::VectorXd::Zero(M.rows());
  if (!U.empty()) {
    const Eigen::Index n = static_cast<Eigen::Index>(U.size());
    Eigen::MatrixXd Muu(n, n);
    Eigen::VectorXd fu(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      fu[i] = f[U[static_cast<size_t>(i)]];
      for (Eigen::Index k = 0; k < n; ++k) Muu(i, k) = M(U[static_cast<size_t>(i)], U[static_cast<size_t>(k)]);
    }
    std::vector<int> passive_u;
    for (int j : passive) passive_u.push_back(mb.jointU(j));
    mb.requireInertiaAboutFreeJoints(passive_u, "passive here");
    Eigen::VectorXd au = Muu.ldlt().solve(fu);  // M_UU a_U = f_U (no other force acts on the free mobilities)
    for (Eigen::Index i = 0; i < n; ++i) a[U[static_cast<size_t>(i)]] = au[i];
  }
  // What the held mobilities must supply: tau_K = (M a - f)_K; the base's are the reaction.
  const Eigen::VectorXd tau = M * a - f;
  r.base_torque = Eigen::Vector3d(tau[bu[0]], tau[bu[1]], tau[bu[2]]);
  if (!floating) r.base_force = Eigen::Vector3d(tau[bu[3]], tau[bu[4]], tau[bu[5]]);
  const Eigen::VectorXd acc = J * a;
  r.tool_accel = acc.head<3>();
  r.tool_ang_accel = acc.tail<3>();
  return r;
}

namespace {

/// The common normal n of a planar robot (issue 14 item 3): every revolute axis parallel to one n
/// (world, at this configuration), prismatic axes across it, gravity zero or across it; else
/// `why_not` says why the robot is spatial.
struct PlaneNormal {
  std::optional<Eigen::Vector3d> n;
  std::string why_not;
};
PlaneNormal planeNormal(const RobotModel& robot, const RobotState& state) {
  // The reaction wheels do not enter: they decide which components of the reaction are resisted,
  // not the directions the arm can be loaded in.
  Multibody mb(robot);
  RobotState s = state;
  mb.setState(s);
  std::optional<Eigen::Vector3d> n;
  std::string why_not, first;
  for (const auto& J : robot.joints) {
    if (J.type != JointType::Revolute) continue;
    const Eigen::Vector3d a = mb.linkRotation(J.child) * (J.post.R.transpose() * J.axis);
    if (!n) {
      n = a;
      first = J.name;
    } else if (a.cross(*n).norm() > 1e-9) {
      why_not = "the axes of joints '" + first + "' and '" + J.name + "' are not parallel";
      break;
    }
  }
  if (!n && why_not.empty()) why_not = "no revolute joint gives a plane";
  if (why_not.empty())
    for (const auto& J : robot.joints)
      if (J.type == JointType::Prismatic && std::abs((mb.linkRotation(J.child) * (J.post.R.transpose() * J.axis)).dot(*n)) > 1e-9) {
        why_not = "the prismatic joint '" + J.name + "' moves out of the plane of the revolute joints";
        break;
      }
  if (why_not.empty() && std::abs(robot.gravity.dot(*n)) > 1e-9 * std::max(1.0, robot.gravity.norm()))
    why_not = "gravity has a component along the joint axes";
  return {n, why_not};
}

}  // namespace

WrenchSet worstCaseWrenches(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o) {
  WrenchSet ws;
  auto unit = [](int k) {
    UnitWrench u;
    u.name = kComponent[k];
    u.w[k] = 1;
    return u;
  };
  if (!o.worst_case_wrenches.empty()) {
    for (const auto& n : o.worst_case_wrenches)
      for (int k = 0; k < 6; ++k)
        if (n == kComponent[k]) ws.wrenches.push_back(unit(k));
    ws.reason = "the scenario's passive_select.worst_case_wrenches";
    return ws;
  }
  // planar? (seed 004 sec. 4.1: the plane's two unit forces and the unit moment about its normal)
  const PlaneNormal pn = planeNormal(robot, state);
  const std::optional<Eigen::Vector3d>& n = pn.n;
  const std::string& why_not = pn.why_not;
  if (!why_not.empty()) {
    for (int k = 0; k < 6; ++k) ws.wrenches.push_back(unit(k));
    ws.reason = "spatial robot (" + why_not + "): all six unit wrenches";
    return ws;
  }
  // the plane's two forces and the moment about its normal (world axes when n is one)
  Eigen::Vector3d nn = n->normalized();
  int axis = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(nn[k]) - 1) < 1e-9) axis = k;
  Eigen::Vector3d e1, e2;
  if (axis >= 0) {
    nn = Eigen::Vector3d::Unit(axis);
    e1 = Eigen::Vector3d::Unit((axis + 1) % 3);
    e2 = Eigen::Vector3d::Unit((axis + 2) % 3);
    if (axis == 1) std::swap(e1, e2);  // about y: x then z (about z: x, y; about x: y, z)
  } else {
    Eigen::Vector3d ref = std::abs(nn.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (ref - ref.dot(nn) * nn).normalized();
    e2 = nn.cross(e1);
  }
  for (const auto& [kind, d] : {std::pair<const char*, Eigen::Vector3d>{"F", e1}, {"F", e2}, {"M", nn}}) {
    UnitWrench u;
    u.name = axisName(kind, d);
    if (kind[0] == 'F')
      u.w.head<3>() = d;
    else
      u.w.tail<3>() = d;
    ws.wrenches.push_back(u);
  }
  ws.plane_normal = nn;
  ws.reason = "planar robot: every revolute joint axis along " + axisName("", nn) +
              (robot.gravity.norm() > 0 ? ", gravity in the plane" : ", no gravity") +
              ": the plane's two unit forces and the unit moment about its normal (seed 004 sec. 4.1)";
  return ws;
}

}  // namespace hstool
