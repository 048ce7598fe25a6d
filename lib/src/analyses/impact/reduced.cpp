// The reduced contact-phase integrator of `hs-tool impact` (seed 000 sec. 2.2, 4.2-4.3; contact
// model seed 000 eq. 4-5).
// When the robot has at most one free joint during the hit (the released revolute joint; every other
// joint held or blocked, the base braked or fixed, nothing moving at touch but that joint) and the
// other party is a person on a line, the system is 2 DOF: the released subtree's angle about its fixed
// axis and the person's travel. Integrated here with an adaptive Dormand-Prince 5(4) on Eigen-free
// scalar state, the held joints' torques from the subtree's momentum balance at each sample. Same
// model, same sampling rule (a sample per accepted step, the release instant a step boundary), same
// summary code as the Simbody path; the unit test ImpactReduced.* compares the two.
#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/numerics/dopri45.hpp"
#include "hstool/numerics/linear_segment.hpp"
#include "impact_internal.hpp"

namespace hstool::impact_detail {

namespace {

Eigen::Matrix3d rotAbout(const Eigen::Vector3d& a, double th) { return Eigen::AngleAxisd(th, a).toRotationMatrix(); }

/// The joints' origins and axes at touch (world) and which of them ride on the released subtree.
/// K: the Eigen Kinematics (the reduced path) or the Simbody probe (the tests' reference).
template <class K>
void jointAxesAtTouch(const RobotModel& robot, const K& probe, int rel, ReducedModel& M) {
  const size_t nj = robot.dof();
  M.p0.resize(nj);
  M.a0.resize(nj);
  M.joint_moves.assign(nj, false);
  for (size_t j = 0; j < nj; ++j) {
    const Joint& J = robot.joints[j];
    M.p0[j] = probe.pointInWorld(J.parent, J.origin.p);
    M.a0[j] = (probe.linkRotation(J.child) * (J.post.R.transpose() * J.axis)).normalized();
    M.joint_moves[j] = rel >= 0 && inSubtree(robot, rel, static_cast<int>(j)) && static_cast<int>(j) != rel;
  }
}

}  // namespace

namespace {
/// The one joint that moves in the reduced model: the released one, else the one backdriven held
/// joint (issue 17); -1 with `why` when two would move.
int movingJoint(const RobotModel& robot, const Roles& roles, std::string& why) {
  int mover = roles.rel;
  for (size_t j = 0; j < robot.dof(); ++j) {
    if (!roles.backdriven[j] || static_cast<int>(j) == mover) continue;
    if (mover >= 0) {
      why = "joint '" + robot.joints[j].name + "' is backdriven besides joint '" + robot.joints[static_cast<size_t>(mover)].name + "'";
      return -2;
    }
    mover = static_cast<int>(j);
  }
  return mover;
}
}  // namespace

std::string reducedPathBlocker(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles) {
  std::string why;
  const int rel = movingJoint(robot, roles, why);
  if (rel == -2) return why;
  const bool drive = rel >= 0 && roles.backdriven[static_cast<size_t>(rel)];
  const bool moves_at_touch = rel >= 0 && (roles.t_rel == 0 || drive);
  if (o.barrier) return "a barrier (the robot would have to move into it)";
  if (robot.base.moving() && o.base_mode != BaseMode::Braked) return "the base moves";
  if (!robot.base.reaction_wheels.empty()) return "reaction wheels";
  for (size_t j = 0; j < robot.dof(); ++j) {
    const JointRole role = roles.role[j];
    if (role == JointRole::Passive || role == JointRole::Compliant) return "joint '" + robot.joints[j].name + "' is " + toString(role);
    const double qd = state.qdot[static_cast<Eigen::Index>(j)];
    if (qd != 0 && !(static_cast<int>(j) == rel && moves_at_touch)) return "joint '" + robot.joints[j].name + "' moves at touch";
  }
  for (size_t j = 0; j < robot.dof(); ++j)
    if (robot.joints[j].type != JointType::Revolute) return "a prismatic joint ('" + robot.joints[j].name + "')";
  return "";
}

namespace {

/// The 2-DOF model at touch: the released joint's axis, the subtree's inertia about it (parallel-axis
/// sum), mass and COM, each body's pose and inboard joints, the contact point (seed 000 sec. 4.2).
/// K: the Eigen Kinematics (the reduced path) or the Simbody probe (the tests' reference).
template <class K>
ReducedModel reducedModelT(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles, const K& probe) {
  ReducedModel M;
  const size_t nj = robot.dof();
  auto no = [&](const std::string& w) {
    M.why = w;
    return M;
  };
  const std::string blocker = reducedPathBlocker(robot, state, o, roles);
  if (!blocker.empty()) return no(blocker);
  std::string why;
  const int rel = movingJoint(robot, roles, why);
  const bool drive = rel >= 0 && roles.backdriven[static_cast<size_t>(rel)];
  M.rel = rel;
  jointAxesAtTouch(robot, probe, rel, M);
  if (rel >= 0) {
    M.O = M.p0[static_cast<size_t>(rel)];
    M.a = M.a0[static_cast<size_t>(rel)];
    const Joint& J = robot.joints[static_cast<size_t>(rel)];
    M.damping = J.damping;
    M.w0 = state.qdot[rel];
    if (drive) {  // backdriven until its clutch opens (never, for a held joint): the drive's inertia and friction
      M.drive_engaged = true;
      M.I_drive = J.drive->reflected_inertia;
      M.c_drive = J.drive->viscous;
    }
  }
  Eigen::Matrix3d IO = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < nj; ++j) {
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(robot.joints[j].child))];
    ReducedBody b;
    b.m = L.mass;
    b.r0 = probe.pointInWorld(L.name, L.com);
    const Eigen::Matrix3d R = probe.linkRotation(L.name);
    b.I0 = R * L.inertia.matrix() * R.transpose();
    b.moving = rel >= 0 && inSubtree(robot, rel, static_cast<int>(j));
    for (size_t k = 0; k < nj; ++k)
      if (inSubtree(robot, static_cast<int>(k), static_cast<int>(j))) b.inboard.push_back(static_cast<int>(k));
    if (b.moving) {
      IO += parallelAxis(b.I0, b.m, b.r0, M.O);
      M.m_sub += b.m;
      M.G0 += b.m * b.r0;
    }
    M.bodies.push_back(b);
  }
  if (M.m_sub > 0) M.G0 /= M.m_sub;
  M.I = M.a.dot(IO * M.a);
  if (rel >= 0 && !(M.I > 1e-12)) return no("no inertia about the released joint");
  M.c0 = probe.pointInWorld(o.link, o.point_link);
  const int cj = robot.jointOfChild(o.link);
  M.contact_moves = rel >= 0 && cj >= 0 && inSubtree(robot, rel, cj);
  for (size_t k = 0; k < nj; ++k)
    if (cj >= 0 && inSubtree(robot, static_cast<int>(k), cj)) M.contact_inboard.push_back(static_cast<int>(k));
  M.ok = true;
  return M;
}

}  // namespace

