// recovery-plan: verification by simulation (seed 000 eq. 18). The drivers are prescribed as Simbody
// Motions (resolved-acceleration control of the passive joint's position O), the passive joint is
// free (with its damping), every other joint is locked; the limits are checked at every internal
// integrator step (review of issue 14, finding 6), the output sampled every sample_s.
//
// The step loop is its own (advanceTo below), not GuardedStepper: its messages differ and the CLI
// tests check them. A failure names the phase and the time with num4 ("at t = 2.856 s"), says the
// integrator's step-size collapse in words (shortReason, "the integrator could not take a step ..."),
// adds the drivers' near-singular Jacobian, and comes after the limits already exceeded; the step
// budget's message is recovery's own. GuardedStepper would write "<what> failed at t = <fmtNum>: <the
// library's reason>" and its own budget text.
#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analyses/recovery/recovery_internal.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"
#include "multibody/multibody_impl.hpp"

namespace hstool::recovery {

namespace {
namespace st = SimTK;

/// A short reason from a library exception's text: Simbody's "SimTK Exception thrown at FILE:LINE:"
/// lines, "Error detected by Simbody method ...:" prefixes and "(Required condition ...)" notes are
/// dropped; the integrator's step-size collapse is said in words.
std::string shortReason(const std::string& what) {
  if (what.find("Unable to advance time") != std::string::npos || what.find("Integrator step failed") != std::string::npos)
    return "the integrator could not take a step at the required accuracy (the step size collapsed: the commanded motion "
           "changes too abruptly, typically because the drivers approach a singular configuration)";
  return libraryReason(what);
}

// ---- the simulation's drivers ---------------------------------------------------------------------
// Resolved-acceleration (computed-torque) control of the passive joint's position O: the drivers
// (active joints and, when it assists, the base through its differential-drive velocities v, omega)
// get the accelerations w' = A^+ (a* - bias), a* = O_d'' + kv (O_d' - O') + kp (O_d - O), plus null-space
// damping when they are redundant. Prescribed as Simbody Motions, so the joint torques are Simbody's
// motion forces: eq. 18 with the exact M and C of the model (eq. 17-18 with the references
// differentiated analytically instead of by differences; for two active joints, A is square and this
// is the same law written in the task coordinates).
struct Drivers {
  const MultibodyImpl* m = nullptr;
  const std::vector<RecoveryPhase>* plan = nullptr;
  double K = 0, kp = 0, kv = 0;
  bool base = false;
  // closed loop (RecoveryControl::ClosedLoop): the passive body and the feedback on P and theta
  bool closed = false;
  st::MobilizedBodyIndex Pindex;                 ///< the passive joint's child body
  st::Vec3 g_link;                               ///< the line O -> G in the passive body's frame
  double kp_lat = 0, kv_lat = 0;                 ///< P's sideways error through the body's tilt
  double delay = 0;                              ///< the sensing delay of the robustness check (s)
  mutable Vector2d last_Odd = Vector2d::Zero();  ///< the last commanded O'' (the delay's extrapolation)
  mutable double last_thdd = 0;                  ///< the last commanded theta''

  std::vector<int> active;
  // The body by index, not by handle: a MobilizedBody handle shares ownership of the body, and this
  // object is owned (through the Motions) by the bodies themselves: a handle here would be a cycle.
  st::MobilizedBodyIndex Oindex;
  const st::MobilizedBody& Obody() const { return m->matter.getMobilizedBody(Oindex); }
  st::Vec3 Ostation;
  // last result
  mutable StateKey key;
  mutable Eigen::Vector3d base_udot = Eigen::Vector3d::Zero();
  mutable Eigen::VectorXd joint_udot;
  mutable double worst_ratio = 1, worst_t = 0;  ///< the smallest sigma_min / sigma_max of A seen, and when

