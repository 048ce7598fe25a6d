// impedance's controller (seed 002 sec. III-A): the Cartesian impedance law tau = J^T (-K e - D x') + g(q)
// (eq. 3-8) with D(q) from the double diagonalization (footnote 2), the null-space damping projected with
// N = I - J^T (J^+)^T (eq. 20, 24-25), and the platform admittance M_b v' + D_b v = tau_b (eq. 2).
// The optional potentials: the point pairs (eq. 9-10), the singularity avoidance (eq. 11-13) and the end
// stops (eq. 17), each at the main task's level or in its null space (eq. 21-23, TermSpace in impedance.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Dense>

#include "analyses/impedance/impedance_impl.hpp"
#include "hstool/analyses/manipulability.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {
namespace impedance {
namespace st = SimTK;

std::string fmtShort(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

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

Eigen::MatrixXd armMassMatrix(const st::SimbodyMatterSubsystem& matter, const st::State& s, const std::vector<int>& arm_u,
                              const std::vector<double>& drive_B) {
  st::Matrix Ms;
  matter.calcM(s, Ms);
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  Eigen::MatrixXd Ma(na, na);
  for (Eigen::Index a = 0; a < na; ++a)
    for (Eigen::Index b = 0; b < na; ++b) Ma(a, b) = Ms(arm_u[static_cast<size_t>(a)], arm_u[static_cast<size_t>(b)]);
  for (size_t a = 0; a < drive_B.size() && a < arm_u.size(); ++a)
    Ma(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)) += drive_B[a];
  return Ma;
}

void Controller::compute(const st::State& s) const {
  if (key.matches(s)) return;
  const TaskJacobians tj = taskJacobians(s);
  if (singular(s, tj.Ja)) return;
  Lambda = tj.Li.inverse();  // eq. 4: Lambda = (J M^-1 J^T)^-1
  Lambda = 0.5 * (Lambda + Lambda.transpose());
  D = doubleDiagonalize(Lambda, K, o->zeta).D;  // D(q): the damping ratio holds along the motion
  const Eigen::VectorXd F = taskForce(s);
  endStops(s);
  singularityAvoidance(s, tj.Ja);
  collisionAvoidance(s);
  armTorques(s, tj, F);
  platformAdmittance(s, tj.J, F);
  key.set(s);
}

Controller::TaskJacobians Controller::taskJacobians(const st::State& s) const {
  const Eigen::MatrixXd J6 = frameJacobianVW(m->matter, s, body_index, station);  // 6 x nu, rows [v; w]
  const auto nt = static_cast<Eigen::Index>(rows.size());
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  TaskJacobians tj;
  tj.J.resize(nt, J6.cols());
  tj.Ja.resize(nt, na);
  for (Eigen::Index r = 0; r < nt; ++r) tj.J.row(r) = J6.row(rows[static_cast<size_t>(r)]);
  for (Eigen::Index c = 0; c < na; ++c) tj.Ja.col(c) = tj.J.col(arm_u[static_cast<size_t>(c)]);
  const Eigen::MatrixXd Ma = armMassMatrix(m->matter, s, arm_u, drive_B);
  Eigen::LDLT<Eigen::MatrixXd> Ml(Ma);
  tj.MiJt = Ml.solve(tj.Ja.transpose());
  tj.Li = tj.Ja * tj.MiJt;
  return tj;
}

bool Controller::singular(const st::State& s, const Eigen::MatrixXd& Ja) const {
  Eigen::JacobiSVD<Eigen::MatrixXd> js(Ja);
  const auto& sv = js.singularValues();
  if (sv[sv.size() - 1] > 1e-2 * sv[0]) return false;
  std::string q;
  bool wild = false;
  for (size_t a = 0; a < arm_u.size(); ++a) wild = wild || !(std::abs(m->joints[a].getOneQ(s, 0)) < 1e4);
  for (size_t a = 0; a < arm_u.size(); ++a)
    q += (a ? ", " : "") + fmtNum(std::round(m->joints[a].getOneQ(s, 0) * 1e4) / 1e4);  // q, not u, indices
  // recorded, not thrown: the integrator would swallow an exception from inside a step
  if (fault.empty()) {
    fault = "the arm reached a singular configuration for the task axes at t = " + fmtNum(std::round(s.getTime() * 1e4) / 1e4) +
            " s (q = [" + q + "] rad, task Jacobian condition > 100)";
    fault_q = "[" + q + "]";
    fault_diverged = wild;
  }
  tau_arm = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(arm_u.size()));
  null_speed = tau_arm;
  tau_lim = tau_sa = tau_ca = tau_arm;
  V_lim = V_sa = m_kin = V_ca = 0;
  base_udot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(base_u.size()));
  key.clear();
  return true;
}

