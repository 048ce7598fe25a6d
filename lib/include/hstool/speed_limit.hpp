// `hs-tool speed-limit`: the highest permissible relative speed at robot points per body region
// (ISO/TS 15066 Annex A.3: v_max = F_max / sqrt(mu k), mu = (1/m_H + 1/m_R)^-1).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/config.hpp"
#include "hstool/iso15066.hpp"
#include "hstool/output.hpp"

namespace hstool {

struct SpeedPoint {
  std::string name, link;
  Eigen::Vector3d point_link = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> normal_world;  ///< contact normal u; default: direction of the point's velocity
  bool use_cover = true;
};

struct SpeedLimitOptions {
  std::string file;  ///< the scenario, for messages
  std::vector<SpeedPoint> points;
  std::vector<const BodyRegion*> regions;  ///< default: all 12
  double contact_area_cm2 = 0;             ///< > 0: pressure-based limit too
  double payload_kg = 0;                   ///< m_L: added to both robot-mass estimates
  std::vector<int> locked_joints;          ///< held joints (not moving in the contact)
  bool base_free = false;                  ///< base mobilities take part in the effective mass
};

/// Reads the scenario's "speed_limit" block (or defaults: the tool point, every region).
SpeedLimitOptions parseSpeedLimitOptions(const Scenario& sc);

struct SpeedLimitRow {
  int sample = 0;  ///< trajectory row (0 for a single configuration)
  std::string point, region;
  double m_R_kg = 0, m_R_simple_kg = 0, m_H_kg = 0, mu_kg = 0;
  double k_body_N_per_m = 0;
  std::optional<double> k_covered_N_per_m;
  std::optional<double> f_transient_N;                 ///< none: no transient contact permitted
  std::optional<double> v_max_bare, v_max_covered;     ///< force-based, m/s
  std::optional<double> v_max_pressure;                ///< pressure-based (covered when covered), m/s
  std::string covered_limited_by;                      ///< which bound sets v_max_covered
  std::optional<double> v_max;                         ///< governing limit, m/s
  std::optional<double> energy_limit_J;                ///< F^2 / (2k) at the governing stiffness
  double speed_m_per_s = 0;                            ///< current speed of the point along u
  double energy_J = 0;                                 ///< mu v^2 / 2 at the current speed
  std::string verdict;                                 ///< pass | fail | not-permitted
};

struct SpeedLimitResult {
  std::vector<SpeedLimitRow> rows;
  bool any_fail = false;
};

/// One configuration (the scenario's state) or each of `trajectory` (rows of q, optional qdot).
SpeedLimitResult analyseSpeedLimit(const RobotModel& robot, const std::vector<RobotState>& states, const SpeedLimitOptions& o);

/// Reads a CSV trajectory: columns q_<joint> (rad, or m for prismatic; all joints required) and
/// optional qdot_<joint>; InputError with file and line.
std::vector<RobotState> readTrajectoryCsv(const std::string& path, const RobotModel& robot, const RobotState& base);

OJson speedLimitToJson(const SpeedLimitResult& r);
Table speedLimitToTable(const SpeedLimitResult& r);

}  // namespace hstool