  /// O's task at a state: a* (the PD law on the reference), A (O'' = A w' + b in the drivers' rates
  /// w: v, omega of the base when it drives, then the active joints), b, the current w.
  struct Task {
    Vector2d astar, b;
    Eigen::MatrixXd A;
    Eigen::VectorXd wcur;
    double phi = 0, v = 0, w = 0;  ///< the base's yaw, forward speed and yaw rate (when it drives)
  };
  Task task(const st::State& s) const {
    Task tk;
    const st::SimbodyMatterSubsystem& matter = m->matter;
    const Vector2d O = xy(toEigen(Obody().findStationLocationInGround(s, Ostation)));
    const Vector2d Od = xy(toEigen(Obody().findStationVelocityInGround(s, Ostation)));
    RecoveryReference ref = recoveryReference(*plan, K, s.getTime());
    if (closed) {
      tk.astar = closedLoop(s, ref, O, Od);
    } else {  // the open loop's PD on O, with the robustness check's sensing delay too
      const Vector2d Om = O - delay * Od + 0.5 * delay * delay * last_Odd, Odm = Od - delay * last_Odd;
      tk.astar = last_Odd = ref.Odd + kv * (ref.Od - Odm) + kp * (ref.O - Om);
    }
    st::Matrix Js;
    matter.calcStationJacobian(s, Oindex, Ostation, Js);
    const st::Vec3 bias = matter.calcBiasForStationJacobian(s, Oindex, Ostation);
    const int na = static_cast<int>(active.size()), nw = na + (base ? 2 : 0);
    Eigen::MatrixXd& A = tk.A;
    A.resize(2, nw);
    Vector2d& b = tk.b;
    b = Vector2d(bias[0], bias[1]);
    double &phi = tk.phi, &v = tk.v, &w = tk.w;
    Eigen::VectorXd& wcur = tk.wcur;
    wcur.resize(nw);
    int c = 0;
    if (base) {
      const auto& bu = m->baseU;  // Simbody Planar: yaw, x, y
      phi = m->baseBody.getOneQ(s, 0);
      const double vx = m->baseBody.getOneU(s, 1), vy = m->baseBody.getOneU(s, 2);
      w = m->baseBody.getOneU(s, 0);
      v = vx * std::cos(phi) + vy * std::sin(phi);
      Eigen::Matrix<double, 2, 3> Jb;  // O's Jacobian in the base's [yaw, x, y] rates
      for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 3; ++k) Jb(r, k) = Js(r, bu[static_cast<size_t>(k)]);
      A.leftCols<2>() = Jb * diffDriveMap(phi);  // columns (v, omega), eq. 19-20
      for (int r = 0; r < 2; ++r) b[r] += Js(r, bu[1]) * (-std::sin(phi) * w * v) + Js(r, bu[2]) * (std::cos(phi) * w * v);
      wcur[0] = v;
      wcur[1] = w;
      c = 2;
    }
    for (int k = 0; k < na; ++k) {
      const int ui = m->jointU[static_cast<size_t>(active[static_cast<size_t>(k)])];
      A(0, c + k) = Js(0, ui);
      A(1, c + k) = Js(1, ui);
      wcur[c + k] = s.getU()[ui];
    }
    return tk;
  }

  /// The closed loop on the flat output (seed 000 sec. 3.2.2's translational and rotational
  /// controllers, eq. 26, 28, 32, written for O's acceleration O'' = xi t + sigma n): with the
  /// frictionless body about O, P'' = (xi - K theta'^2) t(theta) and theta'' = -sigma / K (eq. 11, 26).
  ///   along the line:  xi = K theta'^2 + t . (P_d'' + kv e_P' + kp e_P)     (eq. 28: P's error along t)
  ///   normal:          sigma = -K (theta_d'' + kv e_theta' + kp e_theta)    (eq. 32: the rotation controller)
  /// While the plan translates P (|P_d''| > kMinPdd), P's sideways error is fed through the angle:
  /// the body's target is the direction of w = P_d'' + kv_lat e_P' + kp_lat e_P (so that
  /// P'' = a t(theta) points along w; eq. 29-31's role: y_p through beta), at most kMaxTilt from the
  /// plan's angle. Where P'' ~ 0 (stop's zero crossings, rotate, hold) this loop does not steer the
  /// sideways error (P'' can only lie along the body's line: the flat output's singularity, eq. 13's
  /// division by K theta'^2 - xi; the paper's eq. 34-35 would steer it through the rotating frame
  /// while theta' != 0, not built); the plan's final approach (a translation along the goal angle,
  /// RecoveryOptions::final_approach_m) takes up what the turns left.
  Vector2d closedLoop(const st::State& s, const RecoveryReference& ref, Vector2d O, Vector2d Od) const {
    constexpr double kMinPdd = 1e-3, kMaxTilt = 0.2;  // m/s^2, rad
    const st::MobilizedBody& pb = m->matter.getMobilizedBody(Pindex);
    const st::Vec3 g = pb.getBodyRotation(s) * g_link;
    double th = std::atan2(g[1], g[0]), thd = pb.getBodyAngularVelocity(s)[2];
    if (delay > 0) {  // what a sensor delay shows: the state `delay` ago (extrapolated back with the last command)
      O -= delay * Od - 0.5 * delay * delay * last_Odd;
      Od -= delay * last_Odd;
      th -= delay * thd - 0.5 * delay * delay * last_thdd;
      thd -= delay * last_thdd;
    }
    const Vector2d t = tvec(th), n = nvec(th);
    const Vector2d P = O + K * t, Pd = Od + K * thd * n;
    const Vector2d Pd_ref = ref.Od + K * ref.thetad * nvec(ref.theta);
    const Vector2d eP = ref.P - P, ePd = Pd_ref - Pd;
    const double w_along = t.dot(ref.Pdd + kv * ePd + kp * eP);
    double e_th = wrapPi(ref.theta - th);
    const double a_ref = t.dot(ref.Pdd);
    const bool translating = ref.phase >= 0 && (*plan)[static_cast<size_t>(ref.phase)].kind == RecoveryPhaseKind::Translate;
    if (translating && std::abs(a_ref) > kMinPdd && w_along * a_ref > 0 && std::abs(w_along) > kMinPdd) {
      const double w_lat = n.dot(ref.Pdd + kv_lat * ePd + kp_lat * eP);
      // theta's target: the direction of w (P'' = a t(theta) along w), at most kMaxTilt from the plan's
      const double tilt = std::clamp(wrapPi(th + std::atan(w_lat / w_along) - ref.theta), -kMaxTilt, kMaxTilt);
      e_th = wrapPi(ref.theta + tilt - th);
    }
    const double alpha = ref.thetadd + kv * (ref.thetad - thd) + kp * e_th;
    const double xi = K * thd * thd + w_along, sigma = -K * alpha;
    last_Odd = xi * t + sigma * n;
    last_thdd = alpha;
    return last_Odd;
  }

