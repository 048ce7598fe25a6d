// The Simbody path of `hs-tool impact`: robot + person (a slider along the normal) + the cover's
// contact law (seed 000 eq. 4-5) + joint springs and dampers; the joints locked as their roles say
// and the clutch opened at the release instant (seed 000 sec. 2.2, 4.2-4.3; seed 001 for a moving
// base into a barrier).
#include <Simbody.h>

#include <algorithm>
#include <cmath>

#include "hstool/core/error.hpp"
#include "impact_internal.hpp"
#include "multibody/multibody_impl.hpp"

namespace st = SimTK;

namespace hstool::impact_detail {

namespace {

/// Compression and its rate: delta = thickness - (h - c) . n0 with c the link point, h the
/// other party's surface point, n0 the outward normal at first touch (world-fixed).
struct ContactGeometry {
  st::MobilizedBody link;
  st::Vec3 station;
  st::MobilizedBody human;  // invalid handle for a barrier
  bool barrier = false;
  st::Vec3 n0, h0, c0;  // h0 = c0 + thickness n0: the person touches the cover at t = 0
  double thickness = 0;
  void eval(const st::State& s, double& delta, double& delta_dot) const {
    st::Vec3 c = link.findStationLocationInGround(s, station);
    st::Vec3 cd = link.findStationVelocityInGround(s, station);
    st::Vec3 h = barrier ? h0 : human.getBodyOriginLocation(s);
    st::Vec3 hd = barrier ? st::Vec3(0) : human.getBodyOriginVelocity(s);
    // thickness - (h - c) . n0, written so that it is exactly 0 at first touch (no rounding residue)
    delta = st::dot(c - c0, n0) - st::dot(h - h0, n0);
    delta_dot = -st::dot(hd - cd, n0);
  }
  /// delta alone (needs positions only: the bottoming witness is evaluated at Stage::Position).
  void evalPosition(const st::State& s, double& delta) const {
    st::Vec3 c = link.findStationLocationInGround(s, station);
    st::Vec3 h = barrier ? h0 : human.getBodyOriginLocation(s);
    delta = st::dot(c - c0, n0) - st::dot(h - h0, n0);
  }
  /// d^2 delta / dt^2 (needs the state realized through accelerations).
  double deltaDdot(const st::State& s) const {
    st::Vec3 ca = link.findStationAccelerationInGround(s, station);
    st::Vec3 ha = barrier ? st::Vec3(0) : human.getBodyOriginAcceleration(s);
    return -st::dot(ha - ca, n0);
  }
};

/// The backdriven joints' drives (issue 17), per joint (invalid handles where none): the rotor's
/// coupler (its reflected inertia on the joint) and the drive's viscous damper, both disabled when the
/// joint's clutch opens.
struct DriveElements {
  std::vector<st::Constraint> rotor;
  std::vector<st::MobilizedBody> rotor_body;
  std::vector<st::Force> viscous;
  std::vector<st::Force> gravity;  ///< the servo's gravity hold while the clutch is closed (gravity_compensation)
  std::vector<double> inertia;     ///< B of the rotor, 0 where none
  /// Joint j's drive still acts on it (its clutch is closed).
  bool connected(const st::State& s, size_t j) const {
    if (!rotor[j].isEmptyHandle()) return !rotor[j].isDisabled(s);
    if (!viscous[j].isEmptyHandle()) return !viscous[j].isDisabled(s);
    if (!gravity[j].isEmptyHandle()) return !gravity[j].isDisabled(s);
    return true;  // a drive with neither inertia nor friction: nothing to disconnect
  }
  /// Opens joint j's clutch: the rotor and the drive's friction no longer act on the joint.
  void disconnect(st::State& s, size_t j) const {
    if (!rotor[j].isEmptyHandle()) rotor[j].disable(s);
    if (!viscous[j].isEmptyHandle()) viscous[j].disable(s);
    if (!gravity[j].isEmptyHandle()) gravity[j].disable(s);
  }
  /// The gravity hold acts on joint j now.
  bool holdsGravity(const st::State& s, size_t j) const { return !gravity[j].isEmptyHandle() && !gravity[j].isDisabled(s); }
};

/// Adds the backdriven joints' rotors and viscous dampers (Roles::backdriven).
DriveElements addDrives(MultibodyImpl& m, const RobotModel& robot, const Roles& roles) {
  DriveElements d;
  const size_t nj = robot.joints.size();
  d.rotor.resize(nj);
  d.rotor_body.resize(nj);
  d.viscous.resize(nj);
  d.gravity.resize(nj);
  d.inertia.assign(nj, 0.0);
  for (size_t j = 0; j < nj; ++j) {
    if (!roles.backdriven[j]) continue;
    const Drive& D = *robot.joints[j].drive;
    if (D.reflected_inertia > 0) {
      d.rotor[j] = m.addDriveRotor(j, d.rotor_body[j]);
      d.inertia[j] = D.reflected_inertia;
    }
    if (D.viscous > 0) d.viscous[j] = st::Force::MobilityLinearDamper(m.forces, m.joints[j], st::MobilizerUIndex(0), D.viscous);
  }
  return d;
}

class ContactForceImpl : public st::Force::Custom::Implementation {
 public:
  ContactForceImpl(ContactGeometry g, ContactLaw law, st::Vec3 person_weight)
      : g_(std::move(g)), law_(law), person_weight_(person_weight) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>& bodyForces, st::Vector_<st::Vec3>&, st::Vector&) const override {
    // The person walks on at their speed: the floor carries their weight, so the robot's gravity
    // field must not pull them along the slider (cancel it).
    if (!g_.barrier) g_.human.applyForceToBodyPoint(s, st::Vec3(0), -person_weight_, bodyForces);
    double d, dd;
    g_.eval(s, d, dd);
    double F = contactForce(law_, d, dd);
    if (F == 0) return;
    g_.link.applyForceToBodyPoint(s, g_.station, -F * g_.n0, bodyForces);
    if (!g_.barrier) g_.human.applyForceToBodyPoint(s, st::Vec3(0), F * g_.n0, bodyForces);
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }

