// The assessment as one self-contained HTML page: inline CSS and SVG, no scripts, no external assets.
#include "hstool/analyses/assess_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "hstool/analyses/iso15066.hpp"

namespace hstool {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

/// A number for people: 4 significant digits; non-finite never reaches the page.
std::string num(double v, int sig = 4) {
  if (!std::isfinite(v)) return "&mdash;";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", sig, v);
  return b;
}
std::string num(const std::optional<double>& v, int sig = 4) { return v ? num(*v, sig) : "&mdash;"; }

/// A number rounded toward the safe side for the page: a ratio up, a permitted speed or factor down
/// (`up` false), to 4 significant digits, or 8 within 1e-3 of 1 (so 1.00004 does not read as 1).
std::string directed(double v, bool up) {
  if (!std::isfinite(v)) return "&mdash;";
  if (v == 0) return "0";
  const int sig = std::abs(v - 1) < 1e-3 ? 8 : 4;
  const double scale = std::pow(10.0, std::floor(std::log10(std::abs(v))) - (sig - 1));
  const double x = v / scale;
  const double r = (up ? std::ceil(x - 1e-9 * std::abs(x)) : std::floor(x + 1e-9 * std::abs(x))) * scale;
  return num(r, sig);
}
std::string ratioUp(double v) { return directed(v, true); }
std::string down(double v) { return directed(v, false); }
std::string down(const std::optional<double>& v) { return v ? down(*v) : "&mdash;"; }

/// SVG coordinates: fixed 2 decimals (deterministic, compact).
std::string crd(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// 12 distinguishable colours (one per ISO body region at most)
const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                                "#e377c2", "#17becf", "#7f7f7f", "#bcbd22", "#393b79", "#637939"};

const char* const kCss =
    "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:24px;color:#222;max-width:1100px}"
    "h1{font-size:22px;margin-bottom:4px}h2{font-size:17px;margin-top:28px;border-bottom:1px solid #ccc}"
    "table{border-collapse:collapse;margin:8px 0;font-size:13px}td,th{border:1px solid #bbb;padding:3px 7px;text-align:left}"
    "th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".pass{background:#d9f2d9;color:#135e13;font-weight:bold;padding:2px 8px}"
    ".fail{background:#f8d0d0;color:#8a1010;font-weight:bold;padding:2px 8px}"
    ".warn{background:#fff3cd;border:1px solid #e0c060;padding:6px 10px;margin:6px 0;font-size:13px}"
    ".small{font-size:12px;color:#555}svg{display:block;margin:6px 0 14px 0}"
    "td.over{background:#f8d0d0}td.near{background:#fff3cd}td.ok{background:#e3f4e3}";

std::string ratioCellClass(double r) { return r > 1 ? "over" : r > 0.8 ? "near" : "ok"; }

/// One region's largest ratio over time. Samples sharing a pixel column are drawn as that column's
/// maximum and minimum, so the plot never hides a peak; the limit (ratio 1) is a red line.
std::string regionPlot(const AssessResult& r, size_t ri, double y_max) {
  const double W = 1000, H = 170, L = 58, R = 12, T = 10, B = 34;
  const double pw = W - L - R, ph = H - T - B;
  const size_t n = r.per_sample.size();
  const double t0 = n ? r.per_sample.front().t_s : 0, t1 = n ? r.per_sample.back().t_s : 1;
  const double span = t1 > t0 ? t1 - t0 : 1.0;
  auto X = [&](double t) { return L + pw * (n > 1 ? (t - t0) / span : 0.5); };
  auto Y = [&](double v) { return T + ph * (1 - std::min(v, y_max) / y_max); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\" role=\"img\" aria-label=\"ratio over time, " << esc(r.regions[ri]->id) << "\">";
  s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  // y ticks
  for (int k = 0; k <= 4; ++k) {
    const double v = y_max * k / 4;
    s << "<line x1=\"" << L - 4 << "\" x2=\"" << L + pw << "\" y1=\"" << crd(Y(v)) << "\" y2=\"" << crd(Y(v))
      << "\" stroke=\"#e2e2e2\"/><text x=\"" << L - 7 << "\" y=\"" << crd(Y(v) + 4) << "\" font-size=\"11\" text-anchor=\"end\">"
      << num(v, 3) << "</text>";
  }
  // x ticks: 6 labels over the time span
  for (int k = 0; k <= 5; ++k) {
    const double t = t0 + span * k / 5;
    s << "<text x=\"" << crd(X(t)) << "\" y=\"" << H - 18 << "\" font-size=\"11\" text-anchor=\"middle\">" << num(t, 4) << "</text>";
  }
  s << "<text x=\"" << L + pw / 2 << "\" y=\"" << H - 3 << "\" font-size=\"11\" text-anchor=\"middle\">t (s)</text>";
  s << "<text x=\"12\" y=\"" << T + ph / 2 << "\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 12 " << T + ph / 2
    << ")\">speed / v_max</text>";
  // the series: per pixel column its min and max
  const int cols = static_cast<int>(pw);
  std::vector<double> lo(static_cast<size_t>(cols), HUGE_VAL), hi(static_cast<size_t>(cols), -HUGE_VAL);
  for (const auto& ps : r.per_sample) {
    const double v = ri < ps.region_max_ratio.size() ? ps.region_max_ratio[ri] : 0.0;
    if (!std::isfinite(v)) continue;
    int c = static_cast<int>(std::floor((X(ps.t_s) - L) / pw * (cols - 1) + 0.5));
    c = std::clamp(c, 0, cols - 1);
    lo[static_cast<size_t>(c)] = std::min(lo[static_cast<size_t>(c)], v);
    hi[static_cast<size_t>(c)] = std::max(hi[static_cast<size_t>(c)], v);
  }
  std::ostringstream pts;
  for (int c = 0; c < cols; ++c) {
    if (hi[static_cast<size_t>(c)] < 0) continue;
    const double x = L + pw * c / std::max(1, cols - 1);
    pts << crd(x) << "," << crd(Y(lo[static_cast<size_t>(c)])) << " ";
    if (hi[static_cast<size_t>(c)] != lo[static_cast<size_t>(c)]) pts << crd(x) << "," << crd(Y(hi[static_cast<size_t>(c)])) << " ";
  }
  const char* colour = kColours[ri % 12];
  if (n == 1) {
    const double v = r.per_sample[0].region_max_ratio.size() > ri ? r.per_sample[0].region_max_ratio[ri] : 0.0;
    s << "<circle cx=\"" << crd(X(t0)) << "\" cy=\"" << crd(Y(v)) << "\" r=\"4\" fill=\"" << colour << "\"/>";
  } else {
    s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.4\" points=\"" << pts.str() << "\"/>";
  }
  if (y_max >= 1)
    s << "<line x1=\"" << L << "\" x2=\"" << L + pw << "\" y1=\"" << crd(Y(1)) << "\" y2=\"" << crd(Y(1))
      << "\" stroke=\"#c00\" stroke-width=\"1.2\" stroke-dasharray=\"6 3\"/><text x=\"" << L + pw - 4 << "\" y=\"" << crd(Y(1) - 4)
      << "\" font-size=\"11\" fill=\"#c00\" text-anchor=\"end\">limit (ratio 1)</text>";
  s << "</svg>";
  return s.str();
}

std::string rowCells(const AssessResult& r, const AssessRow& x) {
  std::ostringstream s;
  const ContactPoint& p = r.points[static_cast<size_t>(x.point)];
  s << "<td class=\"n " << ratioCellClass(x.ratio) << "\">" << ratioUp(x.ratio) << "</td><td class=\"n\">" << num(x.t_s) << "</td><td>"
    << esc(p.name) << "</td><td class=\"n\">" << num(x.speed_m_per_s) << "</td><td class=\"n\">" << down(x.limit.v_max)
    << "</td><td class=\"n\">" << (x.m_R_kg ? num(*x.m_R_kg) : "&infin;") << "</td><td class=\"n\">" << num(x.limit.mu_kg)
    << "</td><td class=\"n\">" << num(x.energy_J) << "</td><td class=\"n\">" << num(x.limit.energy_limit_J) << "</td>";
  return s.str();
}

const char* const kRowHead =
    "<th>ratio</th><th>t (s)</th><th>point</th><th>speed (m/s)</th><th>v_max (m/s)</th><th>m_R (kg)</th><th>&mu; (kg)</th>"
    "<th>energy (J)</th><th>energy limit (J)</th>";

void summary(std::ostringstream& h, const AssessResult& r, const AssessReportContext& c) {
  h << "<h2>Robot, scenario and trajectory</h2><table>";
  auto row = [&](const std::string& k, const std::string& v) { h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>"; };
  row("robot", esc(c.robot_name.empty() ? r.robot : c.robot_name) +
                   (c.robot_file.empty() ? "" : " <span class=\"small\">(" + esc(c.robot_file) + ")</span>"));
  if (!c.robot_source.empty()) row("robot data from", esc(c.robot_source));
  row("scenario", esc(c.scenario_name.empty() ? r.scenario : c.scenario_name) +
                      (c.scenario_file.empty() ? "" : " <span class=\"small\">(" + esc(c.scenario_file) + ")</span>"));
  if (!c.scenario_source.empty()) row("scenario source", esc(c.scenario_source));
  row("trajectory", r.trajectory.empty() ? "the scenario's configuration (one sample)" : esc(r.trajectory));
  row("samples", std::to_string(r.samples));
  row("velocities", esc(r.velocity_source));
  row("candidate points", std::to_string(r.points.size()) + " (spacing " + num(r.spacing_m) + " m)");
  std::string regions;
  for (const auto* b : r.regions) regions += (regions.empty() ? "" : ", ") + esc(b->id);
  row("body regions", regions);
  if (!c.command.empty()) row("command", "<code>" + esc(c.command) + "</code>");
  h << "</table>";
}

void verdict(std::ostringstream& h, const AssessResult& r, const AssessReportContext& c) {
  h << "<h2>Result</h2><p>";
  if (r.any_violation())
    h << "<span class=\"fail\">EXCEEDS</span> ISO/TS 15066's transient limits: largest ratio speed / v_max = <b>" << ratioUp(r.max_ratio)
      << "</b>, first at t = " << num(r.first_violation_t_s) << " s; " << r.violation_samples << " of " << r.samples << " samples exceed.";
  else if (r.speed_scale_factor)
    h << "<span class=\"pass\">WITHIN</span> ISO/TS 15066's transient limits at every candidate point and sample: largest ratio "
      << ratioUp(r.max_ratio) << ".";
  else
    h << "<span class=\"pass\">NO APPROACH</span>: no candidate point moves toward a contact.";
  h << "</p>";
  if (r.speed_scale_factor)
    h << "<p>Uniform speed-scaling factor <b>" << down(*r.speed_scale_factor)
      << "</b> (= 1 / largest ratio): every speed of the trajectory multiplied by it (time stretched by its inverse) gives a largest "
         "ratio of exactly 1. "
      << (*r.speed_scale_factor < 1 ? "The robot must slow down to this fraction of its planned speed." : "The trajectory has this margin.")
      << "</p>";
  if (r.max_ratio_iso_simple_m_R > 0)
    h << "<p>With ISO/TS 15066 A.3's own estimate of the robot's mass, m_R = M/2 + m_L = " << num(r.m_R_iso_simple_kg)
      << " kg, instead of the effective mass along the contact normal: largest ratio " << ratioUp(r.max_ratio_iso_simple_m_R) << ", factor "
      << down(1 / r.max_ratio_iso_simple_m_R) << ".</p>";
  if (r.worst.sample >= 0) {
    const ContactPoint& p = r.points[static_cast<size_t>(r.worst.point)];
    h << "<p>Worst case: point <b>" << esc(p.name) << "</b> on <b>" << esc(p.link) << "</b> against <b>"
      << esc(r.regions[static_cast<size_t>(r.worst.region)]->name) << "</b> at t = " << num(r.worst.t_s) << " s.</p>";
  }
  for (const auto& w : c.warnings) h << "<div class=\"warn\">robot: " << esc(w) << "</div>";
  for (const auto& w : r.warnings) h << "<div class=\"warn\">" << esc(w) << "</div>";
  if (!r.links_not_covered.empty()) {
    std::string l;
    for (const auto& x : r.links_not_covered) l += (l.empty() ? "" : ", ") + esc(x);
    h << "<div class=\"warn\">Links without geometry, so without candidate points (the assessment does not see them): " << l << ".</div>";
  }
}

void plots(std::ostringstream& h, const AssessResult& r) {
  h << "<h2>Ratio over time per body region</h2><p class=\"small\">The largest speed / v_max over every candidate point that can meet "
       "the region, at each sample. Where samples share a pixel column the column spans their smallest to largest ratio (no peak is "
       "dropped). Dashed red: the limit.</p>";
  double y_max = 1.2;
  for (const auto& ps : r.per_sample)
    for (double v : ps.region_max_ratio)
      if (std::isfinite(v)) y_max = std::max(y_max, v * 1.05);
  for (size_t ri = 0; ri < r.regions.size(); ++ri) {
    double m = 0;
    for (const auto& ps : r.per_sample)
      if (ri < ps.region_max_ratio.size()) m = std::max(m, ps.region_max_ratio[ri]);
    h << "<h3 style=\"font-size:14px;margin:10px 0 0 0;color:" << kColours[ri % 12] << "\">" << esc(r.regions[ri]->name)
      << " <span class=\"small\">(largest ratio " << ratioUp(m) << ")</span></h3>" << regionPlot(r, ri, y_max);
  }
}

void linkTable(std::ostringstream& h, const AssessResult& r) {
  h << "<h2>Per link and body region: the largest ratio</h2><table><tr><th>link</th>";
  for (const auto* b : r.regions) h << "<th>" << esc(b->id) << "</th>";
  h << "</tr>";
  std::vector<std::string> links;
  for (const auto& x : r.per_link_region)
    if (std::find(links.begin(), links.end(), x.link) == links.end()) links.push_back(x.link);
  for (const auto& l : links) {
    h << "<tr><th>" << esc(l) << "</th>";
    for (size_t ri = 0; ri < r.regions.size(); ++ri) {
      const AssessLinkRegionWorst* w = nullptr;
      for (const auto& x : r.per_link_region)
        if (x.link == l && x.region == static_cast<int>(ri)) w = &x;
      if (!w)
        h << "<td class=\"small\">not assessed</td>";
      else if (w->worst.sample < 0)
        h << "<td class=\"small\">no approach</td>";
      else
        h << "<td class=\"n " << ratioCellClass(w->worst.ratio) << "\">" << ratioUp(w->worst.ratio) << "<br><span class=\"small\">t "
          << num(w->worst.t_s) << " s</span></td>";
    }
    h << "</tr>";
  }
  h << "</table>";
}

void worstCases(std::ostringstream& h, const AssessResult& r) {
  std::vector<const AssessLinkRegionWorst*> w;
  for (const auto& x : r.per_link_region)
    if (x.worst.sample >= 0) w.push_back(&x);
  std::stable_sort(w.begin(), w.end(), [](const auto* a, const auto* b) { return a->worst.ratio > b->worst.ratio; });
  if (w.size() > 12) w.resize(12);
  h << "<h2>Worst cases</h2><p class=\"small\">The largest ratio of each link and region, the 12 largest.</p><table><tr><th>link</th><th>"
       "region</th>"
    << kRowHead << "</tr>";
  for (const auto* x : w)
    h << "<tr><td>" << esc(x->link) << "</td><td>" << esc(r.regions[static_cast<size_t>(x->region)]->id) << "</td>" << rowCells(r, x->worst)
      << "</tr>";
  h << "</table>";
  if (!r.violations.empty()) {
    h << "<h2>Intervals in violation (ratio &gt; 1)</h2><p class=\"small\">Sample times (not interpolated crossings).</p><table><tr><th>"
         "from t (s)</th><th>to t (s)</th><th>samples</th><th>link</th><th>region</th>"
      << kRowHead << "</tr>";
    size_t shown = 0;
    for (const auto& v : r.violations) {
      if (++shown > 50) break;
      const ContactPoint& p = r.points[static_cast<size_t>(v.worst.point)];
      h << "<tr><td class=\"n\">" << num(v.t_start_s) << "</td><td class=\"n\">" << num(v.t_end_s) << "</td><td class=\"n\">"
        << v.sample_end - v.sample_start + 1 << "</td><td>" << esc(p.link) << "</td><td>"
        << esc(r.regions[static_cast<size_t>(v.worst.region)]->id) << "</td>" << rowCells(r, v.worst) << "</tr>";
    }
    h << "</table>";
    if (r.violations.size() > 50) h << "<p class=\"small\">" << r.violations.size() - 50 << " more intervals in the JSON output.</p>";
  }
  if (!r.segments.empty()) {
    h << "<h2>Segments</h2><table><tr><th>segment</th><th>from t (s)</th><th>to t (s)</th><th>largest ratio</th><th>speed-scaling "
         "factor</th></tr>";
    for (const auto& s : r.segments)
      h << "<tr><td>" << esc(s.name) << "</td><td class=\"n\">" << num(s.t_start_s) << "</td><td class=\"n\">" << num(s.t_end_s)
        << "</td><td class=\"n " << ratioCellClass(s.max_ratio) << "\">" << ratioUp(s.max_ratio) << "</td><td class=\"n\">"
        << down(s.speed_scale_factor) << "</td></tr>";
    h << "</table>";
  }
}

void assumptions(std::ostringstream& h, const AssessResult& r) {
  h << "<h2>Method and assumptions</h2><ul>"
       "<li><b>ISO/TS 15066:2016 Annex A.3</b> (transient contact): the energy transferred E = F&sup2;/(2k) = &frac12; &mu; v&sup2;, so "
       "v_max = F_transient / &radic;(&mu; k), with the reduced mass &mu; = (1/m_H + 1/m_R)<sup>-1</sup>, m_H the body region's effective "
       "mass, k its effective spring constant and F_transient = 2 &times; its quasi-static force limit (Table A.2). Where a link has a "
       "cover, its stiffness is in series with the body's.</li>"
       "<li><b>m_R</b>, the robot's effective mass at the point along the contact normal u: 1/(u<sup>T</sup> J M<sup>-1</sup> "
       "J<sup>T</sup> "
       "u) with the joints that are held in the contact removed, the drives' reflected inertia and the payload in M, the base's "
       "constraint as the model has it. It depends on the configuration only.</li>"
       "<li><b>Contact normal</b>: unless the scenario fixes it, on a bare point the worst normal in closed form, u &prop; "
       "Q<sup>-1</sup>v with Q = P + E/m_H (P the point's mobility, so that &mu;(u) = 1/(u<sup>T</sup>Qu)); on a covered point the "
       "direction of the point's velocity, which is not always the worst (the unsafe side: warned). A point moving away from a "
       "contact counts as speed 0.</li>"
       "<li><b>Candidate points</b> on each link's shape at the scenario's spacing, plus the tool and the payload. Between two candidates "
       "a "
       "surface point may move faster by at most |&omega;| times the gap (per link in the JSON output, <code>point_gap_m</code>). On "
       "a covered link the points are on the cover's outer surface; the tool point and contact shapes are bare unless the scenario "
       "says they are covered.</li>"
       "<li><b>Speed-scaling factor</b> s = 1 / largest ratio: m_R does not depend on the speed and the ratio is linear in it, so the "
       "trajectory with every speed times s (time divided by s) has a largest ratio of exactly 1.</li></ul>"
       "<p><b>What hs-tool does not model here</b>: quasi-static (clamping) contact, which has lower limits (F_QS, not 2 F_QS) &mdash; "
       "assess only transient contact; the person's own motion toward the robot (the relative speed is taken as the robot "
       "point's speed: a person walking into the arm makes it higher, the unsafe side); pressure limits unless the scenario gives a "
       "contact area (the unsafe side at edges and corners); speed peaks between samples; the robot's reaction after the contact "
       "(braking, clutch release: use <code>hs-tool impact</code>); skull, forehead and face, where ISO/TS "
       "15066 permits no transient contact at all (they are not assessed: such contact must be prevented by design); links without "
       "geometry (listed above when any).</p>";
  h << "<p class=\"small\">Body model: " << esc(kIso15066Source)
    << "</p><table><tr><th>region</th><th>m_H (kg)</th><th>k (N/mm)</th><th>"
       "F_transient (N)</th></tr>";
  for (const auto* b : r.regions)
    h << "<tr><td>" << esc(b->name) << "</td><td class=\"n\">" << num(b->m_H_kg) << "</td><td class=\"n\">" << num(b->k_N_per_mm)
      << "</td><td class=\"n\">" << num(b->f_transient_N) << "</td></tr>";
  h << "</table>";
}

}  // namespace

std::string assessHtmlReport(const AssessResult& r, const AssessReportContext& c) {
  std::ostringstream h;
  const std::string robot = c.robot_name.empty() ? r.robot : c.robot_name;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>hs-tool assess: " << esc(robot) << "</title><style>" << kCss
    << "</style></head><body>\n";
  h << "<h1>Power-and-force-limiting assessment: " << esc(robot)
    << "</h1><p class=\"small\">hs-tool assess &mdash; ISO/TS 15066 "
       "transient contact along a trajectory</p>\n";
  summary(h, r, c);
  verdict(h, r, c);
  plots(h, r);
  linkTable(h, r);
  worstCases(h, r);
  assumptions(h, r);
  h << "\n</body></html>\n";
  return h.str();
}

}  // namespace hstool
