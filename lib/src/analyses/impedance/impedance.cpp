// impedance (seed 002 sec. III-A): see impedance.hpp; checks in docs/validation.md.
#include "hstool/analyses/impedance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"
#include "hstool/multibody/multibody.hpp"
#include "hstool/numerics/second_order.hpp"
#include "multibody/multibody_impl.hpp"

namespace hstool {
namespace st = SimTK;

namespace {
// a number for a message, 6 significant digits
std::string fmtShort(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}

DoubleDiagonalization doubleDiagonalize(const Eigen::MatrixXd& Lambda, const Eigen::MatrixXd& K, double zeta) {
  // K v = k0 Lambda v with V^T Lambda V = I, V^T K V = diag(k0): Q = V^-1 gives Q^T Q = Lambda and
  // Q^T diag(k0) Q = K (footnote 2)
  if (Lambda.rows() == 0 || Lambda.rows() != Lambda.cols() || K.rows() != Lambda.rows() || K.cols() != Lambda.cols())
    throw AnalysisError("double diagonalization: the task inertia (" + std::to_string(Lambda.rows()) + " x " + std::to_string(Lambda.cols()) +
                        ") and the stiffness (" + std::to_string(K.rows()) + " x " + std::to_string(K.cols()) + ") must be square, non-empty and of one size");
  if (!Lambda.allFinite() || !K.allFinite() || !std::isfinite(zeta))
    throw AnalysisError("double diagonalization: the task inertia, the stiffness or the damping ratio is not finite");
  auto scales = [&] {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> el(Lambda, Eigen::EigenvaluesOnly), ek(K, Eigen::EigenvaluesOnly);
    return " (task inertia eigenvalues " + fmtNum(el.eigenvalues().minCoeff()) + " ... " + fmtNum(el.eigenvalues().maxCoeff()) + ", stiffness eigenvalues " +
           fmtNum(ek.eigenvalues().minCoeff()) + " ... " + fmtNum(ek.eigenvalues().maxCoeff()) + ")";
  };
  if (Eigen::LLT<Eigen::MatrixXd>(Lambda).info() != Eigen::Success)
    throw AnalysisError("double diagonalization: the task inertia is not positive definite" + scales() +
                        " (the link masses and inertias out of range for double precision, or a singular arm)");
  if (Eigen::LLT<Eigen::MatrixXd>(K).info() != Eigen::Success) throw AnalysisError("double diagonalization: the stiffness is not positive definite" + scales());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, Lambda, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (ges.info() != Eigen::Success)
    throw AnalysisError("double diagonalization failed: K v = k0 Lambda v has no solution in double precision" + scales() +
                        ": the task inertia is not positive definite or the stiffness is out of range");
  DoubleDiagonalization d;
  d.k0 = ges.eigenvalues();
  if (!d.k0.allFinite())
    throw AnalysisError("double diagonalization: the modal stiffnesses are not finite" + scales() + ": the stiffness is out of range for double precision");
  if (!(d.k0.minCoeff() > 0))
    throw AnalysisError("double diagonalization: a modal stiffness k0 = " + fmtNum(d.k0.minCoeff()) + " 1/s^2 is not positive" + scales() +
                        ": the stiffnesses are too far apart in scale (or too small) for double precision");
  d.modes = ges.eigenvectors();
  d.Q = d.modes.inverse();
  d.omega = d.k0.cwiseSqrt();
  d.D = 2 * d.Q.transpose() * (zeta * d.omega).asDiagonal() * d.Q;
  d.D = 0.5 * (d.D + d.D.transpose());
  if (!d.D.allFinite() || !d.Q.allFinite() || !d.omega.allFinite())
    throw AnalysisError("double diagonalization: the damping 2 zeta sqrt(k0) is not finite (zeta = " + fmtNum(zeta) + ", k0 up to " + fmtNum(d.k0.maxCoeff()) +
                        " 1/s^2)");
  return d;
}

ImpedanceOptions parseImpedanceOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  ImpedanceOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("impedance");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/impedance");
  v.requireObject();
  v.allow({"source", "notes"});
  if (auto p = v.get("point")) {
    p->requireObject();
    o.link = p->string("link");
    if (r.linkIndex(o.link) < 0) p->failKey("link", unknownName("link", o.link, r.linkNames()));
    o.point = p->vec3("xyz", Eigen::Vector3d::Zero());
    p->finish();
  } else {
    if (!r.tool) v.failKey("point", "required: the robot has no tool ({\"link\": ..., \"xyz\": [...]})");
    o.link = r.tool->link;
    o.point = r.tool->offset.p;
  }
  o.axes = v.choice("axes", {"trans", "all", "xy"}, "trans");
  auto vec = [&](const std::string& key, Eigen::Vector3d def) {
    auto j = v.get(key);
    if (!j) return def;
    if (j->isNumber()) {
      double x = j->number(Check::Positive);
      return Eigen::Vector3d(x, x, x);
    }
    auto n = v.numbers(key, 3);
    for (int k = 0; k < 3; ++k)
      if (!((*n)[static_cast<size_t>(k)] > 0)) (*j)[static_cast<size_t>(k)].fail("must be > 0");
    return Eigen::Vector3d((*n)[0], (*n)[1], (*n)[2]);
  };
  o.k_trans = vec("stiffness_N_per_m", o.k_trans);
  o.k_rot = vec("stiffness_Nm_per_rad", o.k_rot);
  o.zeta = v.number("damping_ratio", o.zeta, Check::Positive);
  if (auto s = v.get("step")) {
    s->requireObject();
    o.step_m = s->vec3("translation_m", Eigen::Vector3d::Zero());
    if (auto rd = s->numbers("rotation", 3, /*angle_alt=*/true)) o.step_rot = Eigen::Vector3d((*rd)[0], (*rd)[1], (*rd)[2]);
    s->finish();
  }
  if (o.step_m.norm() == 0 && o.step_rot.norm() == 0) v.failKey("step", "give a non-zero translation_m or rotation");
  if (o.step_rot.norm() >= M_PI) v.failKey("step", "a rotation step must be smaller than pi (180 deg)");
  if (o.axes == "xy" && o.step_m.z() != 0) v.failKey("step", "a z component with \"axes\": \"xy\"");
  {
    const size_t nt = o.axes == "all" ? 6 : o.axes == "trans" ? 3 : 2;
    if (r.dof() < nt) v.failKey("axes", "the arm has " + std::to_string(r.dof()) + " joints, fewer than the " + std::to_string(nt) + " task axes of \"" + o.axes + "\"");
  }
  if (o.axes != "all" && o.step_rot.norm() > 0) v.failKey("step", "a rotation step needs \"axes\": \"all\"");
  o.duration_s = v.number("duration_s", o.duration_s, Check::Positive);
  o.sample_s = v.number("sample_s", o.sample_s, Check::Positive);
  o.accuracy = v.numberIn("accuracy", o.accuracy, 1e-12, 1e-2);
  o.null_damping = v.number("null_space_damping_Nms_per_rad", o.null_damping, Check::NonNegative);
  if (auto p = v.get("platform")) {
    p->requireObject();
    if (!r.base.moving()) p->fail("the robot's base is fixed: no platform admittance");
    if (r.base.type != BaseType::DiffDrive && r.base.type != BaseType::Omni && r.base.type != BaseType::PlanarFree)
      p->fail(std::string("a platform admittance needs a diff-drive, omni or planar base, not ") + toString(r.base.type));
    o.platform = true;
    auto three = [&](const char* key, Eigen::Vector3d def) {
      auto n = p->numbers(key, 3);
      if (!n) return def;
      for (size_t k = 0; k < 3; ++k)
        if (!((*n)[k] > 0)) p->child(key)[k].fail("must be > 0");
      return Eigen::Vector3d((*n)[0], (*n)[1], (*n)[2]);
    };
    o.Mb = three("mass", o.Mb);
    o.Db = three("damping", o.Db);
    p->finish();
  }
  {
    const double samples = o.duration_s / o.sample_s;  // a double: it can exceed every integer type
    if (!(samples <= kImpedanceMaxSamples * (1 + 1e-9)))  // slack: 200 s / 0.002 s rounds above 1e5
      v.failKey("sample_s", "duration_s / sample_s = " + fmtNum(samples) + " samples, more than the " + fmtNum(kImpedanceMaxSamples) + " allowed");
  }
  if (!(o.sample_s < o.duration_s)) v.failKey("sample_s", "must be smaller than duration_s");
  v.finish();
  return o;
}

namespace {

Eigen::Vector3d rotationVector(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The base's planar pose [x, y, yaw] in the world: its body origin and heading. A planar mobilizer's
// q are [yaw, x, y] (its yaw unwrapped); a slider has one q and a free base seven, so for those the
// pose comes from the body's transform.
Eigen::Vector3d basePose(const MultibodyImpl& m, const st::State& s) {
  if (!m.model.base.moving()) return Eigen::Vector3d::Zero();
  const st::Transform X = m.baseBody.getBodyTransform(s);
  const BaseType t = m.model.base.type;
  const double yaw = (t == BaseType::DiffDrive || t == BaseType::Omni || t == BaseType::PlanarFree) ? m.baseBody.getOneQ(s, 0)
                                                                                                   : std::atan2(X.R()[1][0], X.R()[0][0]);
  return Eigen::Vector3d(X.p()[0], X.p()[1], yaw);
}

// The controller: impedance torques on the arm (eq. 3-8, 20-25) and the platform admittance (eq. 2).
struct Controller {
  const MultibodyImpl* m = nullptr;
  const ImpedanceOptions* o = nullptr;
  // by index: a MobilizedBody handle shares ownership of its body, and the platform Motion (owned by
  // the base body) holds this controller
  st::MobilizedBodyIndex body_index;
  const st::MobilizedBody& body() const { return m->matter.getMobilizedBody(body_index); }
  st::Vec3 station;
  Eigen::Vector3d xd = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Rd = Eigen::Matrix3d::Identity();
  std::vector<int> rows;  // task rows of [v; w]
  Eigen::MatrixXd K;
  std::vector<int> arm_u, base_u;
  mutable StateKey key;
  mutable Eigen::VectorXd tau_arm, base_udot, null_speed;
  mutable Eigen::MatrixXd Lambda, D;
  mutable std::string fault;  ///< the first singular configuration met (reported after the step)
  mutable std::string fault_q; ///< its joint positions, "[q1, q2, ...]" (rad)
  mutable bool fault_diverged = false;  ///< the state met there had exploded (|q| > 1e4 rad or not finite)

  void compute(const st::State& s) const {
    if (key.matches(s)) return;
    const st::SimbodyMatterSubsystem& matter = m->matter;
    const int nu = s.getNU();
    st::Matrix JF;
    matter.calcFrameJacobian(s, body_index, station, JF);  // 6 x nu, rows [w; v]
    Eigen::MatrixXd J6(6, nu);
    for (int c = 0; c < nu; ++c)
      for (int r = 0; r < 3; ++r) {
        J6(r, c) = JF(3 + r, c);  // v
        J6(3 + r, c) = JF(r, c);  // w
      }
    const auto nt = static_cast<Eigen::Index>(rows.size());
    const auto na = static_cast<Eigen::Index>(arm_u.size());
    Eigen::MatrixXd J(nt, nu), Ja(nt, na);
    for (Eigen::Index r = 0; r < nt; ++r) J.row(r) = J6.row(rows[static_cast<size_t>(r)]);
    for (Eigen::Index c = 0; c < na; ++c) Ja.col(c) = J.col(arm_u[static_cast<size_t>(c)]);
    st::Matrix Ms;
    matter.calcM(s, Ms);
    Eigen::MatrixXd Ma(na, na);
    for (Eigen::Index a = 0; a < na; ++a)
      for (Eigen::Index b = 0; b < na; ++b) Ma(a, b) = Ms(arm_u[static_cast<size_t>(a)], arm_u[static_cast<size_t>(b)]);
    Eigen::LDLT<Eigen::MatrixXd> Ml(Ma);
    const Eigen::MatrixXd MiJt = Ml.solve(Ja.transpose());
    const Eigen::MatrixXd Li = Ja * MiJt;
    {
      Eigen::JacobiSVD<Eigen::MatrixXd> js(Ja);
      const auto& sv = js.singularValues();
      if (!(sv[sv.size() - 1] > 1e-2 * sv[0])) {
        std::string q;
        bool wild = false;
        for (size_t a = 0; a < arm_u.size(); ++a) wild = wild || !(std::abs(m->joints[a].getOneQ(s, 0)) < 1e4);
        for (size_t a = 0; a < arm_u.size(); ++a) q += (a ? ", " : "") + fmtNum(std::round(m->joints[a].getOneQ(s, 0) * 1e4) / 1e4);  // q, not u, indices
        // recorded, not thrown: the integrator would swallow an exception from inside a step
        if (fault.empty()) {
          fault = "the arm reached a singular configuration for the task axes at t = " + fmtNum(std::round(s.getTime() * 1e4) / 1e4) +
                  " s (q = [" + q + "] rad, task Jacobian condition > 100)";
          fault_q = "[" + q + "]";
          fault_diverged = wild;
        }
        tau_arm = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(arm_u.size()));
        null_speed = tau_arm;
        base_udot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(base_u.size()));
        key.clear();
        return;
      }
    }
    Lambda = Li.inverse();
    Lambda = 0.5 * (Lambda + Lambda.transpose());
    D = doubleDiagonalize(Lambda, K, o->zeta).D;  // D(q): the damping ratio holds along the motion
    // the task error and velocity
    const Eigen::Vector3d x = toEigen(body().findStationLocationInGround(s, station));
    const Eigen::Vector3d v = toEigen(body().findStationVelocityInGround(s, station));
    const Eigen::Vector3d w = toEigen(body().getBodyAngularVelocity(s));
    SimTK::Rotation Rs = body().getBodyRotation(s);
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = Rs[a][b];
    Eigen::Matrix<double, 6, 1> e6, v6;
    e6.head<3>() = x - xd;
    e6.tail<3>() = rotationVector(R * Rd.transpose());
    v6.head<3>() = v;
    v6.tail<3>() = w;
    Eigen::VectorXd e(nt), xdot(nt);
    for (Eigen::Index r = 0; r < nt; ++r) {
      e[r] = e6[rows[static_cast<size_t>(r)]];
      xdot[r] = v6[rows[static_cast<size_t>(r)]];
    }
    const Eigen::VectorXd F = -K * e - D * xdot;  // eq. 5-6
    // the arm: J^T F (eq. 8), null-space damping projected with N = I - J^T (J^+)^T, J^+ = M^-1 J^T Lambda (eq. 24-25)
    Eigen::VectorXd qd(na);
    for (Eigen::Index a = 0; a < na; ++a) qd[a] = s.getU()[arm_u[static_cast<size_t>(a)]];
    if (na > nt) {
      const Eigen::MatrixXd Jpinv = MiJt * Lambda;
      const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(na, na) - Ja.transpose() * Jpinv.transpose();
      tau_arm = Ja.transpose() * F + N * (-o->null_damping * qd);
      null_speed = (Eigen::MatrixXd::Identity(na, na) - Jpinv * Ja) * qd;
    } else {  // not redundant: J is square and invertible here, N = 0 exactly (not its rounding residue)
      tau_arm = Ja.transpose() * F;
      null_speed = Eigen::VectorXd::Zero(na);
    }
    // the platform (eq. 2): M_b v' + D_b v = tau_b, tau_b the base's share of J^T F
    base_udot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(base_u.size()));
    if (o->platform) {
      Eigen::VectorXd tb(3);
      for (int k = 0; k < 3; ++k) tb[k] = J.col(base_u[static_cast<size_t>(k)]).dot(F);  // Simbody Planar: yaw, x, y
      const double phi = m->baseBody.getOneQ(s, 0), wz = m->baseBody.getOneU(s, 0);
      const double vx = m->baseBody.getOneU(s, 1), vy = m->baseBody.getOneU(s, 2);
      if (m->model.base.type == BaseType::DiffDrive) {
        const double c = std::cos(phi), sn = std::sin(phi);
        const double v_f = vx * c + vy * sn;
        const double tv = tb[1] * c + tb[2] * sn, tw = tb[0];
        const double vdot = (tv - o->Db[0] * v_f) / o->Mb[0], wdot = (tw - o->Db[2] * wz) / o->Mb[2];
        const double vlat = -vx * sn + vy * c;
        base_udot[0] = wdot;
        base_udot[1] = vdot * c - v_f * wz * sn + 10 * vlat * sn;  // keep the no-slip constraint (drift damped)
        base_udot[2] = vdot * sn + v_f * wz * c - 10 * vlat * c;
      } else {
        // eq. 2 in the base's axes: v_b = R^T v, tau_b = R^T tau; the world acceleration is
        // R a_b + w x (R v_b)
        const double c = std::cos(phi), sn = std::sin(phi);
        const double vbx = c * vx + sn * vy, vby = -sn * vx + c * vy;
        const double tbx = c * tb[1] + sn * tb[2], tby = -sn * tb[1] + c * tb[2];
        const double abx = (tbx - o->Db[0] * vbx) / o->Mb[0], aby = (tby - o->Db[1] * vby) / o->Mb[1];
        base_udot[0] = (tb[0] - o->Db[2] * wz) / o->Mb[2];
        base_udot[1] = c * abx - sn * aby - wz * vy;
        base_udot[2] = sn * abx + c * aby + wz * vx;
      }
    }
    key.set(s);
  }
};

