// The linear spring-damper in closed form and its level crossings (see linear_segment.hpp).
#include "hstool/numerics/linear_segment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hstool/core/error.hpp"

namespace hstool {

namespace {
constexpr double kNone = std::numeric_limits<double>::max();
}

LinearOscillator::LinearOscillator(double m, double c, double k, double f) : m_(m), c_(c), k_(k), f_(f) {
  alpha_ = c / (2 * m);
  const double w0 = std::sqrt(k / m);
  w0sq_ = k / m;
  const double D = (alpha_ - w0) * (alpha_ + w0);  // alpha^2 - w0^2 without the cancellation near critical
  regime_ = D < 0 ? -1 : (D > 0 ? 1 : 0);
  rate_ = std::sqrt(std::abs(D));
}

void LinearOscillator::basis(double t, double& EC, double& ES) const {
  if (regime_ < 0) {
    const double E = std::exp(-alpha_ * t);
    EC = E * std::cos(rate_ * t);
    ES = E * std::sin(rate_ * t) / rate_;
  } else if (regime_ == 0) {
    EC = std::exp(-alpha_ * t);
    ES = EC * t;
  } else if (rate_ * t < 0.5) {
    const double E = std::exp(-alpha_ * t);
    EC = E * std::cosh(rate_ * t);
    ES = E * std::sinh(rate_ * t) / rate_;
  } else {  // the two modes: e^{-alpha t} cosh(b t) = (e^{l1 t} + e^{l2 t}) / 2, no overflow
    const double l1 = -w0sq_ / (alpha_ + rate_), l2 = -(alpha_ + rate_);
    const double e1 = std::exp(l1 * t), e2 = std::exp(l2 * t);
    EC = 0.5 * (e1 + e2);
    ES = 0.5 * (e1 - e2) / rate_;  // b t >= 1/2: e2 / e1 = e^{-2 b t} <= 1/e, no cancellation
  }
}

LinearOscillator::State LinearOscillator::at(const State& y0, double t) const {
  const double xe = f_ / k_, u0 = y0.x - xe;
  double EC = 0, ES = 0;
  basis(t, EC, ES);
  State y;
  y.x = xe + (u0 * EC + (y0.v + alpha_ * u0) * ES);
  y.v = y0.v * EC - (w0sq_ * u0 + alpha_ * y0.v) * ES;
  return y;
}

double LinearOscillator::homogeneousRoot(double p, double q, double t_lo) const {
  if (p == 0 && q == 0) return kNone;
  if (regime_ < 0) {  // p cos(wd t) + (q / wd) sin(wd t) = A sin(wd t + psi), psi = atan2(p wd, q)
    const double psi = std::atan2(p * rate_, q);
    double n = std::floor((rate_ * t_lo + psi) / M_PI) + 1;
    double t = (n * M_PI - psi) / rate_;
    if (!(t > t_lo)) t = ((n + 1) * M_PI - psi) / rate_;
    return t;
  }
  if (q == 0) return kNone;
  double t = kNone;
  if (regime_ == 0) {
    t = -p / q;  // p + q t = 0
  } else {
    const double z = -p * rate_ / q;  // tanh(b t) = -p b / q
    if (std::abs(z) < 1) t = std::atanh(z) / rate_;
  }
  return t > t_lo ? t : kNone;
}

double LinearOscillator::firstDownCrossing(const State& y0, double lx, double lv, double r, double t_lo, double t_hi) const {
  const double xe = f_ / k_, u0 = y0.x - xe, v0 = y0.v;
  // g(t) = e^{-alpha t} (p C + q S) - rr, and g' = e^{-alpha t} (pd C + qd S)
  auto coeffs = [&](double ax, double av, double& p, double& q) {
    p = ax * u0 + av * v0;
    q = ax * (v0 + alpha_ * u0) - av * (w0sq_ * u0 + alpha_ * v0);
  };
  double p = 0, q = 0, pd = 0, qd = 0;
  coeffs(lx, lv, p, q);
  coeffs(-lv * w0sq_, lx - 2 * alpha_ * lv, pd, qd);  // d/dt (lx u + lv v) = lx v + lv u''
  const double rr = r - lx * xe;
  auto g = [&](double t) {
    double EC = 0, ES = 0;
    basis(t, EC, ES);
    return p * EC + q * ES - rr;
  };
  double a = t_lo, ga = g(a);
  for (long it = 0; it < 100000000; ++it) {  // one pass per extremum of g: monotone between them
    const double b = std::min(homogeneousRoot(pd, qd, a), t_hi), gb = g(b);
    if (ga > 0 && gb <= 0) {  // bracketed: regula falsi (Illinois) to the last bits
      double lo = a, hi = b, glo = ga, ghi = gb;
      int side = 0;
      for (int k = 0; k < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++k) {
        double t = hi - ghi * (hi - lo) / (ghi - glo);
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        const double gt = g(t);
        if (gt == 0) return t;
        if (gt > 0) {
          lo = t, glo = gt;
          if (side == 1) ghi *= 0.5;
          side = 1;
        } else {
          hi = t, ghi = gt;
          if (side == -1) glo *= 0.5;
          side = -1;
        }
      }
      return hi;
    }
    if (b >= t_hi) return -1;
    a = b;
    ga = gb;
  }
  // never "no crossing" by exhaustion: that would drop an event (a bottoming: the unsafe side)
  throw AnalysisError("the closed-form contact segment could not bracket an event within 1e8 extrema (t in [" + fmtNum(t_lo) + ", " +
                      fmtNum(t_hi) + "] s)");
}

LinearOscillator::State ContactPiece::at(double t) const {
  LinearOscillator::State y = osc.at(y0, t - t0);
  if (t == t1 && ends == Ends::Kink) y.x = db;  // the event located on the closed form: exactly on it
  return y;
}

ContactPiece nextContactPiece(const KelvinVoigtContact& law, double t, const LinearOscillator::State& y, double t_end) {
  ContactPiece p;
  p.t0 = t;
  p.y0 = y;
  p.db = law.db;
  p.hard = law.hasKink() && (y.x > law.db || (y.x == law.db && y.v > 0));
  const double k = law.k + (p.hard ? law.kb : 0.0), f = p.hard ? law.kb * law.db : 0.0, c = law.c, m = law.m;
  p.osc = LinearOscillator(m, c, k, f);  // m delta'' + c delta' + k delta = f on this side
  const double span = t_end - t;
  double len = span;
  auto take = [&](double te, ContactPiece::Ends why) {
    if (te > 0 && te < len) len = te, p.ends = why;
  };
  // a piece that starts with no force and not at touch closing (delta == 0, delta' > 0) has already
  // ended: a rounding tie of the end of contact with the kink (review of issue 22, finding 3)
  if (k * y.x + c * y.v - f <= 0 && !(y.x == 0 && y.v > 0)) {
    p.t1 = t, p.ends = ContactPiece::Ends::ForceZero;
    return p;
  }
  // the end of contact: F = k delta + c delta' - f reaching zero from above
  take(p.osc.firstDownCrossing(y, k, c, f, 0, span), ContactPiece::Ends::ForceZero);
  if (law.hasKink()) {  // into the core: db - delta reaching zero from above; out of it: delta - db (before the end of contact)
    const double s = p.hard ? 1.0 : -1.0;
    take(p.osc.firstDownCrossing(y, s, 0, s * law.db, 0, len), ContactPiece::Ends::Kink);
  }
  p.t1 = len >= span ? t_end : t + len;
  // dF/dt = k delta' + c delta'' = -(c k / m) delta + (k - c^2 / m) delta' + c f / m
  const double tf = p.osc.firstDownCrossing(y, -c * k / m, k - c * c / m, -c * f / m, 0, len);
  const double tx = p.osc.firstDownCrossing(y, 0, 1, 0, 0, len);
  p.t_force_max = tf > 0 && tf < len ? t + tf : -1;
  p.t_compression_max = tx > 0 && tx < len ? t + tx : -1;
  return p;
}

double pieceForce(const KelvinVoigtContact& law, const ContactPiece& p, const LinearOscillator::State& y) {
  return law.k * y.x + law.c * y.v + (p.hard ? law.kb * (y.x - law.db) : 0.0);
}

}  // namespace hstool
