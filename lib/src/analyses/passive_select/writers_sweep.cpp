// passive-select: the configuration sweep as JSON, CSV and SVG (docs/formats.md), and the plot panel
// the sweep and the online simulation share.
#include <algorithm>
#include <cmath>

#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace passive_select {

namespace {
const char* const kColors[] = {"black", "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"};
}  // namespace

void plotPanel(Svg& svg, double x0, double y0, double w, double h, const std::vector<PlotLine>& lines, const std::string& title,
               const std::string& xtitle, const std::string& ytitle) {
  double xmin = 1e300, xmax = -1e300, ymin = 0, ymax = 0;
  for (const auto& l : lines)
    for (const auto& [x, y] : l.pts) {
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
  if (!(xmax > xmin)) {
    xmin = xmin > 1e299 ? 0 : xmin - 0.5;
    xmax = xmin + 1;
  }
  if (!(ymax > ymin)) ymax = ymin + 1;
  const double pad = 0.05 * (ymax - ymin);
  ymin -= pad;
  ymax += pad;
  const double L = x0 + 60, R = x0 + w - 10, T = y0 + 25, B = y0 + h - 35;
  auto X = [&](double x) { return L + (R - L) * (x - xmin) / (xmax - xmin); };
  auto Y = [&](double y) { return B - (B - T) * (y - ymin) / (ymax - ymin); };
  svg.line(L, B, R, B, "stroke=\"black\"");
  svg.line(L, T, L, B, "stroke=\"black\"");
  for (int i = 0; i <= 5; ++i) {
    const double xv = xmin + (xmax - xmin) * i / 5, yv = ymin + (ymax - ymin) * i / 5;
    svg.text(X(xv), B + 15, Svg::num(xv), "text-anchor=\"middle\"");
    svg.text(L - 5, Y(yv) + 4, Svg::num(yv), "text-anchor=\"end\"");
    svg.line(L, Y(yv), R, Y(yv), "stroke=\"#ddd\"");
  }
  if (ymin < 0 && ymax > 0) svg.line(L, Y(0), R, Y(0), "stroke=\"#888\"");
  svg.text((L + R) / 2, y0 + 15, title, "text-anchor=\"middle\" font-weight=\"bold\"");
  svg.text((L + R) / 2, B + 30, xtitle, "text-anchor=\"middle\"");
  const std::string mx = Svg::fix(x0 + 14), my = Svg::fix((T + B) / 2);
  svg.raw("<text x=\"" + mx + "\" y=\"" + my + "\" text-anchor=\"middle\" transform=\"rotate(-90 " + mx + " " + my + ")\">" + ytitle +
          "</text>\n");
  for (size_t i = 0; i < lines.size(); ++i) {
    std::vector<std::pair<double, double>> px;
    for (const auto& [x, y] : lines[i].pts) px.push_back({X(x), Y(y)});
    const std::string c = kColors[i % (sizeof kColors / sizeof kColors[0])];
    svg.polyline(px, c);
    svg.text(R - 5, T + 14 * (static_cast<double>(i) + 1), lines[i].name, "text-anchor=\"end\" fill=\"" + c + "\"");
  }
}

}  // namespace passive_select

namespace {

/// The tool-acceleration column of a unit wrench: along a force (m/s^2) or about a moment (rad/s^2).
std::string accelName(const UnitWrench& uw) {
  return uw.w.head<3>().norm() > 0 ? "tool_accel_" + uw.name + "_m_per_s2" : "tool_ang_accel_" + uw.name + "_rad_per_s2";
}

std::string selectedFor(const PassiveSweepResult& r, const PassiveSweepPoint& p, const std::string& cand, bool reaction) {
  std::string s;
  const auto& sel = reaction ? p.selected_reaction : p.selected_deformation;
  for (size_t w = 0; w < sel.size(); ++w)
    if (sel[w] == cand) s += (s.empty() ? "" : ";") + r.wrench_set.wrenches[w].name;
  return s;
}

}  // namespace