class ImpedanceForce : public st::Force::Custom::Implementation {
 public:
  ImpedanceForce(std::shared_ptr<Controller> c, const st::SimbodyMatterSubsystem& matter, st::Vec3 g)
      : c_(std::move(c)), matter_(matter), g_(g) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>&, st::Vector_<st::Vec3>&, st::Vector& mobilityForces) const override {
    c_->compute(s);
    st::Vector gen;  // gravity compensation g(q) of the arm (eq. 3, 8)
    matter_.multiplyBySystemJacobianTranspose(s, gravityBodyForces(matter_, s, g_), gen);
    for (size_t a = 0; a < c_->arm_u.size(); ++a) {
      const int u = c_->arm_u[a];
      mobilityForces[u] += c_->tau_arm[static_cast<Eigen::Index>(a)] - gen[u];
    }
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }

 private:
  std::shared_ptr<Controller> c_;
  const st::SimbodyMatterSubsystem& matter_;
  st::Vec3 g_;
};

class PlatformMotion : public st::Motion::Custom::Implementation {
 public:
  explicit PlatformMotion(std::shared_ptr<Controller> c) : c_(std::move(c)) {}
  st::Motion::Level getLevel(const st::State&) const override { return st::Motion::Acceleration; }
  void calcPrescribedAcceleration(const st::State& s, int nu, st::Real* udot) const override {
    c_->compute(s);
    for (int k = 0; k < nu && k < c_->base_udot.size(); ++k) udot[k] = c_->base_udot[k];
  }

