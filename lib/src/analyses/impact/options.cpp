// Reading and validating the scenario's "impact" block (docs/formats.md, "impact"; errors name the
// scenario file and /impact/...). One reader per part of the block, in the block's order.
#include <algorithm>
#include <cmath>
#include <optional>

#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/iso15066.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"
#include "impact_internal.hpp"

namespace hstool {

namespace {

using impact_detail::findHybridAtOrProximal;
using impact_detail::inSubtree;

/// "contact": the link, the point (distance along the link or xyz in its frame) and the normal
/// (link frame, world, or by default perpendicular to the link in its joint's plane of motion).
const Link& readContact(const JsonView& v, const RobotModel& r, ImpactOptions& o) {
  JsonView c = v.at("contact");
  c.requireObject();
  o.link = c.string("link");
  int li = r.linkIndex(o.link);
  if (li < 0) c.failKey("link", unknownName("link", o.link, r.linkNames()));
  const Link& link = r.links[static_cast<size_t>(li)];
  bool has_d = c.has("distance"), has_xyz = c.has("xyz");
  if (has_d == has_xyz)
    c.fail("give the contact point as \"distance\" (m along the link from its joint) or \"xyz\" (link frame), one of them");
  if (has_d) {
    o.distance_m = c.number("distance", Check::NonNegative);
    double L = link.shape.extentX();
    if (L <= 0) c.failKey("distance", "link '" + o.link + "' has no shape with a length; give the point as \"xyz\"");
    if (o.distance_m > L + 1e-12)
      c.failKey("distance", "the contact point is beyond the link: " + fmtNum(o.distance_m) + " m > length " + fmtNum(L) + " m");
    o.point_link = Eigen::Vector3d(o.distance_m, 0, 0);
  } else {
    o.point_link = *c.vec3("xyz");
  }
  const Joint& jc = r.joints[static_cast<size_t>(r.jointOfChild(o.link))];
  if (c.has("normal") && c.has("normal_world")) c.failKey("normal_world", "give \"normal\" (link frame) or \"normal_world\", not both");
  if (auto nw = c.vec3("normal_world")) {
    double nn = nw->norm();
    if (std::abs(nn - 1) > 1e-6) c.failKey("normal_world", "must be a unit vector (norm " + fmtNum(nn) + ")");
    o.normal_world = *nw / nn;
  } else if (auto n = c.vec3("normal")) {
    double nn = n->norm();
    if (std::abs(nn - 1) > 1e-6) c.failKey("normal", "must be a unit vector (norm " + fmtNum(nn) + ")");
    o.normal_link = *n / nn;
  } else {
    // Default: perpendicular to the link (its x axis) in the plane of motion of its joint.
    Eigen::Vector3d axis_link = jc.post.R.transpose() * jc.axis;
    Eigen::Vector3d n0 = axis_link.cross(Eigen::Vector3d::UnitX());
    if (n0.norm() < 1e-9) c.fail("the link's x axis is parallel to its joint axis: give \"normal\" (link frame)");
    o.normal_link = n0.normalized();
  }
  c.finish();
  return link;
}

/// "human" (mass, speed, optional ISO/TS 15066 body region, area and contact area) or "barrier";
/// returns the body region (nullptr: none).
const BodyRegion* readOtherParty(const JsonView& v, ImpactOptions& o) {
  bool has_h = v.has("human"), has_b = v.has("barrier");
  if (has_h == has_b) v.fail("give either \"human\": {mass, speed} or \"barrier\": {} (one of them)");
  const BodyRegion* region = nullptr;
  if (has_h) {
    JsonView h = v.at("human");
    h.requireObject();
    if (auto rg = h.get("region")) {
      std::string id = rg->string();
      region = findBodyRegion(id);
      if (!region) rg->fail(unknownName("body region", id, bodyRegionIds()));
      o.body_region = region->id;
    }
    o.human_mass_kg = region ? h.number("mass", region->m_H_kg, Check::Positive) : h.number("mass", Check::Positive);
    o.human_speed_m_per_s = h.number("speed", Check::Positive);
    if (auto ar = h.get("area")) {
      if (!region) ar->fail("a specific area needs a \"region\"");
      std::string an = ar->string();
      const BodyArea* area = region->findArea(an);
      if (!area) {
        std::vector<std::string> names;
        for (const auto& x : region->areas) names.push_back(x.name);
        ar->fail(unknownName("area of '" + region->id + "'", an, names));
      }
      o.body_area = area->name;
    }
    if (auto ca = h.get("contact_area_cm2")) o.contact_area_cm2 = ca->number(Check::Positive);
    h.finish();
  } else {
    JsonView b = v.at("barrier");
    b.requireObject();
    b.finish();
    o.barrier = true;
  }
  return region;
}

/// The bottoming kink (issue 17): the cover is solid once its own compression reaches the usable
/// compression t_c, at delta_b = t_c without a body in series and t_c k_c / k_s with one (the series
/// spring force k_s delta equals k_c t_c there, as in speed-limit's F_b = k_c t). Past it the law goes
/// on with the body's stiffness added: "bottom_stiffness", else the body stiffness in series (given or
/// the region's K), else the hard default (the largest K of ISO/TS 15066 Table A.2).
void readBottoming(const JsonView& v, const BodyRegion* region, ImpactOptions& o) {
  const bool series = o.law.type == ContactLawType::KelvinVoigt && o.body_stiffness_N_per_m > 0;
  o.law.bottom_compression = series ? o.usable_compression_m * o.cover_stiffness_N_per_m / o.law.stiffness : o.usable_compression_m;
  if (v.has("bottom_stiffness")) {
    o.bottom_stiffness_N_per_m = v.number("bottom_stiffness", Check::Positive);
    o.bottom_stiffness_source = "bottom_stiffness";
  } else if (o.body_stiffness_N_per_m > 0) {
    o.bottom_stiffness_N_per_m = o.body_stiffness_N_per_m;
    o.bottom_stiffness_source = region && !v.has("body_stiffness") ? "iso15066:" + region->id + " (Table A.2 K)" : "body_stiffness";
  } else {
    o.bottom_stiffness_N_per_m = hardBodyStiffnessNperM();
    o.bottom_stiffness_source = "default: the largest K of ISO/TS 15066 Table A.2 (skull/forehead)";
    o.bottom_stiffness_is_default = true;
  }
  o.law.bottom_stiffness = o.bottom_stiffness_N_per_m;
}

/// "cover" (overrides of the robot file's cover), "body_stiffness" (in series, seed 000 eq. 5) and
/// the contact "law" with its parameters.
void readCoverAndLaw(const JsonView& v, const Link& link, const BodyRegion* region, ImpactOptions& o) {
  std::optional<Cover> cover = link.cover;
  if (auto cv = v.get("cover")) {
    cv->requireObject();
    Cover cc = cover.value_or(Cover{});
    cc.thickness = cv->number("thickness", cover ? cover->thickness : 0.0, Check::Positive);
    cc.stiffness = cv->number("stiffness", cover ? cover->stiffness : 0.0, Check::Positive);
    cc.damping = cv->number("damping", cover ? cover->damping : 0.0, Check::NonNegative);
    if (!(cc.thickness > 0 && cc.stiffness > 0)) cv->fail("link '" + o.link + "' has no cover: give thickness (m) and stiffness (N/m)");
    o.usable_compression_m = cv->number("usable_compression", cc.thickness, Check::Positive);
    o.usable_compression_given = cv->has("usable_compression");
    if (o.usable_compression_m > cc.thickness)
      cv->failKey("usable_compression",
                  "must not exceed the cover's thickness " + fmtNum(cc.thickness) + " m (got " + fmtNum(o.usable_compression_m) + " m)");
    cv->finish();
    cover = cc;
  }
  if (!cover) v.failKey("cover", "link '" + o.link + "' has no cover in the robot file; give \"cover\": {thickness, stiffness, damping}");
  o.cover_thickness_m = cover->thickness;
  if (!(o.usable_compression_m > 0)) o.usable_compression_m = cover->thickness;
  o.cover_stiffness_N_per_m = cover->stiffness;
  o.body_stiffness_N_per_m = v.number("body_stiffness", region ? region->kNperM() : 0.0, Check::NonNegative);
  std::string law = v.choice("law", {"kelvin-voigt", "hunt-crossley"}, "kelvin-voigt");
  if (law == "kelvin-voigt") {
    o.law.type = ContactLawType::KelvinVoigt;
    o.law.stiffness = seriesStiffness(cover->stiffness, o.body_stiffness_N_per_m);
    o.law.damping = cover->damping;
    for (const char* k : {"exponent", "hc_stiffness", "hc_damping"})
      if (v.has(k)) v.failKey(k, "only for \"law\": \"hunt-crossley\"");
  } else {
    o.law.type = ContactLawType::HuntCrossley;
    o.law.exponent = v.numberIn("exponent", 1.5, 1.0, 3.0);
    o.law.stiffness = v.number("hc_stiffness", Check::Positive);
    o.law.hc_damping = v.number("hc_damping", Check::NonNegative);
    if (v.has("body_stiffness") || region)
      v.failKey(region ? "human" : "body_stiffness",
                "a series body stiffness (given, or from a body region) is defined for the linear (kelvin-voigt) law only");
    o.body_stiffness_N_per_m = 0;
  }
  readBottoming(v, region, o);
}

/// "strategy" and "release_joint" (the hybrid joint at or proximal to the contact link; seed 000
/// sec. 2.2) and "detection_delay".
void readStrategy(const JsonView& v, const RobotModel& r, ImpactOptions& o) {
  int jci = r.jointOfChild(o.link);
  int hyb = findHybridAtOrProximal(r, jci);
  std::string strat = v.choice("strategy", {"hybrid", "instant", "rigid"}, hyb >= 0 ? "hybrid" : "rigid");
  o.strategy = strat == "hybrid" ? ImpactStrategy::Hybrid : strat == "instant" ? ImpactStrategy::Instant : ImpactStrategy::Rigid;
  if (auto rj = v.get("release_joint")) {
    std::string name = rj->string();
    int k = r.jointIndex(name);
    if (k < 0) rj->fail(unknownName("joint", name, r.jointNames()));
    if (!inSubtree(r, k, jci)) rj->fail("joint '" + name + "' is not at or proximal to the contact link '" + o.link + "'");
    if (r.joints[static_cast<size_t>(k)].mode != JointMode::Hybrid)
      rj->fail("joint '" + name + "' is not a hybrid joint (it has no clutch)");
    if (o.strategy == ImpactStrategy::Rigid) rj->fail("a release joint needs strategy hybrid or instant");
    hyb = k;
  }
  if (o.strategy != ImpactStrategy::Rigid) {
    if (hyb < 0) v.failKey("strategy", "no hybrid joint at or proximal to link '" + o.link + "' to release; use \"rigid\"");
    o.release_joint = hyb;
  }
  o.detection_delay_s = v.number("detection_delay", 0.0, Check::NonNegative);
}

/// "base" (braked, driven or free) against the scenario's base velocity, "gravity_compensation".
void readBase(const JsonView& v, const Scenario& sc, ImpactOptions& o) {
  const RobotModel& r = sc.robot;
  std::string bm = v.choice("base", {"braked", "driven", "free"}, "braked");
  o.base_mode = bm == "braked" ? BaseMode::Braked : bm == "driven" ? BaseMode::Driven : BaseMode::Free;
  if (!r.base.moving() && o.base_mode != BaseMode::Braked) v.failKey("base", "the robot's base is fixed");
  if (o.base_mode == BaseMode::Braked && (sc.state.base_vx != 0 || sc.state.base_vy != 0 || sc.state.base_wz != 0))
    v.failKey("base", "the scenario gives the base a velocity, which a braked base would stop at touch: use \"driven\" or \"free\"");
  if (r.base.type == BaseType::DiffDrive && o.base_mode != BaseMode::Braked) {
    // seed 000 eq. 6-7, seed 003 eq. 2: the wheels roll along the heading, never along the axle
    const double vlat = -sc.state.base_vx * std::sin(sc.state.base_yaw) + sc.state.base_vy * std::cos(sc.state.base_yaw);
    if (std::abs(vlat) > 1e-9)
      throw InputError(sc.file, "/base",
                       "the diff-drive base's velocity has a sideways component of " + fmtNum(vlat) +
                           " m/s (along its wheel axle): a differential-drive base cannot slide; give vx, vy along the heading (yaw)");
  }
  o.gravity_compensation = v.boolean("gravity_compensation", true);
  // issue 17: a held joint with a drive either stays locked by its servo (the upper bound) or is
  // backdriven through its gearbox, moving with its links plus the drive's reflected inertia
  o.held_backdriven = v.choice("held_joints", {"locked", "backdriven"}, "locked") == "backdriven";
}

/// "force_limit": a number, "seed000-pain", or "iso15066:<region>"; a body region gives its own by
/// default (ISO/TS 15066 Table A.2); the pressure limit of the contact area.
void readForceLimit(const JsonView& v, const BodyRegion* region, ImpactOptions& o) {
  if (auto fl = v.get("force_limit")) {
    // against a barrier the contact is quasi-static (clamping): a region without a transient limit
    // (skull/forehead, face) is accepted there, its F_QS holding the whole contact
    ForceLimit f = parseForceLimit(*fl, o.barrier);
    o.force_limit_N = f.value_N;
    o.force_limit_source = f.source;
    if (o.barrier && f.region) o.quasi_static_limit_N = f.region->f_qs_N;  // ISO/TS 15066 Table A.2
    o.quasi_static_only = f.quasi_static_only;
  } else if (region) {
    if (region->transientPermitted()) {
      o.force_limit_N = *region->f_transient_N;
      o.force_limit_source = "iso15066:" + region->id;
    } else {
      o.contact_not_permitted = true;
      o.force_limit_N = 0;
      o.force_limit_source = "iso15066:" + region->id + " (no transient contact permitted)";
    }
  }
  if (o.contact_area_cm2 > 0) {
    if (!region) v.failKey("human", "contact_area_cm2 needs a body \"region\" for its pressure limit");
    const BodyArea& area = o.body_area.empty() ? region->weakestArea() : *region->findArea(o.body_area);
    o.body_area = area.name;
    if (auto pt = region->pTransient(area)) o.pressure_limit_N_per_cm2 = *pt;
  }
}

/// The integration settings: duration, settle_time, accuracy, max_step, integrator.
void readIntegration(const JsonView& v, const Scenario& sc, ImpactOptions& o) {
  o.duration_s = v.number("duration", 3.0, Check::Positive);
  o.settle_time_s = v.number("settle_time", 0.1, Check::NonNegative);
  o.accuracy = v.numberIn("accuracy", 1e-7, 1e-14, 1e-2);
  o.max_step_s = v.number("max_step", 0.0, Check::NonNegative);
  o.integrator = v.choice("integrator", {"auto", "simbody", "reduced"}, "auto");
  o.source_file = sc.file;
  if (o.max_step_s != 0 && o.max_step_s < 1e-7)
    v.failKey("max_step", "must be 0 (automatic) or >= 1e-7 s (got " + fmtNum(o.max_step_s) + ")");
}

}  // namespace

double hardBodyStiffnessNperM() {
  double k = 0;
  for (const std::string& id : bodyRegionIds()) k = std::max(k, findBodyRegion(id)->kNperM());
  return k;
}

ImpactOptions parseImpactOptions(const Scenario& sc) {
  auto it = sc.blocks.find("impact");
  if (it == sc.blocks.end()) throw InputError(sc.file, "/impact", "the scenario has no \"impact\" block (see man hs-tool-impact)");
  return parseImpactOptions(sc, it->second);
}

ImpactOptions parseImpactOptions(const Scenario& sc, const Json& block) {
  JsonView v(block, sc.file, "/impact");
  v.requireObject();
  ImpactOptions o;
  const Link& link = readContact(v, sc.robot, o);
  const BodyRegion* region = readOtherParty(v, o);
  readCoverAndLaw(v, link, region, o);
  readStrategy(v, sc.robot, o);
  readBase(v, sc, o);
  readForceLimit(v, region, o);
  readIntegration(v, sc, o);
  v.allow({"description"});
  v.finish();
  return o;
}

}  // namespace hstool