 private:
  ContactGeometry g_;
  ContactLaw law_;
  st::Vec3 person_weight_;
};

/// The cover's bottoming kink delta = law.bottom_compression as a witness: the integrator localizes
/// its crossing (either way) and returns there, so that no step crosses it (the kink is a step
/// boundary, like the release instant). Its handler does nothing: the law itself changes branch.
class BottomingWitness : public st::TriggeredEventHandler {
 public:
  BottomingWitness(ContactGeometry g, double delta_b) : st::TriggeredEventHandler(st::Stage::Position), g_(std::move(g)), db_(delta_b) {
    getTriggerInfo().setTriggerOnRisingSignTransition(true);
    getTriggerInfo().setTriggerOnFallingSignTransition(true);
    getTriggerInfo().setRequiredLocalizationTimeWindow(1e-3);  // x accuracy x the time scale
  }
  st::Real getValue(const st::State& s) const override {
    double d = 0;
    g_.evalPosition(s, d);
    return d - db_;
  }
  void handleEvent(st::State&, st::Real, bool&) const override {}

 private:
  ContactGeometry g_;
  double db_;
};

/// Ideal gravity feed-forward of compliant joints: tau_j = g_j(q) for the listed mobilities, so a
/// compliant servo holds its set-point against gravity and only its spring acts on deviations.
class GravityCompensationImpl : public st::Force::Custom::Implementation {
 public:
  GravityCompensationImpl(const st::SimbodyMatterSubsystem& matter, st::Vec3 g, std::vector<int> us)
      : matter_(matter), g_(g), us_(std::move(us)) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>&, st::Vector_<st::Vec3>&, st::Vector& mobilityForces) const override {
    gravityBodyForces(matter_, s, g_, F_);  // buffers reused: this runs at every realization
    matter_.multiplyBySystemJacobianTranspose(s, F_, gen_);
    for (int u : us_) mobilityForces[u] -= gen_[u];  // cancel gravity's generalized force
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return true; }

 private:
  const st::SimbodyMatterSubsystem& matter_;
  st::Vec3 g_;
  std::vector<int> us_;
  // scratch of calcForce (Simbody evaluates a system's forces serially: Custom forces are not
  // parallelized unless they ask to be)
  mutable st::Vector_<st::SpatialVec> F_;
  mutable st::Vector gen_;
};

/// The contact geometry of the run: the person touches the cover at t = 0 (h0 = c0 + thickness n0).
ContactGeometry contactGeometry(const ImpactOptions& o, const Touch& touch) {
  ContactGeometry geo;
  geo.station = toSim(o.point_link);
  geo.n0 = toSim(touch.n0);
  geo.h0 = toSim(Eigen::Vector3d(touch.c0 + o.cover_thickness_m * touch.n0));
  geo.c0 = toSim(touch.c0);
  geo.thickness = o.cover_thickness_m;
  geo.barrier = o.barrier;
  return geo;
}

