// cover-thickness: what its files share (internal).
#pragma once
#include <vector>

#include "hstool/analyses/cover.hpp"
#include "hstool/analyses/impact.hpp"

namespace hstool {

/// The hit grid of the options: every (speed, distance, strategy, mass) on every sized link, each an
/// impact block validated by parseImpactOptions.
std::vector<CoverHit> hitGrid(const Scenario& sc, const CoverThicknessOptions& o);

/// The clearance between the covered links (recommended thickness on the sized ones, the robot's
/// own on the others) and to the base, over the options' configurations; the smallest per sized link.
void checkClearance(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o, CoverThicknessResult& res);

}  // namespace hstool
