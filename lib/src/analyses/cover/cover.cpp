#include "hstool/analyses/cover.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "hstool/core/error.hpp"
#include "hstool/analyses/contact.hpp"
#include "hstool/geometry/geometry.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/multibody/multibody.hpp"
#include "hstool/io/sweep.hpp"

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

}  // namespace

CoverThicknessOptions parseCoverThicknessOptions(const Scenario& sc) {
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
  if (auto s = v.get("speeds")) o.speeds = readValues(*s, Check::Positive);
  else if (imp.contains("human") && imp["human"].contains("speed") && imp["human"]["speed"].is_number())
    o.speeds = {imp["human"]["speed"].get<double>()};
  else v.failKey("speeds", "required: the impact block has no human speed");
  if (auto d = v.get("distances")) o.distances = readValues(*d, Check::NonNegative);
  if (auto s = v.get("strategies")) {
    if (s->size() == 0) s->fail("empty list: give at least one strategy");
    for (size_t i = 0; i < s->size(); ++i) {
      std::string st = (*s)[i].string();
      if (st != "hybrid" && st != "instant" && st != "rigid") (*s)[i].fail("unknown strategy '" + st + "'; expected hybrid, instant or rigid");
      o.strategies.push_back(st);
    }
  }
  if (auto m = v.get("masses")) o.masses = readValues(*m, Check::Positive);
  o.stop_time = v.number("stop_time", 0.0, Check::NonNegative);
  if (auto ur = v.get("usable_ratio")) {
    o.usable_ratio = ur->number();
    if (!(o.usable_ratio > 0 && o.usable_ratio <= 1)) ur->fail("must be in (0, 1] (got " + fmtNum(o.usable_ratio) + ")");
  }
  o.margin = v.number("margin", 0.0, Check::NonNegative);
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
        v.failKey("clearance", "link '" + l.name + "' has a cover but no shape to check clearance with; give it a shape or set \"clearance\": false");
  v.allow({"description"});
  v.finish();
  return o;
}

