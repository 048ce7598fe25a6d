// `hs-tool passive-select`: the candidates, the distance rule (seed 000 sec. 2.2.3), the worst-case
// base reaction and task deformation (seed 004 sec. 3.1, 3.2, 4.1) and the simulated peak force
// (seed 000's impact), each a step; the rankings are in ranking.cpp, the wrench response in
// response.cpp.
#include "hstool/analyses/passive_select.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Dense>

#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace passive_select {

/// The candidate sets: all active, then every combination of 1..max_passive candidates, by size.
std::vector<std::vector<int>> candidateSets(const PassiveSelectOptions& o) {
  std::vector<std::vector<int>> sets{{}};
  std::function<void(size_t, std::vector<int>&)> rec = [&](size_t start, std::vector<int>& cur) {
    if (!cur.empty()) sets.push_back(cur);
    if (static_cast<int>(cur.size()) == o.max_passive) return;
    for (size_t i = start; i < o.candidates.size(); ++i) {
      cur.push_back(o.candidates[i]);
      rec(i + 1, cur);
      cur.pop_back();
    }
  };
  std::vector<int> cur;
  rec(0, cur);
  std::stable_sort(sets.begin() + 1, sets.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  return sets;
}

}  // namespace passive_select

namespace {

using namespace passive_select;

/// What resists the base reaction: a free-floating base's attitude, the reaction wheels (their torques
/// u = A^+ tau, A = the wheels' axes in the world; what A cannot reach is unresisted, seed 004's
/// reaction inputs); a held base, its mount (every component, no saturation). Says so in the result.
ReactionResistance reactionResistance(const RobotModel& robot, const RobotState& state, PassiveSelectResult& res) {
  ReactionResistance rr;
  rr.floating = robot.base.type == BaseType::FreeFloating;
  rr.A = Eigen::MatrixXd(3, static_cast<Eigen::Index>(robot.base.reaction_wheels.size()));
  rr.all_sat = rr.floating && !robot.base.reaction_wheels.empty();
  std::vector<std::string> no_sat;
  {
    Multibody mb(robot);
    mb.setState(state);
    const Eigen::Matrix3d Rb = baseRotation(mb, robot);
    for (size_t i = 0; i < robot.base.reaction_wheels.size(); ++i) {
      const auto& w = robot.base.reaction_wheels[i];
      rr.A.col(static_cast<Eigen::Index>(i)) = Rb * w.axis;
      if (!(w.max_torque > 0)) {
        rr.all_sat = false;
        no_sat.push_back(w.name);
      }
    }
  }
  const Eigen::MatrixXd& A = rr.A;
  rr.Apinv = A.cols() ? Eigen::MatrixXd(A.completeOrthogonalDecomposition().pseudoInverse()) : Eigen::MatrixXd(0, 3);
  if (!rr.floating) {
    res.reaction_resisted_by = "the base mount (every component; no actuator saturation)";
    return rr;
  }
  res.reaction_resisted_by = robot.base.reaction_wheels.empty() ? "nothing: the free-floating base has no reaction wheels" : "";
  for (size_t i = 0; i < robot.base.reaction_wheels.size(); ++i) {
    const auto& w = robot.base.reaction_wheels[i];
    const Eigen::Vector3d a = A.col(static_cast<Eigen::Index>(i));
    res.reaction_resisted_by += (i ? "; " : "") + std::string("reaction wheel '") + w.name + "' about " + axisName("", a) +
                                (w.max_torque > 0 ? " (saturation " + fmtNum(w.max_torque) + " N m)" : " (no saturation given)");
  }
  if (robot.base.reaction_wheels.empty())
    res.warnings.push_back(
        "the free-floating base has no reaction wheels: no component of the base reaction is resisted; ranked by the whole reaction");
  else if (!no_sat.empty()) {
    std::string names;
    for (const auto& n : no_sat) names += (names.empty() ? "'" : ", '") + n + "'";
    res.warnings.push_back("reaction wheel " + names +
                           " has no max_torque: reaction_worst_normalized is null (seed 004 eq. 23 divides by the saturation)");
  }
  return rr;
}

/// The distance rule (seed 000 sec. 2.2.3): joint i of the hit link if l > l_lim, else the nearest
/// proximal joint whose distance to the contact point meets l_lim (the joints distal to it are
/// blocked); -1 without a contact point or when no joint meets it.
int distanceRuleJoint(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o) {
  if (o.contact_link.empty()) return -1;
  int i = robot.jointOfChild(o.contact_link);
  if (o.contact_distance_m > o.l_lim_m) return i;
  Multibody mb(robot);
  mb.setState(state);
  Eigen::Vector3d pc = mb.pointInWorld(o.contact_link, Eigen::Vector3d(o.contact_distance_m, 0, 0));
  for (int j : chainToBase(robot, i)) {
    if (j == i) continue;
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    Eigen::Vector3d pj = mb.pointInWorld(J.parent, J.origin.p);
    if ((pc - pj).norm() >= o.l_lim_m) return j;
  }
  return -1;
}

/// The base reaction (seed 004 sec. 3.1) and the task deformation (sec. 3.2) over the unit wrenches
/// of the worst case: the largest |base torque|, its resisted part (u = A^+ tau), each world
/// component's unresisted part, the wheels' torques over their saturations (seed 004 eq. 23) and
/// the largest |tool acceleration|.
void worstCaseResponse(PassiveCandidate& c, const RobotModel& robot, const RobotState& state, const WrenchSet& wrench_set,
                       const ReactionResistance& rr) {
  const double tol = 1e-9;
  const Eigen::MatrixXd& A = rr.A;
  const Eigen::MatrixXd& Apinv = rr.Apinv;
  Eigen::Vector3d unres = Eigen::Vector3d::Zero();  // per world component, the largest unresisted torque
  double norm_worst = 0;
  for (const auto& uw : wrench_set.wrenches) {
    WrenchResponse wr = wrenchResponse(robot, state, c.joints, uw.w);
    const Eigen::Vector3d& tau = wr.base_torque;
    c.reaction_worst = std::max(c.reaction_worst, tau.norm());
    c.deformation_worst = std::max(c.deformation_worst, wr.tool_accel.norm());
    if (rr.floating) {
      const Eigen::VectorXd u = Apinv * tau;  // wheel torques
      const Eigen::Vector3d resisted = A * u;
      c.reaction_worst_resisted = std::max(c.reaction_worst_resisted, resisted.norm());
      unres = unres.cwiseMax((tau - resisted).cwiseAbs());
      for (size_t i = 0; rr.all_sat && i < robot.base.reaction_wheels.size(); ++i)
        norm_worst = std::max(norm_worst, std::abs(u[static_cast<Eigen::Index>(i)]) / robot.base.reaction_wheels[i].max_torque);
    } else {
      c.reaction_worst_resisted = c.reaction_worst;
    }
  }
  if (rr.all_sat) c.reaction_worst_normalized = norm_worst;
  for (int k = 0; k < 3; ++k)
    if (unres[k] > tol) {
      c.unresisted.push_back({kComponent[3 + k], unres[k]});
      c.unresisted_worst = std::max(c.unresisted_worst, unres[k]);
    }
}

/// The simulated criterion (seed 000's impact): the single joint released at the contact (instant,
/// or with its clutch); only joints at or proximal to the hit link help. The peak force and the
/// largest peak torque among the held joints.
void simulatedCriterion(PassiveCandidate& c, const RobotModel& robot, const RobotState& state, const ImpactOptions& imp,
                        int contact_joint) {
  const std::vector<int>& set = c.joints;
  ImpactOptions io = imp;
  bool ok = true;
  if (set.empty()) {
    io.strategy = ImpactStrategy::Rigid;
    io.release_joint = -1;
  } else {
    const auto chain = chainToBase(robot, contact_joint);
    ok = std::find(chain.begin(), chain.end(), set[0]) != chain.end();  // only joints at or proximal to the hit link help
    io.release_joint = set[0];
    if (io.strategy == ImpactStrategy::Rigid || robot.joints[static_cast<size_t>(set[0])].mode != JointMode::Hybrid)
      io.strategy = ImpactStrategy::Instant;
  }
  if (!ok) return;
  ImpactResult ir = analyseImpact(robot, state, io);
  c.peak_force_N = ir.peak_force_N;
  c.impact_warnings = ir.warnings;
  double tp = 0;  // the largest peak torque among the held joints proximal to the released one
  for (const auto& jt : ir.joints)
    if (jt.role == "held") tp = std::max(tp, jt.peak_torque);
  c.proximal_torque_Nm = tp;
}

/// What every candidate is evaluated against (computed once per analysis).
struct CandidateContext {
  const RobotModel& robot;
  const RobotState& state;
  const PassiveSelectOptions& o;
  const WrenchSet& wrench_set;
  const ReactionResistance& rr;
  int rule_joint;                           ///< the distance rule's joint (-1: none)
  const std::optional<ImpactOptions>& imp;  ///< the impact template of the simulated criterion (none: not simulated)
  int contact_joint;                        ///< the joint of the hit link (-1: no contact point)
};

/// One candidate set through every criterion but the ranks.
PassiveCandidate evaluateCandidate(const std::vector<int>& set, const CandidateContext& cx) {
  const RobotModel& robot = cx.robot;
  const RobotState& state = cx.state;
  const PassiveSelectOptions& o = cx.o;
  PassiveCandidate c;
  c.joints = set;
  for (int j : set) c.name += (c.name.empty() ? "" : "+") + robot.joints[static_cast<size_t>(j)].name;
  if (set.empty()) c.name = "none (all active)";
  c.distance_rule = set.size() == 1 && set[0] == cx.rule_joint;
  worstCaseResponse(c, robot, state, cx.wrench_set, cx.rr);
  if (o.wrench) {  // the given wrench (seed 004 sec. 3.1, 3.2)
    WrenchResponse wr = wrenchResponse(robot, state, set, *o.wrench);
    c.reaction_for_wrench = wr.base_torque.norm();
    c.deformation_for_wrench = wr.tool_accel.norm();
  }
  if (cx.imp && set.size() <= 1) simulatedCriterion(c, robot, state, *cx.imp, cx.contact_joint);
  return c;
}

}  // namespace

