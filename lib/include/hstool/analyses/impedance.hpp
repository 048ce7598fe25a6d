// impedance: seed 002's Cartesian impedance (sec. III-A): damping by the double diagonalization of
// the task-space inertia and the stiffness (footnote 2), and a simulated set-point step with
// tau = J^T (-K dx - D dx') + g(q) (eq. 3-8), null-space damping projected with the dynamically
// consistent N = I - J^T (J^+)^T (eq. 20, 24-25) and an optional platform admittance
// M_b v' + D_b v = tau_b (eq. 2). Optional potentials (off by default): the point-pair collision
// avoidance (eq. 9-10), the singularity avoidance on the manipulability measure (eq. 11-13) and the joint
// end stops (eq. 17), each placed at the main task's level or in its null space (the task priorities of
// eq. 21-23, stated in TermSpace). One TCP: the two-TCP impedance of eq. 4, 7 is refused by the parser.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/task_axes.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"
#include "hstool/numerics/second_order.hpp"

namespace hstool {

/// Footnote 2 of seed 002: Q with Q^T Q = Lambda and K = Q^T K0 Q (K0 diagonal);
/// D = 2 Q^T diag(zeta sqrt(k0_i)) Q. The modes (columns of Q^-1) have natural frequencies sqrt(k0_i)
/// and damping ratio zeta each.
struct DoubleDiagonalization {
  Eigen::MatrixXd Q, D, modes;  ///< modes = Q^-1 (columns: Lambda-orthonormal mode shapes)
  Eigen::VectorXd k0, omega;    ///< k0 (1/s^2) and omega = sqrt(k0) (rad/s)
};
/// Lambda symmetric positive definite, K symmetric positive definite, zeta > 0.
DoubleDiagonalization doubleDiagonalize(const Eigen::MatrixXd& Lambda, const Eigen::MatrixXd& K, double zeta);

// secondOrderCrossing (the 1-DOF prediction's time constant) is in hstool/numerics/second_order.hpp.
/// Limits (docs/formats.md "Limits"). The output samples: duration_s / sample_s <= kImpedanceMaxSamples.
/// The integrator's budget, in steps attempted (accepted or rejected, deterministic): the integrator's
/// largest step is sample_s and an explicit Runge-Kutta step is stable only for h |lambda| < ~3, so a
/// simulation needs at least E = samples + duration_s * rate / 3 steps, rate the fastest of the
/// linearized task modes and the null-space damping; E > kImpedanceMaxSteps is refused before any step,
/// and a simulation that takes more than kImpedanceStepFloor + kImpedanceStepFactor * E steps (a loop
/// stiffer than its linearization with the base held: a platform coupling, a long lever) stops with
/// that reason (exit 1) instead of running for hours.
inline constexpr double kImpedanceMaxSamples = 1e5;
inline constexpr double kImpedanceMaxSteps = 2e5;
inline constexpr double kImpedanceStepFactor = 5;
inline constexpr long kImpedanceStepFloor = 2000;
/// parse-time bounds of the potentials (a huge m_0 or activation distance makes V overflow: exit 3, not 1)
inline constexpr double kImpedanceMaxM0 = 1e3;            ///< singularity_avoidance.m_0, m^(translation rows)
inline constexpr double kImpedanceMaxActivation_m = 100;  ///< collision_avoidance.activation_m

/// The priority level of a term (seed 002 eq. 21): Main adds it unprojected to the main task's torque
/// J^T F (the level of the tight collision avoidance tau_ca,I, which the task cannot override), Null
/// projects it with N = I - J^T (J^+)^T into the null space of the main task (eq. 22-23: the paper's
/// place for the end stops and the singularity avoidance; it vanishes on an arm that is not redundant
/// for the task axes, N = 0). The null-space damping of eq. 20 is always in the null space.
enum class TermSpace { Main, Null };
const char* toString(TermSpace s);

/// seed 002 eq. 17: unilateral springs at each joint's limits. d the distance to a limit (q - lower or
/// upper - q), rho the activation distance, k the stiffness at d = rho:
/// V = 1/2 k rho (rho - d)^2 / d for 0 < d < rho (0 beyond rho), so dV/dd = -(k rho / 2) (rho^2 / d^2 - 1)
/// and the stiffness k (rho / d)^3 grows without bound at the limit (hs-tool's form: the paper asks for
/// springs "designed progressively", sec. III-B.5, and gives no closed form); below d = 1e-3 rho V continues linearly (finite). Optional
/// damping -c (rho - d) / rho q' inside the zone (a configuration-dependent damping as D_q,ca(q) of eq. 9; eq. 17 itself has none). Joints
/// without limits are never active. Prismatic joints: m, N/m, N s/m.
struct EndStopOptions {
  bool on = false;
  double activation_rad = 0.2;
  double stiffness_Nm_per_rad = 50;
  double damping_Nms_per_rad = 0;
  TermSpace space = TermSpace::Null;
};
/// seed 002 eq. 11-13: V = k_s (m - m_0)^2 below m_0 on m = sqrt(det(J J^T)) of the task rows' arm
/// Jacobian (J_arms of eq. 11 restricted to the controlled point's task axes), tau = -(dV/dq)^T.
struct SingularityAvoidanceOptions {
  bool on = false;
  double k_s = 1, m_0 = 0.01;  ///< J / (unit of m)^2; m in m^(rows of translation) (m^2 for "xy", m^3 for "trans")
  TermSpace space = TermSpace::Null;
};

/// seed 002 eq. 9: repulsive potentials between point pairs, each point a sphere centre on a link (or,
/// for b, a fixed world point: an obstacle, eq. 9 with a fixed partner; eq. 10, the platform's repulsion
/// on X_odo, is not built). d = |p_a - p_b| - radius_m
/// (the two spheres' radii summed), rho = activation_m, k = stiffness_N_per_m: the progressive spring of
/// the end stops, V = 1/2 k rho (rho - d)^2 / d for d < rho, and the damping of eq. 9's D_q,ca(q) along
/// the pair: -c (rho - d)/rho d', d' = n^T (J_a - J_b) q'_arm. tau = -(dV/dq)^T - D_q,ca q' = (J_a - J_b)^T n (-dV/dd - c (rho - d)/rho
/// d'), n the unit vector from b to a, J the points' translational arm Jacobians.
struct PointPair {
  std::string link_a, link_b;                                                    ///< link_b empty: b is the world point p_b
  Eigen::Vector3d p_a = Eigen::Vector3d::Zero(), p_b = Eigen::Vector3d::Zero();  ///< link frames (p_b: world if link_b empty)
};
struct CollisionAvoidanceOptions {
  bool on = false;
  std::vector<PointPair> pairs;
  double radius_m = 0, activation_m = 0.1, stiffness_N_per_m = 500, damping_Ns_per_m = 0;
  TermSpace space = TermSpace::Main;  ///< eq. 21: the tight avoidance tau_ca,I is at the top level
};

struct ImpedanceOptions {
  std::string source_file;                            ///< the scenario file (for messages)
  std::string link;                                   ///< the controlled point (default: the tool)
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  ///< on `link`, in its frame ("point.xyz")
  TaskAxes axes = TaskAxes::Trans;                    ///< "trans" (3), "all" (6: [v; w]), "xy" (2)
  Eigen::Vector3d stiffness_trans_N_per_m = Eigen::Vector3d::Constant(500);
  Eigen::Vector3d stiffness_rot_Nm_per_rad = Eigen::Vector3d::Constant(100);
  double zeta = 0.7;
  Eigen::Vector3d step_m = Eigen::Vector3d(0.2, 0, 0);     ///< set-point step (world)
  Eigen::Vector3d step_rot_rad = Eigen::Vector3d::Zero();  ///< rotation vector (world)
  double duration_s = 3, sample_s = 0.002, accuracy = 1e-7;
  double null_damping_Nms_per_rad = 1;  ///< D_q,d = d I, eq. 20
  bool platform = false;                ///< the base follows the admittance of eq. 2 (else it is held)
  /// M_b and D_b of eq. 2, [x (or v), y, yaw]: kg, kg, kg m^2 and N s/m, N s/m, N m s/rad
  Eigen::Vector3d platform_mass_kg_kgm2 = Eigen::Vector3d(30, 30, 10);
  Eigen::Vector3d platform_damping_Ns_per_m_Nms_per_rad = Eigen::Vector3d(150, 150, 50);
  EndStopOptions end_stops;                 ///< eq. 17 (off by default)
  SingularityAvoidanceOptions singularity;  ///< eq. 11-13 (off by default)
  CollisionAvoidanceOptions collision;      ///< eq. 9-10 (off by default)
  bool potentials() const { return end_stops.on || singularity.on || collision.on; }
};
ImpedanceOptions parseImpedanceOptions(const Scenario& sc);

struct ImpedanceResult {
  std::string robot, scenario, link;
  TaskAxes axes = TaskAxes::Trans;
  std::vector<std::string> task_axes;
  Eigen::MatrixXd Lambda, K, D;
  DoubleDiagonalization dd;
  double zeta = 0;
  // prediction along the step direction (decoupled 1-DOF: m = 1 / (e^T Lambda^-1 e))
  double apparent_mass_kg = 0, predicted_time_constant_s = 0, predicted_overshoot_percent = 0;
  /// The linearized closed loop at q with the base held (modal superposition of Lambda x'' + D x' + K x = 0
  /// from x(0) = -step): progress along the step over time, its 63 % time and overshoot.
  std::function<double(double)> linear_progress;
  double linear_time_constant_s = -1, linear_overshoot_percent = 0;
  // simulation
  double rise_time_s = 0, time_constant_s = 0, overshoot_percent = 0;
  std::optional<double> settling_time_s;
  double steady_state_error_m = 0, steady_state_error_rad = 0, max_off_axis_m = 0;
  double max_null_space_speed_rad_s = 0, final_null_space_motion_rad = 0;
  bool redundant = false;
  double platform_displacement_m = 0;
  std::vector<double> peak_torque_Nm;
  std::vector<std::string> joints;
  bool reached_63 = false;
  std::vector<std::string> warnings;
  // series
  std::vector<double> t, progress;  ///< progress = (x - x0) . e / |step|
  std::vector<Eigen::Vector3d> tool, base;
  std::vector<double> null_speed;
  // the potentials (filled when o.potentials()): task priorities (eq. 21-23), energy and the distances
  std::vector<std::string> main_space_terms, null_space_terms;
  std::vector<Eigen::VectorXd> q;      ///< arm joint positions per sample (rad or m)
  std::vector<double> energy_J;        ///< kinetic + impedance spring 1/2 e^T K e + end stops + singularity potential + point pairs
  std::vector<double> manipulability;  ///< m_kin of the task rows (eq. 11) per sample
  std::vector<double> limit_distance;  ///< the smallest distance of an arm joint to its limit per sample
  double min_manipulability = 0, min_limit_distance = 0;
  std::optional<double> min_pair_distance_m;  ///< eq. 9-10: the smallest surface distance of a point pair over the run
  std::string min_limit_joint;
  double max_energy_increase_J = 0;  ///< the largest rise of energy_J over any earlier sample (0: non-increasing)
  /// non-empty: max_energy_increase_J certifies nothing and is written null, with this note (a potential in
  /// the null space: N tau is not the gradient of the V counted in energy_J)
  std::string energy_note;
};

/// The potential terms and the energy at one state (the controller's own computation; for the
/// finite-difference tests and checks): the set-point is x0 + step as in the run.
struct ImpedanceTerms {
  double end_stop_energy_J = 0, singularity_energy_J = 0, collision_energy_J = 0, manipulability = 0, energy_J = 0;
  double min_pair_distance_m = 0;  ///< the smallest d of the point pairs (0 without pairs)
  Eigen::VectorXd end_stop_torque_Nm, singularity_torque_Nm, collision_torque_Nm, arm_torque_Nm;  ///< per arm joint
};
ImpedanceTerms impedanceTermsAt(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o);

ImpedanceResult analyseImpedance(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o);

OJson toJson(const ImpedanceResult& r);
Table toTable(const ImpedanceResult& r);
std::string seriesCsv(const ImpedanceResult& r);

}  // namespace hstool
