// admittance: seed 003's variable admittance controller for walking assistance (sec. 3): per axis
// M_v x'' + C_v x' = F_h (eq. 4) in x and y, the damping from the fuzzy rule table (Table 1, eq. 8),
// the virtual mass tied to the damping (eq. 6), the z-axis spring-damper support (eq. 24-25) and the
// disturbance observer with velocity feed-forward (eq. 14, 21-23). Methods I-IV as in sec. 5.2.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

/// Seed 003 Table 1: rows v_h, columns F_h, both NB NM NS ZO PS PM PB; entries 0..4 = VS S M B VB.
extern const std::array<std::array<int, 7>, 7> kFuzzyRuleTable;
const char* fuzzyClassName(int c);  ///< "VS" ... "VB"

struct FuzzyDamping {
  double force_spacing_N = 3;                       ///< distance between F_h peaks (sec. 3.1)
  double velocity_spacing_m_s = 0.04;               ///< distance between v_h peaks
  double C_min_Ns_per_m = 30, C_max_Ns_per_m = 70;  ///< the five output peaks are spread evenly over [C_min, C_max]
  double peak(int c) const { return C_min_Ns_per_m + (C_max_Ns_per_m - C_min_Ns_per_m) * (c / 4.0); }  // (no overflow for a huge C_max)
  /// Triangular memberships (shoulders at the outer sets), min for AND, max per output class,
  /// discrete centroid over the output peaks (eq. 8).
  double operator()(double v, double F) const;
};

struct AdmittanceParams {
  FuzzyDamping fuzzy;
  double beta_s = 1.25, epsilon = 0.2, mu_m_per_Ns = 0.1, C0_Ns_per_m = 50;  ///< eq. 6 (Table 2)
  double Mz_kg = 500, Bz_Ns_per_m = 500, Kz_N_per_m = 1500;                  ///< eq. 24 (Table 2)
  double T_s = 0.002;                                                        ///< control period, 500 Hz (sec. 5.1)
  // observer and feed-forward (eq. 14, 21-22)
  double observer_rate_per_s = 50;  ///< nu, L = nu I (eq. 20)
  double kf = 1;                    ///< feed-forward gain of joints 1-3
  double torque_threshold_Nm = 2;   ///< tau_dl
  double sa = 10.3, sb = 3.606;     ///< smoothing factors (Table 2)
};

/// Virtual mass as a function of the damping (eq. 6).
double virtualMass(double C, const AdmittanceParams& p);

enum class AdmittanceMethod { I = 1, II, III, IV };
const char* toString(AdmittanceMethod m);
const char* describe(AdmittanceMethod m);

/// The input: forces over time (forward: the controller's velocity follows) or the hand's velocity
/// over time (inverse: the force the person must apply).
struct AdmittanceInput {
  bool inverse = false;
  /// A person walking: `value` is the hand's planned velocity and `position` its path; the force is the
  /// person's arm acting as a spring-damper between the planned hand and the end effector:
  /// F_h = K_h (x_h - x_r) + D_h (v_h - v_r) (forward simulation; speeds differ slightly per method).
  bool human = false;
  double human_stiffness = 0, human_damping = 0;  ///< N/m, N s/m
  /// walking: the person leans on the hand with this downward force (N) from vertical_load_start_s on
  double vertical_load_N = 0, vertical_load_start_s = 0;
  std::vector<Eigen::Vector3d> position;
  std::string description;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> value;     ///< F_h (N) or v (m/s), world x, y, z
  Eigen::Vector3d at(double time) const;  ///< linear interpolation, held past the ends
  double duration() const { return t.empty() ? 0 : t.back(); }
};

/// Limits (docs/formats.md "Limits"): the number of control periods of the input (duration / T) and
/// the number of rows of an input CSV. Every method keeps its series (about 120 bytes a period) and
/// the inverse problem solves for the force in every period, so the work grows with the count.
inline constexpr double kAdmittanceMaxPeriods = 1e6;
inline constexpr size_t kAdmittanceMaxCsvRows = 1000000;
/// The largest |F_h| the analysis accepts (N): an input force above it is invalid input, a force that
/// grows past it during a run (a walk or the inverse problem) ends the run (exit 1).
inline constexpr double kAdmittanceMaxForce_N = 1e6;

/// Seed 003 eq. 47-48 during assisted walking (sec. 4.4): the hand's horizontal velocity allocated to the
/// nonholonomic platform (v, omega), the vertical to the arm, the arm's configuration otherwise held (the
/// null-space controller keeps the optimized posture). From the robot at the scenario's configuration.
struct PlatformSplitModel {
  Eigen::Matrix2d Jh0;                                      ///< the tool's world (x, y) velocity per (v, omega) at yaw 0
  Eigen::Vector2d tool_offset_m = Eigen::Vector2d::Zero();  ///< the tool relative to the base frame (base axes)
  Eigen::VectorXd arm_per_vz;                               ///< the arm's joint rates per unit vertical tool speed, J_arm^+ e_z
  double speed_limit_m_s = 0, yaw_rate_limit_rad_s = 0;     ///< the base's limits (0: not given)
  std::string arm_warning;  ///< non-empty when J_arm^+ e_z does not move the tool vertically (rank-deficient arm)
};
/// The split refuses a tool closer than this to the axle line (|det Jh0| = |d_x|; omega = v_lateral / d_x).
inline constexpr double kSplitMinAxleOffset_m = 0.05;
PlatformSplitModel platformSplitModel(const RobotModel& robot, const RobotState& state);

