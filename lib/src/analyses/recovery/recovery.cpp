// recovery-plan (seed 000 sec. 3.2, 4.4-4.5). See recovery.hpp for the method; docs/validation.md for
// the checks and docs/formats.md for the "recovery" block.
#include "hstool/analyses/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/multibody/multibody.hpp"
#include "multibody/multibody_impl.hpp"

namespace hstool {

namespace {
// Bounds of a recovery run (docs/formats.md, "Limits"): a phase at most an hour, the output series at
// most 1e6 samples, the verifying simulation at most 5e5 integrator steps (Simulation I takes a few
// thousand).
constexpr double kMaxRecoveryPhaseS = 3600;
constexpr double kMaxRecoverySamples = 1e6;
constexpr long kRecoveryStepBudget = 500000;
constexpr double kRecoveryMaxStepS = 0.01;  // the limits are checked at every internal step, at most this far apart
}  // namespace
namespace st = SimTK;
using Eigen::Vector2d;

namespace {

Vector2d tvec(double th) { return {std::cos(th), std::sin(th)}; }
Vector2d nvec(double th) { return {-std::sin(th), std::cos(th)}; }
double wrapPi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}
double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
Vector2d xy(const Eigen::Vector3d& v) { return {v.x(), v.y()}; }
double planarAngle(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// ---- phase references -------------------------------------------------------------------------
// stop: theta'(s) = w0 (1 - 3 s^2 + 2 s^3), s = tau / T (rate w0 -> 0, theta'' zero at both ends);
// the along-line acceleration lambda(s) = s (1 - s) (c0 + c1 s + c2 s^2 + c3 s^3) is the least-norm
// choice that brings O to rest; a_O = lambda t(theta) - K theta'' n(theta) (the free body's equation
// about O: theta'' = -(a_O . n) / K).
struct StopEval {
  double theta, thetad, thetadd;
};
StopEval stopTheta(const RecoveryPhase& ph, double tau) {
  const double T = ph.duration_s, s = std::clamp(tau / T, 0.0, 1.0), w = ph.omega0;
  return {ph.theta_from_rad + w * T * (s - s * s * s + 0.5 * s * s * s * s), w * (1 - 3 * s * s + 2 * s * s * s),
          w * (-6 * s + 6 * s * s) / T};
}
constexpr int kStopBasis = 6;
double stopBasis(int k, double s) { return s * (1 - s) * std::pow(s, k); }
double stopLambda(const RecoveryPhase& ph, double tau) {
  const double s = std::clamp(tau / ph.duration_s, 0.0, 1.0);
  double l = 0;
  for (int k = 0; k < ph.lambda.size(); ++k) l += ph.lambda[k] * stopBasis(k, s);
  return l;
}
Vector2d stopAccel(const RecoveryPhase& ph, double K, double tau) {
  StopEval e = stopTheta(ph, tau);
  return stopLambda(ph, tau) * tvec(e.theta) - K * e.thetadd * nvec(e.theta);
}

constexpr int kStopGrid = 2000;  // RK4/Simpson intervals of the stop phase's O(t)

// Samples of O and O' on the stop phase's grid (integrating a_O(t), which depends on time only).
struct StopGrid {
  std::vector<Vector2d> O, Od, Odd;
};
StopGrid integrateGrid(const RecoveryPhase& ph, const std::function<Vector2d(double)>& acc) {
  StopGrid g;
  const double h = ph.duration_s / kStopGrid;
  Vector2d O = ph.O_from, v = ph.Odot0;
  for (int k = 0; k <= kStopGrid; ++k) {
    const double t = k * h;
    g.O.push_back(O);
    g.Od.push_back(v);
    g.Odd.push_back(acc(t));
    if (k == kStopGrid) break;
    // RK4 of (O, v)' = (v, a(t)): with a time-only right-hand side this is Simpson's rule
    Vector2d a0 = acc(t), am = acc(t + h / 2), a1 = acc(t + h);
    Vector2d v1 = v + h / 6 * (a0 + 4 * am + a1);
    O = O + h * v + h * h / 6 * (a0 + 2 * am);
    v = v1;
  }
  return g;
}
StopGrid stopGridNoBase(const RecoveryPhase& ph) {
  return integrateGrid(ph, [&](double t) -> Vector2d { return stopLambda(ph, t) * tvec(stopTheta(ph, t).theta); });
}
StopGrid stopGrid(const RecoveryPhase& ph, double K) {
  return integrateGrid(ph, [&](double t) { return stopAccel(ph, K, t); });
}
Vector2d hermite(const Vector2d& p0, const Vector2d& m0, const Vector2d& p1, const Vector2d& m1, double h, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * h * m1;
}

// quintic rest-to-rest sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives (in s)
void quintic(double s, double& f, double& fd, double& fdd) {
  s = std::clamp(s, 0.0, 1.0);
  f = s * s * s * (10 - 15 * s + 6 * s * s);
  fd = 30 * s * s * (1 - s) * (1 - s);
  fdd = 60 * s * (1 - s) * (1 - 2 * s);
}

RecoveryReference evalPhase(const RecoveryPhase& ph, double K, double tau, int index) {
  RecoveryReference r{};
  r.phase = index;
  if (ph.name == "stop") {
    const double h = ph.duration_s / kStopGrid;
    const auto k = static_cast<size_t>(std::clamp(static_cast<int>(tau / h), 0, kStopGrid - 1));
    double u = std::clamp((tau - static_cast<double>(k) * h) / h, 0.0, 1.0);
    r.O = hermite(ph.grid_O[k], ph.grid_Od[k], ph.grid_O[k + 1], ph.grid_Od[k + 1], h, u);
    r.Od = hermite(ph.grid_Od[k], ph.grid_Odd[k], ph.grid_Od[k + 1], ph.grid_Odd[k + 1], h, u);
    r.Odd = stopAccel(ph, K, tau);
    StopEval e = stopTheta(ph, tau);
    r.theta = e.theta;
    r.thetad = e.thetad;
    r.thetadd = e.thetadd;
  } else if (ph.name == "rotate" || ph.name == "hold") {
    double f, fd, fdd;
    quintic(tau / ph.duration_s, f, fd, fdd);
    const double d = ph.theta_to_rad - ph.theta_from_rad, T = ph.duration_s;
    r.theta = ph.theta_from_rad + d * f;
    r.thetad = d * fd / T;
    r.thetadd = d * fdd / (T * T);
    // P fixed; O = P - K t(theta)
    r.O = ph.P_from - K * tvec(r.theta);
    r.Od = -K * r.thetad * nvec(r.theta);
    r.Odd = -K * r.thetadd * nvec(r.theta) + K * r.thetad * r.thetad * tvec(r.theta);
  } else {  // translate, eq. 27: x'' = 4 D / T^2 then -4 D / T^2
    const double T = ph.duration_s, D = ph.distance_m, a = 4 * D / (T * T);
    const double t = std::clamp(tau, 0.0, T);
    double x, xd, xdd;
    if (t < T / 2) {
      xdd = a;
      xd = a * t;
      x = 0.5 * a * t * t;
    } else {
      xdd = -a;
      xd = -a * (t - T);
      x = D - 0.5 * a * (t - T) * (t - T);
    }
    const Vector2d e = tvec(ph.theta_from_rad);
    r.theta = ph.theta_from_rad;
    r.thetad = r.thetadd = 0;
    r.O = ph.O_from + x * e;
    r.Od = xd * e;
    r.Odd = xdd * e;
  }
  r.P = r.O + K * tvec(r.theta);
  r.Pdd = r.Odd + K * r.thetadd * nvec(r.theta) - K * r.thetad * r.thetad * tvec(r.theta);
  return r;
}

// ---- the plan -----------------------------------------------------------------------------------
RecoveryPhase makeStop(const Vector2d& O0, const Vector2d& Od0, double theta0, double w0, double K, double T) {
  RecoveryPhase ph;
  ph.name = "stop";
  ph.duration_s = T;
  ph.theta_from_rad = theta0;
  ph.theta_to_rad = theta0 + w0 * T / 2;
  ph.omega0 = w0;
  ph.O_from = O0;
  ph.Odot0 = Od0;
  // O(t) is linear in the coefficients c of lambda: O = O_b(t) + sum_k c_k O_k(t), with O_b the motion
  // for lambda = 0 (from O0, O0') and O_k the motion from rest for lambda = phi_k. Choose c to keep O
  // near O0 (least squares over the phase, a small L2 penalty on lambda) subject to O'(T) = 0.
  const int nb = kStopBasis;
  ph.lambda = Eigen::VectorXd::Zero(nb);
  RecoveryPhase unit = ph;
  std::vector<StopGrid> g(static_cast<size_t>(nb) + 1);
  g[0] = stopGrid(ph, K);
  for (int k = 0; k < nb; ++k) {
    unit.lambda = Eigen::VectorXd::Unit(nb, k);
    RecoveryPhase u = unit;
    u.O_from.setZero();
    u.Odot0.setZero();
    g[static_cast<size_t>(k) + 1] = stopGridNoBase(u);
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nb, nb), G = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::VectorXd gv = Eigen::VectorXd::Zero(nb);
  const int stride = 10;
  for (int i = 0; i <= kStopGrid; i += stride) {
    const auto ii = static_cast<size_t>(i);
    const Vector2d e0 = g[0].O[ii] - O0;
    Eigen::Vector<double, kStopBasis> phi;
    for (int k = 0; k < nb; ++k) phi[k] = stopBasis(k, static_cast<double>(i) / kStopGrid);
    G += phi * phi.transpose();
    for (int k = 0; k < nb; ++k) {
      gv[k] += g[static_cast<size_t>(k) + 1].O[ii].dot(e0);
      for (int l = 0; l < nb; ++l) H(k, l) += g[static_cast<size_t>(k) + 1].O[ii].dot(g[static_cast<size_t>(l) + 1].O[ii]);
    }
  }
  H += 1e-8 * std::max(1e-12, H.trace()) / std::max(1e-12, G.trace()) * G;
  Eigen::MatrixXd A(2, nb);
  for (int k = 0; k < nb; ++k) A.col(k) = g[static_cast<size_t>(k) + 1].Od.back();
  Eigen::JacobiSVD<Eigen::MatrixXd> asvd(A);
  const auto& sv = asvd.singularValues();
  if (!(sv[1] > 1e-9 * std::max(1e-300, sv[0])))
    throw AnalysisError("infeasible: the passive body turns too little during the stop phase to bring its joint to rest "
                        "(its joint moves across the body's line while the body barely rotates)");
  Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(nb + 2, nb + 2);
  KKT.topLeftCorner(nb, nb) = H;
  KKT.topRightCorner(nb, 2) = A.transpose();
  KKT.bottomLeftCorner(2, nb) = A;
  Eigen::VectorXd rhs(nb + 2);
  rhs.head(nb) = -gv;
  rhs.tail(2) = -g[0].Od.back();
  Eigen::VectorXd sol = KKT.fullPivLu().solve(rhs);
  ph.lambda = sol.head(nb);
  StopGrid full = stopGrid(ph, K);
  ph.grid_O = std::move(full.O);
  ph.grid_Od = std::move(full.Od);
  ph.grid_Odd = std::move(full.Odd);
  ph.O_to = ph.grid_O.back();
  ph.P_from = O0 + K * tvec(theta0);
  ph.P_to = ph.O_to + K * tvec(ph.theta_to_rad);
  return ph;
}

std::vector<RecoveryPhase> buildPlan(const Vector2d& O0, const Vector2d& Od0, double theta0, double w0, const Vector2d& Of,
                                     double thetaf, double K, const RecoveryOptions& o) {
  std::vector<RecoveryPhase> plan;
  Vector2d O = O0;
  double th = theta0;
  if (K * std::abs(w0) * o.stop_time_s > 1e-6 || Od0.norm() * o.stop_time_s > 1e-6) {
    plan.push_back(makeStop(O0, Od0, theta0, w0, K, o.stop_time_s));
    O = plan.back().O_to;
    th = plan.back().theta_to_rad;
  }
  auto rotate = [&](double to) {
    RecoveryPhase ph;
    ph.name = "rotate";
    ph.duration_s = o.rotate_time_s;
    ph.theta_from_rad = th;
    ph.theta_to_rad = to;
    ph.O_from = O;
    ph.P_from = ph.P_to = O + K * tvec(th);
    ph.O_to = ph.P_from - K * tvec(to);
    plan.push_back(ph);
    O = ph.O_to;
    th = to;
  };
  const Vector2d Ps = O + K * tvec(th), Pf = Of + K * tvec(thetaf);
  const Vector2d D = Pf - Ps;
  if (D.norm() > 1e-6) {
    // line up the body with P's travel (either way along it), translate P, turn to the goal angle
    const double a1 = std::atan2(D.y(), D.x()), a2 = a1 + M_PI;
    auto cost = [&](double a) { return std::abs(wrapPi(a - th)) + std::abs(wrapPi(thetaf - a)); };
    const double a = cost(a2) < cost(a1) - 1e-12 ? a2 : a1;
    const double dist = a == a1 ? D.norm() : -D.norm();
    const double alpha = th + wrapPi(a - th);
    if (std::abs(alpha - th) > 1e-9) rotate(alpha);
    RecoveryPhase tr;
    tr.name = "translate";
    tr.duration_s = o.translate_time_s;
    tr.theta_from_rad = tr.theta_to_rad = th;
    tr.distance_m = dist;
    tr.O_from = O;
    tr.O_to = O + dist * tvec(th);
    tr.P_from = O + K * tvec(th);
    tr.P_to = tr.O_to + K * tvec(th);
    plan.push_back(tr);
    O = tr.O_to;
  }
  const double last = th + wrapPi(thetaf - th);
  if (std::abs(last - th) > 1e-9) rotate(last);
  if (plan.empty()) {  // already at the goal: hold it
    rotate(th);
    plan.back().name = "hold";
  }
  double t = 0;
  for (auto& ph : plan) {
    ph.start_s = t;
    t += ph.duration_s;
  }
  return plan;
}

// ---- the robot's roles --------------------------------------------------------------------------
struct Roles {
  std::vector<int> active;   // proximal joints that drive O (model order)
  std::vector<int> blocked;  // the passive joint's subtree
  std::vector<bool> in_subtree;  // per joint: distal to (or equal to) the passive joint
};

Roles findRoles(const RobotModel& robot, int p) {
  Roles r;
  const size_t n = robot.dof();
  r.in_subtree.assign(n, false);
  for (size_t j = 0; j < n; ++j) {
    if (static_cast<int>(j) == p) { r.in_subtree[j] = true; continue; }
    const std::string& parent = robot.joints[j].parent;
    if (parent == "base") continue;
    int pj = robot.jointOfChild(parent);
    if (pj >= 0 && r.in_subtree[static_cast<size_t>(pj)]) r.in_subtree[j] = true;
  }
  for (size_t j = 0; j < n; ++j)
    if (r.in_subtree[j] && static_cast<int>(j) != p) r.blocked.push_back(static_cast<int>(j));
  // the chain from the base to the passive joint's parent link
  std::vector<int> chain;
  std::string link = robot.joints[static_cast<size_t>(p)].parent;
  while (link != "base") {
    int j = robot.jointOfChild(link);
    if (j < 0) break;
    chain.push_back(j);
    link = robot.joints[static_cast<size_t>(j)].parent;
  }
  std::reverse(chain.begin(), chain.end());
  for (int j : chain) {
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    if (J.mode == JointMode::Passive || J.mode == JointMode::Compliant)
      throw AnalysisError(std::string("infeasible: joint '") + J.name + "', proximal to the released joint, is " + toString(J.mode) +
                          ": the recovery needs the proximal joints active (seed 000 sec. 3.2: 'the proximal joints are active')");
    r.active.push_back(j);
  }
  return r;
}

// ---- limits and failures ------------------------------------------------------------------------
std::string num4(double v) {  // a measured value in a message: 4 significant digits
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string phaseText(const std::vector<RecoveryPhase>& phases, int i) {
  if (i < 0 || static_cast<size_t>(i) >= phases.size()) return "settle phase (holding the goal after the plan)";
  const auto& ph = phases[static_cast<size_t>(i)];
  return ph.name + " phase (" + fmtNum(ph.start_s) + " to " + fmtNum(ph.start_s + ph.duration_s) + " s)";
}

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

  void compute(const st::State& s) const {
    if (key.matches(s)) return;
    const st::SimbodyMatterSubsystem& matter = m->matter;
    const Vector2d O = xy(toEigen(Obody().findStationLocationInGround(s, Ostation)));
    const Vector2d Od = xy(toEigen(Obody().findStationVelocityInGround(s, Ostation)));
    RecoveryReference ref = recoveryReference(*plan, K, s.getTime());
    const Vector2d astar = ref.Odd + kv * (ref.Od - Od) + kp * (ref.O - O);
    st::Matrix Js;
    matter.calcStationJacobian(s, Oindex, Ostation, Js);
    const st::Vec3 bias = matter.calcBiasForStationJacobian(s, Oindex, Ostation);
    const int na = static_cast<int>(active.size()), nw = na + (base ? 2 : 0);
    Eigen::MatrixXd A(2, nw);
    Vector2d b(bias[0], bias[1]);
    double phi = 0, v = 0, w = 0;
    Eigen::VectorXd wcur(nw);
    int c = 0;
    if (base) {
      const auto& bu = m->baseU;  // Simbody Planar: yaw, x, y
      phi = m->baseBody.getOneQ(s, 0);
      const double vx = m->baseBody.getOneU(s, 1), vy = m->baseBody.getOneU(s, 2);
      w = m->baseBody.getOneU(s, 0);
      v = vx * std::cos(phi) + vy * std::sin(phi);
      for (int r = 0; r < 2; ++r) {
        A(r, 0) = Js(r, bu[1]) * std::cos(phi) + Js(r, bu[2]) * std::sin(phi);  // v
        A(r, 1) = Js(r, bu[0]);                                                // omega
        b[r] += Js(r, bu[1]) * (-std::sin(phi) * w * v) + Js(r, bu[2]) * (std::cos(phi) * w * v);
      }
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
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-9);
    {
      const auto& sv = svd.singularValues();
      const double ratio = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0;
      if (ratio < worst_ratio) worst_ratio = ratio, worst_t = s.getTime();
    }
    Eigen::VectorXd wd = svd.solve(astar - b);
    if (nw > 2) {  // null-space damping of the redundant drivers
      Eigen::MatrixXd Ap = svd.solve(Eigen::MatrixXd::Identity(2, 2));
      Eigen::MatrixXd N = Eigen::MatrixXd::Identity(nw, nw) - Ap * A;
      wd += N * (-kv * wcur);
    }
    joint_udot = wd.tail(na);
    if (base) {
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

}  // namespace

const char* toString(RecoveryCase c) { return c == RecoveryCase::ArmOnly ? "arm-only" : "base-assisted"; }

RecoveryReference recoveryReference(const std::vector<RecoveryPhase>& phases, double K, double t) {
  if (phases.empty()) throw AnalysisError("recoveryReference: empty plan");
  for (size_t i = 0; i < phases.size(); ++i) {
    const auto& ph = phases[i];
    if (t < ph.start_s + ph.duration_s || i + 1 == phases.size()) {
      if (t >= ph.start_s + ph.duration_s) break;
      return evalPhase(ph, K, std::max(0.0, t - ph.start_s), static_cast<int>(i));
    }
  }
  RecoveryReference r = evalPhase(phases.back(), K, phases.back().duration_s, -1);
  r.Od.setZero();
  r.Odd.setZero();
  r.Pdd.setZero();
  r.thetad = r.thetadd = 0;
  r.phase = -1;
  return r;
}

LumpedBody lumpPassiveBody(const Multibody& mb, int p) {
  const RobotModel& robot = mb.model();
  LumpedBody b;
  Roles r = findRoles(robot, p);
  const Joint& J = robot.joints[static_cast<size_t>(p)];
  b.joint_m = xy(mb.pointInWorld(J.parent, J.origin.p));
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  double Izz = 0;  // about each COM, world z
  struct Pt { double m; Vector2d c; };
  std::vector<Pt> pts;
  for (size_t j = 0; j < robot.dof(); ++j) {
    if (!r.in_subtree[j]) continue;
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(robot.joints[j].child))];
    b.links.push_back(L.name);
    Eigen::Vector3d c = mb.pointInWorld(L.name, L.com);
    Eigen::Matrix3d R = mb.linkRotation(L.name);
    Izz += (R * L.inertia.matrix() * R.transpose())(2, 2);
    b.mass_kg += L.mass;
    mc += L.mass * c;
    pts.push_back({L.mass, xy(c)});
  }
  if (!(b.mass_kg > 0)) throw AnalysisError("infeasible: the links distal to joint '" + J.name + "' have no mass");
  b.com_m = xy(mc / b.mass_kg);
  const Vector2d g = b.com_m - b.joint_m;
  b.G_distance_m = g.norm();
  if (b.G_distance_m < 1e-9)
    throw AnalysisError("infeasible: the centre of mass of the links distal to '" + J.name +
                        "' lies on its axis: the body has no centre of percussion (eq. 10 divides by |G|)");
  b.theta_G_rad = std::atan2(g.y(), g.x());
  double IO = Izz;
  for (const auto& pt : pts) IO += pt.m * (pt.c - b.joint_m).squaredNorm();
  b.inertia_about_joint_kg_m2 = IO;
  b.K_m = IO / (b.mass_kg * b.G_distance_m);  // eq. 10
  const Eigen::Matrix3d Rc = mb.linkRotation(J.child);
  if (Rc.col(0).head<2>().norm() < 1e-3) {  // the link's x axis is (nearly) vertical: use the line O -> G
    b.link_angle_rad = b.theta_G_rad;
    b.offset_rad = 0;
    b.angle_reference = "the line from the passive joint to G (the link's x axis is vertical)";
  } else {
    b.link_angle_rad = planarAngle(Rc);
    b.offset_rad = wrapPi(b.theta_G_rad - b.link_angle_rad);
  }
  return b;
}

RecoveryOptions parseRecoveryOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  RecoveryOptions o;
  auto it = sc.blocks.find("recovery");
  if (it == sc.blocks.end()) throw InputError(sc.file, "/recovery", "recovery-plan needs a \"recovery\" block (docs/formats.md)");
  JsonView v(it->second, sc.file, "/recovery");
  v.requireObject();
  v.allow({"source", "notes"});
  o.start = v.choice("start", {"scenario", "impact"}, "scenario");
  if (v.has("collision_link")) {
    o.collision_link = v.string("collision_link");
    if (r.linkIndex(o.collision_link) < 0) v.failKey("collision_link", unknownName("link", o.collision_link, r.linkNames()));
  } else if (sc.blocks.count("impact")) {
    o.collision_link = parseImpactOptions(sc).link;
  } else {
    v.failKey("collision_link", "required (the link that was hit), or an \"impact\" block to take it from");
  }
  o.passive_joint = r.jointOfChild(o.collision_link);
  if (o.passive_joint < 0) v.failKey("collision_link", "link '" + o.collision_link + "' has no joint");
  const Joint& pj = r.joints[static_cast<size_t>(o.passive_joint)];
  if (pj.mode != JointMode::Hybrid)
    v.failKey("collision_link", std::string("the joint of link '") + o.collision_link + "', '" + pj.name + "', is " + toString(pj.mode) +
                                    ": only a hybrid (clutch) joint is released by a collision (seed 000 sec. 2.2)");
  if (pj.type != JointType::Revolute) v.failKey("collision_link", "the joint '" + pj.name + "' is prismatic: the recovery needs a revolute passive joint");

  JsonView tg = v.at("target");
  tg.requireObject();
  int given = 0;
  if (auto q = tg.numbers("q", r.dof(), /*angle_alt=*/true)) {
    Eigen::VectorXd qv(static_cast<Eigen::Index>(r.dof()));
    for (size_t j = 0; j < r.dof(); ++j) {
      double x = (*q)[j];
      if (r.joints[j].type == JointType::Prismatic && tg.has("q_deg")) x *= 180 / M_PI;  // q_deg: metres stay metres
      qv[static_cast<Eigen::Index>(j)] = x;
    }
    o.target_q = qv;
    ++given;
  }
  // targets are positions in the robot's workspace: |x| <= 1000 m as every length (docs/formats.md, Ranges)
  auto within = [&](const char* key, const std::vector<double>& xy) {
    for (size_t i = 0; i < xy.size(); ++i)
      if (std::abs(xy[i]) > 1e3) tg.child(key)[i].fail("must be at most 1000 m in magnitude (got " + fmtNum(xy[i]) + "; hs-tool's range, docs/formats.md)");
  };
  if (auto t = tg.numbers("tool", 2)) {
    if (!r.tool) tg.failKey("tool", "the robot has no tool: give \"joint\" (the passive joint's position) instead");
    within("tool", *t);
    o.target_tool = Vector2d((*t)[0], (*t)[1]);
    ++given;
  }
  if (auto t = tg.numbers("joint", 2)) {
    within("joint", *t);
    o.target_joint = Vector2d((*t)[0], (*t)[1]);
    ++given;
  }
  o.target_angle = tg.angle("passive_angle");
  if (given != 1) tg.fail("give exactly one of \"q\"/\"q_deg\" (the pre-hit configuration), \"tool\" [x, y] or \"joint\" [x, y] (m, world)");
  if (o.target_q && o.target_angle) tg.failKey("passive_angle", "not with \"q\": the configuration fixes the angle");
  tg.finish();

  if (auto t = v.get("times_s")) {
    t->requireObject();
    o.stop_time_s = t->number("stop", o.stop_time_s, Check::Positive);
    o.rotate_time_s = t->number("rotate", o.rotate_time_s, Check::Positive);
    o.translate_time_s = t->number("translate", o.translate_time_s, Check::Positive);
    o.settle_time_s = t->number("settle", o.settle_time_s, Check::NonNegative);
    for (const char* k : {"stop", "rotate", "translate", "settle"})
      if (t->has(k) && t->number(k) > kMaxRecoveryPhaseS)
        t->failKey(k, "at most " + fmtNum(kMaxRecoveryPhaseS) + " s per phase (hs-tool's limit, docs/formats.md; got " + fmtNum(t->number(k)) + ")");
    t->finish();
  }
  o.tolerance_m = v.number("tolerance_m", o.tolerance_m, Check::Positive);
  o.tolerance_rad = v.number("tolerance_rad", o.tolerance_rad, Check::Positive);
  if (auto g = v.get("gains")) {
    g->requireObject();
    o.kp = g->number("kp", o.kp, Check::Positive);
    o.kv = g->number("kv", o.kv, Check::Positive);
    g->finish();
  }
  o.sample_s = v.number("sample_s", o.sample_s, Check::Positive);
  {  // the output series is bounded (docs/formats.md): at most kMaxRecoverySamples samples
    const double total = o.stop_time_s + 2 * o.rotate_time_s + o.translate_time_s + o.settle_time_s;
    if (total / o.sample_s > kMaxRecoverySamples)
      v.failKey(v.has("sample_s") ? "sample_s" : "times_s", "the run would have " + fmtNum(std::ceil(total / o.sample_s)) + " samples of " +
                                                              fmtNum(o.sample_s) + " s over at most " + fmtNum(total) + " s; at most " +
                                                              fmtNum(kMaxRecoverySamples) + " (raise sample_s or shorten the phases)");
  }
  o.accuracy = v.numberIn("accuracy", o.accuracy, 1e-14, 1e-2);
  o.simulate = v.boolean("simulate", true);
  v.finish();
  return o;
}

RobotState stateAfterImpact(const Scenario& sc) {
  if (!sc.blocks.count("impact")) throw InputError(sc.file, "/recovery/start", "\"impact\" needs an \"impact\" block in the scenario");
  ImpactOptions io = parseImpactOptions(sc);
  ImpactResult ir = analyseImpact(sc.robot, sc.state, io);
  if (ir.series.q.empty()) throw AnalysisError("the impact simulation gave no samples");
  RobotState s = sc.state;
  for (size_t j = 0; j < sc.robot.dof(); ++j) {
    s.q[static_cast<Eigen::Index>(j)] = ir.series.q.back()[j];
    s.qdot[static_cast<Eigen::Index>(j)] = ir.series.qdot.back()[j];
  }
  return s;
}

RecoveryResult planRecovery(const RobotModel& robot, const RobotState& state0, const RecoveryOptions& o) {
  RecoveryResult res;
  res.robot = robot.name;
  const int p = o.passive_joint;
  const Joint& PJ = robot.joints[static_cast<size_t>(p)];
  res.collision_link = o.collision_link;
  res.passive_joint = PJ.name;
  Roles roles = findRoles(robot, p);
  for (int j : roles.active) res.active_joints.push_back(robot.joints[static_cast<size_t>(j)].name);
  for (int j : roles.blocked) res.blocked_joints.push_back(robot.joints[static_cast<size_t>(j)].name);

  // planarity (seed 000 sec. 3.1: the links move in a horizontal plane, G(q) = 0)
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  if (robot.gravity.head<2>().norm() > 1e-9 * std::max(1.0, robot.gravity.norm()))
    throw AnalysisError("recovery-plan works in the horizontal x-y plane (seed 000 sec. 3.1, G(q) = 0): gravity must be along z");

  RobotState state = state0;
  for (int j : roles.blocked) state.qdot[j] = 0;  // blocked joints do not move

  // the drivers: >= 2 active joints that move O in the plane: arm only (sec. 3.2.1); otherwise the
  // differential-drive base helps (sec. 3.2.2, eq. 19-20)
  Multibody probe(robot);
  probe.setState(state);
  {
    auto check_axis = [&](int j, const char* what) {
      const Joint& J = robot.joints[static_cast<size_t>(j)];
      Eigen::Vector3d a = probe.linkRotation(J.child) * (J.post.R.transpose() * J.axis);
      if (J.type == JointType::Revolute && std::abs(std::abs(a.dot(z)) - 1) > 1e-6)
        throw AnalysisError(std::string("recovery-plan works in the horizontal x-y plane: the ") + what + " joint '" + J.name +
                            "' does not turn about the world z axis at this configuration");
      if (J.type == JointType::Prismatic && std::abs(a.dot(z)) > 1e-6)
        throw AnalysisError(std::string("recovery-plan works in the horizontal x-y plane: the ") + what + " joint '" + J.name + "' slides out of it");
    };
    for (int j : roles.active) check_axis(j, "active");
    check_axis(p, "passive");
  }
  const std::string Olink = PJ.parent;
  const Eigen::Vector3d Opt = PJ.origin.p;
  Eigen::MatrixXd J0 = probe.stationJacobian(Olink, Opt);
  Eigen::MatrixXd Ja(2, static_cast<Eigen::Index>(roles.active.size()));
  for (size_t k = 0; k < roles.active.size(); ++k) Ja.col(static_cast<Eigen::Index>(k)) = J0.block(0, probe.jointU(roles.active[k]), 2, 1);
  const int rank_arm = roles.active.empty() ? 0 : static_cast<int>(Eigen::JacobiSVD<Eigen::MatrixXd>(Ja).setThreshold(1e-6).rank());
  if (roles.active.size() >= 2 && rank_arm == 2) {
    res.kind = RecoveryCase::ArmOnly;
    res.case_reason = std::to_string(roles.active.size()) + " active joints are left proximal to '" + PJ.name +
                      "': enough to place the passive joint in the plane (seed 000 sec. 3.2.1)";
  } else if (robot.base.type == BaseType::DiffDrive) {
    res.kind = RecoveryCase::BaseAssisted;
    res.base_drives = true;
    Eigen::MatrixXd A(2, 2 + Ja.cols());
    const auto bu = probe.baseU();
    const double phi = state.base_yaw;
    A.col(0) = J0.block(0, bu[1], 2, 1) * std::cos(phi) + J0.block(0, bu[2], 2, 1) * std::sin(phi);
    A.col(1) = J0.block(0, bu[0], 2, 1);
    A.rightCols(Ja.cols()) = Ja;
    if (Eigen::JacobiSVD<Eigen::MatrixXd>(A).setThreshold(1e-6).rank() < 2)
      throw AnalysisError("infeasible: with " + std::to_string(roles.active.size()) + " active joint(s) and the differential-drive base, the passive joint '" +
                          PJ.name + "' cannot move sideways (it sits on the wheel axle: the base's nonholonomic constraint, eq. 20)");
    res.case_reason = std::to_string(roles.active.size()) + " active joint(s) left proximal to '" + PJ.name +
                      "' (fewer than 2, seed 000 eq. 19): the differential-drive base moves the passive joint (sec. 3.2.2)";
  } else {
    throw AnalysisError("infeasible: " + std::to_string(roles.active.size()) + " active joint(s) left proximal to '" + PJ.name +
                        "' and the base is " + toString(robot.base.type) +
                        ": fewer than 2 planar degrees of freedom to place the passive joint (seed 000 eq. 19; only a differential-drive base can assist)");
  }
  if (robot.base.type == BaseType::DiffDrive && res.base_drives) {
    const double vlat = -state.base_vx * std::sin(state.base_yaw) + state.base_vy * std::cos(state.base_yaw);
    if (std::abs(vlat) > 1e-9) throw AnalysisError("the base's initial velocity slides sideways (" + fmtNum(vlat) + " m/s): a differential-drive base cannot");
  }
  // the limits this plan is held to (issue 14 item 4); a limit that is not given is listed, not assumed
  // (in_plan: checked along the plan itself, which --plan-only runs; the rest only in the simulation)
  struct Limit {
    std::string name;
    double value;
    bool in_plan;
  };
  std::vector<Limit> limits;
  for (int j : roles.active) {
    const Joint& J = robot.joints[static_cast<size_t>(j)];
    limits.push_back({"joint '" + J.name + "' limits.velocity", J.limits.velocity, res.kind == RecoveryCase::ArmOnly});
    limits.push_back({"joint '" + J.name + "' limits." + (J.type == JointType::Revolute ? "torque" : "force"), J.limits.torque, false});
  }
  if (res.base_drives) {
    const BaseLimits& B = robot.base.limits;
    limits.push_back({"base.limits.speed_m_per_s", B.speed, false});
    limits.push_back({"base.limits.acceleration_m_per_s2", B.acceleration, false});
    limits.push_back({"base.limits.yaw_rate_rad_per_s", B.yaw_rate, false});
    limits.push_back({"base.limits.wheel_speed_rad_per_s", B.wheel_speed, false});
    limits.push_back({"base.limits.wheel_torque_Nm", B.wheel_torque, false});
  }
  std::string not_given, sim_only;
  for (const auto& l : limits) {
    const bool checked = l.value > 0 && (o.simulate || l.in_plan);
    (checked ? res.limits_checked : res.limits_unchecked).push_back(l.name);
    if (!(l.value > 0)) not_given += (not_given.empty() ? "" : ", ") + l.name;
    else if (!checked) sim_only += (sim_only.empty() ? "" : ", ") + l.name;
  }
  if (!not_given.empty()) res.warnings.push_back("not given in the robot, so not checked: " + not_given);
  if (!sim_only.empty())
    res.warnings.push_back("plan only: checked in the simulation alone, which did not run, so not checked: " + sim_only + " (see limits_unchecked)");
  if (PJ.damping > 0)
    res.warnings.push_back("joint '" + PJ.name + "' has damping " + fmtNum(PJ.damping) +
                           " N m s/rad: the plan assumes a frictionless passive joint (De Luca & Oriolo 2000); the simulation includes the damping, which the open-loop passive angle does not correct");

  // the lumped body and the initial state
  res.body = lumpPassiveBody(probe, p);
  const double K = res.body.K_m, off = res.body.offset_rad;
  const Vector2d O0 = res.body.joint_m;
  const Vector2d Od0 = xy(probe.pointVelocityInWorld(Olink, Opt));
  res.angle0 = res.body.link_angle_rad;
  {
    const st::MobilizedBody& pb = probe.impl().body(PJ.child);
    res.rate0 = pb.getBodyAngularVelocity(probe.impl().state)[2];
  }
  res.has_tool = robot.tool.has_value() && std::find(res.body.links.begin(), res.body.links.end(), robot.tool->link) != res.body.links.end();
  if (o.target_tool && !res.has_tool)
    throw AnalysisError(std::string("recovery.target.tool needs the tool on the passive body (") + (robot.tool ? "it is on '" + robot.tool->link + "'" : "no tool") +
                        "): give \"joint\" (the passive joint's position) instead");
  if (robot.tool && !res.has_tool)
    res.warnings.push_back("the tool is on '" + robot.tool->link + "', not on the passive body: the errors are those of the passive joint and angle");
  Vector2d r_tool = Vector2d::Zero();  // the tool relative to O in the passive link's axes
  if (res.has_tool) {
    res.tool0 = xy(probe.toolInWorld());
    Eigen::Matrix2d R0;
    R0 << std::cos(res.angle0), -std::sin(res.angle0), std::sin(res.angle0), std::cos(res.angle0);
    r_tool = R0.transpose() * (res.tool0 - O0);
  }

  // the target
  if (o.target_q) {
    RobotState ts = state;
    ts.q = *o.target_q;
    ts.qdot.setZero();
    Multibody tmb(robot);
    tmb.setState(ts);
    res.O_target = xy(tmb.pointInWorld(Olink, Opt));
    res.angle_target = planarAngle(tmb.linkRotation(PJ.child));
    for (int j : roles.blocked)
      if (std::abs((*o.target_q)[j] - state.q[j]) > 1e-9)
        res.warnings.push_back("the target configuration moves the blocked joint '" + robot.joints[static_cast<size_t>(j)].name +
                               "': it stays blocked at its current angle; the target is its passive joint position and angle");
  } else {
    res.angle_target = o.target_angle ? *o.target_angle : res.angle0;
    if (o.target_joint) {
      res.O_target = *o.target_joint;
    } else {
      Eigen::Matrix2d Rf;
      Rf << std::cos(res.angle_target), -std::sin(res.angle_target), std::sin(res.angle_target), std::cos(res.angle_target);
      res.O_target = *o.target_tool - Rf * r_tool;
    }
  }
  {
    Eigen::Matrix2d Rf;
    Rf << std::cos(res.angle_target), -std::sin(res.angle_target), std::sin(res.angle_target), std::cos(res.angle_target);
    res.tool_target = res.O_target + Rf * r_tool;
  }

  // the plan, in the lumped body's angle theta_G = link angle + offset
  res.phases = buildPlan(O0, Od0, res.angle0 + off, res.rate0, res.O_target, res.angle_target + off, K, o);
  res.plan_time_s = res.phases.empty() ? 0 : res.phases.back().start_s + res.phases.back().duration_s;

  // arm-only: inverse kinematics along O's path (eq. 17) — the target and the path must be reachable
  if (res.kind == RecoveryCase::ArmOnly) {
    Eigen::VectorXd q = state.q;
    auto solve = [&](const Vector2d& Od, int iters) {
      double err = 0;
      for (int it = 0; it < iters; ++it) {
        probe.setArmQ(q);
        Vector2d e = Od - xy(probe.pointInWorld(Olink, Opt));
        err = e.norm();
        if (err < 1e-11) break;
        Eigen::MatrixXd J = probe.stationJacobian(Olink, Opt);
        Eigen::MatrixXd A(2, static_cast<Eigen::Index>(roles.active.size()));
        for (size_t k = 0; k < roles.active.size(); ++k) A.col(static_cast<Eigen::Index>(k)) = J.block(0, probe.jointU(roles.active[k]), 2, 1);
        // damped least squares with a step limit (robust far from the solution)
        Eigen::MatrixXd AAt = A * A.transpose() + 1e-6 * Eigen::Matrix2d::Identity();
        Eigen::VectorXd dq = A.transpose() * AAt.ldlt().solve(e);
        if (dq.norm() > 0.3) dq *= 0.3 / dq.norm();
        for (size_t k = 0; k < roles.active.size(); ++k) q[roles.active[k]] += dq[static_cast<Eigen::Index>(k)];
      }
      return err;
    };
    {  // the goal first, from the current configuration
      Eigen::VectorXd qs = q;
      if (o.target_q) q = *o.target_q;  // the pre-hit configuration reaches its own passive joint position
      double err = solve(res.O_target, 200);
      if (err > 1e-6)
        throw AnalysisError("infeasible: the target puts the passive joint '" + PJ.name + "' at (" + fmtNum(res.O_target.x()) + ", " +
                            fmtNum(res.O_target.y()) + ") m, out of reach of the active joints (closest " + fmtNum(err) + " m away)");
      q = qs;
    }
    const Eigen::Matrix3d Rparent0 = probe.linkRotation(PJ.parent);
    const double axis_sign = (probe.linkRotation(PJ.child) * (PJ.post.R.transpose() * PJ.axis)).z() > 0 ? 1.0 : -1.0;
    const double dt = 0.01;
    const long nsteps = static_cast<long>(std::floor(res.plan_time_s / dt + 1e-9));
    Eigen::VectorXd q_prev = q;
    double t_prev = 0;
    for (long step = 0; step <= nsteps + 1; ++step) {
      const double t = std::min(step * dt, res.plan_time_s);
      RecoveryReference ref = recoveryReference(res.phases, K, std::min(t, res.plan_time_s));
      double err = solve(ref.O, 50);
      Eigen::MatrixXd J = probe.stationJacobian(Olink, Opt);
      Eigen::MatrixXd A(2, static_cast<Eigen::Index>(roles.active.size()));
      for (size_t k = 0; k < roles.active.size(); ++k) A.col(static_cast<Eigen::Index>(k)) = J.block(0, probe.jointU(roles.active[k]), 2, 1);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
      double smin = svd.singularValues()[svd.singularValues().size() - 1];
      if (err > 1e-6 || smin < 1e-4)
        throw AnalysisError("infeasible: the planned path takes the passive joint to (" + fmtNum(ref.O.x()) + ", " + fmtNum(ref.O.y()) +
                            ") m at t = " + fmtNum(t) + " s, " + (err > 1e-6 ? "out of reach of" : "into a singular configuration of") +
                            " the active joints; give a target the swing about the centre of percussion can reach");
      {  // the passive joint's angle along the plan: the body's turn minus its parent's
        const Eigen::Matrix3d Rrel = probe.linkRotation(PJ.parent) * Rparent0.transpose();
        const double dparent = std::atan2(Rrel(1, 0), Rrel(0, 0));
        q[p] = state.q[p] + axis_sign * ((ref.theta - (res.angle0 + off)) - dparent);
      }
      for (size_t k = 0; k < robot.joints.size(); ++k) {
        const auto& L = robot.joints[k].limits;
        if (q[static_cast<Eigen::Index>(k)] < L.lower - 1e-9 || q[static_cast<Eigen::Index>(k)] > L.upper + 1e-9)
          throw AnalysisError("infeasible: the planned path drives joint '" + robot.joints[k].name + "' outside its limits at t = " + fmtNum(t) + " s");
      }
      if (t > t_prev + 1e-12) {  // the active joints' rates along the path (differences over the 10 ms grid)
        for (int j : roles.active) {
          const Joint& J = robot.joints[static_cast<size_t>(j)];
          const double rate = std::abs(q[j] - q_prev[j]) / (t - t_prev);
          if (J.limits.velocity > 0 && rate > J.limits.velocity * (1 + 1e-9))
            throw AnalysisError("infeasible: the planned path turns joint '" + J.name + "' at " + num4(rate) + (J.type == JointType::Revolute ? " rad/s" : " m/s") +
                                " at t = " + fmtNum(t) + " s, in the " + phaseText(res.phases, ref.phase) + ": over its limits.velocity " +
                                num4(J.limits.velocity) + " (" + robot.file + ")");
        }
      }
      q_prev = q;
      t_prev = t;
    }
    for (int j : roles.active) res.active_targets.push_back(q[j]);
  }
  if (!o.simulate) {
    res.verdict = "planned (not simulated)";
    // the limits left to the simulation are named in the warning above (limits_unchecked)
    if (res.kind == RecoveryCase::ArmOnly) res.warnings.push_back("plan only: the joint positions and velocities were checked along the plan");
    return res;
  }

  // ---- verification by simulation (seed 000 eq. 18): drivers prescribed, passive joint free --------
  auto drv = std::make_shared<Drivers>();
  drv->plan = &res.phases;
  drv->K = K;
  drv->kp = o.kp;
  drv->kv = o.kv;
  drv->base = res.base_drives;
  drv->active = roles.active;
  Multibody sim(robot, [&](MultibodyImpl& m) {
    for (size_t k = 0; k < roles.active.size(); ++k)
      st::Motion::Custom(m.joints[static_cast<size_t>(roles.active[k])], new DriverMotion(drv, static_cast<int>(k)));
    if (res.base_drives) st::Motion::Custom(m.baseBody, new DriverMotion(drv, -1));
    if (PJ.damping > 0) st::Force::MobilityLinearDamper(m.forces, m.joints[static_cast<size_t>(p)], st::MobilizerUIndex(0), PJ.damping);
  });
  MultibodyImpl& m = sim.impl();
  drv->m = &m;
  drv->Oindex = m.body(Olink).getMobilizedBodyIndex();
  drv->Ostation = m.stationOnBody(Olink, Opt);
  sim.setState(state);
  st::State s0 = m.state;
  for (size_t j = 0; j < robot.dof(); ++j) {
    bool driver = std::find(roles.active.begin(), roles.active.end(), static_cast<int>(j)) != roles.active.end();
    if (!driver && static_cast<int>(j) != p) m.joints[j].lock(s0, st::Motion::Position);
  }
  if (robot.base.moving() && !res.base_drives) m.baseBody.lock(s0, st::Motion::Position);
  m.system.realize(s0, st::Stage::Acceleration);

  std::vector<double> times;
  const double T_end = res.plan_time_s + o.settle_time_s;
  for (long k = 0;; ++k) {
    double t = k * o.sample_s;
    if (t > T_end + 1e-12) break;
    times.push_back(std::min(t, T_end));
  }
  for (const auto& ph : res.phases) {
    times.push_back(ph.start_s);
    times.push_back(ph.start_s + ph.duration_s);
    if (ph.name == "translate") times.push_back(ph.start_s + ph.duration_s / 2);
  }
  times.push_back(T_end);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }), times.end());

  st::RungeKuttaMersonIntegrator integ(m.system);
  integ.setAccuracy(o.accuracy);
  // every internal step is returned, so that the limits are checked at each (and the steps are at
  // most 10 ms apart whatever sample_s: the output samples are not the checks' grid)
  integ.setMaximumStepSize(std::min(o.sample_s, kRecoveryMaxStepS));
  integ.setReturnEveryInternalStep(true);
  integ.setFinalTime(T_end);
  integ.initialize(s0);
  const st::MobilizedBody& pbody = m.body(PJ.child);
  const double wr = robot.base.wheel_radius, track = robot.base.track;
  res.peak_torque.assign(roles.active.size(), 0.0);
  for (int j : roles.active) res.torque_limit.push_back(robot.joints[static_cast<size_t>(j)].limits.torque);
  double angle_prev = res.angle0, unwrapped = res.angle0;
  const st::Vec3 g_link = ~pbody.getBodyRotation(s0) * st::Vec3(res.body.com_m.x() - O0.x(), res.body.com_m.y() - O0.y(), 0);
  st::Vector mf;
  st::State s;
  res.peak_speed.assign(roles.active.size(), 0.0);
  auto phaseAt = [&](double t) { return phaseText(res.phases, recoveryReference(res.phases, K, t).phase); };
  // Over a limit: infeasible. Every exceeded limit is recorded (its first time and phase, its peak)
  // and the simulation goes on, so that the error lists them all (a later integrator failure too).
  struct Exceeded {
    std::string what, unit, key;
    double limit = 0, first_t = 0, first_value = 0, peak = 0, peak_t = 0;
  };
  std::vector<Exceeded> exceeded;
  auto check = [&](double value, double limit, const std::string& what, const std::string& unit, const std::string& key, double t) {
    const double a = std::abs(value);
    if (!(limit > 0) || !(a > limit * (1 + 1e-9))) return;
    for (auto& x : exceeded)
      if (x.what == what) {
        if (a > x.peak) x.peak = a, x.peak_t = t;
        return;
      }
    exceeded.push_back({what, unit, key, limit, t, a, a, t});
  };
  auto exceededText = [&]() {
    std::string m = "infeasible: the recovery exceeds " + std::string(exceeded.size() == 1 ? "a limit" : std::to_string(exceeded.size()) + " limits") +
                    " of " + robot.file + ":";
    for (size_t i = 0; i < exceeded.size(); ++i) {
      const auto& x = exceeded[i];
      m += std::string(i ? ";" : "") + " " + x.what + " exceeds " + x.key + " = " + num4(x.limit) + " " + x.unit + " first at t = " + num4(x.first_t) +
           " s in the " + phaseAt(x.first_t) + " with " + num4(x.first_value) + " " + x.unit + ", peak " + num4(x.peak) + " " + x.unit + " at t = " +
           num4(x.peak_t) + " s";
    }
    return m;
  };
  // The limits and peaks at one state (review of issue 14, finding 6: at every integrator step, not
  // only at the output samples); with `smp`, the sample's joint and base values too.
  auto limitsAt = [&](const st::State& s, RecoverySample* smp) {
    const double t = s.getTime();
    m.matter.findMotionForces(s, mf);
    for (size_t k = 0; k < roles.active.size(); ++k) {
      const auto& mob = m.joints[static_cast<size_t>(roles.active[k])];
      const double tau = -mf[mob.getFirstUIndex(s)];  // findMotionForces: M u' + f_m = f, the actuator applies -f_m
      if (smp) {
        smp->q_active.push_back(mob.getOneQ(s, 0));
        smp->tau_active.push_back(tau);
      }
      res.peak_torque[k] = std::max(res.peak_torque[k], std::abs(tau));
      const Joint& J = robot.joints[static_cast<size_t>(roles.active[k])];
      const bool rev = J.type == JointType::Revolute;
      const double rate = mob.getOneU(s, 0);
      res.peak_speed[k] = std::max(res.peak_speed[k], std::abs(rate));
      check(rate, J.limits.velocity, "the speed of joint '" + J.name + "'", rev ? "rad/s" : "m/s", "joint '" + J.name + "' limits.velocity", t);
      check(tau, J.limits.torque, std::string("the ") + (rev ? "torque" : "force") + " of joint '" + J.name + "'", rev ? "N m" : "N",
            "joint '" + J.name + "' limits." + (rev ? "torque" : "force"), t);
    }
    if (smp && robot.base.moving()) {
      smp->base_yaw = m.baseBody.getOneQ(s, 0);
      smp->base_x = m.baseBody.getOneQ(s, 1);
      smp->base_y = m.baseBody.getOneQ(s, 2);
    }
    if (res.base_drives) {
      const double phi = m.baseBody.getOneQ(s, 0);
      const int u0 = m.baseBody.getFirstUIndex(s);
      const double F = -(mf[u0 + 1] * std::cos(phi) + mf[u0 + 2] * std::sin(phi)), Tz = -mf[u0];
      const double ux = m.baseBody.getOneU(s, 1), uy = m.baseBody.getOneU(s, 2);
      const double v = ux * std::cos(phi) + uy * std::sin(phi), omega = m.baseBody.getOneU(s, 0);
      // dv/dt of v = ux cos(phi) + uy sin(phi)
      const double vdot = m.baseBody.getOneUDot(s, 1) * std::cos(phi) + m.baseBody.getOneUDot(s, 2) * std::sin(phi) +
                          omega * (-ux * std::sin(phi) + uy * std::cos(phi));
      if (smp) {
        smp->v = v;
        smp->omega = omega;
      }
      res.peak_base_speed_m_s = std::max(res.peak_base_speed_m_s, std::abs(v));
      res.peak_yaw_rate_rad_s = std::max(res.peak_yaw_rate_rad_s, std::abs(omega));
      res.peak_base_acceleration_m_s2 = std::max(res.peak_base_acceleration_m_s2, std::abs(vdot));
      const BaseLimits& BL = robot.base.limits;
      check(v, BL.speed, "the base speed", "m/s", "base.limits.speed_m_per_s", t);
      check(vdot, BL.acceleration, "the base acceleration", "m/s^2", "base.limits.acceleration_m_per_s2", t);
      check(omega, BL.yaw_rate, "the base yaw rate", "rad/s", "base.limits.yaw_rate_rad_per_s", t);
      if (wr > 0 && track > 0) {
        const double tL = wr * (F / 2 - Tz / track), tR = wr * (F / 2 + Tz / track);
        const double wl = (v - omega * track / 2) / wr, wrr = (v + omega * track / 2) / wr;
        if (smp) {
          smp->wheel_torque_L = tL;
          smp->wheel_torque_R = tR;
        }
        res.peak_wheel_torque_Nm = std::max({res.peak_wheel_torque_Nm, std::abs(tL), std::abs(tR)});
        res.peak_wheel_speed_rad_s = std::max({res.peak_wheel_speed_rad_s, std::abs(wl), std::abs(wrr)});
        check(wl, BL.wheel_speed, "the left wheel speed", "rad/s", "base.limits.wheel_speed_rad_per_s", t);
        check(wrr, BL.wheel_speed, "the right wheel speed", "rad/s", "base.limits.wheel_speed_rad_per_s", t);
        check(tL, BL.wheel_torque, "the left wheel torque", "N m", "base.limits.wheel_torque_Nm", t);
        check(tR, BL.wheel_torque, "the right wheel torque", "N m", "base.limits.wheel_torque_Nm", t);
      }
    }
  };
  for (double t : times) {
    try {
      while (t > integ.getTime() + 1e-13) {
        auto status = integ.stepTo(t, t);
        if (status == st::Integrator::EndOfSimulation) throw AnalysisError("the integrator stopped early");
        if (integ.getNumStepsTaken() > kRecoveryStepBudget)  // deterministic: steps, not seconds
          throw AnalysisError("more than " + fmtNum(kRecoveryStepBudget) + " integrator steps by t = " + num4(integ.getTime()) +
                              " s (the motion is too fast or too stiff to follow: check the target, the phase times and the gains)");
        if (integ.getTime() < t - 1e-13) {  // an internal step: the limits there too (the sample at t follows)
          s = integ.getState();
          m.system.realize(s, st::Stage::Acceleration);
          limitsAt(s, nullptr);
        }
      }
      s = integ.getState();
      m.system.realize(s, st::Stage::Acceleration);
    } catch (const std::exception& e) {  // Simbody's integrator or the drivers: say what was simulated, not the library's text
      const double tf = integ.getTime();
      std::string why = dynamic_cast<const AnalysisError*>(&e) ? std::string(e.what()) : shortReason(e.what());
      if (drv->worst_ratio < 1e-3)
        why += "; the drivers' task Jacobian was nearly singular (smallest/largest singular value " + num4(drv->worst_ratio) + " at t = " +
               num4(drv->worst_t) + " s)";
      const std::string failed = "the recovery simulation failed while simulating the " + phaseAt(tf) + " at t = " + num4(tf) + " s: " + why;
      if (!exceeded.empty()) throw AnalysisError(exceededText() + " (then " + failed + ")");
      throw AnalysisError(failed);
    }
    RecoverySample smp;
    smp.t = s.getTime();
    RecoveryReference ref = recoveryReference(res.phases, K, smp.t);
    smp.phase = ref.phase;
    const Vector2d O = xy(toEigen(drv->Obody().findStationLocationInGround(s, drv->Ostation)));
    const Vector2d aO = xy(toEigen(drv->Obody().findStationAccelerationInGround(s, drv->Ostation)));
    const st::Vec3 gw = pbody.getBodyRotation(s) * g_link;  // the line O -> G, fixed in the passive link
    const double a = std::atan2(gw[1], gw[0]) - off;
    unwrapped += wrapPi(a - angle_prev);
    angle_prev = a;
    smp.angle = unwrapped;
    smp.angle_plan = ref.theta - off;
    smp.rate = pbody.getBodyAngularVelocity(s)[2];
    const double thdd = pbody.getBodyAngularAcceleration(s)[2];
    const double th = unwrapped + off;
    smp.O = O;
    smp.P = O + K * tvec(th);
    const Vector2d Pdd = aO + K * thdd * nvec(th) - K * smp.rate * smp.rate * tvec(th);
    smp.flat_dev = -1;
    if (ref.Pdd.norm() > 1e-3 && Pdd.norm() > 1e-6) {
      smp.flat_dev = std::asin(std::min(1.0, std::abs(cross2(tvec(th), Pdd)) / Pdd.norm()));
      res.max_flatness_deviation_rad = std::max(res.max_flatness_deviation_rad, smp.flat_dev);
    }
    res.max_angle_tracking_error_rad = std::max(res.max_angle_tracking_error_rad, std::abs(smp.angle - smp.angle_plan));
    if (res.has_tool) {
      const st::MobilizedBody& tb = m.body(robot.tool->link);
      smp.tool = xy(toEigen(tb.findStationLocationInGround(s, m.stationOnBody(robot.tool->link, robot.tool->offset.p))));
    } else {
      smp.tool = O;
    }
    limitsAt(s, &smp);
    res.series.push_back(std::move(smp));
  }
  if (!exceeded.empty()) throw AnalysisError(exceededText());
  res.simulated = true;
  const RecoverySample& last = res.series.back();
  res.final_time_s = last.t;
  res.final_tool_error_m = (last.tool - res.tool_target).norm();
  res.final_joint_error_m = (last.O - res.O_target).norm();
  res.final_angle_error_rad = std::abs(wrapPi(last.angle - res.angle_target));
  for (size_t i = res.series.size(); i-- > 0;) {
    const auto& x = res.series[i];
    bool ok = (x.tool - res.tool_target).norm() <= o.tolerance_m && std::abs(wrapPi(x.angle - res.angle_target)) <= o.tolerance_rad;
    if (!ok) break;
    res.settle_time_s = x.t;
  }
  std::vector<std::string> why;
  if (res.final_tool_error_m > o.tolerance_m) why.push_back("the tool ends " + fmtNum(res.final_tool_error_m) + " m from the target");
  if (res.final_angle_error_rad > o.tolerance_rad) why.push_back("the passive angle ends " + fmtNum(res.final_angle_error_rad) + " rad off");
  res.recovered = why.empty();
  if (res.recovered) {
    res.verdict = "recovered";
  } else {
    res.verdict = "not recovered:";
    for (size_t i = 0; i < why.size(); ++i) res.verdict += (i ? "; " : " ") + why[i];
  }
  return res;
}

