// Internal (lib/src/analyses/impedance): what the impedance files share. The controller (seed 002:
// the Cartesian impedance law eq. 3-8 with the damping of footnote 2, the null-space damping of eq. 20
// and 24-25, the platform admittance of eq. 2, the optional potentials of eq. 9-10, 11-13 and 17 in the
// spaces of eq. 21-23), the start pose, and the steps of the simulation
// (simulate.cpp) that the driver in impedance.cpp calls.
#pragma once
#include <Simbody.h>

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/impedance.hpp"
#include "multibody/multibody_impl.hpp"

namespace hstool {
namespace impedance {

std::string fmtShort(double v);  ///< a number for a message, 6 significant digits
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& R);
/// The base's planar pose [x, y, yaw] in the world (zero for a fixed base).
Eigen::Vector3d basePose(const MultibodyImpl& m, const SimTK::State& s);
/// The arm's block of the mass matrix M(q) (rows and columns arm_u).
/// The arm's joint-space mass matrix at s, with the engaged drives' reflected inertia `drive_B` (per arm
/// joint; the plant carries the same as rotors, addControllerElements) on its diagonal (issue 17).
Eigen::MatrixXd armMassMatrix(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, const std::vector<int>& arm_u,
                              const std::vector<double>& drive_B);

/// The controller: impedance torques on the arm (eq. 3-8, 20-25) and the platform admittance (eq. 2),
/// computed once per state (Simbody calls the force and the motion several times an evaluation).
struct Controller {
  const MultibodyImpl* m = nullptr;
  const ImpedanceOptions* o = nullptr;
  // by index: a MobilizedBody handle shares ownership of its body, and the platform Motion (owned by
  // the base body) holds this controller
  SimTK::MobilizedBodyIndex body_index;
  const SimTK::MobilizedBody& body() const { return m->matter.getMobilizedBody(body_index); }
  SimTK::Vec3 station;
  Eigen::Vector3d xd = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Rd = Eigen::Matrix3d::Identity();
  std::vector<int> rows;  // task rows of [v; w]
  Eigen::MatrixXd K;
  std::vector<int> arm_u, base_u;
  std::vector<double> drive_B;                                  ///< per arm joint: engaged drive's n^2 I_r (0: none)
  std::vector<std::pair<size_t, SimTK::MobilizedBody>> rotors;  ///< the plant's drive rotors (joint, body)
  mutable StateKey key;
  mutable Eigen::VectorXd tau_arm, base_udot, null_speed;
  mutable Eigen::MatrixXd Lambda, D;
  mutable std::string fault;            ///< the first singular configuration met (reported after the step)
  mutable std::string fault_q;          ///< its joint positions, "[q1, q2, ...]" (rad)
  mutable bool fault_diverged = false;  ///< the state met there had exploded (|q| > 1e4 rad or not finite)
  std::vector<double> lower, upper;     ///< the arm joints' limits (rad or m), for the end stops (eq. 17)
  // the potentials at the state (before any projection), their energies and what they watch
  mutable Eigen::VectorXd tau_lim, tau_sa;  ///< eq. 17 (with its zone damping), eq. 13; per arm joint
  mutable Eigen::VectorXd tau_ca;           ///< eq. 9-10 (with its damping); per arm joint
  mutable double V_lim = 0, V_sa = 0, m_kin = 0, V_ca = 0;
  mutable double pair_distance = 0;                       ///< the smallest surface distance of the point pairs
  mutable int pair_nearest = -1;                          ///< that pair's index in o.collision.pairs
  std::vector<SimTK::MobilizedBodyIndex> pair_a, pair_b;  ///< per pair (pair_b invalid: a world point)
  std::vector<SimTK::Vec3> station_a, station_b;
  mutable double limit_distance = 0;  ///< the smallest distance of an arm joint to a limit
  mutable int limit_joint = -1;       ///< that joint (-1: no joint has limits)

  /// tau_arm, null_speed, base_udot, Lambda and D at s (a singular state records `fault` and zeroes them).
  void compute(const SimTK::State& s) const;