Eigen::VectorXd Controller::taskForce(const st::State& s) const {
  // the task error and velocity
  const Eigen::Vector3d x = toEigen(body().findStationLocationInGround(s, station));
  const Eigen::Vector3d v = toEigen(body().findStationVelocityInGround(s, station));
  const Eigen::Vector3d w = toEigen(body().getBodyAngularVelocity(s));
  const Eigen::Matrix3d R = toEigen(body().getBodyRotation(s));
  Eigen::Matrix<double, 6, 1> e6, v6;
  e6.head<3>() = x - xd;
  e6.tail<3>() = rotationVector(R * Rd.transpose());
  v6.head<3>() = v;
  v6.tail<3>() = w;
  const auto nt = static_cast<Eigen::Index>(rows.size());
  Eigen::VectorXd e(nt), xdot(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    e[r] = e6[rows[static_cast<size_t>(r)]];
    xdot[r] = v6[rows[static_cast<size_t>(r)]];
  }
  const Eigen::VectorXd F = -K * e - D * xdot;  // eq. 5-6
  return F;
}

Eigen::MatrixXd Controller::armTaskJacobian(const st::State& s) const {
  const Eigen::MatrixXd J6 = frameJacobianVW(m->matter, s, body_index, station);
  Eigen::MatrixXd Ja(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(arm_u.size()));
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < arm_u.size(); ++c) Ja(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = J6(rows[r], arm_u[c]);
  return Ja;
}

namespace {
// seed 002 eq. 17's unilateral spring at distance d from a limit (EndStopOptions): V and dV/dd, with
// the linear continuation below d = 1e-3 rho
std::pair<double, double> endStopSpring(double d, double rho, double k) {
  if (d >= rho) return {0.0, 0.0};
  const double eps = 1e-3 * rho, dd = std::max(d, eps);
  const double V = 0.5 * k * rho * (rho - dd) * (rho - dd) / dd, dV = -0.5 * k * rho * (rho * rho / (dd * dd) - 1);
  return {V + dV * (d - dd), dV};
}
}  // namespace

void Controller::endStops(const st::State& s) const {
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  tau_lim = Eigen::VectorXd::Zero(na);
  V_lim = 0;
  limit_distance = std::numeric_limits<double>::infinity();
  limit_joint = -1;
  const EndStopOptions& e = o->end_stops;
  for (Eigen::Index a = 0; a < na; ++a) {
    const size_t j = static_cast<size_t>(a);
    const double q = m->joints[j].getOneQ(s, 0), qd = s.getU()[arm_u[j]];
    const bool has_lo = lower[j] > -1e8, has_up = upper[j] < 1e8;
    const double d_lo = has_lo ? q - lower[j] : std::numeric_limits<double>::infinity();
    const double d_up = has_up ? upper[j] - q : std::numeric_limits<double>::infinity();
    if ((has_lo || has_up) && std::min(d_lo, d_up) < limit_distance) {
      limit_distance = std::min(d_lo, d_up);
      limit_joint = static_cast<int>(a);
    }
    if (!e.on) continue;
    const double rho = e.activation_rad, k = e.stiffness_Nm_per_rad;
    const auto [V_l, dV_l] = has_lo ? endStopSpring(d_lo, rho, k) : std::pair<double, double>{0, 0};
    const auto [V_u, dV_u] = has_up ? endStopSpring(d_up, rho, k) : std::pair<double, double>{0, 0};
    V_lim += V_l + V_u;
    tau_lim[a] = -dV_l + dV_u;                                            // -dV/dq: d_lo = q - lower, d_up = upper - q
    const double zone = std::max({0.0, 1 - d_lo / rho, 1 - d_up / rho});  // (rho - d) / rho inside the zone
    tau_lim[a] -= e.damping_Nms_per_rad * zone * qd;
  }
}

