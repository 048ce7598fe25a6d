// passive-select: the online passive selection of seed 004 sec. 4.2 (Fig. 7). A time simulation of
// the free-floating robot under a tool wrench that switches every segment; at each segment's start
// the passive joint is chosen by the static reaction criterion (eq. 22-23, 26) at the current
// configuration and switched; the joint that leaves passive mode goes back to its active error
// dynamics (eq. 15) with the position error it accumulated (the re-activation transient of sec. 4.2).
// The passive joints carry the residual friction of eq. 12 (off by default).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "multibody/multibody_impl.hpp"
#include "passive_select_steps.hpp"

namespace hstool {

namespace st = SimTK;

double PassiveFriction::torque(double qd) const {
  // seed 004 eq. 12 (delta = 2 assumed; sgn regularized)
  const double fs = static_Nm >= 0 ? static_Nm : coulomb_Nm;
  const double x = qd / stribeck_velocity_rad_s;
  return (coulomb_Nm + (fs - coulomb_Nm) * std::exp(-x * x)) * std::tanh(qd / sign_velocity_rad_s) + viscous_Nms_per_rad * qd;
}

namespace {

using namespace passive_select;

Eigen::Matrix<double, 6, 1> unitWrench(const std::string& name, double mag) {
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k)
    if (name == kComponent[k]) w[k] = mag;
  return w;
}

/// The accelerations (all mobilities) and the instant's response at the Multibody's current state
/// (realized to Velocity): see instantaneousResponse.
struct Eval {
  Eigen::VectorXd udot;
  InstantResponse r;
};
Eval evaluate(Multibody& mb, const std::vector<bool>& passive, const Eigen::Matrix<double, 6, 1>& W, const Eigen::VectorXd& q_set,
              const OnlineOptions& on) {
  MultibodyImpl& m = mb.impl();
  const RobotModel& robot = mb.model();
  const int n = mb.nu();
  const Eigen::MatrixXd M = mb.rigidMassMatrix();
  st::Vector zero(n, 0.0), res;  // C(q, u): the residual of inverse dynamics at zero acceleration, no applied force
  m.matter.calcResidualForceIgnoringConstraints(
      m.state, zero, st::Vector_<st::SpatialVec>(m.matter.getNumBodies(), st::SpatialVec(st::Vec3(0), st::Vec3(0))), zero, res);
  Eigen::VectorXd f = mb.frameJacobian(robot.tool->link, robot.tool->offset.p).transpose() * W - mb.gravityTorques();
  for (int i = 0; i < n; ++i) f[i] -= res[i];
  const std::vector<int> bu = mb.baseU();
  std::vector<bool> known(static_cast<size_t>(n), true);
  for (int k = 3; k < 6; ++k) known[static_cast<size_t>(bu[static_cast<size_t>(k)])] = false;  // translation free
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n);                                                // attitude and wheels held: zero
  const size_t nj = robot.joints.size();
  Eigen::VectorXd qd(nj), q(nj);
  for (size_t j = 0; j < nj; ++j) {
    q[static_cast<Eigen::Index>(j)] = m.joints[j].getOneQ(m.state, 0);
    qd[static_cast<Eigen::Index>(j)] = m.joints[j].getOneU(m.state, 0);
    const int u = mb.jointU(static_cast<int>(j));
    const Eigen::Index ji = static_cast<Eigen::Index>(j);
    if (passive[j]) {
      known[static_cast<size_t>(u)] = false;
      f[u] -= on.friction.torque(qd[ji]);  // eq. 12: the residual friction opposes the motion
    } else {
      a[u] = -on.kp * (q[ji] - q_set[ji]) - on.kd * qd[ji];  // eq. 15
    }
  }
  std::vector<int> U, K;
  for (int i = 0; i < n; ++i) (known[static_cast<size_t>(i)] ? K : U).push_back(i);
  Eigen::MatrixXd Muu(U.size(), U.size());
  Eigen::VectorXd rhs(U.size());
  for (size_t i = 0; i < U.size(); ++i) {
    rhs[static_cast<Eigen::Index>(i)] = f[U[i]];
    for (int k : K) rhs[static_cast<Eigen::Index>(i)] -= M(U[i], k) * a[k];
    for (size_t k = 0; k < U.size(); ++k) Muu(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = M(U[i], U[k]);
  }
  const Eigen::VectorXd au = Muu.ldlt().solve(rhs);
  for (size_t i = 0; i < U.size(); ++i) a[U[i]] = au[static_cast<Eigen::Index>(i)];
  const Eigen::VectorXd tau = M * a - f;  // what the held mobilities' actuators supply
  Eval e;
  e.udot = a;
  e.r.base_torque = Eigen::Vector3d(tau[bu[0]], tau[bu[1]], tau[bu[2]]);
  e.r.qddot.resize(static_cast<Eigen::Index>(nj));
  e.r.joint_torque.resize(static_cast<Eigen::Index>(nj));
  for (size_t j = 0; j < nj; ++j) {
    const int u = mb.jointU(static_cast<int>(j));
    e.r.qddot[static_cast<Eigen::Index>(j)] = a[u];
    e.r.joint_torque[static_cast<Eigen::Index>(j)] = passive[j] ? 0.0 : tau[u];
  }
  return e;
}

void requireFloating(const RobotModel& robot) {
  if (robot.base.type != BaseType::FreeFloating)
    throw AnalysisError("the online passive selection (seed 004 sec. 4.2) needs a free-floating base (this one is " +
                        std::string(toString(robot.base.type)) + ")");
  if (!robot.tool) throw AnalysisError("the robot has no tool point (the wrench acts there)");
}

std::vector<bool> passiveMask(size_t nj, const std::vector<int>& passive) {
  std::vector<bool> p(nj, false);
  for (int j : passive) p.at(static_cast<size_t>(j)) = true;
  return p;
}

/// The wheels' axes in the world (A) and its pseudo-inverse: u = A^+ tau (seed 004's reaction inputs).
struct Wheels {
  Eigen::MatrixXd A, Apinv;
  std::vector<double> sat;
  bool all_sat = false;
};
Wheels wheels(Multibody& mb, const RobotModel& robot) {
  Wheels w;
  const size_t n = robot.base.reaction_wheels.size();
  w.A = Eigen::MatrixXd(3, static_cast<Eigen::Index>(n));
  w.all_sat = n > 0;
  const Eigen::Matrix3d Rb = baseRotation(mb, robot);
  for (size_t i = 0; i < n; ++i) {
    w.A.col(static_cast<Eigen::Index>(i)) = Rb * robot.base.reaction_wheels[i].axis;
    w.sat.push_back(robot.base.reaction_wheels[i].max_torque);
    w.all_sat = w.all_sat && w.sat.back() > 0;
  }
  w.Apinv = n ? Eigen::MatrixXd(w.A.completeOrthogonalDecomposition().pseudoInverse()) : Eigen::MatrixXd(0, 3);
  return w;
}

/// The selection key of a base torque (eq. 23 / 26): the part no wheel resists first, then the
/// largest wheel torque (over its saturation when every wheel has one, eq. 23).
std::pair<double, double> selectionKey(const Wheels& w, const Eigen::Vector3d& tau) {
  const Eigen::VectorXd u = w.Apinv * tau;
  double worst = 0;
  for (Eigen::Index i = 0; i < u.size(); ++i) worst = std::max(worst, std::abs(u[i]) / (w.all_sat ? w.sat[static_cast<size_t>(i)] : 1.0));
  return {(tau - w.A * u).norm(), worst};
}

bool lower(const std::pair<double, double>& a, const std::pair<double, double>& b) {
  auto less = [](double x, double y) { return x < y - 1e-9 * std::max({1.0, std::abs(x), std::abs(y)}); };
  if (less(a.first, b.first)) return true;
  if (less(b.first, a.first)) return false;
  return less(a.second, b.second);
}

/// The passive joint for a wrench at configuration q (eq. 26 over the single candidates; none when
/// no candidate lowers the all-active reaction, or lowers its wheel torque by less than the fraction
/// min_reduction with the same unresisted part).
int selectPassive(const RobotModel& robot, const RobotState& s0, const Eigen::VectorXd& q, const Eigen::Matrix<double, 6, 1>& W,
                  const std::vector<int>& candidates, const Wheels& w, double min_reduction) {
  RobotState s = s0;
  s.q = q;
  s.qdot.setZero();
  const auto all = selectionKey(w, wrenchResponse(robot, s, {}, W).base_torque);
  auto best = all;
  int sel = -1;
  for (int j : candidates) {
    const auto k = selectionKey(w, wrenchResponse(robot, s, {j}, W).base_torque);
    if (lower(k, best)) {
      best = k;
      sel = j;
    }
  }
  const bool same_unresisted = !lower(best, {all.first, -1e300});  // best.first is not below all.first
  if (sel >= 0 && same_unresisted && best.second > all.second * (1 - min_reduction)) return -1;
  return sel;
}

}  // namespace

