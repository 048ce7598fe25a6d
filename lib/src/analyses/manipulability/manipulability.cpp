#include "hstool/analyses/manipulability.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

ManipulabilityOptions parseManipulabilityOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  ManipulabilityOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("manipulability");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/manipulability");
  v.requireObject();
  o.axes = v.choice("axes", {"all", "trans", "rot", "xy", "planar"}, "all");
  if (auto p = v.get("point")) {
    p->requireObject();
    o.link = p->string("link");
    if (r.linkIndex(o.link) < 0) p->failKey("link", unknownName("link", o.link, r.linkNames()));
    o.point_link = p->vec3("xyz", Eigen::Vector3d::Zero());
    p->finish();
  } else {
    if (!r.tool) v.fail("the robot has no tool point: give \"point\": {link, xyz}");
    o.link = r.tool->link;
    o.point_link = r.tool->offset.p;
  }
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
  if (auto k = v.numbers("K_opt_diag", 3)) {
    for (int i = 0; i < 3; ++i)
      if (!((*k)[static_cast<size_t>(i)] > 0)) v.child("K_opt_diag")[static_cast<size_t>(i)].fail("must be > 0");
    o.K_opt = Eigen::Vector3d((*k)[0], (*k)[1], (*k)[2]).asDiagonal();
  }
  if (auto d = v.vec3("delta")) {
    if (d->norm() < 1e-12) v.failKey("delta", "a zero direction");
    o.delta = d->normalized();
  }
  const size_t n = r.dof();
  Eigen::VectorXd W = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (auto w = v.numbers("W_lim", n)) {
    for (size_t i = 0; i < n; ++i) {
      if (!((*w)[i] > 0)) v.child("W_lim")[i].fail("must be > 0");
      W[static_cast<Eigen::Index>(i)] = (*w)[i];
    }
    o.W_lim = W;
  } else {
    std::string missing;  // seed 003 eq. 30: W_lim = diag(1 / tau_lim)
    for (size_t i = 0; i < n; ++i) {
      if (r.joints[i].limits.torque > 0) W[static_cast<Eigen::Index>(i)] = 1.0 / r.joints[i].limits.torque;
      else missing += (missing.empty() ? "'" : ", '") + r.joints[i].name + "'";
    }
    if (missing.empty()) {
      o.W_lim = W;
    } else {
      // where W_lim can be given: the scenario's block, or (a robot file) the joints' torque limits
      const std::string how = sc.is_robot_file
                                  ? "give the joints' limits.torque (--set joints.N.limits.torque=...), or use a scenario with \"manipulability\": {\"W_lim\": [...]}"
                                  : "give \"manipulability\": {\"W_lim\": [one per joint]} in the scenario (or --set manipulability.W_lim=[...]) or the joints' limits.torque";
      const bool one = missing.find(',') == std::string::npos;
      o.W_lim_missing = "W_lim (seed 003 eq. 30, diag(1/tau_lim)), and joint" + std::string(one ? " " : "s ") + missing + (one ? " has" : " have") +
                        " no torque limit; " + how;
    }
  }
  if (auto w = v.numbers("weights", 3)) { o.w1 = (*w)[0]; o.w2 = (*w)[1]; o.w3 = (*w)[2]; }
  if (auto a = v.numbers("normalizers", 3)) { o.a1 = (*a)[0]; o.a2 = (*a)[1]; o.a3 = (*a)[2]; }
  o.k_s = v.number("k_s", 1.0, Check::NonNegative);
  o.m_0 = v.number("m_0", 0.01, Check::Positive);
  v.finish();
  return o;
}

namespace {
/// seed 003 eq. 1-3: the diff-drive base's columns of a frame Jacobian over its commands (v, omega):
/// J_b P(psi), with P(psi) embedded in the system velocity by Multibody::diffDriveBasis (the one
/// definition of the no-slip base motions, shared with every effective mass).
Eigen::MatrixXd diffDriveColumns(const Multibody& mb, const Eigen::MatrixXd& Jfull) { return Jfull * mb.diffDriveBasis(); }
}  // namespace