CoverThicknessResult analyseCoverThickness(const Scenario& sc, const CoverThicknessOptions& o, int jobs) {
  const RobotModel& robot = sc.robot;
  CoverThicknessResult res;
  res.usable_ratio = o.usable_ratio;
  res.margin = o.margin;
  const Json& tmpl = sc.blocks.at("impact");
  const ImpactOptions tio = parseImpactOptions(sc);  // validates the template (file and path in its errors)
  if (tio.barrier) throw InputError(sc.file, "/impact", "cover-thickness sizes covers against a person: the impact block needs \"human\", not a barrier");

  // The grid of hits per link, built as impact blocks and validated by the impact parser.
  struct Job {
    size_t link;
    CoverCase c;
    Scenario sc;
    ImpactOptions io;
  };
  std::vector<Job> all;
  for (size_t li = 0; li < o.links.size(); ++li) {
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(o.links[li]))];
    std::vector<double> ds = o.distances;
    if (ds.empty()) {
      double len = L.shape.extentX();
      if (len <= 0) throw InputError(sc.file, "/cover_thickness/distances", "link '" + L.name + "' has no length: give \"distances\"");
      ds = {0.25 * len, 0.5 * len, 0.75 * len, len};
    }
    std::vector<std::string> strategies = o.strategies.empty() ? std::vector<std::string>{""} : o.strategies;
    std::vector<double> masses = o.masses.empty() ? std::vector<double>{-1} : o.masses;
    for (double v : o.speeds)
      for (double d : ds)
        for (const auto& st : strategies)
          for (double m : masses) {
            Job j;
            j.link = li;
            j.sc = sc;
            Json blk = tmpl;
            Json contact = {{"link", L.name}, {"distance", d}};
            const bool same_link = tio.link == L.name;
            if (same_link && tmpl["contact"].contains("normal")) contact["normal"] = tmpl["contact"]["normal"];
            blk["contact"] = contact;
            blk["human"]["speed"] = v;
            if (m > 0) blk["human"]["mass"] = m;
            if (!st.empty()) blk["strategy"] = st;
            else if (tmpl.contains("strategy") && !same_link) blk.erase("strategy");  // automatic per link
            if (blk.contains("release_joint") && !same_link) blk.erase("release_joint");
            j.sc.blocks["impact"] = blk;
            j.io = parseImpactOptions(j.sc);
            j.c.speed = v;
            j.c.distance = d;
            j.c.mass = j.io.human_mass_kg;
            j.c.strategy = toString(j.io.strategy);
            all.push_back(std::move(j));
          }
  }
  std::vector<ImpactResult> results(all.size());
  parallelFor(all.size(), jobs, [&](size_t i) { results[i] = analyseImpact(all[i].sc.robot, all[i].sc.state, all[i].io); });

  for (size_t li = 0; li < o.links.size(); ++li) {
    CoverLinkResult lr;
    lr.link = o.links[li];
    double tmax = 0;
    bool any_release = false;
    double best_c = -1, best_f = -1;
    for (size_t i = 0; i < all.size(); ++i) {
      if (all[i].link != li) continue;
      CoverCase c = all[i].c;
      const ImpactResult& r = results[i];
      c.max_compression_m = r.max_compression_m;
      c.peak_force_N = r.peak_force_N;
      c.force_limit_N = r.force_limit_N;
      c.approach_speed = r.approach_speed_m_per_s;
      c.damping = all[i].io.law.damping;
      lr.cases.push_back(c);
      if (r.release_time_s >= 0) {
        any_release = true;
        // seed 000 sec. 4.1: the cover must absorb the approach during detection + release (+ stop)
        tmax = std::max(tmax, r.approach_speed_m_per_s * (r.release_time_s + o.stop_time));
      }
      if (c.max_compression_m > best_c) { best_c = c.max_compression_m; lr.governing = c; }
      if (c.peak_force_N > best_f) { best_f = c.peak_force_N; lr.worst_force = c; }
    }
    if (any_release) lr.kinematic_thickness_m = tmax;
    lr.dynamic_compression_m = best_c;
    lr.recommended_thickness_m = std::max(tmax, best_c) / o.usable_ratio + o.margin;
    // The Kelvin-Voigt and Hunt-Crossley laws do not depend on the thickness until the cover bottoms
    // out, which the recommendation excludes by construction: the peak force at the recommended
    // thickness is the simulated one.
    lr.peak_force_at_recommended_N = best_f;
    lr.force_limit_N = lr.worst_force.force_limit_N;
    lr.force_ok = true;
    for (const auto& c : lr.cases) lr.force_ok = lr.force_ok && c.peak_force_N <= c.force_limit_N;
    if (!lr.force_ok) {
      const CoverCase& w = lr.worst_force;
      lr.first_touch_exceeds = w.damping * w.approach_speed > w.force_limit_N;
      lr.notes.push_back(lr.first_touch_exceeds
                             ? "no thickness of this material can satisfy the limit: the Kelvin-Voigt jump c*v at first touch (" +
                                   fmtNum(w.damping * w.approach_speed) + " N) already exceeds it"
                             : "no thickness of this material can satisfy the limit: the peak force does not depend on the thickness");
      // Softest material that would: scale the cover's stiffness and damping by s (bisection) on the
      // worst-force case, then size the thickness for it on the governing compression case.
      size_t wi = 0;
      for (size_t i = 0; i < all.size(); ++i)
        if (all[i].link == li && results[i].peak_force_N == best_f) { wi = i; break; }
      auto scaled = [&](const Job& j, double s) {  // a softer cover: its own k and c scaled, the body in series as before
        ImpactOptions io = j.io;
        if (io.law.type == ContactLawType::KelvinVoigt) io.law.stiffness = seriesStiffness(s * io.cover_stiffness_N_per_m, io.body_stiffness_N_per_m);
        else io.law.stiffness *= s;
        io.law.damping *= s;
        return analyseImpact(j.sc.robot, j.sc.state, io);
      };
      double lo = 0, hi = 1;
      for (int it = 0; it < 30; ++it) {
        double mid = 0.5 * (lo + hi);
        if (scaled(all[wi], mid).peak_force_N <= all[wi].io.force_limit_N) lo = mid; else hi = mid;
      }
      if (lo > 0) {
        lr.softest_stiffness = (all[wi].io.law.type == ContactLawType::KelvinVoigt ? all[wi].io.cover_stiffness_N_per_m : all[wi].io.law.stiffness) * lo;
        lr.softest_damping = all[wi].io.law.damping * lo;
        double dmax = 0;
        for (size_t i = 0; i < all.size(); ++i)
          if (all[i].link == li) dmax = std::max(dmax, scaled(all[i], lo).max_compression_m);
        lr.thickness_for_softest_m = std::max(tmax, dmax) / o.usable_ratio + o.margin;
      }
    }
    res.links.push_back(lr);
  }

  // Clearance of the covered links (recommended thickness on the sized ones) over the configurations.
  if (o.clearance) {
    Multibody mb(robot);
    std::map<std::string, double> thickness;
    for (const auto& l : robot.links)
      if (l.cover) thickness[l.name] = l.cover->thickness;
    for (const auto& lr : res.links) thickness[lr.link] = lr.recommended_thickness_m;
    std::vector<std::string> covered;
    for (const auto& l : robot.links)
      if (l.cover) covered.push_back(l.name);
    auto parentOf = [&](const std::string& link) { return robot.joints[static_cast<size_t>(robot.jointOfChild(link))].parent; };
    for (size_t ci = 0; ci < o.configurations.size(); ++ci) {
      RobotState s = sc.state;
      s.q = o.configurations[ci];
      mb.setState(s);
      std::map<std::string, ConvexCore> cores;
      for (const auto& n : covered) {
        const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(n))];
        cores[n] = transformed(*shapeCore(L.shape), mb.linkRotation(n), mb.pointInWorld(n, Eigen::Vector3d::Zero()));
      }
      std::optional<ConvexCore> base_core;
      if (robot.base.moving()) {
        if (auto bc = shapeCore(robot.base.shape)) {
          // the base body frame: the mount's frame composed back (mount = base -> arm frame)
          Eigen::Matrix3d Rm = mb.linkRotation("base") * robot.base.mount.R.transpose();
          Eigen::Vector3d pm = mb.pointInWorld("base", Eigen::Vector3d::Zero()) - Rm * robot.base.mount.p;
          base_core = transformed(*bc, Rm, pm);
        }
      }
      for (auto& lr : res.links) {
        auto consider = [&](double c, const std::string& pair) {
          if (!lr.min_clearance_m || c < *lr.min_clearance_m) {
            lr.min_clearance_m = c;
            lr.clearance_pair = pair;
            lr.clearance_configuration = static_cast<int>(ci);
          }
        };
        for (const auto& other : covered) {
          if (other == lr.link || parentOf(other) == lr.link || parentOf(lr.link) == other) continue;  // adjacent links touch at their joint
          consider(clearance(cores[lr.link], thickness[lr.link], cores[other], thickness[other]), lr.link + "/" + other);
        }
        if (base_core && parentOf(lr.link) != "base")
          consider(clearance(cores[lr.link], thickness[lr.link], *base_core, 0.0), lr.link + "/base");
      }
    }
  }
  for (auto& lr : res.links) {
    bool fits = !lr.min_clearance_m || *lr.min_clearance_m >= 0;
    if (!fits) lr.notes.push_back("at the recommended thickness the covers of " + lr.clearance_pair + " overlap (configuration " +
                                  std::to_string(lr.clearance_configuration) + ")");
    lr.verdict = lr.force_ok && fits ? "pass" : "fail";
  }
  return res;
}

