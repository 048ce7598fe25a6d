// `hs-tool manipulability`: posture quality at a configuration (seed 002 eq. 11-13, seed 003 eq. 29-38).
// Rows of every Jacobian here are [v; w] (linear first), world frame.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/task_axes.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

struct ManipulabilityOptions {
  TaskAxes axes = TaskAxes::All;  ///< rows of the Jacobian used: all [v; w], trans (v), rot (w), xy (v_x, v_y), planar (v_x, v_y, w_z)
  std::string link;               ///< the point (default: the tool)
  Eigen::Vector3d point_link_m = Eigen::Vector3d::Zero();  ///< m, link frame
  std::vector<Eigen::Vector3d> directions;                 ///< unit directions (world) for effective masses
  std::vector<int> locked_joints;                          ///< held joints for the dynamic indices
  // seed 003 objectives (Table 2 defaults; K_opt and delta are not given by the paper)
  Eigen::Matrix3d K_opt_N_per_m = Eigen::Matrix3d::Identity();  ///< end-effector stiffness K_opt of eq. 35-37 (N/m)
  Eigen::Vector3d delta = Eigen::Vector3d::UnitZ();             ///< direction of the force capacity, eq. 36
  /// diag of eq. 30 (default 1/torque limits); none when neither W_lim nor every joint's torque
  /// limit is given: F2 and F are then null (the kinematic and dynamic indices need no limits)
  std::optional<Eigen::VectorXd> W_lim;
  std::string W_lim_missing;  ///< why W_lim is none (for the note and --optimize's error)
  double w1 = 0.1, w2 = 0.8, w3 = 0.1, a1 = 40, a2 = 1.0 / 1600, a3 = 1.0 / 200;
  // seed 002 eq. 12: singularity-avoidance potential
  double k_s = 1.0, m_0 = 0.01;
  // the optimizer's report (seed 003 sec. 5.3, Table 4)
  /// the load's force on the tool point (world, N): seed 003's 550 mL bottle, about 6 N down
  Eigen::Vector3d tool_load_N = Eigen::Vector3d(0, 0, -6);
  /// a further posture at which the optimizer reports the joint torques (e.g. the paper's q_m2)
  std::optional<Eigen::VectorXd> reference_q_rad;
  std::string reference_name = "reference";
  /// the optimizer warns when F rises while F1 falls by more than this fraction of its start value
  double F1_drop_warning = 0.5;
};

ManipulabilityOptions parseManipulabilityOptions(const Scenario& sc);

/// seed 002 eq. 11: m_kin = sqrt(det(J J^T)), the product of J's singular values (0, up to rounding, when J has
/// more rows than columns or is rank-deficient). The one implementation: manipulability and impedance use it.
double kinematicManipulability(const Eigen::MatrixXd& J);
/// seed 002 eq. 12: V = k_s (m - m_0)^2 for m <= m_0, else 0, and its derivative dV/dm = 2 k_s (m - m_0)
/// (<= 0) below m_0; the torque of eq. 13 is -dV/dm (dm/dq)^T. Shared by manipulability (the value at a
/// configuration) and impedance (the simulated avoidance torque).
struct SingularityPotential {
  double V = 0, dV_dm = 0;
};
SingularityPotential singularityPotential(double m_kin, double k_s, double m_0);

