// `hs-tool speed-limit`: the highest permissible relative speed at robot points per body region
// (ISO/TS 15066 Annex A.3: v_max = F_max / sqrt(mu k), mu = (1/m_H + 1/m_R)^-1).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/iso15066.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

class Multibody;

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
  bool points_given = false;               ///< "points" in the scenario (else the default tool point)
};

/// Reads the scenario's "speed_limit" block (or defaults: the tool point, every region).
SpeedLimitOptions parseSpeedLimitOptions(const Scenario& sc);

struct SpeedLimitRow {
  int sample = 0;  ///< trajectory row (0 for a single configuration)
  std::string point, region;
  /// none: no joint can move the point along u (an immovable robot there: infinite, and mu = m_H,
  /// the person's own mass, the safe side)
  std::optional<double> m_R_kg;
  double m_R_simple_kg = 0, m_H_kg = 0, mu_kg = 0;
  double k_body_N_per_m = 0;
  std::optional<double> k_covered_N_per_m;
  std::optional<double> f_transient_N;              ///< none: no transient contact permitted
  std::optional<double> v_max_bare, v_max_covered;  ///< force-based, m/s
  std::optional<double> v_max_pressure;             ///< pressure-based (covered when covered), m/s
  std::string covered_limited_by;                   ///< which bound sets v_max_covered
  std::optional<double> v_max;                      ///< governing limit, m/s
  std::optional<double> energy_limit_J;             ///< F^2 / (2k) at the governing stiffness
  double speed_m_per_s = 0;                         ///< current speed of the point along u
  double energy_J = 0;                              ///< mu v^2 / 2 at the current speed
  std::string verdict;                              ///< pass | fail | not-permitted
};

/// ISO/TS 15066 A.3 limits of one body region for a robot effective mass m_R along the contact
/// direction, with the link's cover if any: the numbers of a SpeedLimitRow that do not depend on the
/// point's speed. The one implementation (speed-limit's rows, assess's point x region evaluations).
struct TransientLimit {
  enum class CoveredBy { None, Force, ForceBottomedOut, Damping };
  double mu_kg = 0;  ///< (1/m_H + 1/m_R)^-1; m_H when m_R is none (immovable: the safe side)
  double k_body_N_per_m = 0;
  std::optional<double> k_covered_N_per_m;
  std::optional<double> v_max_bare, v_max_covered, v_max_pressure, v_max;  ///< m/s; none: no transient contact
  std::optional<double> energy_limit_J;                                    ///< 1/2 mu v_max^2
  CoveredBy covered_by = CoveredBy::None;
  double bottom_out_force_N = 0;  ///< k_c t of the cover (for the text)
};
/// `cover` null: bare; `contact_area_cm2` > 0: the pressure-based limit too (the region's weakest area).
TransientLimit transientLimit(const BodyRegion& b, const std::optional<double>& m_R_kg, const Cover* cover, double contact_area_cm2);
/// "force", "force (cover bottoms out at F N)", "damping jump c v at first touch"; "" when bare.
std::string coveredLimitedByText(const TransientLimit& l);

struct SpeedLimitResult {
  std::vector<SpeedLimitRow> rows;
  bool any_fail = false;
};

/// ISO/TS 15066 A.3's simple estimate of the robot's effective mass, m_R = M/2 + m_L: M the mass of the
/// moving parts (the links with a free, not locked, joint on their chain to the base; with base_free
/// every link and the base), m_L the scenario's payload when it moves.
struct IsoSimpleMass {
  double moving_kg = 0, payload_kg = 0;
  double m_R_kg() const { return moving_kg / 2 + payload_kg; }
};
IsoSimpleMass isoSimpleMass(const RobotModel& robot, const std::vector<int>& locked_joints, bool base_free);

/// The analysis one configuration at a time, so that a trajectory streams through it (memory does
/// not grow with its length). Holds one Multibody of the robot.
class SpeedLimitAnalysis {
 public:
  SpeedLimitAnalysis(const RobotModel& robot, const SpeedLimitOptions& o);
  ~SpeedLimitAnalysis();
  SpeedLimitAnalysis(const SpeedLimitAnalysis&) = delete;
  SpeedLimitAnalysis& operator=(const SpeedLimitAnalysis&) = delete;
  /// The rows (points x regions) of configuration `sample`; `in_trajectory` names the row in messages.
  std::vector<SpeedLimitRow> rows(const RobotState& s, int sample, bool in_trajectory);

 private:
  const RobotModel& robot_;
  const SpeedLimitOptions& o_;
  std::unique_ptr<Multibody> mb_;
  double moving_mass_ = 0;   ///< M: the moving links (without the payload), plus a free base
  double payload_mass_ = 0;  ///< the scenario's payload when it moves: m_L (with payload_kg)
};

/// One configuration (the scenario's state) or each of `trajectory` (rows of q, optional qdot).
SpeedLimitResult analyseSpeedLimit(const RobotModel& robot, const std::vector<RobotState>& states, const SpeedLimitOptions& o);

/// A CSV trajectory read a row at a time (CsvReader: bounded, strict): columns q_<joint> (rad, or m
/// for prismatic; all joints required), optional qdot_<joint> and t_s (non-decreasing); every row
/// within the joint limits. InputError with file and line. `allow_segment`: a `segment` column (a
/// label per row, assess) is accepted too.
class TrajectoryReader {
 public:
  TrajectoryReader(const std::string& path, const RobotModel& robot, const RobotState& base, bool allow_segment = false);
  ~TrajectoryReader();
  TrajectoryReader(const TrajectoryReader&) = delete;
  TrajectoryReader& operator=(const TrajectoryReader&) = delete;
  /// The next configuration; false after the last (InputError if there was none at all).
  bool next(RobotState& s);
  bool hasTime() const { return tcol_ >= 0; }
  bool hasSegment() const { return segcol_ >= 0; }
  /// How many joints have a qdot_<joint> column.
  size_t qdotColumns() const;
  /// Of the row last read: t_s (0 without the column), the segment label ("" without it), its line.
  double time() const { return tcol_ >= 0 && rows_ > 0 ? t_prev_ : 0.0; }
  const std::string& segment() const;
  int line() const;
  const std::string& path() const;
  [[noreturn]] void fail(const std::string& message) const;  ///< "FILE: line N: message" (the row last read)

 private:
  const RobotModel& robot_;
  RobotState base_;
  std::unique_ptr<CsvReader> csv_;
  std::vector<int> qcol_, qdcol_;
  int tcol_ = -1, segcol_ = -1;
  double t_prev_;
  size_t rows_ = 0;
  std::vector<std::string> cells_;
};
/// The whole trajectory (for short ones; speed-limit streams it through TrajectoryReader).
std::vector<RobotState> readTrajectoryCsv(const std::string& path, const RobotModel& robot, const RobotState& base);

OJson toJson(const SpeedLimitRow& x);
std::vector<std::string> speedLimitCsvHeader();
std::vector<Table::Cell> speedLimitCsvRow(const SpeedLimitRow& x);
OJson toJson(const SpeedLimitResult& r);
Table toTable(const SpeedLimitResult& r);

}  // namespace hstool