namespace {
OJson caseJson(const CoverCase& c) {
  return OJson{{"speed_m_per_s", c.speed}, {"distance_m", c.distance}, {"strategy", c.strategy}, {"mass_kg", c.mass},
               {"max_compression_m", c.max_compression_m}, {"peak_force_N", c.peak_force_N}};
}
}  // namespace

OJson coverToJson(const CoverThicknessResult& r) {
  OJson out;
  out["usable_ratio"] = r.usable_ratio;
  out["margin_m"] = r.margin;
  OJson links = OJson::array();
  for (const auto& l : r.links) {
    OJson j;
    j["link"] = l.link;
    j["kinematic_thickness_m"] = optJson(l.kinematic_thickness_m);
    j["dynamic_compression_m"] = l.dynamic_compression_m;
    j["recommended_thickness_m"] = l.recommended_thickness_m;
    j["governing_case"] = caseJson(l.governing);
    j["peak_force_at_recommended_N"] = l.peak_force_at_recommended_N;
    j["force_limit_N"] = l.force_limit_N;
    j["worst_force_case"] = caseJson(l.worst_force);
    if (l.softest_stiffness) {
      j["softest_cover"] = OJson{{"stiffness_N_per_m", *l.softest_stiffness}, {"damping_Ns_per_m", *l.softest_damping},
                                 {"thickness_m", optJson(l.thickness_for_softest_m)}};
    }
    j["min_clearance_m"] = optJson(l.min_clearance_m);
    j["clearance_pair"] = l.clearance_pair.empty() ? OJson(nullptr) : OJson(l.clearance_pair);
    j["verdict"] = l.verdict;
    j["notes"] = l.notes;
    j["cases"] = static_cast<int>(l.cases.size());
    links.push_back(j);
  }
  out["links"] = links;
  return out;
}

