// The linear spring-damper m x'' + c x' + k x = f (m > 0, c >= 0, k > 0, f constant) in closed form,
// and the first instant a linear function of its state crosses a level, located on the closed form.
// Impact's reduced path uses it for the segments where the motion is exactly linear: a Kelvin-Voigt
// cover (seed 000 eq. 5) between a person on a line and a robot that does not move (held, blocked,
// or the contact point outside the released subtree), one segment per side of the cover's bottoming
// kink. Tested against closed-form special cases and DormandPrince45 in tests/unit/test_linear_segment.cpp.
//
// The solution (u = x - f / k, alpha = c / (2 m), w0^2 = k / m, D = alpha^2 - w0^2):
//   u(t) = e^{-alpha t} (u0 C(t) + (v0 + alpha u0) S(t)),  v(t) = e^{-alpha t} (v0 C(t) - (w0^2 u0 + alpha v0) S(t))
// with C'' = D C, S'' = D S, C(0) = 1, C'(0) = 0, S(0) = 0, S'(0) = 1: under-damped (D < 0)
// C = cos(wd t), S = sin(wd t) / wd, wd = sqrt(-D); critically damped (D == 0) C = 1, S = t;
// over-damped (D > 0) C = cosh(b t), S = sinh(b t) / b, b = sqrt(D). S is never formed as a difference
// of the two modes over (lambda1 - lambda2), so nearly critical damping loses nothing: sin(wd t) / wd
// and sinh(b t) / b tend to t without cancellation, and D = (alpha - w0)(alpha + w0) keeps its
// relative accuracy. For b t >= 1/2 the over-damped basis is taken from the modes' exponentials
// (e^{l1 t} +- e^{l2 t}) / 2, l1 = -w0^2 / (alpha + b), l2 = -(alpha + b), which cannot overflow.
#pragma once
#include <limits>

namespace hstool {

class LinearOscillator {
 public:
  struct State {
    double x = 0, v = 0;
  };
  LinearOscillator(double m, double c, double k, double f = 0);

  /// The exact state at time t from y0 at time 0.
  State at(const State& y0, double t) const;
  double acceleration(const State& y) const { return (f_ - c_ * y.v - k_ * y.x) / m_; }
  double equilibrium() const { return f_ / k_; }
  /// -1 under-damped, 0 critically damped (c^2 == 4 k m in floating point), 1 over-damped.
  int regime() const { return regime_; }

  /// The first t in (t_lo, t_hi] where g(t) = lx x(t) + lv v(t) - r goes from > 0 to <= 0, the state
  /// starting at y0 at t = 0; -1 when there is none. g's extrema are the roots of g' (another linear
  /// function of the state), found in closed form (atan2 / atanh of the basis' coefficients); between
  /// two of them g is monotone and the crossing is bracketed, then refined by regula falsi (Illinois)
  /// to the last bits of t (about 1e-15 relative).
  double firstDownCrossing(const State& y0, double lx, double lv, double r, double t_lo, double t_hi) const;

 private:
  void basis(double t, double& EC, double& ES) const;  // e^{-alpha t} C(t), e^{-alpha t} S(t)
  /// The first root > t_lo of p C(t) + q S(t); a huge value when there is none.
  double homogeneousRoot(double p, double q, double t_lo) const;
  double m_, c_, k_, f_;
  double alpha_ = 0, w0sq_ = 0, rate_ = 0;  // rate_: wd (under-damped) or b (over-damped)
  int regime_ = -1;
};

/// A Kelvin-Voigt cover with a hard core (seed 000 eq. 5): F = k delta + c delta' + kb (delta - db)
/// past db (a kink; kb = 0 or db = inf: none), clipped at zero tension, between a mass m and a
/// body that does not move: m delta'' = -F, a linear ODE on each side of the kink.
struct KelvinVoigtContact {
  double m = 1, k = 1, c = 0, kb = 0, db = std::numeric_limits<double>::infinity();
  bool hasKink() const { return kb > 0 && db < std::numeric_limits<double>::infinity(); }
};

/// One piece of such a contact between events, on one side of the kink: from (t0, y0) to t1, where
/// it reaches the kink, the force reaches zero while the cover opens (the end of contact: the no-
/// tension clip), or the horizon given. Interior instants of the force's maximum (dF/dt = 0 going
/// down) and of the compression's (delta' = 0 going down), absolute times, -1 when none.
struct ContactPiece {
  enum class Ends { Kink, ForceZero, Horizon };
  LinearOscillator osc{1, 0, 1};
  double t0 = 0, t1 = 0;
  LinearOscillator::State y0;
  bool hard = false;  ///< past the kink
  Ends ends = Ends::Horizon;
  double t_force_max = -1, t_compression_max = -1;
  LinearOscillator::State at(double t) const;  ///< exact; on the kink (t == t1, ends == Kink) delta = db
  double db = 0;
};

/// The piece that starts at (t, y) in contact (delta > 0, or delta == 0 closing) and lasts at most to
/// t_end. The side of the kink: past it when delta > db, or delta == db and closing.
ContactPiece nextContactPiece(const KelvinVoigtContact& law, double t, const LinearOscillator::State& y, double t_end);
/// The (unclipped) force of the law at a state, on the side of the kink the piece is on.
double pieceForce(const KelvinVoigtContact& law, const ContactPiece& p, const LinearOscillator::State& y);

}  // namespace hstool