void Controller::singularityAvoidance(const st::State& s, const Eigen::MatrixXd& Ja) const {
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  tau_sa = Eigen::VectorXd::Zero(na);
  V_sa = 0;
  m_kin = kinematicManipulability(Ja);  // eq. 11
  if (!o->singularity.on) return;
  const SingularityPotential p = singularityPotential(m_kin, o->singularity.k_s, o->singularity.m_0);  // eq. 12
  V_sa = p.V;
  if (p.dV_dm == 0) return;
  const Eigen::MatrixXd AJ = (Ja * Ja.transpose()).ldlt().solve(Ja);  // (Ja Ja^T)^-1 Ja
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < na; ++k) {
    st::State sp = s;
    const double q = m->joints[static_cast<size_t>(k)].getOneQ(s, 0);
    m->joints[static_cast<size_t>(k)].setOneQ(sp, 0, q + h);
    m->system.realize(sp, st::Stage::Position);
    const Eigen::MatrixXd Jp = armTaskJacobian(sp);
    m->joints[static_cast<size_t>(k)].setOneQ(sp, 0, q - h);
    m->system.realize(sp, st::Stage::Position);
    const Eigen::MatrixXd dJ = (Jp - armTaskJacobian(sp)) / (2 * h);
    const double dm = m_kin * (AJ.array() * dJ.array()).sum();  // m tr((J J^T)^-1 J dJ^T)
    tau_sa[k] = -p.dV_dm * dm;                                  // eq. 13
  }
}

void Controller::collisionAvoidance(const st::State& s) const {
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  tau_ca = Eigen::VectorXd::Zero(na);
  V_ca = 0;
  pair_distance = std::numeric_limits<double>::infinity();
  pair_nearest = -1;
  const CollisionAvoidanceOptions& c = o->collision;
  if (!c.on) return;
  auto point = [&](st::MobilizedBodyIndex b, const st::Vec3& p, Eigen::Vector3d& x, Eigen::MatrixXd& Jt) {
    Jt = Eigen::MatrixXd::Zero(3, na);
    if (!b.isValid()) {  // a world point (an obstacle, eq. 10)
      x = toEigen(p);
      return;
    }
    const st::MobilizedBody& mb = m->matter.getMobilizedBody(b);
    x = toEigen(mb.findStationLocationInGround(s, p));
    const Eigen::MatrixXd J6 = frameJacobianVW(m->matter, s, b, p);
    for (Eigen::Index a = 0; a < na; ++a) Jt.col(a) = J6.col(arm_u[static_cast<size_t>(a)]).head<3>();
  };
  Eigen::VectorXd qd(na);
  for (Eigen::Index a = 0; a < na; ++a) qd[a] = s.getU()[arm_u[static_cast<size_t>(a)]];
  for (size_t i = 0; i < pair_a.size(); ++i) {
    Eigen::Vector3d xa, xb;
    Eigen::MatrixXd Ja, Jb;
    point(pair_a[i], station_a[i], xa, Ja);
    point(pair_b[i], station_b[i], xb, Jb);
    const Eigen::Vector3d r = xa - xb;
    const double len = r.norm(), d = len - c.radius_m;
    if (d < pair_distance) {
      pair_distance = d;
      pair_nearest = static_cast<int>(i);
    }
    if (!(d < c.activation_m) || !(len > 0)) continue;
    const Eigen::Vector3d n = r / len;
    const auto [V, dV] = endStopSpring(d, c.activation_m, c.stiffness_N_per_m);  // the same progressive spring
    // d' from the arm's joint rates only (n^T (J_a - J_b) q'_arm): the torque maps through the arm's columns
    // alone, so this keeps the damping's power -c zone d'^2 <= 0 when the platform moves the base (review 002 #6)
    const double ddot = n.dot((Ja - Jb) * qd), zone = 1 - d / c.activation_m;
    V_ca += V;
    tau_ca += (Ja - Jb).transpose() * n * (-dV - c.damping_Ns_per_m * zone * ddot);  // eq. 9: -dV/dq - D_q,ca(q) q'
  }
}

double Controller::energy(const st::State& s) const {
  double T = m->system.calcKineticEnergy(s);
  const Eigen::Vector3d x = toEigen(body().findStationLocationInGround(s, station));
  const Eigen::Matrix3d R = toEigen(body().getBodyRotation(s));
  Eigen::Matrix<double, 6, 1> e6;
  e6.head<3>() = x - xd;
  e6.tail<3>() = rotationVector(R * Rd.transpose());
  Eigen::VectorXd e(static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) e[static_cast<Eigen::Index>(r)] = e6[rows[r]];
  return T + 0.5 * e.dot(K * e) + V_lim + V_sa + V_ca;
}

