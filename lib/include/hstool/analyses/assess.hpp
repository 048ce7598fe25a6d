// `hs-tool assess`: a power-and-force-limiting assessment of a whole trajectory (ISO/TS 15066 Annex A.3,
// transient contact). Candidate contact points are generated from the links' geometry; at every
// sample each point's speed along its contact normal is compared with v_max of every body region
// that can meet its link (speed-limit's TransientLimit, the effective mass of multibody's
// effectiveMass). docs/formats.md, "The assess block".
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/iso15066.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

/// A candidate contact point, fixed in its link's frame.
struct ContactPoint {
  std::string name;  ///< "<link>/<kind><index>", "tool", "payload"
  std::string link;
  std::string kind;  ///< rod | cylinder | hollow-cylinder | box | sphere | tool | payload
  Eigen::Vector3d xyz_link = Eigen::Vector3d::Zero();
  bool use_cover = true;                        ///< the link's cover in series with the body (not the payload)
  std::vector<int> regions;                     ///< indices into AssessOptions::regions
  std::optional<Eigen::Vector3d> normal_world;  ///< none: the direction of the point's velocity
};

/// The candidate points of one shape at spacing h (> 0), in the link frame: the shape-local points
/// mapped by shape.origin. Rod: the segment x in [0, L] at n + 1 stations (n = ceil(L / h)).
/// Cylinder (and hollow cylinder's outer surface): at the same stations a ring of
/// m = max(8, ceil(2 pi r / h)) points of radius r, and the end caps (their centres, a hollow
/// cylinder's inner rims). Box: the grid of ceil(edge / h) intervals per edge on its surface
/// (corners, edges, faces). Sphere: max(14, ceil(4 pi r^2 / h^2)) points of a Fibonacci lattice on
/// the surface, the two poles on the local z axis included. Deterministic; `labels` gets
/// "<kind><index>" per point.
std::vector<Eigen::Vector3d> shapeContactPoints(const Shape& s, double spacing_m, std::vector<std::string>* labels = nullptr);
/// The largest distance from a point of the shape's surface to its nearest candidate point (exact for
/// rods, cylinders and boxes; for the sphere's lattice an estimate with a 1.1 margin over a Monte Carlo
/// measurement; docs/formats.md): a surface point moves at most |omega| times this faster.
double shapeContactGap(const Shape& s, double spacing_m);

struct AssessOptions {
  std::string file;         ///< the scenario, for messages
  double spacing_m = 0.05;  ///< candidate point spacing on the shapes
  /// Every region any point can meet, in the standard's order (points refer to them by index).
  std::vector<const BodyRegion*> regions;
  std::map<std::string, std::vector<int>> link_regions;      ///< per link (every link listed)
  std::map<std::string, Eigen::Vector3d> normal_world;       ///< per link: a fixed contact normal
  std::vector<std::string> exclude_links, exclude_points;    ///< as given
  std::map<std::string, std::vector<Shape>> contact_shapes;  ///< extra geometry per link (geometry only)
  /// per contact shape: under the link's cover ("cover": true); default bare (the safe side)
  std::map<std::string, std::vector<bool>> contact_shape_covered;
  double contact_area_cm2 = 0;     ///< > 0: the pressure-based limit too
  std::vector<int> locked_joints;  ///< held in the contact (not in m_R)
  bool base_free = false;          ///< base mobilities take part in m_R
  bool tool_point = true, payload_point = true;
  bool tool_covered = false;  ///< the tool point under the link's cover ("tool_cover": true); default bare
};

/// Reads the scenario's "assess" block (every key optional). InputError with file and JSON path.
AssessOptions parseAssessOptions(const Scenario& sc);

/// The candidate points of the robot under the options (links in model order, then tool, payload),
/// and the links that have none (no shape, no contact shape, not excluded).
struct ContactPointSet {
  std::vector<ContactPoint> points;
  std::vector<std::string> links_not_covered;
  std::map<std::string, double> gap_m;  ///< per covered link: shapeContactGap (the largest of its shapes)
};
ContactPointSet contactPoints(const RobotModel& robot, const AssessOptions& o);