/// The simulation system's extension of the robot: joint springs and dampers by role, the
/// backdriven joints' drives, a free
/// diff-drive base's no-slip constraint, the person's slider, the contact force and the compliant
/// joints' gravity compensation. Sets geo.link and geo.human.
void addImpactElements(MultibodyImpl& m, const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                       const Multibody& probe, bool sim_noslip, const Eigen::Vector3d& n0, ContactGeometry& geo, DriveElements& drives) {
  const std::vector<JointRole>& role = roles.role;
  const size_t nj = robot.joints.size();
  drives = addDrives(m, robot, roles);
  for (size_t j = 0; j < nj; ++j) {
    const Joint& J = robot.joints[j];
    if (role[j] == JointRole::Compliant)
      st::Force::MobilityLinearSpring(m.forces, m.joints[j], st::MobilizerUIndex(0), J.stiffness, state.q[static_cast<Eigen::Index>(j)]);
    const bool moves =
        role[j] == JointRole::Compliant || role[j] == JointRole::Passive || role[j] == JointRole::Released || roles.backdriven[j];
    if (J.damping > 0 && moves) st::Force::MobilityLinearDamper(m.forces, m.joints[j], st::MobilizerUIndex(0), J.damping);
  }
  // a free diff-drive base rolls on its wheels: forward and in yaw, never along its axle
  if (o.base_mode == BaseMode::Free && sim_noslip) m.addBaseNoSlipConstraint();
  geo.link = m.body(o.link);
  if (!o.barrier) {
    st::Body::Rigid body(st::MassProperties(o.human_mass_kg, st::Vec3(0), st::Inertia(0)));
    st::Transform X_GF(st::Rotation(st::UnitVec3(toSim(Eigen::Vector3d(-n0))), st::XAxis), geo.h0);
    geo.human = st::MobilizedBody::Slider(m.matter.updGround(), X_GF, body, st::Transform());
  }
  st::Force::Custom(m.forces, new ContactForceImpl(geo, o.law, toSim(Eigen::Vector3d(o.human_mass_kg * robot.gravity))));
  if (std::isfinite(o.law.bottom_compression)) m.system.addEventHandler(new BottomingWitness(geo, o.law.bottom_compression));
  if (o.gravity_compensation && robot.gravity.norm() > 0)  // a backdriven joint's servo holds gravity until its clutch opens
    for (size_t j = 0; j < nj; ++j)
      if (roles.backdriven[j])
        drives.gravity[j] =
            st::Force::Custom(m.forces, new GravityCompensationImpl(m.matter, toSim(robot.gravity), {probe.jointU(static_cast<int>(j))}));
  if (o.gravity_compensation && robot.gravity.norm() > 0) {
    std::vector<int> us;
    for (size_t j = 0; j < nj; ++j)
      if (role[j] == JointRole::Compliant) us.push_back(probe.jointU(static_cast<int>(j)));
    if (!us.empty()) st::Force::Custom(m.forces, new GravityCompensationImpl(m.matter, toSim(robot.gravity), us));
  }
}

/// The initial state: the person at their speed, held joints (and the released one until its clutch
/// opens) servoed, at velocity level when the scenario gives them a rate; blocked joints braked (their
/// rate stops at touch, with a warning); a braked base locked, a driven one at its velocity.
void lockByRoles(MultibodyImpl& m, const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                 const ContactGeometry& geo, const DriveElements& drives, ContactRun& run) {
  st::State& s0 = m.state;
  if (!o.barrier) {
    geo.human.setOneQ(s0, 0, 0.0);
    geo.human.setOneU(s0, 0, o.human_speed_m_per_s);
  }
  const auto& role = roles.role;
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    bool lock = role[j] == JointRole::Held || role[j] == JointRole::Blocked || (role[j] == JointRole::Released && roles.t_rel > 0);
    if (roles.backdriven[j]) {  // free, with its drive: the rotor starts where the joint is, at its rate
      if (!drives.rotor[j].isEmptyHandle()) {
        drives.rotor_body[j].setOneQ(s0, 0, m.joints[j].getOneQ(s0, 0));
        drives.rotor_body[j].setOneU(s0, 0, m.joints[j].getOneU(s0, 0));
      }
      continue;
    }
    if (!lock) continue;
    const double qd = state.qdot[static_cast<Eigen::Index>(j)];
    bool moving = (role[j] == JointRole::Held || role[j] == JointRole::Released) && qd != 0;
    if (role[j] == JointRole::Blocked && qd != 0)
      run.warnings.push_back("joint '" + robot.joints[j].name + "' is blocked at touch: its rate " + fmtNum(qd) + " is stopped");
    m.joints[j].lock(s0, moving ? st::Motion::Velocity : st::Motion::Position);
  }
  if (robot.base.moving()) {
    if (o.base_mode == BaseMode::Braked)
      m.baseBody.lock(s0, st::Motion::Position);
    else if (o.base_mode == BaseMode::Driven)
      m.baseBody.lock(s0, st::Motion::Velocity);
  }
  m.system.realize(s0, st::Stage::Acceleration);
  double d0, dd0;
  geo.eval(s0, d0, dd0);  // the approach speed the simulation starts with (after the locks)
  if (!(dd0 > 1e-12))
    throw AnalysisError("the contact point on '" + o.link + "' is not approaching the " + (o.barrier ? "barrier" : "person") +
                        " (relative normal speed " + fmtNum(dd0) + " m/s once the joints are held as their roles say)");
  run.approach_speed_m_per_s = dd0;
}

