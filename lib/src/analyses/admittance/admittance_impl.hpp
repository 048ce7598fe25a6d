// Internal (lib/src/analyses/admittance): what the admittance files share. The observer-driven
// feed-forward of method IV (seed 003 eq. 21-23) and the one control loop of a method over the input
// (eq. 4-8 in x and y, eq. 24-25 in z, the observer of eq. 14), stepped one control period at a time.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/admittance.hpp"

namespace hstool {
namespace admittance {

/// eq. 22's gate per joint, decided from the observer's state at the start of the control period.
/// platformSplitModel without the axle-line check (the parser's check names the file and key).
PlatformSplitModel platformSplitGeometry(const RobotModel& robot, const RobotState& state);
Eigen::VectorXd feedForwardGate(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat,
                                const Eigen::Vector3d& Fhat_dot);
/// eq. 21-23: the velocity feed-forward J_v T K_f gate M^-1 J_v^T F_hat.
Eigen::Vector3d feedForward(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat,
                            const Eigen::VectorXd& gate);

/// The z support M z'' + B z' + K (z - z_d) = F_z (eq. 24-25), exact zero-order-hold discretization:
/// [z - z_d, z'](k+1) = Phi [z - z_d, z'](k) + Gam F_z(k).
struct ZSupport {
  Eigen::Matrix2d Phi;
  Eigen::Vector2d Gam;
};
ZSupport discretizeZSupport(const AdmittanceParams& p, const std::string& who);

/// One method's controller over the control periods: its state and its per-period laws.
struct ControlLoop {
  const AdmittanceInput& in;
  AdmittanceMethod m;
  const AdmittanceParams& p;
  const FeedForwardModel* ff;
  std::string who;  ///< "admittance method X" (messages)
  double T;
  ZSupport z;
  double aobs;                                   ///< the observer's gain per period, 1 - exp(-nu T) (eq. 14, 20)
  bool fuzzy, varmass;                           ///< fuzzy damping (eq. 8), virtual mass of eq. 6
  Eigen::Vector2d vd = Eigen::Vector2d::Zero();  ///< admittance velocity (x, y)
  Eigen::Vector2d ez = Eigen::Vector2d::Zero();  ///< z - z_d, z'
  Eigen::Vector3d Fhat = Eigen::Vector3d::Zero(), dvf = Eigen::Vector3d::Zero(), Fhat_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d vr = Eigen::Vector3d::Zero(), xr = Eigen::Vector3d::Zero();  ///< the robot's velocity and position
  Eigen::VectorXd gate;

  ControlLoop(const AdmittanceInput& in, AdmittanceMethod m, const AdmittanceParams& p, const FeedForwardModel* ff, std::string who);
  /// The damping (eq. 8, else C0) and the virtual mass (eq. 6, else beta C0) at (v, F).
  void dampingAndMass(double v, double F, double& C, double& M) const;
  /// eq. 4 over one period with C, M held: the exact step of M v' + C v = F.
  double admittanceStep(double vd_, double F, double C, double M) const;
  /// The force at period k (time t): the input's, the person's arm (walking) or the inverse solve's.
  Eigen::Vector3d force(long k, long n, double t, const std::vector<Eigen::Vector3d>& past_F, double& max_residual) const;
  /// The step to t + T with the force F and the damping and mass C, M of this period.
  void advance(const Eigen::Vector3d& F, const Eigen::Vector2d& C, const Eigen::Vector2d& M);

 private:
  Eigen::Vector3d inverseForce(double t, const Eigen::Vector3d& start, double& residual) const;
  double nextVelocity(const Eigen::Vector3d& Fv, int axis) const;
};

}  // namespace admittance
}  // namespace hstool
