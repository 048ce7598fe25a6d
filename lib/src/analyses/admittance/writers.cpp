// admittance writers: the JSON report, the table of the methods and the series CSV (whole or streamed
// in pieces) (docs/formats.md "admittance").
#include <functional>
#include <string>

#include "hstool/analyses/admittance.hpp"

namespace hstool {

OJson toJson(const AdmittanceResult& r) {
  OJson j;
  j["robot"] = r.robot;
  j["analysis"] = "admittance";
  j["input"] = r.input.description;
  j["mode"] = r.input.inverse ? "inverse (the force for the hand's velocity)" : "forward (the velocity for the force)";
  j["duration_s"] = r.input.duration();
  j["control_period_s"] = r.params.T_s;
  OJson p;
  p["beta_s"] = r.params.beta_s;
  p["epsilon"] = r.params.epsilon;
  p["mu_m_per_Ns"] = r.params.mu_m_per_Ns;
  p["C0_Ns_per_m"] = r.params.C0_Ns_per_m;
  p["C_range_Ns_per_m"] = OJson::array({r.params.fuzzy.C_min_Ns_per_m, r.params.fuzzy.C_max_Ns_per_m});
  p["z_mass_kg"] = r.params.Mz_kg;
  p["z_damping_Ns_per_m"] = r.params.Bz_Ns_per_m;
  p["z_stiffness_N_per_m"] = r.params.Kz_N_per_m;
  j["params"] = p;
  OJson ms = OJson::array();
  for (const auto& m : r.methods) {
    OJson x;
    x["method"] = toString(m.method);
    x["description"] = describe(m.method);
    x["max_force_N"] = m.max_force_N;
    x["mean_force_N"] = m.mean_force_N;
    x["max_speed_m_s"] = m.max_speed_m_s;
    x["mean_speed_m_s"] = m.mean_speed_m_s;
    x["damping_range_Ns_per_m"] = OJson::array({m.C_min, m.C_max});
    x["mass_range_kg"] = OJson::array({m.M_min, m.M_max});
    x["max_feedforward_m_s"] = m.max_feedforward_m_s;
    x["max_z_force_N"] = m.max_z_force_N;
    x["max_z_speed_m_s"] = m.max_z_speed_m_s;
    x["max_z_deflection_m"] = m.max_z_deflection_m;
    if (r.input.inverse) x["max_inverse_residual_m_s"] = m.max_inverse_residual_m_s;
    if (m.platform) {  // seed 003 eq. 47-48
      const PlatformMotion& pm = *m.platform;
      x["velocity_split"] =
          OJson{{"equations", "seed 003 eq. 47-48: the tool's horizontal velocity to the platform (v, omega), the vertical to the arm"},
                {"platform", OJson{{"final_x_m", pm.final_x_m},
                                   {"final_y_m", pm.final_y_m},
                                   {"final_yaw_rad", pm.final_yaw_rad},
                                   {"distance_m", pm.distance_m},
                                   {"max_forward_speed_m_s", pm.max_forward_speed_m_s},
                                   {"min_forward_speed_m_s", pm.min_forward_speed_m_s},
                                   {"max_yaw_rate_rad_s", pm.max_yaw_rate_rad_s},
                                   {"max_tool_tracking_error_m", pm.max_tool_tracking_error_m},
                                   {"heading_held_s", pm.heading_held_s}}},
                {"arm", OJson{{"max_joint_speed_rad_s", pm.max_arm_joint_speed_rad_s},
                              {"max_lateral_offset_m", pm.max_arm_lateral_offset_m},
                              {"final_z_deflection_m", pm.final_z_deflection_m}}}};
    }
    x["warnings"] = m.warnings;
    ms.push_back(x);
  }
  j["methods"] = ms;
  return j;
}

Table toTable(const AdmittanceResult& r) {
  Table t;
  t.header = {"method",         "max_force_N",    "mean_force_N", "max_speed_m_s", "mean_speed_m_s",
              "C_min_Ns_per_m", "C_max_Ns_per_m", "M_min_kg",     "M_max_kg"};
  for (const auto& m : r.methods)
    t.rows.push_back(
        {toString(m.method), m.max_force_N, m.mean_force_N, m.max_speed_m_s, m.mean_speed_m_s, m.C_min, m.C_max, m.M_min, m.M_max});
  return t;
}

namespace {
// the series CSV in pieces of at most 4096 rows (a table of every row would take about 1 kB a row)
void seriesCsvPieces(const AdmittanceResult& r, const std::function<void(const std::string&)>& put) {
  Table t;
  t.header = {"method",      "t_s",         "Fx_N",  "Fy_N",  "Fz_N",      "vx_m_s",    "vy_m_s",   "vz_m_s",
              "Cx_Ns_per_m", "Cy_Ns_per_m", "Mx_kg", "My_kg", "dvf_x_m_s", "dvf_y_m_s", "dvf_z_m_s"};
  const bool split = !r.methods.empty() && r.methods[0].platform;  // seed 003 eq. 47-48's platform columns
  if (split)
    for (const char* c : {"base_x_m", "base_y_m", "base_yaw_rad", "base_v_m_s", "base_omega_rad_s"}) t.header.push_back(c);
  bool header = true;
  auto flush = [&] {
    put(toCsvText(t, header));
    header = false;
    t.rows.clear();
  };
  for (const auto& m : r.methods) {
    const auto& s = m.series;
    for (size_t k = 0; k < s.t.size(); ++k) {
      t.rows.push_back({toString(m.method), s.t[k], s.F[k].x(), s.F[k].y(), s.F[k].z(), s.v[k].x(), s.v[k].y(), s.v[k].z(), s.C[k].x(),
                        s.C[k].y(), s.M[k].x(), s.M[k].y(), s.dvf[k].x(), s.dvf[k].y(), s.dvf[k].z()});
      if (split)
        for (double x : {s.base_pose[k].x(), s.base_pose[k].y(), s.base_pose[k].z(), s.base_cmd[k].x(), s.base_cmd[k].y()})
          t.rows.back().push_back(x);
      if (t.rows.size() == 4096) flush();
    }
  }
  if (header || !t.rows.empty()) flush();
}
}  // namespace

std::string seriesCsv(const AdmittanceResult& r) {
  std::string out;
  seriesCsvPieces(r, [&](const std::string& piece) { out += piece; });
  return out;
}

void writeSeriesCsv(const AdmittanceResult& r, const std::string& path) {
  TextSink sink(path);
  seriesCsvPieces(r, [&](const std::string& piece) { sink.write(piece); });
  sink.close();
}

}  // namespace hstool