// ---- writers --------------------------------------------------------------------------------------
namespace {
OJson xyJson(const Vector2d& v) { return OJson::array({v.x(), v.y()}); }
}  // namespace

OJson recoveryToJson(const RecoveryResult& r) {
  OJson j;
  j["robot"] = r.robot;
  j["analysis"] = "recovery-plan";
  j["case"] = toString(r.kind);
  j["case_reason"] = r.case_reason;
  j["collision_link"] = r.collision_link;
  j["passive_joint"] = r.passive_joint;
  j["active_joints"] = r.active_joints;
  j["blocked_joints"] = r.blocked_joints;
  j["base"] = r.base_drives ? "drives" : "held";
  OJson b;
  b["links"] = r.body.links;
  b["mass_kg"] = r.body.mass_kg;
  b["joint_m"] = xyJson(r.body.joint_m);
  b["G_m"] = xyJson(r.body.com_m);
  b["G_distance_m"] = r.body.G_distance_m;
  b["theta_G_rad"] = r.body.theta_G_rad;
  b["theta_G_deg"] = r.body.theta_G_rad * 180 / M_PI;
  b["inertia_about_joint_kg_m2"] = r.body.inertia_about_joint_kg_m2;
  b["K_m"] = r.body.K_m;
  b["passive_angle_reference"] = r.body.angle_reference;
  b["P_m"] = xyJson(r.body.joint_m + r.body.K_m * tvec(r.body.theta_G_rad));
  j["lumped_body"] = b;
  OJson in;
  if (r.has_tool) in["tool_m"] = xyJson(r.tool0);
  in["passive_joint_m"] = xyJson(r.body.joint_m);
  in["passive_angle_rad"] = r.angle0;
  in["passive_angle_deg"] = r.angle0 * 180 / M_PI;
  in["passive_rate_rad_s"] = r.rate0;
  j["initial"] = in;
  OJson tg;
  if (r.has_tool) tg["tool_m"] = xyJson(r.tool_target);
  tg["passive_joint_m"] = xyJson(r.O_target);
  tg["passive_angle_rad"] = r.angle_target;
  tg["passive_angle_deg"] = r.angle_target * 180 / M_PI;
  if (!r.active_targets.empty()) {
    OJson q;
    for (size_t k = 0; k < r.active_targets.size(); ++k) q[r.active_joints[k]] = r.active_targets[k];
    tg["active_joints_rad"] = q;
  }
  j["target"] = tg;
  OJson ph = OJson::array();
  for (const auto& p : r.phases) {
    OJson x;
    x["name"] = p.name;
    x["start_s"] = p.start_s;
    x["duration_s"] = p.duration_s;
    x["passive_angle_from_rad"] = p.theta_from_rad - r.body.offset_rad;
    x["passive_angle_to_rad"] = p.theta_to_rad - r.body.offset_rad;
    x["P_from_m"] = xyJson(p.P_from);
    x["P_to_m"] = xyJson(p.P_to);
    x["joint_from_m"] = xyJson(p.O_from);
    x["joint_to_m"] = xyJson(p.O_to);
    if (p.name == "translate") x["distance_m"] = p.distance_m;
    ph.push_back(x);
  }
  j["phases"] = ph;
  j["plan_time_s"] = r.plan_time_s;
  if (r.simulated) {
    OJson s;
    s["final_time_s"] = r.final_time_s;
    if (r.has_tool) s["final_tool_error_m"] = r.final_tool_error_m;
    s["final_joint_error_m"] = r.final_joint_error_m;
    s["final_angle_error_rad"] = r.final_angle_error_rad;
    s["settle_time_s"] = optJson(r.settle_time_s);
    s["max_flatness_deviation_rad"] = r.max_flatness_deviation_rad;
    s["max_angle_tracking_error_rad"] = r.max_angle_tracking_error_rad;
    OJson pt = OJson::object(), ps = OJson::object();
    for (size_t k = 0; k < r.peak_torque.size(); ++k) pt[r.active_joints[k]] = r.peak_torque[k];
    for (size_t k = 0; k < r.peak_speed.size(); ++k) ps[r.active_joints[k]] = r.peak_speed[k];
    s["peak_torque_Nm"] = pt;
    s["peak_joint_speed_rad_s"] = ps;
    if (r.base_drives) {
      s["peak_base_speed_m_s"] = r.peak_base_speed_m_s;
      s["peak_base_acceleration_m_s2"] = r.peak_base_acceleration_m_s2;
      s["peak_yaw_rate_rad_s"] = r.peak_yaw_rate_rad_s;
      s["peak_wheel_torque_Nm"] = r.peak_wheel_torque_Nm;
      s["peak_wheel_speed_rad_s"] = r.peak_wheel_speed_rad_s;
    }
    j["simulation"] = s;
  }
  j["limits_checked"] = r.limits_checked;
  j["limits_unchecked"] = r.limits_unchecked;
  j["recovered"] = r.recovered;
  j["verdict"] = r.verdict;
  j["warnings"] = r.warnings;
  return j;
}