ReducedModel reducedModel(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                          const Multibody& probe) {
  return reducedModelT(robot, state, o, roles, probe);
}
ReducedModel reducedModel(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                          const Kinematics& kin) {
  return reducedModelT(robot, state, o, roles, kin);
}

namespace {

struct ReducedState {
  double th = 0, w = 0, s = 0, v = 0;  // released angle change, rate; person travel (along -n0), speed
};

/// The reduced model's dynamics: the released subtree turning about its fixed axis under the contact
/// force, gravity and the joint's damping; the person on a line under the contact force alone.
struct ReducedDynamics {
  const ReducedModel& M;
  const ContactLaw& law;
  Eigen::Vector3d n0, g;
  double mh = 0;              // the person's mass
  const double d_off = 0;     // the person starts touching the cover: h0 = c0 + thickness n0
  bool engaged = false;       // the moving joint's drive is attached (backdriven, clutch closed)
  bool hold_gravity = false;  // ... and its servo holds gravity meanwhile (impact.gravity_compensation)

  /// Gravity's torque about the moving joint's axis at angle change th.
  double gravityTorque(double th) const {
    if (g.squaredNorm() == 0) return 0;
    const Eigen::Vector3d G = th == 0 ? M.G0 : Eigen::Vector3d(M.O + rotAbout(M.a, th) * (M.G0 - M.O));
    return M.a.dot((G - M.O).cross(Eigen::Vector3d(M.m_sub * g)));
  }
  bool gravityHeld() const { return engaged && hold_gravity; }

