// Internal (lib/src): what the impact analysis's files share. The driver analyseImpact (impact.cpp)
// runs the named steps in order: joint roles and the state at first touch (roles.cpp), effective and
// reduced masses and the time scales (masses.cpp), the contact phase on one of two integrators
// (reduced.cpp: a 2-DOF Dormand-Prince path; simulate.cpp: Simbody), the summary and the verdict
// (summary.cpp). Options are read in options.cpp, results written in writers.cpp.
// Seed 000 sec. 2.2 (switching logic, contact model eq. 4-5), 3.2, 4.2-4.3; seed 001; ISO/TS 15066.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/impact.hpp"
#include "hstool/model/kinematics.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool::impact_detail {

// Step budgets (docs/formats.md, "Limits"): deterministic bounds on the work of one impact run. The
// reduced path's steps cost about a microsecond, the Simbody path's tens: both stay within seconds.
constexpr long kReducedStepBudget = 2000000;
constexpr long kSimbodyStepBudget = 300000;

/// What a joint does during the hit (seed 000 sec. 3.2): the released joint goes passive, the joints
/// distal to it are blocked (braked), the others held (servoed) unless the model makes them passive
/// or compliant.
enum class JointRole { Held, Blocked, Released, Passive, Compliant };
const char* toString(JointRole r);

/// True when joint k lies in the subtree of joint j (k == j included).
bool inSubtree(const RobotModel& r, int j, int k);
/// The hybrid joint at or proximal to joint j (-1: none).
int findHybridAtOrProximal(const RobotModel& r, int j);

/// The joints' roles and the release (seed 000 sec. 2.2: the clutch opens detection_delay + the
/// joint's release_time after first touch; instant: at touch).
struct Roles {
  int rel = -1;       ///< the released joint (-1: none)
  double t_rel = -1;  ///< s, when its clutch opens (-1: never; 0: instant)
  std::vector<JointRole> role;
  /// Per joint: its drive moves with it while the clutch is closed (held_joints = backdriven, a held
  /// joint, or the released joint before its clutch opens, with a drive): the joint is not locked but
  /// carries the drive's reflected inertia and viscous friction.
  std::vector<bool> backdriven;
  bool anyBackdriven() const;
};

/// The contact point, the normal and the approach at first touch (robot alone, state as given).
struct Touch {
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();   ///< contact point on the link's core (world)
  Eigen::Vector3d n0 = Eigen::Vector3d::UnitY();  ///< outward normal (world-fixed for the run)
  double approach_estimate_m_per_s = 0;           ///< for the time scales only (>= 1e-6)
};

/// Effective masses at touch and after the release, the sustained drive and the stiffness bound.
struct Mobility {
  std::optional<double> effective_mass_at_touch_kg, effective_mass_after_release_kg;
  double drive_approach_speed_m_per_s = 0;
  double fastest_rate_per_s = 0;  ///< a lower bound of the system's fastest rate (stiffness check)
  std::string fastest_why;
};

/// The contact phase as sampled by either integrator (a sample per accepted step; the release
/// instant a step boundary).
struct ContactRun {
  ImpactSeries series;
  std::vector<double> raw;                  ///< the contact law without the no-tension clip (end of contact)
  std::vector<double> dF, dDelta;           ///< time derivatives of force and compression (peak refinement)
  std::vector<double> peak_tau, excursion;  ///< per joint, while in contact
  double approach_speed_m_per_s = 0;
  /// The impulse when the run knows it exactly (the reduced path: the contact force is the only force
  /// on the person, so its impulse is m_h (v0 - v_end), review of issue 22, finding 1); else the
  /// summary sums the samples (trapezoid).
  std::optional<double> exact_impulse_Ns;
  std::string integrator, ended_by;
  long steps = 0;
  double end_time_s = 0;
  std::vector<std::string> warnings;
};

/// The 2-DOF model of the reduced path (reduced.cpp); ok == false with the reason when the hit
/// does not allow it.
struct ReducedBody {
  double m = 0;
  Eigen::Vector3d r0 = Eigen::Vector3d::Zero();  // COM at touch (world)
  Eigen::Matrix3d I0 = Eigen::Matrix3d::Zero();  // inertia about the COM at touch (world)
  bool moving = false;                           // in the released subtree
  std::vector<int> inboard;                      // joints whose outboard set contains the body
};
struct ReducedModel {
  bool ok = false;
  std::string why;
  int rel = -1;
  Eigen::Vector3d O = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::UnitZ();  // released axis (world)
  double I = 0, damping = 0, m_sub = 0;
  bool drive_engaged = false;                    // the moving joint is backdriven until its clutch opens (issue 17)
  double I_drive = 0, c_drive = 0;               // its drive's reflected inertia and viscous friction
  Eigen::Vector3d G0 = Eigen::Vector3d::Zero();  // subtree COM at touch
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();  // contact station at touch
  bool contact_moves = false;
  double w0 = 0;
  std::vector<ReducedBody> bodies;
  std::vector<Eigen::Vector3d> p0, a0;  // joint origins and axes at touch (world)
  std::vector<bool> joint_moves;        // joint rides on the released subtree
  std::vector<int> contact_inboard;     // joints inboard of the contact link
};