InstantResponse instantaneousResponse(const RobotModel& robot, const RobotState& state, const std::vector<int>& passive,
                                      const Eigen::Matrix<double, 6, 1>& wrench, const Eigen::VectorXd& q_set, const OnlineOptions& on) {
  requireFloating(robot);
  Multibody mb(robot);
  RobotState s = state;
  s.base_wz = 0;
  mb.setState(s);
  return evaluate(mb, passiveMask(robot.joints.size(), passive), wrench, q_set, on).r;
}

namespace {

/// One run: the state integrated by RK4 segment by segment; `switching` selects and switches the
/// passive joint, else every joint stays active. Appends the samples' fields of this run.
struct Run {
  std::vector<int> selected;  ///< per segment (-1: none)
  std::vector<Eigen::VectorXd> reactivated_error;
  std::vector<double> t;
  std::vector<int> seg;
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::Vector3d> tau;
  std::vector<Eigen::Vector3d> static_tau;
  std::vector<std::string> outside;  ///< "joint at t = ... s (q ... deg)", first time each joint left its limits
  /// per segment, over every step and the segment's end: max |u| inside the re-activation window
  /// (0 without a re-activation) and after it; the sum of |u|^2 h over the run
  std::vector<double> peak_react, peak_steady;
  double sum_sq = 0;
};

/// The stiffest rate of the integrated equations (1/s), for the RK4 step bound (docs/formats.md):
/// an active joint's error dynamics e'' + kd e' + kp e = 0 has eigenvalues of size at most
/// max(kd, sqrt(kp)); a passive joint's friction (eq. 12) has d tau_f / d qd at most
/// F_v + max(F_c, F_s) / v_eps, over the joint's effective inertia I (the base translating freely,
/// the other joints held: 1 / (M_UU^-1)_jj at the start configuration). `joint` is set to the
/// passive joint that sets the rate, -1 when the gains do.
double stiffestRate(const RobotModel& robot, const RobotState& s0, const PassiveSelectOptions& o, int& joint) {
  const OnlineOptions& on = o.online;
  double rate = std::max(on.kd, std::sqrt(on.kp));
  joint = -1;
  const PassiveFriction& f = on.friction;
  if (!f.any()) return rate;
  const double slope = f.viscous_Nms_per_rad + std::max(f.coulomb_Nm, std::max(f.static_Nm, 0.0)) / f.sign_velocity_rad_s;
  Multibody mb(robot);
  RobotState s = s0;
  s.qdot.setZero();
  s.base_vx = s.base_vy = s.base_wz = 0;
  mb.setState(s);
  const Eigen::MatrixXd M = mb.rigidMassMatrix();
  const std::vector<int> bu = mb.baseU();
  for (int j : o.candidates) {
    const int idx[4] = {mb.jointU(j), bu[3], bu[4], bu[5]};
    Eigen::Matrix4d Muu;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) Muu(a, b) = M(idx[a], idx[b]);
    const double inertia = 1.0 / Muu.inverse()(0, 0);
    if (slope / inertia > rate) {
      rate = slope / inertia;
      joint = j;
    }
  }
  return rate;
}