  /// The task Jacobian J (task rows x nu), its arm columns Ja, M^-1 Ja^T and Lambda^-1 = Ja M^-1 Ja^T (eq. 4).
  struct TaskJacobians {
    Eigen::MatrixXd J, Ja, MiJt, Li;
  };
  TaskJacobians taskJacobians(const SimTK::State& s) const;
  /// True (and the fault recorded, the outputs zeroed) when Ja's condition exceeds 100.
  bool singular(const SimTK::State& s, const Eigen::MatrixXd& Ja) const;
  /// The Cartesian impedance force F = -K e - D(q) x' (eq. 5-6) on the task rows.
  Eigen::VectorXd taskForce(const SimTK::State& s) const;
  /// The task rows' arm Jacobian Ja at s (for the manipulability and its finite-difference derivative).
  Eigen::MatrixXd armTaskJacobian(const SimTK::State& s) const;
  /// The end stops (eq. 17): tau_lim, V_lim and the nearest limit at s.
  void endStops(const SimTK::State& s) const;
  /// The singularity avoidance (eq. 11-13): m_kin, V_sa and tau_sa = -dV/dm (dm/dq)^T, dm/dq_k = m tr((Ja Ja^T)^-1 Ja dJa_k^T)
  /// with dJa_k = dJa/dq_k by central differences of the Jacobian.
  void singularityAvoidance(const SimTK::State& s, const Eigen::MatrixXd& Ja) const;
  /// The point-pair collision avoidance (eq. 9-10): tau_ca, V_ca and the nearest pair at s.
  void collisionAvoidance(const SimTK::State& s) const;
  /// The total energy at s after compute(s): kinetic (links and rotors) + 1/2 e^T K e + V_lim + V_sa + V_ca
  /// (gravity is compensated exactly by g(q), so its potential is left out).
  double energy(const SimTK::State& s) const;
  /// tau = J^T F + the main-space terms + N (the null-space terms) (eq. 8, 20-25; TermSpace).
  void armTorques(const SimTK::State& s, const TaskJacobians& tj, const Eigen::VectorXd& F) const;
  /// The platform's prescribed acceleration from M_b v' + D_b v = tau_b (eq. 2).
  void platformAdmittance(const SimTK::State& s, const Eigen::MatrixXd& J, const Eigen::VectorXd& F) const;
};

/// Adds the impedance force (with the gravity compensation g(q) of eq. 3, 8) and, with a platform,
/// the base's admittance motion (eq. 2) to the system being built.
void addControllerElements(MultibodyImpl& m, const std::shared_ptr<Controller>& ctl, const RobotModel& robot, bool platform);

/// The unit step direction on the task rows (translation, else rotation) and the step's size.
struct StepDirection {
  Eigen::VectorXd e;
  double amp = 0;
  bool trans = false;
};

/// The integrator's budget (docs/formats.md "Limits"): the steps the samples and the linearized loop's
/// fastest rate need, and the most it may attempt.
struct StepBudget {
  double expected_steps = 0;
  long budget = 0;
};
StepBudget stepBudget(const MultibodyImpl& m, const SimTK::State& s0, const Controller& ctl, const ImpedanceResult& res,
                      const ImpedanceOptions& o);

/// What the summary needs from the end of the simulation.
struct SimulationEnd {
  SimTK::State state;
  Eigen::Vector3d last_x = Eigen::Vector3d::Zero();
  double final_rot_err = 0;
  double lowest_energy_J = 0;  ///< the lowest total energy so far (the potentials' passivity check)
};
/// Integrates the step from s0 over duration_s and records the series and the running maxima in res.
SimulationEnd simulateStep(MultibodyImpl& m, const SimTK::State& s0, Controller& ctl, const Eigen::Vector3d& x0, const Eigen::Matrix3d& R0,
                           const StepDirection& dir, const StepBudget& budget, const RobotModel& robot, const ImpedanceOptions& o,
                           ImpedanceResult& res);
/// The step-response metrics, the steady-state errors, the null-space motion and the warnings.
void summarise(MultibodyImpl& m, const Controller& ctl, const SimulationEnd& end, const RobotModel& robot, const RobotState& state,
               const ImpedanceOptions& o, ImpedanceResult& res);

}  // namespace impedance
}  // namespace hstool
