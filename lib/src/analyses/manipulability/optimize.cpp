// manipulability --optimize: seed 003's posture optimizer (eq. 39-47) as named steps: the gradient
// of F, its projection in the null space of the tool pose task (eq. 40), the pose correction through
// J+ (eq. 41-45), the joint and torque limits (eq. 38) and a final Gauss-Newton clean-up of the pose.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

#include "hstool/analyses/manipulability.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"
#include "manipulability_steps.hpp"

namespace hstool {

namespace {

using manipulability::diffDriveColumns;

/// The task Jacobian over the commanded velocities: [base (v, omega) or none; arm joints], rows [v; w].
Eigen::MatrixXd taskJacobian(const Multibody& mb, const RobotModel& r, const std::string& link, const Eigen::Vector3d& p, int& nb) {
  Eigen::MatrixXd Jf = mb.frameJacobian(link, p);
  const size_t n = r.dof();
  const bool dd = r.base.type == BaseType::DiffDrive;
  nb = dd ? 2 : 0;
  Eigen::MatrixXd J(6, static_cast<Eigen::Index>(n) + nb);
  if (dd) J.leftCols(2) = diffDriveColumns(mb, Jf);
  for (size_t j = 0; j < n; ++j) J.col(nb + static_cast<Eigen::Index>(j)) = Jf.col(mb.jointU(static_cast<int>(j)));
  return J;
}

double objectiveF(Multibody& mb, const RobotState& s, const ManipulabilityOptions& o) {
  return *analyseManipulability(mb, s, o).F;  // optimizePosture checks that W_lim is known
}

/// The tool pose held by the optimizer (the pose at the start).
struct PoseTarget {
  Eigen::Vector3d p_d;
  Eigen::Matrix3d R_d;
};

/// The pose error at mb's state (eq. 41-45): [p_d - p; the rotation vector of R_d R^T].
Eigen::Matrix<double, 6, 1> poseError(const Multibody& mb, const PoseTarget& t, const ManipulabilityOptions& o) {
  Eigen::Vector3d ep = t.p_d - mb.pointInWorld(o.link, o.point_link_m);
  Eigen::AngleAxisd aa(t.R_d * mb.linkRotation(o.link).transpose());
  Eigen::Matrix<double, 6, 1> e;
  e << ep, aa.angle() * aa.axis();
  return e;
}

/// The gradient of F with respect to the arm joints (central differences; eq. 39 moves only the
/// arm), over the task Jacobian's columns (the base's entries zero).
Eigen::VectorXd gradientF(Multibody& probe, const RobotState& s, const ManipulabilityOptions& o, size_t n, int nb, Eigen::Index cols) {
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(cols);
  const double h = 1e-6;
  for (size_t j = 0; j < n; ++j) {
    RobotState a = s, b = s;
    a.q[static_cast<Eigen::Index>(j)] += h;
    b.q[static_cast<Eigen::Index>(j)] -= h;
    grad[nb + static_cast<Eigen::Index>(j)] = (objectiveF(probe, a, o) - objectiveF(probe, b, o)) / (2 * h);
  }
  return grad;
}

/// s moved by a step over the task Jacobian's columns: the arm joints (clamped to their limits when
/// asked), the nonholonomic base integrated over the unit step.
RobotState applyStep(const RobotModel& robot, const RobotState& s, const Eigen::VectorXd& step, int nb, bool clamp_to_limits) {
  RobotState next = s;
  for (size_t j = 0; j < robot.dof(); ++j) {
    double q = s.q[static_cast<Eigen::Index>(j)] + step[nb + static_cast<Eigen::Index>(j)];
    const auto& L = robot.joints[j].limits;
    next.q[static_cast<Eigen::Index>(j)] = clamp_to_limits ? std::clamp(q, L.lower, L.upper) : q;
  }
  if (nb == 2) {  // integrate the nonholonomic base over the unit step
    double v = step[0], w = step[1];
    next.base_x += v * std::cos(s.base_yaw);
    next.base_y += v * std::sin(s.base_yaw);
    next.base_yaw += w;
  }
  return next;
}

/// eq. 38's constraint: a holding torque beyond its joint's torque limit.
bool overTorqueLimit(const RobotModel& robot, const ManipulabilityResult& mi) {
  bool over = false;
  for (size_t j = 0; j < robot.dof(); ++j)
    over = over || (robot.joints[j].limits.torque > 0 &&
                    std::abs(mi.gravity_torques[static_cast<Eigen::Index>(j)]) > robot.joints[j].limits.torque);
  return over;
}

/// The final pose clean-up: a few Gauss-Newton steps on the pose error alone.
RobotState poseCleanup(Multibody& mb, const RobotModel& robot, RobotState s, const PoseTarget& t, const ManipulabilityOptions& o) {
  for (int k = 0; k < 20; ++k) {
    mb.setState(s);
    int nb = 0;
    Eigen::MatrixXd J = taskJacobian(mb, robot, o.link, o.point_link_m, nb);
    Eigen::VectorXd step = J.completeOrthogonalDecomposition().solve(poseError(mb, t, o));
    s = applyStep(robot, s, step, nb, false);
  }
  return s;
}

/// v with d significant digits (the warning's numbers).
std::string sig(double v, int d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", d, v);
  return buf;
}

std::optional<double> relChange(double a, double b) {
  if (!(std::abs(a) > 0)) return std::nullopt;
  return (b - a) / std::abs(a);
}

/// The sub-objectives' relative changes and the warning when F1 (eq. 29) collapses while F (eq. 38)
/// rises: the weighted objective traded the manipulability away for F2's force capacity.
void tradeOffs(PostureOptimization& res, const ManipulabilityOptions& o) {
  const ManipulabilityResult &a = res.indices_before, &b = res.indices_after;
  res.objective_changes = {{"F1", relChange(a.F1, b.F1)},
                           {"F2", relChange(*a.F2, *b.F2)},
                           {"F3", relChange(a.F3, b.F3)},
                           {"F", relChange(*a.F, *b.F)},
                           {"yoshikawa", relChange(a.yoshikawa, b.yoshikawa)}};
  const auto dF1 = relChange(a.F1, b.F1);
  if (*b.F > *a.F && dF1 && *dF1 < -o.F1_drop_warning)
    res.warnings.push_back("F1 (det(J J^T), seed 003 eq. 29) fell by " + sig(-100 * *dF1, 3) + " % (" + sig(a.F1, 3) + " -> " +
                           sig(b.F1, 3) + "; Yoshikawa's index " + sig(a.yoshikawa, 3) + " -> " + sig(b.yoshikawa, 3) + ") while F rose " +
                           sig(*a.F, 4) + " -> " + sig(*b.F, 4) +
                           ": the weighted objective (eq. 38) traded manipulability for the other terms (F2 " + sig(*a.F2, 4) + " -> " +
                           sig(*b.F2, 4) + ", F3 " + sig(a.F3, 4) + " -> " + sig(b.F3, 4) +
                           "); the threshold is manipulability.F1_drop_warning = " + fmtNum(o.F1_drop_warning) +
                           ", the trade is set by manipulability.weights");
}

}  // namespace

LoadedTorques loadedTorques(Multibody& mb, const RobotState& state, const ManipulabilityOptions& o, const std::string& name) {
  const RobotModel& robot = mb.model();
  const size_t n = robot.dof();
  mb.setState(state);
  const Eigen::VectorXd g = mb.gravityTorques();
  const Eigen::MatrixXd Jf = mb.frameJacobian(o.link, o.point_link_m);
  LoadedTorques t;
  t.name = name;
  t.q_rad = state.q;
  t.no_load_Nm = Eigen::VectorXd(static_cast<Eigen::Index>(n));
  t.with_load_Nm = Eigen::VectorXd(static_cast<Eigen::Index>(n));
  for (size_t j = 0; j < n; ++j) {
    const int u = mb.jointU(static_cast<int>(j));
    t.no_load_Nm[static_cast<Eigen::Index>(j)] = g[u];
    // static balance: tau + J^T F_load = g(q), so the motors hold tau = g(q) - J_v^T F_load
    t.with_load_Nm[static_cast<Eigen::Index>(j)] = g[u] - Jf.col(u).head<3>().dot(o.tool_load_N);
    const double lim = robot.joints[j].limits.torque > 0                         ? robot.joints[j].limits.torque
                       : o.W_lim && (*o.W_lim)[static_cast<Eigen::Index>(j)] > 0 ? 1 / (*o.W_lim)[static_cast<Eigen::Index>(j)]
                                                                                 : 0;
    const double tau = t.with_load_Nm[static_cast<Eigen::Index>(j)];
    if (lim > 0 && std::abs(tau) > lim) {
      t.exceeds_torque_limit.push_back(robot.joints[j].name);
      t.exceed_detail +=
          (t.exceed_detail.empty() ? "'" : ", '") + robot.joints[j].name + "' " + sig(std::abs(tau), 3) + " > " + sig(lim, 3) + " N m";
    }
  }
  return t;
}

std::vector<std::optional<double>> relativeMagnitudeChange(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  std::vector<std::optional<double>> r;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    r.push_back(!(std::abs(a[i]) > 1e-6 * a.norm()) ? std::nullopt
                                                    : std::optional<double>((std::abs(b[i]) - std::abs(a[i])) / std::abs(a[i])));
  return r;
}

PostureOptimization optimizePosture(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o,
                                    const OptimizeOptions& opt) {
  if (!o.W_lim) throw AnalysisError("the posture optimizer maximizes seed 003's F, which needs " + o.W_lim_missing);
  PostureOptimization res;
  res.before = state;
  Multibody mb(robot);
  Multibody probe(robot);  // a second system for the objective, so that mb keeps the iterate
  res.indices_before = analyseManipulability(probe, state, o);
  RobotState s = state;
  s.qdot.setZero();
  mb.setState(s);
  const PoseTarget target{mb.pointInWorld(o.link, o.point_link_m), mb.linkRotation(o.link)};
  const size_t n = robot.dof();
  double F = *res.indices_before.F, F_ref = F;
  res.history_F.push_back(F);
  res.stopped_by = "iterations";
  for (int it = 0; it < opt.max_iterations; ++it) {
    mb.setState(s);
    int nb = 0;
    Eigen::MatrixXd J = taskJacobian(mb, robot, o.link, o.point_link_m, nb);
    Eigen::VectorXd grad = gradientF(probe, s, o, n, nb, J.cols());
    Eigen::MatrixXd Jp = J.completeOrthogonalDecomposition().pseudoInverse();
    Eigen::MatrixXd N = Eigen::MatrixXd::Identity(J.cols(), J.cols()) - Jp * J;  // eq. 40 null-space projector
    Eigen::VectorXd zn = N * grad;
    double scale = zn.tail(static_cast<Eigen::Index>(n)).cwiseAbs().maxCoeff();
    if (!(scale > 1e-14)) {
      res.stopped_by = "gradient in the null space is zero";
      break;
    }
    zn *= opt.max_joint_step_rad / scale;
    // pose correction (eq. 41-45): drive the pose error to zero through J+
    mb.setState(s);
    Eigen::VectorXd step = zn + Jp * poseError(mb, target, o);
    RobotState next = applyStep(robot, s, step, nb, true);
    ManipulabilityResult mi = analyseManipulability(probe, next, o);
    if (overTorqueLimit(robot, mi)) {
      res.stopped_by = "a joint torque limit";
      break;
    }
    s = next;
    F = *mi.F;
    res.history_F.push_back(F);
    res.iterations = it + 1;
    if (res.iterations % 100 == 0) {
      if (std::abs(F - F_ref) <= opt.tolerance * std::max(1.0, std::abs(F))) {
        res.stopped_by = "converged";
        break;
      }
      F_ref = F;
    }
  }
  s = poseCleanup(mb, robot, s, target, o);
  mb.setState(s);
  res.position_error_m = (target.p_d - mb.pointInWorld(o.link, o.point_link_m)).norm();
  res.orientation_error_rad = Eigen::AngleAxisd(target.R_d * mb.linkRotation(o.link).transpose()).angle();
  res.after = s;
  res.indices_after = analyseManipulability(probe, s, o);
  res.tool_load_N = o.tool_load_N;
  res.torques.push_back(loadedTorques(probe, res.before, o, "before"));
  res.torques.push_back(loadedTorques(probe, res.after, o, "after"));
  if (o.reference_q_rad) {  // at the start's base pose: g(q) and J_v^T F of a vertical load do not depend on it
    RobotState ref = res.before;
    ref.q = *o.reference_q_rad;
    res.torques.push_back(loadedTorques(probe, ref, o, o.reference_name));
  }
  tradeOffs(res, o);
  for (const auto& t : res.torques)
    if (!t.exceeds_torque_limit.empty())
      res.warnings.push_back("posture '" + t.name + "': holding the tool load (" + sig(o.tool_load_N.x(), 4) + ", " +
                             sig(o.tool_load_N.y(), 4) + ", " + sig(o.tool_load_N.z(), 4) + ") N needs |tau| above the torque limit at " +
                             t.exceed_detail + " (eq. 38's constraint here uses g(q) without the load)");
  return res;
}

}  // namespace hstool
