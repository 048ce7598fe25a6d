// recovery-plan's writers: the JSON document, the CSV row, the series CSV and the plot of the paths
// (docs/formats.md, "recovery-plan").
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "analyses/recovery/recovery_internal.hpp"
#include "hstool/io/svg.hpp"

namespace hstool {

namespace {
using Eigen::Vector2d;
using recovery::tvec;

OJson xyJson(const Vector2d& v) { return OJson::array({v.x(), v.y()}); }

/// The lumped body (eq. 9-10) and its centre of percussion P = O + K t(theta_G) (eq. 11).
OJson bodyJson(const LumpedBody& body) {
  OJson b;
  b["links"] = body.links;
  b["mass_kg"] = body.mass_kg;
  b["joint_m"] = xyJson(body.joint_m);
  b["G_m"] = xyJson(body.com_m);
  b["G_distance_m"] = body.G_distance_m;
  b["theta_G_rad"] = body.theta_G_rad;
  b["theta_G_deg"] = body.theta_G_rad * 180 / M_PI;
  b["inertia_about_joint_kg_m2"] = body.inertia_about_joint_kg_m2;
  b["K_m"] = body.K_m;
  b["passive_angle_reference"] = body.angle_reference;
  b["P_m"] = xyJson(body.joint_m + body.K_m * tvec(body.theta_G_rad));
  return b;
}

OJson initialJson(const RecoveryResult& r) {
  OJson in;
  if (r.has_tool) in["tool_m"] = xyJson(r.tool0);
  in["passive_joint_m"] = xyJson(r.body.joint_m);
  in["passive_angle_rad"] = r.angle0;
  in["passive_angle_deg"] = r.angle0 * 180 / M_PI;
  in["passive_rate_rad_s"] = r.rate0;
  return in;
}

OJson targetJson(const RecoveryResult& r) {
  OJson tg;
  if (r.has_tool) tg["tool_m"] = xyJson(r.tool_target);
  tg["passive_joint_m"] = xyJson(r.O_target);
  tg["passive_angle_rad"] = r.angle_target;
  tg["passive_angle_deg"] = r.angle_target * 180 / M_PI;
  if (!r.active_targets.empty()) {
    OJson q;
    for (size_t k = 0; k < r.active_targets.size(); ++k) q[r.active_joints[k]] = r.active_targets[k];
    tg["active_joints_rad"] = q;
  }
  return tg;
}

/// The phases, their passive angles measured as the output's angles (theta_G - offset).
OJson phasesJson(const RecoveryResult& r) {
  OJson ph = OJson::array();
  for (const auto& p : r.phases) {
    OJson x;
    x["name"] = toString(p.kind);
    x["start_s"] = p.start_s;
    x["duration_s"] = p.duration_s;
    x["passive_angle_from_rad"] = p.theta_from_rad - r.body.offset_rad;
    x["passive_angle_to_rad"] = p.theta_to_rad - r.body.offset_rad;
    x["P_from_m"] = xyJson(p.P_from);
    x["P_to_m"] = xyJson(p.P_to);
    x["joint_from_m"] = xyJson(p.O_from);
    x["joint_to_m"] = xyJson(p.O_to);
    if (p.kind == RecoveryPhaseKind::Translate) x["distance_m"] = p.distance_m;
    x["round"] = p.round;
    ph.push_back(x);
  }
  return ph;
}

OJson simulationJson(const RecoveryResult& r) {
  OJson s;
  s["final_time_s"] = r.final_time_s;
  if (r.has_tool) s["final_tool_error_m"] = r.final_tool_error_m;
  s["final_joint_error_m"] = r.final_joint_error_m;
  s["final_angle_error_rad"] = r.final_angle_error_rad;
  s[r.has_tool ? "final_tool_speed_m_s" : "final_joint_speed_m_s"] = r.final_tool_speed_m_s;
  s["final_passive_rate_rad_s"] = r.final_passive_rate_rad_s;
  s["settle_time_s"] = optJson(r.settle_time_s);
  s["max_flatness_deviation_rad"] = r.max_flatness_deviation_rad;
  s["max_angle_tracking_error_rad"] = r.max_angle_tracking_error_rad;
  OJson pt = OJson::object(), ps = OJson::object();
  for (size_t k = 0; k < r.peak_torque.size(); ++k) pt[r.active_joints[k]] = r.peak_torque[k];
  for (size_t k = 0; k < r.peak_speed.size(); ++k) ps[r.active_joints[k]] = r.peak_speed[k];
  s["peak_torque_Nm"] = pt;
  s["peak_joint_speed_rad_s"] = ps;
  if (r.base_drives) {
    s["peak_base_speed_m_s"] = r.peak_base_speed_m_s;
    s["peak_base_acceleration_m_s2"] = r.peak_base_acceleration_m_s2;
    s["peak_yaw_rate_rad_s"] = r.peak_yaw_rate_rad_s;
    s["peak_wheel_torque_Nm"] = r.peak_wheel_torque_Nm;
    s["peak_wheel_speed_rad_s"] = r.peak_wheel_speed_rad_s;
  }
  return s;
}

// ---- the plot --------------------------------------------------------------------------------------
/// World x-y to the 600 x 600 plot area, equal scales, centred on the paths' box.
struct PlaneMap {
  Vector2d mid;
  double W, H, S;
  double X(double x) const { return W / 2 + (x - mid.x()) * S; }
  double Y(double y) const { return H / 2 - (y - mid.y()) * S; }
};

/// Every point the plot shows: the paths (tool, passive joint, base when it drives) and the targets.
std::vector<Vector2d> plotPoints(const RecoveryResult& r) {
  std::vector<Vector2d> pts;
  for (const auto& x : r.series) {
    pts.push_back(x.tool);
    pts.push_back(x.O);
    if (r.base_drives) pts.push_back({x.base_x, x.base_y});
  }
  pts.push_back(r.tool_target);
  pts.push_back(r.O_target);
  if (pts.empty()) pts.push_back(Vector2d::Zero());
  return pts;
}

Vector2d baseOf(const RecoverySample& x) { return Vector2d(x.base_x, x.base_y); }
Vector2d jointOf(const RecoverySample& x) { return x.O; }
Vector2d toolOf(const RecoverySample& x) { return x.tool; }

void pathLine(Svg& svg, const PlaneMap& pm, const std::vector<RecoverySample>& series, const std::string& color,
              Vector2d (*get)(const RecoverySample&)) {
  std::vector<std::pair<double, double>> px;
  for (const auto& x : series) {
    Vector2d p = get(x);
    px.emplace_back(pm.X(p.x()), pm.Y(p.y()));
  }
  svg.polyline(px, color);
}

/// Each limit with a value: the nominal run's peak / limit, the worst over the perturbed runs, and
/// the margin 1 - worst (negative: exceeded).
OJson limitMarginsJson(const RecoveryResult& r) {
  OJson a = OJson::array();
  for (size_t i = 0; i < r.limit_names.size(); ++i) {
    OJson x;
    x["limit"] = r.limit_names[i];
    x["value"] = r.limit_values[i];
    const double nominal = i < r.limit_ratio.size() ? r.limit_ratio[i] : 0.0;
    double worst = nominal;
    for (const auto& p : r.perturbed)
      if (i < p.limit_ratio.size()) worst = std::max(worst, p.limit_ratio[i]);
    x["nominal_peak_over_limit"] = nominal;
    x["worst_peak_over_limit"] = worst;
    x["margin"] = 1 - worst;
    a.push_back(x);
  }
  return a;
}

OJson robustnessJson(const RecoveryResult& r) {
  OJson j;
  j["nominal_recovered"] = r.nominal_recovered;
  OJson runs = OJson::array();
  for (const auto& p : r.perturbed) {
    OJson x;
    x["name"] = p.name;
    x["perturbation"] = p.what;
    x["recovered"] = p.recovered;
    x["verdict"] = p.verdict;
    if (p.final_tool_error_m >= 0) {
      x[r.has_tool ? "final_tool_error_m" : "final_joint_error_m"] = p.final_tool_error_m;
      x["final_angle_error_rad"] = p.final_angle_error_rad;
    }
    runs.push_back(x);
  }
  j["runs"] = runs;
  if (r.worst_perturbed_tool_error_m >= 0)
    j[r.has_tool ? "worst_perturbed_final_tool_error_m" : "worst_perturbed_final_joint_error_m"] = r.worst_perturbed_tool_error_m;
  return j;
}

}  // namespace

OJson toJson(const RecoveryResult& r) {
  OJson j;
  j["robot"] = r.robot;
  j["analysis"] = "recovery-plan";
  j["case"] = toString(r.kind);
  j["case_reason"] = r.case_reason;
  j["collision_link"] = r.collision_link;
  j["passive_joint"] = r.passive_joint;
  j["active_joints"] = r.active_joints;
  j["blocked_joints"] = r.blocked_joints;
  j["base"] = r.base_drives ? "drives" : "held";
  j["lumped_body"] = bodyJson(r.body);
  j["initial"] = initialJson(r);
  j["target"] = targetJson(r);
  j["phases"] = phasesJson(r);
  j["plan_time_s"] = r.plan_time_s;
  if (r.simulated) j["simulation"] = simulationJson(r);
  j["limits_checked"] = r.limits_checked;
  j["limits_unchecked"] = r.limits_unchecked;
  if (r.simulated) {
    j["control"] = toString(r.control);
    j["limit_margins"] = limitMarginsJson(r);
    if (!r.perturbed.empty()) j["robustness"] = robustnessJson(r);
  }
  j["recovered"] = r.recovered;
  j["verdict"] = r.verdict;
  j["warnings"] = r.warnings;
  return j;
}

Table toTable(const RecoveryResult& r) {
  Table t;
  t.header = {"case",
              "passive_joint",
              "mass_kg",
              "G_distance_m",
              "K_m",
              "plan_time_s",
              "final_tool_error_m",
              "final_angle_error_rad",
              "settle_time_s",
              "max_flatness_deviation_rad",
              "recovered"};
  std::vector<Table::Cell> c{toString(r.kind), r.passive_joint, r.body.mass_kg, r.body.G_distance_m, r.body.K_m, r.plan_time_s};
  if (r.simulated) {
    c.push_back(r.has_tool ? r.final_tool_error_m : r.final_joint_error_m);
    c.push_back(r.final_angle_error_rad);
    c.push_back(optCell(r.settle_time_s));
    c.push_back(r.max_flatness_deviation_rad);
  } else {
    for (int k = 0; k < 4; ++k) c.push_back("");
  }
  c.push_back(r.recovered ? "true" : "false");
  t.rows.push_back(std::move(c));
  return t;
}

std::string seriesCsv(const RecoveryResult& r) {
  Table t;
  t.header = {"t_s",
              "phase",
              "tool_x_m",
              "tool_y_m",
              "joint_x_m",
              "joint_y_m",
              "P_x_m",
              "P_y_m",
              "passive_angle_rad",
              "passive_angle_plan_rad",
              "passive_rate_rad_s",
              "flatness_deviation_rad"};
  for (const auto& n : r.active_joints) t.header.push_back("q_" + n + "_rad");
  for (const auto& n : r.active_joints) t.header.push_back("tau_" + n + "_Nm");
  const bool base = !r.series.empty() && (r.base_drives || r.series.front().base_x != 0 || r.series.front().base_y != 0);
  if (base) {
    for (const char* h : {"base_x_m", "base_y_m", "base_yaw_rad"}) t.header.push_back(h);
    if (r.base_drives)
      for (const char* h : {"v_m_s", "omega_rad_s", "wheel_torque_L_Nm", "wheel_torque_R_Nm"}) t.header.push_back(h);
  }
  for (const auto& x : r.series) {
    std::vector<Table::Cell> row{
        x.t,        x.phase >= 0 ? std::string(toString(r.phases[static_cast<size_t>(x.phase)].kind)) : std::string("hold"),
        x.tool.x(), x.tool.y(),
        x.O.x(),    x.O.y(),
        x.P.x(),    x.P.y(),
        x.angle,    x.angle_plan,
        x.rate};
    row.push_back(x.flat_dev >= 0 ? Table::Cell(x.flat_dev) : Table::Cell(""));
    for (double q : x.q_active) row.push_back(q);
    for (double tau : x.tau_active) row.push_back(tau);
    if (base) {
      for (double v : {x.base_x, x.base_y, x.base_yaw}) row.push_back(v);
      if (r.base_drives)
        for (double v : {x.v, x.omega, x.wheel_torque_L, x.wheel_torque_R}) row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string plotSvg(const RecoveryResult& r) {
  // The paths in the plane, equal axis scales: tool (red), passive joint (blue), base (black).
  const std::vector<Vector2d> pts = plotPoints(r);
  Vector2d lo = pts.front(), hi = pts.front();
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-3}) * 1.1;
  const double W = 600, H = 600, M = 60;
  const PlaneMap pm{(lo + hi) / 2, W, H, (W - 2 * M) / span};
  Svg svg(600, 640);
  svg.raw("<text x=\"300\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Recovery (" + std::string(toString(r.kind)) + ", passive " +
          r.passive_joint + "): paths in the x-y plane, " + Svg::num(span / 1.1) + " m across</text>\n");
  if (r.base_drives) pathLine(svg, pm, r.series, "black", baseOf);
  pathLine(svg, pm, r.series, "#1f5fbf", jointOf);
  if (r.has_tool) pathLine(svg, pm, r.series, "#c0392b", toolOf);
  if (r.has_tool) svg.circle(pm.X(r.tool_target.x()), pm.Y(r.tool_target.y()), 5, "#c0392b");
  svg.circle(pm.X(r.O_target.x()), pm.Y(r.O_target.y()), 5, "#1f5fbf");
  svg.raw("<text x=\"20\" y=\"610\" fill=\"#c0392b\">tool</text><text x=\"70\" y=\"610\" fill=\"#1f5fbf\">passive joint</text>");
  if (r.base_drives) svg.raw("<text x=\"170\" y=\"610\">base centre</text>");
  svg.raw("<text x=\"270\" y=\"610\">circles: targets</text>\n");
  return svg.str();
}

}  // namespace hstool