/// The platform's motion under the split (AdmittanceOptions::velocity_split).
struct PlatformMotion {
  double final_x_m = 0, final_y_m = 0, final_yaw_rad = 0;  ///< from the start (base frame at the start: x forward)
  double distance_m = 0;                                   ///< the path length of the base frame origin
  double max_forward_speed_m_s = 0, min_forward_speed_m_s = 0, max_yaw_rate_rad_s = 0;
  double max_tool_tracking_error_m = 0;  ///< |tool - commanded tool position| (horizontal)
  double max_arm_joint_speed_rad_s = 0;  ///< the vertical share on the arm
  /// hs-tool's heading treatment: while the tool trails the axle the platform holds its heading and the
  /// arm takes the lateral part of the tool's motion (its largest horizontal offset; the time held)
  double max_arm_lateral_offset_m = 0, heading_held_s = 0;
  double final_z_deflection_m = 0;  ///< z - z_d at the end (the support's deflection under a held load)
  bool limit_exceeded = false;      ///< the base's speed or yaw-rate limit exceeded (hs-tool admittance --check: exit 4)
};

struct AdmittanceOptions {
  AdmittanceParams p;
  bool velocity_split = false;  ///< eq. 47-48's split onto the platform and the arm (off: the hand alone)
  std::vector<AdmittanceMethod> methods{AdmittanceMethod::I, AdmittanceMethod::II, AdmittanceMethod::III, AdmittanceMethod::IV};
  AdmittanceInput input;
};
AdmittanceOptions parseAdmittanceOptions(const Scenario& sc, const std::string& force_csv = "", const std::string& velocity_csv = "");
/// Reads a CSV with columns t_s and three named value columns (Fx_N, Fy_N, Fz_N or vx_m_s, vy_m_s, vz_m_s).
AdmittanceInput readAdmittanceCsv(const std::string& path, bool velocity);

/// The robot's part in the feed-forward: translational Jacobian J_v (3 x m) and mass matrix M (m x m)
/// of the arm at the scenario's configuration (held: the null-space controller keeps it, sec. 4).
struct FeedForwardModel {
  Eigen::MatrixXd Jv, M;
  Eigen::MatrixXd MinvJvT;  ///< M^-1 J_v^T (m x 3)
};
FeedForwardModel feedForwardModel(const RobotModel& robot, const RobotState& state);

struct AdmittanceSeries {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> F, v, dvf;
  std::vector<Eigen::Vector2d> C, M;
  /// with the velocity split: the base pose (x, y, yaw) at t and its command (v, omega) over [t, t + T]
  /// (0 in the last row)
  std::vector<Eigen::Vector3d> base_pose;
  std::vector<Eigen::Vector2d> base_cmd;
  double z_final = 0;
};

struct AdmittanceMethodResult {
  AdmittanceMethod method;
  double max_force_N = 0, mean_force_N = 0, max_speed_m_s = 0, mean_speed_m_s = 0;  ///< horizontal (x, y) norms
  double C_min = 0, C_max = 0, M_min = 0, M_max = 0;
  double max_z_force_N = 0, max_z_speed_m_s = 0, max_z_deflection_m = 0;
  double max_feedforward_m_s = 0;
  double max_inverse_residual_m_s = 0;  ///< inverse problem: the largest miss of the hand velocity
  std::vector<std::string> warnings;
  AdmittanceSeries series;
  std::optional<PlatformMotion> platform;  ///< with the velocity split
};

/// One method over the input (the time step is the control period T). Needs `ff` for method IV.
/// With `split`, the platform and arm follow the commanded tool velocity (eq. 47-48).
AdmittanceMethodResult runAdmittance(const AdmittanceInput& in, AdmittanceMethod m, const AdmittanceParams& p, const FeedForwardModel* ff,
                                     const PlatformSplitModel* split = nullptr);

struct AdmittanceResult {
  std::string robot, scenario;
  AdmittanceInput input;
  AdmittanceParams params;
  std::vector<AdmittanceMethodResult> methods;
};
/// Every method of o over its input; method IV's feed-forward from the robot at `state`. (The caller
/// names the scenario: AdmittanceResult::scenario.)
AdmittanceResult analyseAdmittance(const RobotModel& robot, const RobotState& state, const AdmittanceOptions& o);

OJson toJson(const AdmittanceResult& r);
Table toTable(const AdmittanceResult& r);
std::string seriesCsv(const AdmittanceResult& r);
/// The same CSV written to `path` ("" or "-": stdout) piece by piece (a long series never sits in
/// memory as one table).
void writeSeriesCsv(const AdmittanceResult& r, const std::string& path);

}  // namespace hstool