std::vector<std::string> recoveryCsvHeader() {
  return {"case", "passive_joint", "mass_kg", "G_distance_m", "K_m", "plan_time_s", "final_tool_error_m", "final_angle_error_rad",
          "settle_time_s", "max_flatness_deviation_rad", "recovered"};
}
std::vector<Table::Cell> recoveryCsvRow(const RecoveryResult& r) {
  std::vector<Table::Cell> c{toString(r.kind), r.passive_joint, r.body.mass_kg, r.body.G_distance_m, r.body.K_m, r.plan_time_s};
  if (r.simulated) {
    c.push_back(r.has_tool ? r.final_tool_error_m : r.final_joint_error_m);
    c.push_back(r.final_angle_error_rad);
    c.push_back(optCell(r.settle_time_s));
    c.push_back(r.max_flatness_deviation_rad);
  } else {
    for (int k = 0; k < 4; ++k) c.push_back("");
  }
  c.push_back(r.recovered ? "true" : "false");
  return c;
}

std::string recoverySeriesCsv(const RecoveryResult& r) {
  Table t;
  t.header = {"t_s", "phase", "tool_x_m", "tool_y_m", "joint_x_m", "joint_y_m", "P_x_m", "P_y_m", "passive_angle_rad", "passive_angle_plan_rad",
              "passive_rate_rad_s", "flatness_deviation_rad"};
  for (const auto& n : r.active_joints) t.header.push_back("q_" + n + "_rad");
  for (const auto& n : r.active_joints) t.header.push_back("tau_" + n + "_Nm");
  const bool base = !r.series.empty() && (r.base_drives || r.series.front().base_x != 0 || r.series.front().base_y != 0);
  if (base) {
    for (const char* h : {"base_x_m", "base_y_m", "base_yaw_rad"}) t.header.push_back(h);
    if (r.base_drives) for (const char* h : {"v_m_s", "omega_rad_s", "wheel_torque_L_Nm", "wheel_torque_R_Nm"}) t.header.push_back(h);
  }
  for (const auto& x : r.series) {
    std::vector<Table::Cell> row{x.t, x.phase >= 0 ? r.phases[static_cast<size_t>(x.phase)].name : std::string("hold"), x.tool.x(), x.tool.y(),
                                 x.O.x(), x.O.y(), x.P.x(), x.P.y(), x.angle, x.angle_plan, x.rate};
    row.push_back(x.flat_dev >= 0 ? Table::Cell(x.flat_dev) : Table::Cell(""));
    for (double q : x.q_active) row.push_back(q);
    for (double tau : x.tau_active) row.push_back(tau);
    if (base) {
      for (double v : {x.base_x, x.base_y, x.base_yaw}) row.push_back(v);
      if (r.base_drives) for (double v : {x.v, x.omega, x.wheel_torque_L, x.wheel_torque_R}) row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string recoveryPlotSvg(const RecoveryResult& r) {
  // The paths in the plane, equal axis scales: tool (red), passive joint (blue), base (black).
  std::vector<Vector2d> pts;
  for (const auto& x : r.series) {
    pts.push_back(x.tool);
    pts.push_back(x.O);
    if (r.base_drives) pts.push_back({x.base_x, x.base_y});
  }
  pts.push_back(r.tool_target);
  pts.push_back(r.O_target);
  if (pts.empty()) pts.push_back(Vector2d::Zero());
  Vector2d lo = pts.front(), hi = pts.front();
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-3}) * 1.1;
  const Vector2d mid = (lo + hi) / 2;
  const double W = 600, H = 600, M = 60, S = (W - 2 * M) / span;
  auto X = [&](double x) { return W / 2 + (x - mid.x()) * S; };
  auto Y = [&](double y) { return H / 2 - (y - mid.y()) * S; };
  auto fix = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.2f", v); return std::string(b); };
  auto num = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.4g", v); return std::string(b); };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"640\" viewBox=\"0 0 600 640\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<rect width=\"600\" height=\"640\" fill=\"white\"/>\n";
  s += "<text x=\"300\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Recovery (" + std::string(toString(r.kind)) + ", passive " + r.passive_joint +
       "): paths in the x-y plane, " + num(span / 1.1) + " m across</text>\n";
  auto poly = [&](const std::string& color, auto get) {
    s += "<polyline fill=\"none\" stroke=\"" + color + "\" stroke-width=\"1.5\" points=\"";
    for (const auto& x : r.series) {
      Vector2d p = get(x);
      s += fix(X(p.x())) + "," + fix(Y(p.y())) + " ";
    }
    s += "\"/>\n";
  };
  if (r.base_drives) poly("black", [](const RecoverySample& x) { return Vector2d(x.base_x, x.base_y); });
  poly("#1f5fbf", [](const RecoverySample& x) { return x.O; });
  if (r.has_tool) poly("#c0392b", [](const RecoverySample& x) { return x.tool; });
  auto mark = [&](const Vector2d& p, const std::string& color) {
    s += "<circle cx=\"" + fix(X(p.x())) + "\" cy=\"" + fix(Y(p.y())) + "\" r=\"5\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"2\"/>\n";
  };
  if (r.has_tool) mark(r.tool_target, "#c0392b");
  mark(r.O_target, "#1f5fbf");
  s += "<text x=\"20\" y=\"610\" fill=\"#c0392b\">tool</text><text x=\"70\" y=\"610\" fill=\"#1f5fbf\">passive joint</text>";
  if (r.base_drives) s += "<text x=\"170\" y=\"610\">base centre</text>";
  s += "<text x=\"270\" y=\"610\">circles: targets</text>\n</svg>\n";
  return s;
}

}  // namespace hstool
