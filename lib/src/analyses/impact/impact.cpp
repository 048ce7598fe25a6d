// `hs-tool impact`: the driver over the named steps (seed 000 sec. 2.2, 3.2, 4.2-4.3; seed 001;
// ISO/TS 15066), the joint roles and the geometry at first touch. See docs/validation.md for the
// checks; impact_internal.hpp for how the files divide the work.
#include "hstool/analyses/impact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "impact_internal.hpp"

namespace hstool {

const char* toString(ImpactStrategy s) {
  switch (s) {
    case ImpactStrategy::Hybrid:
      return "hybrid";
    case ImpactStrategy::Instant:
      return "instant";
    case ImpactStrategy::Rigid:
      return "rigid";
  }
  return "?";
}

const char* toString(BaseMode m) {
  switch (m) {
    case BaseMode::Braked:
      return "braked";
    case BaseMode::Driven:
      return "driven";
    case BaseMode::Free:
      return "free";
  }
  return "?";
}

namespace impact_detail {

const char* toString(JointRole r) {
  switch (r) {
    case JointRole::Held:
      return "held";
    case JointRole::Blocked:
      return "blocked";
    case JointRole::Released:
      return "released";
    case JointRole::Passive:
      return "passive";
    case JointRole::Compliant:
      return "compliant";
  }
  return "?";
}

bool inSubtree(const RobotModel& r, int j, int k) { return r.inSubtree(j, k); }

int findHybridAtOrProximal(const RobotModel& r, int j) {
  for (int k : r.chainToBase(j))
    if (r.joints[static_cast<size_t>(k)].mode == JointMode::Hybrid) return k;
  return -1;
}

double unclippedLaw(const ContactLaw& law, double delta, double delta_dot) {
  double f = 0;
  if (law.type == ContactLawType::KelvinVoigt) {
    f = law.stiffness * delta + law.damping * delta_dot;
  } else {
    double p = std::copysign(std::pow(std::abs(delta), law.exponent), delta);
    f = law.stiffness * p * (1.0 + 1.5 * law.hc_damping * delta_dot);
  }
  if (delta > law.bottom_compression) f += law.bottom_stiffness * (delta - law.bottom_compression);
  return f;
}

double bottomedMaxStep(const ContactLaw& law, double h) {
  if (!std::isfinite(law.bottom_compression) || !(law.bottom_stiffness > 0)) return h;
  const double k_soft = law.type == ContactLawType::KelvinVoigt
                            ? law.stiffness
                            : law.exponent * law.stiffness * std::pow(law.bottom_compression, law.exponent - 1);
  return h * std::sqrt(k_soft / (k_soft + law.bottom_stiffness));
}

bool pastBottom(const ContactLaw& law, double d, double dd, bool at_kink) { return at_kink ? dd > 0 : d > law.bottom_compression; }

double lawRate(const ContactLaw& law, double d, double dd, double ddd, bool past_bottom) {
  const double hard = past_bottom ? law.bottom_stiffness * dd : 0.0;
  if (law.type == ContactLawType::KelvinVoigt) return law.stiffness * dd + law.damping * ddd + hard;
  if (d <= 0) return 0;
  double n = law.exponent, c = law.hc_damping;
  return law.stiffness * (n * std::pow(d, n - 1) * dd * (1 + 1.5 * c * dd) + std::pow(d, n) * 1.5 * c * ddd) + hard;
}

// Roles of the joints (seed 000 sec. 3.2: released joint passive, distal blocked, proximal held).
Roles jointRoles(const RobotModel& robot, const ImpactOptions& o) {
  Roles r;
  r.rel = o.strategy == ImpactStrategy::Rigid ? -1 : o.release_joint;
  if (r.rel >= 0)
    r.t_rel = o.strategy == ImpactStrategy::Instant ? 0.0 : o.detection_delay_s + robot.joints[static_cast<size_t>(r.rel)].release_time;
  const size_t nj = robot.joints.size();
  r.role.resize(nj);
  for (size_t j = 0; j < nj; ++j) {
    const Joint& J = robot.joints[j];
    if (r.rel >= 0 && static_cast<int>(j) == r.rel)
      r.role[j] = JointRole::Released;
    else if (r.rel >= 0 && inSubtree(robot, r.rel, static_cast<int>(j)))
      r.role[j] = JointRole::Blocked;
    else if (J.mode == JointMode::Passive)
      r.role[j] = JointRole::Passive;
    else if (J.mode == JointMode::Compliant)
      r.role[j] = JointRole::Compliant;
    else
      r.role[j] = JointRole::Held;
  }
  r.backdriven.assign(nj, false);
  for (size_t j = 0; j < nj; ++j) {
    const bool clutch_closed = r.role[j] == JointRole::Held || (r.role[j] == JointRole::Released && r.t_rel > 0);
    r.backdriven[j] = o.held_backdriven && clutch_closed && robot.joints[j].drive.has_value();
  }
  return r;
}

bool Roles::anyBackdriven() const { return std::find(backdriven.begin(), backdriven.end(), true) != backdriven.end(); }

// The contact point and the outward normal at first touch (robot alone), and the approach speed
// along it for the time-scale estimate (the reported approach speed comes from the locked state of
// the run). K: the Simbody probe or the model's own Kinematics.
namespace {
template <class K>
Touch touchGeometryT(const K& probe, const ImpactOptions& o) {
  Touch t;
  t.c0 = probe.pointInWorld(o.link, o.point_link);
  t.n0 = o.normal_world ? *o.normal_world : Eigen::Vector3d((probe.linkRotation(o.link) * o.normal_link).normalized());
  const Eigen::Vector3d cdot0 = probe.pointVelocityInWorld(o.link, o.point_link);
  t.approach_estimate_m_per_s = std::max((o.barrier ? 0.0 : o.human_speed_m_per_s) + cdot0.dot(t.n0), 1e-6);
  return t;
}
}  // namespace

Touch touchGeometry(const Multibody& probe, const ImpactOptions& o) { return touchGeometryT(probe, o); }
Touch touchGeometry(const Kinematics& kin, const ImpactOptions& o) { return touchGeometryT(kin, o); }

// Reduced mass mu = m_H m_e / (m_H + m_e) (ISO/TS 15066 Annex A.3; a barrier: m_e; an immovable robot:
// m_H), at touch and after the release; infinite when unbounded.
ReducedMasses reducedMasses(const ImpactOptions& o, const Mobility& mob) {
  const double m_h = o.barrier ? std::numeric_limits<double>::infinity() : o.human_mass_kg;
  auto reduced = [&](std::optional<double> me) {
    if (!me) return m_h;
    if (o.barrier) return *me;
    return m_h * *me / (m_h + *me);
  };
  const ReducedMasses mu{reduced(mob.effective_mass_at_touch_kg), reduced(mob.effective_mass_after_release_kg)};
  if (!std::isfinite(mu.after_kg))
    throw AnalysisError("the robot cannot move along the contact normal and the barrier is fixed: nothing to simulate");
  return mu;
}

namespace {

/// The result's echo of the options (what was hit, how, against which limit).
ImpactResult echoOptions(const ImpactOptions& o) {
  ImpactResult res;
  res.link = o.link;
  res.strategy = toString(o.strategy);
  res.law = toString(o.law.type);
  res.contact_distance_m = o.distance_m;
  res.cover_thickness_m = o.cover_thickness_m;
  res.force_limit_N = o.force_limit_N;
  res.force_limit_source = o.force_limit_source;
  res.contact_permitted = !o.contact_not_permitted;
  res.body_region = o.body_region;
  res.body_area = o.body_area;
  res.body_stiffness_N_per_m = o.body_stiffness_N_per_m;
  res.bottoming_compression_m = o.law.bottom_compression;
  res.bottom_stiffness_N_per_m = o.bottom_stiffness_N_per_m;
  res.bottom_stiffness_source = o.bottom_stiffness_source;
  res.contact_area_cm2 = o.contact_area_cm2;
  res.pressure_limit_N_per_cm2 = o.pressure_limit_N_per_cm2;
  return res;
}

/// The run's samples and integrator statistics into the result.
void storeRun(ContactRun& run, const ImpactOptions& o, ImpactResult& res) {
  res.series = std::move(run.series);
  res.approach_speed_m_per_s = run.approach_speed_m_per_s;
  res.integrator = run.integrator;
  res.accuracy = o.accuracy;
  res.ended_by = run.ended_by;
  res.steps = run.steps;
  res.end_time_s = run.end_time_s;
  for (auto& w : run.warnings) res.warnings.push_back(std::move(w));
}

/// Effective and reduced masses and the time scales into the result (both paths).
ContactScales massesAndScales(const ImpactOptions& o, const Touch& touch, Mobility& mob, ImpactResult& res) {
  res.effective_mass_at_touch_kg = mob.effective_mass_at_touch_kg;
  res.effective_mass_after_release_kg = mob.effective_mass_after_release_kg;
  res.drive_approach_speed_m_per_s = mob.drive_approach_speed_m_per_s;
  res.driven_into_contact = res.drive_approach_speed_m_per_s > 1e-9;
  const ReducedMasses mu = reducedMasses(o, mob);
  if (std::isfinite(mu.touch_kg)) res.reduced_mass_at_touch_kg = mu.touch_kg;
  if (std::isfinite(mu.after_kg)) res.reduced_mass_after_release_kg = mu.after_kg;
  const ContactScales cs = contactScales(o, mu.touch_kg, mu.after_kg, touch.approach_estimate_m_per_s, mob);
  res.max_step_s = cs.max_step_s;
  return cs;
}

/// The run into the result, the summary from the samples and the verdict.
void summarise(const RobotModel& robot, const ImpactOptions& o, const Roles& roles, ContactRun& run, const ContactScales& cs,
               ImpactResult& res) {
  storeRun(run, o, res);
  const double t_kink = roles.t_rel > 0 ? roles.t_rel : -1;  // the clutch opening is a kink; instant release has none
  const size_t k_first = summarisePeaks(o, run, t_kink, res);
  if (o.barrier) quasiStaticForce(run, k_first, t_kink, cs.half_period_s, res);
  verdict(o, res);
  verdictWarnings(o, res);
  jointSummary(robot, roles, run, res);
}

/// The reduced path without a Simbody system (issue 22): the geometry at touch, the reduced model and
/// the effective masses from the model's own kinematics. False (res untouched) when reducedModel
/// refuses the hit after all, for the Simbody path to decide.
bool reducedPath(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles, ImpactResult& res) {
  Kinematics kin(robot);
  kin.setState(state);
  const Touch touch = touchGeometry(kin, o);
  const ReducedModel reduced_model = reducedModel(robot, state, o, roles, kin);
  Mobility mob = reducedMobility(robot, roles, reduced_model, touch.n0);  // throws for a joint without inertia, as mobilityAtTouch
  if (!reduced_model.ok) return false;
  const ContactScales cs = massesAndScales(o, touch, mob, res);
  checkStiffness(o, mob, true);
  ContactRun run = runReduced(robot, state, o, reduced_model, roles.t_rel, cs.max_step_s, touch.n0);
  summarise(robot, o, roles, run, cs, res);
  return true;
}

}  // namespace
}  // namespace impact_detail

ImpactResult analyseImpact(const RobotModel& robot, const RobotState& state, const ImpactOptions& o) {
  using namespace impact_detail;
  ImpactResult res = echoOptions(o);
  const Roles roles = jointRoles(robot, o);
  if (roles.rel >= 0) res.released_joint = robot.joints[static_cast<size_t>(roles.rel)].name;
  res.release_time_s = roles.t_rel;
  if (o.integrator != "simbody" && reducedPathBlocker(robot, state, o, roles).empty() && reducedPath(robot, state, o, roles, res))
    return res;

  // geometry and effective masses at first touch (robot alone) from a Simbody probe
  Multibody probe(robot);
  probe.setState(state);
  const Touch touch = touchGeometry(probe, o);
  Mobility mob = mobilityAtTouch(robot, state, o, roles, probe, touch.n0);
  const ContactScales cs = massesAndScales(o, touch, mob, res);

  // the contact phase: the reduced 2-DOF integrator when the hit allows it, else Simbody
  ReducedModel reduced_model;
  if (o.integrator != "simbody") reduced_model = reducedModel(robot, state, o, roles, probe);
  if (o.integrator == "reduced" && !reduced_model.ok)
    throw InputError(o.source_file, "/impact/integrator",
                     "\"reduced\" needs at most the released joint free and a person: not with " + reduced_model.why);
  checkStiffness(o, mob, reduced_model.ok);
  ContactRun run = reduced_model.ok ? runReduced(robot, state, o, reduced_model, roles.t_rel, cs.max_step_s, touch.n0)
                                    : runSimbody(robot, state, o, roles, probe, touch, cs.max_step_s);
  summarise(robot, o, roles, run, cs, res);
  return res;
}

}  // namespace hstool
