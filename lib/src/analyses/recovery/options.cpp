// recovery-plan: the scenario's "recovery" block, read and validated (docs/formats.md, "recovery").
#include <cmath>
#include <string>
#include <vector>

#include "analyses/recovery/recovery_internal.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {
using Eigen::Vector2d;
using recovery::kMaxRecoveryPhaseS;
using recovery::kMaxRecoverySamples;

/// collision_link (or the impact block's link) and its joint: a revolute hybrid joint, the one a
/// collision releases (seed 000 sec. 2.2).
void parsePassiveJoint(const Scenario& sc, JsonView& v, RecoveryOptions& o) {
  const RobotModel& r = sc.robot;
  if (v.has("collision_link")) {
    o.collision_link = v.string("collision_link");
    if (r.linkIndex(o.collision_link) < 0) v.failKey("collision_link", unknownName("link", o.collision_link, r.linkNames()));
  } else if (sc.blocks.count("impact")) {
    o.collision_link = parseImpactOptions(sc).link;
  } else {
    v.failKey("collision_link", "required (the link that was hit), or an \"impact\" block to take it from");
  }
  o.passive_joint = r.jointOfChild(o.collision_link);
  if (o.passive_joint < 0) v.failKey("collision_link", "link '" + o.collision_link + "' has no joint");
  const Joint& pj = r.joints[static_cast<size_t>(o.passive_joint)];
  if (pj.mode != JointMode::Hybrid)
    v.failKey("collision_link", std::string("the joint of link '") + o.collision_link + "', '" + pj.name + "', is " + toString(pj.mode) +
                                    ": only a hybrid (clutch) joint is released by a collision (seed 000 sec. 2.2)");
  if (pj.type != JointType::Revolute)
    v.failKey("collision_link", "the joint '" + pj.name + "' is prismatic: the recovery needs a revolute passive joint");
}

// targets are positions in the robot's workspace: |x| <= 1000 m as every length (docs/formats.md, Ranges)
void requireWithinWorkspace(JsonView& tg, const char* key, const std::vector<double>& xy) {
  for (size_t i = 0; i < xy.size(); ++i)
    if (std::abs(xy[i]) > 1e3)
      tg.child(key)[i].fail("must be at most 1000 m in magnitude (got " + fmtNum(xy[i]) + "; hs-tool's range, docs/formats.md)");
}

/// "target": exactly one of q/q_deg, tool, joint; passive_angle optional (not with q).
void parseTarget(const RobotModel& r, JsonView tg, RecoveryOptions& o) {
  tg.requireObject();
  int given = 0;
  if (auto q = tg.numbers("q", r.dof(), /*angle_alt=*/true)) {
    Eigen::VectorXd qv(static_cast<Eigen::Index>(r.dof()));
    for (size_t j = 0; j < r.dof(); ++j) {
      double x = (*q)[j];
      if (r.joints[j].type == JointType::Prismatic && tg.has("q_deg")) x *= 180 / M_PI;  // q_deg: metres stay metres
      qv[static_cast<Eigen::Index>(j)] = x;
    }
    o.target_q = qv;
    ++given;
  }
  if (auto t = tg.numbers("tool", 2)) {
    if (!r.tool) tg.failKey("tool", "the robot has no tool: give \"joint\" (the passive joint's position) instead");
    requireWithinWorkspace(tg, "tool", *t);
    o.target_tool = Vector2d((*t)[0], (*t)[1]);
    ++given;
  }
  if (auto t = tg.numbers("joint", 2)) {
    requireWithinWorkspace(tg, "joint", *t);
    o.target_joint = Vector2d((*t)[0], (*t)[1]);
    ++given;
  }
  o.target_angle = tg.angle("passive_angle");
  if (given != 1)
    tg.fail("give exactly one of \"q\"/\"q_deg\" (the pre-hit configuration), \"tool\" [x, y] or \"joint\" [x, y] (m, world)");
  if (o.target_q && o.target_angle) tg.failKey("passive_angle", "not with \"q\": the configuration fixes the angle");
  tg.finish();
}

/// "times_s": the phase durations, each at most kMaxRecoveryPhaseS.
void parseTimes(JsonView& t, RecoveryOptions& o) {
  t.requireObject();
  o.stop_time_s = t.number("stop", o.stop_time_s, Check::Positive);
  o.rotate_time_s = t.number("rotate", o.rotate_time_s, Check::Positive);
  o.translate_time_s = t.number("translate", o.translate_time_s, Check::Positive);
  o.settle_time_s = t.number("settle", o.settle_time_s, Check::NonNegative);
  for (const char* k : {"stop", "rotate", "translate", "settle"})
    if (t.has(k) && t.number(k) > kMaxRecoveryPhaseS)
      t.failKey(
          k, "at most " + fmtNum(kMaxRecoveryPhaseS) + " s per phase (hs-tool's limit, docs/formats.md; got " + fmtNum(t.number(k)) + ")");
  t.finish();
}

