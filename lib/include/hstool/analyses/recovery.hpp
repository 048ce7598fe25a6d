// recovery-plan: getting the end effector back on task after a collision released a hybrid joint
// (seed 000 sec. 3.2, 4.4-4.5; De Luca & Oriolo 2000 for the centre-of-percussion flatness).
//
// The analysis is planar: the arm moves in a horizontal plane (seed 000 sec. 3.1, G(q) = 0), the
// released (passive) joint and the joints that drive it turn about the world z axis. The links distal
// to the passive joint are blocked and form one rigid "lumped" body; its centre of percussion P about
// the passive joint O (eq. 10-11) is a flat output: with a frictionless passive joint and no gravity
// in the plane, P's acceleration is parallel to the line O-G, so the body's angle follows
// theta = atan2(y_P'', x_P'') along any trajectory of P with P'' != 0.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"
#include "hstool/model/json_reader.hpp"

namespace hstool {

class Multibody;

/// The blocked links distal to the passive joint as one rigid body (seed 000 eq. 9-10), in the
/// world's x-y plane at the current configuration.
struct LumpedBody {
  std::vector<std::string> links;  ///< the passive joint's child link and everything distal to it
  double mass_kg = 0;
  Eigen::Vector2d joint_m = Eigen::Vector2d::Zero();  ///< O: the passive joint axis in the plane (world)
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();    ///< G (world)
  double G_distance_m = 0;                            ///< |G - O|: seed 000's "equivalent mass center relative to the joint"
  double theta_G_rad = 0;                             ///< world angle of the line O -> G
  double inertia_about_joint_kg_m2 = 0;               ///< I_O about the passive axis (eq. 10's numerator)
  double K_m = 0;                                     ///< centre of percussion distance K = I_O / (m |G - O|), eq. 10
  double link_angle_rad = 0;                          ///< world angle of the passive link's x axis
  /// theta_G - link_angle: the constant angle between the link's x axis and the line O -> G.
  double offset_rad = 0;
  std::string angle_reference = "the passive link's x axis";  ///< what the passive angles measure
};

/// Lumps the subtree of `passive_joint` at the Multibody's current configuration (mb.setState first).
/// Throws AnalysisError when the body's centre of mass lies on the passive axis (no centre of percussion).
LumpedBody lumpPassiveBody(const Multibody& mb, int passive_joint);

/// One phase of the plan. "stop": bring the rotating body to rest (sec. 3.2.2's first step);
/// "rotate": turn the body about its fixed centre of percussion P (P'' = 0, O on a circle of radius K
/// about P); "translate": P and O move along the body's line O -> G with the rest-to-rest profile of
/// eq. 27 (theta constant, P'' along the line).
enum class RecoveryPhaseKind { Stop, Rotate, Translate, Hold };
const char* toString(RecoveryPhaseKind k);  ///< "stop", "rotate", "translate", "hold" (the outputs' phase names)

struct RecoveryPhase {
  RecoveryPhaseKind kind = RecoveryPhaseKind::Rotate;
  double start_s = 0, duration_s = 0;
  double theta_from_rad = 0, theta_to_rad = 0;  ///< the lumped body's angle theta_G
  Eigen::Vector2d P_from = Eigen::Vector2d::Zero(), P_to = Eigen::Vector2d::Zero();
  Eigen::Vector2d O_from = Eigen::Vector2d::Zero(), O_to = Eigen::Vector2d::Zero();
  // internal parameters of the phase's reference
  double omega0 = 0;                                ///< stop: initial angular rate of the body
  Eigen::Vector2d Odot0 = Eigen::Vector2d::Zero();  ///< stop: initial velocity of O
  Eigen::VectorXd lambda;                           ///< stop: coefficients of the along-line acceleration
  double distance_m = 0;                            ///< translate: signed travel of P along t(theta)
  int round = 0;  ///< 0: the plan; 1: re-planned from the measured state during the simulation (closed loop)
  std::vector<Eigen::Vector2d> grid_O, grid_Od, grid_Odd;  ///< stop: O(t) on a uniform grid (integrated a_O)
};

/// The reference at time t: O, theta and their derivatives, P and its acceleration.
struct RecoveryReference {
  Eigen::Vector2d O, Od, Odd, P, Pdd;
  double theta, thetad, thetadd;
  int phase;  ///< index into the phases, -1 after the end (holding the goal)
};

enum class RecoveryCase { ArmOnly, BaseAssisted };
const char* toString(RecoveryCase c);

/// Where the recovery starts: the scenario's state is the state after the hit, or the impact
/// simulation's last sample (the scenario's "impact" block).
enum class RecoveryStart { Scenario, Impact };

/// How the drivers follow the plan (JSON "control"). ClosedLoop (the default): the measured P and
/// theta are fed back (seed 000 sec. 3.2.2's translational and rotational controllers around the
/// plan's P(t), theta(t)): P's error along the body's line through O's along-line acceleration
/// (exact: P'' = (t.O'' - K theta'^2) t), theta's error through O's normal acceleration
/// (theta'' = -(n.O'')/K), P's sideways error by tilting the body while it translates (the flat
/// output's direction theta = atan2(P'')); the translation re-planned from the measured state and a
/// final approach along the goal angle. OpenLoop: the drivers track the planned O(t) only; the
/// passive angle follows only as far as the robot is the plan's model (the baseline).
enum class RecoveryControl { ClosedLoop, OpenLoop };
const char* toString(RecoveryControl c);

/// The robustness check of the verdict (JSON "robustness"): the same plan and controller (the nominal
/// model) simulated on perturbed robots. Each perturbation is its own run; "recovered" needs them all.
struct RobustnessOptions {
  bool enabled = true;
  double friction_Nms_per_rad = 0.1;  ///< viscous friction added to the passive joint
  double mass_error = 0.2;            ///< every link's mass and inertia scaled by 1 +- this
  double inertia_error = 0.2;         ///< the passive body's inertias about their centres scaled by 1 +- this (changes K)
  double delay_s = 0.002;             ///< the controller sees the state this long ago (extrapolated back with its last command)
};

struct RecoveryOptions {
  std::string collision_link;
  int passive_joint = -1;
  RecoveryStart start = RecoveryStart::Scenario;  ///< JSON "start": "scenario" or "impact"
  // the target: exactly one of the three
  std::optional<Eigen::VectorXd> target_q;      ///< the pre-hit configuration
  std::optional<Eigen::Vector2d> target_tool;   ///< tool position (world x, y)
  std::optional<Eigen::Vector2d> target_joint;  ///< passive joint position (world x, y)
  std::optional<double> target_angle;           ///< world angle of the passive link's x axis (rad)
  double stop_time_s = 2, rotate_time_s = 5, translate_time_s = 5, settle_time_s = 2;
  double tolerance_m = 0.01, tolerance_rad = 0.01;
  /// At the end the tool (the passive joint without a tool) and the passive body must be at rest:
  /// a recovery that is within tolerance but still drifting is not one (review of issue 20).
  double rest_speed_m_s = 0.001, rest_rate_rad_s = 0.001;
  double kp = 100, kv = 20;               ///< PD gains (1/s^2, 1/s): on O (open loop); on theta and on P along the line (closed loop)
  double kp_lateral = 4, kv_lateral = 4;  ///< closed loop: P's sideways error through the body's tilt (1/s^2, 1/s)
  RecoveryControl control = RecoveryControl::ClosedLoop;
  /// > 0: the plan ends with a translation of this length along the goal angle (the closed loop's
  /// default 0.3 m: P's sideways error can be taken back only while P accelerates); 0: it ends with
  /// the turn to the goal angle (the open loop's plan).
  double final_approach_m = 0.3;
  double final_approach_s = 0;  ///< the final approach's duration (0: times_s.translate)
  RobustnessOptions robustness;
  double sample_s = 0.01;  ///< output sampling interval
  double accuracy = 1e-9;  ///< integrator accuracy
  bool simulate = true;
};
RecoveryOptions parseRecoveryOptions(const Scenario& sc);

struct RecoverySample {
  double t;
  int phase;
  Eigen::Vector2d tool, O, P;
  double angle, angle_plan, rate;  ///< passive link's world angle (rad), planned, rate (rad/s)
  double tool_speed = 0;           ///< the tool's (or, without one on the passive body, O's) speed (m/s)
  double flat_dev;                 ///< |theta_G - atan2(P'')| mod pi (rad), NaN-free: -1 where P'' ~ 0
  std::vector<double> q_active, tau_active;
  double base_x = 0, base_y = 0, base_yaw = 0, wheel_torque_L = 0, wheel_torque_R = 0, v = 0, omega = 0;
};

/// One run of the robustness check: the nominal plan and controller on a perturbed robot.
struct PerturbedRun {
  std::string name, what;  ///< e.g. "passive-friction", "passive joint viscous friction + 0.1 N m s/rad"
  bool recovered = false;
  std::string verdict;  ///< "recovered", "not recovered: ..." or "infeasible: ..." (a limit exceeded, the integrator)
  double final_tool_error_m = -1, final_angle_error_rad = -1;  ///< -1 when the run did not finish
  /// Per checked limit (the order of RecoveryResult::limit_names): the run's peak / the limit.
  std::vector<double> limit_ratio;
};

struct RecoveryResult {
  std::string robot, scenario, collision_link, passive_joint;
  RecoveryCase kind = RecoveryCase::ArmOnly;
  std::string case_reason;
  std::vector<std::string> active_joints, blocked_joints;
  bool base_drives = false;
  LumpedBody body;
  bool has_tool = false;
  Eigen::Vector2d tool0 = Eigen::Vector2d::Zero(), tool_target = Eigen::Vector2d::Zero();
  Eigen::Vector2d O_target = Eigen::Vector2d::Zero();
  double angle0 = 0, rate0 = 0, angle_target = 0;
  std::vector<double> active_targets;  ///< eq. 17: the active joints at the goal (arm-only)
  std::vector<RecoveryPhase> phases;
  double plan_time_s = 0;
  // simulation
  bool simulated = false;
  double final_time_s = 0, final_tool_error_m = 0, final_joint_error_m = 0, final_angle_error_rad = 0;
  /// the largest over the second half of the settle window (the verdict's "at rest")
  double final_tool_speed_m_s = 0, final_passive_rate_rad_s = 0;
  std::optional<double> settle_time_s;
  double max_flatness_deviation_rad = 0, max_angle_tracking_error_rad = 0;
  std::vector<double> peak_torque, torque_limit;  ///< per active joint (N m)
  std::vector<double> peak_speed;                 ///< per active joint (rad/s or m/s)
  double peak_wheel_torque_Nm = 0, peak_wheel_speed_rad_s = 0;
  double peak_base_speed_m_s = 0, peak_base_acceleration_m_s2 = 0, peak_yaw_rate_rad_s = 0;
  /// The limits checked along the plan and the simulation (a value over one is infeasible: an
  /// AnalysisError naming the limit, the phase and the time), and those not given, so not checked.
  std::vector<std::string> limits_checked, limits_unchecked;
  RecoveryControl control = RecoveryControl::OpenLoop;
  /// The limits with a value (names as in limits_checked), their values and the nominal run's peak / value.
  std::vector<std::string> limit_names;
  std::vector<double> limit_values, limit_ratio;
  bool nominal_recovered = false;
  std::vector<PerturbedRun> perturbed;       ///< the robustness check's runs (empty when disabled)
  double worst_perturbed_tool_error_m = -1;  ///< over the runs that finished; -1 when none ran
  bool recovered = false;                    ///< the nominal run and every perturbed run within tolerance
  std::string verdict;
  std::vector<std::string> warnings;
  std::vector<RecoverySample> series;
};

/// Plans (and unless o.simulate is false, verifies by simulation) the recovery from `state`.
/// Infeasible cases are AnalysisErrors whose message says why: out of reach, singular, a joint
/// position limit along the plan; an active joint's velocity (plan and simulation) or torque, the
/// diff-drive base's speed, acceleration, yaw rate, wheel speed or wheel torque (simulation) over
/// its limit (issue 14 item 4). A failure of the integrator is an AnalysisError naming the phase and
/// the time, never the library's message.
/// The state after the hit from the scenario's "impact" block (recovery.start = "impact"): the
/// impact simulation's last sample (joint positions and rates; the base as in the scenario).
RobotState stateAfterImpact(const Scenario& sc);

RecoveryResult planRecovery(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o);

/// The reference of a plan at time t (exposed for tests).
RecoveryReference recoveryReference(const std::vector<RecoveryPhase>& phases, double K, double t);

OJson toJson(const RecoveryResult& r);
Table toTable(const RecoveryResult& r);          ///< the CSV summary: a header and one row
std::string seriesCsv(const RecoveryResult& r);  ///< --series: one row per output sample
std::string plotSvg(const RecoveryResult& r);    ///< --plot: the tool, passive-joint and base paths in the plane

}  // namespace hstool