/// Refuses a step at which the fixed-step RK4 is unstable: h * rate must be at most 2 (RK4's real-axis
/// stability limit is 2.785; its imaginary-axis one 2.83).
void checkStep(const RobotModel& robot, const RobotState& s0, const PassiveSelectOptions& o) {
  const OnlineOptions& on = o.online;
  int joint = -1;
  const double rate = stiffestRate(robot, s0, o, joint);
  const double h = on.segment_s / static_cast<double>(std::max(1L, std::lround(on.segment_s / on.step_s)));
  if (h * rate <= 2) return;
  auto g3 = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", x);
    return std::string(b);
  };
  const std::string why = joint < 0 ? "the error dynamics' max(kd, sqrt(kp)) = " + g3(rate) + " 1/s"
                                    : "the passive friction's (F_v + max(F_c, F_s) / sign_velocity_rad_s) / I at joint '" +
                                          robot.joints[static_cast<size_t>(joint)].name + "' = " + g3(rate) + " 1/s";
  throw InputError(on.file, "/passive_select/online/step_s",
                   "too large for the RK4 integration: step_s x " + why + " = " + g3(h * rate) + " > 2 (unstable); use step_s <= " +
                       g3(2 / rate) + (joint < 0 ? " or lower the gains" : " or raise sign_velocity_rad_s"));
}

