// What the files of passive-select share (internal to the library): the helpers of the wrench
// response (response.cpp), the ranking with ties (ranking.cpp) and the steps of the driver
// (passive_select.cpp).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hstool/analyses/passive_select.hpp"
#include "hstool/io/svg.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {
namespace passive_select {

/// The six wrench components' names, world axes: [F; M].
extern const char* const kComponent[6];

/// The base body's orientation in the world (the mount frame is fixed in it).
Eigen::Matrix3d baseRotation(const Multibody& mb, const RobotModel& r);

/// "Fx" for a world axis, else "F(x, y, z)".
std::string axisName(const char* kind, const Eigen::Vector3d& a);

/// Joints on the chain from the base to joint j (j included), nearest first.
std::vector<int> chainToBase(const RobotModel& r, int j);

/// What resists the base reaction: a free-floating base's attitude, its reaction wheels (their
/// torques u = A^+ tau, A = the wheels' axes in the world; what A cannot reach is unresisted, seed
/// 004's reaction inputs); a held base, its mount (every component, no saturation).
struct ReactionResistance {
  bool floating = false;
  Eigen::MatrixXd A;      ///< 3 x wheels: the wheels' axes in the world
  Eigen::MatrixXd Apinv;  ///< A^+ (wheels x 3)
  bool all_sat = false;   ///< floating, with wheels, every wheel with a saturation (seed 004 eq. 23 applies)
};

/// The candidate sets: all active (empty), then every combination of 1..max_passive candidates, by size.
std::vector<std::vector<int>> candidateSets(const PassiveSelectOptions& o);

/// A ranking key: compared component by component (lexicographic), two components equal when they
/// agree within a relative 1e-9.
using RankKey = std::vector<double>;

/// Ranks the candidates (the baseline, index 0, is a reference, not a choice) by the key, lower first;
/// ties keep the candidates' order and are recorded in `tied` (the other candidates with the same key).
/// Returns the tie groups' names ("j1 = j2"), for a warning.
std::vector<std::string> rank(std::vector<PassiveCandidate>& cs, const std::function<std::optional<RankKey>(const PassiveCandidate&)>& key,
                              int PassiveCandidate::*field, std::vector<std::string> PassiveCandidate::*tied);

/// A warning naming the tie groups of one criterion's ranking (nothing when there are none).
void warnTies(std::vector<std::string>& warnings, const std::vector<std::string>& groups, const std::string& criterion);

/// The simulated ranking: by peak force, then by the torque reaching the proximal joints.
void rankSimulated(PassiveSelectResult& res);
/// The reaction ranking (review of issue 14, finding 3), its basis and reason, and its warnings.
void rankReaction(PassiveSelectResult& res, const PassiveSelectOptions& o, const RobotModel& robot, const ReactionResistance& rr);
/// The deformation ranking (seed 004 sec. 3.2): |tool acceleration| for the given wrench, else the worst case.
void rankDeformation(PassiveSelectResult& res, const PassiveSelectOptions& o);
/// The selected candidate of each criterion (rank 1; the distance rule's joint).
void selectFirst(PassiveSelectResult& res);

}  // namespace passive_select
}  // namespace hstool

namespace hstool {
namespace passive_select {

/// One line of a plot panel: a name (the legend) and its points (data units).
struct PlotLine {
  std::string name;
  std::vector<std::pair<double, double>> pts;
};
/// A plot panel at (x0, y0) of size w x h (pixels) with signed data ranges taken from the lines:
/// axes with five ticks each way, the zero line, a title, axis titles and a legend.
void plotPanel(Svg& svg, double x0, double y0, double w, double h, const std::vector<PlotLine>& lines, const std::string& title,
               const std::string& xtitle, const std::string& ytitle);

}  // namespace passive_select
}  // namespace hstool
