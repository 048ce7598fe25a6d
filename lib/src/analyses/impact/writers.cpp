// Writers of `hs-tool impact` (docs/formats.md, "impact"): the JSON object, the CSV row (and its
// header), the time series and the force plot. Nothing here computes physics.
#include <algorithm>
#include <cstdio>

#include "hstool/analyses/impact.hpp"
#include "hstool/io/svg.hpp"

namespace hstool {

const char* const kArmDoesNotYield = "held: the arm does not yield";

namespace {
void addLimitsAndVerdict(const ImpactResult& r, OJson& j);
void addMassesJointsIntegrator(const ImpactResult& r, OJson& j);
}  // namespace

OJson toJson(const ImpactResult& r) {
  OJson j;
  j["link"] = r.link;
  if (r.contact_distance_m >= 0) j["contact_distance_m"] = r.contact_distance_m;
  j["strategy"] = r.strategy;
  j["released_joint"] = r.released_joint.empty() ? OJson(nullptr) : OJson(r.released_joint);
  j["release_time_s"] = r.release_time_s >= 0 ? OJson(r.release_time_s) : OJson(nullptr);
  j["contact_law"] = r.law;
  j["first_peak_N"] = r.first_peak_N;
  j["time_of_first_peak_s"] = r.time_of_first_peak_s;
  j["peak_force_N"] = r.peak_force_N;
  j["time_of_peak_s"] = r.time_of_peak_s;
  j["peak_at_end_of_window"] = r.peak_at_end_of_window;
  j["force_rising_at_end"] = r.force_rising_at_end;
  j["first_peak_at_touch"] = r.first_peak_at_touch;
  j["in_contact_at_end"] = r.in_contact_at_end;
  j["driven_into_contact"] = r.driven_into_contact;
  j["drive_approach_speed_m_per_s"] = r.drive_approach_speed_m_per_s;
  j["mean_force_N"] = r.mean_force_N;
  j["impulse_Ns"] = r.impulse_Ns;
  j["contact_duration_s"] = r.contact_duration_s;
  j["max_compression_m"] = r.max_compression_m;
  j["cover_thickness_m"] = r.cover_thickness_m;
  j["bottomed_out"] = r.bottomed_out;
  j["bottoming_compression_m"] = r.bottoming_compression_m;
  j["bottom_stiffness_N_per_m"] = r.bottom_stiffness_N_per_m;
  j["bottom_stiffness_source"] = r.bottom_stiffness_source;
  addLimitsAndVerdict(r, j);
  addMassesJointsIntegrator(r, j);
  return j;
}

namespace {

/// The body region, the limits and the verdict (in the order of docs/formats.md).
void addLimitsAndVerdict(const ImpactResult& r, OJson& j) {
  if (!r.body_region.empty()) {
    j["body_region"] = r.body_region;
    j["body_stiffness_N_per_m"] = r.body_stiffness_N_per_m;
  }
  j["force_limit_N"] = r.contact_permitted ? OJson(r.force_limit_N) : OJson(nullptr);
  j["force_limit_source"] = r.force_limit_source;
  if (r.contact_area_cm2 > 0) {
    j["contact_area_cm2"] = r.contact_area_cm2;
    j["body_area"] = r.body_area;
    j["peak_pressure_N_per_cm2"] = r.peak_pressure_N_per_cm2;
    j["pressure_limit_N_per_cm2"] = r.pressure_limit_N_per_cm2 > 0 ? OJson(r.pressure_limit_N_per_cm2) : OJson(nullptr);
  }
  j["contact_type"] = r.contact_type;
  if (r.quasi_static_force_N) {
    j["quasi_static_force_N"] = *r.quasi_static_force_N;
    j["quasi_static_from_s"] = r.quasi_static_from_s;
    j["quasi_static_limit_N"] = r.quasi_static_limit_N > 0 ? OJson(r.quasi_static_limit_N) : OJson(nullptr);
  }
  j["time_above_limit_s"] = r.time_above_limit_s;
  j["verdict"] = r.pass ? "pass" : "fail";
  j["verdict_basis"] = r.verdict_basis;
}

/// The approach, its masses and energies, the joints and the integrator, the warnings.
void addMassesJointsIntegrator(const ImpactResult& r, OJson& j) {
  j["approach_speed_m_per_s"] = r.approach_speed_m_per_s;
  auto mass = [](const std::optional<double>& x) { return x ? OJson(*x) : OJson(kArmDoesNotYield); };
  j["effective_mass_at_touch_kg"] = mass(r.effective_mass_at_touch_kg);
  j["reduced_mass_at_touch_kg"] = mass(r.reduced_mass_at_touch_kg);
  j["energy_at_touch_J"] = mass(r.energy_at_touch_J);
  j["effective_mass_after_release_kg"] = mass(r.effective_mass_after_release_kg);
  j["reduced_mass_after_release_kg"] = mass(r.reduced_mass_after_release_kg);
  j["energy_after_release_J"] = mass(r.energy_after_release_J);
  OJson joints = OJson::array();
  for (const auto& jt : r.joints)
    joints.push_back(OJson{{"name", jt.name},
                           {"role", jt.role},
                           {jt.revolute ? "peak_torque_Nm" : "peak_force_N", jt.peak_torque},
                           {jt.revolute ? "max_excursion_rad" : "max_excursion_m", jt.max_excursion}});
  j["joints"] = joints;
  j["integrator"] = OJson{{"method", r.integrator}, {"accuracy", r.accuracy},     {"max_step_s", r.max_step_s},
                          {"steps", r.steps},       {"end_time_s", r.end_time_s}, {"ended_by", r.ended_by}};
  j["warnings"] = r.warnings;
}

}  // namespace

std::vector<std::string> csvHeader(const ImpactResult& r) {
  std::vector<std::string> h = {"link",
                                "contact_distance_m",
                                "strategy",
                                "released_joint",
                                "release_time_s",
                                "first_peak_N",
                                "time_of_first_peak_s",
                                "peak_force_N",
                                "time_of_peak_s",
                                "peak_at_end_of_window",
                                "force_rising_at_end",
                                "first_peak_at_touch",
                                "in_contact_at_end",
                                "driven_into_contact",
                                "mean_force_N",
                                "impulse_Ns",
                                "contact_duration_s",
                                "max_compression_m",
                                "cover_thickness_m",
                                "bottomed_out",
                                "force_limit_N",
                                "contact_type",
                                "quasi_static_force_N",
                                "quasi_static_limit_N",
                                "time_above_limit_s",
                                "verdict",
                                "approach_speed_m_per_s",
                                "effective_mass_at_touch_kg",
                                "reduced_mass_at_touch_kg",
                                "energy_at_touch_J",
                                "effective_mass_after_release_kg",
                                "reduced_mass_after_release_kg",
                                "energy_after_release_J"};
  for (const auto& jt : r.joints) h.push_back("peak_torque_" + jt.name + (jt.revolute ? "_Nm" : "_N"));
  return h;
}

std::vector<Table::Cell> csvRow(const ImpactResult& r) {
  std::vector<Table::Cell> c;
  auto flag = [](bool b) { return Table::Cell(b ? "true" : "false"); };
  auto mass = [](const std::optional<double>& x) { return x ? Table::Cell(*x) : Table::Cell(kArmDoesNotYield); };
  c.emplace_back(r.link);
  c.emplace_back(r.contact_distance_m >= 0 ? Table::Cell(r.contact_distance_m) : Table::Cell(""));
  c.emplace_back(r.strategy);
  c.emplace_back(r.released_joint);
  c.emplace_back(r.release_time_s >= 0 ? Table::Cell(r.release_time_s) : Table::Cell(""));
  for (double x : {r.first_peak_N, r.time_of_first_peak_s, r.peak_force_N, r.time_of_peak_s}) c.emplace_back(x);
  c.push_back(flag(r.peak_at_end_of_window));
  c.push_back(flag(r.force_rising_at_end));
  c.push_back(flag(r.first_peak_at_touch));
  c.push_back(flag(r.in_contact_at_end));
  c.push_back(flag(r.driven_into_contact));
  for (double x : {r.mean_force_N, r.impulse_Ns, r.contact_duration_s, r.max_compression_m, r.cover_thickness_m}) c.emplace_back(x);
  c.push_back(flag(r.bottomed_out));
  c.emplace_back(r.contact_permitted ? Table::Cell(r.force_limit_N) : Table::Cell(""));
  c.emplace_back(r.contact_type);
  c.emplace_back(r.quasi_static_force_N ? Table::Cell(*r.quasi_static_force_N) : Table::Cell(""));
  c.emplace_back(r.quasi_static_limit_N > 0 ? Table::Cell(r.quasi_static_limit_N) : Table::Cell(""));
  c.emplace_back(r.time_above_limit_s);
  c.emplace_back(r.pass ? "pass" : "fail");
  c.emplace_back(r.approach_speed_m_per_s);
  for (const auto* x : {&r.effective_mass_at_touch_kg, &r.reduced_mass_at_touch_kg, &r.energy_at_touch_J,
                        &r.effective_mass_after_release_kg, &r.reduced_mass_after_release_kg, &r.energy_after_release_J})
    c.push_back(mass(*x));
  for (const auto& jt : r.joints) c.emplace_back(jt.peak_torque);
  return c;
}

std::string seriesCsv(const ImpactResult& r, const RobotModel& robot) {
  Table t;
  t.header = {"t_s", "force_N", "compression_m"};
  for (const auto& J : robot.joints) t.header.push_back("q_" + J.name + (J.type == JointType::Revolute ? "_rad" : "_m"));
  for (const auto& J : robot.joints) t.header.push_back("qdot_" + J.name + (J.type == JointType::Revolute ? "_rad_per_s" : "_m_per_s"));
  for (size_t k = 0; k < r.series.t.size(); ++k) {
    std::vector<Table::Cell> row{r.series.t[k], r.series.force[k], r.series.compression[k]};
    for (double q : r.series.q[k]) row.emplace_back(q);
    for (double q : r.series.qdot[k]) row.emplace_back(q);
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string plotSvg(const ImpactResult& r) {
  // force over time, the limit as a dashed red line, labelled axes (io/svg: the one plot writer)
  const auto& t = r.series.t;
  const auto& f = r.series.force;
  const bool limit_line = r.contact_permitted;
  SvgChart ch;
  ch.xmax = t.empty() ? 1 : std::max(t.back(), 1e-6);
  ch.ymax = std::max(r.peak_force_N, limit_line ? r.force_limit_N : 0.0) * 1.1;
  if (ch.ymax <= 0) ch.ymax = 1;
  Svg svg(ch.W, ch.H);
  svg.raw("<text x=\"360\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Contact force on " + r.link + " (" + r.strategy + ", peak " +
          Svg::num(r.peak_force_N) + " N at " + Svg::num(r.time_of_peak_s) + " s)</text>\n");
  ch.axes(svg, "time t (s)", "contact force F (N)", true);
  if (limit_line) {
    svg.line(ch.L, ch.Y(r.force_limit_N), ch.W - ch.R, ch.Y(r.force_limit_N), "stroke=\"red\" stroke-dasharray=\"6 4\"");
    svg.text(ch.W - ch.R - 4, ch.Y(r.force_limit_N) - 5, "limit " + Svg::num(r.force_limit_N) + " N (" + r.force_limit_source + ")",
             "text-anchor=\"end\" fill=\"red\"");
  }
  std::vector<std::pair<double, double>> pts;
  const size_t stride = std::max<size_t>(1, t.size() / 2000);
  for (size_t k = 0; k < t.size(); k += stride) pts.emplace_back(ch.X(t[k]), ch.Y(f[k]));
  svg.polyline(pts, "#1f5fbf");
  return svg.str();
}

}  // namespace hstool