  double inertia() const { return M.I + (engaged ? M.I_drive : 0.0); }
  double damping() const { return M.damping + (engaged ? M.c_drive : 0.0); }

  struct Eval {
    double d, dd, F, thdd, sdd, ddd;
    Eigen::Vector3d c, cdot;
  };

  // geometry of the contact point and the subtree for an angle th
  Eigen::Vector3d contactPoint(double th) const {
    if (!M.contact_moves || th == 0) return M.c0;
    return M.O + rotAbout(M.a, th) * (M.c0 - M.O);
  }

  Eval eval(const ReducedState& y, bool free) const {
    Eval e{};
    e.c = contactPoint(y.th);
    e.cdot = (M.contact_moves && free) ? Eigen::Vector3d(y.w * M.a.cross(e.c - M.O)) : Eigen::Vector3d::Zero();
    // delta = thickness - (h - c) . n0 with the person at h = h0 - s n0, h0 = c0 + thickness n0
    e.d = d_off + y.s + (e.c - M.c0).dot(n0);
    e.dd = y.v + e.cdot.dot(n0);
    e.F = contactForce(law, e.d, e.dd);
    e.sdd = -e.F / mh;
    e.thdd = 0;
    if (free) {
      double tau = -damping() * y.w;
      if (M.contact_moves) tau += M.a.dot((e.c - M.O).cross(Eigen::Vector3d(-e.F * n0)));
      if (!gravityHeld()) tau += gravityTorque(y.th);  // a backdriven joint's servo holds gravity until its clutch opens
      e.thdd = tau / inertia();
    }
    Eigen::Vector3d cdd = Eigen::Vector3d::Zero();
    if (M.contact_moves && free) cdd = e.thdd * M.a.cross(e.c - M.O) + y.w * y.w * M.a.cross(M.a.cross(e.c - M.O));
    e.ddd = e.sdd + cdd.dot(n0);
    return e;
  }

  std::array<double, 4> deriv(const ReducedState& y, bool free) const {
    Eval e = eval(y, free);
    return std::array<double, 4>{free ? y.w : 0.0, free ? e.thdd : 0.0, y.v, e.sdd};
  }

