// impedance: seed 002's Cartesian impedance (sec. III-A): damping by the double diagonalization of
// the task-space inertia and the stiffness (footnote 2), and a simulated set-point step with
// tau = J^T (-K dx - D dx') + g(q) (eq. 3-8), null-space damping projected with the dynamically
// consistent N = I - J^T (J^+)^T (eq. 20, 24-25) and an optional platform admittance
// M_b v' + D_b v = tau_b (eq. 2).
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

struct ImpedanceOptions {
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
};

ImpedanceResult analyseImpedance(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o);

OJson toJson(const ImpedanceResult& r);
Table toTable(const ImpedanceResult& r);
std::string seriesCsv(const ImpedanceResult& r);

}  // namespace hstool
