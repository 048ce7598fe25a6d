#include "hstool/analyses/info.hpp"

#include "hstool/multibody/multibody.hpp"

namespace hstool {

InfoResult analyseInfo(const RobotModel& robot, const RobotState& state) {
  Multibody mb(robot);
  mb.setState(state);
  InfoResult r;
  r.coordinates = mb.coordinateNames();
  r.q = state.q;
  r.total_mass_kg = robot.totalMass();
  r.mass_matrix = mb.rigidMassMatrix();
  r.mass_matrix_with_drives = mb.massMatrix();
  r.gravity_torques = mb.gravityTorques();
  if (robot.tool) {
    r.has_tool = true;
    r.tool_world_m = mb.toolInWorld();
    r.tool_arm_base_m = mb.worldToArmBase(r.tool_world_m);
    r.tool_jacobian = mb.frameJacobian(robot.tool->link, robot.tool->offset.p);
  }
  return r;
}

namespace {
OJson vec3(const Eigen::Vector3d& v) { return OJson::array({v.x(), v.y(), v.z()}); }

OJson transformJson(const Transform& X) {
  Eigen::Vector3d rpy = X.R.eulerAngles(2, 1, 0).reverse();  // URDF roll, pitch, yaw
  return OJson{{"xyz_m", vec3(X.p)}, {"rpy_rad", vec3(rpy)}};
}
/// The joints' part of `hs-tool info`'s JSON.
OJson jointsJson(const RobotModel& robot, const InfoResult& r) {
  OJson joints = OJson::array();
  for (size_t i = 0; i < robot.joints.size(); ++i) {
    const Joint& jt = robot.joints[i];
    bool rev = jt.type == JointType::Revolute;
    OJson o{{"name", jt.name},
            {"type", toString(jt.type)},
            {"mode", toString(jt.mode)},
            {"parent", jt.parent},
            {"child", jt.child},
            {"axis", vec3(jt.axis)},
            {rev ? "q_rad" : "q_m", r.q[static_cast<Eigen::Index>(i)]}};
    if (jt.mode == JointMode::Hybrid) o["release_time_s"] = jt.release_time;
    if (jt.mode == JointMode::Compliant) o[rev ? "stiffness_Nm_per_rad" : "stiffness_N_per_m"] = jt.stiffness;
    if (jt.damping > 0) o[rev ? "damping_Nms_per_rad" : "damping_Ns_per_m"] = jt.damping;
    if (jt.limits.torque > 0) o[rev ? "torque_limit_Nm" : "force_limit_N"] = jt.limits.torque;
    if (jt.drive) o["drive_reflected_inertia_kg_m2"] = jt.drive->reflected_inertia;
    joints.push_back(o);
  }
  return joints;
}
}  // namespace

OJson toJson(const RobotModel& robot, const InfoResult& r) {
  OJson j;
  j["robot"] = robot.name;
  j["source"] = robot.source;
  j["file"] = robot.file;
  j["dof_arm"] = static_cast<int>(robot.dof());
  j["dof_total"] = static_cast<int>(r.coordinates.size());
  j["coordinates"] = r.coordinates;
  j["total_mass_kg"] = r.total_mass_kg;
  j["gravity_m_per_s2"] = vec3(robot.gravity);
  OJson base;
  base["type"] = toString(robot.base.type);
  if (robot.base.moving()) {
    base["mass_kg"] = robot.base.mass;
    if (robot.base.type == BaseType::DiffDrive) {
      base["wheel_radius_m"] = robot.base.wheel_radius;
      base["track_m"] = robot.base.track;
      base["note"] =
          "modelled as a planar (x, y, yaw) mobilizer with a no-slip constraint (no velocity along the wheel axle at the base origin) "
          "wherever the base moves freely: every effective mass with the base free and impact with base = free; manipulability and "
          "recovery-plan command it in (v, omega)";
    }
    OJson wheels = OJson::array();
    for (const auto& w : robot.base.reaction_wheels)
      wheels.push_back(
          OJson{{"name", w.name}, {"axis", vec3(w.axis)}, {"spin_inertia_kg_m2", w.spin_inertia}, {"max_torque_Nm", w.max_torque}});
    if (!wheels.empty()) base["reaction_wheels"] = wheels;
  }
  base["mount"] = transformJson(robot.base.mount);
  j["base"] = base;
  OJson links = OJson::array();
  for (const auto& l : robot.links) {
    OJson lj{{"name", l.name},
             {"mass_kg", l.mass},
             {"com_m", vec3(l.com)},
             {"inertia_about_com_kg_m2", OJson{{"ixx", l.inertia.ixx},
                                               {"iyy", l.inertia.iyy},
                                               {"izz", l.inertia.izz},
                                               {"ixy", l.inertia.ixy},
                                               {"ixz", l.inertia.ixz},
                                               {"iyz", l.inertia.iyz}}}};
    if (l.cover)
      lj["cover"] =
          OJson{{"thickness_m", l.cover->thickness}, {"stiffness_N_per_m", l.cover->stiffness}, {"damping_Ns_per_m", l.cover->damping}};
    links.push_back(lj);
  }
  j["links"] = links;
  j["joints"] = jointsJson(robot, r);
  if (r.has_tool) {
    j["tool"] = OJson{{"link", robot.tool->link},
                      {"position_world_m", vec3(r.tool_world_m)},
                      {"position_arm_base_m", vec3(r.tool_arm_base_m)},
                      {"jacobian_rows", "v_x, v_y, v_z (m/s), w_x, w_y, w_z (rad/s); world frame; columns = coordinates"},
                      {"jacobian", toJson(r.tool_jacobian)}};
  }
  j["mass_matrix"] = toJson(r.mass_matrix);
  j["mass_matrix_with_drives"] = toJson(r.mass_matrix_with_drives);
  j["gravity_torques"] = toJson(r.gravity_torques);
  j["units"] =
      "SI: rad, m, kg, N m (revolute) / N (prismatic); mass_matrix (the links alone; mass_matrix_with_drives adds the reflected inertia "
      "n^2 I_r of each active, hybrid or compliant joint's drive on its diagonal) in kg m^2, kg m or kg by coordinate pair";
  return j;
}

Table toTable(const InfoResult& r) {
  Table t;
  t.header = {"coordinate", "gravity_torque"};
  for (const auto& c : r.coordinates) t.header.push_back("M_" + c);
  if (r.has_tool)
    for (const char* c : {"J_vx", "J_vy", "J_vz", "J_wx", "J_wy", "J_wz"}) t.header.push_back(c);
  const size_t nu = r.coordinates.size();
  for (size_t i = 0; i < nu; ++i) {
    std::vector<Table::Cell> row;
    row.emplace_back(r.coordinates[i]);
    row.push_back(r.gravity_torques[static_cast<Eigen::Index>(i)]);
    for (size_t k = 0; k < nu; ++k) row.push_back(r.mass_matrix(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)));
    if (r.has_tool)
      for (int k = 0; k < 6; ++k) row.push_back(r.tool_jacobian(k, static_cast<Eigen::Index>(i)));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace hstool
