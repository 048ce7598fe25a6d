// cover-thickness: the "cover_thickness" block, and the grid of simulated hits it asks for, each an
// impact block validated by the impact parser (so its errors name the file and path as impact's do).
#include <cmath>
#include <cstdio>
#include <limits>

#include "cover_internal.hpp"
#include "hstool/core/error.hpp"
#include "hstool/geometry/geometry.hpp"

namespace hstool {

namespace {

/// A list of numbers, or {"from", "to", "step"} (inclusive).
std::vector<double> readValues(const JsonView& v, Check c) {
  std::vector<double> out;
  if (v.isObject()) {
    double from = v.number("from", c), to = v.number("to", c), step = v.number("step", Check::Positive);
    v.finish();
    if (to < from) v.fail("empty range: to (" + fmtNum(to) + ") < from (" + fmtNum(from) + ")");
    long n = static_cast<long>(std::floor((to - from) / step + 1e-9)) + 1;
    if (n > 100000) v.fail("more than 100000 values");
    for (long i = 0; i < n; ++i) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.12g", from + static_cast<double>(i) * step);
      out.push_back(std::strtod(buf, nullptr));
    }
    return out;
  }
  size_t n = v.size();
  if (n == 0) v.fail("empty list: give at least one value");
  for (size_t i = 0; i < n; ++i) out.push_back(v[i].number(c));
  return out;
}

/// The impact block of one hit: the template with the link, distance, speed, mass and strategy of
/// the grid point; a normal, a strategy and a release joint kept only on the template's own link.
Json hitBlock(const Json& tmpl, const ImpactOptions& tio, const std::string& link, double d, double v, const std::string& st, double m) {
  Json blk = tmpl;
  Json contact = {{"link", link}, {"distance", d}};
  const bool same_link = tio.link == link;
  if (same_link && tmpl["contact"].contains("normal")) contact["normal"] = tmpl["contact"]["normal"];
  blk["contact"] = contact;
  blk["human"]["speed"] = v;
  if (m > 0) blk["human"]["mass"] = m;
  if (!st.empty())
    blk["strategy"] = st;
  else if (tmpl.contains("strategy") && !same_link)
    blk.erase("strategy");  // automatic per link
  if (blk.contains("release_joint") && !same_link) blk.erase("release_joint");
  return blk;
}

/// The contact points along a link: the given distances, or 1/4, 1/2, 3/4 and 1 of its length.
std::vector<double> hitDistances(const Scenario& sc, const CoverThicknessOptions& o, const Link& L) {
  if (!o.distances.empty()) return o.distances;
  const double len = L.shape.extentX();
  if (len <= 0) throw InputError(sc.file, "/cover_thickness/distances", "link '" + L.name + "' has no length: give \"distances\"");
  return {0.25 * len, 0.5 * len, 0.75 * len, len};
}

}  // namespace

std::vector<CoverHit> hitGrid(const Scenario& sc, const CoverThicknessOptions& o) {
  const RobotModel& robot = sc.robot;
  const Json& tmpl = sc.blocks.at("impact");
  const ImpactOptions tio = parseImpactOptions(sc);  // validates the template (file and path in its errors)
  if (tio.barrier)
    throw InputError(sc.file, "/impact", "cover-thickness sizes covers against a person: the impact block needs \"human\", not a barrier");
  std::vector<CoverHit> all;
  for (size_t li = 0; li < o.links.size(); ++li) {
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(o.links[li]))];
    const std::vector<double> ds = hitDistances(sc, o, L);
    const std::vector<std::string> strategies = o.strategies.empty() ? std::vector<std::string>{""} : o.strategies;
    const std::vector<double> masses = o.masses.empty() ? std::vector<double>{-1} : o.masses;
    for (double v : o.speeds)
      for (double d : ds)
        for (const auto& st : strategies)
          for (double m : masses) {
            Scenario hs = sc;
            hs.blocks["impact"] = hitBlock(tmpl, tio, L.name, d, v, st, m);
            CoverHit h;
            h.link = li;
            h.io = parseImpactOptions(hs);
            // the compression the foam needs, as if thick enough: the cover being sized must not bottom
            // out (its bottoming would cap the compression by the body's stiffness and undersize it)
            h.io.law.bottom_compression = std::numeric_limits<double>::infinity();
            h.c.speed = v;
            h.c.distance = d;
            h.c.mass = h.io.human_mass_kg;
            h.c.strategy = toString(h.io.strategy);
            all.push_back(std::move(h));
          }
  }
  return all;
}