ManipulabilityResult analyseManipulability(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o) {
  Multibody mb(robot);
  return analyseManipulability(mb, state, o);
}

ManipulabilityResult analyseManipulability(Multibody& mb, const RobotState& state, const ManipulabilityOptions& o) {
  const RobotModel& robot = mb.model();
  ManipulabilityResult res;
  mb.setState(state);
  const size_t n = robot.dof();
  // the arm's columns of the frame Jacobian (base and wheels held)
  Eigen::MatrixXd Jfull = mb.frameJacobian(o.link, o.point_link);
  Eigen::MatrixXd Jarm(6, static_cast<Eigen::Index>(n));
  for (size_t j = 0; j < n; ++j) Jarm.col(static_cast<Eigen::Index>(j)) = Jfull.col(mb.jointU(static_cast<int>(j)));
  if (o.axes == "trans") res.J = Jarm.topRows(3);
  else if (o.axes == "rot") res.J = Jarm.bottomRows(3);
  else if (o.axes == "xy") res.J = Jarm.topRows(2);
  else if (o.axes == "planar") {
    res.J = Eigen::MatrixXd(3, Jarm.cols());
    res.J << Jarm.topRows(2), Jarm.row(5);
  } else res.J = Jarm;
  res.rows = static_cast<int>(res.J.rows());
  res.cols = static_cast<int>(res.J.cols());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(res.J, Eigen::ComputeFullU);
  res.singular_values = svd.singularValues();
  res.principal_axes = svd.matrixU();
  // seed 002 eq. 11: sqrt(det(J J^T)) = product of the singular values (0 when rank-deficient)
  const Eigen::Index r = std::min(res.J.rows(), res.J.cols());
  res.yoshikawa = res.J.rows() > res.J.cols() ? 0.0 : res.singular_values.head(r).prod();
  const double smax = res.singular_values.size() ? res.singular_values[0] : 0;
  res.sigma_min = res.J.rows() > res.J.cols() ? 0.0 : res.singular_values[r - 1];
  const double tiny = 1e-12 * std::max(1.0, smax);
  if (res.sigma_min > tiny) res.condition = smax / res.sigma_min;
  res.inverse_condition = smax > 0 ? res.sigma_min / smax : 0;
  if (!res.condition) res.notes.push_back("the Jacobian is singular here (sigma_min = " + fmtNum(res.sigma_min) + ")");

  // dynamic indices with the listed joints held
  const Eigen::MatrixXd M = mb.massMatrix();
  std::vector<int> freeU;
  for (size_t j = 0; j < n; ++j)
    if (std::find(o.locked_joints.begin(), o.locked_joints.end(), static_cast<int>(j)) == o.locked_joints.end())
      freeU.push_back(mb.jointU(static_cast<int>(j)));
  const Eigen::Index nf = static_cast<Eigen::Index>(freeU.size());
  Eigen::MatrixXd Mf(nf, nf), Jf(res.J.rows(), nf);
  for (Eigen::Index a = 0; a < nf; ++a) {
    for (Eigen::Index b = 0; b < nf; ++b) Mf(a, b) = M(freeU[static_cast<size_t>(a)], freeU[static_cast<size_t>(b)]);
    int col = -1;
    for (size_t j = 0; j < n; ++j)
      if (mb.jointU(static_cast<int>(j)) == freeU[static_cast<size_t>(a)]) col = static_cast<int>(j);
    Jf.col(a) = res.J.col(col);
  }
  if (nf > 0) {
    Eigen::MatrixXd MinvJt = Mf.ldlt().solve(Jf.transpose());  // M^-1 J^T
    Eigen::MatrixXd JMinv = MinvJt.transpose();
    double det = (JMinv * JMinv.transpose()).determinant();
    res.dynamic_manipulability = det > 0 ? std::sqrt(det) : 0.0;
    // operational-space inertia of the chosen rows: Lambda = (J M^-1 J^T)^-1 (Khatib 1995)
    Eigen::MatrixXd Linv = Jf * MinvJt;
    Eigen::JacobiSVD<Eigen::MatrixXd> ls(Linv);
    const Eigen::Index k = ls.singularValues().size();
    if (k > 0 && ls.singularValues()[k - 1] > 1e-12 * std::max(1.0, ls.singularValues()[0])) res.lambda = Linv.inverse();
    else res.notes.push_back("the operational-space inertia is undefined here (J M^-1 J^T is singular): reported as null");
  }
  for (const auto& u : o.directions)
    res.effective_masses.push_back({u, mb.effectiveMassAt(o.link, o.point_link, u, o.locked_joints, false)});

  // whole-body Jacobian with a moving base (seed 003 eq. 1-3): diff-drive [J_b P(psi), J_m] over
  // (v, omega, q); other moving bases: their mobilities directly
  if (robot.base.moving()) {
    const std::vector<int> bu = mb.baseU();
    const bool dd = robot.base.type == BaseType::DiffDrive;
    const Eigen::Index nb = dd ? 2 : static_cast<Eigen::Index>(bu.size());
    Eigen::MatrixXd Jw(6, nb + static_cast<Eigen::Index>(n));
    if (dd) {
      Jw.leftCols(2) = diffDriveColumns(mb, Jfull);
    } else {
      for (Eigen::Index k = 0; k < nb; ++k) Jw.col(k) = Jfull.col(bu[static_cast<size_t>(k)]);
    }
    for (size_t j = 0; j < n; ++j) Jw.col(nb + static_cast<Eigen::Index>(j)) = Jarm.col(static_cast<Eigen::Index>(j));
    res.whole_body_jacobian = Jw;
    res.whole_body_columns = dd ? "v (m/s), omega (rad/s), then the arm joints" : "the base mobilities (Simbody order), then the arm joints";
  }

  // gravity holding torques and their share of the torque limits
  Eigen::VectorXd g = mb.gravityTorques();
  res.gravity_torques = Eigen::VectorXd(static_cast<Eigen::Index>(n));
  res.gravity_ratio.assign(n, std::nullopt);
  for (size_t j = 0; j < n; ++j) {
    res.gravity_torques[static_cast<Eigen::Index>(j)] = g[mb.jointU(static_cast<int>(j))];
    double lim = robot.joints[j].limits.torque;
    if (lim > 0) res.gravity_ratio[j] = g[mb.jointU(static_cast<int>(j))] / lim;
  }

  // seed 003: F1 = det(J_m J_m^T) (eq. 29) on the 6 x n Jacobian; F2 (eq. 36) and F3 (eq. 37) on the
  // translational block J_v with the 3 x 3 K_opt: F2 = (delta^T K J_v W W J_v^T K delta)^-1,
  // F3 = dx_g^T dx_g with dx_g = K^-1 G_m and G_m = (J_v^T)^+ g (eq. 33); F = w1 a1 F1 + w2 a2 F2 - w3 a3 F3.
  res.F1 = (Jarm * Jarm.transpose()).determinant();
  const Eigen::MatrixXd Jv = Jarm.topRows(3);
  Eigen::Vector3d Gm = Jv.transpose().completeOrthogonalDecomposition().solve(res.gravity_torques);
  Eigen::Vector3d dxg = o.K_opt.inverse() * Gm;
  res.F3 = dxg.squaredNorm();
  if (o.W_lim) {
    const Eigen::MatrixXd W = o.W_lim->asDiagonal();
    double q2 = o.delta.dot(o.K_opt * Jv * W * W * Jv.transpose() * o.K_opt * o.delta);
    res.F2 = q2 > 0 ? 1.0 / q2 : 0.0;
    if (!(q2 > 0)) res.notes.push_back("F2 is undefined (no joint moves the point along delta): reported as 0");
    res.F = o.w1 * o.a1 * res.F1 + o.w2 * o.a2 * *res.F2 - o.w3 * o.a3 * res.F3;
  } else {
    res.notes.push_back("seed003.F2 and seed003.F are null: they need " + o.W_lim_missing);
  }
  // seed 002 eq. 12 on the arm Jacobian's Yoshikawa index
  double mk = std::sqrt(std::max(0.0, (Jarm * Jarm.transpose()).determinant()));
  res.singularity_potential = mk <= o.m_0 ? o.k_s * (mk - o.m_0) * (mk - o.m_0) : 0.0;
  return res;
}