  // held and blocked joints: the torque about each joint's axis that keeps its outboard bodies on
  // their motion (momentum balance about the joint origin, gravity and the contact force external);
  // the released joint, once free, carries only its damping
  std::vector<double> torques(const ReducedState& y, const Eval& e, bool free, size_t nj) const {
    std::vector<double> tau(nj, 0.0);
    const Eigen::Matrix3d R = free && y.th != 0 ? rotAbout(M.a, y.th) : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d wv = (free ? y.w : 0.0) * M.a, av = (free ? e.thdd : 0.0) * M.a;
    std::vector<Eigen::Vector3d> r(M.bodies.size()), f(M.bodies.size()), mom(M.bodies.size());
    for (size_t b = 0; b < M.bodies.size(); ++b) {
      const ReducedBody& B = M.bodies[b];
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      Eigen::Matrix3d Iw = B.I0;
      r[b] = B.r0;
      Eigen::Vector3d hdot = Eigen::Vector3d::Zero();
      if (B.moving && free) {
        r[b] = M.O + R * (B.r0 - M.O);
        Iw = R * B.I0 * R.transpose();
        acc = av.cross(r[b] - M.O) + wv.cross(wv.cross(r[b] - M.O));
        hdot = Iw * av + wv.cross(Iw * wv);
      }
      f[b] = B.m * (acc - g);  // net force needed minus gravity's: what the joints and contact supply
      mom[b] = hdot;
    }
    const Eigen::Vector3d Fc = -e.F * n0;
    for (size_t j = 0; j < nj; ++j) {
      if (static_cast<int>(j) == M.rel && free) {  // its damper, and its drive's reaction while attached
        tau[j] = damping() * y.w + (engaged ? M.I_drive * e.thdd : 0.0) + (gravityHeld() ? gravityTorque(y.th) : 0.0);
        continue;
      }
      const Eigen::Vector3d pj = M.joint_moves[j] && free ? Eigen::Vector3d(M.O + R * (M.p0[j] - M.O)) : M.p0[j];
      const Eigen::Vector3d aj = M.joint_moves[j] && free ? Eigen::Vector3d(R * M.a0[j]) : M.a0[j];
      Eigen::Vector3d T = Eigen::Vector3d::Zero();
      for (size_t b = 0; b < M.bodies.size(); ++b) {
        const auto& in = M.bodies[b].inboard;
        if (std::find(in.begin(), in.end(), static_cast<int>(j)) == in.end()) continue;
        T += (r[b] - pj).cross(f[b]) + mom[b];
      }
      if (std::find(M.contact_inboard.begin(), M.contact_inboard.end(), static_cast<int>(j)) != M.contact_inboard.end())
        T -= (e.c - pj).cross(Fc);
      tau[j] = aj.dot(T);
    }
    return tau;
  }
};

/// One sample of the reduced run at time t (one row per instant): force, compression, the law's
/// rates, the joints' angles and rates and, while in contact, their peak loads.
void sampleReduced(ContactRun& run, const ReducedDynamics& dyn, const Eigen::VectorXd& q0, double t, const ReducedState& s, bool free,
                   bool at_kink = false) {
  if (!run.series.t.empty() && t == run.series.t.back()) return;
  const size_t nj = run.peak_tau.size();
  const ReducedDynamics::Eval e = dyn.eval(s, free);
  run.raw.push_back(e.F > 0 ? e.F : unclippedLaw(dyn.law, e.d, e.dd));
  run.dF.push_back(lawRate(dyn.law, e.d, e.dd, e.ddd, pastBottom(dyn.law, e.d, e.dd, at_kink)));
  run.dDelta.push_back(e.dd);
  const std::vector<double> tau = dyn.torques(s, e, free, nj);
  std::vector<double> q(nj), qd(nj);
  for (size_t j = 0; j < nj; ++j) {
    q[j] = q0[static_cast<Eigen::Index>(j)];
    qd[j] = 0;
    if (static_cast<int>(j) == dyn.M.rel) {
      q[j] += s.th;  // the angle about the joint's own (world) axis
      qd[j] = free ? s.w : 0;
    }
    if (e.F > 0) {  // the impact's loads: while in contact (after separation gravity alone acts)
      run.peak_tau[j] = std::max(run.peak_tau[j], std::abs(tau[j]));
      run.excursion[j] = std::max(run.excursion[j], std::abs(q[j] - q0[static_cast<Eigen::Index>(j)]));
    }
  }
  run.series.t.push_back(t);
  run.series.force.push_back(e.F);
  run.series.compression.push_back(e.d);
  run.series.q.push_back(std::move(q));
  run.series.qdot.push_back(std::move(qd));
}

using DP = DormandPrince45<4>;

/// The bottoming kink (delta = law.bottom_compression) as a step boundary: when the step from y0
/// (taken) crossed it, the step is retaken from y0 with the length that ends on the kink, found by
/// regula falsi (Illinois) on the step length, to |delta - delta_b| <= 1e-13 m. The retaken steps are
/// shorter than the accepted one and lie on one smooth side of the kink: `fixed` takes them at the
/// length asked (no error control, which across a kink is not monotone in the length). Returns the
/// length of the step to keep (taken when it did not cross) and y its end state.
double landOnKink(const DP& fixed, const ReducedDynamics& dyn, bool free, const ReducedState& y0, double taken, ReducedState& y) {
  const double db = dyn.law.bottom_compression, tol = 1e-13;
  if (!std::isfinite(db)) return taken;
  auto gap = [&](const ReducedState& s) { return dyn.eval(s, free).d - db; };
  double lo = 0, g_lo = gap(y0), hi = taken, g_hi = gap(y);
  if (std::abs(g_lo) <= tol || !(g_lo * g_hi < 0)) return taken;  // starts on the kink, or no crossing
  auto f = [&](const DP::State& s) { return dyn.deriv(ReducedState{s[0], s[1], s[2], s[3]}, free); };
  int side = 0;
  for (int it = 0; it < 100; ++it) {
    double h = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
    if (!(h > lo && h < hi)) h = 0.5 * (lo + hi);
    DP::State ya{y0.th, y0.w, y0.s, y0.v};
    if (fixed.step(f, ya, h).status != DP::Status::Accepted) break;
    const ReducedState ys{ya[0], ya[1], ya[2], ya[3]};
    const double g = gap(ys);
    if (std::abs(g) <= tol || hi - lo < 1e-15) {
      y = ys;
      return h;
    }
    if ((g < 0) == (g_lo < 0)) {
      lo = h, g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    } else {
      hi = h, g_hi = g;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    }
  }
  throw AnalysisError("the reduced impact integrator could not locate the cover's bottoming (delta = " + fmtNum(db) + " m)");
}

/// The closed-form part of the run (issue 22). Exact, not an approximation: while the contact point
/// does not move (the robot held or blocked; or the released subtree at rest, not pushed by the
/// contact, no torque on it) delta = s and the person obeys m_h s'' = -F with the Kelvin-Voigt law
/// F = k delta + c delta' (+ kb (delta - db) past the core's kink), clipped at zero tension: a linear
/// ODE on each side of the kink, solved by LinearOscillator; after the end of contact (the force's
/// zero, from which the unclipped law only falls) free flight, delta = delta_e + delta'_e (t - t_e).
/// Samples at most h apart (h_hard past the kink), plus the exact event instants: the force's and
/// the compression's maxima, the kink, the end of contact, delta = 0, and t_stop (the release).
/// Returns true when the run separated; t and y are the run's end (t_stop when it did not).
/// The first up- and down-crossings of the force limit inside a contact piece (absolute times, -1:
/// none), as event samples, so that the time above the limit is exact too (review of issue 22,
/// finding 1: between samples h apart the linear interpolation undershoots it).
void limitCrossings(const KelvinVoigtContact& law, const ContactPiece& p, double f_lim, double* ex) {
  if (!(f_lim > 0) || !std::isfinite(f_lim)) return;
  const double kx = p.hard ? law.k + law.kb : law.k, r = p.hard ? f_lim + law.kb * law.db : f_lim;  // F - f_lim = kx x + c v - r
  const double horizon = p.t1 - p.t0;
  const double down = p.osc.firstDownCrossing(p.y0, kx, law.c, r, 0.0, horizon);
  const double up = p.osc.firstDownCrossing(p.y0, -kx, -law.c, -r, 0.0, horizon);
  ex[0] = down > 0 ? p.t0 + down : -1;
  ex[1] = up > 0 ? p.t0 + up : -1;
}

bool runLinearKV(ContactRun& run, const ReducedDynamics& dyn, const Eigen::VectorXd& q0, bool free, double t_stop, double h, double h_hard,
                 double settle, double f_lim, SeparationWatch& sep, double& t, ReducedState& y) {
  const KelvinVoigtContact law{dyn.mh, dyn.law.stiffness, dyn.law.damping, dyn.law.bottom_stiffness, dyn.law.bottom_compression};
  bool contact = y.s > 0 || (y.s == 0 && y.v > 0);
  while (t < t_stop) {
    ContactPiece p;
    double t1 = t_stop, hmax = h, ex[4] = {-1, -1, -1, -1};
    if (contact) {
      p = nextContactPiece(law, t, LinearOscillator::State{y.s, y.v}, t_stop);
      t1 = p.ends == ContactPiece::Ends::Horizon ? t_stop : p.t1;
      hmax = p.hard ? h_hard : h;
      ex[0] = p.t_force_max, ex[1] = p.t_compression_max;
      limitCrossings(law, p, f_lim, ex + 2);
    } else if (y.s > 0 && y.v < 0) {
      ex[0] = t - y.s / y.v;  // delta = 0: where the separation's settling starts
    }
    const double x0 = y.s, v0 = y.v, t0 = t;
    auto state = [&](double ts) {
      if (contact) return p.at(ts);
      return LinearOscillator::State{ts == ex[0] ? 0.0 : x0 + v0 * (ts - t0), v0};
    };
    while (t < t1) {
      double next = std::min(t + hmax, t1);
      for (double e : ex)
        if (e > t && e < next) next = e;
      t = next;
      const LinearOscillator::State ys = state(t);
      y.s = ys.x, y.v = ys.v;
      sampleReduced(run, dyn, q0, t, y, free, contact && t == t1 && p.ends == ContactPiece::Ends::Kink);
      if (++run.steps > kReducedStepBudget)
        throw AnalysisError("more than " + fmtNum(static_cast<double>(kReducedStepBudget)) + " samples before t = " + fmtNum(t) +
                            " s: shorten duration or raise max_step");
      if (sep.separated(run.series.force.back(), run.series.compression.back(), t, settle)) return true;
    }
    if (contact && p.ends == ContactPiece::Ends::Kink) y.s = law.db;  // also when the piece was shorter than t's last bit
    if (contact && p.ends == ContactPiece::Ends::ForceZero) contact = false;
  }
  return false;
}

/// The run's closed-form phases from touch (runLinearKV), while the motion is linear: the held
/// phase to the release, then the rest of the run when the released subtree stays at rest (the contact
/// point outside it, no torque on it). Sets the run's integrator; true when the run has ended.
bool closedFormPhases(ContactRun& run, ReducedDynamics& dyn, const ImpactOptions& o, const Eigen::VectorXd& q0, double t_rel, double h,
                      double h_hard, bool& released, SeparationWatch& sep, double& t, ReducedState& y) {
  const ReducedModel& M = dyn.M;
  auto moving = [&] { return released || M.drive_engaged; };
  auto linear = [&] {
    if (o.law.type != ContactLawType::KelvinVoigt) return false;
    if (!moving()) return true;
    return !M.contact_moves && y.th == 0 && y.w == 0 && dyn.eval(y, true).thdd == 0;
  };
  bool closed = false;
  for (int phase = 0; phase < 2 && t < o.duration_s && linear(); ++phase) {
    closed = true;
    const double stop = !released && t_rel > 0 ? std::min(t_rel, o.duration_s) : o.duration_s;
    const double f_lim = o.contact_not_permitted ? 0.0 : o.force_limit_N;
    const bool separated = runLinearKV(run, dyn, q0, moving(), stop, h, h_hard, o.settle_time_s, f_lim, sep, t, y);
    if (separated || t >= o.duration_s) {
      run.ended_by = separated ? "separation" : "duration";
      run.end_time_s = t;
      run.exact_impulse_Ns = dyn.mh * (o.human_speed_m_per_s - y.v);  // the person's momentum change
      run.integrator = "closed form (reduced: linear Kelvin-Voigt segments, the contact point not moving)";
      return true;
    }
    if (!released && t_rel > 0 && t >= t_rel) {
      released = true;
      dyn.engaged = false;  // the clutch opens; a locked joint (not moving before its release) has no rate
      y.w = 0;
    }
  }
  if (closed) run.integrator = "closed form to the release, then DormandPrince45 (reduced: released joint + person)";
  return false;
}

}  // namespace

