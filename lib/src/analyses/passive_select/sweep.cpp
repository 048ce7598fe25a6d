// passive-select: the configuration sweep of seed 004 sec. 4.1 (Figs. 4-5): the static base reaction
// and the tool acceleration per candidate and unit wrench, at each configuration of a list (a --grid
// over joint values or a --path between two postures), with the same wrenchResponse as the
// single-configuration analysis (eq. 21-22, 26; sec. 3.2).
#include <algorithm>
#include <cmath>

#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace {

/// The index of the smallest |v[i]| for i >= 1 (candidate 0 is the baseline); ties keep the first.
size_t argminAbs(const std::vector<double>& v) {
  size_t best = 1;
  for (size_t i = 2; i < v.size(); ++i)
    if (std::abs(v[i]) < std::abs(v[best]) * (1 - 1e-9)) best = i;
  return best;
}

}  // namespace

PassiveSweepResult sweepPassiveSelect(const RobotModel& robot, const std::vector<RobotState>& states, const std::vector<double>& x,
                                      const std::string& x_name, const PassiveSelectOptions& o) {
  if (states.empty() || states.size() != x.size()) throw AnalysisError("passive-select sweep: no configurations");
  PassiveSweepResult res;
  res.x_name = x_name;
  res.joint_names = robot.jointNames();
  const std::vector<std::vector<int>> sets = passive_select::candidateSets(o);
  for (const auto& set : sets) {
    std::string name;
    for (int j : set) name += (name.empty() ? "" : "+") + robot.joints[static_cast<size_t>(j)].name;
    res.candidate_names.push_back(set.empty() ? "none (all active)" : name);
  }
  res.wrench_set = worstCaseWrenches(robot, states[0], o);
  const std::optional<Eigen::Vector3d>& n = res.wrench_set.plane_normal;
  res.reaction_measure = n ? "the base torque about the plane normal " + passive_select::axisName("", *n) + " (signed, N m per unit)"
                           : "|base torque| (N m per unit)";
  for (size_t p = 0; p < states.size(); ++p) {
    PassiveSweepPoint pt;
    pt.q = states[p].q;
    pt.x = x[p];
    for (const auto& set : sets) {
      std::vector<double> rx, ax;
      for (const auto& uw : res.wrench_set.wrenches) {
        const WrenchResponse wr = wrenchResponse(robot, states[p], set, uw.w);
        rx.push_back(n ? wr.base_torque.dot(*n) : wr.base_torque.norm());
        const bool force = uw.w.head<3>().norm() > 0;
        ax.push_back(force ? wr.tool_accel.dot(uw.w.head<3>()) : wr.tool_ang_accel.dot(uw.w.tail<3>()));
      }
      pt.reaction_Nm.push_back(rx);
      pt.tool_accel.push_back(ax);
    }
    // round-off residue (1e-16 N m where a wrench loads no joint) written as 0, as in the JSON
    // writer's arrays: entries below 1e-13 times the largest of the point's reactions (accelerations)
    for (auto* m : {&pt.reaction_Nm, &pt.tool_accel}) {
      double big = 0;
      for (const auto& row : *m)
        for (double v : row) big = std::max(big, std::abs(v));
      for (auto& row : *m)
        for (double& v : row)
          if (std::abs(v) < 1e-13 * big) v = 0;
    }
    if (sets.size() > 1)
      for (size_t w = 0; w < res.wrench_set.wrenches.size(); ++w) {
        std::vector<double> r, a;
        for (size_t c = 0; c < sets.size(); ++c) {
          r.push_back(pt.reaction_Nm[c][w]);
          a.push_back(pt.tool_accel[c][w]);
        }
        pt.selected_reaction.push_back(res.candidate_names[argminAbs(r)]);
        pt.selected_deformation.push_back(res.candidate_names[argminAbs(a)]);
      }
    res.points.push_back(std::move(pt));
  }
  return res;
}

}  // namespace hstool
