// cover-thickness: the writers (JSON, CSV table, the thickness-against-speed series and plot).
#include <algorithm>
#include <set>

#include "hstool/analyses/cover.hpp"
#include "hstool/io/svg.hpp"

namespace hstool {

namespace {
OJson caseJson(const CoverCase& c) {
  return OJson{{"speed_m_per_s", c.speed},
               {"distance_m", c.distance},
               {"strategy", c.strategy},
               {"mass_kg", c.mass},
               {"max_compression_m", c.max_compression_m},
               {"peak_force_N", c.peak_force_N}};
}
}  // namespace

OJson toJson(const CoverThicknessResult& r) {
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
      j["softest_cover"] = OJson{{"stiffness_N_per_m", *l.softest_stiffness},
                                 {"damping_Ns_per_m", *l.softest_damping},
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

Table toTable(const CoverThicknessResult& r) {
  Table t;
  t.header = {"link",
              "kinematic_thickness_m",
              "dynamic_compression_m",
              "recommended_thickness_m",
              "governing_speed_m_per_s",
              "governing_distance_m",
              "governing_strategy",
              "governing_mass_kg",
              "peak_force_at_recommended_N",
              "force_limit_N",
              "softest_stiffness_N_per_m",
              "softest_damping_Ns_per_m",
              "min_clearance_m",
              "clearance_pair",
              "verdict"};
  for (const auto& l : r.links)
    t.rows.push_back({l.link, optCell(l.kinematic_thickness_m), l.dynamic_compression_m, l.recommended_thickness_m, l.governing.speed,
                      l.governing.distance, l.governing.strategy, l.governing.mass, l.peak_force_at_recommended_N, l.force_limit_N,
                      optCell(l.softest_stiffness), optCell(l.softest_damping), optCell(l.min_clearance_m), l.clearance_pair, l.verdict});
  return t;
}

std::string seriesCsv(const CoverThicknessResult& r) {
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

std::string plotSvg(const CoverThicknessResult& r) {
  std::set<double> speeds;
  double ymax = 0;
  for (const auto& l : r.links)
    for (const auto& c : l.cases) {
      speeds.insert(c.speed);
      ymax = std::max(ymax, c.max_compression_m / r.usable_ratio + r.margin);
    }
  SvgChart ch;
  ch.L = 80;
  ch.xmax = speeds.empty() ? 1 : *speeds.rbegin();
  if (ymax <= 0) ymax = 1;
  ch.ymax = ymax * 1.1;
  const char* colors[] = {"#1f5fbf", "#bf3f1f", "#2f9f3f", "#8f3fbf", "#bf8f1f"};
  Svg svg(ch.W, ch.H);
  svg.raw("<text x=\"360\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Required cover thickness (usable ratio " +
          Svg::num(r.usable_ratio) + ")</text>\n");
  ch.axes(svg, "person speed v (m/s)", "required thickness (m)", false);
  for (size_t k = 0; k < r.links.size(); ++k) {
    const auto& l = r.links[k];
    std::vector<std::pair<double, double>> pts;
    for (double v : speeds) {
      double m = 0;
      for (const auto& c : l.cases)
        if (c.speed == v) m = std::max(m, c.max_compression_m);
      pts.emplace_back(ch.X(v), ch.Y(m / r.usable_ratio + r.margin));
    }
    svg.polyline(pts, colors[k % 5]);
    svg.text(ch.W - ch.R - 4, ch.T + 16 * (k + 1), l.link, std::string("text-anchor=\"end\" fill=\"") + colors[k % 5] + "\"");
  }
  return svg.str();
}

}  // namespace hstool
