// `hs-tool passive-select`: which joint(s) should go passive, ranked by every criterion of the papers.
// seed 000 sec. 2.2.3 (distance rule l_lim), seed 000 impact (simulated peak force),
// seed 004 sec. 3.1 (reaction onto the base) and 3.2 (task deformation / perceived inertia).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

/// The residual friction at a passive joint (seed 004 eq. 12, the part the passive-mode controller
/// of eq. 16 leaves uncompensated; off by default): the joint torque is -tau_f with
/// tau_f = [F_c + (F_s - F_c) exp(-(qd/v_s)^2)] sgn(qd) + F_v qd, sgn regularized as tanh(qd / v_eps)
/// (the Stribeck exponent delta was lost in extraction: 2 assumed; the equation follows "is modelled
/// by" as (12) by count, while the text of eq. 16 cites "friction from (13)": the numbering is ambiguous).
/// The parameters are link-side (eq. 11 puts the friction motor-side, behind the gear ratio); the
/// whole of tau_f acts (eq. 16 compensates only the static part: F_s, F_c here are what is left). The
/// selection (static, qd = 0) ignores it.
struct PassiveFriction {
  double viscous_Nms_per_rad = 0;         ///< F_v
  double coulomb_Nm = 0;                  ///< F_c
  double static_Nm = -1;                  ///< F_s (the Stribeck peak); < 0: equal to F_c (no Stribeck hump)
  double stribeck_velocity_rad_s = 0.01;  ///< v_s
  double sign_velocity_rad_s = 1e-3;      ///< v_eps of the regularized sign
  bool any() const { return viscous_Nms_per_rad > 0 || coulomb_Nm > 0 || static_Nm > 0; }
  /// tau_f(qd): the friction torque that opposes the motion (the joint sees -tau_f).
  double torque(double qdot) const;
};

/// The online passive selection of seed 004 sec. 4.2 (Fig. 7): the block's "online" object.
struct OnlineOptions {
  std::vector<std::string> sequence = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};  ///< the wrench of each segment (unit, world axes)
  double magnitude = 1;                                                      ///< N or N m
  double segment_s = 1;                                                      ///< s per segment
  double kp = 100;         ///< 1/s^2, the active joints' error dynamics (eq. 15): e'' + kd e' + kp e = 0
  double kd = 20;          ///< 1/s
  double step_s = 1e-3;    ///< RK4 step
  double sample_s = 0.01;  ///< output sampling
  /// a joint is switched only when it lowers the largest wheel torque by at least this fraction (0:
  /// the paper's argmin, any reduction)
  double min_reduction = 0;
  PassiveFriction friction;
  std::string file;  ///< the scenario file (for the step check's error)
};

struct PassiveSelectOptions {
  std::string contact_link;                           ///< for the distance rule and the simulated criterion
  double contact_distance_m = -1;                     ///< m along the contact link
  double l_lim_m = 0;                                 ///< m, seed 000 sec. 2.2.3
  std::vector<int> candidates;                        ///< joints that may go passive (default: all)
  int max_passive = 1;                                ///< largest set size
  std::optional<Eigen::Matrix<double, 6, 1>> wrench;  ///< [F; T] at the tool, world frame (else the six unit wrenches only)
  bool simulate = true;                               ///< run the impact criterion (needs an impact block)
  /// The unit wrenches of the worst case, by name ("Fx" ... "Mz", world axes) from the scenario's
  /// passive_select.worst_case_wrenches; empty: decided from the model (worstCaseWrenches).
  std::vector<std::string> worst_case_wrenches;
  OnlineOptions online;  ///< the block's "online" (defaults when absent)
};

PassiveSelectOptions parsePassiveSelectOptions(const Scenario& sc, int max_passive_cli = 0, const std::vector<double>& wrench_cli = {});

/// The static (at rest) response of the robot to a wrench at the tool with the given joints passive
/// (free), the other joints tracking (zero acceleration), the base attitude held and, for a
/// free-floating base, its translation free; fixed and wheeled bases are held at the mount.
struct WrenchResponse {
  Eigen::Vector3d base_torque = Eigen::Vector3d::Zero();  ///< N m the base attitude control (or the mount) must supply, world
  Eigen::Vector3d base_force = Eigen::Vector3d::Zero();   ///< N the mount must supply (zero for a free-floating base)
  Eigen::Vector3d tool_accel = Eigen::Vector3d::Zero();   ///< m/s^2, world
  Eigen::Vector3d tool_ang_accel = Eigen::Vector3d::Zero();
};
WrenchResponse wrenchResponse(const RobotModel& robot, const RobotState& state, const std::vector<int>& passive,
                              const Eigen::Matrix<double, 6, 1>& wrench);

