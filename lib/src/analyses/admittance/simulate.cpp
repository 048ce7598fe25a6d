// admittance's control loop (seed 003 sec. 3): per method, the variable admittance M_v x'' + C_v x' = F_h
// in x and y (eq. 4) with the fuzzy damping (eq. 8) and the virtual mass (eq. 6), the z support (eq.
// 24-25), the disturbance observer (eq. 14) and method IV's velocity feed-forward (eq. 21-23); the
// inverse problem solves for the force that reproduces the hand's velocity in every period.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "analyses/admittance/admittance_impl.hpp"
#include "hstool/core/error.hpp"

namespace hstool {
namespace admittance {

// z: M z'' + B z' + K (z - z_d) = F_z, exact zero-order-hold discretization
ZSupport discretizeZSupport(const AdmittanceParams& p, const std::string& who) {
  const double T = p.T_s;
  Eigen::Matrix2d Az;
  Az << 0, 1, -p.Kz_N_per_m / p.Mz_kg, -p.Bz_Ns_per_m / p.Mz_kg;
  Eigen::Matrix4d big = Eigen::Matrix4d::Zero();
  big.topLeftCorner(2, 2) = Az * T;
  big(1, 2) = T / p.Mz_kg;
  // exp of [[A T, b T], [0, 0]] gives Phi and Gamma; by scaling and squaring with a Taylor series
  // (the scaling brings the norm below 1/2: 20 terms are then exact to rounding)
  Eigen::Matrix4d E = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  {
    const double nb = big.cwiseAbs().rowwise().sum().maxCoeff();
    if (!std::isfinite(nb) || nb > 1e6)
      throw AnalysisError(who + ": the z support is too stiff for the control period (|A T| = " + fmtNum(nb) +
                          " with K_z / M_z = " + fmtNum(p.Kz_N_per_m / p.Mz_kg) + " 1/s^2, B_z / M_z = " + fmtNum(p.Bz_Ns_per_m / p.Mz_kg) +
                          " 1/s, T = " + fmtNum(T) + " s): raise z.mass_kg or lower its stiffness/damping");
    int squarings = 10;
    while (squarings < 40 && nb / std::ldexp(1.0, squarings) > 0.5) ++squarings;
    Eigen::Matrix4d X = big / std::ldexp(1.0, squarings);
    for (int k = 1; k < 20; ++k) {
      term = term * X / k;
      E += term;
    }
    for (int s = 0; s < squarings; ++s) E = E * E;
  }
  ZSupport z;
  z.Phi = E.topLeftCorner(2, 2);
  z.Gam = E.block(0, 2, 2, 1);
  if (!z.Phi.allFinite() || !z.Gam.allFinite())
    throw AnalysisError(who + ": the z support's discretization is not finite (check the z block)");
  return z;
}

ControlLoop::ControlLoop(const AdmittanceInput& in_, AdmittanceMethod m_, const AdmittanceParams& p_, const FeedForwardModel* ff_,
                         std::string who_)
    : in(in_), m(m_), p(p_), ff(ff_), who(std::move(who_)), T(p_.T_s), z(discretizeZSupport(p_, who)) {
  aobs = 1 - std::exp(-p.observer_rate_per_s * T);
  fuzzy = m != AdmittanceMethod::I;
  varmass = m == AdmittanceMethod::III || m == AdmittanceMethod::IV;
  if (in.inverse) {  // the robot starts at the hand's velocity
    vr = in.at(0);
    vd = vr.head<2>();
    ez[1] = vr.z();
  }
}

void ControlLoop::dampingAndMass(double v, double F, double& C, double& M) const {
  C = fuzzy ? p.fuzzy(v, F) : p.C0_Ns_per_m;
  M = varmass ? virtualMass(C, p) : p.beta_s * p.C0_Ns_per_m;
}

double ControlLoop::admittanceStep(double vd_, double F, double C, double M) const {
  const double vinf = F / C;
  return vinf + (vd_ - vinf) * std::exp(-C * T / M);
}

// the robot's velocity along `axis` at t + T if the force this period were Fv
double ControlLoop::nextVelocity(const Eigen::Vector3d& Fv, int axis) const {
  Eigen::Vector3d fh = Fhat + aobs * (Fv - Fhat);
  double ff_i = 0;
  if (m == AdmittanceMethod::IV) ff_i = feedForward(*ff, p, fh, gate)[axis];
  if (axis < 2) {
    double c, mm;
    dampingAndMass(vr[axis], Fv[axis], c, mm);
    return admittanceStep(vd[axis], Fv[axis], c, mm) + ff_i;
  }
  return (z.Phi * ez + z.Gam * Fv.z())[1] + ff_i;
}

// The force that makes the robot's velocity at t + T equal the hand's (Gauss-Seidel over the axes,
// bisection per axis: the feed-forward couples them through J M^-1 J^T).
Eigen::Vector3d ControlLoop::inverseForce(double t, const Eigen::Vector3d& start, double& resid) const {
  const Eigen::Vector3d target = in.at(t + T);
  Eigen::Vector3d F = start;
  for (int sweep = 0; sweep < (m == AdmittanceMethod::IV ? 30 : 1); ++sweep) {
    Eigen::Vector3d before = F;
    for (int axis = 0; axis < 3; ++axis) {
      auto g = [&](double f) {
        Eigen::Vector3d Fv = F;
        Fv[axis] = f;
        return nextVelocity(Fv, axis) - target[axis];
      };
      double lo = F[axis] - 1, hi = F[axis] + 1;
      double glo = g(lo), ghi = g(hi);
      for (int e = 0; e < 60 && glo * ghi > 0; ++e) {
        const double w = hi - lo;
        if (glo > 0) {
          lo -= w;
          glo = g(lo);
        } else {
          hi += w;
          ghi = g(hi);
        }
      }
      if (glo * ghi > 0) throw AnalysisError("admittance: no force reproduces the hand velocity at t = " + fmtNum(t) + " s");
      for (int it = 0; it < 200 && hi - lo > 1e-11 * std::max(1.0, std::abs(lo)); ++it) {
        const double mid = 0.5 * (lo + hi), gm = g(mid);
        if ((gm > 0) == (ghi > 0)) {
          hi = mid;
          ghi = gm;
        } else {
          lo = mid;
          glo = gm;
        }
      }
      F[axis] = 0.5 * (lo + hi);
    }
    if ((F - before).norm() < 1e-9) break;
  }
  resid = 0;
  for (int axis = 0; axis < 3; ++axis) resid = std::max(resid, std::abs(nextVelocity(F, axis) - target[axis]));
  return F;
}

Eigen::Vector3d ControlLoop::force(long k, long n, double t, const std::vector<Eigen::Vector3d>& past_F, double& max_residual) const {
  if (in.human) {  // the person's arm: F_h = K_h (x_h - x_r) + D_h (v_h - v_r)
    const size_t kk = std::min(static_cast<size_t>(k), in.t.size() - 1);
    Eigen::Vector3d F = in.human_stiffness * (in.position[kk] - xr) + in.human_damping * (in.value[kk] - vr);
    if (in.vertical_load_N > 0 && t >= in.vertical_load_start_s - 1e-12) F.z() -= in.vertical_load_N;  // leaning on the hand
    return F;
  }
  if (!in.inverse || k == n) return in.inverse ? (past_F.empty() ? Eigen::Vector3d::Zero() : past_F.back()) : in.at(t);
  double resid = 0;
  const Eigen::Vector3d F = inverseForce(t, past_F.empty() ? Eigen::Vector3d::Zero() : past_F.back(), resid);
  max_residual = std::max(max_residual, resid);
  return F;
}

void ControlLoop::advance(const Eigen::Vector3d& F, const Eigen::Vector2d& C, const Eigen::Vector2d& M) {
  for (int a = 0; a < 2; ++a) vd[a] = admittanceStep(vd[a], F[a], C[a], M[a]);
  ez = z.Phi * ez + z.Gam * F.z();
  Fhat_dot = p.observer_rate_per_s * (F - Fhat);  // eq. 14 with an ideal model: tau_d = J^T F_h
  Fhat += aobs * (F - Fhat);
  dvf = m == AdmittanceMethod::IV ? feedForward(*ff, p, Fhat, gate) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d vnew = Eigen::Vector3d(vd[0], vd[1], ez[1]) + dvf;
  xr += 0.5 * T * (vr + vnew);
  vr = vnew;
}

namespace {

// The checks of a method's inputs; the number of control periods n (the run has n + 1 samples).
long controlPeriods(const AdmittanceInput& in, AdmittanceMethod m, const AdmittanceParams& p, const FeedForwardModel* ff,
                    const std::string& who) {
  if (m == AdmittanceMethod::IV && !ff) throw AnalysisError("method IV needs the robot model for its feed-forward");
  if (m == AdmittanceMethod::IV && in.inverse)
    throw AnalysisError(
        "method IV with a hand-velocity input: the exact inverse is unstable (the feed-forward passes the force to the velocity "
        "within one control period, so the force that tracks the velocity exactly oscillates and grows); use a walking input "
        "(a person model) or a force profile for method IV, or --method I,II,III");
  const double T = p.T_s;
  if (!(T > 0) || !std::isfinite(T))
    throw AnalysisError(who + ": the control period must be a finite number > 0 (got " + fmtNum(T) + " s)");
  if (in.t.empty() || in.value.size() != in.t.size() || (in.human && in.position.size() != in.t.size()))
    throw AnalysisError(who + ": the input has no samples (or its columns differ in length)");
  // the limit of parseAdmittanceOptions, kept here for callers of the library (compared as a double:
  // the count can exceed every integer type)
  const double periods = in.duration() / T;
  if (!(periods <= kAdmittanceMaxPeriods * (1 + 1e-9)))  // slack: 2000 s / 0.002 s rounds above 1e6
    throw AnalysisError(who + ": the input spans " + fmtNum(periods) + " control periods, more than the " + fmtNum(kAdmittanceMaxPeriods) +
                        " allowed");
  return static_cast<long>(std::floor(periods + 1e-9));
}

// the force of a period within the accepted range (else the run ends, naming what asked for it)
void checkForce(const ControlLoop& L, const Eigen::Vector3d& F, double t) {
  if (F.allFinite() && F.norm() <= kAdmittanceMaxForce_N) return;
  const AdmittanceInput& in = L.in;
  const std::string what = in.human ? "the person's force" : in.inverse ? "the force that reproduces the hand velocity" : "the input force";
  throw AnalysisError(
      L.who + ": " + what + " reaches |F| = " + fmtNum(F.norm()) + " N at t = " + fmtNum(t) + " s, more than the " +
      fmtNum(kAdmittanceMaxForce_N) + " N the analysis accepts: " +
      (in.human     ? "the walk asks too much of the arm (speed, amplitude, wavelength), or the loop is unstable at this control period "
                      "(lower the arm stiffness/damping of the walk, the feed-forward gain, or raise the damping C)"
       : in.inverse ? "the hand velocity asks too much, or the loop is unstable at this control period"
                    : "lower the input force"));
}

// a non-finite state would vanish from the maxima (std::max drops NaN) and leave a silently wrong summary
void checkState(const ControlLoop& L, const Eigen::Vector2d& C, const Eigen::Vector2d& M, double t) {
  if (!C.allFinite() || !M.allFinite() || !(C.minCoeff() > 0) || !(M.minCoeff() > 0))
    throw AnalysisError(L.who + ": the damping or virtual mass is not a finite positive number at t = " + fmtNum(t) + " s (C = [" +
                        fmtNum(C[0]) + ", " + fmtNum(C[1]) + "] N s/m, M = [" + fmtNum(M[0]) + ", " + fmtNum(M[1]) +
                        "] kg): check the params block");
  if (!L.vr.allFinite() || !L.xr.allFinite() || !L.ez.allFinite() || !L.dvf.allFinite())
    throw AnalysisError(L.who + ": the controller's velocity is not finite at t = " + fmtNum(t) + " s (the loop diverges)");
}

// The series row of a period and the running maxima and sums of the summary.
struct Recorder {
  AdmittanceMethodResult& res;
  double sumF = 0, sumV = 0;