  /// The angle by which the base's heading should turn so that O lies ahead of (or behind) the base
  /// centre: with O on the wheel axle's line the drivers cannot move O along it (the nonholonomic
  /// constraint, eq. 20, makes [base v, omega; joints] singular); the null space (the base turning
  /// while the joints turn back) keeps O where it is.
  double headingError(const st::State& s) const {
    const Vector2d O = xy(toEigen(Obody().findStationLocationInGround(s, Ostation)));
    const double phi = m->baseBody.getOneQ(s, 0);
    const Vector2d c(m->baseBody.getOneQ(s, 1), m->baseBody.getOneQ(s, 2));
    const double g = wrapPi(std::atan2(O.y() - c.y(), O.x() - c.x()) - phi);
    // ~g near 0 and near pi (behind the base is as good as ahead), smooth through +-pi/2 (no step
    // where the drivers are singular)
    return 0.5 * std::sin(2 * g);
  }

  void compute(const st::State& s) const {
    if (key.matches(s)) return;
    const Task tk = task(s);
    const Eigen::MatrixXd& A = tk.A;
    const int na = static_cast<int>(active.size()), nw = static_cast<int>(A.cols());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-9);
    {
      const auto& sv = svd.singularValues();
      const double ratio = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0;
      if (ratio < worst_ratio) worst_ratio = ratio, worst_t = s.getTime();
    }
    Eigen::VectorXd wd = svd.solve(tk.astar - tk.b);
    if (nw > 2) {  // null-space damping of the redundant drivers
      Eigen::MatrixXd Ap = svd.solve(Eigen::MatrixXd::Identity(2, 2));
      Eigen::MatrixXd N = Eigen::MatrixXd::Identity(nw, nw) - Ap * A;
      Eigen::VectorXd post = -kv * tk.wcur;
      if (base && closed) post[1] += kp * headingError(s);  // the base turns towards O (closed loop)
      wd += N * post;
    }
    joint_udot = wd.tail(na);
    if (base) {  // (v', omega') -> the Planar mobilizer's (yaw'', x'', y''), the sideways speed damped
      const double phi = tk.phi, v = tk.v, w = tk.w;
      const double vlat = -m->baseBody.getOneU(s, 1) * std::sin(phi) + m->baseBody.getOneU(s, 2) * std::cos(phi);
      const double vdot = wd[0], wdot = wd[1];
      base_udot[0] = wdot;
      base_udot[1] = vdot * std::cos(phi) - v * w * std::sin(phi) + kv * vlat * std::sin(phi);
      base_udot[2] = vdot * std::sin(phi) + v * w * std::cos(phi) - kv * vlat * std::cos(phi);
    }
    key.set(s);
  }
};

class DriverMotion : public st::Motion::Custom::Implementation {
 public:
  DriverMotion(std::shared_ptr<Drivers> d, int slot) : d_(std::move(d)), slot_(slot) {}
  st::Motion::Level getLevel(const st::State&) const override { return st::Motion::Acceleration; }
  void calcPrescribedAcceleration(const st::State& s, int nu, st::Real* udot) const override {
    d_->compute(s);
    if (slot_ < 0) {
      for (int k = 0; k < nu && k < 3; ++k) udot[k] = d_->base_udot[k];
    } else {
      udot[0] = d_->joint_udot[slot_];
    }
  }

 private:
  std::shared_ptr<Drivers> d_;
  int slot_;  // -1: the base; k: the k-th active joint
};

