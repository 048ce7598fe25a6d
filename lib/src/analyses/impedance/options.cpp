// impedance options (docs/formats.md "impedance"): read and validate the scenario's "impedance" block.
#include <algorithm>
#include <cmath>
#include <string>

#include "hstool/analyses/impedance.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"

namespace hstool {

namespace {

// the controlled point: "point" {link, xyz}, else the robot's tool. One TCP: seed 002's two TCPs
// (eq. 4, 7: both arms' springs stacked in one Jacobian) are not built, so a list of points is refused.
void readPoint(const JsonView& v, const RobotModel& r, ImpedanceOptions& o) {
  if (auto p = v.get("point")) {
    if (p->isArray() && p->size() > 1)
      (*p)[1].fail(
          "a second TCP: hs-tool's impedance controls one point (seed 002's two-TCP impedance, eq. 4 and 7, is not built; "
          "hs-tool's robots have one tool frame); give one {\"link\", \"xyz\"} object");
    p->requireObject();
    o.link = p->string("link");
    if (r.linkIndex(o.link) < 0) p->failKey("link", unknownName("link", o.link, r.linkNames()));
    o.point_m = p->vec3("xyz", Eigen::Vector3d::Zero());
    p->finish();
  } else {
    if (!r.tool) v.failKey("point", "required: the robot has no tool ({\"link\": ..., \"xyz\": [...]})");
    o.link = r.tool->link;
    o.point_m = r.tool->offset.p;
  }
}

// a positive stiffness: one number for the three axes or three numbers
Eigen::Vector3d readStiffness(const JsonView& v, const std::string& key, Eigen::Vector3d def) {
  auto j = v.get(key);
  if (!j) return def;
  if (j->isNumber()) {
    double x = j->number(Check::Positive);
    return Eigen::Vector3d(x, x, x);
  }
  auto n = v.numbers(key, 3);
  for (int k = 0; k < 3; ++k)
    if (!((*n)[static_cast<size_t>(k)] > 0)) (*j)[static_cast<size_t>(k)].fail("must be > 0");
  return Eigen::Vector3d((*n)[0], (*n)[1], (*n)[2]);
}

// the set-point step and its fit to the task axes
void readStep(const JsonView& v, const RobotModel& r, ImpedanceOptions& o) {
  if (auto s = v.get("step")) {
    s->requireObject();
    o.step_m = s->vec3("translation_m", Eigen::Vector3d::Zero());
    if (auto rd = s->numbers("rotation", 3, /*angle_alt=*/true)) o.step_rot_rad = Eigen::Vector3d((*rd)[0], (*rd)[1], (*rd)[2]);
    s->finish();
  }
  if (o.step_m.norm() == 0 && o.step_rot_rad.norm() == 0) v.failKey("step", "give a non-zero translation_m or rotation");
  if (o.step_rot_rad.norm() >= M_PI) v.failKey("step", "a rotation step must be smaller than pi (180 deg)");
  if (o.axes == TaskAxes::XY && o.step_m.z() != 0) v.failKey("step", "a z component with \"axes\": \"xy\"");
  {
    const size_t nt = taskRows(o.axes).size();
    if (r.dof() < nt)
      v.failKey("axes", "the arm has " + std::to_string(r.dof()) + " joints, fewer than the " + std::to_string(nt) + " task axes of \"" +
                            toString(o.axes) + "\"");
  }
  if (o.axes != TaskAxes::All && o.step_rot_rad.norm() > 0) v.failKey("step", "a rotation step needs \"axes\": \"all\"");
}

// the platform admittance of eq. 2 (a planar moving base only)
void readPlatform(const JsonView& v, const RobotModel& r, ImpedanceOptions& o) {
  auto p = v.get("platform");
  if (!p) return;
  p->requireObject();
  if (!r.base.moving()) p->fail("the robot's base is fixed: no platform admittance");
  if (r.base.type != BaseType::DiffDrive && r.base.type != BaseType::Omni && r.base.type != BaseType::PlanarFree)
    p->fail(std::string("a platform admittance needs a diff-drive, omni or planar base, not ") + toString(r.base.type));
  o.platform = true;
  auto three = [&](const char* key, Eigen::Vector3d def) {
    auto n = p->numbers(key, 3);
    if (!n) return def;
    for (size_t k = 0; k < 3; ++k)
      if (!((*n)[k] > 0)) p->child(key)[k].fail("must be > 0");
    return Eigen::Vector3d((*n)[0], (*n)[1], (*n)[2]);
  };
  o.platform_mass_kg_kgm2 = three("mass", o.platform_mass_kg_kgm2);
  o.platform_damping_Ns_per_m_Nms_per_rad = three("damping", o.platform_damping_Ns_per_m_Nms_per_rad);
  p->finish();
}

TermSpace readSpace(const JsonView& b) { return b.choice("space", {"main", "null"}, "null") == "main" ? TermSpace::Main : TermSpace::Null; }

// seed 002 eq. 17: "end_stops": {activation_rad, stiffness_Nm_per_rad, damping_Nms_per_rad, space}
void readEndStops(const JsonView& v, const RobotModel& r, ImpedanceOptions& o) {
  auto b = v.get("end_stops");
  if (!b) return;
  b->requireObject();
  EndStopOptions& e = o.end_stops;
  e.on = true;
  e.activation_rad = b->number("activation_rad", e.activation_rad, Check::Positive);
  e.stiffness_Nm_per_rad = b->number("stiffness_Nm_per_rad", e.stiffness_Nm_per_rad, Check::Positive);
  e.damping_Nms_per_rad = b->number("damping_Nms_per_rad", e.damping_Nms_per_rad, Check::NonNegative);
  e.space = readSpace(*b);
  bool any = false;
  double range = 0;  // the widest two-sided joint range: a larger activation distance covers every joint's whole range
  for (const auto& j : r.joints) {
    any = any || j.limits.lower > -1e8 || j.limits.upper < 1e8;
    if (j.limits.lower > -1e8 && j.limits.upper < 1e8) range = std::max(range, j.limits.upper - j.limits.lower);
  }
  if (!any) b->fail("no joint of robot '" + r.name + "' has limits: the end stops (eq. 17) would never act");
  if (range > 0 && e.activation_rad > range)
    b->failKey("activation_rad",
               "must be <= the widest joint range " + fmtNum(range) + " rad (m if prismatic), got " + fmtNum(e.activation_rad));
  b->finish();
}

// seed 002 eq. 11-13: "singularity_avoidance": {k_s, m_0, space}
void readSingularity(const JsonView& v, ImpedanceOptions& o) {
  auto b = v.get("singularity_avoidance");
  if (!b) return;
  b->requireObject();
  SingularityAvoidanceOptions& sa = o.singularity;
  sa.on = true;
  sa.k_s = b->number("k_s", sa.k_s, Check::Positive);
  sa.m_0 = b->number("m_0", sa.m_0, Check::Positive);
  if (sa.m_0 > kImpedanceMaxM0)
    b->failKey("m_0", "must be <= " + fmtNum(kImpedanceMaxM0) + " (m^rows: far above any arm's m), got " + fmtNum(sa.m_0));
  sa.space = readSpace(*b);
  b->finish();
}

// one end of a point pair: {"link", "xyz"} (a sphere centre on a link) or, when `world` is allowed,
// {"point": [x, y, z]} (a fixed obstacle point, world frame)
void readPairEnd(const JsonView& e, const RobotModel& r, bool world, std::string& link, Eigen::Vector3d& p) {
  e.requireObject();
  if (world && e.has("point")) {
    p = e.vec3("point", Eigen::Vector3d::Zero());
  } else {
    link = e.string("link");
    if (r.linkIndex(link) < 0) e.failKey("link", unknownName("link", link, r.linkNames()));
    p = e.vec3("xyz", Eigen::Vector3d::Zero());
  }
  e.finish();
}

// seed 002 eq. 9-10: "collision_avoidance": {pairs: [{a, b}], radius_m, activation_m, stiffness_N_per_m,
// damping_Ns_per_m, space}
void readCollision(const JsonView& v, const RobotModel& r, ImpedanceOptions& o) {
  auto b = v.get("collision_avoidance");
  if (!b) return;
  b->requireObject();
  CollisionAvoidanceOptions& c = o.collision;
  c.on = true;
  const JsonView pairs = b->at("pairs");
  if (!pairs.isArray() || pairs.size() == 0) pairs.fail("a non-empty list of {\"a\": {link, xyz}, \"b\": {link, xyz} or {point}}");
  for (size_t i = 0; i < pairs.size(); ++i) {
    const JsonView pv = pairs[i];
    pv.requireObject();
    PointPair pp;
    readPairEnd(pv.at("a"), r, false, pp.link_a, pp.p_a);
    readPairEnd(pv.at("b"), r, true, pp.link_b, pp.p_b);
    if (pp.link_a == pp.link_b) pv.failKey("b", "both points are on link '" + pp.link_a + "': their distance never changes");
    pv.finish();
    c.pairs.push_back(pp);
  }
  c.radius_m = b->number("radius_m", c.radius_m, Check::NonNegative);
  c.activation_m = b->number("activation_m", c.activation_m, Check::Positive);
  if (c.activation_m > kImpedanceMaxActivation_m)
    b->failKey("activation_m", "must be <= " + fmtNum(kImpedanceMaxActivation_m) + " m, got " + fmtNum(c.activation_m));
  c.stiffness_N_per_m = b->number("stiffness_N_per_m", c.stiffness_N_per_m, Check::Positive);
  c.damping_Ns_per_m = b->number("damping_Ns_per_m", c.damping_Ns_per_m, Check::NonNegative);
  c.space = b->choice("space", {"main", "null"}, "main") == "main" ? TermSpace::Main : TermSpace::Null;
  b->finish();
}

}  // namespace

const char* toString(TermSpace s) { return s == TermSpace::Main ? "main" : "null"; }

ImpedanceOptions parseImpedanceOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  ImpedanceOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("impedance");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/impedance");
  v.requireObject();
  v.allow({"source", "notes"});
  o.source_file = sc.file;
  readPoint(v, r, o);
  o.axes = readTaskAxes(v, "axes", {TaskAxes::Trans, TaskAxes::All, TaskAxes::XY}, TaskAxes::Trans);
  o.stiffness_trans_N_per_m = readStiffness(v, "stiffness_N_per_m", o.stiffness_trans_N_per_m);
  o.stiffness_rot_Nm_per_rad = readStiffness(v, "stiffness_Nm_per_rad", o.stiffness_rot_Nm_per_rad);
  o.zeta = v.number("damping_ratio", o.zeta, Check::Positive);
  readStep(v, r, o);
  o.duration_s = v.number("duration_s", o.duration_s, Check::Positive);
  o.sample_s = v.number("sample_s", o.sample_s, Check::Positive);
  o.accuracy = v.numberIn("accuracy", o.accuracy, 1e-12, 1e-2);
  o.null_damping_Nms_per_rad = v.number("null_space_damping_Nms_per_rad", o.null_damping_Nms_per_rad, Check::NonNegative);
  readPlatform(v, r, o);
  readEndStops(v, r, o);
  readSingularity(v, o);
  readCollision(v, r, o);
  {
    const double samples = o.duration_s / o.sample_s;     // a double: it can exceed every integer type
    if (!(samples <= kImpedanceMaxSamples * (1 + 1e-9)))  // slack: 200 s / 0.002 s rounds above 1e5
      v.failKey("sample_s",
                "duration_s / sample_s = " + fmtNum(samples) + " samples, more than the " + fmtNum(kImpedanceMaxSamples) + " allowed");
  }
  if (!(o.sample_s < o.duration_s)) v.failKey("sample_s", "must be smaller than duration_s");
  v.finish();
  return o;
}

}  // namespace hstool
