// The scenario's "assess" block (docs/formats.md, "The assess block").
#include <algorithm>
#include <cmath>

#include "hstool/analyses/assess.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {

constexpr double kMaxLength = 1000;  // m, as every length (docs/formats.md, "Ranges")

/// A region id that permits transient contact (skull/forehead and face do not: ISO/TS 15066 A.3.2).
const BodyRegion* permittedRegion(const JsonView& v) {
  const std::string id = v.string();
  const BodyRegion* b = findBodyRegion(id);
  if (!b) v.fail(unknownName("body region", id, bodyRegionIds()));
  if (!b->transientPermitted())
    v.fail("no transient contact is permitted on the " + b->name +
           " (ISO/TS 15066 Table A.2: no transient limit): a robot must not be able to meet it; leave it out");
  return b;
}

std::vector<const BodyRegion*> regionList(const JsonView& v) {
  if (!v.isArray()) v.fail("expected a list of body region ids");
  if (v.size() == 0) v.fail("give at least one body region");
  std::vector<const BodyRegion*> out;
  for (size_t i = 0; i < v.size(); ++i) {
    const BodyRegion* b = permittedRegion(v[i]);
    if (std::find(out.begin(), out.end(), b) != out.end()) v[i].fail("region '" + b->id + "' is listed twice");
    out.push_back(b);
  }
  return out;
}

void requireLink(const JsonView& v, const std::string& name, const RobotModel& r) {
  if (r.linkIndex(name) < 0) v.failKey(name, unknownName("link", name, r.linkNames()));
}

double length(const JsonView& v, const std::string& key) {
  const double x = v.number(key, Check::Positive);
  if (x > kMaxLength) v.failKey(key, "must be at most 1000 m (got " + fmtNum(x) + ")");
  return x;
}

/// A contact shape: the shape keys of docs/formats.md "Shapes" plus "xyz"/"rpy" (its origin in the link
/// frame). Geometry only: it adds candidate points, not mass.
Shape contactShape(const JsonView& v) {
  v.requireObject();
  Shape s;
  const std::string t = v.choice("type", {"rod", "cylinder", "box", "sphere"});
  if (t == "rod" || t == "cylinder") {
    s.type = t == "rod" ? ShapeType::Rod : ShapeType::Cylinder;
    s.length = length(v, "length");
    if (t == "cylinder") s.radius = v.has("diameter") ? length(v, "diameter") / 2 : length(v, "radius");
  } else if (t == "box") {
    s.type = ShapeType::Box;
    auto sz = v.numbers("size", 3);
    if (!sz) v.failKey("size", "required key is missing (edge lengths [x, y, z] in m)");
    for (size_t i = 0; i < 3; ++i)
      if (!((*sz)[i] > 0) || (*sz)[i] > kMaxLength)
        v.child("size")[i].fail("must be > 0 and at most 1000 m (got " + fmtNum((*sz)[i]) + ")");
    s.size = Eigen::Vector3d((*sz)[0], (*sz)[1], (*sz)[2]);
  } else {
    s.type = ShapeType::Sphere;
    s.radius = length(v, "radius");
  }
  const Eigen::Vector3d xyz = v.vec3("xyz", Eigen::Vector3d::Zero());
  if (xyz.cwiseAbs().maxCoeff() > kMaxLength) v.failKey("xyz", "must be at most 1000 m in magnitude");
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (auto a = v.numbers("rpy", 3, true)) rpy = Eigen::Vector3d((*a)[0], (*a)[1], (*a)[2]);
  s.origin = Transform::fromXyzRpy(xyz, rpy);
  v.allow({"source", "name", "cover"});
  v.finish();
  return s;
}

void readRegions(const JsonView& v, const RobotModel& r, AssessOptions& o) {
  std::vector<const BodyRegion*> def;
  std::map<std::string, std::vector<const BodyRegion*>> per_link;
  auto rg = v.get("regions");
  if (!rg) {
    for (const auto& b : isoBodyRegions())
      if (b.transientPermitted()) def.push_back(&b);
  } else if (rg->isArray()) {
    def = regionList(*rg);
  } else if (rg->isObject()) {
    if (rg->raw().empty()) rg->fail("give a list of regions for \"*\" (every link) or for links by name");
    for (auto it = rg->raw().begin(); it != rg->raw().end(); ++it) {
      const std::string key = it.key();
      rg->has(key);
      if (key == "*")
        def = regionList(rg->child(key));
      else {
        requireLink(*rg, key, r);
        per_link[key] = regionList(rg->child(key));
      }
    }
    if (def.empty() && per_link.size() < r.links.size())
      rg->fail("give \"*\" (the regions of every link not listed) or a list for every link");
  } else {
    rg->fail("expected a list of body region ids, or an object of lists by link name (\"*\": every other link)");
  }
  // the union in the standard's order; each link's list as indices into it
  for (const auto& b : isoBodyRegions()) {
    bool used = std::find(def.begin(), def.end(), &b) != def.end() && per_link.size() < r.links.size();
    for (const auto& [link, list] : per_link) used = used || std::find(list.begin(), list.end(), &b) != list.end();
    if (used) o.regions.push_back(&b);
  }
  for (const auto& l : r.links) {
    const auto it = per_link.find(l.name);
    std::vector<int>& idx = o.link_regions[l.name];
    for (const BodyRegion* b : it == per_link.end() ? def : it->second)
      idx.push_back(static_cast<int>(std::find(o.regions.begin(), o.regions.end(), b) - o.regions.begin()));
    std::sort(idx.begin(), idx.end());
  }
}