PassiveSelectResult analysePassiveSelect(const Scenario& sc, const PassiveSelectOptions& o) {
  const RobotModel& robot = sc.robot;
  PassiveSelectResult res;
  res.reaction_kind = robot.base.type == BaseType::FreeFloating ? "attitude torque the reaction wheels must supply (free-floating base)"
                                                                : "torque at the base mount (base held)";
  const std::vector<std::vector<int>> sets = candidateSets(o);
  res.wrench_set = worstCaseWrenches(robot, sc.state, o);
  const ReactionResistance rr = reactionResistance(robot, sc.state, res);
  const int rule_joint = distanceRuleJoint(robot, sc.state, o);
  std::optional<ImpactOptions> imp;
  if (o.simulate) imp = parseImpactOptions(sc);
  const int contact_joint = o.contact_link.empty() ? -1 : robot.jointOfChild(o.contact_link);
  const CandidateContext cx{robot, sc.state, o, res.wrench_set, rr, rule_joint, imp, contact_joint};
  for (const auto& set : sets) res.candidates.push_back(evaluateCandidate(set, cx));
  // the simulated criterion's numbers carry their run's warnings (e.g. a released joint that swung far
  // outside the small-rotation contact model): a ranking on them must say so
  for (const auto& c : res.candidates)
    for (const auto& w : c.impact_warnings) res.warnings.push_back("simulated impact of candidate '" + c.name + "': " + w);
  rankSimulated(res);
  rankReaction(res, o, robot, rr);
  rankDeformation(res, o);
  selectFirst(res);
  return res;
}

}  // namespace hstool