/// The re-activation window (s): the re-activated joint's error follows e'' + kd e' + kp e = 0, whose
/// slowest decay rate is sigma = kd/2 (underdamped) or kd/2 - sqrt(kd^2/4 - kp); after 7 / sigma the
/// error is below ~1 % of its value at the switch ((1 + 7) e^-7 = 0.7 % when critically damped).
double reactivationWindow(const OnlineOptions& on) {
  const double disc = on.kd * on.kd / 4 - on.kp;
  const double sigma = disc < 0 ? on.kd / 2 : on.kd / 2 - std::sqrt(disc);
  return sigma > 0 ? std::min(on.segment_s, 7 / sigma) : on.segment_s;
}

/// One RK4 step of the arm's (q, q'). The base attitude is held (zero angular velocity) and its
/// translation enters no other equation (Galilean invariance, uniform gravity), so only the arm
/// state is integrated; the Multibody is set through Multibody::setState (the base at rest).
Eigen::Vector3d rk4Step(Multibody& mb, RobotState& s, const std::vector<bool>& pm, const Eigen::Matrix<double, 6, 1>& W,
                        const Eigen::VectorXd& q_set, const OnlineOptions& on, double h) {
  const Eigen::VectorXd q0 = s.q, v0 = s.qdot;
  Eigen::VectorXd kq[4], kv[4];
  Eigen::Vector3d tau0 = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double c = i == 0 ? 0.0 : (i == 3 ? h : h / 2);
    RobotState si = s;
    si.q = i ? Eigen::VectorXd(q0 + c * kq[i - 1]) : q0;
    si.qdot = i ? Eigen::VectorXd(v0 + c * kv[i - 1]) : v0;
    mb.setState(si);
    kq[i] = si.qdot;
    const Eval e = evaluate(mb, pm, W, q_set, on);
    kv[i] = e.r.qddot;
    if (i == 0) tau0 = e.r.base_torque;
  }
  s.q = q0 + (h / 6) * (kq[0] + 2 * kq[1] + 2 * kq[2] + kq[3]);
  s.qdot = v0 + (h / 6) * (kv[0] + 2 * kv[1] + 2 * kv[2] + kv[3]);
  mb.setState(s);
  return tau0;
}

/// After each step: a finite state, at most 0.1 rad of motion per step (else the fixed step resolves
/// nothing: an AnalysisError), and each joint's first exit from its limits recorded.
void checkMotion(const RobotModel& robot, const RobotState& s, double h, double t, Run& run) {
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const Eigen::Index ji = static_cast<Eigen::Index>(j);
    const std::string& name = robot.joints[j].name;
    if (!std::isfinite(s.q[ji]) || !std::isfinite(s.qdot[ji]))
      throw AnalysisError("the online simulation diverged at t = " + fmtNum(t) + " s (joint '" + name + "'): lower step_s");
    if (std::abs(s.qdot[ji]) * h > 0.1)
      throw AnalysisError("joint '" + name + "' moves " + fmtNum(std::abs(s.qdot[ji]) * h) + " rad per step at t = " + fmtNum(t) +
                          " s (|qdot| = " + fmtNum(std::abs(s.qdot[ji])) +
                          " rad/s; at most 0.1 rad per step resolves the motion): lower step_s or magnitude");
    const JointLimits& l = robot.joints[j].limits;
    if (s.q[ji] >= l.lower && s.q[ji] <= l.upper) continue;
    const std::string tag = "'" + name + "'";
    bool seen = false;
    for (const auto& o : run.outside) seen = seen || o.rfind(tag, 0) == 0;
    if (!seen) run.outside.push_back(tag + " at t = " + fmtNum(t) + " s (" + fmtNum(s.q[ji] * 180 / M_PI) + " deg)");
  }
}