std::vector<std::string> nameList(const JsonView& v, const std::string& key) {
  std::vector<std::string> out;
  if (auto a = v.get(key)) {
    if (!a->isArray()) a->fail("expected a list of names");
    for (size_t i = 0; i < a->size(); ++i) out.push_back((*a)[i].string());
  }
  return out;
}

void readLinkMaps(const JsonView& v, const RobotModel& r, AssessOptions& o) {
  if (auto n = v.get("normal_world")) {
    n->requireObject();
    for (auto it = n->raw().begin(); it != n->raw().end(); ++it) {
      requireLink(*n, it.key(), r);
      const Eigen::Vector3d u = *n->vec3(it.key());
      const double nn = u.norm();
      if (std::abs(nn - 1) > 1e-6) n->failKey(it.key(), "must be a unit vector (norm " + fmtNum(nn) + ")");
      o.normal_world[it.key()] = u / nn;
    }
  }
  if (auto cs = v.get("contact_shapes")) {
    cs->requireObject();
    for (auto it = cs->raw().begin(); it != cs->raw().end(); ++it) {
      requireLink(*cs, it.key(), r);
      JsonView list = cs->at(it.key());
      if (!list.isArray()) list.fail("expected a list of shapes");
      for (size_t i = 0; i < list.size(); ++i) {
        const bool covered = list[i].has("cover") && list[i].boolean("cover", false);
        if (covered && !r.links[static_cast<size_t>(r.linkIndex(it.key()))].cover)
          list[i].failKey("cover", "link '" + it.key() + "' has no cover");
        o.contact_shapes[it.key()].push_back(contactShape(list[i]));
        o.contact_shape_covered[it.key()].push_back(covered);
      }
    }
  }
  o.exclude_links = nameList(v, "exclude_links");
  for (size_t i = 0; i < o.exclude_links.size(); ++i)
    if (r.linkIndex(o.exclude_links[i]) < 0) v.child("exclude_links")[i].fail(unknownName("link", o.exclude_links[i], r.linkNames()));
  o.exclude_points = nameList(v, "exclude_points");  // checked against the generated names (contactPoints)
}

}  // namespace

AssessOptions parseAssessOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  AssessOptions o;
  o.file = sc.file;
  Json empty = Json::object();
  auto it = sc.blocks.find("assess");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/assess");
  v.requireObject();
  o.spacing_m = v.number("spacing_m", 0.05, Check::Positive);
  if (o.spacing_m > kMaxLength) v.failKey("spacing_m", "must be at most 1000 m (got " + fmtNum(o.spacing_m) + ")");
  readRegions(v, r, o);
  readLinkMaps(v, r, o);
  if (v.has("contact_area_cm2")) o.contact_area_cm2 = v.number("contact_area_cm2", Check::Positive);
  if (auto lk = v.get("locked")) {
    if (!lk->isArray()) lk->fail("expected a list of joint names");
    for (size_t i = 0; i < lk->size(); ++i) {
      const std::string n = (*lk)[i].string();
      const int j = r.jointIndex(n);
      if (j < 0) (*lk)[i].fail(unknownName("joint", n, r.jointNames()));
      o.locked_joints.push_back(j);
    }
  }
  o.base_free = v.boolean("base_free", false);
  if (o.base_free && !r.base.moving()) v.failKey("base_free", "the robot's base is fixed");
  o.tool_point = v.boolean("tool", true);
  if (o.tool_point && v.has("tool") && !r.tool) v.failKey("tool", "the robot has no tool point");
  o.tool_point = o.tool_point && r.tool.has_value();
  o.tool_covered = v.boolean("tool_cover", false);
  if (o.tool_covered && o.tool_point && !r.links[static_cast<size_t>(r.linkIndex(r.tool->link))].cover)
    v.failKey("tool_cover", "the tool's link '" + r.tool->link + "' has no cover");
  o.payload_point = v.boolean("payload", true);
  if (o.payload_point && v.has("payload") && !r.payload) v.failKey("payload", "the scenario has no payload");
  o.payload_point = o.payload_point && r.payload.has_value();
  v.finish();
  return o;
}

}  // namespace hstool
