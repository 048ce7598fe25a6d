// `hs-tool passive-select`: which joint(s) should go passive, ranked by every criterion of the papers.
// seed 000 sec. 2.2.3 (distance rule l_lim), seed 000 impact (simulated peak force),
// seed 004 sec. 3.1 (reaction onto the base) and 3.2 (task deformation / perceived inertia).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/config.hpp"
#include "hstool/output.hpp"

namespace hstool {

struct PassiveSelectOptions {
  std::string contact_link;              ///< for the distance rule and the simulated criterion
  double contact_distance = -1;          ///< m along the contact link
  double l_lim = 0;                      ///< m, seed 000 sec. 2.2.3
  std::vector<int> candidates;           ///< joints that may go passive (default: all)
  int max_passive = 1;                   ///< largest set size
  std::optional<Eigen::Matrix<double, 6, 1>> wrench;  ///< [F; T] at the tool, world frame (else the six unit wrenches only)
  bool simulate = true;                  ///< run the impact criterion (needs an impact block)
};

PassiveSelectOptions parsePassiveSelectOptions(const Scenario& sc, int max_passive_cli = 0,
                                               const std::vector<double>& wrench_cli = {});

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

struct PassiveCandidate {
  std::vector<int> joints;  ///< empty: all active (the baseline)
  std::string name;
  bool distance_rule = false;
  std::optional<double> peak_force_N, proximal_torque_Nm;
  double reaction_worst = 0;             ///< max over the six unit wrenches of |base torque| (N m per unit)
  std::optional<double> reaction_worst_normalized;  ///< / the smallest wheel saturation torque
  std::optional<double> reaction_for_wrench;
  double deformation_worst = 0;          ///< max over the unit wrenches of |tool acceleration| (m/s^2 per unit)
  std::optional<double> deformation_for_wrench;
  int rank_simulated = 0, rank_reaction = 0, rank_deformation = 0;  ///< 0: not ranked
};

struct PassiveSelectResult {
  std::vector<PassiveCandidate> candidates;  ///< baseline first
  std::string selected_distance_rule, selected_simulated, selected_reaction, selected_deformation;
  std::string reaction_kind;  ///< "attitude torque (free-floating base)" or "mount torque"
};

PassiveSelectResult analysePassiveSelect(const Scenario& sc, const PassiveSelectOptions& o);

OJson passiveSelectToJson(const PassiveSelectResult& r);
Table passiveSelectToTable(const PassiveSelectResult& r);

}  // namespace hstool
