// recovery-plan: the plan and its reference (seed 000 sec. 3.2.2). The lumped body's centre of
// percussion P = O + K t(theta) (eq. 11) is a flat output: "rotate" turns the body about a fixed P
// (P'' = 0), "translate" moves P along the body's line with the bang-bang profile of eq. 27, "stop"
// first brings a rotating body to rest.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "analyses/recovery/recovery_internal.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace recovery {
namespace {

// ---- stop --------------------------------------------------------------------------------------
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
/// a_O at tau: the free body's (stopAccel), or only the along-line part lambda t(theta) (the motion
/// of one basis function from rest, which the body's turn does not add to).
Vector2d gridAccel(const RecoveryPhase& ph, double K, bool along_line_only, double tau) {
  if (along_line_only) return stopLambda(ph, tau) * tvec(stopTheta(ph, tau).theta);
  return stopAccel(ph, K, tau);
}

constexpr int kStopGrid = 2000;  // RK4/Simpson intervals of the stop phase's O(t)

// Samples of O and O' on the stop phase's grid (integrating a_O(t), which depends on time only).
struct StopGrid {
  std::vector<Vector2d> O, Od, Odd;
};
StopGrid integrateGrid(const RecoveryPhase& ph, double K, bool along_line_only) {
  StopGrid g;
  const double h = ph.duration_s / kStopGrid;
  Vector2d O = ph.O_from, v = ph.Odot0;
  for (int k = 0; k <= kStopGrid; ++k) {
    const double t = k * h;
    g.O.push_back(O);
    g.Od.push_back(v);
    g.Odd.push_back(gridAccel(ph, K, along_line_only, t));
    if (k == kStopGrid) break;
    // RK4 of (O, v)' = (v, a(t)): with a time-only right-hand side this is Simpson's rule
    Vector2d a0 = gridAccel(ph, K, along_line_only, t), am = gridAccel(ph, K, along_line_only, t + h / 2),
             a1 = gridAccel(ph, K, along_line_only, t + h);
    Vector2d v1 = v + h / 6 * (a0 + 4 * am + a1);
    O = O + h * v + h * h / 6 * (a0 + 2 * am);
    v = v1;
  }
  return g;
}
StopGrid stopGridNoBase(const RecoveryPhase& ph) { return integrateGrid(ph, 0, true); }
StopGrid stopGrid(const RecoveryPhase& ph, double K) { return integrateGrid(ph, K, false); }

Vector2d hermite(const Vector2d& p0, const Vector2d& m0, const Vector2d& p1, const Vector2d& m1, double h, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * h * m1;
}

/// The grids of the stop phase's O(t): [0] the motion for lambda = 0 (from O0, O0'), [k + 1] the
/// motion from rest for lambda = phi_k. O(t) is linear in the coefficients: O = O_b + sum_k c_k O_k.
std::vector<StopGrid> stopBasisGrids(const RecoveryPhase& ph, double K) {
  const int nb = kStopBasis;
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
  return g;
}

/// The coefficients c of lambda that keep O near O0 (least squares over the phase, a small L2
/// penalty on lambda) subject to O'(T) = 0: the KKT system of that equality-constrained problem.
Eigen::VectorXd stopCoefficients(const std::vector<StopGrid>& g, const Vector2d& O0) {
  const int nb = kStopBasis;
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
    throw AnalysisError(
        "infeasible: the passive body turns too little during the stop phase to bring its joint to rest "
        "(its joint moves across the body's line while the body barely rotates)");
  Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(nb + 2, nb + 2);
  KKT.topLeftCorner(nb, nb) = H;
  KKT.topRightCorner(nb, 2) = A.transpose();
  KKT.bottomLeftCorner(2, nb) = A;
  Eigen::VectorXd rhs(nb + 2);
  rhs.head(nb) = -gv;
  rhs.tail(2) = -g[0].Od.back();
  Eigen::VectorXd sol = KKT.fullPivLu().solve(rhs);
  return sol.head(nb);
}

RecoveryPhase makeStop(const Vector2d& O0, const Vector2d& Od0, double theta0, double w0, double K, double T) {
  RecoveryPhase ph;
  ph.kind = RecoveryPhaseKind::Stop;
  ph.duration_s = T;
  ph.theta_from_rad = theta0;
  ph.theta_to_rad = theta0 + w0 * T / 2;
  ph.omega0 = w0;
  ph.O_from = O0;
  ph.Odot0 = Od0;
  ph.lambda = Eigen::VectorXd::Zero(kStopBasis);
  ph.lambda = stopCoefficients(stopBasisGrids(ph, K), O0);
  StopGrid full = stopGrid(ph, K);
  ph.grid_O = std::move(full.O);
  ph.grid_Od = std::move(full.Od);
  ph.grid_Odd = std::move(full.Odd);
  ph.O_to = ph.grid_O.back();
  ph.P_from = O0 + K * tvec(theta0);
  ph.P_to = ph.O_to + K * tvec(ph.theta_to_rad);
  return ph;
}

// ---- rotate and translate ------------------------------------------------------------------------
// quintic rest-to-rest sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives (in s)
void quintic(double s, double& f, double& fd, double& fdd) {
  s = std::clamp(s, 0.0, 1.0);
  f = s * s * s * (10 - 15 * s + 6 * s * s);
  fd = 30 * s * s * (1 - s) * (1 - s);
  fdd = 60 * s * (1 - s) * (1 - 2 * s);
}

void evalStop(const RecoveryPhase& ph, double K, double tau, RecoveryReference& r) {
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
}

/// rotate (and hold): P fixed, theta on the quintic; O = P - K t(theta) (eq. 11 solved for O).
void evalRotate(const RecoveryPhase& ph, double K, double tau, RecoveryReference& r) {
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
}

/// translate, eq. 27: x'' = 4 D / T^2 then -4 D / T^2 along t(theta), theta constant.
void evalTranslate(const RecoveryPhase& ph, double tau, RecoveryReference& r) {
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

RecoveryReference evalPhase(const RecoveryPhase& ph, double K, double tau, int index) {
  RecoveryReference r{};
  r.phase = index;
  if (ph.kind == RecoveryPhaseKind::Stop) {
    evalStop(ph, K, tau, r);
  } else if (ph.kind == RecoveryPhaseKind::Rotate || ph.kind == RecoveryPhaseKind::Hold) {
    evalRotate(ph, K, tau, r);
  } else {
    evalTranslate(ph, tau, r);
  }
  // eq. 11: P = O + K t(theta) and its second derivative
  r.P = r.O + K * tvec(r.theta);
  r.Pdd = r.Odd + K * r.thetadd * nvec(r.theta) - K * r.thetad * r.thetad * tvec(r.theta);
  return r;
}

// ---- the plan -------------------------------------------------------------------------------------
/// The phases appended one after the other, each from where the last ends (O, theta).
class PlanBuilder {
 public:
  PlanBuilder(const Vector2d& O, double th, double K, const RecoveryOptions& o) : O_(O), th_(th), K_(K), o_(o) {}

  void stop(const Vector2d& Od0, double w0) {
    plan_.push_back(makeStop(O_, Od0, th_, w0, K_, o_.stop_time_s));
    O_ = plan_.back().O_to;
    th_ = plan_.back().theta_to_rad;
  }
  void rotate(double to) {
    RecoveryPhase ph;
    ph.kind = RecoveryPhaseKind::Rotate;
    ph.duration_s = o_.rotate_time_s;
    ph.theta_from_rad = th_;
    ph.theta_to_rad = to;
    ph.O_from = O_;
    ph.P_from = ph.P_to = O_ + K_ * tvec(th_);
    ph.O_to = ph.P_from - K_ * tvec(to);
    plan_.push_back(ph);
    O_ = ph.O_to;
    th_ = to;
  }
  void translate(double dist, double duration_s = 0) {
    RecoveryPhase tr;
    tr.kind = RecoveryPhaseKind::Translate;
    tr.duration_s = duration_s > 0 ? duration_s : o_.translate_time_s;
    tr.theta_from_rad = tr.theta_to_rad = th_;
    tr.distance_m = dist;
    tr.O_from = O_;
    tr.O_to = O_ + dist * tvec(th_);
    tr.P_from = O_ + K_ * tvec(th_);
    tr.P_to = tr.O_to + K_ * tvec(th_);
    plan_.push_back(tr);
    O_ = tr.O_to;
  }
  /// The reference angle set to `to` without a rotate phase, P kept (a re-plan only: the closed loop
  /// turns the body by the small difference).
  void lineUpWithoutTurning(double to) {
    O_ += K_ * (tvec(th_) - tvec(to));  // P kept
    th_ = to;
  }
  const Vector2d& O() const { return O_; }
  double theta() const { return th_; }
  std::vector<RecoveryPhase>& plan() { return plan_; }

 private:
  std::vector<RecoveryPhase> plan_;
  Vector2d O_;
  double th_, K_;
  const RecoveryOptions& o_;
};

/// The turn from th to a plus the turn from a to thetaf (rad, each the short way).
double turnCost(double a, double th, double thetaf) { return std::abs(wrapPi(a - th)) + std::abs(wrapPi(thetaf - a)); }

/// Line up the body with P's travel D (either way along it, the smaller turn), translate P, so that
/// only the turn to the goal angle is left.
void lineUpAndTranslate(PlanBuilder& b, const Vector2d& D, double thetaf, double min_turn) {
  const double th = b.theta();
  const double a1 = std::atan2(D.y(), D.x()), a2 = a1 + M_PI;
  const double a = turnCost(a2, th, thetaf) < turnCost(a1, th, thetaf) - 1e-12 ? a2 : a1;
  const double dist = a == a1 ? D.norm() : -D.norm();
  const double alpha = th + wrapPi(a - th);
  if (std::abs(alpha - th) > min_turn) {
    b.rotate(alpha);
  } else if (std::abs(alpha - th) > 1e-9) {
    b.lineUpWithoutTurning(alpha);  // a re-plan: the closed loop removes the small offset during the translation
  }
  b.translate(dist);
}

}  // namespace

std::vector<RecoveryPhase> buildPlan(const Vector2d& O0, const Vector2d& Od0, double theta0, double w0, const Vector2d& Of, double thetaf,
                                     double K, const RecoveryOptions& o, const PlanTolerances& tol) {
  PlanBuilder b(O0, theta0, K, o);
  const bool moving = K * std::abs(w0) * o.stop_time_s > 1e-6 || Od0.norm() * o.stop_time_s > 1e-6;
  if (moving && std::abs(w0) >= tol.min_stop_rate_rad_s) b.stop(Od0, w0);
  const Vector2d Pf = Of + K * tvec(thetaf);
  const Vector2d D = Pf - (b.O() + K * tvec(b.theta()));
  if (o.final_approach_m > 0) {  // the closed loop's plan: the last phase a translation along the goal angle
    const double L = o.final_approach_m;
    const Vector2d tf = tvec(thetaf);
    // D = D1 t(alpha) + s L t(thetaf): of the approaches from behind (s = +1) and in front (s = -1)
    // and either way along the first line, the one with the smallest turns
    double best = 1e300, best_s = 1;
    for (double sgn : {1.0, -1.0}) {
      const Vector2d R = D - sgn * L * tf;
      const double th = b.theta();
      const double a = std::atan2(R.y(), R.x());
      const double cost =
          R.norm() < 1e-6 ? std::abs(wrapPi(thetaf - th)) : std::min(turnCost(a, th, thetaf), turnCost(a + M_PI, th, thetaf));
      if (cost < best - 1e-12) best = cost, best_s = sgn;
    }
    const Vector2d R = D - best_s * L * tf;
    if (R.norm() > 1e-6) lineUpAndTranslate(b, R, thetaf, tol.min_turn_rad);
    const double th = b.theta(), last = th + wrapPi(thetaf - th);
    if (std::abs(last - th) > tol.min_turn_rad) {
      b.rotate(last);
    } else if (std::abs(last - th) > 1e-9) {
      b.lineUpWithoutTurning(last);
    }
    b.translate(best_s * L, o.final_approach_s > 0 ? o.final_approach_s : o.translate_time_s);
  } else {
    if (D.norm() > 1e-6) lineUpAndTranslate(b, D, thetaf, tol.min_turn_rad);
    const double th = b.theta();
    const double last = th + wrapPi(thetaf - th);
    if (std::abs(last - th) > 1e-9) b.rotate(last);
  }
  std::vector<RecoveryPhase>& plan = b.plan();
  if (plan.empty()) {  // already at the goal: hold it
    b.rotate(b.theta());
    plan.back().kind = RecoveryPhaseKind::Hold;
  }
  double t = 0;
  for (auto& ph : plan) {
    ph.start_s = t;
    t += ph.duration_s;
  }
  return std::move(plan);
}

}  // namespace recovery

RecoveryReference recoveryReference(const std::vector<RecoveryPhase>& phases, double K, double t) {
  if (phases.empty()) throw AnalysisError("recoveryReference: empty plan");
  for (size_t i = 0; i < phases.size(); ++i) {
    const auto& ph = phases[i];
    if (t < ph.start_s + ph.duration_s || i + 1 == phases.size()) {
      if (t >= ph.start_s + ph.duration_s) break;
      return recovery::evalPhase(ph, K, std::max(0.0, t - ph.start_s), static_cast<int>(i));
    }
  }
  RecoveryReference r = recovery::evalPhase(phases.back(), K, phases.back().duration_s, -1);
  r.Od.setZero();
  r.Odd.setZero();
  r.Pdd.setZero();
  r.thetad = r.thetadd = 0;
  r.phase = -1;
  return r;
}

}  // namespace hstool