/// A trajectory in memory: times, states (q and qdot), optional segment labels.
struct AssessTrajectory {
  std::string file;  ///< "" for the scenario's state
  std::vector<double> t_s;
  std::vector<RobotState> states;
  std::vector<std::string> segments;  ///< empty without a segment column
  std::string velocity_source;        ///< "qdot columns", "central differences of q over t_s ...", "scenario qdot"
};
/// The CSV (t_s required and increasing, q_<joint> every joint, qdot_<joint> for every joint or none,
/// optional `segment`): without qdot columns the velocities are central differences of q over t_s,
/// one-sided at the two ends. InputError naming the file and line.
AssessTrajectory readAssessTrajectory(const std::string& path, const RobotModel& robot, const RobotState& base);
/// The scenario's state as one sample at t = 0.
AssessTrajectory scenarioTrajectory(const Scenario& sc);
/// Central differences dq/dt (one-sided at the ends) of q(t) rows; t strictly increasing, >= 2 rows.
std::vector<Eigen::VectorXd> centralDifferences(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q);

/// One point x region at one sample.
struct AssessRow {
  int sample = -1;  ///< -1: none (no point moved toward a contact)
  double t_s = 0;
  int point = -1, region = -1;  ///< indices into AssessResult::points, ::regions
  Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();
  double speed_m_per_s = 0;      ///< along the normal, >= 0 (moving away counts as 0)
  std::optional<double> m_R_kg;  ///< none: nothing can move the point along the normal (mu = m_H)
  TransientLimit limit;          ///< mu, stiffnesses, v_max bare / covered / pressure, energy limit (speed-limit's)
  double energy_J = 0;           ///< mu v^2 / 2 at the point's speed
  double ratio = 0;              ///< speed / v_max
  /// speed / v_max with ISO/TS 15066 A.3's own estimate m_R = M/2 + m_L (the moving links' mass M)
  double ratio_iso_simple_m_R = 0;
};

struct AssessSampleWorst {
  int sample = 0;
  double t_s = 0;
  std::string segment;
  AssessRow worst;                       ///< the largest ratio of the sample (worst.sample = -1: nothing moves)
  std::vector<double> region_max_ratio;  ///< per region: the largest ratio of the sample (0 when none)
};

struct AssessLinkRegionWorst {
  std::string link;
  int region = 0;
  AssessRow worst;  ///< worst.sample = -1: the link never moved toward a contact
};

/// Consecutive samples with ratio > 1; the ends are sample times (not interpolated crossings).
struct AssessInterval {
  int sample_start = 0, sample_end = 0;
  double t_start_s = 0, t_end_s = 0;
  AssessRow worst;
};

struct AssessSegment {
  std::string name;
  int sample_start = 0, sample_end = 0;
  double t_start_s = 0, t_end_s = 0;
  double max_ratio = 0;
  std::optional<double> speed_scale_factor;  ///< 1 / max_ratio; none when nothing moves
};

struct AssessResult {
  std::string robot, scenario, trajectory, velocity_source;
  double spacing_m = 0;
  std::vector<ContactPoint> points;
  std::vector<const BodyRegion*> regions;
  std::vector<std::string> links_not_covered;
  std::map<std::string, double> gap_m;
  std::vector<std::string> warnings;
  size_t samples = 0;
  double m_R_iso_simple_kg = 0;         ///< ISO/TS 15066 A.3's m_R = M/2 + m_L (the moving links, the payload)
  double max_ratio_iso_simple_m_R = 0;  ///< the largest ratio with that m_R (beside max_ratio's effective mass)
  double max_ratio = 0;
  /// the uniform factor every speed of the trajectory must be multiplied by to reach max ratio 1
  /// (t' = t / s): 1 / max_ratio; >= 1 compliant with margin; none when no point moves toward a contact
  std::optional<double> speed_scale_factor;
  AssessRow worst;
  std::optional<double> first_violation_t_s;
  size_t violation_samples = 0;
  std::vector<AssessSampleWorst> per_sample;
  std::vector<AssessLinkRegionWorst> per_link_region;  ///< links in model order (tool, payload rows on their link), regions in order
  std::vector<AssessInterval> violations;
  std::vector<AssessSegment> segments;  ///< empty without a segment column
  bool any_violation() const { return max_ratio > 1; }
};

/// The assessment. `all_rows`, when given, receives every point x region x sample evaluation, in
/// sample, point, region order (the full table; large).
AssessResult analyseAssess(const RobotModel& robot, const AssessOptions& o, const AssessTrajectory& traj,
                           const std::function<void(const AssessResult&, const AssessRow&)>& all_rows = {});

OJson toJson(const AssessResult& r);
/// One row per sample: sample, t_s, [segment,] max_ratio, its point, link, region, speed, v_max, m_R,
/// then max_ratio_<region> per region.
Table toTable(const AssessResult& r);
std::vector<std::string> assessRowCsvHeader();
std::vector<Table::Cell> assessRowCsv(const AssessResult& r, const AssessRow& x);

}  // namespace hstool