 private:
  std::shared_ptr<Controller> c_;
};

}  // namespace

namespace {
ImpedanceResult analyseImpedanceUnwrapped(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o) {
  if (o.platform && robot.base.type != BaseType::DiffDrive && robot.base.type != BaseType::Omni && robot.base.type != BaseType::PlanarFree)
    throw AnalysisError(std::string("a platform admittance needs a diff-drive, omni or planar base, not ") + toString(robot.base.type));
  ImpedanceResult res;
  res.robot = robot.name;
  res.link = o.link;
  res.axes = o.axes;
  res.zeta = o.zeta;
  auto ctl = std::make_shared<Controller>();
  ctl->o = &o;
  if (o.axes == "trans") ctl->rows = {0, 1, 2};
  else if (o.axes == "xy") ctl->rows = {0, 1};
  else ctl->rows = {0, 1, 2, 3, 4, 5};
  static const char* names[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int r : ctl->rows) res.task_axes.push_back(names[r]);
  const auto nt = static_cast<Eigen::Index>(ctl->rows.size());
  Eigen::VectorXd kdiag(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl->rows[static_cast<size_t>(r)];
    kdiag[r] = row < 3 ? o.k_trans[row] : o.k_rot[row - 3];
  }
  ctl->K = kdiag.asDiagonal();
  if (robot.dof() < static_cast<size_t>(nt))
    throw AnalysisError("the arm has " + std::to_string(robot.dof()) + " joints, fewer than the " + std::to_string(nt) + " task axes (" + o.axes + ")");

  Multibody sim(robot, [&](MultibodyImpl& m) {
    st::Force::Custom(m.forces, new ImpedanceForce(ctl, m.matter, toSim(robot.gravity)));
    if (o.platform) st::Motion::Custom(m.baseBody, new PlatformMotion(ctl));
  });
  MultibodyImpl& m = sim.impl();
  ctl->m = &m;
  ctl->body_index = m.body(o.link).getMobilizedBodyIndex();
  ctl->station = m.stationOnBody(o.link, o.point);
  for (size_t j = 0; j < robot.dof(); ++j) {
    ctl->arm_u.push_back(sim.jointU(static_cast<int>(j)));
    res.joints.push_back(robot.joints[j].name);
  }
  ctl->base_u = sim.baseU();
  for (const auto& J : robot.joints)
    if (J.mode == JointMode::Passive || J.mode == JointMode::Compliant)
      res.warnings.push_back("joint '" + J.name + "' is " + toString(J.mode) + ": the impedance commands it like an active joint");
  sim.setState(state);
  st::State s0 = m.state;
  if (robot.base.moving() && !o.platform) m.baseBody.lock(s0, st::Motion::Position);
  for (auto& w : m.wheels) w.lock(s0, st::Motion::Position);
  m.system.realize(s0, st::Stage::Position);
  const Eigen::Vector3d x0 = toEigen(ctl->body().findStationLocationInGround(s0, ctl->station));
  SimTK::Rotation R0s = ctl->body().getBodyRotation(s0);
  Eigen::Matrix3d R0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) R0(a, b) = R0s[a][b];
  ctl->xd = x0 + o.step_m;
  const double ang = o.step_rot.norm();
  ctl->Rd = (ang > 0 ? Eigen::AngleAxisd(ang, o.step_rot / ang).toRotationMatrix() : Eigen::Matrix3d::Identity()) * R0;
  m.system.realize(s0, st::Stage::Acceleration);
  if (!std::isfinite(s0.getUDot().normRMS()) || !x0.allFinite())
    throw AnalysisError("the robot's accelerations at the start are not finite (gravity, masses or geometry of robot '" + robot.name +
                        "' out of range for double precision)");
  ctl->compute(s0);
  if (!ctl->fault.empty()) {  // no task inertia exists here: Lambda, D and the modes are undefined
    std::string axes;
    for (const auto& a : res.task_axes) axes += (axes.empty() ? "" : ", ") + a;
    throw AnalysisError("the start configuration q = " + ctl->fault_q + " rad is singular for the task axes " + axes +
                        " (task Jacobian condition > 100): the task-space inertia does not exist there; choose another q or fewer task axes (impedance.axes)");
  }
  res.Lambda = ctl->Lambda;
  res.K = ctl->K;
  res.D = ctl->D;
  res.dd = doubleDiagonalize(res.Lambda, res.K, o.zeta);
  res.redundant = robot.dof() > static_cast<size_t>(nt);
  // the step direction (translation, else rotation) and the decoupled 1-DOF prediction along it
  const bool trans = o.step_m.norm() > 0;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl->rows[static_cast<size_t>(r)];
    e[r] = trans ? (row < 3 ? o.step_m[row] : 0) : (row >= 3 ? o.step_rot[row - 3] : 0);
  }
  const double amp = e.norm();
  if (amp == 0) throw AnalysisError("the step has no component along the task axes (" + o.axes + ")");
  e /= amp;
  res.apparent_mass_kg = e.dot(res.Lambda * e);  // the other task axes held by their springs
  const double keff = e.dot(res.K * e), w = std::sqrt(keff / res.apparent_mass_kg);
  res.predicted_time_constant_s = secondOrderCrossing(w, o.zeta, 1 - std::exp(-1.0));
  res.predicted_overshoot_percent = o.zeta < 1 ? 100 * std::exp(-M_PI * o.zeta / std::sqrt(1 - o.zeta * o.zeta)) : 0;
  {  // the linearized task dynamics at q (base held): each mode a damped oscillator from its share of -step
    const Eigen::VectorXd y0 = res.dd.Q * (-amp * e);
    const double z = o.zeta;
    auto h = [z](double wi, double t) { return secondOrderOffsetDecay(wi, z, t); };
    res.linear_progress = [=](double t) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(y0.size());
      for (Eigen::Index i = 0; i < y0.size(); ++i) x += res.dd.modes.col(i) * y0[i] * h(res.dd.omega[i], t);
      return 1 + e.dot(x) / amp;
    };
    const double dtl = std::max(std::min(o.sample_s, 1e-3), o.duration_s / 1e6);
    double prev = 0, pmax = 0;
    res.linear_time_constant_s = -1;
    for (long k = 1; k * dtl <= o.duration_s + 1e-12; ++k) {
      const double t = k * dtl, pv = res.linear_progress(t);
      if (res.linear_time_constant_s < 0 && pv >= 1 - std::exp(-1.0)) {
        const double lvl = 1 - std::exp(-1.0);
        res.linear_time_constant_s = t - dtl + (lvl - prev) / (pv - prev) * dtl;
      }
      pmax = std::max(pmax, pv);
      prev = pv;
    }
    res.linear_overshoot_percent = std::max(0.0, pmax - 1) * 100;
  }

  // ---- simulate the step
  const long n = static_cast<long>(std::floor(o.duration_s / o.sample_s + 1e-9));
  // The step budget (docs/formats.md "Limits"). An explicit Runge-Kutta step is stable only for
  // h |lambda| below about 3, so the linearized loop's fastest rate gives a lower bound on the steps:
  // duration * rate / 3, plus one a sample (the largest step is sample_s). The rates: the task modes
  // (base held; an overdamped mode's fast root w (zeta + sqrt(zeta^2 - 1))) and, for the joint motion
  // the task does not see, the null-space damping over the lightest joint inertia (an upper bound).
  double rate_task = 0, rate_null = 0;
  for (Eigen::Index i = 0; i < res.dd.omega.size(); ++i) {
    const double w = res.dd.omega[i], z = o.zeta;
    rate_task = std::max(rate_task, z <= 1 ? w : w * (z + std::sqrt(z * z - 1)));
  }
  if (res.redundant) {
    st::Matrix Ms;
    m.matter.calcM(s0, Ms);
    const auto na = static_cast<Eigen::Index>(ctl->arm_u.size());
    Eigen::MatrixXd Ma(na, na);
    for (Eigen::Index a = 0; a < na; ++a)
      for (Eigen::Index b = 0; b < na; ++b) Ma(a, b) = Ms(ctl->arm_u[static_cast<size_t>(a)], ctl->arm_u[static_cast<size_t>(b)]);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ma, Eigen::EigenvaluesOnly);
    const double lightest = es.eigenvalues().minCoeff();
    rate_null = lightest > 0 ? o.null_damping / lightest : std::numeric_limits<double>::infinity();
  }
  // the platform of eq. 2 (when it follows): its own rate D_b / M_b per axis. (Its coupling to the arm
  // through a long lever is far stiffer than the rigid-arm estimates of it: the budget stops that.)
  double rate_platform = 0;
  if (o.platform) rate_platform = o.Db.cwiseQuotient(o.Mb).maxCoeff();
  const double rate = std::max({rate_task, rate_null, rate_platform});
  const double expected_steps = static_cast<double>(n) + o.duration_s * rate / 3;
  if (!(expected_steps <= kImpedanceMaxSteps))
    throw AnalysisError("the closed loop is too stiff to simulate over duration_s " + fmtNum(o.duration_s) + " s: its fastest rate (" + fmtShort(rate_task) +
                        " 1/s of the task modes, " + fmtShort(rate_null) + " 1/s of the null-space damping, " + fmtShort(rate_platform) +
                        " 1/s of the platform) needs at least " + fmtShort(expected_steps) + " integrator steps, more than the " + fmtShort(kImpedanceMaxSteps) +
                        " allowed (lower the stiffness, the damping ratio, the null-space or platform damping, raise the platform mass, or shorten duration_s)");
  const long step_budget = kImpedanceStepFloor + static_cast<long>(std::ceil(kImpedanceStepFactor * expected_steps));
  st::RungeKuttaMersonIntegrator integ(m.system);
  integ.setAccuracy(o.accuracy);
  integ.setMaximumStepSize(o.sample_s);
  integ.setFinalTime(o.duration_s);
  integ.setInternalStepLimit(500);  // stepTo returns at least every 500 steps: the budget is checked
  integ.initialize(s0);
  res.peak_torque_Nm.assign(robot.dof(), 0.0);
  const Eigen::VectorXd q0 = state.q;
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  if (robot.base.moving()) b0 = basePose(m, s0);
  double last_progress = 0, final_rot_err = 0;
  Eigen::Vector3d last_x = x0;
  for (long k = 0; k <= n; ++k) {
    const double t = std::min(k * o.sample_s, o.duration_s);
    try {
      while (t > integ.getTime() + 1e-13) {
        auto status = integ.stepTo(t);
        if (integ.getNumStepsAttempted() > step_budget)
          throw AnalysisError("the impedance simulation needed more than its budget of " + std::to_string(step_budget) + " integrator steps by t = " +
                              fmtShort(integ.getTime()) + " s of duration_s " + fmtNum(o.duration_s) + " s (" + fmtShort(kImpedanceStepFactor) +
                              " times the " + fmtShort(expected_steps) + " that the samples and the linearized modes need, plus " +
                              std::to_string(kImpedanceStepFloor) + "): the closed loop is stiff for the explicit integrator (a stiff platform "
                              "coupling, a long lever from the base to the arm, a high stiffness or null-space damping); lower them, raise the "
                              "platform mass, or loosen impedance.accuracy");
        if (status == st::Integrator::EndOfSimulation) throw AnalysisError("the impedance simulation stopped at t = " + fmtNum(integ.getTime()) + " s");
      }
    } catch (const AnalysisError&) {
      throw;
    } catch (const std::exception& ex) {
      if (!ctl->fault.empty() && !ctl->fault_diverged) throw AnalysisError(ctl->fault + " (a smaller step or another configuration keeps the arm away from it)");
      if (ctl->fault_diverged)  // a trial step of the integrator exploded: not a singularity of the arm
        throw AnalysisError("the impedance simulation diverged near t = " + fmtShort(integ.getTime()) +
                            " s (the integrator's trial states ran to joint positions beyond 1e4 rad): the closed loop is unstable or too stiff "
                            "(a very high platform damping or null-space damping, a tiny platform mass); " + libraryReason(ex.what()));
      throw AnalysisError("the impedance simulation failed near t = " + fmtNum(integ.getTime()) + " s: " + libraryReason(ex.what()) +
                          " (a smaller step, a stiffer platform or another configuration keeps the arm away from it)");
    }
    st::State s = integ.getState();
    m.system.realize(s, st::Stage::Velocity);
    ctl->fault.clear();  // a rejected trial step may have met it; the accepted state decides
    ctl->fault_diverged = false;
    ctl->key.clear();
    ctl->compute(s);
    if (!ctl->fault.empty()) throw AnalysisError(ctl->fault + " (a smaller step or another configuration keeps the arm away from it)");
    const Eigen::Vector3d x = toEigen(ctl->body().findStationLocationInGround(s, ctl->station));
    if (!x.allFinite() || !ctl->tau_arm.allFinite() || !ctl->null_speed.allFinite() || !std::isfinite(s.getU().normRMS()))
      throw AnalysisError("the impedance simulation diverged at t = " + fmtNum(t) + " s (a non-finite position, speed or torque)");
    SimTK::Rotation Rs = ctl->body().getBodyRotation(s);
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = Rs[a][b];
    Eigen::Matrix<double, 6, 1> d6;
    d6.head<3>() = x - x0;
    d6.tail<3>() = rotationVector(R * R0.transpose());
    double prog = 0;
    for (Eigen::Index r = 0; r < nt; ++r) prog += e[r] * d6[ctl->rows[static_cast<size_t>(r)]];
    prog /= amp;
    res.t.push_back(t);
    res.progress.push_back(prog);
    res.tool.push_back(x);
    const Eigen::Vector3d bp = basePose(m, s);
    res.base.push_back(bp);
    res.platform_displacement_m = std::max(res.platform_displacement_m, (bp - b0).head<2>().norm());
    const double ns = ctl->null_speed.norm();
    res.null_speed.push_back(ns);
    res.max_null_space_speed_rad_s = std::max(res.max_null_space_speed_rad_s, ns);
    for (size_t j = 0; j < robot.dof(); ++j) res.peak_torque_Nm[j] = std::max(res.peak_torque_Nm[j], std::abs(ctl->tau_arm[static_cast<Eigen::Index>(j)]));
    if (trans) {
      const Eigen::Vector3d dx = x - x0, ed = o.step_m.normalized();
      res.max_off_axis_m = std::max(res.max_off_axis_m, (dx - dx.dot(ed) * ed).norm());
    }
    last_progress = prog;
    last_x = x;
    final_rot_err = rotationVector(R * ctl->Rd.transpose()).norm();
    (void)last_progress;
  }
  // metrics of the step response along its direction
  auto crossing = [&](double level) -> double {
    for (size_t k = 1; k < res.t.size(); ++k)
      if (res.progress[k] >= level && res.progress[k - 1] < level)
        return res.t[k - 1] + (level - res.progress[k - 1]) / (res.progress[k] - res.progress[k - 1]) * (res.t[k] - res.t[k - 1]);
    return -1;
  };
  const double t10 = crossing(0.1), t90 = crossing(0.9), t63 = crossing(1 - std::exp(-1.0));
  res.reached_63 = t63 >= 0;
  res.time_constant_s = t63;
  res.rise_time_s = (t10 >= 0 && t90 >= 0) ? t90 - t10 : -1;
  double pmax = *std::max_element(res.progress.begin(), res.progress.end());
  res.overshoot_percent = std::max(0.0, pmax - 1) * 100;
  for (size_t k = res.t.size(); k-- > 0;) {
    if (std::abs(res.progress[k] - 1) > 0.02) {
      if (k + 1 < res.t.size()) res.settling_time_s = res.t[k + 1];
      break;
    }
    if (k == 0) res.settling_time_s = 0.0;
  }
  const Eigen::Vector3d xd = ctl->xd;
  Eigen::VectorXd ef(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl->rows[static_cast<size_t>(r)];
    ef[r] = row < 3 ? (last_x - xd)[row] : 0;
  }
  res.steady_state_error_m = ef.norm();
  res.steady_state_error_rad = o.axes == "all" ? final_rot_err : 0;
  {
    st::State s = integ.getState();
    Eigen::VectorXd dq(static_cast<Eigen::Index>(robot.dof()));
    for (size_t j = 0; j < robot.dof(); ++j) dq[static_cast<Eigen::Index>(j)] = m.joints[j].getOneQ(s, 0) - q0[static_cast<Eigen::Index>(j)];
    // the part of the joint displacement that the task Jacobian (at the end) does not see
    Eigen::MatrixXd Ja(nt, static_cast<Eigen::Index>(robot.dof()));
    m.system.realize(s, st::Stage::Position);
    st::Matrix JF;
    m.matter.calcFrameJacobian(s, ctl->body_index, ctl->station, JF);
    for (Eigen::Index r = 0; r < nt; ++r) {
      const int row = ctl->rows[static_cast<size_t>(r)];
      for (size_t j = 0; j < robot.dof(); ++j) Ja(r, static_cast<Eigen::Index>(j)) = JF(row < 3 ? 3 + row : row - 3, ctl->arm_u[j]);
    }
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(Ja.cols(), Ja.cols()) - Ja.completeOrthogonalDecomposition().pseudoInverse() * Ja;
    res.final_null_space_motion_rad = (P * dq).norm();
  }
  if (!res.reached_63) res.warnings.push_back("the response did not reach 63 % of the step within duration_s: raise it");
  else if (res.time_constant_s < 20 * o.sample_s)
    res.warnings.push_back("the 63 % time is less than 20 samples: lower sample_s for accurate step metrics");
  for (size_t j = 0; j < robot.dof(); ++j) {
    const double lim = robot.joints[j].limits.torque;
    if (lim > 0 && res.peak_torque_Nm[j] > lim)
      res.warnings.push_back("joint '" + robot.joints[j].name + "' needs " + fmtNum(res.peak_torque_Nm[j]) + " N m, over its limit " + fmtNum(lim) + " N m");
  }
  return res;
}
}  // namespace