ContactRun runReduced(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const ReducedModel& M, double t_rel,
                      double h, const Eigen::Vector3d& n0) {
  ContactRun run;
  run.peak_tau.assign(robot.dof(), 0.0);
  run.excursion.assign(robot.dof(), 0.0);
  ReducedDynamics dyn{M, o.law, n0, robot.gravity, o.human_mass_kg};
  bool released = t_rel == 0;
  dyn.engaged = M.drive_engaged && !released;
  dyn.hold_gravity = o.gravity_compensation;
  auto moving = [&] { return released || M.drive_engaged; };  // a backdriven joint moves before its release too
  ReducedState y;
  y.v = o.human_speed_m_per_s;
  y.w = moving() ? M.w0 : 0.0;
  const ReducedDynamics::Eval e0 = dyn.eval(y, moving());
  if (!(e0.dd > 1e-12))
    throw AnalysisError("the contact point on '" + o.link + "' is not approaching the person (relative normal speed " + fmtNum(e0.dd) +
                        " m/s once the joints are held as their roles say)");
  run.approach_speed_m_per_s = e0.dd;
  run.integrator = "DormandPrince45 (reduced: released joint + person)";
  // Dormand-Prince 5(4), error per component scaled by (atol + rtol |y|); the contact's time scale
  // makes the step, the tolerance is relative to the state's size
  const double len = std::max(o.cover_thickness_m, 1e-3), vel = std::max(o.human_speed_m_per_s, 1e-3);
  const double arm = std::max(1e-3, (M.c0 - M.O).norm());
  const DP dp(o.accuracy, DP::State{len / arm, vel / arm, len, vel});
  const DP fixed(1e300, DP::State{1, 1, 1, 1});  // steps of the length asked (the bottoming kink's landing)
  double t = 0, hs = std::min(h, 1e-4);
  sampleReduced(run, dyn, state.q, 0, y, moving());
  SeparationWatch sep;
  sep.started = run.series.force.back() > 0;
  run.ended_by = "duration";
  const double h_hard = bottomedMaxStep(o.law, h);
  if (closedFormPhases(run, dyn, o, state.q, t_rel, h, h_hard, released, sep, t, y)) return run;
  while (t < o.duration_s - 1e-15) {
    const bool hard = run.series.compression.back() >= o.law.bottom_compression - 1e-12;  // on the core
    const bool free = moving();
    double limit = o.duration_s;
    if (!released && t_rel > 0) limit = std::min(limit, t_rel);
    DP::State ya{y.th, y.w, y.s, y.v};
    const DP::Step st = dp.step(
        [&](const DP::State& s) {
          return dyn.deriv(ReducedState{s[0], s[1], s[2], s[3]}, free);
        },
        ya, std::min({hs, hard ? h_hard : h, limit - t}));
    if (st.status == DP::Status::NonFinite) throw AnalysisError("the reduced impact integrator failed at t = " + fmtNum(t) + " s");
    if (st.status == DP::Status::StepTooSmall)
      throw AnalysisError("the reduced impact integrator cannot meet accuracy " + fmtNum(o.accuracy) + " at t = " + fmtNum(t) +
                          " s (step below 1e-12 s): raise impact.accuracy or use impact.integrator = simbody");
    ReducedState yn{ya[0], ya[1], ya[2], ya[3]};
    const double taken = landOnKink(fixed, dyn, free, y, st.taken, yn);
    const bool at_kink = taken < st.taken;
    t += taken;
    if (!at_kink && limit - t < 1e-13) t = limit;
    y = yn;
    ++run.steps;
    hs = st.next;
    if (run.steps > kReducedStepBudget)
      throw AnalysisError("more than " + fmtNum(static_cast<double>(kReducedStepBudget)) + " integrator steps before t = " + fmtNum(t) +
                          " s: shorten duration or raise max_step");
    if (!released && t_rel > 0 && t >= t_rel) {
      sampleReduced(run, dyn, state.q, t, y, free);  // the held (or backdriven) state at t_rel
      released = true;
      dyn.engaged = false;            // the clutch opens: the link keeps its rate and leaves its drive
      if (!M.drive_engaged) y.w = 0;  // a locked joint had none
    } else {
      sampleReduced(run, dyn, state.q, t, y, free, at_kink);
    }
    if (sep.separated(run.series.force.back(), run.series.compression.back(), t, o.settle_time_s)) {
      run.ended_by = "separation";
      break;
    }
  }
  run.end_time_s = t;
  run.exact_impulse_Ns = dyn.mh * (o.human_speed_m_per_s - y.v);  // the contact force is the only force on the person
  return run;
}

}  // namespace hstool::impact_detail
