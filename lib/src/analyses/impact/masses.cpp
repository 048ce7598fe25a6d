// Effective masses and time scales of `hs-tool impact` at first touch (robot alone, state as given).
// Effective mass along the normal n: m_e = (n^T J M^-1 J^T n)^-1 over the mobilities free at touch and
// after the release (seed 000 sec. 4.2; ISO/TS 15066 Annex A.3 for the reduced mass
// mu = m_H m_e / (m_H + m_e) and the energy mu v^2 / 2).
#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "impact_internal.hpp"
#include "multibody/multibody_impl.hpp"

namespace st = SimTK;

namespace hstool::impact_detail {

namespace {

/// The mobilities free at touch (passive and compliant joints, a free base, reaction wheels and the
/// released joint if the release is instant) and after the release (the released joint too).
std::pair<std::vector<int>, std::vector<int>> freeMobilities(const RobotModel& robot, const ImpactOptions& o, const Roles& roles,
                                                             const Multibody& probe) {
  std::vector<int> free_touch, free_after;
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    int u = probe.jointU(static_cast<int>(j));
    const JointRole r = roles.role[j];
    bool mobile = r == JointRole::Passive || r == JointRole::Compliant || (r == JointRole::Held && roles.backdriven[j]);
    if (mobile || (r == JointRole::Released && (roles.t_rel == 0 || roles.backdriven[j]))) free_touch.push_back(u);
    if (mobile || r == JointRole::Released) free_after.push_back(u);
  }
  if (o.base_mode == BaseMode::Free)
    for (int u : probe.baseU()) {
      free_touch.push_back(u);
      free_after.push_back(u);
    }
  for (size_t k = 0; k < probe.coordinateNames().size(); ++k) {  // reaction wheels spin freely
    for (const auto& w : robot.base.reaction_wheels)
      if (probe.coordinateNames()[k] == w.name) {
        free_touch.push_back(static_cast<int>(k));
        free_after.push_back(static_cast<int>(k));
      }
  }
  return {free_touch, free_after};
}

/// The motions that are velocity-servoed for the whole run (review of issue 14, finding 1): a driven
/// base and the held joints that move at touch. Their share of the contact point's velocity along
/// the normal is sustained whatever the contact force: when it closes the gap, nothing bounds the
/// force (a barrier, or a person who cannot give way) and no window of the run can show a bound.
double driveApproachSpeed(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                          const Multibody& probe, const Eigen::MatrixXd& J, const Eigen::Vector3d& n0) {
  const st::Vector& u = probe.impl().state.getU();
  Eigen::VectorXd ud = Eigen::VectorXd::Zero(u.size());
  if (robot.base.moving() && o.base_mode == BaseMode::Driven)
    for (int k : probe.baseU()) ud[k] = u[k];
  for (size_t j = 0; j < robot.joints.size(); ++j)
    if (roles.role[j] == JointRole::Held && !roles.backdriven[j] && state.qdot[static_cast<Eigen::Index>(j)] != 0) {
      const int k = probe.jointU(static_cast<int>(j));
      ud[k] = u[k];
    }
  return n0.dot(J * ud);
}

/// Stiffness check (issue 15): each free joint's damper c and spring k act on at most the inverse
/// inertia (N (N^T M N)^-1 N^T)_uu of its mobility, so c (M^-1)_uu and sqrt(k (M^-1)_uu) are lower
/// bounds of the system's fastest rates; an explicit integrator needs more than duration * rate / 3
/// steps (its stability limit), which is checked against the step budget (checkStiffness).
void jointRates(const RobotModel& robot, const Roles& roles, const Multibody& probe, const Eigen::MatrixXd& M,
                const std::vector<int>& free_after, Mobility& mob) {
  const Eigen::MatrixXd N = probe.allowedVelocities(free_after);
  if (N.cols() == 0) return;
  const Eigen::MatrixXd Minv = N * (N.transpose() * M * N).ldlt().solve(N.transpose());
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const int u = probe.jointU(static_cast<int>(j));
    if (std::find(free_after.begin(), free_after.end(), u) == free_after.end()) continue;
    const Joint& J = robot.joints[j];
    const double inv = Minv(u, u);
    const double c = J.damping + (roles.backdriven[j] && J.drive ? J.drive->viscous : 0.0);
    if (c > 0 && c * inv > mob.fastest_rate_per_s)
      mob.fastest_rate_per_s = c * inv, mob.fastest_why = "joint '" + J.name + "''s damping " + fmtNum(c);
    if (roles.role[j] == JointRole::Compliant && std::sqrt(J.stiffness * inv) > mob.fastest_rate_per_s)
      mob.fastest_rate_per_s = std::sqrt(J.stiffness * inv), mob.fastest_why = "joint '" + J.name + "''s stiffness " + fmtNum(J.stiffness);
  }
}

}  // namespace

Mobility mobilityAtTouch(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                         const Multibody& probe, const Eigen::Vector3d& n0) {
  Mobility mob;
  // Drive inertia (issue 17): on M's diagonal for the backdriven joints, the released joint's only
  // until its clutch opens; a locked joint's drive does not move, a released or passive one has none.
  std::vector<bool> engaged_after = roles.backdriven;
  if (roles.rel >= 0) engaged_after[static_cast<size_t>(roles.rel)] = false;
  const Eigen::MatrixXd M_touch = probe.massMatrix(roles.backdriven), M_after = probe.massMatrix(engaged_after);
  Eigen::MatrixXd J = probe.stationJacobian(o.link, o.point_link);
  const auto [free_touch, free_after] = freeMobilities(robot, o, roles, probe);
  // A free joint whose outboard links have no inertia about it makes the dynamics singular.
  probe.requireInertiaAboutFreeJoints(free_after, "free in this impact");
  // allowedVelocities applies a diff-drive base's no-slip constraint when the base is free
  mob.effective_mass_at_touch_kg = effectiveMass(M_touch, J, n0, probe.allowedVelocities(free_touch));
  mob.effective_mass_after_release_kg = effectiveMass(M_after, J, n0, probe.allowedVelocities(free_after));
  mob.drive_approach_speed_m_per_s = driveApproachSpeed(robot, state, o, roles, probe, J, n0);
  jointRates(robot, roles, probe, M_after, free_after, mob);
  return mob;
}