/// The model's extension for the simulation: the drivers' Motions and the passive joint's damping.
struct AddDrivers {
  std::shared_ptr<Drivers> drv;
  const std::vector<int>& active;
  bool base_drives;
  int p;
  double damping;
  void operator()(MultibodyImpl& m) const {
    for (size_t k = 0; k < active.size(); ++k)
      st::Motion::Custom(m.joints[static_cast<size_t>(active[k])], new DriverMotion(drv, static_cast<int>(k)));
    if (base_drives) st::Motion::Custom(m.baseBody, new DriverMotion(drv, -1));
    if (damping > 0) st::Force::MobilityLinearDamper(m.forces, m.joints[static_cast<size_t>(p)], st::MobilizerUIndex(0), damping);
  }
};

std::string phaseAt(const std::vector<RecoveryPhase>& phases, double K, double t) {
  return phaseText(phases, recoveryReference(phases, K, t).phase);
}

// ---- limits -----------------------------------------------------------------------------------------
// Over a limit: infeasible. Every exceeded limit is recorded (its first time and phase, its peak)
// and the simulation goes on, so that the error lists them all (a later integrator failure too).
class ExceededLimits {
 public:
  /// A joint position outside [lower, upper] (the re-planned path included, review of issue 20).
  void checkRange(double q, double lower, double upper, const std::string& what, const std::string& unit, const std::string& key,
                  double t) {
    if (q >= lower - 1e-9 && q <= upper + 1e-9) return;
    const bool low = q < lower;
    record(q, low ? lower : upper, what, unit, key + (low ? ".lower" : ".upper"), t);
  }
  void check(double value, double limit, const std::string& what, const std::string& unit, const std::string& key, double t) {
    const double a = std::abs(value);
    if (!(limit > 0) || !(a > limit * (1 + 1e-9))) return;
    record(a, limit, what, unit, key, t);
  }
  void record(double a, double limit, const std::string& what, const std::string& unit, const std::string& key, double t) {
    for (auto& x : exceeded_)
      if (x.what == what) {
        if (a > x.peak) x.peak = a, x.peak_t = t;
        return;
      }
    exceeded_.push_back({what, unit, key, limit, t, a, a, t});
  }
  bool empty() const { return exceeded_.empty(); }
  std::string text(const std::string& robot_file, const std::vector<RecoveryPhase>& phases, double K) const {
    std::string m = "infeasible: the recovery exceeds " +
                    std::string(exceeded_.size() == 1 ? "a limit" : std::to_string(exceeded_.size()) + " limits") + " of " + robot_file +
                    ":";
    for (size_t i = 0; i < exceeded_.size(); ++i) {
      const auto& x = exceeded_[i];
      m += std::string(i ? ";" : "") + " " + x.what + " exceeds " + x.key + " = " + num4(x.limit) + " " + x.unit +
           " first at t = " + num4(x.first_t) + " s in the " + phaseAt(phases, K, x.first_t) + " with " + num4(x.first_value) + " " +
           x.unit + ", peak " + num4(x.peak) + " " + x.unit + " at t = " + num4(x.peak_t) + " s";
    }
    return m;
  }

 private:
  struct Exceeded {
    std::string what, unit, key;
    double limit = 0, first_t = 0, first_value = 0, peak = 0, peak_t = 0;
  };
  std::vector<Exceeded> exceeded_;
};

// ---- the simulation -----------------------------------------------------------------------------------
class RecoverySimulation {
 public:
  RecoverySimulation(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o, const Roles& roles, const PassiveFrame& f,
                     RecoveryResult& res, double delay_s)
      : robot_(robot),
        o_(o),
        roles_(roles),
        f_(f),
        res_(res),
        drv_(makeDrivers(delay_s)),
        sim_(robot, AddDrivers{drv_, roles.active, res.base_drives, f.p, robot.joints[static_cast<size_t>(f.p)].damping}),
        m_(sim_.impl()),
        pbody_(m_.body(robot.joints[static_cast<size_t>(f.p)].child)) {
    drv_->m = &m_;
    drv_->Oindex = m_.body(f.Olink).getMobilizedBodyIndex();
    drv_->Ostation = m_.stationOnBody(f.Olink, f.Opt);
    drv_->Pindex = pbody_.getMobilizedBodyIndex();
    sim_.setState(state);
    // the line O -> G in the passive body (before the first realization: the closed loop reads it)
    g_link_ = ~pbody_.getBodyRotation(m_.state) * st::Vec3(res.body.com_m.x() - f.O0.x(), res.body.com_m.y() - f.O0.y(), 0);
    drv_->g_link = g_link_;
    lockTheRest();
  }