ImpedanceResult analyseImpedance(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o) {
  try {
    return analyseImpedanceUnwrapped(robot, state, o);
  } catch (const AnalysisError&) {
    throw;
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw AnalysisError("the impedance simulation of robot '" + robot.name + "' ran out of memory");
  } catch (const std::exception& e) {
    throw AnalysisError("the impedance simulation of robot '" + robot.name + "' (a step of the set-point at the '" + o.link +
                        "' point, axes " + o.axes + ") failed: " + libraryReason(e.what()));
  }
}

OJson impedanceToJson(const ImpedanceResult& r) {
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
  j["warnings"] = r.warnings;
  return j;
}

Table impedanceToTable(const ImpedanceResult& r) {
  Table t;
  t.header = {"apparent_mass_kg", "predicted_time_constant_s", "time_constant_s", "rise_time_10_90_s", "overshoot_percent", "settling_time_2pct_s",
              "steady_state_error_m", "platform_displacement_m", "max_null_space_speed_rad_s"};
  t.rows.push_back({r.apparent_mass_kg, r.predicted_time_constant_s, r.reached_63 ? Table::Cell(r.time_constant_s) : Table::Cell(""),
                    r.rise_time_s >= 0 ? Table::Cell(r.rise_time_s) : Table::Cell(""), r.overshoot_percent, optCell(r.settling_time_s),
                    r.steady_state_error_m, r.platform_displacement_m, r.max_null_space_speed_rad_s});
  return t;
}

std::string impedanceSeriesCsv(const ImpedanceResult& r) {
  Table t;
  t.header = {"t_s", "progress", "tool_x_m", "tool_y_m", "tool_z_m", "base_x_m", "base_y_m", "base_yaw_rad", "null_space_speed_rad_s"};
  for (size_t k = 0; k < r.t.size(); ++k)
    t.rows.push_back({r.t[k], r.progress[k], r.tool[k].x(), r.tool[k].y(), r.tool[k].z(), r.base[k].x(), r.base[k].y(), r.base[k].z(), r.null_speed[k]});
  return toCsvText(t);
}

}  // namespace hstool