/// One unit wrench of the worst case: [F; M] at the tool, world frame.
struct UnitWrench {
  std::string name;  ///< "Fx" ... "Mz" (world axes), or "F(x, y, z)" / "M(x, y, z)" for an in-plane axis
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
};
/// The wrench directions the robot can be loaded in (issue 14 item 3): a planar robot (every
/// revolute joint axis parallel to one axis n at this configuration, prismatic joints across it,
/// gravity zero or across n; the reaction wheels do not enter, they only decide which components of
/// the reaction are resisted) is loaded by the two forces in its plane
/// and the moment about n (seed 004 sec. 4.1: "unit forces along X and Y ... and a unit torque along
/// Z"); any other robot by all six. An explicit list (o.worst_case_wrenches) wins.
struct WrenchSet {
  std::vector<UnitWrench> wrenches;
  std::string reason;
  std::optional<Eigen::Vector3d> plane_normal;  ///< a planar robot's n (world); none: spatial or an explicit list
};
WrenchSet worstCaseWrenches(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o);

/// A world component of the base reaction torque that no actuator resists (free-floating base: not
/// in the span of the reaction wheels' axes), with its largest magnitude over the wrench set.
struct UnresistedComponent {
  std::string component;  ///< "Mx", "My", "Mz"
  double worst_Nm_per_unit = 0;
};

struct PassiveCandidate {
  std::vector<int> joints;  ///< empty: all active (the baseline)
  std::string name;
  bool distance_rule = false;
  std::optional<double> peak_force_N, proximal_torque_Nm;
  std::vector<std::string> impact_warnings;  ///< the simulated impact's warnings (model limits it came close to)
  double reaction_worst = 0;                 ///< max over the wrench set of |base torque| (N m per unit)
  /// max over the wrench set of |the part an actuator resists| (free-floating: in the span of the
  /// wheels' axes; a held base: all of it, the mount resists everything)
  double reaction_worst_resisted = 0;
  /// max over the wrench set and the wheels of |wheel torque| / its saturation (seed 004 eq. 23);
  /// none without reaction wheels or when a wheel has no max_torque
  std::optional<double> reaction_worst_normalized;
  std::vector<UnresistedComponent> unresisted;  ///< empty: every component is resisted
  double unresisted_worst = 0;                  ///< the largest of `unresisted` (N m per unit; 0: none): the reaction rank's first key
  std::optional<double> reaction_for_wrench;
  double deformation_worst = 0;  ///< max over the unit wrenches of |tool acceleration| (m/s^2 per unit)
  std::optional<double> deformation_for_wrench;
  int rank_simulated = 0, rank_reaction = 0, rank_deformation = 0;  ///< 0: not ranked
  /// the other candidates whose ranking key equals this one's within a relative 1e-9 (their order is arbitrary)
  std::vector<std::string> tied_simulated, tied_reaction, tied_deformation;
};

struct PassiveSelectResult {
  std::vector<PassiveCandidate> candidates;  ///< baseline first
  std::string selected_distance_rule, selected_simulated, selected_reaction, selected_deformation;
  std::string reaction_kind;            ///< "attitude torque (free-floating base)" or "mount torque"
  WrenchSet wrench_set;                 ///< the unit wrenches of the worst case
  std::string reaction_resisted_by;     ///< what resists the base reaction (wheels and their saturations, or the mount)
  std::string reaction_ranked_by;       ///< the fields the reaction rank uses, in order ("unresisted_worst_Nm_per_unit, then ...")
  std::string reaction_ranking_reason;  ///< why that ranking
  std::vector<std::string> warnings;
};

PassiveSelectResult analysePassiveSelect(const Scenario& sc, const PassiveSelectOptions& o);

OJson toJson(const PassiveSelectResult& r);
Table toTable(const PassiveSelectResult& r);