  /// Steps through the plan phase by phase (a sample every sample_s and at each phase boundary), then
  /// the settle window. Closed loop: before the plan's first translation the rest of the plan is
  /// re-planned from the measured state (once: the new phases are round 1), so that P's drift while
  /// the body turned is absorbed into the translation. Throws with every exceeded limit.
  void run() {
    startIntegrator();
    const bool closed = o_.control == RecoveryControl::ClosedLoop;
    double t = 0;
    bool first = true;
    for (size_t i = 0;; ++i) {
      const bool settle = i >= res_.phases.size();
      const double end = settle ? t + o_.settle_time_s : res_.phases[i].start_s + res_.phases[i].duration_s;
      simulateWindow(t, end, first);
      first = false;
      t = end;
      if (settle) break;
      if (closed && i + 1 < res_.phases.size() && res_.phases[i + 1].kind == RecoveryPhaseKind::Translate && res_.phases[i + 1].round == 0)
        replanFrom(i + 1);
    }
    if (!limits_.empty()) throw AnalysisError(limits_.text(robot_.file, res_.phases, f_.K));
    res_.simulated = true;
  }

  void simulateWindow(double from, double to, bool include_from) {
    for (double t : sampleTimes(from, to, include_from)) {
      advanceTo(t);
      res_.series.push_back(sampleAt(s_));
    }
  }

  /// Phases i.. replaced by a plan from the measured state now to the goal (marked round 1: not
  /// re-planned again). A line-up turn under kMinReplanTurn is not made: the translation goes
  /// straight for P's goal and the angle's offset is the closed loop's to remove; a rate under
  /// kMinReplanRate gets no stop phase. The integrator restarts there.
  void replanFrom(size_t i) {
    constexpr double kMinReplanTurn = 0.5, kMinReplanRate = 0.02;  // rad, rad/s
    const st::State& s = s_;
    const double t_now = s.getTime();
    const Vector2d O = xy(toEigen(drv_->Obody().findStationLocationInGround(s, drv_->Ostation)));
    const Vector2d Od = xy(toEigen(drv_->Obody().findStationVelocityInGround(s, drv_->Ostation)));
    const double rate = pbody_.getBodyAngularVelocity(s)[2];
    PlanTolerances tol;
    tol.min_turn_rad = kMinReplanTurn;
    tol.min_stop_rate_rad_s = kMinReplanRate;
    std::vector<RecoveryPhase> more = buildPlan(O, Od, unwrapped_ + f_.off, rate, res_.O_target, res_.angle_target + f_.off, f_.K, o_, tol);
    res_.phases.resize(i);
    for (auto& ph : more) {
      ph.start_s += t_now;
      ph.round = 1;
      res_.phases.push_back(ph);
    }
    restartIntegrator();
  }

  /// The integrator restarted at the current state (the plan changed: the drivers' cache is stale).
  void restartIntegrator() {
    drv_->key.t = -1;
    st::State s = s_;
    s.invalidateAllCacheAtOrAbove(st::Stage::Time);
    integ_->initialize(s);
  }

 private:
  std::shared_ptr<Drivers> makeDrivers(double delay_s) const {
    auto drv = std::make_shared<Drivers>();
    drv->closed = o_.control == RecoveryControl::ClosedLoop;
    drv->kp_lat = o_.kp_lateral;
    drv->kv_lat = o_.kv_lateral;
    drv->delay = delay_s;
    drv->plan = &res_.phases;
    drv->K = f_.K;
    drv->kp = o_.kp;
    drv->kv = o_.kv;
    drv->base = res_.base_drives;
    drv->active = roles_.active;
    return drv;
  }

  /// Every joint but the drivers and the passive one locked; the base too when it does not drive.
  void lockTheRest() {
    s0_ = m_.state;
    for (size_t j = 0; j < robot_.dof(); ++j) {
      bool driver = std::find(roles_.active.begin(), roles_.active.end(), static_cast<int>(j)) != roles_.active.end();
      if (!driver && static_cast<int>(j) != f_.p) m_.joints[j].lock(s0_, st::Motion::Position);
    }
    if (robot_.base.moving() && !res_.base_drives) m_.baseBody.lock(s0_, st::Motion::Position);
    m_.system.realize(s0_, st::Stage::Acceleration);
  }