  explicit Recorder(AdmittanceMethodResult& r, long n) : res(r) {
    res.C_min = res.M_min = 1e300;
    res.C_max = res.M_max = -1e300;
    auto& S = res.series;
    const size_t reserve = static_cast<size_t>(n) + 1;
    S.t.reserve(reserve);
    S.F.reserve(reserve);
    S.v.reserve(reserve);
    S.dvf.reserve(reserve);
    S.C.reserve(reserve);
    S.M.reserve(reserve);
  }
  void record(const ControlLoop& L, double t, const Eigen::Vector3d& F, const Eigen::Vector2d& C, const Eigen::Vector2d& M) {
    auto& S = res.series;
    S.t.push_back(t);
    S.F.push_back(F);
    S.v.push_back(L.vr);
    S.dvf.push_back(L.dvf);
    S.C.push_back(C);
    S.M.push_back(M);
    const double fh = F.head<2>().norm(), vh = L.vr.head<2>().norm();
    res.max_force_N = std::max(res.max_force_N, fh);
    res.max_speed_m_s = std::max(res.max_speed_m_s, vh);
    sumF += fh;
    sumV += vh;
    res.C_min = std::min(res.C_min, C.minCoeff());
    res.C_max = std::max(res.C_max, C.maxCoeff());
    res.M_min = std::min(res.M_min, M.minCoeff());
    res.M_max = std::max(res.M_max, M.maxCoeff());
    res.max_z_force_N = std::max(res.max_z_force_N, std::abs(F.z()));
    res.max_z_speed_m_s = std::max(res.max_z_speed_m_s, std::abs(L.vr.z()));
    res.max_z_deflection_m = std::max(res.max_z_deflection_m, std::abs(L.ez[0]));
    res.max_feedforward_m_s = std::max(res.max_feedforward_m_s, L.dvf.norm());
  }
  void finish(const ControlLoop& L) {
    if (res.max_inverse_residual_m_s > 1e-6)
      res.warnings.push_back(std::string("method ") + toString(L.m) + ": the inverse solve misses the hand velocity by up to " +
                             fmtNum(res.max_inverse_residual_m_s) + " m/s (the feed-forward's gate switches)");
    const double N = static_cast<double>(res.series.t.size());
    res.mean_force_N = sumF / N;
    res.mean_speed_m_s = sumV / N;
    res.series.z_final = L.ez[0];
  }
};

// seed 003 eq. 47-48: the commanded tool position's horizontal part tracked by the nonholonomic platform
// (v, omega over each period, eq. 2 integrated exactly as an arc), the vertical by the arm. Per period,
// (v, omega) = (R(yaw) Jh)^-1 (x_cmd(t + T) - x_tool(t)) / T: eq. 48's velocity term plus eq. 41's
// position term with K_v = 1/T (hs-tool's assumption: ideal platform tracking, a deadbeat gain, not
// Table 2's K_v = diag(1, 1, 1)). The heading (hs-tool's treatment, not the paper's): that exact
// inverse leaves the heading free, psi' = -(u_x / d_x) sin psi for a straight tool velocity u_x, stable
// only while the tool leads the axle (u_x d_x > 0). When the period's displacement in the base frame
// points to the axle's side (the tool trails: reversing with the tool ahead, or forward with it behind),
// the platform holds its heading (omega = 0), drives the longitudinal part and the arm takes the lateral
// part (arm_offset, reported; warned above kArmLateralWarn_m).
constexpr double kArmLateralWarn_m = 0.05;
constexpr double kTrackingFail_m = 1e-3;
struct PlatformTracker {
  const PlatformSplitModel& s;
  PlatformMotion out;
  Eigen::Vector2d pb = Eigen::Vector2d::Zero();       ///< the base frame origin (world; start at 0)
  Eigen::Vector2d arm_off = Eigen::Vector2d::Zero();  ///< the arm's horizontal share (base axes)
  double yaw = 0;