/// The output series is bounded (docs/formats.md): at most kMaxRecoverySamples samples over the
/// longest plan (stop, two rotations, a translation, the settle time).
void requireSampleCount(JsonView& v, const RecoveryOptions& o) {
  const double total = o.stop_time_s + 2 * o.rotate_time_s + o.translate_time_s + o.settle_time_s;
  if (total / o.sample_s > kMaxRecoverySamples)
    v.failKey(v.has("sample_s") ? "sample_s" : "times_s", "the run would have " + fmtNum(std::ceil(total / o.sample_s)) + " samples of " +
                                                              fmtNum(o.sample_s) + " s over at most " + fmtNum(total) + " s; at most " +
                                                              fmtNum(kMaxRecoverySamples) + " (raise sample_s or shorten the phases)");
}

/// "robustness": false (skip the check) or the perturbations (each 0 turns its run off).
void parseRobustness(JsonView& r, RobustnessOptions& o) {
  if (r.raw().is_boolean()) {
    o.enabled = r.raw().get<bool>();
    return;
  }
  if (!r.raw().is_object())
    r.fail("expected false (no robustness check) or an object {passive_friction_Nms_per_rad, mass_error, inertia_error, delay_s}");
  o.friction_Nms_per_rad = r.numberIn("passive_friction_Nms_per_rad", o.friction_Nms_per_rad, 0, 1e3);
  o.mass_error = r.numberIn("mass_error", o.mass_error, 0, 0.9);
  o.inertia_error = r.numberIn("inertia_error", o.inertia_error, 0, 0.9);
  o.delay_s = r.numberIn("delay_s", o.delay_s, 0, 0.1);
  r.finish();
}

}  // namespace

RecoveryOptions parseRecoveryOptions(const Scenario& sc) {
  RecoveryOptions o;
  auto it = sc.blocks.find("recovery");
  if (it == sc.blocks.end()) throw InputError(sc.file, "/recovery", "recovery-plan needs a \"recovery\" block (docs/formats.md)");
  JsonView v(it->second, sc.file, "/recovery");
  v.requireObject();
  v.allow({"source", "notes"});
  o.start = v.choice("start", {"scenario", "impact"}, "scenario") == "impact" ? RecoveryStart::Impact : RecoveryStart::Scenario;
  parsePassiveJoint(sc, v, o);
  parseTarget(sc.robot, v.at("target"), o);
  if (auto t = v.get("times_s")) parseTimes(*t, o);
  o.tolerance_m = v.number("tolerance_m", o.tolerance_m, Check::Positive);
  o.tolerance_rad = v.number("tolerance_rad", o.tolerance_rad, Check::Positive);
  o.rest_speed_m_s = v.number("rest_speed_m_s", o.rest_speed_m_s, Check::Positive);
  o.rest_rate_rad_s = v.number("rest_rate_rad_s", o.rest_rate_rad_s, Check::Positive);
  if (auto g = v.get("gains")) {
    g->requireObject();
    o.kp = g->number("kp", o.kp, Check::Positive);
    o.kv = g->number("kv", o.kv, Check::Positive);
    o.kp_lateral = g->number("kp_lateral", o.kp_lateral, Check::Positive);
    o.kv_lateral = g->number("kv_lateral", o.kv_lateral, Check::Positive);
    g->finish();
  }
  o.control = v.choice("control", {"closed-loop", "open-loop"}, "closed-loop") == "open-loop" ? RecoveryControl::OpenLoop
                                                                                              : RecoveryControl::ClosedLoop;
  if (auto r = v.get("robustness")) parseRobustness(*r, o.robustness);
  o.final_approach_s = v.numberIn("final_approach_s", 0, 0, kMaxRecoveryPhaseS);
  o.final_approach_m = v.numberIn("final_approach_m", o.control == RecoveryControl::ClosedLoop ? 0.3 : 0.0, 0, 10);
  o.sample_s = v.number("sample_s", o.sample_s, Check::Positive);
  requireSampleCount(v, o);
  o.accuracy = v.numberIn("accuracy", o.accuracy, 1e-14, 1e-2);
  o.simulate = v.boolean("simulate", true);
  v.finish();
  return o;
}

}  // namespace hstool