Mobility reducedMobility(const RobotModel& robot, const Roles& roles, const ReducedModel& M, const Eigen::Vector3d& n0) {
  Mobility mob;
  if (M.rel < 0) return mob;  // nothing moves: no effective mass, no drive, no rates (the blocker: nothing moves at touch)
  const size_t j = static_cast<size_t>(M.rel);
  const Joint& J = robot.joints[j];
  const JointRole role = roles.role[j];
  const bool backdriven = roles.backdriven[j];
  // as freeMobilities: free after the release always (released, or a backdriven held joint); at touch
  // when backdriven or released instantly
  const bool free_touch = backdriven || (role == JointRole::Released && roles.t_rel == 0);
  if (!(M.I > 1e-12)) throwNoInertiaAbout(robot, j, "free in this impact");
  const double B = J.drive ? J.drive->reflected_inertia : 0.0;
  const double M_touch = M.I + (backdriven ? B : 0.0);
  const double M_after = M.I + (backdriven && M.rel != roles.rel ? B : 0.0);  // the released joint's clutch opens
  const double Jn = M.contact_moves ? n0.dot(M.a.cross(M.c0 - M.O)) : 0.0;    // n^T J N: the one column
  auto effective = [&](double Mjj) -> std::optional<double> {
    const double inv = Jn * Jn / Mjj;  // effectiveMassFromMobility's test
    if (!(inv > 1e-12)) return std::nullopt;
    return 1.0 / inv;
  };
  if (free_touch) mob.effective_mass_at_touch_kg = effective(M_touch);
  mob.effective_mass_after_release_kg = effective(M_after);
  // no driven base and no held joint moving at touch on the reduced path: nothing is driven into the contact
  mob.drive_approach_speed_m_per_s = 0.0;
  const double c = J.damping + (backdriven && J.drive ? J.drive->viscous : 0.0);  // jointRates (a compliant joint is not here)
  const double inv = 1.0 / M_after;                                               // (N (N^T M N)^-1 N^T)_jj
  if (c > 0 && c * inv > mob.fastest_rate_per_s)
    mob.fastest_rate_per_s = c * inv, mob.fastest_why = "joint '" + J.name + "''s damping " + fmtNum(c);
  return mob;
}

ContactScales contactScales(const ImpactOptions& o, double mu_touch, double mu_after, double approach, Mobility& mob) {
  ContactScales cs;
  // ---- largest step (= sample spacing) from the contact time scales
  double h = o.max_step_s;
  if (h <= 0) {
    double mu = std::min(mu_touch, mu_after);
    double tc;
    if (o.law.type == ContactLawType::KelvinVoigt) {
      tc = 2 * M_PI * std::sqrt(mu / o.law.stiffness);
      if (o.law.damping > 0) tc = std::min(tc, 2 * M_PI * mu / o.law.damping);
    } else {
      double n = o.law.exponent;
      double dmax = std::pow((n + 1) * mu * approach * approach / (2 * o.law.stiffness), 1 / (n + 1));
      tc = 3 * dmax / approach;
    }
    h = std::clamp(tc / 20, 1e-6, 1e-2);
  }
  cs.max_step_s = h;
  // Half a period of the contact oscillation (the quasi-static window): pi sqrt(mu / k) for the
  // linear law (undamped: shorter than the damped one, so more of the force counts as quasi-static);
  // for Hunt-Crossley the duration of a free Hertz-type impact, about 3 d_max / v.
  {
    const double mu = std::min(mu_touch, mu_after);
    if (o.law.type == ContactLawType::KelvinVoigt) {
      cs.half_period_s = M_PI * std::sqrt(mu / o.law.stiffness);
    } else {
      const double n = o.law.exponent;
      const double dmax = std::pow((n + 1) * mu * approach * approach / (2 * o.law.stiffness), 1 / (n + 1));
      cs.half_period_s = 3 * dmax / approach;
    }
  }
  if (o.law.type == ContactLawType::KelvinVoigt) {
    const double mu = std::min(mu_touch, mu_after);
    for (double r : {std::sqrt(o.law.stiffness / mu), o.law.damping / mu})
      if (r > mob.fastest_rate_per_s) mob.fastest_rate_per_s = r, mob.fastest_why = "the cover's stiffness and damping";
  }
  return cs;
}

void checkStiffness(const ImpactOptions& o, const Mobility& mob, bool reduced) {
  const long budget = reduced ? kReducedStepBudget : kSimbodyStepBudget;
  const double need = o.duration_s * mob.fastest_rate_per_s / 3;  // an explicit method's stability limit |h lambda| < ~3
  if (need > static_cast<double>(budget))
    throw AnalysisError("the hit is too stiff to simulate: " + mob.fastest_why + " gives time constants of " +
                        fmtNum(1 / mob.fastest_rate_per_s) + " s, so the " + fmtNum(o.duration_s) + " s run needs more than " +
                        fmtNum(std::ceil(need)) + " integrator steps (budget " + fmtNum(static_cast<double>(budget)) +
                        "); lower it, or model the joint as held");
}

}  // namespace hstool::impact_detail