  AdmittanceSeries& series;

  PlatformTracker(const PlatformSplitModel& s_, AdmittanceSeries& S) : s(s_), series(S) {
    series.base_pose.push_back(Eigen::Vector3d::Zero());
  }
  Eigen::Matrix2d rot(double a) const { return Eigen::Rotation2Dd(a).toRotationMatrix(); }
  Eigen::Vector2d tool() const { return pb + rot(yaw) * (s.tool_offset_m + arm_off); }
  /// The period ending at the controller's tool position x1 (from the start) with vertical speed vz, T long.
  void step(const Eigen::Vector3d& x1, double vz, double T) {
    const Eigen::Vector2d target = s.tool_offset_m + x1.head<2>();
    const Eigen::Vector2d need = rot(yaw).transpose() * (target - tool());  // the period's displacement, base axes
    const double dx = s.tool_offset_m.x() + arm_off.x();
    double v = 0, w = 0;
    if (need.x() * dx < 0) {  // the tool trails the axle: hold the heading, the lateral part to the arm
      v = need.x() / T;
      arm_off.y() += need.y();
      out.heading_held_s += T;
    } else {
      Eigen::Matrix2d Jh = s.Jh0;  // omega also turns the arm's share about the base origin
      Jh(0, 1) -= arm_off.y();
      Jh(1, 1) += arm_off.x();
      const Eigen::Vector2d u = (rot(yaw) * Jh).inverse() * ((target - tool()) / T);
      v = u[0];
      w = u[1];
    }
    if (std::abs(w * T) > 1e-9) {  // the unicycle's arc (eq. 2: x' = v cos yaw, y' = v sin yaw, yaw' = w)
      pb += v / w * Eigen::Vector2d(std::sin(yaw + w * T) - std::sin(yaw), std::cos(yaw) - std::cos(yaw + w * T));
    } else {
      pb += v * T * Eigen::Vector2d(std::cos(yaw + 0.5 * w * T), std::sin(yaw + 0.5 * w * T));
    }
    yaw += w * T;
    series.base_cmd.push_back(Eigen::Vector2d(v, w));
    series.base_pose.push_back(Eigen::Vector3d(pb.x(), pb.y(), yaw));
    out.distance_m += std::abs(v) * T;
    out.max_forward_speed_m_s = std::max(out.max_forward_speed_m_s, v);
    out.min_forward_speed_m_s = std::min(out.min_forward_speed_m_s, v);
    out.max_yaw_rate_rad_s = std::max(out.max_yaw_rate_rad_s, std::abs(w));
    out.max_tool_tracking_error_m = std::max(out.max_tool_tracking_error_m, (tool() - target).norm());
    out.max_arm_lateral_offset_m = std::max(out.max_arm_lateral_offset_m, arm_off.norm());
    out.max_arm_joint_speed_rad_s = std::max(out.max_arm_joint_speed_rad_s, (s.arm_per_vz * vz).cwiseAbs().maxCoeff());
    if (!pb.allFinite() || !std::isfinite(yaw)) throw AnalysisError("admittance velocity_split: the platform's motion is not finite");
  }
  PlatformMotion finish(const ControlLoop& L, std::vector<std::string>& warnings) {
    out.final_x_m = pb.x();
    out.final_y_m = pb.y();
    out.final_yaw_rad = yaw;
    out.final_z_deflection_m = L.ez[0];
    series.base_cmd.push_back(Eigen::Vector2d::Zero());
    if (!(out.max_tool_tracking_error_m <= kTrackingFail_m))
      throw AnalysisError(L.who + ": admittance velocity_split: the platform misses the commanded tool position by " +
                          fmtNum(out.max_tool_tracking_error_m) + " m (more than 1 mm)");
    if (!s.arm_warning.empty()) warnings.push_back(L.who + ": " + s.arm_warning);
    if (out.max_arm_lateral_offset_m > kArmLateralWarn_m)
      warnings.push_back(L.who + ": the arm's horizontal share reaches " + fmtNum(out.max_arm_lateral_offset_m) +
                         " m (the platform held its heading for " + fmtNum(out.heading_held_s) +
                         " s while the tool trailed its axle); the arm's reach is not checked");
    if (s.speed_limit_m_s <= 0 || s.yaw_rate_limit_rad_s <= 0)
      warnings.push_back(L.who + ": the base's limits not given (" + std::string(s.speed_limit_m_s <= 0 ? "speed" : "") +
                         (s.speed_limit_m_s <= 0 && s.yaw_rate_limit_rad_s <= 0 ? ", " : "") +
                         (s.yaw_rate_limit_rad_s <= 0 ? "yaw_rate" : "") + "): unchecked");
    const double vmax = std::max(out.max_forward_speed_m_s, -out.min_forward_speed_m_s);
    out.limit_exceeded = (s.speed_limit_m_s > 0 && vmax > s.speed_limit_m_s) ||
                         (s.yaw_rate_limit_rad_s > 0 && out.max_yaw_rate_rad_s > s.yaw_rate_limit_rad_s);
    if (s.speed_limit_m_s > 0 && vmax > s.speed_limit_m_s)
      warnings.push_back(L.who + ": the platform's speed reaches " + fmtNum(vmax) + " m/s, above the base's limit " +
                         fmtNum(s.speed_limit_m_s) + " m/s");
    if (s.yaw_rate_limit_rad_s > 0 && out.max_yaw_rate_rad_s > s.yaw_rate_limit_rad_s)
      warnings.push_back(L.who + ": the platform's yaw rate reaches " + fmtNum(out.max_yaw_rate_rad_s) + " rad/s, above the base's limit " +
                         fmtNum(s.yaw_rate_limit_rad_s) + " rad/s");
    return out;
  }
};

}  // namespace
}  // namespace admittance

AdmittanceMethodResult runAdmittance(const AdmittanceInput& in, AdmittanceMethod m, const AdmittanceParams& p, const FeedForwardModel* ff,
                                     const PlatformSplitModel* split) {
  using namespace admittance;
  AdmittanceMethodResult res;
  res.method = m;
  const std::string who = std::string("admittance method ") + toString(m);
  const long n = controlPeriods(in, m, p, ff, who);
  ControlLoop L(in, m, p, ff, who);
  Recorder rec(res, n);
  std::optional<PlatformTracker> platform;
  if (split) platform.emplace(*split, res.series);
  for (long k = 0; k <= n; ++k) {
    const double t = k * L.T;
    if (m == AdmittanceMethod::IV) L.gate = feedForwardGate(*ff, p, L.Fhat, L.Fhat_dot);  // eq. 22, from the period's start
    const Eigen::Vector3d F = L.force(k, n, t, res.series.F, res.max_inverse_residual_m_s);
    checkForce(L, F, t);
    Eigen::Vector2d C, M;
    for (int a = 0; a < 2; ++a) L.dampingAndMass(L.vr[a], F[a], C[a], M[a]);
    checkState(L, C, M, t);
    rec.record(L, t, F, C, M);
    if (k == n) break;
    L.advance(F, C, M);  // the step to t + T
    if (platform) platform->step(L.xr, L.vr.z(), L.T);
  }
  rec.finish(L);
  if (platform) res.platform = platform->finish(L, res.warnings);
  return res;
}

AdmittanceResult analyseAdmittance(const RobotModel& robot, const RobotState& state, const AdmittanceOptions& o) {
  AdmittanceResult r;
  r.robot = robot.name;
  r.input = o.input;
  r.params = o.p;
  std::optional<FeedForwardModel> ff;
  if (std::find(o.methods.begin(), o.methods.end(), AdmittanceMethod::IV) != o.methods.end()) ff = feedForwardModel(robot, state);
  std::optional<PlatformSplitModel> split;
  if (o.velocity_split) split = platformSplitModel(robot, state);
  for (auto m : o.methods) r.methods.push_back(runAdmittance(o.input, m, o.p, ff ? &*ff : nullptr, split ? &*split : nullptr));
  return r;
}

}  // namespace hstool
