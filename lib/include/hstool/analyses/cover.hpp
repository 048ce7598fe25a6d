// `hs-tool cover-thickness`: how thick a link's soft cover must be, and whether it fits
// (seed 000 sec. 4.1: 0.045 s release x 0.5 m/s = 0.0225 m; recommend 0.05-0.06 m).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/config.hpp"
#include "hstool/io/output.hpp"

namespace hstool {

struct CoverThicknessOptions {
  std::vector<std::string> links;      ///< covered links to size (default: every covered link)
  std::vector<double> speeds;          ///< person speeds, m/s
  std::vector<double> distances;       ///< contact points along each link, m (default: 1/4, 1/2, 3/4, 1 of its length)
  std::vector<std::string> strategies; ///< default: the impact block's (or automatic)
  std::vector<double> masses;          ///< person masses, kg (default: the impact block's)
  double stop_time = 0;                ///< s, emergency stop added to the kinematic bound
  double usable_ratio = 0.7;           ///< fraction of the thickness a foam compresses before it bottoms out
  double margin = 0;                   ///< m added to the recommendation
  bool clearance = true;
  std::vector<Eigen::VectorXd> configurations;  ///< for the clearance check (default: the scenario's q)
};

/// Reads "cover_thickness" (and needs an "impact" block as the template of the simulated hits).
CoverThicknessOptions parseCoverThicknessOptions(const Scenario& sc);

struct CoverCase {
  double speed = 0, distance = 0, mass = 0;
  std::string strategy;
  double max_compression_m = 0, peak_force_N = 0, force_limit_N = 0, approach_speed = 0, damping = 0;
};

struct CoverLinkResult {
  std::string link;
  std::optional<double> kinematic_thickness_m;  ///< v_max (detection + release + stop); none without a release
  double dynamic_compression_m = 0;             ///< max over the cases
  double recommended_thickness_m = 0;           ///< max(kinematic, dynamic) / usable_ratio + margin
  CoverCase governing;                          ///< the case with the largest compression
  CoverCase worst_force;                        ///< the case with the largest peak force
  double peak_force_at_recommended_N = 0, force_limit_N = 0;
  bool force_ok = true;
  bool first_touch_exceeds = false;             ///< c v at first touch above the limit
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

CoverThicknessResult analyseCoverThickness(const Scenario& sc, const CoverThicknessOptions& o, int jobs = 1);

OJson coverToJson(const CoverThicknessResult& r);
Table coverToTable(const CoverThicknessResult& r);
/// Required thickness against speed (max over the other parameters), one column per link.
std::string coverSeriesCsv(const CoverThicknessResult& r);
std::string coverPlotSvg(const CoverThicknessResult& r);

}  // namespace hstool