CoverThicknessOptions parseCoverThicknessOptions(const Scenario& sc, int jobs) {
  const RobotModel& r = sc.robot;
  if (!sc.blocks.count("impact"))
    throw InputError(sc.file, "/impact", "cover-thickness simulates the scenario's \"impact\" block: it is missing");
  const Json& imp = sc.blocks.at("impact");
  Json empty = Json::object();
  auto it = sc.blocks.find("cover_thickness");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/cover_thickness");
  v.requireObject();
  CoverThicknessOptions o;
  if (auto ls = v.get("links")) {
    if (ls->size() == 0) ls->fail("give at least one link");
    for (size_t i = 0; i < ls->size(); ++i) {
      std::string n = (*ls)[i].string();
      int li = r.linkIndex(n);
      if (li < 0) (*ls)[i].fail(unknownName("link", n, r.linkNames()));
      if (!r.links[static_cast<size_t>(li)].cover) (*ls)[i].fail("link '" + n + "' has no cover to size (give it one in the robot file)");
      o.links.push_back(n);
    }
  } else {
    for (const auto& l : r.links)
      if (l.cover) o.links.push_back(l.name);
    if (o.links.empty()) v.fail("the robot has no covered link");
  }
  if (auto s = v.get("speeds"))
    o.speeds = readValues(*s, Check::Positive);
  else if (imp.contains("human") && imp["human"].contains("speed") && imp["human"]["speed"].is_number())
    o.speeds = {imp["human"]["speed"].get<double>()};
  else
    v.failKey("speeds", "required: the impact block has no human speed");
  if (auto d = v.get("distances")) o.distances = readValues(*d, Check::NonNegative);
  if (auto s = v.get("strategies")) {
    if (s->size() == 0) s->fail("empty list: give at least one strategy");
    for (size_t i = 0; i < s->size(); ++i) {
      std::string st = (*s)[i].string();
      if (st != "hybrid" && st != "instant" && st != "rigid")
        (*s)[i].fail("unknown strategy '" + st + "'; expected hybrid, instant or rigid");
      o.strategies.push_back(st);
    }
  }
  if (auto m = v.get("masses")) o.masses = readValues(*m, Check::Positive);
  o.stop_time_s = v.number("stop_time", 0.0, Check::NonNegative);
  if (auto ur = v.get("usable_ratio")) {
    o.usable_ratio = ur->number();
    if (!(o.usable_ratio > 0 && o.usable_ratio <= 1)) ur->fail("must be in (0, 1] (got " + fmtNum(o.usable_ratio) + ")");
  }
  o.margin_m = v.number("margin", 0.0, Check::NonNegative);
  o.clearance = v.boolean("clearance", true);
  bool has_c = v.has("configurations"), has_cd = v.has("configurations_deg");
  if (has_c && has_cd) v.failKey("configurations_deg", "give either 'configurations' or 'configurations_deg'");
  if (has_c || has_cd) {
    JsonView cs = v.at(has_c ? "configurations" : "configurations_deg");
    if (cs.size() == 0) cs.fail("empty list");
    for (size_t i = 0; i < cs.size(); ++i) {
      JsonView q = cs[i];
      if (q.size() != r.dof()) q.fail("expected " + std::to_string(r.dof()) + " joint values, got " + std::to_string(q.size()));
      Eigen::VectorXd qv(static_cast<Eigen::Index>(r.dof()));
      for (size_t j = 0; j < r.dof(); ++j) {
        double x = has_cd && r.joints[j].type == JointType::Revolute ? q[j].degrees() : q[j].number();
        qv[static_cast<Eigen::Index>(j)] = x;
      }
      o.configurations.push_back(qv);
    }
  } else {
    o.configurations.push_back(sc.state.q);
  }
  if (o.clearance)
    for (const auto& l : r.links)
      if (l.cover && !shapeCore(l.shape))
        v.failKey("clearance",
                  "link '" + l.name + "' has a cover but no shape to check clearance with; give it a shape or set \"clearance\": false");
  v.allow({"description"});
  v.finish();
  o.jobs = jobs;
  o.hits = hitGrid(sc, o);
  return o;
}

}  // namespace hstool