OJson toJson(const PassiveSweepResult& r) {
  OJson out;
  OJson ws = OJson::array();
  for (const auto& w : r.wrench_set.wrenches) ws.push_back(w.name);
  out["wrenches"] = ws;
  out["wrenches_from"] = r.wrench_set.reason;
  out["reaction"] = r.reaction_measure;
  out["tool_accel"] = "the tool acceleration along the wrench's axis (force: m/s^2; moment: angular, rad/s^2) per unit";
  out["x"] = r.x_name;
  OJson pts = OJson::array();
  for (const auto& p : r.points) {
    OJson qd = OJson::object();
    for (size_t j = 0; j < r.joint_names.size(); ++j) qd[r.joint_names[j]] = p.q[static_cast<Eigen::Index>(j)] * 180 / M_PI;
    OJson cands = OJson::array();
    for (size_t c = 0; c < r.candidate_names.size(); ++c) {
      OJson rx = OJson::object(), ax = OJson::object();
      for (size_t w = 0; w < r.wrench_set.wrenches.size(); ++w) {
        rx[r.wrench_set.wrenches[w].name] = p.reaction_Nm[c][w];
        ax[r.wrench_set.wrenches[w].name] = p.tool_accel[c][w];
      }
      cands.push_back(OJson{{"passive", r.candidate_names[c]}, {"reaction_Nm_per_unit", rx}, {"tool_accel_per_unit", ax}});
    }
    OJson sr = OJson::object(), sd = OJson::object();
    for (size_t w = 0; w < p.selected_reaction.size(); ++w) {
      sr[r.wrench_set.wrenches[w].name] = p.selected_reaction[w];
      sd[r.wrench_set.wrenches[w].name] = p.selected_deformation[w];
    }
    pts.push_back(OJson{{"x", p.x}, {"q_deg", qd}, {"candidates", cands}, {"selected_reaction", sr}, {"selected_deformation", sd}});
  }
  out["points"] = pts;
  return out;
}

Table toTable(const PassiveSweepResult& r) {
  Table t;
  t.header = {"point", "sweep_" + r.x_name};
  for (const auto& n : r.joint_names) t.header.push_back("q_" + n + "_deg");
  t.header.push_back("passive");
  for (const auto& w : r.wrench_set.wrenches) t.header.push_back("reaction_" + w.name + "_Nm");
  for (const auto& w : r.wrench_set.wrenches) t.header.push_back(accelName(w));
  t.header.push_back("selected_reaction_for");
  t.header.push_back("selected_deformation_for");
  for (size_t i = 0; i < r.points.size(); ++i) {
    const auto& p = r.points[i];
    for (size_t c = 0; c < r.candidate_names.size(); ++c) {
      std::vector<Table::Cell> row{static_cast<double>(i), p.x};
      for (Eigen::Index j = 0; j < p.q.size(); ++j) row.emplace_back(p.q[j] * 180 / M_PI);
      row.emplace_back(r.candidate_names[c]);
      for (double v : p.reaction_Nm[c]) row.emplace_back(v);
      for (double v : p.tool_accel[c]) row.emplace_back(v);
      row.emplace_back(selectedFor(r, p, r.candidate_names[c], true));
      row.emplace_back(selectedFor(r, p, r.candidate_names[c], false));
      t.rows.push_back(std::move(row));
    }
  }
  return t;
}

std::string plotSvg(const PassiveSweepResult& r) {
  const size_t nw = r.wrench_set.wrenches.size();
  const double pw = 480, ph = 260;
  Svg svg(2 * pw, ph * static_cast<double>(nw));
  for (size_t w = 0; w < nw; ++w) {
    std::vector<passive_select::PlotLine> rl, al;
    for (size_t c = 0; c < r.candidate_names.size(); ++c) {
      passive_select::PlotLine a{r.candidate_names[c], {}}, b{r.candidate_names[c], {}};
      for (const auto& p : r.points) {
        a.pts.push_back({p.x, p.reaction_Nm[c][w]});
        b.pts.push_back({p.x, p.tool_accel[c][w]});
      }
      rl.push_back(a);
      al.push_back(b);
    }
    const std::string& wn = r.wrench_set.wrenches[w].name;
    const double y0 = ph * static_cast<double>(w);
    passive_select::plotPanel(svg, 0, y0, pw, ph, rl, "base reaction, unit " + wn + " (Fig. 4)", r.x_name, "reaction (N m)");
    passive_select::plotPanel(svg, pw, y0, pw, ph, al, "tool acceleration, unit " + wn + " (Fig. 5)", r.x_name,
                              accelName(r.wrench_set.wrenches[w]));
  }
  return svg.str();
}

}  // namespace hstool