/// The contact law evaluated without its no-tension clip (negative once the bodies pull apart);
/// continuous through the loss of contact, unlike the force itself (seed 000 eq. 4-5).
double unclippedLaw(const ContactLaw& law, double delta, double delta_dot);
/// dF/dt of the (unclipped) law along a trajectory with delta, delta', delta''; past_bottom: on the
/// hard-core side of the cover's bottoming kink (delta > law.bottom_compression).
double lawRate(const ContactLaw& law, double d, double dd, double ddd, bool past_bottom);
/// Which side of the bottoming kink a sample's rate belongs to: at the kink (a step boundary that
/// both integrators land on) the side the motion goes into, so that the interpolant of the next step
/// uses that side's slope; elsewhere delta > delta_b.
bool pastBottom(const ContactLaw& law, double d, double dd, bool at_kink);
/// The largest step past the bottoming kink: h scaled by the ratio of the contact periods,
/// sqrt(k / (k + k_bottom)) (k: the soft law's stiffness at the kink), so that the short hard hump is
/// sampled as densely as the soft contact (its peak loads are sampled maxima).
double bottomedMaxStep(const ContactLaw& law, double h);

/// The end of a contact: force and compression at zero for settle_time after the contact began.
struct SeparationWatch {
  bool started = false;
  double zero_since = -1;
  bool separated(double F, double d, double t, double settle) {
    if (F > 0) started = true;
    if (started && F == 0 && d <= 0) {
      if (zero_since < 0) zero_since = t;
      return t - zero_since >= settle - 1e-12;
    }
    zero_since = -1;
    return false;
  }
};

/// Reduced masses at touch and after the release (kg; infinite: unbounded, the robot does not yield).
struct ReducedMasses {
  double touch_kg = 0, after_kg = 0;
};

/// The contact's time scales: the largest integrator step (= sample spacing) and half a period of
/// the contact oscillation (the end of the transient window against a barrier).
struct ContactScales {
  double max_step_s = 0, half_period_s = 0;
};

// ---- the steps, in the driver's order (impact.cpp: roles, touch, reduced masses; masses.cpp:
// mobility, scales, stiffness check; reduced.cpp / simulate.cpp: the run; summary.cpp: the rest)
Roles jointRoles(const RobotModel& robot, const ImpactOptions& o);
/// From the Simbody probe (every path) or the model's own kinematics (the reduced path, issue 22): the same formulas.
Touch touchGeometry(const Multibody& probe, const ImpactOptions& o);
Touch touchGeometry(const Kinematics& kin, const ImpactOptions& o);
/// Effective masses m_e = (n^T J N (N^T M N)^-1 N^T J^T n)^-1 at touch and after the release (seed 000
/// sec. 4.2), the sustained drive speed along the normal and the joints' rate bound.
Mobility mobilityAtTouch(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                         const Multibody& probe, const Eigen::Vector3d& n0);
/// mobilityAtTouch on the reduced path (issue 22), without a Simbody system: at most one joint j (M.rel)
/// moves, so N (N^T M N)^-1 N^T has the one entry 1 / M_jj with M_jj = M.I (the subtree's inertia about
/// the joint's axis, the rigid mass matrix's diagonal) plus the drive's reflected inertia while it is
/// engaged, and m_e = M_jj / (n . (a x (c - O)))^2 (0 in the denominator: nullopt), the same
/// effectiveMass; the stiffness bound c / M_jj. Throws the same InputError for a joint without inertia.
Mobility reducedMobility(const RobotModel& robot, const Roles& roles, const ReducedModel& M, const Eigen::Vector3d& n0);
/// Throws when the robot cannot move along the normal against a fixed barrier.
ReducedMasses reducedMasses(const ImpactOptions& o, const Mobility& mob);
/// Kelvin-Voigt: period 2 pi sqrt(mu / k) (and 2 pi mu / c); Hunt-Crossley: 3 d_max / v with
/// d_max = ((n + 1) mu v^2 / (2 k))^(1 / (n + 1)). Adds the cover's rates to mob's stiffness bound.
ContactScales contactScales(const ImpactOptions& o, double mu_touch, double mu_after, double approach, Mobility& mob);
/// An explicit integrator needs more than duration * rate / 3 steps: refuse a run over the budget.
void checkStiffness(const ImpactOptions& o, const Mobility& mob, bool reduced);
/// Why the reduced path does not apply, from the roles, the options and the state alone (no
/// kinematics); "" when it applies (reducedModel can still refuse a joint without inertia).
std::string reducedPathBlocker(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles);
/// The 2-DOF model from the Simbody probe or from the model's own kinematics (the same formulas).
ReducedModel reducedModel(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                          const Multibody& probe);
ReducedModel reducedModel(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                          const Kinematics& kin);
ContactRun runReduced(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const ReducedModel& M, double t_rel,
                      double h, const Eigen::Vector3d& n0);
ContactRun runSimbody(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles, const Multibody& probe,
                      const Touch& touch, double h);
size_t summarisePeaks(const ImpactOptions& o, const ContactRun& run, double t_kink, ImpactResult& res);
void quasiStaticForce(const ContactRun& run, size_t k_first, double t_kink, double half_period, ImpactResult& res);
void verdict(const ImpactOptions& o, ImpactResult& res);
void verdictWarnings(const ImpactOptions& o, ImpactResult& res);
void jointSummary(const RobotModel& robot, const Roles& roles, const ContactRun& run, ImpactResult& res);

}  // namespace hstool::impact_detail
