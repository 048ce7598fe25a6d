// `hs-tool cover-thickness`: how thick a link's soft cover must be, and whether it fits
// (seed 000 sec. 4.1: 0.045 s release x 0.5 m/s = 0.0225 m; recommend 0.05-0.06 m).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/impact.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

struct CoverCase {
  double speed = 0, distance = 0, mass = 0;
  std::string strategy;
  double max_compression_m = 0, peak_force_N = 0, force_limit_N = 0, approach_speed = 0, damping = 0;
};

/// One simulated hit of the grid: the link it sizes (index into CoverThicknessOptions::links), its
/// case (speed, distance, mass, strategy) and its impact options.
struct CoverHit {
  size_t link = 0;
  CoverCase c;
  ImpactOptions io;
};

struct CoverThicknessOptions {
  std::vector<std::string> links;       ///< covered links to size (default: every covered link)
  std::vector<double> speeds;           ///< person speeds, m/s
  std::vector<double> distances;        ///< contact points along each link, m (default: 1/4, 1/2, 3/4, 1 of its length)
  std::vector<std::string> strategies;  ///< default: the impact block's (or automatic)
  std::vector<double> masses;           ///< person masses, kg (default: the impact block's)
  double stop_time_s = 0;               ///< emergency stop added to the kinematic bound
  double usable_ratio = 0.7;            ///< fraction of the thickness a foam compresses before it bottoms out
  double margin_m = 0;                  ///< added to the recommendation
  bool clearance = true;
  std::vector<Eigen::VectorXd> configurations;  ///< for the clearance check (default: the scenario's q)
  int jobs = 1;                                 ///< threads for the hits (the output does not depend on it)
  std::vector<CoverHit> hits;                   ///< the grid, built and validated at parse time
};

/// Reads "cover_thickness" (and needs an "impact" block as the template of the simulated hits, each
/// validated here); `jobs` threads run them.
CoverThicknessOptions parseCoverThicknessOptions(const Scenario& sc, int jobs = 1);

struct CoverLinkResult {
  std::string link;
  std::optional<double> kinematic_thickness_m;  ///< v_max (detection + release + stop); none without a release
  double dynamic_compression_m = 0;             ///< max over the cases
  double recommended_thickness_m = 0;           ///< max(kinematic, dynamic) / usable_ratio + margin
  CoverCase governing;                          ///< the case with the largest compression
  CoverCase worst_force;                        ///< the case with the largest peak force
  double peak_force_at_recommended_N = 0, force_limit_N = 0;
  bool force_ok = true;
  bool first_touch_exceeds = false;  ///< c v at first touch above the limit
  std::optional<double> softest_stiffness, softest_damping, thickness_for_softest_m;
  std::optional<double> min_clearance_m;
  std::string clearance_pair;
  int clearance_configuration = -1;
  std::string verdict;  ///< pass | fail
  std::vector<std::string> notes;
  std::vector<CoverCase> cases;
};

struct CoverThicknessResult {
  std::vector<CoverLinkResult> links;
  double usable_ratio = 0, margin = 0;
};

CoverThicknessResult analyseCoverThickness(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o);

OJson toJson(const CoverThicknessResult& r);
Table toTable(const CoverThicknessResult& r);
/// Required thickness against speed (max over the other parameters), one column per link.
std::string seriesCsv(const CoverThicknessResult& r);
std::string plotSvg(const CoverThicknessResult& r);

}  // namespace hstool
