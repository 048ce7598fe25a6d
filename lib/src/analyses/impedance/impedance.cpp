// impedance (seed 002 sec. III-A): see impedance.hpp; checks in docs/validation.md. The driver
// analyseImpedance over its steps: the controller and its task axes, the start pose and its checks,
// the design at the start (the task inertia of eq. 4 and the double-diagonalization damping of
// footnote 2), the predictions along the step, then the simulation and its summary (simulate.cpp).
// The control law itself (eq. 3-8, 20-25, 2) is in controller.cpp.
#include "hstool/analyses/impedance.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <string>

#include <Eigen/Dense>

#include "analyses/impedance/impedance_impl.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"
#include "hstool/numerics/second_order.hpp"

namespace hstool {
namespace st = SimTK;

DoubleDiagonalization doubleDiagonalize(const Eigen::MatrixXd& Lambda, const Eigen::MatrixXd& K, double zeta) {
  // K v = k0 Lambda v with V^T Lambda V = I, V^T K V = diag(k0): Q = V^-1 gives Q^T Q = Lambda and
  // Q^T diag(k0) Q = K (footnote 2)
  if (Lambda.rows() == 0 || Lambda.rows() != Lambda.cols() || K.rows() != Lambda.rows() || K.cols() != Lambda.cols())
    throw AnalysisError("double diagonalization: the task inertia (" + std::to_string(Lambda.rows()) + " x " +
                        std::to_string(Lambda.cols()) + ") and the stiffness (" + std::to_string(K.rows()) + " x " +
                        std::to_string(K.cols()) + ") must be square, non-empty and of one size");
  if (!Lambda.allFinite() || !K.allFinite() || !std::isfinite(zeta))
    throw AnalysisError("double diagonalization: the task inertia, the stiffness or the damping ratio is not finite");
  auto scales = [&] {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> el(Lambda, Eigen::EigenvaluesOnly), ek(K, Eigen::EigenvaluesOnly);
    return " (task inertia eigenvalues " + fmtNum(el.eigenvalues().minCoeff()) + " ... " + fmtNum(el.eigenvalues().maxCoeff()) +
           ", stiffness eigenvalues " + fmtNum(ek.eigenvalues().minCoeff()) + " ... " + fmtNum(ek.eigenvalues().maxCoeff()) + ")";
  };
  if (Eigen::LLT<Eigen::MatrixXd>(Lambda).info() != Eigen::Success)
    throw AnalysisError("double diagonalization: the task inertia is not positive definite" + scales() +
                        " (the link masses and inertias out of range for double precision, or a singular arm)");
  if (Eigen::LLT<Eigen::MatrixXd>(K).info() != Eigen::Success)
    throw AnalysisError("double diagonalization: the stiffness is not positive definite" + scales());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, Lambda, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (ges.info() != Eigen::Success)
    throw AnalysisError("double diagonalization failed: K v = k0 Lambda v has no solution in double precision" + scales() +
                        ": the task inertia is not positive definite or the stiffness is out of range");
  DoubleDiagonalization d;
  d.k0 = ges.eigenvalues();
  if (!d.k0.allFinite())
    throw AnalysisError("double diagonalization: the modal stiffnesses are not finite" + scales() +
                        ": the stiffness is out of range for double precision");
  if (!(d.k0.minCoeff() > 0))
    throw AnalysisError("double diagonalization: a modal stiffness k0 = " + fmtNum(d.k0.minCoeff()) + " 1/s^2 is not positive" + scales() +
                        ": the stiffnesses are too far apart in scale (or too small) for double precision");
  d.modes = ges.eigenvectors();
  d.Q = d.modes.inverse();
  d.omega = d.k0.cwiseSqrt();
  d.D = 2 * d.Q.transpose() * (zeta * d.omega).asDiagonal() * d.Q;
  d.D = 0.5 * (d.D + d.D.transpose());
  if (!d.D.allFinite() || !d.Q.allFinite() || !d.omega.allFinite())
    throw AnalysisError("double diagonalization: the damping 2 zeta sqrt(k0) is not finite (zeta = " + fmtNum(zeta) + ", k0 up to " +
                        fmtNum(d.k0.maxCoeff()) + " 1/s^2)");
  return d;
}

namespace {
using impedance::Controller;
using impedance::StepDirection;

// The task rows of o.axes, their names and the diagonal stiffness K of eq. 5.
std::shared_ptr<Controller> makeController(const RobotModel& robot, const ImpedanceOptions& o, ImpedanceResult& res) {
  auto ctl = std::make_shared<Controller>();
  ctl->o = &o;
  ctl->rows = taskRows(o.axes);
  for (int r : ctl->rows) res.task_axes.push_back(taskRowName(r));
  const auto nt = static_cast<Eigen::Index>(ctl->rows.size());
  Eigen::VectorXd kdiag(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl->rows[static_cast<size_t>(r)];
    kdiag[r] = row < 3 ? o.stiffness_trans_N_per_m[row] : o.stiffness_rot_Nm_per_rad[row - 3];
  }
  ctl->K = kdiag.asDiagonal();
  for (const auto& J : robot.joints) {
    ctl->lower.push_back(J.limits.lower);
    ctl->upper.push_back(J.limits.upper);
  }
  if (robot.dof() < static_cast<size_t>(nt))
    throw AnalysisError("the arm has " + std::to_string(robot.dof()) + " joints, fewer than the " + std::to_string(nt) + " task axes (" +
                        toString(o.axes) + ")");
  return ctl;
}

struct StartPose {
  st::State s0;
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
};

// The controller tied to the built system, the start state (the base locked unless the platform
// follows, the wheels locked), the pose x0, R0 and the set-point x_d = x0 + step, R_d = R(step) R0.
StartPose startPose(Multibody& sim, Controller& ctl, const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o,
                    ImpedanceResult& res) {
  MultibodyImpl& m = sim.impl();
  ctl.m = &m;
  ctl.body_index = m.body(o.link).getMobilizedBodyIndex();
  ctl.station = m.stationOnBody(o.link, o.point_m);
  for (size_t j = 0; j < robot.dof(); ++j) {
    ctl.arm_u.push_back(sim.jointU(static_cast<int>(j)));
    res.joints.push_back(robot.joints[j].name);
  }
  ctl.base_u = sim.baseU();
  // the arm joints upstream of a body (a set of joint numbers as a bit string); equal for both ends of a
  // pair, no arm joint changes their distance: J_a - J_b = 0, the pair would count V and push nothing
  auto movedBy = [&](const std::string& link) {
    std::string bits(robot.dof(), '0');
    if (link.empty()) return bits;
    for (st::MobilizedBody b = m.body(link); b.getMobilizedBodyIndex() != st::GroundIndex; b = b.getParentMobilizedBody())
      for (size_t j = 0; j < robot.dof(); ++j)
        if (m.joints[j].getMobilizedBodyIndex() == b.getMobilizedBodyIndex()) bits[j] = '1';
    return bits;
  };
  for (size_t i = 0; i < o.collision.pairs.size(); ++i) {
    const PointPair& pp = o.collision.pairs[i];
    if (movedBy(pp.link_a) == movedBy(pp.link_b))
      throw InputError(o.source_file, "/impedance/collision_avoidance/pairs/" + std::to_string(i),
                       "no arm joint moves link '" + pp.link_a + "' relative to " +
                           (pp.link_b.empty() ? "the world point" : "link '" + pp.link_b + "'") +
                           ": the pair (eq. 9) would count its V and never push");
  }
  for (const auto& pp : o.collision.pairs) {  // eq. 9-10's point pairs
    ctl.pair_a.push_back(m.body(pp.link_a).getMobilizedBodyIndex());
    ctl.station_a.push_back(m.stationOnBody(pp.link_a, pp.p_a));
    ctl.pair_b.push_back(pp.link_b.empty() ? st::MobilizedBodyIndex() : m.body(pp.link_b).getMobilizedBodyIndex());
    ctl.station_b.push_back(pp.link_b.empty() ? toSim(pp.p_b) : m.stationOnBody(pp.link_b, pp.p_b));
  }
  for (const auto& J : robot.joints)
    if (J.mode == JointMode::Passive || J.mode == JointMode::Compliant)
      res.warnings.push_back("joint '" + J.name + "' is " + toString(J.mode) + ": the impedance commands it like an active joint");
  sim.setState(state);
  for (const auto& [j, rotor] : ctl.rotors) {  // the drive rotors start with their joints
    rotor.setOneQ(m.state, 0, m.joints[j].getOneQ(m.state, 0));
    rotor.setOneU(m.state, 0, m.joints[j].getOneU(m.state, 0));
  }
  StartPose p;
  p.s0 = m.state;
  if (robot.base.moving() && !o.platform) m.baseBody.lock(p.s0, st::Motion::Position);
  for (auto& w : m.wheels) w.lock(p.s0, st::Motion::Position);
  m.system.realize(p.s0, st::Stage::Position);
  p.x0 = toEigen(ctl.body().findStationLocationInGround(p.s0, ctl.station));
  p.R0 = toEigen(ctl.body().getBodyRotation(p.s0));
  ctl.xd = p.x0 + o.step_m;
  const double ang = o.step_rot_rad.norm();
  ctl.Rd = (ang > 0 ? Eigen::AngleAxisd(ang, o.step_rot_rad / ang).toRotationMatrix() : Eigen::Matrix3d::Identity()) * p.R0;
  m.system.realize(p.s0, st::Stage::Acceleration);
  if (!std::isfinite(p.s0.getUDot().normRMS()) || !p.x0.allFinite())
    throw AnalysisError(
        "the robot's accelerations at the start are not finite (gravity, masses or geometry of robot '" + robot.name +
        "' out of range for double precision" +
        std::string(o.potentials() ? ", or the parameters of end_stops, singularity_avoidance or collision_avoidance" : "") + ")");
  return p;
}

// The design at the start: Lambda (eq. 4), K and the damping D of the double diagonalization (footnote 2).
void designAtStart(const Controller& ctl, const st::State& s0, const RobotModel& robot, const ImpedanceOptions& o, ImpedanceResult& res) {
  ctl.compute(s0);
  if (!ctl.fault.empty()) {  // no task inertia exists here: Lambda, D and the modes are undefined
    std::string axes;
    for (const auto& a : res.task_axes) axes += (axes.empty() ? "" : ", ") + a;
    throw AnalysisError("the start configuration q = " + ctl.fault_q + " rad is singular for the task axes " + axes +
                        " (task Jacobian condition > 100): the task-space inertia does not exist there; choose another q or fewer task "
                        "axes (impedance.axes)");
  }
  res.Lambda = ctl.Lambda;
  res.K = ctl.K;
  res.D = ctl.D;
  res.dd = doubleDiagonalize(res.Lambda, res.K, o.zeta);
  res.redundant = robot.dof() > ctl.rows.size();
}

// The step direction on the task rows (translation, else rotation), normalized.
StepDirection stepDirection(const Controller& ctl, const ImpedanceOptions& o) {
  const auto nt = static_cast<Eigen::Index>(ctl.rows.size());
  StepDirection d;
  d.trans = o.step_m.norm() > 0;
  d.e = Eigen::VectorXd::Zero(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl.rows[static_cast<size_t>(r)];
    d.e[r] = d.trans ? (row < 3 ? o.step_m[row] : 0) : (row >= 3 ? o.step_rot_rad[row - 3] : 0);
  }
  d.amp = d.e.norm();
  if (d.amp == 0) throw AnalysisError("the step has no component along the task axes (" + std::string(toString(o.axes)) + ")");
  d.e /= d.amp;
  return d;
}

// The decoupled 1-DOF prediction along the step: m = e^T Lambda e (the other task axes held by their
// springs), k = e^T K e, w = sqrt(k / m) with damping ratio zeta.
void predictOneDof(const StepDirection& d, const ImpedanceOptions& o, ImpedanceResult& res) {
  const Eigen::VectorXd& e = d.e;
  res.apparent_mass_kg = e.dot(res.Lambda * e);  // the other task axes held by their springs
  const double keff = e.dot(res.K * e), w = std::sqrt(keff / res.apparent_mass_kg);
  res.predicted_time_constant_s = secondOrderCrossing(w, o.zeta, 1 - std::exp(-1.0));
  res.predicted_overshoot_percent = o.zeta < 1 ? 100 * std::exp(-M_PI * o.zeta / std::sqrt(1 - o.zeta * o.zeta)) : 0;
}

// The linearized task dynamics at q (base held): each mode of footnote 2 a damped oscillator from its
// share of -step; its 63 % time and overshoot on a fine grid.
void predictLinear(const StepDirection& d, const ImpedanceOptions& o, ImpedanceResult& res) {
  const Eigen::VectorXd e = d.e;
  const double amp = d.amp;
  const Eigen::VectorXd y0 = res.dd.Q * (-amp * e);
  const double z = o.zeta;
  auto h = [z](double wi, double t) { return secondOrderOffsetDecay(wi, z, t); };
  res.linear_progress = [dd = res.dd, y0, e, amp, h](double t) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(y0.size());
    for (Eigen::Index i = 0; i < y0.size(); ++i) x += dd.modes.col(i) * y0[i] * h(dd.omega[i], t);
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

// The task priorities of eq. 21-23 as built (TermSpace): which term acts in which space, and the
// checks of the potentials at the start (a joint at or beyond its limit; a null-space term on an arm
// that is not redundant for the task axes has no effect).
void taskPriorities(const Controller& ctl, const RobotModel& robot, const ImpedanceOptions& o, ImpedanceResult& res) {
  res.main_space_terms = {"cartesian impedance J^T (-K e - D x') (eq. 5-8)"};
  res.null_space_terms = {"null-space damping -D_q,d q' (eq. 20)"};
  if (o.end_stops.on)
    (o.end_stops.space == TermSpace::Main ? res.main_space_terms : res.null_space_terms).push_back("joint end stops (eq. 17)");
  if (o.singularity.on)
    (o.singularity.space == TermSpace::Main ? res.main_space_terms : res.null_space_terms).push_back("singularity avoidance (eq. 11-13)");
  if (o.collision.on)
    (o.collision.space == TermSpace::Main ? res.main_space_terms : res.null_space_terms)
        .push_back("point-pair collision avoidance (eq. 9-10)");
  const bool null_terms = (o.end_stops.on && o.end_stops.space == TermSpace::Null) ||
                          (o.singularity.on && o.singularity.space == TermSpace::Null) ||
                          (o.collision.on && o.collision.space == TermSpace::Null);
  if (o.platform)
    res.energy_note =
        "passivity not applicable with a platform: energy_J (the kinetic energy of the prescribed base bodies, without "
        "the admittance's virtual 1/2 v^T M_b v) is not a storage function (max_energy_increase_J null)";
  else if (null_terms)
    res.energy_note =
        "a potential in the null space: N (-dV/dq) is not the gradient of the V counted in energy_J, so the rise "
        "certifies nothing (max_energy_increase_J null)";
  if (null_terms && !res.redundant)
    res.warnings.push_back(
        "the arm is not redundant for the task axes (N = 0): the null-space potentials have no effect; use \"space\": "
        "\"main\"");
  if (o.end_stops.on && ctl.limit_joint >= 0 && !(ctl.limit_distance > 0))
    throw AnalysisError("joint '" + robot.joints[static_cast<size_t>(ctl.limit_joint)].name +
                        "' starts at or beyond its limit: the end stops (eq. 17) need a start inside the limits");
  if (o.collision.on && !(ctl.pair_distance > 0))
    throw InputError(o.source_file, "/impedance/collision_avoidance/pairs/" + std::to_string(std::max(ctl.pair_nearest, 0)),
                     "this point pair of the collision avoidance (eq. 9-10) starts in contact (surface distance " +
                         impedance::fmtShort(ctl.pair_distance) + " m at the start): the start must keep every pair apart");
}

ImpedanceResult analyseImpedanceUnwrapped(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o) {
  if (o.platform && robot.base.type != BaseType::DiffDrive && robot.base.type != BaseType::Omni && robot.base.type != BaseType::PlanarFree)
    throw AnalysisError(std::string("a platform admittance needs a diff-drive, omni or planar base, not ") + toString(robot.base.type));
  ImpedanceResult res;
  res.robot = robot.name;
  res.link = o.link;
  res.axes = o.axes;
  res.zeta = o.zeta;
  auto ctl = makeController(robot, o, res);
  Multibody sim(robot, [&](MultibodyImpl& m) { impedance::addControllerElements(m, ctl, robot, o.platform); });
  MultibodyImpl& m = sim.impl();
  const StartPose start = startPose(sim, *ctl, robot, state, o, res);
  designAtStart(*ctl, start.s0, robot, o, res);
  if (o.potentials()) taskPriorities(*ctl, robot, o, res);
  const StepDirection dir = stepDirection(*ctl, o);
  predictOneDof(dir, o, res);
  predictLinear(dir, o, res);
  const impedance::StepBudget budget = impedance::stepBudget(m, start.s0, *ctl, res, o);
  const impedance::SimulationEnd end = impedance::simulateStep(m, start.s0, *ctl, start.x0, start.R0, dir, budget, robot, o, res);
  impedance::summarise(m, *ctl, end, robot, state, o, res);
  return res;
}
}  // namespace

ImpedanceTerms impedanceTermsAt(const RobotModel& robot, const RobotState& state, const ImpedanceOptions& o) {
  ImpedanceResult res;
  auto ctl = makeController(robot, o, res);
  Multibody sim(robot, [&](MultibodyImpl& m) { impedance::addControllerElements(m, ctl, robot, o.platform); });
  const StartPose start = startPose(sim, *ctl, robot, state, o, res);
  st::State s = start.s0;
  sim.impl().system.realize(s, st::Stage::Velocity);
  ctl->compute(s);
  if (!ctl->fault.empty()) throw AnalysisError(ctl->fault);
  ImpedanceTerms t;
  t.end_stop_energy_J = ctl->V_lim;
  t.singularity_energy_J = ctl->V_sa;
  t.manipulability = ctl->m_kin;
  t.energy_J = ctl->energy(s);
  t.end_stop_torque_Nm = ctl->tau_lim;
  t.singularity_torque_Nm = ctl->tau_sa;
  t.collision_energy_J = ctl->V_ca;
  t.collision_torque_Nm = ctl->tau_ca;
  t.min_pair_distance_m = o.collision.pairs.empty() ? 0 : ctl->pair_distance;
  t.arm_torque_Nm = ctl->tau_arm;
  return t;
}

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
                        "' point, axes " + toString(o.axes) + ") failed: " + libraryReason(e.what()));
  }
}

}  // namespace hstool