/// Records one sample of the Simbody run (one row per instant): the force, the compression, the
/// law's rates, the joints' angles and rates and, while in contact, their peak loads (a locked
/// joint's load is its motion force; a free one's its spring and damper).
class SimbodySampler {
 public:
  SimbodySampler(MultibodyImpl& m, const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles,
                 const ContactGeometry& geo, const DriveElements& drives, ContactRun& run)
      : m_(m), robot_(robot), state_(state), o_(o), roles_(roles), role_(roles.role), geo_(geo), drives_(drives), run_(run) {}
  void operator()(const st::State& sIn, bool at_kink = false) {
    if (!run_.series.t.empty() && sIn.getTime() == run_.series.t.back()) return;  // one row per instant
    const st::State* sp = &sIn;
    if (sIn.getSystemStage() < st::Stage::Acceleration) {  // motion forces need accelerations
      scratch_ = sIn;
      m_.system.realize(scratch_, st::Stage::Acceleration);
      sp = &scratch_;
    }
    const st::State& s = *sp;
    double d, dd;
    geo_.eval(s, d, dd);
    double F = contactForce(o_.law, d, dd);
    run_.raw.push_back(F > 0 ? F : unclippedLaw(o_.law, d, dd));
    run_.dF.push_back(lawRate(o_.law, d, dd, geo_.deltaDdot(s), pastBottom(o_.law, d, dd, at_kink)));
    run_.dDelta.push_back(dd);
    m_.matter.findMotionForces(s, mf_);
    const size_t nj = robot_.joints.size();
    std::vector<double> q(nj), qd(nj);
    for (size_t j = 0; j < nj; ++j) {
      q[j] = m_.joints[j].getOneQ(s, 0);
      qd[j] = m_.joints[j].getOneU(s, 0);
      const Joint& J = robot_.joints[j];
      double tau = 0;
      if (m_.joints[j].isLocked(s))
        tau = mf_[m_.joints[j].getFirstUIndex(s)];
      else if (roles_.backdriven[j] && drives_.connected(s, j))  // the drive's reaction and the servo's gravity hold
        tau = drives_.inertia[j] * m_.joints[j].getOneUDot(s, 0) + (J.damping + J.drive->viscous) * qd[j] + gravityHold(s, j);
      else if (role_[j] == JointRole::Compliant)
        tau = J.stiffness * (q[j] - state_.q[static_cast<Eigen::Index>(j)]) + J.damping * qd[j];
      else
        tau = J.damping * qd[j];
      if (F > 0) {  // the impact's loads: while in contact (after separation gravity alone acts)
        run_.peak_tau[j] = std::max(run_.peak_tau[j], std::abs(tau));
        run_.excursion[j] = std::max(run_.excursion[j], std::abs(q[j] - state_.q[static_cast<Eigen::Index>(j)]));
      }
    }
    run_.series.t.push_back(s.getTime());
    run_.series.force.push_back(F);
    run_.series.compression.push_back(d);
    run_.series.q.push_back(std::move(q));
    run_.series.qdot.push_back(std::move(qd));
  }

 private:
  MultibodyImpl& m_;
  const RobotModel& robot_;
  const RobotState& state_;
  const ImpactOptions& o_;
  const Roles& roles_;
  const std::vector<JointRole>& role_;
  const ContactGeometry& geo_;
  const DriveElements& drives_;
  /// The servo's gravity hold on backdriven joint j (the gravity generalized force it cancels).
  double gravityHold(const st::State& s, size_t j) const {
    if (!drives_.holdsGravity(s, j)) return 0;
    st::Vector gen;
    m_.matter.multiplyBySystemJacobianTranspose(s, gravityBodyForces(m_.matter, s, toSim(robot_.gravity)), gen);
    return gen[m_.joints[j].getFirstUIndex(s)];
  }
  ContactRun& run_;
  st::Vector mf_;
  st::State scratch_;
};