struct ManipulabilityResult {
  int rows = 0, cols = 0;
  Eigen::MatrixXd J;                ///< the Jacobian used (rows by `axes`), arm joints as columns
  Eigen::VectorXd singular_values;  ///< descending
  Eigen::MatrixXd principal_axes;   ///< columns: left singular vectors (velocity and force ellipsoid axes)
  double yoshikawa = 0;             ///< sqrt(det(J J^T)) (|det J| when square); seed 002 eq. 11
  std::optional<double> condition;  ///< sigma_max / sigma_min (none when singular)
  double inverse_condition = 0, sigma_min = 0;
  double dynamic_manipulability = 0;      ///< sqrt(det(J M^-1 M^-T J^T)) (Yoshikawa 1985)
  std::optional<Eigen::MatrixXd> lambda;  ///< operational-space inertia of the chosen rows, (J M^-1 J^T)^-1; none when singular
  std::vector<std::pair<Eigen::Vector3d, std::optional<double>>> effective_masses;
  Eigen::VectorXd gravity_torques;                   ///< g(q)
  std::vector<std::optional<double>> gravity_ratio;  ///< g_i / tau_lim,i (none when the joint has no torque limit)
  double F1 = 0, F3 = 0, singularity_potential = 0;
  std::optional<double> F2, F;                         ///< none without W_lim (seed 003 eq. 30, 36, 38)
  std::optional<Eigen::MatrixXd> whole_body_jacobian;  ///< 6 x (base + arm), rows [v; w], world (moving bases)
  std::string whole_body_columns;
  std::vector<std::string> notes;
};

ManipulabilityResult analyseManipulability(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o);
class Multibody;
/// The same on an already built system (no rebuild per configuration: for grids, CSVs, optimizers).
ManipulabilityResult analyseManipulability(Multibody& mb, const RobotState& state, const ManipulabilityOptions& o);

/// The static joint torques at one posture (seed 003 Table 4): the gravity holding torques g(q) and
/// the torques holding the tool load too, tau = g(q) - J_v^T F_load (F_load the load's force on the
/// tool; a 6 N downward load gives g(q) + J_v^T [0, 0, 6]).
struct LoadedTorques {
  std::string name;
  Eigen::VectorXd q_rad, no_load_Nm, with_load_Nm;
  /// the joints whose |with_load_Nm| exceeds their torque limit (the joint's limits.torque, else 1 / W_lim):
  /// eq. 38's constraint as the optimizer applies it uses g(q) alone, so the loaded torques are checked here
  std::vector<std::string> exceeds_torque_limit;
  std::string exceed_detail;  ///< "'j2' 91.4 > 56 N m, ..." (empty when none)
};
LoadedTorques loadedTorques(Multibody& mb, const RobotState& state, const ManipulabilityOptions& o, const std::string& name);
/// (|b| - |a|) / |a| per entry; none where |a| <= 1e-6 |a|_2 (a joint that carries nothing). A magnitude
/// change hides a sign flip: the writers add the sign changes beside it.
std::vector<std::optional<double>> relativeMagnitudeChange(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// Seed 003 eq. 39-40, 45-47 (needs W_lim: AnalysisError without): gradient projection of F in the null space of the tool pose task, with
/// the mobile base moving through its nonholonomic map (diff-drive: v, omega) when it has one.
struct PostureOptimization {
  RobotState before, after;
  ManipulabilityResult indices_before, indices_after;
  double position_error_m = 0, orientation_error_rad = 0;
  int iterations = 0;
  std::string stopped_by;
  std::vector<double> history_F;
  /// before, after and (when given) the reference posture, in that order (seed 003 Table 4)
  std::vector<LoadedTorques> torques;
  Eigen::Vector3d tool_load_N = Eigen::Vector3d::Zero();  ///< the load of `torques` (the options')
  /// the relative change of F1, F2, F3, F and Yoshikawa's index, after against before (none from 0)
  std::vector<std::pair<std::string, std::optional<double>>> objective_changes;
  std::vector<std::string> warnings;  ///< e.g. F1 collapsing while F rises
};
struct OptimizeOptions {
  int max_iterations = 3000;
  double max_joint_step_rad = 0.002;  ///< rad per iteration (the null-space step is scaled to it)
  double tolerance = 1e-7;            ///< relative change of F over 100 iterations that stops the search
};
PostureOptimization optimizePosture(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o,
                                    const OptimizeOptions& opt);

OJson manipulabilityToJson(const RobotModel& robot, const ManipulabilityResult& r);
OJson optimizationToJson(const RobotModel& robot, const PostureOptimization& r);
/// One row per configuration: the scalar indices.
std::vector<std::string> manipulabilityCsvHeader();
std::vector<Table::Cell> manipulabilityCsvRow(const ManipulabilityResult& r);

}  // namespace hstool