Run runOnline(const RobotModel& robot, const RobotState& s0, const PassiveSelectOptions& o, bool switching) {
  const OnlineOptions& on = o.online;
  Multibody mb(robot);
  RobotState s = s0;
  s.qdot.setZero();  // the paper's robot starts at rest on its set-point
  s.base_vx = s.base_vy = s.base_wz = 0;
  mb.setState(s);
  const Wheels w = wheels(mb, robot);
  const Eigen::VectorXd q_set = s.q;
  const long steps_per_seg = std::max(1L, std::lround(on.segment_s / on.step_s));
  const double h = on.segment_s / static_cast<double>(steps_per_seg);
  const long every = std::max(1L, std::lround(on.sample_s / h));
  Run run;
  int prev = -1;
  for (size_t k = 0; k < on.sequence.size(); ++k) {
    const Eigen::Matrix<double, 6, 1> W = unitWrench(on.sequence[k], on.magnitude);
    const Eigen::VectorXd qk = s.q;
    const int sel = switching ? selectPassive(robot, s, qk, W, o.candidates, w, on.min_reduction) : -1;
    run.selected.push_back(sel);
    run.reactivated_error.push_back(prev >= 0 && prev != sel ? Eigen::VectorXd::Constant(1, qk[prev] - q_set[prev]) : Eigen::VectorXd());
    prev = sel;
    RobotState sk = s;
    sk.q = qk;
    run.static_tau.push_back(wrenchResponse(robot, sk, sel >= 0 ? std::vector<int>{sel} : std::vector<int>{}, W).base_torque);
    const std::vector<bool> pm = passiveMask(robot.joints.size(), sel >= 0 ? std::vector<int>{sel} : std::vector<int>{});
    const double window = run.reactivated_error.back().size() ? reactivationWindow(on) : 0;
    run.peak_react.push_back(0);
    run.peak_steady.push_back(0);
    auto peak = [&](double t_in, const Eigen::Vector3d& tau) {
      const Eigen::VectorXd u = w.Apinv * tau;
      const double m = u.size() ? u.cwiseAbs().maxCoeff() : 0.0;
      double& p = t_in < window - 1e-12 * on.segment_s ? run.peak_react.back() : run.peak_steady.back();
      p = std::max(p, m);
      return u.squaredNorm();
    };
    for (long i = 0; i < steps_per_seg; ++i) {
      if (i % every == 0) {
        run.t.push_back(static_cast<double>(k) * on.segment_s + static_cast<double>(i) * h);
        run.seg.push_back(static_cast<int>(k));
        run.q.push_back(s.q);
        run.tau.push_back(evaluate(mb, pm, W, q_set, on).r.base_torque);
      }
      run.sum_sq += h * peak(static_cast<double>(i) * h, rk4Step(mb, s, pm, W, q_set, on, h));
      checkMotion(robot, s, h, static_cast<double>(k) * on.segment_s + static_cast<double>(i + 1) * h, run);
    }
    // the segment's last state, under its own wrench and set (the sample just before the switch)
    run.t.push_back(static_cast<double>(k + 1) * on.segment_s);
    run.seg.push_back(static_cast<int>(k));
    run.q.push_back(s.q);
    run.tau.push_back(evaluate(mb, pm, W, q_set, on).r.base_torque);
    peak(on.segment_s, run.tau.back());
  }
  return run;
}

}  // namespace

