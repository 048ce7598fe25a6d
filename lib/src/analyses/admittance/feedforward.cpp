// admittance method IV's velocity feed-forward (seed 003 eq. 21-23): the robot's J_v and M at the
// scenario's configuration, eq. 22's gate and the feed-forward velocity.
#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

#include "analyses/admittance/admittance_impl.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

FeedForwardModel feedForwardModel(const RobotModel& robot, const RobotState& state) {
  FeedForwardModel f;
  if (!robot.tool) throw AnalysisError("method IV's feed-forward needs the robot's tool (the hand holds it)");
  Eigen::MatrixXd J, M;
  std::optional<Multibody> mb;
  try {
    mb.emplace(robot);
    mb->setState(state);
    J = mb->stationJacobian(robot.tool->link, robot.tool->offset.p);
    M = mb->rigidMassMatrix();  // the links alone (docs/formats.md "drive")
  } catch (const AnalysisError&) {
    throw;
  } catch (const std::exception& e) {
    throw AnalysisError("method IV's feed-forward: the Jacobian and mass matrix of robot '" + robot.name +
                        "' at the scenario's q could not be computed: " + libraryReason(e.what()));
  }
  const auto n = static_cast<Eigen::Index>(robot.dof());
  f.Jv.resize(3, n);
  f.M.resize(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    f.Jv.col(a) = J.col(mb->jointU(static_cast<int>(a)));
    for (Eigen::Index b = 0; b < n; ++b) f.M(a, b) = M(mb->jointU(static_cast<int>(a)), mb->jointU(static_cast<int>(b)));
  }
  f.MinvJvT = f.M.ldlt().solve(f.Jv.transpose());
  if (!f.MinvJvT.allFinite()) throw AnalysisError("method IV's feed-forward: the arm's mass matrix at the scenario's q is singular");
  return f;
}

PlatformSplitModel admittance::platformSplitGeometry(const RobotModel& robot, const RobotState& state) {
  if (robot.base.type != BaseType::DiffDrive)
    throw AnalysisError("admittance velocity_split (seed 003 eq. 47-48) needs a diff-drive base (robot '" + robot.name + "' has none)");
  if (!robot.tool) throw AnalysisError("admittance velocity_split needs the robot's tool (the hand holds it)");
  PlatformSplitModel s;
  s.speed_limit_m_s = robot.base.limits.speed;
  s.yaw_rate_limit_rad_s = robot.base.limits.yaw_rate;
  RobotState at = state;  // the base at the origin, heading x: the map at yaw 0
  at.base_x = at.base_y = at.base_yaw = 0;
  at.qdot.setZero();
  Eigen::MatrixXd Jf;
  std::optional<Multibody> mb;
  try {
    mb.emplace(robot);
    mb->setState(at);
    Jf = mb->frameJacobian(robot.tool->link, robot.tool->offset.p);
    s.tool_offset_m = mb->pointInWorld(robot.tool->link, robot.tool->offset.p).head<2>();
    // eq. 1-3: the base's columns over (v, omega) by the one no-slip definition
    s.Jh0 = (Jf * mb->diffDriveBasis()).topRows(2);
  } catch (const AnalysisError&) {
    throw;
  } catch (const std::exception& e) {
    throw AnalysisError("admittance velocity_split: the tool Jacobian of robot '" + robot.name +
                        "' could not be computed: " + libraryReason(e.what()));
  }
  const auto n = static_cast<Eigen::Index>(robot.dof());
  Eigen::MatrixXd Ja(6, n);
  for (Eigen::Index a = 0; a < n; ++a) Ja.col(a) = Jf.col(mb->jointU(static_cast<int>(a)));
  Eigen::Matrix<double, 6, 1> ez = Eigen::Matrix<double, 6, 1>::Zero();
  ez[2] = 1;  // the vertical tool velocity, orientation and horizontal position held (eq. 48's arm share)
  s.arm_per_vz = Ja.completeOrthogonalDecomposition().solve(ez);
  const double miss = (Ja * s.arm_per_vz - ez).norm();  // a rank-deficient arm: least squares, not vertical
  if (!(miss <= 1e-6))
    s.arm_warning = "the arm cannot move the tool straight up at the scenario's q (J_arm J_arm^+ e_z misses e_z by " + fmtNum(miss) +
                    "): the vertical share is a least-squares motion";
  return s;
}

PlatformSplitModel platformSplitModel(const RobotModel& robot, const RobotState& state) {
  PlatformSplitModel s = admittance::platformSplitGeometry(robot, state);
  if (!(std::abs(s.Jh0.determinant()) >= kSplitMinAxleOffset_m))
    throw AnalysisError("admittance velocity_split: the tool is on the platform's axle line (offset " + fmtNum(s.tool_offset_m.x()) +
                        " m ahead, less than " + fmtNum(kSplitMinAxleOffset_m) +
                        " m): the nonholonomic platform's yaw rate for a sideways motion would be unbounded");
  return s;
}

namespace admittance {

// eq. 22 as read here: joint j (j < 3) gets gain kf when |tau_j| >= tau_dl or |dtau_j| >= dtau_du, the
// sine ramp 0.5 (sin(sa |dtau_j| + sb) + 1) between dtau_dl and dtau_du, 0 below; the thresholds are the
// ends of the sine's rise, dtau_dl = (3 pi / 2 - sb) / sa and dtau_du = (5 pi / 2 - sb) / sa.
// The gate is decided from the observer's state at the start of the control period (its estimate and
// rate then), the feed-forward applied with the updated estimate: a causal controller, and a gate that
// does not jump with the force being solved for in the inverse problem.
Eigen::VectorXd feedForwardGate(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat,
                                const Eigen::Vector3d& Fhat_dot) {
  const Eigen::VectorXd tau = ff.Jv.transpose() * Fhat, dtau = ff.Jv.transpose() * Fhat_dot;
  const double dl = (1.5 * M_PI - p.sb) / p.sa, du = (2.5 * M_PI - p.sb) / p.sa;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(tau.size());
  for (Eigen::Index j = 0; j < std::min<Eigen::Index>(3, tau.size()); ++j) {
    const double a = std::abs(tau[j]), r = std::abs(dtau[j]);
    if (a >= p.torque_threshold_Nm || r >= du)
      g[j] = 1;
    else if (r > dl)
      g[j] = 0.5 * (std::sin(p.sa * r + p.sb) + 1);
  }
  return g;
}
Eigen::Vector3d feedForward(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat,
                            const Eigen::VectorXd& gate) {
  const Eigen::VectorXd qf = p.T_s * p.kf * gate.asDiagonal() * (ff.MinvJvT * Fhat);  // eq. 21: T K_f M^-1 tau
  return ff.Jv * qf;                                                                  // eq. 23
}

}  // namespace admittance
}  // namespace hstool
