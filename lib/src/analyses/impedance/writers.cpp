// impedance writers: the JSON report, the one-row table and the series CSV (docs/formats.md "impedance").
#include "hstool/analyses/impedance.hpp"

namespace hstool {

OJson toJson(const ImpedanceResult& r) {
  OJson j;
  j["robot"] = r.robot;
  j["analysis"] = "impedance";
  j["point_link"] = r.link;
  j["task_axes"] = r.task_axes;
  OJson d;
  d["task_inertia"] = toJson(r.Lambda);
  d["stiffness"] = toJson(r.K);
  d["damping"] = toJson(r.D);
  d["damping_ratio"] = r.zeta;
  d["modal_natural_frequencies_rad_s"] = toJson(Eigen::VectorXd(r.dd.omega));
  Eigen::VectorXd tc = (r.zeta * r.dd.omega).cwiseInverse();
  d["modal_time_constants_s"] = toJson(tc);
  d["mode_shapes"] = toJson(r.dd.modes);
  j["design"] = d;
  OJson p;
  p["apparent_mass_kg"] = r.apparent_mass_kg;
  p["time_constant_s"] = r.predicted_time_constant_s >= 0 ? OJson(r.predicted_time_constant_s) : OJson(nullptr);
  p["overshoot_percent"] = r.predicted_overshoot_percent;
  j["prediction_1dof"] = p;
  OJson pl;
  pl["time_constant_s"] = r.linear_time_constant_s >= 0 ? OJson(r.linear_time_constant_s) : OJson(nullptr);
  pl["overshoot_percent"] = r.linear_overshoot_percent;
  j["prediction_linear"] = pl;
  OJson s;
  s["time_constant_s"] = r.reached_63 ? OJson(r.time_constant_s) : OJson(nullptr);
  s["rise_time_10_90_s"] = r.rise_time_s >= 0 ? OJson(r.rise_time_s) : OJson(nullptr);
  s["overshoot_percent"] = r.overshoot_percent;
  s["settling_time_2pct_s"] = optJson(r.settling_time_s);
  s["steady_state_error_m"] = r.steady_state_error_m;
  s["steady_state_error_rad"] = r.steady_state_error_rad;
  s["max_off_axis_m"] = r.max_off_axis_m;
  s["platform_displacement_m"] = r.platform_displacement_m;
  s["redundant"] = r.redundant;
  s["max_null_space_speed_rad_s"] = r.max_null_space_speed_rad_s;
  s["final_null_space_motion_rad"] = r.final_null_space_motion_rad;
  OJson pt;
  for (size_t k = 0; k < r.joints.size(); ++k) pt[r.joints[k]] = r.peak_torque_Nm[k];
  s["peak_impedance_torque_Nm"] = pt;
  j["step_response"] = s;
  if (!r.energy_J.empty()) {  // the potentials are on (eq. 17, 11-13; eq. 21-23)
    OJson pr;
    pr["main_task"] = r.main_space_terms;
    pr["null_space"] = r.null_space_terms;
    j["task_priorities"] = pr;
    OJson po;
    po["min_manipulability"] = r.min_manipulability;
    po["min_limit_distance"] = r.min_limit_joint.empty() ? OJson(nullptr) : OJson(r.min_limit_distance);
    po["min_limit_joint"] = r.min_limit_joint.empty() ? OJson(nullptr) : OJson(r.min_limit_joint);
    po["min_pair_distance_m"] = optJson(r.min_pair_distance_m);
    po["energy_initial_J"] = r.energy_J.front();
    po["energy_final_J"] = r.energy_J.back();
    po["max_energy_increase_J"] = r.energy_note.empty() ? OJson(r.max_energy_increase_J) : OJson(nullptr);
    if (!r.energy_note.empty()) po["energy_note"] = r.energy_note;
    j["potentials"] = po;
  }
  j["warnings"] = r.warnings;
  return j;
}

Table toTable(const ImpedanceResult& r) {
  Table t;
  t.header = {"apparent_mass_kg",     "predicted_time_constant_s", "time_constant_s",
              "rise_time_10_90_s",    "overshoot_percent",         "settling_time_2pct_s",
              "steady_state_error_m", "platform_displacement_m",   "max_null_space_speed_rad_s"};
  t.rows.push_back({r.apparent_mass_kg, r.predicted_time_constant_s, r.reached_63 ? Table::Cell(r.time_constant_s) : Table::Cell(""),
                    r.rise_time_s >= 0 ? Table::Cell(r.rise_time_s) : Table::Cell(""), r.overshoot_percent, optCell(r.settling_time_s),
                    r.steady_state_error_m, r.platform_displacement_m, r.max_null_space_speed_rad_s});
  return t;
}

std::string seriesCsv(const ImpedanceResult& r) {
  Table t;
  t.header = {"t_s", "progress", "tool_x_m", "tool_y_m", "tool_z_m", "base_x_m", "base_y_m", "base_yaw_rad", "null_space_speed_rad_s"};
  const bool pot = !r.energy_J.empty();                // with the potentials: energy, manipulability, nearest limit
  const bool lim = pot && !r.min_limit_joint.empty();  // min_limit_distance only when some arm joint has limits (JSON null otherwise)
  if (pot) t.header.insert(t.header.end(), {"energy_J", "manipulability"});
  if (lim) t.header.push_back("min_limit_distance");
  for (size_t k = 0; k < r.t.size(); ++k) {
    t.rows.push_back(
        {r.t[k], r.progress[k], r.tool[k].x(), r.tool[k].y(), r.tool[k].z(), r.base[k].x(), r.base[k].y(), r.base[k].z(), r.null_speed[k]});
    if (pot) t.rows.back().insert(t.rows.back().end(), {r.energy_J[k], r.manipulability[k]});
    if (lim) t.rows.back().push_back(r.limit_distance[k]);
  }
  return toCsvText(t);
}

}  // namespace hstool