namespace {

/// The segments' summary from the two runs (same time grid).
void summarize(OnlineResult& r, const RobotModel& robot, const OnlineOptions& on, const Run& sw, const Run& aa, const Wheels& w) {
  for (size_t k = 0; k < on.sequence.size(); ++k) {
    OnlineSegment sg;
    sg.t_start = static_cast<double>(k) * on.segment_s;
    sg.t_end = sg.t_start + on.segment_s;
    sg.wrench = on.sequence[k];
    sg.passive = sw.selected[k] >= 0 ? robot.joints[static_cast<size_t>(sw.selected[k])].name : "none";
    if (k > 0 && sw.reactivated_error[k].size()) {
      sg.reactivated = robot.joints[static_cast<size_t>(sw.selected[k - 1])].name;
      sg.reactivated_error_deg = sw.reactivated_error[k][0] * 180 / M_PI;
    }
    sg.static_selected = w.Apinv * sw.static_tau[k];
    sg.static_all_active = w.Apinv * aa.static_tau[k];
    sg.static_unresisted_Nm = (sw.static_tau[k] - w.A * sg.static_selected).norm();
    sg.reactivation_window_s = sg.reactivated.empty() ? 0 : reactivationWindow(on);
    sg.reactivation_peak_wheel_torque = sw.peak_react[k];
    sg.steady_peak_wheel_torque = sw.peak_steady[k];
    sg.peak_wheel_torque = std::max(sw.peak_react[k], sw.peak_steady[k]);
    sg.peak_wheel_torque_all_active = std::max(aa.peak_react[k], aa.peak_steady[k]);
    r.segments.push_back(sg);
  }
  for (size_t i = 0; i < sw.t.size(); ++i) {
    OnlineSample smp;
    smp.t = sw.t[i];
    smp.segment = sw.seg[i];
    smp.q = sw.q[i];
    smp.base_torque = sw.tau[i];
    smp.wheel_torque = w.Apinv * sw.tau[i];
    smp.base_torque_all_active = aa.tau[i];
    smp.wheel_torque_all_active = w.Apinv * aa.tau[i];
    OnlineSegment& sg = r.segments[static_cast<size_t>(smp.segment)];
    sg.end_wheel_torque = smp.wheel_torque;
    sg.end_wheel_torque_all_active = smp.wheel_torque_all_active;
    for (Eigen::Index j = 0; j < smp.q.size(); ++j)
      r.max_passive_excursion_deg = std::max(r.max_passive_excursion_deg, std::abs(smp.q[j] - sw.q[0][j]) * 180 / M_PI);
    r.samples.push_back(std::move(smp));
  }
  for (const auto& sg : r.segments) {
    r.peak_wheel_torque = std::max(r.peak_wheel_torque, sg.peak_wheel_torque);
    r.peak_wheel_torque_all_active = std::max(r.peak_wheel_torque_all_active, sg.peak_wheel_torque_all_active);
    r.reactivation_peak_wheel_torque = std::max(r.reactivation_peak_wheel_torque, sg.reactivation_peak_wheel_torque);
    r.steady_peak_wheel_torque = std::max(r.steady_peak_wheel_torque, sg.steady_peak_wheel_torque);
  }
  const double T = on.segment_s * static_cast<double>(on.sequence.size());  // the time average over every step
  r.rms_wheel_torque = std::sqrt(sw.sum_sq / T);
  r.rms_wheel_torque_all_active = std::sqrt(aa.sum_sq / T);
}

}  // namespace

OnlineResult simulateOnline(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o) {
  requireFloating(robot);
  checkStep(robot, state, o);
  OnlineResult r;
  r.joint_names = robot.jointNames();
  for (const auto& wh : robot.base.reaction_wheels) r.wheel_names.push_back(wh.name);
  if (robot.base.reaction_wheels.empty())
    throw AnalysisError("the online passive selection reports the reaction wheels' torques: the base has none");
  Wheels w;
  {
    Multibody mb(robot);
    mb.setState(state);
    w = wheels(mb, robot);
  }
  r.selection_rule = w.all_sat ? "seed 004 eq. 23: the smallest max_i |u_i| / max_torque_i (u = A^+ tau), after the unresisted part"
                               : "seed 004 eq. 26: the smallest max_i |u_i| (u = A^+ tau; no saturations given), after the unresisted part";
  const Run sw = runOnline(robot, state, o, true);
  const Run aa = runOnline(robot, state, o, false);
  summarize(r, robot, o.online, sw, aa, w);
  r.joints_outside_limits = sw.outside;
  if (!sw.outside.empty()) {
    std::string list;
    for (const auto& x : sw.outside) list += (list.empty() ? "" : ", ") + x;
    r.warnings.push_back("joints left their limits during the switched run (the simulation does not stop them): " + list);
  }
  bool unres = false;
  for (const auto& sg : r.segments) unres = unres || sg.static_unresisted_Nm > 1e-9;
  if (unres)
    r.warnings.push_back(
        "some segments load the base attitude about an axis no reaction wheel resists (static_unresisted_Nm): the simulation "
        "holds the attitude ideally there, as the static analysis does");
  const PassiveFriction& fr = o.online.friction;
  if (fr.coulomb_Nm > 0 || fr.static_Nm > 0)
    r.warnings.push_back("Coulomb/static friction is regularized with tanh(qd / " + fmtNum(fr.sign_velocity_rad_s) +
                         " rad/s): a passive joint under a torque below it creeps (at v_eps atanh(load / F_c)) instead of sticking");
  if (fr.any())
    r.warnings.push_back(
        "the selection (static, qd = 0) ignores the passive friction: a selected joint whose friction exceeds its load "
        "holds instead of relieving the base");
  return r;
}

}  // namespace hstool