/// Integrates from the first sample to separation (settle_time of zero force) or `duration`; a
/// sample at every internal step of the integrator (at most h apart) and at the release instant,
/// which is a scheduled event so that no step crosses it. Returns the end time.
double integrateSimbody(MultibodyImpl& m, st::RungeKuttaMersonIntegrator& integ, const ImpactOptions& o, const Roles& roles,
                        const DriveElements& drives, const ContactGeometry& geo, double h, SimbodySampler& sample, SeparationWatch& sep,
                        ContactRun& run) {
  const double h_hard = bottomedMaxStep(o.law, h);
  bool released = roles.t_rel == 0;  // instant: never locked
  double t = 0;
  while (t < o.duration_s - 1e-15) {
    const bool release_pending = !released && roles.t_rel > 0;
    st::Integrator::SuccessfulStepStatus status = release_pending ? integ.stepTo(o.duration_s, roles.t_rel) : integ.stepTo(o.duration_s);
    if (status == st::Integrator::EndOfSimulation) break;
    t = integ.getTime();
    if (run.steps + integ.getNumStepsTaken() > kSimbodyStepBudget)
      throw AnalysisError("more than " + fmtNum(static_cast<double>(kSimbodyStepBudget)) + " integrator steps before t = " + fmtNum(t) +
                          " s (a stiff or fast system): shorten duration or raise max_step");
    if (release_pending && status == st::Integrator::ReachedScheduledEvent) {
      sample(integ.getState());  // the held state at t_rel: the force and the held torques peak here
      st::State s = integ.getState();
      run.steps += integ.getNumStepsTaken();
      const size_t rel = static_cast<size_t>(roles.rel);
      if (roles.backdriven[rel])
        drives.disconnect(s, rel);  // the clutch opens: the link leaves its rotor and gearbox behind
      else
        m.joints[rel].unlock(s);  // the clutch opens: joint i goes passive
      integ.initialize(s);
      released = true;
    } else if (status == st::Integrator::ReachedEventTrigger) {
      // the cover's bottoming kink (the only witness): the state just before it, then on from the
      // state just past it (the event window is accuracy x 1e-3 of the time scale wide)
      sample(integ.getState(), true);
      st::State s = integ.getAdvancedState();
      run.steps += integ.getNumStepsTaken();
      double d = 0;
      m.system.realize(s, st::Stage::Position);
      geo.evalPosition(s, d);
      integ.setMaximumStepSize(d > o.law.bottom_compression ? h_hard : h);  // the hard hump sampled as densely
      integ.initialize(s);
    } else {
      sample(integ.getState());
    }
    if (sep.separated(run.series.force.back(), run.series.compression.back(), t, o.settle_time_s)) {
      run.ended_by = "separation";
      break;
    }
  }
  return t;
}

}  // namespace

ContactRun runSimbody(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const Roles& roles, const Multibody& probe,
                      const Touch& touch, double h) {
  ContactRun run;
  run.peak_tau.assign(robot.joints.size(), 0.0);
  run.excursion.assign(robot.joints.size(), 0.0);
  ContactGeometry geo = contactGeometry(o, touch);
  const bool sim_noslip = probe.baseHasNoSlip();
  DriveElements drives;
  Multibody sim(robot, [&](MultibodyImpl& m) { addImpactElements(m, robot, state, o, roles, probe, sim_noslip, touch.n0, geo, drives); });
  MultibodyImpl& m = sim.impl();
  sim.setState(state);
  lockByRoles(m, robot, state, o, roles, geo, drives, run);
  st::RungeKuttaMersonIntegrator integ(m.system);
  integ.setAccuracy(o.accuracy);
  integ.setMaximumStepSize(h);
  integ.setReturnEveryInternalStep(true);
  integ.initialize(m.state);
  run.integrator = "RungeKuttaMerson";
  SimbodySampler sample(m, robot, state, o, roles, geo, drives, run);
  sample(integ.getState());
  SeparationWatch sep;
  sep.started = run.series.force.back() > 0;
  run.ended_by = "duration";
  try {
    run.end_time_s = integrateSimbody(m, integ, o, roles, drives, geo, h, sample, sep, run);
  } catch (const AnalysisError&) {
    throw;
  } catch (const std::exception& e) {
    throw AnalysisError("the integrator failed at t = " + fmtNum(integ.getTime()) + " s (check for extreme masses, speeds or " +
                        "stiffnesses, or a link without inertia about a free joint): " + e.what());
  }
  run.steps += integ.getNumStepsTaken();
  return run;
}

}  // namespace hstool::impact_detail