namespace {

/// The task Jacobian over the commanded velocities: [base (v, omega) or none; arm joints], rows [v; w].
Eigen::MatrixXd taskJacobian(const Multibody& mb, const RobotModel& r, const std::string& link,
                             const Eigen::Vector3d& p, int& nb) {
  Eigen::MatrixXd Jf = mb.frameJacobian(link, p);
  const size_t n = r.dof();
  const bool dd = r.base.type == BaseType::DiffDrive;
  nb = dd ? 2 : 0;
  Eigen::MatrixXd J(6, static_cast<Eigen::Index>(n) + nb);
  if (dd) J.leftCols(2) = diffDriveColumns(mb, Jf);
  for (size_t j = 0; j < n; ++j) J.col(nb + static_cast<Eigen::Index>(j)) = Jf.col(mb.jointU(static_cast<int>(j)));
  return J;
}

double objectiveF(Multibody& mb, const RobotState& s, const ManipulabilityOptions& o) {
  return *analyseManipulability(mb, s, o).F;  // optimizePosture checks that W_lim is known
}

}  // namespace

PostureOptimization optimizePosture(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o,
                                    const OptimizeOptions& opt) {
  if (!o.W_lim) throw AnalysisError("the posture optimizer maximizes seed 003's F, which needs " + o.W_lim_missing);
  PostureOptimization res;
  res.before = state;
  Multibody mb(robot);
  Multibody probe(robot);  // a second system for the objective, so that mb keeps the iterate
  res.indices_before = analyseManipulability(probe, state, o);
  RobotState s = state;
  s.qdot.setZero();
  mb.setState(s);
  const Eigen::Vector3d p_d = mb.pointInWorld(o.link, o.point_link);
  const Eigen::Matrix3d R_d = mb.linkRotation(o.link);
  const size_t n = robot.dof();
  double F = *res.indices_before.F, F_ref = F;
  res.history_F.push_back(F);
  res.stopped_by = "iterations";
  for (int it = 0; it < opt.max_iterations; ++it) {
    mb.setState(s);
    int nb = 0;
    Eigen::MatrixXd J = taskJacobian(mb, robot, o.link, o.point_link, nb);
    // gradient of F with respect to the arm joints (central differences; eq. 39 moves only the arm)
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(J.cols());
    const double h = 1e-6;
    for (size_t j = 0; j < n; ++j) {
      RobotState a = s, b = s;
      a.q[static_cast<Eigen::Index>(j)] += h;
      b.q[static_cast<Eigen::Index>(j)] -= h;
      grad[nb + static_cast<Eigen::Index>(j)] = (objectiveF(probe, a, o) - objectiveF(probe, b, o)) / (2 * h);
    }
    Eigen::MatrixXd Jp = J.completeOrthogonalDecomposition().pseudoInverse();
    Eigen::MatrixXd N = Eigen::MatrixXd::Identity(J.cols(), J.cols()) - Jp * J;  // eq. 40 null-space projector
    Eigen::VectorXd zn = N * grad;
    double scale = zn.tail(static_cast<Eigen::Index>(n)).cwiseAbs().maxCoeff();
    if (!(scale > 1e-14)) { res.stopped_by = "gradient in the null space is zero"; break; }
    zn *= opt.max_joint_step / scale;
    // pose correction (eq. 41-45): drive the pose error to zero through J+
    mb.setState(s);
    Eigen::Vector3d ep = p_d - mb.pointInWorld(o.link, o.point_link);
    Eigen::AngleAxisd aa(R_d * mb.linkRotation(o.link).transpose());
    Eigen::Matrix<double, 6, 1> e;
    e << ep, aa.angle() * aa.axis();
    Eigen::VectorXd step = zn + Jp * e;
    RobotState next = s;
    for (size_t j = 0; j < n; ++j) {
      double q = s.q[static_cast<Eigen::Index>(j)] + step[nb + static_cast<Eigen::Index>(j)];
      const auto& L = robot.joints[j].limits;
      next.q[static_cast<Eigen::Index>(j)] = std::clamp(q, L.lower, L.upper);
    }
    if (nb == 2) {  // integrate the nonholonomic base over the unit step
      double v = step[0], w = step[1];
      next.base_x += v * std::cos(s.base_yaw);
      next.base_y += v * std::sin(s.base_yaw);
      next.base_yaw += w;
    }
    // eq. 38's constraint: the holding torques stay within the joint torque limits
    ManipulabilityResult mi = analyseManipulability(probe, next, o);
    bool over = false;
    for (size_t j = 0; j < n; ++j)
      over = over || (robot.joints[j].limits.torque > 0 && std::abs(mi.gravity_torques[static_cast<Eigen::Index>(j)]) > robot.joints[j].limits.torque);
    if (over) { res.stopped_by = "a joint torque limit"; break; }
    s = next;
    F = *mi.F;
    res.history_F.push_back(F);
    res.iterations = it + 1;
    if (res.iterations % 100 == 0) {
      if (std::abs(F - F_ref) <= opt.tolerance * std::max(1.0, std::abs(F))) { res.stopped_by = "converged"; break; }
      F_ref = F;
    }
  }
  // final pose clean-up: a few Gauss-Newton steps on the pose error alone
  for (int k = 0; k < 20; ++k) {
    mb.setState(s);
    int nb = 0;
    Eigen::MatrixXd J = taskJacobian(mb, robot, o.link, o.point_link, nb);
    Eigen::Vector3d ep = p_d - mb.pointInWorld(o.link, o.point_link);
    Eigen::AngleAxisd aa(R_d * mb.linkRotation(o.link).transpose());
    Eigen::Matrix<double, 6, 1> e;
    e << ep, aa.angle() * aa.axis();
    Eigen::VectorXd step = J.completeOrthogonalDecomposition().solve(e);
    for (size_t j = 0; j < n; ++j) s.q[static_cast<Eigen::Index>(j)] += step[nb + static_cast<Eigen::Index>(j)];
    if (nb == 2) {
      s.base_x += step[0] * std::cos(s.base_yaw);
      s.base_y += step[0] * std::sin(s.base_yaw);
      s.base_yaw += step[1];
    }
  }
  mb.setState(s);
  res.position_error_m = (p_d - mb.pointInWorld(o.link, o.point_link)).norm();
  res.orientation_error_rad = Eigen::AngleAxisd(R_d * mb.linkRotation(o.link).transpose()).angle();
  res.after = s;
  res.indices_after = analyseManipulability(probe, s, o);
  return res;
}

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
    gt[robot.joints[i].name] = OJson{{"gravity_torque_Nm", r.gravity_torques[static_cast<Eigen::Index>(i)]},
                                     {"ratio_to_limit", optJson(r.gravity_ratio[i])}};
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
  return j;
}

std::vector<std::string> manipulabilityCsvHeader() {
  return {"yoshikawa", "condition_number", "inverse_condition", "sigma_min", "dynamic_manipulability", "gravity_torque_norm_Nm",
          "F1", "F2", "F3", "F", "singularity_potential"};
}

std::vector<Table::Cell> manipulabilityCsvRow(const ManipulabilityResult& r) {
  return {r.yoshikawa, optCell(r.condition), r.inverse_condition, r.sigma_min, r.dynamic_manipulability, r.gravity_torques.norm(),
          r.F1, optCell(r.F2), r.F3, optCell(r.F), r.singularity_potential};
}

}  // namespace hstool
