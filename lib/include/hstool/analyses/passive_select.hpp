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

}  // namespace hstool
