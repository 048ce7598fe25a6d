// manipulability: the "manipulability" block read and validated (docs/formats.md).
#include <cmath>

#include "hstool/analyses/manipulability.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {

/// The point (default: the tool), link frame.
void readPoint(const RobotModel& r, JsonView& v, ManipulabilityOptions& o) {
  if (auto p = v.get("point")) {
    p->requireObject();
    o.link = p->string("link");
    if (r.linkIndex(o.link) < 0) p->failKey("link", unknownName("link", o.link, r.linkNames()));
    o.point_link_m = p->vec3("xyz", Eigen::Vector3d::Zero());
    p->finish();
  } else {
    if (!r.tool) v.fail("the robot has no tool point: give \"point\": {link, xyz}");
    o.link = r.tool->link;
    o.point_link_m = r.tool->offset.p;
  }
}

/// The unit directions (world) of the effective masses (default: x, y, z) and the held joints.
void readDirectionsAndLocked(const RobotModel& r, JsonView& v, ManipulabilityOptions& o) {
  if (auto ds = v.get("directions")) {
    for (size_t i = 0; i < ds->size(); ++i) {
      JsonView d = (*ds)[i];
      if (d.size() != 3) d.fail("expected [x, y, z]");
      Eigen::Vector3d u(d[0].number(), d[1].number(), d[2].number());
      if (u.norm() < 1e-12) d.fail("a zero direction has no effective mass");
      o.directions.push_back(u.normalized());
    }
  } else {
    o.directions = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  }
  if (auto lk = v.get("locked"))
    for (size_t i = 0; i < lk->size(); ++i) {
      std::string n = (*lk)[i].string();
      int j = r.jointIndex(n);
      if (j < 0) (*lk)[i].fail(unknownName("joint", n, r.jointNames()));
      o.locked_joints.push_back(j);
    }
}

/// W_lim (seed 003 eq. 30): given, else diag(1 / tau_lim) when every joint has a torque limit, else
/// none with the reason (where it can be given).
void readWLim(const Scenario& sc, JsonView& v, ManipulabilityOptions& o) {
  const RobotModel& r = sc.robot;
  const size_t n = r.dof();
  Eigen::VectorXd W = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (auto w = v.numbers("W_lim", n)) {
    for (size_t i = 0; i < n; ++i) {
      if (!((*w)[i] > 0)) v.child("W_lim")[i].fail("must be > 0");
      W[static_cast<Eigen::Index>(i)] = (*w)[i];
    }
    o.W_lim = W;
    return;
  }
  std::string missing;  // seed 003 eq. 30: W_lim = diag(1 / tau_lim)
  for (size_t i = 0; i < n; ++i) {
    if (r.joints[i].limits.torque > 0)
      W[static_cast<Eigen::Index>(i)] = 1.0 / r.joints[i].limits.torque;
    else
      missing += (missing.empty() ? "'" : ", '") + r.joints[i].name + "'";
  }
  if (missing.empty()) {
    o.W_lim = W;
    return;
  }
  // where W_lim can be given: the scenario's block, or (a robot file) the joints' torque limits
  const std::string how = sc.is_robot_file ? "give the joints' limits.torque (--set joints.N.limits.torque=...), or use a scenario with "
                                             "\"manipulability\": {\"W_lim\": [...]}"
                                           : "give \"manipulability\": {\"W_lim\": [one per joint]} in the scenario (or --set "
                                             "manipulability.W_lim=[...]) or the joints' limits.torque";
  const bool one = missing.find(',') == std::string::npos;
  o.W_lim_missing = "W_lim (seed 003 eq. 30, diag(1/tau_lim)), and joint" + std::string(one ? " " : "s ") + missing +
                    (one ? " has" : " have") + " no torque limit; " + how;
}

/// The optimizer's report (seed 003 sec. 5.3, Table 4): the tool load, a reference posture, the
/// threshold of the F1 warning.
void readOptimizerReport(const RobotModel& r, JsonView& v, ManipulabilityOptions& o) {
  if (auto f = v.vec3("tool_load_N")) {
    if (f->norm() > 1e6) v.failKey("tool_load_N", "|F| must be <= 1e6 N");
    o.tool_load_N = *f;
  }
  if (auto rp = v.get("reference_posture")) {
    rp->requireObject();
    o.reference_name = rp->string("name", "reference");
    if (o.reference_name == "before" || o.reference_name == "after")
      rp->failKey("name", "'" + o.reference_name + "' is the optimizer's own posture name; choose another");
    auto q = rp->numbers("q", r.dof(), true);
    if (!q) rp->fail("needs \"q\" (rad) or \"q_deg\": one value per joint");
    for (size_t i = 0; i < q->size(); ++i) {
      const auto& L = r.joints[i].limits;
      if ((*q)[i] < L.lower - 1e-12 || (*q)[i] > L.upper + 1e-12)
        rp->failKey(rp->has("q") ? "q" : "q_deg", "joint '" + r.joints[i].name + "' at " + fmtNum((*q)[i]) +
                                                      " rad is outside its limits [" + fmtNum(L.lower) + ", " + fmtNum(L.upper) + "]");
    }
    o.reference_q_rad = Eigen::Map<const Eigen::VectorXd>(q->data(), static_cast<Eigen::Index>(q->size()));
    rp->finish();
  }
  o.F1_drop_warning = v.numberIn("F1_drop_warning", 0.5, 0.0, 1.0);
}

}  // namespace

ManipulabilityOptions parseManipulabilityOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  ManipulabilityOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("manipulability");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/manipulability");
  v.requireObject();
  o.axes = readTaskAxes(v, "axes", {TaskAxes::All, TaskAxes::Trans, TaskAxes::Rot, TaskAxes::XY, TaskAxes::Planar}, TaskAxes::All);
  readPoint(r, v, o);
  readDirectionsAndLocked(r, v, o);
  if (auto k = v.numbers("K_opt_diag", 3)) {
    for (int i = 0; i < 3; ++i)
      if (!((*k)[static_cast<size_t>(i)] > 0)) v.child("K_opt_diag")[static_cast<size_t>(i)].fail("must be > 0");
    o.K_opt_N_per_m = Eigen::Vector3d((*k)[0], (*k)[1], (*k)[2]).asDiagonal();
  }
  if (auto d = v.vec3("delta")) {
    if (d->norm() < 1e-12) v.failKey("delta", "a zero direction");
    o.delta = d->normalized();
  }
  readWLim(sc, v, o);
  if (auto w = v.numbers("weights", 3)) {
    o.w1 = (*w)[0];
    o.w2 = (*w)[1];
    o.w3 = (*w)[2];
  }
  if (auto a = v.numbers("normalizers", 3)) {
    o.a1 = (*a)[0];
    o.a2 = (*a)[1];
    o.a3 = (*a)[2];
  }
  o.k_s = v.number("k_s", 1.0, Check::NonNegative);
  o.m_0 = v.number("m_0", 0.01, Check::Positive);
  readOptimizerReport(r, v, o);
  v.finish();
  return o;
}

}  // namespace hstool
