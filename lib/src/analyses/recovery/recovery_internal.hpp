// Internal (lib/src/analyses/recovery): what the recovery-plan files share. The analysis (seed 000
// sec. 3.2, 4.4-4.5) is split into
//   options.cpp    the "recovery" block (read + validate)
//   reference.cpp  the plan and its reference: stop, rotate and translate primitives (eq. 11, 27)
//   recovery.cpp   the driver planRecovery: roles and case, lumped body (eq. 9-10), limits, target,
//                  the plan-only checks (eq. 17), the summary and verdict
//   simulate.cpp   the verifying simulation (eq. 18; drivers prescribed, passive joint free)
//   writers.cpp    JSON, CSV row, series CSV, plot SVG
// No Simbody here: only simulate.cpp and recovery.cpp include it.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hstool/analyses/recovery.hpp"

namespace hstool::recovery {

using Eigen::Vector2d;

// Bounds of a recovery run (docs/formats.md, "Limits"): a phase at most an hour, the output series at
// most 1e6 samples, the verifying simulation at most 5e5 integrator steps (Simulation I takes a few
// thousand).
constexpr double kMaxRecoveryPhaseS = 3600;
constexpr double kMaxRecoverySamples = 1e6;
constexpr long kRecoveryStepBudget = 500000;
constexpr double kRecoveryMaxStepS = 0.01;  // the limits are checked at every internal step, at most this far apart

// ---- planar geometry ----------------------------------------------------------------------------
inline Vector2d tvec(double th) { return {std::cos(th), std::sin(th)}; }   ///< t(theta): along the body's line O -> G
inline Vector2d nvec(double th) { return {-std::sin(th), std::cos(th)}; }  ///< n(theta): t turned by +90 deg
inline double wrapPi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}
inline double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
inline Vector2d xy(const Eigen::Vector3d& v) { return {v.x(), v.y()}; }
inline double planarAngle(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// ---- the robot's roles (recovery.cpp) ------------------------------------------------------------
struct Roles {
  std::vector<int> active;       // proximal joints that drive O (model order)
  std::vector<int> blocked;      // the passive joint's subtree
  std::vector<bool> in_subtree;  // per joint: distal to (or equal to) the passive joint
};
/// The active chain from the base to the passive joint `p` (all must be active or hybrid: seed 000
/// sec. 3.2) and the blocked subtree distal to it.
Roles findRoles(const RobotModel& robot, int p);

// ---- the plan (reference.cpp) --------------------------------------------------------------------
/// The phases from O0, O0', theta0, w0 (lumped angle theta_G) to Of, thetaf: stop (when moving),
/// rotate about P, translate P along the line (eq. 27), rotate to the goal angle; "hold" when already there.
/// What a re-plan from a measured state leaves to the closed loop (the defaults: nothing).
struct PlanTolerances {
  double min_turn_rad = 1e-9;      ///< a line-up turn smaller than this is not made (the translation goes straight for the goal)
  double min_stop_rate_rad_s = 0;  ///< a body turning slower than this gets no stop phase (the closed loop takes up O's residual speed)
};
std::vector<RecoveryPhase> buildPlan(const Vector2d& O0, const Vector2d& Od0, double theta0, double w0, const Vector2d& Of, double thetaf,
                                     double K, const RecoveryOptions& o, const PlanTolerances& tol = {});

// ---- messages (recovery.cpp) ---------------------------------------------------------------------
std::string num4(double v);  ///< a measured value in a message: 4 significant digits
/// "rotate phase (2 to 7 s)"; the settle phase for i outside the plan.
std::string phaseText(const std::vector<RecoveryPhase>& phases, int i);

// ---- the verifying simulation (simulate.cpp) -------------------------------------------------------
/// What the simulation needs from the plan: the passive joint, the point O on its parent link and
/// the lumped body's K and angle offset, O at the start.
struct PassiveFrame {
  int p = -1;                                     ///< the passive joint's index
  std::string Olink;                              ///< the passive joint's parent link
  Eigen::Vector3d Opt = Eigen::Vector3d::Zero();  ///< O on Olink (the joint origin)
  double K = 0, off = 0;                          ///< eq. 10's K; theta_G - link angle
  Vector2d O0 = Vector2d::Zero();                 ///< O at the start (world)
};
/// Seed 000 eq. 18 by simulation: the drivers prescribed (resolved-acceleration control of O), the
/// passive joint free, every other joint locked; fills res.series, the peaks, res.simulated. The
/// limits are checked at every internal integrator step; over one: AnalysisError listing them all.
/// delay_s: the robustness check's sensing delay (0 nominal).
void simulateRecovery(const RobotModel& robot, const RobotState& state, const RecoveryOptions& o, const Roles& roles, const PassiveFrame& f,
                      RecoveryResult& res, double delay_s = 0);

}  // namespace hstool::recovery