/// Configuration sweep (seed 004 sec. 4.1, Figs. 4-5): at each configuration, for the all-active
/// baseline and every candidate set, the static base reaction and tool acceleration per unit wrench
/// of the worst-case set (the same wrenchResponse as the single-configuration analysis).
struct PassiveSweepPoint {
  Eigen::VectorXd q;  ///< arm joints, rad
  double x = 0;       ///< the abscissa of the plot (see PassiveSweepResult::x_name)
  /// [candidate][wrench]: the reaction about the plane normal (signed) for a planar robot, else |base torque|
  std::vector<std::vector<double>> reaction_Nm;
  /// [candidate][wrench]: the tool acceleration along the wrench's axis (linear for a force, m/s^2;
  /// angular for a moment, rad/s^2)
  std::vector<std::vector<double>> tool_accel;
  std::vector<std::string> selected_reaction, selected_deformation;  ///< [wrench]: argmin over the candidates (not the baseline)
};
struct PassiveSweepResult {
  std::vector<std::string> joint_names, candidate_names;  ///< candidate 0: the all-active baseline
  WrenchSet wrench_set;                                   ///< from the first configuration
  std::string reaction_measure, x_name;
  std::vector<PassiveSweepPoint> points;
};
PassiveSweepResult sweepPassiveSelect(const RobotModel& robot, const std::vector<RobotState>& states, const std::vector<double>& x,
                                      const std::string& x_name, const PassiveSelectOptions& o);
OJson toJson(const PassiveSweepResult& r);
Table toTable(const PassiveSweepResult& r);
std::string plotSvg(const PassiveSweepResult& r);

/// The dynamics of one instant with the given joints passive (seed 004 eq. 6-9 with the working-mode
/// controller of eq. 14-20): the base attitude held (its angular acceleration zero), its translation
/// free, the reaction wheels held on the base, the active joints on their error dynamics
/// q'' = -kp (q - q_set) - kd q' (eq. 15), the passive joints free but for the residual friction
/// (eq. 12); gravity, the velocity terms C(q, q') and the wrench at the tool act.
struct InstantResponse {
  Eigen::Vector3d base_torque = Eigen::Vector3d::Zero();  ///< N m the attitude control supplies (world)
  Eigen::VectorXd qddot;                                  ///< arm joints, rad/s^2
  Eigen::VectorXd joint_torque;                           ///< arm joints' control torques (0 at the passive ones), N m
};
/// The base is free-floating with zero angular velocity; state.q, state.qdot are the arm's.
InstantResponse instantaneousResponse(const RobotModel& robot, const RobotState& state, const std::vector<int>& passive,
                                      const Eigen::Matrix<double, 6, 1>& wrench, const Eigen::VectorXd& q_set, const OnlineOptions& on);

/// The online passive selection (seed 004 sec. 4.2, Fig. 7).
struct OnlineSample {
  double t = 0;
  int segment = 0;
  Eigen::VectorXd q;                                      ///< arm joints, rad
  Eigen::Vector3d base_torque = Eigen::Vector3d::Zero();  ///< N m, switched run
  Eigen::VectorXd wheel_torque;                           ///< u = A^+ tau, N m, switched run
  Eigen::Vector3d base_torque_all_active = Eigen::Vector3d::Zero();
  Eigen::VectorXd wheel_torque_all_active;
};
struct OnlineSegment {
  double t_start = 0, t_end = 0;
  std::string wrench;                                              ///< "Fx" ... "Mz"
  std::string passive;                                             ///< the selected joint, or "none"
  std::string reactivated;                                         ///< the joint that went back to active at t_start ("": none)
  double reactivated_error_deg = 0;                                ///< its accumulated position error then
  Eigen::VectorXd static_selected, static_all_active;              ///< the static wheel torques at t_start (eq. 22), N m
  double static_unresisted_Nm = 0;                                 ///< |the static base torque no wheel resists| at t_start
  Eigen::VectorXd end_wheel_torque, end_wheel_torque_all_active;   ///< at the segment's last sample
  double peak_wheel_torque = 0, peak_wheel_torque_all_active = 0;  ///< max over the segment's steps and wheels of |u|
  /// the re-activation window (0: no re-activation) and the peak inside it / after it (the steady part)
  double reactivation_window_s = 0, reactivation_peak_wheel_torque = 0, steady_peak_wheel_torque = 0;
};
struct OnlineResult {
  std::vector<std::string> joint_names, wheel_names;
  std::string selection_rule;
  std::vector<OnlineSegment> segments;
  std::vector<OnlineSample> samples;
  double peak_wheel_torque = 0, peak_wheel_torque_all_active = 0;
  double reactivation_peak_wheel_torque = 0, steady_peak_wheel_torque = 0;  ///< max over the segments
  double rms_wheel_torque = 0, rms_wheel_torque_all_active = 0;
  double max_passive_excursion_deg = 0;
  /// the joints that left their limits during the switched run (first time, rad), empty: none
  std::vector<std::string> joints_outside_limits;
  std::vector<std::string> warnings;
};
OnlineResult simulateOnline(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o);
OJson toJson(const OnlineResult& r);
std::string seriesCsv(const OnlineResult& r);
std::string plotSvg(const OnlineResult& r);

}  // namespace hstool
