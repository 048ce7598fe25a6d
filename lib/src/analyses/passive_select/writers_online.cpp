// passive-select: the online simulation (seed 004 sec. 4.2) as a JSON summary, a CSV series and an SVG.
#include <algorithm>
#include <cmath>

#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace {

OJson perWheel(const OnlineResult& r, const Eigen::VectorXd& u) {
  OJson o = OJson::object();
  for (size_t i = 0; i < r.wheel_names.size() && static_cast<Eigen::Index>(i) < u.size(); ++i)
    o[r.wheel_names[i]] = u[static_cast<Eigen::Index>(i)];
  return o;
}

}  // namespace

OJson toJson(const OnlineResult& r) {
  OJson out;
  out["selection"] = r.selection_rule;
  OJson segs = OJson::array();
  for (const auto& s : r.segments)
    segs.push_back(
        OJson{{"t_start_s", s.t_start},
              {"t_end_s", s.t_end},
              {"wrench", s.wrench},
              {"passive", s.passive},
              {"reactivated", s.reactivated.empty() ? OJson(nullptr) : OJson(s.reactivated)},
              {"reactivated_error_deg", s.reactivated_error_deg},
              {"static_wheel_torque_Nm", perWheel(r, s.static_selected)},
              {"static_wheel_torque_all_active_Nm", perWheel(r, s.static_all_active)},
              {"static_unresisted_Nm", s.static_unresisted_Nm},
              {"end_wheel_torque_Nm", perWheel(r, s.end_wheel_torque)},
              {"end_wheel_torque_all_active_Nm", perWheel(r, s.end_wheel_torque_all_active)},
              {"peak_wheel_torque_Nm", s.peak_wheel_torque},
              {"peak_wheel_torque_all_active_Nm", s.peak_wheel_torque_all_active},
              {"reactivation_window_s", s.reactivation_window_s},
              {"reactivation_peak_wheel_torque_Nm", s.reactivated.empty() ? OJson(nullptr) : OJson(s.reactivation_peak_wheel_torque)},
              {"steady_peak_wheel_torque_Nm", s.steady_peak_wheel_torque}});
  out["segments"] = segs;
  out["peak_wheel_torque_Nm"] = r.peak_wheel_torque;
  out["peak_wheel_torque_all_active_Nm"] = r.peak_wheel_torque_all_active;
  out["reactivation_peak_wheel_torque_Nm"] = r.reactivation_peak_wheel_torque;
  out["steady_peak_wheel_torque_Nm"] = r.steady_peak_wheel_torque;
  out["rms_wheel_torque_Nm"] = r.rms_wheel_torque;
  out["rms_wheel_torque_all_active_Nm"] = r.rms_wheel_torque_all_active;
  out["max_joint_excursion_deg"] = r.max_passive_excursion_deg;
  out["warnings"] = r.warnings;
  return out;
}

std::string seriesCsv(const OnlineResult& r) {
  Table t;
  t.header = {"t_s", "segment", "wrench", "passive"};
  for (const auto& n : r.joint_names) t.header.push_back("q_" + n + "_deg");
  for (const char* c : {"x", "y", "z"}) t.header.push_back(std::string("base_torque_") + c + "_Nm");
  for (const auto& n : r.wheel_names) t.header.push_back("u_" + n + "_Nm");
  for (const char* c : {"x", "y", "z"}) t.header.push_back(std::string("base_torque_") + c + "_all_active_Nm");
  for (const auto& n : r.wheel_names) t.header.push_back("u_" + n + "_all_active_Nm");
  for (const auto& s : r.samples) {
    const OnlineSegment& sg = r.segments[static_cast<size_t>(s.segment)];
    std::vector<Table::Cell> row{s.t, static_cast<double>(s.segment + 1), sg.wrench, sg.passive};
    for (Eigen::Index j = 0; j < s.q.size(); ++j) row.emplace_back(s.q[j] * 180 / M_PI);
    for (int k = 0; k < 3; ++k) row.emplace_back(s.base_torque[k]);
    for (Eigen::Index k = 0; k < s.wheel_torque.size(); ++k) row.emplace_back(s.wheel_torque[k]);
    for (int k = 0; k < 3; ++k) row.emplace_back(s.base_torque_all_active[k]);
    for (Eigen::Index k = 0; k < s.wheel_torque_all_active.size(); ++k) row.emplace_back(s.wheel_torque_all_active[k]);
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string plotSvg(const OnlineResult& r) {
  const double W = 960, H = 300;
  Svg svg(W, 2 * H);
  std::vector<passive_select::PlotLine> tl;
  for (size_t i = 0; i < r.wheel_names.size(); ++i) {
    passive_select::PlotLine a{r.wheel_names[i] + " all active", {}}, b{r.wheel_names[i] + " passive selection", {}};
    for (const auto& s : r.samples) {
      a.pts.push_back({s.t, s.wheel_torque_all_active[static_cast<Eigen::Index>(i)]});
      b.pts.push_back({s.t, s.wheel_torque[static_cast<Eigen::Index>(i)]});
    }
    tl.push_back(a);
    tl.push_back(b);
  }
  passive_select::plotPanel(svg, 0, 0, W, H, tl, "reaction wheel torque to hold the attitude (Fig. 7)", "t (s)", "u (N m)");
  passive_select::PlotLine idx{"selected passive joint (0: none)", {}};
  for (const auto& sg : r.segments) {
    const auto it = std::find(r.joint_names.begin(), r.joint_names.end(), sg.passive);
    const double v = it == r.joint_names.end() ? 0.0 : static_cast<double>(it - r.joint_names.begin() + 1);
    idx.pts.push_back({sg.t_start, v});
    idx.pts.push_back({sg.t_end, v});
  }
  std::string labels;
  for (const auto& sg : r.segments) labels += (labels.empty() ? "" : ", ") + sg.wrench;
  passive_select::plotPanel(svg, 0, H, W, H, {idx}, "selected passive joint per segment (wrenches " + labels + ")", "t (s)", "joint index");
  return svg.str();
}

}  // namespace hstool
