// manipulability: the indices and the posture optimization as JSON and CSV rows (docs/formats.md).
#include "hstool/analyses/manipulability.hpp"

namespace hstool {

OJson manipulabilityToJson(const RobotModel& robot, const ManipulabilityResult& r) {
  OJson j;
  j["jacobian_rows"] = r.rows == 6 ? "v_x, v_y, v_z, w_x, w_y, w_z (world)" : (r.rows == 3 ? "3 rows of [v; w] (world)" : "");
  j["jacobian"] = toJson(r.J);
  j["singular_values"] = toJson(r.singular_values);
  j["principal_axes"] = toJson(r.principal_axes);
  j["yoshikawa"] = r.yoshikawa;
  j["condition_number"] = optJson(r.condition);
  j["inverse_condition"] = r.inverse_condition;
  j["sigma_min"] = r.sigma_min;
  j["dynamic_manipulability"] = r.dynamic_manipulability;
  j["lambda"] = r.lambda ? toJson(*r.lambda) : OJson(nullptr);
  OJson em = OJson::array();
  for (const auto& [u, m] : r.effective_masses)
    em.push_back(OJson{{"direction", OJson::array({u.x(), u.y(), u.z()})}, {"effective_mass_kg", optJson(m)}});
  j["effective_masses"] = em;
  OJson gt = OJson::object();
  for (size_t i = 0; i < robot.joints.size(); ++i)
    gt[robot.joints[i].name] =
        OJson{{"gravity_torque_Nm", r.gravity_torques[static_cast<Eigen::Index>(i)]}, {"ratio_to_limit", optJson(r.gravity_ratio[i])}};
  j["gravity"] = gt;
  if (r.whole_body_jacobian) {
    j["whole_body_jacobian"] = toJson(*r.whole_body_jacobian);
    j["whole_body_columns"] = r.whole_body_columns;
  }
  j["gravity_torque_norm_Nm"] = r.gravity_torques.norm();
  j["seed003"] = OJson{{"F1", r.F1}, {"F2", optJson(r.F2)}, {"F3", r.F3}, {"F", optJson(r.F)}};
  j["singularity_potential"] = r.singularity_potential;
  j["notes"] = r.notes;
  return j;
}

namespace {

OJson optArray(const std::vector<std::optional<double>>& v) {
  OJson a = OJson::array();
  for (const auto& x : v) a.push_back(optJson(x));
  return a;
}

/// per joint: the torque's sign flipped (a relative magnitude change cannot show it); false where either is ~0 (<= 1e-6 of its norm)
OJson signChanged(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  OJson r = OJson::array();
  for (Eigen::Index i = 0; i < a.size(); ++i)
    r.push_back(a[i] * b[i] < 0 && std::abs(a[i]) > 1e-6 * a.norm() && std::abs(b[i]) > 1e-6 * b.norm());
  return r;
}

/// seed 003 Table 4: the torques per posture and their relative changes against "before".
OJson torquesToJson(const PostureOptimization& r) {
  const Eigen::Vector3d& load = r.tool_load_N;
  OJson j;
  j["load_force_N"] = OJson::array({load.x(), load.y(), load.z()});
  j["convention"] = "holding torques: no_load = g(q); with_load = g(q) - J_v^T load_force_N (the load's force on the tool, world)";
  OJson ps = OJson::array();
  for (const auto& t : r.torques)
    ps.push_back(OJson{{"name", t.name},
                       {"q_rad", toJson(t.q_rad)},
                       {"no_load_Nm", toJson(t.no_load_Nm)},
                       {"no_load_norm_Nm", t.no_load_Nm.norm()},
                       {"with_load_Nm", toJson(t.with_load_Nm)},
                       {"with_load_norm_Nm", t.with_load_Nm.norm()},
                       {"exceeds_torque_limit", t.exceeds_torque_limit}});
  j["postures"] = ps;
  OJson ch = OJson::array();
  for (size_t i = 1; i < r.torques.size(); ++i) {
    const LoadedTorques &a = r.torques[0], &b = r.torques[i];
    auto rel = [](double x, double y) { return x > 0 ? OJson(y / x - 1) : OJson(nullptr); };
    ch.push_back(OJson{{"from", a.name},
                       {"to", b.name},
                       {"no_load_per_joint", optArray(relativeMagnitudeChange(a.no_load_Nm, b.no_load_Nm))},
                       {"no_load_norm", rel(a.no_load_Nm.norm(), b.no_load_Nm.norm())},
                       {"with_load_per_joint", optArray(relativeMagnitudeChange(a.with_load_Nm, b.with_load_Nm))},
                       {"with_load_norm", rel(a.with_load_Nm.norm(), b.with_load_Nm.norm())},
                       {"no_load_sign_changed", signChanged(a.no_load_Nm, b.no_load_Nm)},
                       {"with_load_sign_changed", signChanged(a.with_load_Nm, b.with_load_Nm)}});
  }
  j["relative_change"] = ch;
  return j;
}

}  // namespace

OJson optimizationToJson(const RobotModel& robot, const PostureOptimization& r) {
  auto side = [&](const RobotState& s, const ManipulabilityResult& m) {
    OJson j;
    j["q_rad"] = toJson(s.q);
    if (robot.base.moving()) j["base"] = OJson{{"x_m", s.base_x}, {"y_m", s.base_y}, {"yaw_rad", s.base_yaw}};
    j["F1"] = m.F1;
    j["F2"] = optJson(m.F2);
    j["F3"] = m.F3;
    j["F"] = optJson(m.F);
    j["gravity_torques_Nm"] = toJson(m.gravity_torques);
    j["gravity_torque_norm_Nm"] = m.gravity_torques.norm();
    j["yoshikawa"] = m.yoshikawa;
    return j;
  };
  OJson j;
  j["before"] = side(r.before, r.indices_before);
  j["after"] = side(r.after, r.indices_after);
  j["gravity_torque_norm_change"] = r.indices_before.gravity_torques.norm() > 0
                                        ? r.indices_after.gravity_torques.norm() / r.indices_before.gravity_torques.norm() - 1
                                        : 0.0;
  j["tool_position_error_m"] = r.position_error_m;
  j["tool_orientation_error_rad"] = r.orientation_error_rad;
  j["iterations"] = r.iterations;
  j["stopped_by"] = r.stopped_by;
  OJson oc;
  for (const auto& [k, v] : r.objective_changes) oc[k] = optJson(v);
  j["objective_changes"] = oc;
  j["warnings"] = r.warnings;
  j["joint_torques"] = torquesToJson(r);
  return j;
}

std::vector<std::string> manipulabilityCsvHeader() {
  return {"yoshikawa",
          "condition_number",
          "inverse_condition",
          "sigma_min",
          "dynamic_manipulability",
          "gravity_torque_norm_Nm",
          "F1",
          "F2",
          "F3",
          "F",
          "singularity_potential"};
}

std::vector<Table::Cell> manipulabilityCsvRow(const ManipulabilityResult& r) {
  return {r.yoshikawa,
          optCell(r.condition),
          r.inverse_condition,
          r.sigma_min,
          r.dynamic_manipulability,
          r.gravity_torques.norm(),
          r.F1,
          optCell(r.F2),
          r.F3,
          optCell(r.F),
          r.singularity_potential};
}

}  // namespace hstool
