// recovery-plan (seed 000 sec. 3.2, 4.4-4.5): the driver planRecovery and its plan-side steps. See
// recovery.hpp for the method, recovery_internal.hpp for how the files split it; docs/validation.md
// for the checks and docs/formats.md for the "recovery" block.
#include "hstool/analyses/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analyses/recovery/recovery_internal.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"
#include "multibody/multibody_impl.hpp"

namespace hstool {

namespace recovery {

// ---- the robot's roles --------------------------------------------------------------------------
Roles findRoles(const RobotModel& robot, int p) {
  Roles r;
  const size_t n = robot.dof();
  r.in_subtree.assign(n, false);
  for (size_t j = 0; j < n; ++j) r.in_subtree[j] = robot.inSubtree(p, static_cast<int>(j));
  for (size_t j = 0; j < n; ++j)
    if (r.in_subtree[j] && static_cast<int>(j) != p) r.blocked.push_back(static_cast<int>(j));
  // the chain from the base to the passive joint's parent link
  std::vector<int> chain = robot.chainToBase(robot.parentJoint(p));
  std::reverse(chain.begin(), chain.end());
  for (int j : chain) {
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    if (J.mode == JointMode::Passive || J.mode == JointMode::Compliant)
      throw AnalysisError(std::string("infeasible: joint '") + J.name + "', proximal to the released joint, is " + toString(J.mode) +
                          ": the recovery needs the proximal joints active (seed 000 sec. 3.2: 'the proximal joints are active')");
    r.active.push_back(j);
  }
  return r;
}

// ---- messages -------------------------------------------------------------------------------------
std::string num4(double v) {  // a measured value in a message: 4 significant digits
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string phaseText(const std::vector<RecoveryPhase>& phases, int i) {
  if (i < 0 || static_cast<size_t>(i) >= phases.size()) return "settle phase (holding the goal after the plan)";
  const auto& ph = phases[static_cast<size_t>(i)];
  return std::string(toString(ph.kind)) + " phase (" + fmtNum(ph.start_s) + " to " + fmtNum(ph.start_s + ph.duration_s) + " s)";
}

}  // namespace recovery

using namespace recovery;

namespace {

namespace st = SimTK;

// planarity (seed 000 sec. 3.1: the links move in a horizontal plane, G(q) = 0)
void requireHorizontalPlane(const RobotModel& robot) {
  if (robot.gravity.head<2>().norm() > 1e-9 * std::max(1.0, robot.gravity.norm()))
    throw AnalysisError("recovery-plan works in the horizontal x-y plane (seed 000 sec. 3.1, G(q) = 0): gravity must be along z");
}

/// A revolute joint turns about the world z axis, a prismatic one slides in the plane (`what`: its role).
void requirePlanarAxis(const Multibody& probe, const Joint& J, const char* what) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d a = probe.linkRotation(J.child) * (J.post.R.transpose() * J.axis);
  if (J.type == JointType::Revolute && std::abs(std::abs(a.dot(z)) - 1) > 1e-6)
    throw AnalysisError(std::string("recovery-plan works in the horizontal x-y plane: the ") + what + " joint '" + J.name +
                        "' does not turn about the world z axis at this configuration");
  if (J.type == JointType::Prismatic && std::abs(a.dot(z)) > 1e-6)
    throw AnalysisError(std::string("recovery-plan works in the horizontal x-y plane: the ") + what + " joint '" + J.name +
                        "' slides out of it");
}

/// The columns of O's planar station Jacobian J0 (rows x, y) that belong to the active joints.
Eigen::MatrixXd activeColumns(const Multibody& probe, const Eigen::MatrixXd& J0, const std::vector<int>& active) {
  Eigen::MatrixXd Ja(2, static_cast<Eigen::Index>(active.size()));
  for (size_t k = 0; k < active.size(); ++k) Ja.col(static_cast<Eigen::Index>(k)) = J0.block(0, probe.jointU(active[k]), 2, 1);
  return Ja;
}

/// The drivers: >= 2 active joints that move O in the plane: arm only (sec. 3.2.1); otherwise the
/// differential-drive base helps (sec. 3.2.2, eq. 19-20), unless O sits on its wheel axle (eq. 20).
void selectCase(const RobotModel& robot, const Multibody& probe, const Roles& roles, const Joint& PJ, const RobotState& state,
                RecoveryResult& res) {
  Eigen::MatrixXd J0 = probe.stationJacobian(PJ.parent, PJ.origin.p);
  Eigen::MatrixXd Ja = activeColumns(probe, J0, roles.active);
  const int rank_arm = roles.active.empty() ? 0 : static_cast<int>(Eigen::JacobiSVD<Eigen::MatrixXd>(Ja).setThreshold(1e-6).rank());
  if (roles.active.size() >= 2 && rank_arm == 2) {
    res.kind = RecoveryCase::ArmOnly;
    res.case_reason = std::to_string(roles.active.size()) + " active joints are left proximal to '" + PJ.name +
                      "': enough to place the passive joint in the plane (seed 000 sec. 3.2.1)";
  } else if (robot.base.type == BaseType::DiffDrive) {
    res.kind = RecoveryCase::BaseAssisted;
    res.base_drives = true;
    Eigen::MatrixXd A(2, 2 + Ja.cols());
    const auto bu = probe.baseU();
    Eigen::Matrix<double, 2, 3> Jb;  // O's Jacobian in the base's [yaw, x, y] rates
    for (int k = 0; k < 3; ++k) Jb.col(k) = J0.block(0, bu[static_cast<size_t>(k)], 2, 1);
    A.leftCols<2>() = Jb * diffDriveMap(state.base_yaw);  // columns (v, omega), eq. 19-20
    A.rightCols(Ja.cols()) = Ja;
    if (Eigen::JacobiSVD<Eigen::MatrixXd>(A).setThreshold(1e-6).rank() < 2)
      throw AnalysisError("infeasible: with " + std::to_string(roles.active.size()) +
                          " active joint(s) and the differential-drive base, the passive joint '" + PJ.name +
                          "' cannot move sideways (it sits on the wheel axle: the base's nonholonomic constraint, eq. 20)");
    res.case_reason = std::to_string(roles.active.size()) + " active joint(s) left proximal to '" + PJ.name +
                      "' (fewer than 2, seed 000 eq. 19): the differential-drive base moves the passive joint (sec. 3.2.2)";
  } else {
    throw AnalysisError(
        "infeasible: " + std::to_string(roles.active.size()) + " active joint(s) left proximal to '" + PJ.name + "' and the base is " +
        toString(robot.base.type) +
        ": fewer than 2 planar degrees of freedom to place the passive joint (seed 000 eq. 19; only a differential-drive base can assist)");
  }
  if (robot.base.type == BaseType::DiffDrive && res.base_drives) {
    const double vlat = -state.base_vx * std::sin(state.base_yaw) + state.base_vy * std::cos(state.base_yaw);
    if (std::abs(vlat) > 1e-9)
      throw AnalysisError("the base's initial velocity slides sideways (" + fmtNum(vlat) + " m/s): a differential-drive base cannot");
  }
}

// The limits this plan is held to (issue 14 item 4); a limit that is not given is listed, not assumed
// (in_plan: checked along the plan itself, which --plan-only runs; the rest only in the simulation).
struct Limit {
  std::string name;
  double value;
  bool in_plan;
};
std::vector<Limit> planLimits(const RobotModel& robot, const Roles& roles, const RecoveryResult& res) {
  std::vector<Limit> limits;
  for (int j : roles.active) {
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    limits.push_back({"joint '" + J.name + "' limits.velocity", J.limits.velocity, res.kind == RecoveryCase::ArmOnly});
    limits.push_back({"joint '" + J.name + "' limits." + (J.type == JointType::Revolute ? "torque" : "force"), J.limits.torque, false});
  }
  if (res.base_drives) {
    const BaseLimits& B = robot.base.limits;
    limits.push_back({"base.limits.speed_m_per_s", B.speed, false});
    limits.push_back({"base.limits.acceleration_m_per_s2", B.acceleration, false});
    limits.push_back({"base.limits.yaw_rate_rad_per_s", B.yaw_rate, false});
    limits.push_back({"base.limits.wheel_speed_rad_per_s", B.wheel_speed, false});
    limits.push_back({"base.limits.wheel_torque_Nm", B.wheel_torque, false});
  }
  return limits;
}

/// res.limits_checked / limits_unchecked and the warnings naming those not given or left to the simulation.
void listLimits(const RobotModel& robot, const Roles& roles, const RecoveryOptions& o, RecoveryResult& res) {
  std::string not_given, sim_only;
  for (const auto& l : planLimits(robot, roles, res)) {
    const bool checked = l.value > 0 && (o.simulate || l.in_plan);
    (checked ? res.limits_checked : res.limits_unchecked).push_back(l.name);
    if (!(l.value > 0))
      not_given += (not_given.empty() ? "" : ", ") + l.name;
    else if (!checked)
      sim_only += (sim_only.empty() ? "" : ", ") + l.name;
  }
  if (!not_given.empty()) res.warnings.push_back("not given in the robot, so not checked: " + not_given);
  if (!sim_only.empty())
    res.warnings.push_back("plan only: checked in the simulation alone, which did not run, so not checked: " + sim_only +
                           " (see limits_unchecked)");
}

Eigen::Matrix2d rotation2(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

/// The start of the plan: the lumped body (eq. 9-10), O and O', the passive angle and rate, the tool.
struct Start {
  PassiveFrame f;
  Vector2d Od0 = Vector2d::Zero();
  Vector2d r_tool = Vector2d::Zero();  ///< the tool relative to O in the passive link's axes
};
Start lumpedStart(const RobotModel& robot, const Multibody& probe, const RecoveryOptions& o, RecoveryResult& res) {
  Start st0;
  PassiveFrame& f = st0.f;
  f.p = o.passive_joint;
  const Joint& PJ = robot.joints[static_cast<size_t>(f.p)];
  f.Olink = PJ.parent;
  f.Opt = PJ.origin.p;
  res.body = lumpPassiveBody(probe, f.p);
  f.K = res.body.K_m;
  f.off = res.body.offset_rad;
  f.O0 = res.body.joint_m;
  st0.Od0 = xy(probe.pointVelocityInWorld(f.Olink, f.Opt));
  res.angle0 = res.body.link_angle_rad;
  {
    const st::MobilizedBody& pb = probe.impl().body(PJ.child);
    res.rate0 = pb.getBodyAngularVelocity(probe.impl().state)[2];
  }
  res.has_tool =
      robot.tool.has_value() && std::find(res.body.links.begin(), res.body.links.end(), robot.tool->link) != res.body.links.end();
  if (o.target_tool && !res.has_tool)
    throw AnalysisError(std::string("recovery.target.tool needs the tool on the passive body (") +
                        (robot.tool ? "it is on '" + robot.tool->link + "'" : "no tool") +
                        "): give \"joint\" (the passive joint's position) instead");
  if (robot.tool && !res.has_tool)
    res.warnings.push_back("the tool is on '" + robot.tool->link +
                           "', not on the passive body: the errors are those of the passive joint and angle");
  if (res.has_tool) {
    res.tool0 = xy(probe.toolInWorld());
    Eigen::Matrix2d R0 = rotation2(res.angle0);
    st0.r_tool = R0.transpose() * (res.tool0 - f.O0);
  }
  return st0;
}

/// The goal: O and the passive angle from the pre-hit configuration q, or from the tool / joint
/// position (and passive_angle, else the current angle); the tool's goal with it.
void resolveTarget(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o, const Roles& roles, const Start& st0,
                   RecoveryResult& res) {
  const Joint& PJ = robot.joints[static_cast<size_t>(st0.f.p)];
  if (o.target_q) {
    RobotState ts = state;
    ts.q = *o.target_q;
    ts.qdot.setZero();
    Multibody tmb(robot);
    tmb.setState(ts);
    res.O_target = xy(tmb.pointInWorld(st0.f.Olink, st0.f.Opt));
    res.angle_target = planarAngle(tmb.linkRotation(PJ.child));
    for (int j : roles.blocked)
      if (std::abs((*o.target_q)[j] - state.q[j]) > 1e-9)
        res.warnings.push_back("the target configuration moves the blocked joint '" + robot.joints[static_cast<size_t>(j)].name +
                               "': it stays blocked at its current angle; the target is its passive joint position and angle");
  } else {
    res.angle_target = o.target_angle ? *o.target_angle : res.angle0;
    if (o.target_joint) {
      res.O_target = *o.target_joint;
    } else {
      Eigen::Matrix2d Rf = rotation2(res.angle_target);
      res.O_target = *o.target_tool - Rf * st0.r_tool;
    }
  }
  Eigen::Matrix2d Rf = rotation2(res.angle_target);
  res.tool_target = res.O_target + Rf * st0.r_tool;
}

// ---- arm-only: the plan's inverse kinematics (eq. 17) ----------------------------------------------
/// Damped least squares with a step limit (robust far from the solution) that places O with the
/// active joints; the probe's arm configuration is q.
class ArmIk {
 public:
  ArmIk(Multibody& probe, const PassiveFrame& f, const std::vector<int>& active, Eigen::VectorXd q)
      : probe_(probe), f_(f), active_(active), q(std::move(q)) {}

  /// Moves q towards O at Od (at most `iters` iterations); the remaining distance (m).
  double solve(const Vector2d& Od, int iters) {
    double err = 0;
    for (int it = 0; it < iters; ++it) {
      probe_.setArmQ(q);
      Vector2d e = Od - xy(probe_.pointInWorld(f_.Olink, f_.Opt));
      err = e.norm();
      if (err < 1e-11) break;
      Eigen::MatrixXd A = activeJacobian();
      // damped least squares with a step limit (robust far from the solution)
      Eigen::MatrixXd AAt = A * A.transpose() + 1e-6 * Eigen::Matrix2d::Identity();
      Eigen::VectorXd dq = A.transpose() * AAt.ldlt().solve(e);
      if (dq.norm() > 0.3) dq *= 0.3 / dq.norm();
      for (size_t k = 0; k < active_.size(); ++k) q[active_[k]] += dq[static_cast<Eigen::Index>(k)];
    }
    return err;
  }
  /// O's planar Jacobian in the active joints at the probe's configuration.
  Eigen::MatrixXd activeJacobian() const { return activeColumns(probe_, probe_.stationJacobian(f_.Olink, f_.Opt), active_); }

 private:
  Multibody& probe_;
  const PassiveFrame& f_;
  const std::vector<int>& active_;

 public:
  Eigen::VectorXd q;  ///< the arm configuration (all joints, model order)
};

/// The goal first, from the current configuration (or the pre-hit one, which reaches its own O).
void checkGoalReachable(ArmIk& ik, const RecoveryOptions& o, const Joint& PJ, const RecoveryResult& res) {
  Eigen::VectorXd qs = ik.q;
  if (o.target_q) ik.q = *o.target_q;  // the pre-hit configuration reaches its own passive joint position
  double err = ik.solve(res.O_target, 200);
  if (err > 1e-6)
    throw AnalysisError("infeasible: the target puts the passive joint '" + PJ.name + "' at (" + fmtNum(res.O_target.x()) + ", " +
                        fmtNum(res.O_target.y()) + ") m, out of reach of the active joints (closest " + fmtNum(err) + " m away)");
  ik.q = qs;
}

/// Every joint within its position limits at t along the plan.
void checkPositionLimits(const RobotModel& robot, const Eigen::VectorXd& q, double t) {
  for (size_t k = 0; k < robot.joints.size(); ++k) {
    const auto& L = robot.joints[k].limits;
    if (q[static_cast<Eigen::Index>(k)] < L.lower - 1e-9 || q[static_cast<Eigen::Index>(k)] > L.upper + 1e-9)
      throw AnalysisError("infeasible: the planned path drives joint '" + robot.joints[k].name +
                          "' outside its limits at t = " + fmtNum(t) + " s");
  }
}

/// The active joints' rates along the path (differences over the 10 ms grid) within limits.velocity.
void checkActiveRates(const RobotModel& robot, const Roles& roles, const RecoveryResult& res, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& q_prev, double t, double t_prev, int phase) {
  for (int j : roles.active) {
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    const double rate = std::abs(q[j] - q_prev[j]) / (t - t_prev);
    if (J.limits.velocity > 0 && rate > J.limits.velocity * (1 + 1e-9))
      throw AnalysisError("infeasible: the planned path turns joint '" + J.name + "' at " + num4(rate) +
                          (J.type == JointType::Revolute ? " rad/s" : " m/s") + " at t = " + fmtNum(t) + " s, in the " +
                          phaseText(res.phases, phase) + ": over its limits.velocity " + num4(J.limits.velocity) + " (" + robot.file + ")");
  }
}

/// Arm-only (the plan-only checks): inverse kinematics along O's path (eq. 17) every 10 ms; the
/// target and the path must be reachable, away from singular configurations, within the joints'
/// position and (active) velocity limits. res.active_targets: the active joints at the goal.
void checkArmPlan(const RobotModel& robot, const RobotState& state, const Roles& roles, const PassiveFrame& f, Multibody& probe,
                  const RecoveryOptions& o, RecoveryResult& res) {
  const int p = f.p;
  const Joint& PJ = robot.joints[static_cast<size_t>(p)];
  // the parent's rotation and the axis sign at the start (the passive angle below is measured from
  // there; read after the goal solve, the probe would be at the goal and the angle off by the parent's turn)
  probe.setArmQ(state.q);
  const Eigen::Matrix3d Rparent0 = probe.linkRotation(PJ.parent);
  const double axis_sign = (probe.linkRotation(PJ.child) * (PJ.post.R.transpose() * PJ.axis)).z() > 0 ? 1.0 : -1.0;
  ArmIk ik(probe, f, roles.active, state.q);
  Eigen::VectorXd& q = ik.q;
  checkGoalReachable(ik, o, PJ, res);
  const double dt = 0.01;
  const long nsteps = static_cast<long>(std::floor(res.plan_time_s / dt + 1e-9));
  Eigen::VectorXd q_prev = q;
  double t_prev = 0;
  for (long step = 0; step <= nsteps + 1; ++step) {
    const double t = std::min(step * dt, res.plan_time_s);
    RecoveryReference ref = recoveryReference(res.phases, f.K, std::min(t, res.plan_time_s));
    double err = ik.solve(ref.O, 50);
    Eigen::MatrixXd A = ik.activeJacobian();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
    double smin = svd.singularValues()[svd.singularValues().size() - 1];
    if (err > 1e-6 || smin < 1e-4)
      throw AnalysisError("infeasible: the planned path takes the passive joint to (" + fmtNum(ref.O.x()) + ", " + fmtNum(ref.O.y()) +
                          ") m at t = " + fmtNum(t) + " s, " + (err > 1e-6 ? "out of reach of" : "into a singular configuration of") +
                          " the active joints; give a target the swing about the centre of percussion can reach");
    {  // the passive joint's angle along the plan: the body's turn minus its parent's
      const Eigen::Matrix3d Rrel = probe.linkRotation(PJ.parent) * Rparent0.transpose();
      const double dparent = std::atan2(Rrel(1, 0), Rrel(0, 0));
      q[p] = state.q[p] + axis_sign * ((ref.theta - (res.angle0 + f.off)) - dparent);
    }
    checkPositionLimits(robot, q, t);
    if (t > t_prev + 1e-12) checkActiveRates(robot, roles, res, q, q_prev, t, t_prev, ref.phase);
    q_prev = q;
    t_prev = t;
  }
  for (int j : roles.active) res.active_targets.push_back(q[j]);
}

/// The limits with a value (planLimits' order) and a run's peak / limit for each; with `names`, the
/// names and values too.
void limitRatios(const RobotModel& robot, const Roles& roles, const RecoveryResult& run, std::vector<double>& ratio,
                 RecoveryResult* names) {
  std::vector<double> peaks;
  for (size_t k = 0; k < roles.active.size(); ++k) {
    peaks.push_back(k < run.peak_speed.size() ? run.peak_speed[k] : 0.0);
    peaks.push_back(k < run.peak_torque.size() ? run.peak_torque[k] : 0.0);
  }
  if (run.base_drives)
    for (double v : {run.peak_base_speed_m_s, run.peak_base_acceleration_m_s2, run.peak_yaw_rate_rad_s, run.peak_wheel_speed_rad_s,
                     run.peak_wheel_torque_Nm})
      peaks.push_back(v);
  const std::vector<Limit> limits = planLimits(robot, roles, run);
  ratio.clear();
  for (size_t i = 0; i < limits.size() && i < peaks.size(); ++i) {
    if (!(limits[i].value > 0)) continue;
    ratio.push_back(peaks[i] / limits[i].value);
    if (names) {
      names->limit_names.push_back(limits[i].name);
      names->limit_values.push_back(limits[i].value);
    }
  }
}

/// The robustness check's robots: the nominal one with one perturbation each (a value of 0 skips it).
struct Perturbation {
  std::string name, what;
  RobotModel robot;
  double delay_s = 0;
};
std::vector<Perturbation> perturbations(const RobotModel& robot, const Roles& roles, int p, const RobustnessOptions& ro) {
  std::vector<Perturbation> out;
  if (ro.friction_Nms_per_rad > 0) {
    Perturbation x{"passive-friction", "passive joint viscous friction + " + fmtNum(ro.friction_Nms_per_rad) + " N m s/rad", robot};
    x.robot.joints[static_cast<size_t>(p)].damping += ro.friction_Nms_per_rad;
    out.push_back(std::move(x));
  }
  auto scaled = [](const Inertia& I, double f) { return Inertia::fromMatrix(I.matrix() * f); };
  for (double sgn : {+1.0, -1.0}) {
    if (!(ro.mass_error > 0)) break;
    const double f = 1 + sgn * ro.mass_error;
    Perturbation x{
        sgn > 0 ? "mass-high" : "mass-low",
        "every link's (and the base's) mass and inertia x " + fmtNum(f) + " (the plan and the controller keep the nominal model)", robot};
    for (auto& L : x.robot.links) L.mass *= f, L.inertia = scaled(L.inertia, f);
    x.robot.base.mass *= f;
    x.robot.base.inertia = scaled(x.robot.base.inertia, f);
    out.push_back(std::move(x));
  }
  for (double sgn : {+1.0, -1.0}) {
    if (!(ro.inertia_error > 0)) break;
    const double f = 1 + sgn * ro.inertia_error;
    Perturbation x{sgn > 0 ? "passive-inertia-high" : "passive-inertia-low",
                   "the passive body's inertias about their centres of mass x " + fmtNum(f) + " (its centre of percussion K moves)", robot};
    std::vector<int> body = roles.blocked;
    body.push_back(p);
    for (int j : body) {
      Link& L = x.robot.links[static_cast<size_t>(x.robot.linkIndex(robot.joints[static_cast<size_t>(j)].child))];
      L.inertia = scaled(L.inertia, f);
    }
    out.push_back(std::move(x));
  }
  if (ro.delay_s > 0)
    out.push_back({"sensing-delay", "the controller sees the state " + fmtNum(ro.delay_s) + " s late", robot, ro.delay_s});
  return out;
}

void summarise(const RecoveryOptions& o, RecoveryResult& res);

/// The same plan and controller (the nominal model's K, masses, gains) simulated on each perturbed
/// robot; a run that exceeds a limit or fails is "not recovered" with its reason.
void checkRobustness(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o, const Roles& roles, const PassiveFrame& f,
                     const RecoveryResult& planned, RecoveryResult& res) {
  for (Perturbation& x : perturbations(robot, roles, f.p, o.robustness)) {
    RecoveryResult run = planned;
    PerturbedRun pr;
    pr.name = x.name;
    pr.what = x.what;
    try {
      simulateRecovery(x.robot, state, o, roles, f, run, x.delay_s);
      summarise(o, run);
      pr.recovered = run.recovered;
      pr.verdict = run.verdict;
      pr.final_tool_error_m = run.final_tool_error_m;
      pr.final_angle_error_rad = run.final_angle_error_rad;
      if (!(pr.final_tool_error_m <= res.worst_perturbed_tool_error_m)) res.worst_perturbed_tool_error_m = pr.final_tool_error_m;
    } catch (const AnalysisError& e) {
      pr.recovered = false;
      pr.verdict = e.what();
    }
    limitRatios(robot, roles, run, pr.limit_ratio, nullptr);
    res.perturbed.push_back(std::move(pr));
  }
}

/// The verdict: recovered when the nominal run and every perturbed run end within the tolerances.
void verdict(RecoveryResult& res) {
  std::vector<std::string> why;
  if (!res.nominal_recovered) why.push_back(res.verdict.substr(std::string("not recovered: ").size()));
  for (const auto& pr : res.perturbed)
    if (!pr.recovered)
      why.push_back("with " + pr.what + " ('" + pr.name + "'): " +
                    (pr.verdict.rfind("not recovered: ", 0) == 0 ? pr.verdict.substr(std::string("not recovered: ").size()) : pr.verdict));
  res.recovered = why.empty();
  if (res.recovered) {
    res.verdict = "recovered";
    return;
  }
  res.verdict = "not recovered:";
  for (size_t i = 0; i < why.size(); ++i) res.verdict += (i ? "; " : " ") + why[i];
}

/// The summary of the simulation: final errors, settle time (the last entry into the tolerances, for
/// good), the run's own verdict.
void summarise(const RecoveryOptions& o, RecoveryResult& res) {
  const RecoverySample& last = res.series.back();
  res.final_time_s = last.t;
  res.final_tool_error_m = (last.tool - res.tool_target).norm();
  res.final_joint_error_m = (last.O - res.O_target).norm();
  res.final_angle_error_rad = std::abs(wrapPi(last.angle - res.angle_target));
  for (size_t i = res.series.size(); i-- > 0;) {
    const auto& x = res.series[i];
    bool ok = (x.tool - res.tool_target).norm() <= o.tolerance_m && std::abs(wrapPi(x.angle - res.angle_target)) <= o.tolerance_rad;
    if (!ok) break;
    res.settle_time_s = x.t;
  }
  // at rest: the largest speed over the second half of the settle window (the last sample when there is
  // none), so that a sample at an oscillation's turning point does not pass for rest; the first half
  // lets the loop's tracking lag at the plan's end die out
  res.final_tool_speed_m_s = res.final_passive_rate_rad_s = 0;
  for (size_t i = res.series.size(); i-- > 0;) {
    const auto& x = res.series[i];
    if (x.t < last.t - 0.5 * o.settle_time_s - 1e-9) break;
    res.final_tool_speed_m_s = std::max(res.final_tool_speed_m_s, x.tool_speed);
    res.final_passive_rate_rad_s = std::max(res.final_passive_rate_rad_s, std::abs(x.rate));
  }
  // !(x <= limit): a NaN is a failure, never a pass
  std::vector<std::string> why;
  if (!(res.final_tool_error_m <= o.tolerance_m)) why.push_back("the tool ends " + fmtNum(res.final_tool_error_m) + " m from the target");
  if (!(res.final_angle_error_rad <= o.tolerance_rad))
    why.push_back("the passive angle ends " + fmtNum(res.final_angle_error_rad) + " rad off");
  if (!(res.final_tool_speed_m_s <= o.rest_speed_m_s))
    why.push_back("the tool is still moving at " + num4(res.final_tool_speed_m_s) +
                  " m/s at the end (at rest means below rest_speed_m_s = " + fmtNum(o.rest_speed_m_s) + ")");
  if (!(res.final_passive_rate_rad_s <= o.rest_rate_rad_s))
    why.push_back("the passive body still turns at " + num4(res.final_passive_rate_rad_s) +
                  " rad/s at the end (at rest means below rest_rate_rad_s = " + fmtNum(o.rest_rate_rad_s) + ")");
  res.recovered = why.empty();
  if (res.recovered) {
    res.verdict = "recovered";
  } else {
    res.verdict = "not recovered:";
    for (size_t i = 0; i < why.size(); ++i) res.verdict += (i ? "; " : " ") + why[i];
  }
  if (!res.phases.empty()) res.plan_time_s = res.phases.back().start_s + res.phases.back().duration_s;  // after a re-plan
}

}  // namespace

const char* toString(RecoveryControl c) { return c == RecoveryControl::ClosedLoop ? "closed-loop" : "open-loop"; }
const char* toString(RecoveryCase c) { return c == RecoveryCase::ArmOnly ? "arm-only" : "base-assisted"; }
const char* toString(RecoveryPhaseKind k) {
  switch (k) {
    case RecoveryPhaseKind::Stop:
      return "stop";
    case RecoveryPhaseKind::Rotate:
      return "rotate";
    case RecoveryPhaseKind::Translate:
      return "translate";
    case RecoveryPhaseKind::Hold:
      return "hold";
  }
  return "?";
}

LumpedBody lumpPassiveBody(const Multibody& mb, int p) {
  const RobotModel& robot = mb.model();
  LumpedBody b;
  Roles r = findRoles(robot, p);
  const Joint& J = robot.joints[static_cast<size_t>(p)];
  b.joint_m = xy(mb.pointInWorld(J.parent, J.origin.p));
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  double Izz = 0;  // about each COM, world z
  struct Pt {
    double m;
    Vector2d c;
  };
  std::vector<Pt> pts;
  for (size_t j = 0; j < robot.dof(); ++j) {
    if (!r.in_subtree[j]) continue;
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(robot.joints[j].child))];
    b.links.push_back(L.name);
    Eigen::Vector3d c = mb.pointInWorld(L.name, L.com);
    Eigen::Matrix3d R = mb.linkRotation(L.name);
    Izz += (R * L.inertia.matrix() * R.transpose())(2, 2);
    b.mass_kg += L.mass;
    mc += L.mass * c;
    pts.push_back({L.mass, xy(c)});
  }
  if (!(b.mass_kg > 0)) throw AnalysisError("infeasible: the links distal to joint '" + J.name + "' have no mass");
  b.com_m = xy(mc / b.mass_kg);
  const Vector2d g = b.com_m - b.joint_m;
  b.G_distance_m = g.norm();
  if (b.G_distance_m < 1e-9)
    throw AnalysisError("infeasible: the centre of mass of the links distal to '" + J.name +
                        "' lies on its axis: the body has no centre of percussion (eq. 10 divides by |G|)");
  b.theta_G_rad = std::atan2(g.y(), g.x());
  double IO = Izz;
  for (const auto& pt : pts) IO += pt.m * (pt.c - b.joint_m).squaredNorm();
  b.inertia_about_joint_kg_m2 = IO;
  b.K_m = IO / (b.mass_kg * b.G_distance_m);  // eq. 10
  const Eigen::Matrix3d Rc = mb.linkRotation(J.child);
  if (Rc.col(0).head<2>().norm() < 1e-3) {  // the link's x axis is (nearly) vertical: use the line O -> G
    b.link_angle_rad = b.theta_G_rad;
    b.offset_rad = 0;
    b.angle_reference = "the line from the passive joint to G (the link's x axis is vertical)";
  } else {
    b.link_angle_rad = planarAngle(Rc);
    b.offset_rad = wrapPi(b.theta_G_rad - b.link_angle_rad);
  }
  return b;
}