Table coverToTable(const CoverThicknessResult& r) {
  Table t;
  t.header = {"link", "kinematic_thickness_m", "dynamic_compression_m", "recommended_thickness_m", "governing_speed_m_per_s",
              "governing_distance_m", "governing_strategy", "governing_mass_kg", "peak_force_at_recommended_N", "force_limit_N",
              "softest_stiffness_N_per_m", "softest_damping_Ns_per_m", "min_clearance_m", "clearance_pair", "verdict"};
  for (const auto& l : r.links)
    t.rows.push_back({l.link, optCell(l.kinematic_thickness_m), l.dynamic_compression_m, l.recommended_thickness_m, l.governing.speed,
                      l.governing.distance, l.governing.strategy, l.governing.mass, l.peak_force_at_recommended_N, l.force_limit_N,
                      optCell(l.softest_stiffness), optCell(l.softest_damping), optCell(l.min_clearance_m), l.clearance_pair, l.verdict});
  return t;
}

std::string coverSeriesCsv(const CoverThicknessResult& r) {
  std::set<double> speeds;
  for (const auto& l : r.links)
    for (const auto& c : l.cases) speeds.insert(c.speed);
  Table t;
  t.header = {"speed_m_per_s"};
  for (const auto& l : r.links) t.header.push_back("required_thickness_" + l.link + "_m");
  for (double v : speeds) {
    std::vector<Table::Cell> row{v};
    for (const auto& l : r.links) {
      double m = 0;
      for (const auto& c : l.cases)
        if (c.speed == v) m = std::max(m, c.max_compression_m);
      row.emplace_back(m / r.usable_ratio + r.margin);
    }
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string coverPlotSvg(const CoverThicknessResult& r) {
  std::set<double> speeds;
  double ymax = 0;
  for (const auto& l : r.links)
    for (const auto& c : l.cases) {
      speeds.insert(c.speed);
      ymax = std::max(ymax, c.max_compression_m / r.usable_ratio + r.margin);
    }
  double vmax = speeds.empty() ? 1 : *speeds.rbegin();
  if (ymax <= 0) ymax = 1;
  ymax *= 1.1;
  const double W = 720, H = 420, L = 80, R = 20, T = 40, B = 55;
  auto X = [&](double x) { return L + (W - L - R) * x / vmax; };
  auto Y = [&](double y) { return H - B - (H - T - B) * y / ymax; };
  auto f = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.2f", v); return std::string(b); };
  auto g = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.4g", v); return std::string(b); };
  const char* colors[] = {"#1f5fbf", "#bf3f1f", "#2f9f3f", "#8f3fbf", "#bf8f1f"};
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"720\" height=\"420\" viewBox=\"0 0 720 420\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<rect width=\"720\" height=\"420\" fill=\"white\"/>\n";
  s += "<text x=\"360\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Required cover thickness (usable ratio " + g(r.usable_ratio) + ")</text>\n";
  s += "<line x1=\"" + f(L) + "\" y1=\"" + f(H - B) + "\" x2=\"" + f(W - R) + "\" y2=\"" + f(H - B) + "\" stroke=\"black\"/>\n";
  s += "<line x1=\"" + f(L) + "\" y1=\"" + f(T) + "\" x2=\"" + f(L) + "\" y2=\"" + f(H - B) + "\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    s += "<text x=\"" + f(X(vmax * i / 5)) + "\" y=\"" + f(H - B + 18) + "\" text-anchor=\"middle\">" + g(vmax * i / 5) + "</text>\n";
    s += "<text x=\"" + f(L - 6) + "\" y=\"" + f(Y(ymax * i / 5) + 4) + "\" text-anchor=\"end\">" + g(ymax * i / 5) + "</text>\n";
  }
  s += "<text x=\"" + f((L + W - R) / 2) + "\" y=\"" + f(H - 12) + "\" text-anchor=\"middle\">person speed v (m/s)</text>\n";
  s += "<text x=\"18\" y=\"" + f((T + H - B) / 2) + "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " + f((T + H - B) / 2) + ")\">required thickness (m)</text>\n";
  for (size_t k = 0; k < r.links.size(); ++k) {
    const auto& l = r.links[k];
    std::string pts;
    for (double v : speeds) {
      double m = 0;
      for (const auto& c : l.cases)
        if (c.speed == v) m = std::max(m, c.max_compression_m);
      pts += f(X(v)) + "," + f(Y(m / r.usable_ratio + r.margin)) + " ";
    }
    s += "<polyline fill=\"none\" stroke=\"" + std::string(colors[k % 5]) + "\" stroke-width=\"1.5\" points=\"" + pts + "\"/>\n";
    s += "<text x=\"" + f(W - R - 4) + "\" y=\"" + f(T + 16 * (k + 1)) + "\" text-anchor=\"end\" fill=\"" + colors[k % 5] + "\">" + l.link + "</text>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace hstool