  /// The output samples in [from, to] (every sample_s on the grid from 0) and the phase boundaries
  /// there (and a translation's switch of eq. 27), sorted, without duplicates; `from` itself only
  /// when include_from (the first window; a correction round starts at the last window's sample).
  std::vector<double> sampleTimes(double from, double to, bool include_from) const {
    std::vector<double> all;
    for (long k = static_cast<long>(std::floor(from / o_.sample_s));; ++k) {
      double t = k * o_.sample_s;
      if (t > to + 1e-12) break;
      all.push_back(std::min(t, to));
    }
    for (const auto& ph : res_.phases) {
      all.push_back(ph.start_s);
      all.push_back(ph.start_s + ph.duration_s);
      if (ph.kind == RecoveryPhaseKind::Translate) all.push_back(ph.start_s + ph.duration_s / 2);
    }
    all.push_back(to);
    std::vector<double> times;
    for (double t : all)
      if (t <= to + 1e-12 && (t > from + 1e-12 || (include_from && t > from - 1e-12))) times.push_back(t);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }), times.end());
    return times;
  }

  void startIntegrator() {
    integ_ = std::make_unique<st::RungeKuttaMersonIntegrator>(m_.system);
    integ_->setAccuracy(o_.accuracy);
    // every internal step is returned, so that the limits are checked at each (and the steps are at
    // most 10 ms apart whatever sample_s: the output samples are not the checks' grid)
    integ_->setMaximumStepSize(std::min(o_.sample_s, kRecoveryMaxStepS));
    integ_->setReturnEveryInternalStep(true);
    drv_->key.t = -1;
    integ_->initialize(s0_);
    res_.peak_torque.assign(roles_.active.size(), 0.0);
    for (int j : roles_.active) res_.torque_limit.push_back(robot_.joints[static_cast<size_t>(j)].limits.torque);
    angle_prev_ = unwrapped_ = res_.angle0;
    res_.peak_speed.assign(roles_.active.size(), 0.0);
  }

  /// Steps to t (the limits at every internal step); s_ the state at t, realized to accelerations.
  /// A failure (Simbody's integrator, the drivers, the step budget) names the phase and the time.
  void advanceTo(double t) {
    st::Integrator& integ = *integ_;
    try {
      while (t > integ.getTime() + 1e-13) {
        auto status = integ.stepTo(t, t);
        if (status == st::Integrator::EndOfSimulation) throw AnalysisError("the integrator stopped early");
        if (integ.getNumStepsTaken() > kRecoveryStepBudget)  // deterministic: steps, not seconds
          throw AnalysisError("more than " + fmtNum(kRecoveryStepBudget) + " integrator steps by t = " + num4(integ.getTime()) +
                              " s (the motion is too fast or too stiff to follow: check the target, the phase times and the gains)");
        if (integ.getTime() < t - 1e-13) {  // an internal step: the limits there too (the sample at t follows)
          s_ = integ.getState();
          m_.system.realize(s_, st::Stage::Acceleration);
          limitsAt(s_, nullptr);
        }
      }
      s_ = integ.getState();
      m_.system.realize(s_, st::Stage::Acceleration);
    } catch (const std::exception& e) {  // Simbody's integrator or the drivers: say what was simulated, not the library's text
      fail(e);
    }
  }

  [[noreturn]] void fail(const std::exception& e) const {
    const double tf = integ_->getTime();
    std::string why = dynamic_cast<const AnalysisError*>(&e) ? std::string(e.what()) : shortReason(e.what());
    if (drv_->worst_ratio < 1e-3)
      why += "; the drivers' task Jacobian was nearly singular (smallest/largest singular value " + num4(drv_->worst_ratio) +
             " at t = " + num4(drv_->worst_t) + " s)";
    const std::string failed =
        "the recovery simulation failed while simulating the " + phaseAt(res_.phases, f_.K, tf) + " at t = " + num4(tf) + " s: " + why;
    if (!limits_.empty()) throw AnalysisError(limits_.text(robot_.file, res_.phases, f_.K) + " (then " + failed + ")");
    throw AnalysisError(failed);
  }

  /// The output sample at s: O, P = O + K t(theta) (eq. 11), the passive angle (unwrapped) against
  /// the plan's, the flatness deviation (P'' along the line O -> G), the tool; the limits.
  RecoverySample sampleAt(const st::State& s) {
    const double K = f_.K, off = f_.off;
    RecoverySample smp;
    smp.t = s.getTime();
    RecoveryReference ref = recoveryReference(res_.phases, K, smp.t);
    smp.phase = ref.phase;
    const Vector2d O = xy(toEigen(drv_->Obody().findStationLocationInGround(s, drv_->Ostation)));
    const Vector2d aO = xy(toEigen(drv_->Obody().findStationAccelerationInGround(s, drv_->Ostation)));
    const st::Vec3 gw = pbody_.getBodyRotation(s) * g_link_;  // the line O -> G, fixed in the passive link
    const double a = std::atan2(gw[1], gw[0]) - off;
    unwrapped_ += wrapPi(a - angle_prev_);
    angle_prev_ = a;
    smp.angle = unwrapped_;
    smp.angle_plan = ref.theta - off;
    smp.rate = pbody_.getBodyAngularVelocity(s)[2];
    const double thdd = pbody_.getBodyAngularAcceleration(s)[2];
    const double th = unwrapped_ + off;
    smp.O = O;
    smp.P = O + K * tvec(th);
    const Vector2d Pdd = aO + K * thdd * nvec(th) - K * smp.rate * smp.rate * tvec(th);
    smp.flat_dev = -1;
    if (ref.Pdd.norm() > 1e-3 && Pdd.norm() > 1e-6) {
      smp.flat_dev = std::asin(std::min(1.0, std::abs(cross2(tvec(th), Pdd)) / Pdd.norm()));
      res_.max_flatness_deviation_rad = std::max(res_.max_flatness_deviation_rad, smp.flat_dev);
    }
    res_.max_angle_tracking_error_rad = std::max(res_.max_angle_tracking_error_rad, std::abs(smp.angle - smp.angle_plan));
    if (res_.has_tool) {
      const st::MobilizedBody& tb = m_.body(robot_.tool->link);
      const st::Vec3 station = m_.stationOnBody(robot_.tool->link, robot_.tool->offset.p);
      smp.tool = xy(toEigen(tb.findStationLocationInGround(s, station)));
      smp.tool_speed = xy(toEigen(tb.findStationVelocityInGround(s, station))).norm();
    } else {
      smp.tool = O;
      smp.tool_speed = xy(toEigen(drv_->Obody().findStationVelocityInGround(s, drv_->Ostation))).norm();
    }
    limitsAt(s, &smp);
    return smp;
  }

  /// The limits and peaks at one state (review of issue 14, finding 6: at every integrator step, not
  /// only at the output samples); with `smp`, the sample's joint and base values too.
  void limitsAt(const st::State& s, RecoverySample* smp) {
    m_.matter.findMotionForces(s, mf_);
    jointLimitsAt(s, smp);
    {  // the passive joint swings freely: its range too (the blocked joints are locked where they start)
      const Joint& PJ = robot_.joints[static_cast<size_t>(f_.p)];
      limits_.checkRange(m_.joints[static_cast<size_t>(f_.p)].getOneQ(s, 0), PJ.limits.lower, PJ.limits.upper,
                         "the position of the passive joint '" + PJ.name + "'", "rad", "joint '" + PJ.name + "' limits", s.getTime());
    }
    if (smp && robot_.base.moving()) {
      smp->base_yaw = m_.baseBody.getOneQ(s, 0);
      smp->base_x = m_.baseBody.getOneQ(s, 1);
      smp->base_y = m_.baseBody.getOneQ(s, 2);
    }
    if (res_.base_drives) baseLimitsAt(s, smp);
  }

  /// The active joints' torques (eq. 18: Simbody's motion forces) and rates against their limits.
  void jointLimitsAt(const st::State& s, RecoverySample* smp) {
    const double t = s.getTime();
    for (size_t k = 0; k < roles_.active.size(); ++k) {
      const auto& mob = m_.joints[static_cast<size_t>(roles_.active[k])];
      // findMotionForces: M u' + f_m = f, the actuator applies -f_m; a drive (issue 17) also turns its
      // rotor and overcomes its friction: + n^2 I_r q'' + viscous q' + Coulomb sign(q')
      double tau = -mf_[mob.getFirstUIndex(s)];
      if (const auto& d = robot_.joints[static_cast<size_t>(roles_.active[k])].drive) {
        const double qd = mob.getOneU(s, 0);
        tau += d->reflected_inertia * mob.getOneUDot(s, 0) + d->viscous * qd + (qd > 0 ? d->friction : qd < 0 ? -d->friction : 0.0);
      }
      if (smp) {
        smp->q_active.push_back(mob.getOneQ(s, 0));
        smp->tau_active.push_back(tau);
      }
      res_.peak_torque[k] = std::max(res_.peak_torque[k], std::abs(tau));
      const Joint& J = robot_.joints[static_cast<size_t>(roles_.active[k])];
      const bool rev = J.type == JointType::Revolute;
      const double rate = mob.getOneU(s, 0);
      res_.peak_speed[k] = std::max(res_.peak_speed[k], std::abs(rate));
      limits_.checkRange(mob.getOneQ(s, 0), J.limits.lower, J.limits.upper, "the position of joint '" + J.name + "'", rev ? "rad" : "m",
                         "joint '" + J.name + "' limits", t);
      limits_.check(rate, J.limits.velocity, "the speed of joint '" + J.name + "'", rev ? "rad/s" : "m/s",
                    "joint '" + J.name + "' limits.velocity", t);
      limits_.check(tau, J.limits.torque, std::string("the ") + (rev ? "torque" : "force") + " of joint '" + J.name + "'",
                    rev ? "N m" : "N", "joint '" + J.name + "' limits." + (rev ? "torque" : "force"), t);
    }
  }

  /// The differential-drive base (eq. 19-20): its speed v, acceleration, yaw rate omega, and the
  /// wheels' speeds and torques from the motion forces (forward force F, yaw moment Tz).
  void baseLimitsAt(const st::State& s, RecoverySample* smp) {
    const double t = s.getTime();
    const double phi = m_.baseBody.getOneQ(s, 0);
    const int u0 = m_.baseBody.getFirstUIndex(s);
    const double F = -(mf_[u0 + 1] * std::cos(phi) + mf_[u0 + 2] * std::sin(phi)), Tz = -mf_[u0];
    const double ux = m_.baseBody.getOneU(s, 1), uy = m_.baseBody.getOneU(s, 2);
    const double v = ux * std::cos(phi) + uy * std::sin(phi), omega = m_.baseBody.getOneU(s, 0);
    // dv/dt of v = ux cos(phi) + uy sin(phi)
    const double vdot = m_.baseBody.getOneUDot(s, 1) * std::cos(phi) + m_.baseBody.getOneUDot(s, 2) * std::sin(phi) +
                        omega * (-ux * std::sin(phi) + uy * std::cos(phi));
    if (smp) {
      smp->v = v;
      smp->omega = omega;
    }
    res_.peak_base_speed_m_s = std::max(res_.peak_base_speed_m_s, std::abs(v));
    res_.peak_yaw_rate_rad_s = std::max(res_.peak_yaw_rate_rad_s, std::abs(omega));
    res_.peak_base_acceleration_m_s2 = std::max(res_.peak_base_acceleration_m_s2, std::abs(vdot));
    const BaseLimits& BL = robot_.base.limits;
    limits_.check(v, BL.speed, "the base speed", "m/s", "base.limits.speed_m_per_s", t);
    limits_.check(vdot, BL.acceleration, "the base acceleration", "m/s^2", "base.limits.acceleration_m_per_s2", t);
    limits_.check(omega, BL.yaw_rate, "the base yaw rate", "rad/s", "base.limits.yaw_rate_rad_per_s", t);
    const double wr = robot_.base.wheel_radius, track = robot_.base.track;
    if (wr > 0 && track > 0) wheelLimitsAt(v, omega, F, Tz, t, smp);
  }

  /// Each wheel's torque wr (F/2 -+ Tz/track) and speed (v -+ omega track/2) / wr against the limits.
  void wheelLimitsAt(double v, double omega, double F, double Tz, double t, RecoverySample* smp) {
    const double wr = robot_.base.wheel_radius, track = robot_.base.track;
    const BaseLimits& BL = robot_.base.limits;
    const double tL = wr * (F / 2 - Tz / track), tR = wr * (F / 2 + Tz / track);
    const double wl = (v - omega * track / 2) / wr, wrr = (v + omega * track / 2) / wr;
    if (smp) {
      smp->wheel_torque_L = tL;
      smp->wheel_torque_R = tR;
    }
    res_.peak_wheel_torque_Nm = std::max({res_.peak_wheel_torque_Nm, std::abs(tL), std::abs(tR)});
    res_.peak_wheel_speed_rad_s = std::max({res_.peak_wheel_speed_rad_s, std::abs(wl), std::abs(wrr)});
    limits_.check(wl, BL.wheel_speed, "the left wheel speed", "rad/s", "base.limits.wheel_speed_rad_per_s", t);
    limits_.check(wrr, BL.wheel_speed, "the right wheel speed", "rad/s", "base.limits.wheel_speed_rad_per_s", t);
    limits_.check(tL, BL.wheel_torque, "the left wheel torque", "N m", "base.limits.wheel_torque_Nm", t);
    limits_.check(tR, BL.wheel_torque, "the right wheel torque", "N m", "base.limits.wheel_torque_Nm", t);
  }

  const RobotModel& robot_;
  const RecoveryOptions& o_;
  const Roles& roles_;
  const PassiveFrame& f_;
  RecoveryResult& res_;
  std::shared_ptr<Drivers> drv_;
  Multibody sim_;
  MultibodyImpl& m_;
  const st::MobilizedBody& pbody_;
  st::State s0_, s_;
  std::unique_ptr<st::RungeKuttaMersonIntegrator> integ_;
  st::Vector mf_;
  st::Vec3 g_link_;
  double angle_prev_ = 0, unwrapped_ = 0;
  ExceededLimits limits_;
};

}  // namespace

void simulateRecovery(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o, const Roles& roles, const PassiveFrame& f,
                      RecoveryResult& res, double delay_s) {
  RecoverySimulation sim(robot, state, o, roles, f, res, delay_s);
  sim.run();
}

}  // namespace hstool::recovery