RobotState stateAfterImpact(const Scenario& sc) {
  if (!sc.blocks.count("impact")) throw InputError(sc.file, "/recovery/start", "\"impact\" needs an \"impact\" block in the scenario");
  ImpactOptions io = parseImpactOptions(sc);
  ImpactResult ir = analyseImpact(sc.robot, sc.state, io);
  if (ir.series.q.empty()) throw AnalysisError("the impact simulation gave no samples");
  RobotState s = sc.state;
  for (size_t j = 0; j < sc.robot.dof(); ++j) {
    s.q[static_cast<Eigen::Index>(j)] = ir.series.q.back()[j];
    s.qdot[static_cast<Eigen::Index>(j)] = ir.series.qdot.back()[j];
  }
  return s;
}

RecoveryResult planRecovery(const RobotModel& robot, const RobotState& state0, const RecoveryOptions& o) {
  RecoveryResult res;
  res.robot = robot.name;
  const Joint& PJ = robot.joints[static_cast<size_t>(o.passive_joint)];
  res.collision_link = o.collision_link;
  res.passive_joint = PJ.name;
  const Roles roles = findRoles(robot, o.passive_joint);
  for (int j : roles.active) res.active_joints.push_back(robot.joints[static_cast<size_t>(j)].name);
  for (int j : roles.blocked) res.blocked_joints.push_back(robot.joints[static_cast<size_t>(j)].name);
  requireHorizontalPlane(robot);  // sec. 3.1: G(q) = 0

  RobotState state = state0;
  for (int j : roles.blocked) state.qdot[j] = 0;  // blocked joints do not move

  // the case: arm only (sec. 3.2.1) or base-assisted (sec. 3.2.2, eq. 19-20), and the limits it is held to
  Multibody probe(robot);
  probe.setState(state);
  for (int j : roles.active) requirePlanarAxis(probe, robot.joints[static_cast<size_t>(j)], "active");
  requirePlanarAxis(probe, PJ, "passive");
  selectCase(robot, probe, roles, PJ, state, res);
  listLimits(robot, roles, o, res);
  res.control = o.control;
  if (PJ.damping > 0)
    res.warnings.push_back("joint '" + PJ.name + "' has damping " + fmtNum(PJ.damping) +
                           " N m s/rad: the plan assumes a frictionless passive joint (De Luca & Oriolo 2000); the simulation includes the "
                           "damping" +
                           (o.control == RecoveryControl::OpenLoop ? std::string(", which the open-loop passive angle does not correct")
                                                                   : std::string(", which the closed loop corrects")));
  if (o.control == RecoveryControl::OpenLoop && !o.robustness.enabled)
    res.warnings.push_back(
        "open loop: the drivers follow the planned passive-joint path only; the passive angle follows only as far as "
        "the robot is the plan's model (no feedback on the angle or on P), and the robustness check is off: the verdict holds for the "
        "model only");

  // the lumped body (eq. 9-10), the initial state and the target
  const Start st0 = lumpedStart(robot, probe, o, res);
  const PassiveFrame& f = st0.f;
  resolveTarget(robot, state, o, roles, st0, res);

  // the plan (eq. 11, 27), in the lumped body's angle theta_G = link angle + offset
  res.phases = buildPlan(f.O0, st0.Od0, res.angle0 + f.off, res.rate0, res.O_target, res.angle_target + f.off, f.K, o);
  res.plan_time_s = res.phases.empty() ? 0 : res.phases.back().start_s + res.phases.back().duration_s;
  if (res.kind == RecoveryCase::ArmOnly) checkArmPlan(robot, state, roles, f, probe, o, res);  // eq. 17
  if (!o.simulate) {
    res.verdict = "planned (not simulated)";
    // the limits left to the simulation are named in the warning above (limits_unchecked)
    if (res.kind == RecoveryCase::ArmOnly)
      res.warnings.push_back("plan only: the joint positions and velocities were checked along the plan");
    return res;
  }

  // verification by simulation (eq. 18): drivers prescribed, passive joint free; then the robustness
  // check (the same plan and controller on perturbed robots) and the verdict
  const RecoveryResult planned = res;
  simulateRecovery(robot, state, o, roles, f, res);
  summarise(o, res);
  limitRatios(robot, roles, res, res.limit_ratio, &res);
  res.nominal_recovered = res.recovered;
  if (o.robustness.enabled) checkRobustness(robot, state, o, roles, f, planned, res);
  if (res.perturbed.empty())
    res.warnings.push_back(
        "no robustness check ran (recovery.robustness is false or every perturbation is 0): the verdict holds for the "
        "model only");
  verdict(res);
  return res;
}

}  // namespace hstool