void Controller::armTorques(const st::State& s, const TaskJacobians& tj, const Eigen::VectorXd& F) const {
  // eq. 21: tau = J^T F (eq. 8) + the main-space terms + N tau_null, N = I - J^T (J^+)^T,
  // J^+ = M^-1 J^T Lambda (eq. 24-25); tau_null = -D_q,d q' (eq. 20) + the null-space terms (eq. 23)
  const auto nt = static_cast<Eigen::Index>(rows.size());
  const auto na = static_cast<Eigen::Index>(arm_u.size());
  const Eigen::MatrixXd& Ja = tj.Ja;
  Eigen::VectorXd qd(na);
  for (Eigen::Index a = 0; a < na; ++a) qd[a] = s.getU()[arm_u[static_cast<size_t>(a)]];
  Eigen::VectorXd tau_main = Eigen::VectorXd::Zero(na), tau_null = -o->null_damping_Nms_per_rad * qd;
  (o->end_stops.space == TermSpace::Main ? tau_main : tau_null) += tau_lim;
  (o->singularity.space == TermSpace::Main ? tau_main : tau_null) += tau_sa;
  (o->collision.space == TermSpace::Main ? tau_main : tau_null) += tau_ca;
  if (na > nt) {
    const Eigen::MatrixXd Jpinv = tj.MiJt * Lambda;
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(na, na) - Ja.transpose() * Jpinv.transpose();
    tau_arm = Ja.transpose() * F + tau_main + N * tau_null;
    null_speed = (Eigen::MatrixXd::Identity(na, na) - Jpinv * Ja) * qd;
  } else {  // not redundant: J is square and invertible here, N = 0 exactly (not its rounding residue)
    tau_arm = Ja.transpose() * F + tau_main;
    null_speed = Eigen::VectorXd::Zero(na);
  }
}

void Controller::platformAdmittance(const st::State& s, const Eigen::MatrixXd& J, const Eigen::VectorXd& F) const {
  // the platform (eq. 2): M_b v' + D_b v = tau_b, tau_b the base's share of J^T F
  base_udot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(base_u.size()));
  if (!o->platform) return;
  Eigen::VectorXd tb(3);
  for (int k = 0; k < 3; ++k) tb[k] = J.col(base_u[static_cast<size_t>(k)]).dot(F);  // Simbody Planar: yaw, x, y
  const double phi = m->baseBody.getOneQ(s, 0), wz = m->baseBody.getOneU(s, 0);
  const double vx = m->baseBody.getOneU(s, 1), vy = m->baseBody.getOneU(s, 2);
  if (m->model.base.type == BaseType::DiffDrive) {
    const double c = std::cos(phi), sn = std::sin(phi);
    const double v_f = vx * c + vy * sn;
    const double tv = tb[1] * c + tb[2] * sn, tw = tb[0];
    const double vdot = (tv - o->platform_damping_Ns_per_m_Nms_per_rad[0] * v_f) / o->platform_mass_kg_kgm2[0],
                 wdot = (tw - o->platform_damping_Ns_per_m_Nms_per_rad[2] * wz) / o->platform_mass_kg_kgm2[2];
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
    const double abx = (tbx - o->platform_damping_Ns_per_m_Nms_per_rad[0] * vbx) / o->platform_mass_kg_kgm2[0],
                 aby = (tby - o->platform_damping_Ns_per_m_Nms_per_rad[1] * vby) / o->platform_mass_kg_kgm2[1];
    base_udot[0] = (tb[0] - o->platform_damping_Ns_per_m_Nms_per_rad[2] * wz) / o->platform_mass_kg_kgm2[2];
    base_udot[1] = c * abx - sn * aby - wz * vy;
    base_udot[2] = sn * abx + c * aby + wz * vx;
  }
}

namespace {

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

void addControllerElements(MultibodyImpl& m, const std::shared_ptr<Controller>& ctl, const RobotModel& robot, bool platform) {
  st::Force::Custom(m.forces, new ImpedanceForce(ctl, m.matter, toSim(robot.gravity)));
  // the engaged drives (active, hybrid and compliant joints, which impedance commands alike) turn with their joints: their rotors in the
  // plant, their n^2 I_r in the controller's M and hence in Lambda (issue 17)
  const std::vector<bool> engaged = drivesEngagedByMode(robot);
  ctl->drive_B.assign(robot.dof(), 0.0);
  for (size_t j = 0; j < robot.dof(); ++j) {
    if (!engaged[j] || !robot.joints[j].drive || !(robot.joints[j].drive->reflected_inertia > 0)) continue;
    ctl->drive_B[j] = robot.joints[j].drive->reflected_inertia;
    st::MobilizedBody rotor;
    m.addDriveRotor(j, rotor);
    ctl->rotors.emplace_back(j, rotor);
  }
  if (platform) st::Motion::Custom(m.baseBody, new PlatformMotion(ctl));
}

}  // namespace impedance
}  // namespace hstool
