// impedance's simulation of the set-point step (seed 002 sec. III-A: the closed loop of eq. 3-8, 20-25
// and 2 integrated by Simbody) and its summary: the step budget, the guarded step loop over the
// samples, the step-response metrics, the steady-state errors and the null-space motion.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "analyses/impedance/impedance_impl.hpp"
#include "hstool/core/error.hpp"
#include "multibody/stepping.hpp"

namespace hstool {
namespace impedance {
namespace st = SimTK;

// The step budget (docs/formats.md "Limits"). An explicit Runge-Kutta step is stable only for
// h |lambda| below about 3, so the linearized loop's fastest rate gives a lower bound on the steps:
// duration * rate / 3, plus one a sample (the largest step is sample_s). The rates: the task modes
// (base held; an overdamped mode's fast root w (zeta + sqrt(zeta^2 - 1))) and, for the joint motion
// the task does not see, the null-space damping over the lightest joint inertia (an upper bound).
StepBudget stepBudget(const MultibodyImpl& m, const st::State& s0, const Controller& ctl, const ImpedanceResult& res,
                      const ImpedanceOptions& o) {
  const long n = static_cast<long>(std::floor(o.duration_s / o.sample_s + 1e-9));
  double rate_task = 0, rate_null = 0;
  for (Eigen::Index i = 0; i < res.dd.omega.size(); ++i) {
    const double w = res.dd.omega[i], z = o.zeta;
    rate_task = std::max(rate_task, z <= 1 ? w : w * (z + std::sqrt(z * z - 1)));
  }
  if (res.redundant) {
    const Eigen::MatrixXd Ma = armMassMatrix(m.matter, s0, ctl.arm_u, ctl.drive_B);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ma, Eigen::EigenvaluesOnly);
    const double lightest = es.eigenvalues().minCoeff();
    rate_null = lightest > 0 ? o.null_damping_Nms_per_rad / lightest : std::numeric_limits<double>::infinity();
  }
  // the platform of eq. 2 (when it follows): its own rate D_b / M_b per axis. (Its coupling to the arm
  // through a long lever is far stiffer than the rigid-arm estimates of it: the budget stops that.)
  double rate_platform = 0;
  if (o.platform) rate_platform = o.platform_damping_Ns_per_m_Nms_per_rad.cwiseQuotient(o.platform_mass_kg_kgm2).maxCoeff();
  const double rate = std::max({rate_task, rate_null, rate_platform});
  StepBudget b;
  b.expected_steps = static_cast<double>(n) + o.duration_s * rate / 3;
  if (!(b.expected_steps <= kImpedanceMaxSteps))
    throw AnalysisError("the closed loop is too stiff to simulate over duration_s " + fmtNum(o.duration_s) + " s: its fastest rate (" +
                        fmtShort(rate_task) + " 1/s of the task modes, " + fmtShort(rate_null) + " 1/s of the null-space damping, " +
                        fmtShort(rate_platform) + " 1/s of the platform) needs at least " + fmtShort(b.expected_steps) +
                        " integrator steps, more than the " + fmtShort(kImpedanceMaxSteps) +
                        " allowed (lower the stiffness, the damping ratio, the null-space or platform damping, raise the platform mass, or "
                        "shorten duration_s)");
  b.budget = kImpedanceStepFloor + static_cast<long>(std::ceil(kImpedanceStepFactor * b.expected_steps));
  return b;
}

namespace {

// The stepper's policy: the budget counts attempted steps (a loop that keeps rejecting its trial
// steps meets it too), and a library failure is reported with what the controller met there.
GuardedStepper::Policy stepperPolicy(const Controller& ctl, const StepBudget& b, const ImpedanceOptions& o) {
  GuardedStepper::Policy p;
  p.count_attempted = true;
  p.budget_message = [&b, &o](long budget, double t) {
    return "the impedance simulation needed more than its budget of " + std::to_string(budget) + " integrator steps by t = " + fmtShort(t) +
           " s of duration_s " + fmtNum(o.duration_s) + " s (" + fmtShort(kImpedanceStepFactor) + " times the " +
           fmtShort(b.expected_steps) + " that the samples and the linearized modes need, plus " + std::to_string(kImpedanceStepFloor) +
           "): the closed loop is stiff for the explicit integrator (a stiff platform "
           "coupling, a long lever from the base to the arm, a high stiffness or null-space damping); lower them, raise the "
           "platform mass, or loosen impedance.accuracy";
  };
  p.on_failure = [&ctl, &o](const std::exception& ex, double t) {
    if (!ctl.fault.empty() && !ctl.fault_diverged)
      throw AnalysisError(ctl.fault + " (a smaller step or another configuration keeps the arm away from it)");
    if (ctl.fault_diverged)  // a trial step of the integrator exploded: not a singularity of the arm
      throw AnalysisError(
          "the impedance simulation diverged near t = " + fmtShort(t) +
          " s (the integrator's trial states ran to joint positions beyond 1e4 rad): the closed loop is unstable or too stiff "
          "(a very high platform damping or null-space damping, a tiny platform mass); " +
          libraryReason(ex.what()));
    throw AnalysisError("the impedance simulation failed near t = " + fmtNum(t) + " s: " + libraryReason(ex.what()) +
                        " (a smaller step, a stiffer platform or another configuration keeps the arm away from it" +
                        std::string(o.potentials() ? "; or softer potentials: end_stops, singularity_avoidance, collision_avoidance" : "") +
                        ")");
  };
  return p;
}

// The controller at an accepted state (a fault met by a rejected trial step is forgotten).
void recomputeAtAccepted(const MultibodyImpl& m, const Controller& ctl, st::State& s) {
  m.system.realize(s, st::Stage::Velocity);
  ctl.fault.clear();  // a rejected trial step may have met it; the accepted state decides
  ctl.fault_diverged = false;
  ctl.key.clear();
  ctl.compute(s);
  if (!ctl.fault.empty()) throw AnalysisError(ctl.fault + " (a smaller step or another configuration keeps the arm away from it)");
}

// The potentials' sample (o.potentials()): the joint positions, the total energy and its largest rise
// over an earlier sample, the manipulability and the nearest joint limit.
void recordPotentials(const MultibodyImpl& m, const st::State& s, const Controller& ctl, ImpedanceResult& res, SimulationEnd& end) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(ctl.arm_u.size()));
  for (size_t a = 0; a < ctl.arm_u.size(); ++a) q[static_cast<Eigen::Index>(a)] = m.joints[a].getOneQ(s, 0);
  const bool first = res.q.empty();
  res.q.push_back(q);
  const double E = ctl.energy(s);
  if (!first) res.max_energy_increase_J = std::max(res.max_energy_increase_J, E - end.lowest_energy_J);
  end.lowest_energy_J = first ? E : std::min(end.lowest_energy_J, E);
  res.energy_J.push_back(E);
  res.manipulability.push_back(ctl.m_kin);
  res.limit_distance.push_back(ctl.limit_joint >= 0 ? ctl.limit_distance : 0);
  if (first || ctl.m_kin < res.min_manipulability) res.min_manipulability = ctl.m_kin;
  if (!ctl.pair_a.empty() && (!res.min_pair_distance_m || ctl.pair_distance < *res.min_pair_distance_m))
    res.min_pair_distance_m = ctl.pair_distance;
  if (ctl.limit_joint >= 0 && (res.min_limit_joint.empty() || ctl.limit_distance < res.min_limit_distance)) {
    res.min_limit_distance = ctl.limit_distance;
    res.min_limit_joint = res.joints[static_cast<size_t>(ctl.limit_joint)];
  }
}

// One output sample at time t: the progress along the step, the tool and base poses, the null-space
// speed and the running maxima.
void recordSample(const MultibodyImpl& m, const st::State& s, const Controller& ctl, double t, const Eigen::Vector3d& x0,
                  const Eigen::Matrix3d& R0, const Eigen::Vector3d& b0, const StepDirection& dir, const RobotModel& robot,
                  const ImpedanceOptions& o, ImpedanceResult& res, SimulationEnd& end) {
  const Eigen::Vector3d x = toEigen(ctl.body().findStationLocationInGround(s, ctl.station));
  if (!x.allFinite() || !ctl.tau_arm.allFinite() || !ctl.null_speed.allFinite() || !std::isfinite(s.getU().normRMS()))
    throw AnalysisError("the impedance simulation diverged at t = " + fmtNum(t) + " s (a non-finite position, speed or torque)");
  const Eigen::Matrix3d R = toEigen(ctl.body().getBodyRotation(s));
  Eigen::Matrix<double, 6, 1> d6;
  d6.head<3>() = x - x0;
  d6.tail<3>() = rotationVector(R * R0.transpose());
  double prog = 0;
  for (Eigen::Index r = 0; r < dir.e.size(); ++r) prog += dir.e[r] * d6[ctl.rows[static_cast<size_t>(r)]];
  prog /= dir.amp;
  res.t.push_back(t);
  res.progress.push_back(prog);
  res.tool.push_back(x);
  const Eigen::Vector3d bp = basePose(m, s);
  res.base.push_back(bp);
  res.platform_displacement_m = std::max(res.platform_displacement_m, (bp - b0).head<2>().norm());
  const double ns = ctl.null_speed.norm();
  res.null_speed.push_back(ns);
  res.max_null_space_speed_rad_s = std::max(res.max_null_space_speed_rad_s, ns);
  for (size_t j = 0; j < robot.dof(); ++j)
    res.peak_torque_Nm[j] = std::max(res.peak_torque_Nm[j], std::abs(ctl.tau_arm[static_cast<Eigen::Index>(j)]));
  if (dir.trans) {
    const Eigen::Vector3d dx = x - x0, ed = o.step_m.normalized();
    res.max_off_axis_m = std::max(res.max_off_axis_m, (dx - dx.dot(ed) * ed).norm());
  }
  end.last_x = x;
  end.final_rot_err = rotationVector(R * ctl.Rd.transpose()).norm();
  if (o.potentials()) recordPotentials(m, s, ctl, res, end);
}

}  // namespace

SimulationEnd simulateStep(MultibodyImpl& m, const st::State& s0, Controller& ctl, const Eigen::Vector3d& x0, const Eigen::Matrix3d& R0,
                           const StepDirection& dir, const StepBudget& budget, const RobotModel& robot, const ImpedanceOptions& o,
                           ImpedanceResult& res) {
  const long n = static_cast<long>(std::floor(o.duration_s / o.sample_s + 1e-9));
  st::RungeKuttaMersonIntegrator integ(m.system);
  integ.setAccuracy(o.accuracy);
  integ.setMaximumStepSize(o.sample_s);
  integ.setFinalTime(o.duration_s);
  integ.setInternalStepLimit(500);  // stepTo returns at least every 500 steps: the budget is checked
  integ.initialize(s0);
  GuardedStepper stepper(integ, "the impedance simulation", budget.budget, 0, stepperPolicy(ctl, budget, o));
  res.peak_torque_Nm.assign(robot.dof(), 0.0);
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  if (robot.base.moving()) b0 = basePose(m, s0);
  SimulationEnd end;
  end.last_x = x0;
  for (long k = 0; k <= n; ++k) {
    const double t = std::min(k * o.sample_s, o.duration_s);
    while (t > integ.getTime() + 1e-13)
      if (stepper.stepTo(t) == st::Integrator::EndOfSimulation)
        throw AnalysisError("the impedance simulation stopped at t = " + fmtNum(integ.getTime()) + " s");
    st::State s = integ.getState();
    recomputeAtAccepted(m, ctl, s);
    recordSample(m, s, ctl, t, x0, R0, b0, dir, robot, o, res, end);
  }
  end.state = integ.getState();
  return end;
}

namespace {

// the time the sampled progress first crosses `level` upward (linear between samples), -1 if never
double crossing(const ImpedanceResult& res, double level) {
  for (size_t k = 1; k < res.t.size(); ++k)
    if (res.progress[k] >= level && res.progress[k - 1] < level)
      return res.t[k - 1] + (level - res.progress[k - 1]) / (res.progress[k] - res.progress[k - 1]) * (res.t[k] - res.t[k - 1]);
  return -1;
}

// the metrics of the step response along its direction: 63 % time, 10-90 % rise, overshoot, 2 % settling
void stepMetrics(ImpedanceResult& res) {
  const double t10 = crossing(res, 0.1), t90 = crossing(res, 0.9), t63 = crossing(res, 1 - std::exp(-1.0));
  res.reached_63 = t63 >= 0;
  res.time_constant_s = t63;
  res.rise_time_s = (t10 >= 0 && t90 >= 0) ? t90 - t10 : -1;
  double pmax = *std::max_element(res.progress.begin(), res.progress.end());
  res.overshoot_percent = std::max(0.0, pmax - 1) * 100;
  for (size_t k = res.t.size(); k-- > 0;) {
    if (std::abs(res.progress[k] - 1) > 0.02) {
      if (k + 1 < res.t.size()) res.settling_time_s = res.t[k + 1];
      break;
    }
    if (k == 0) res.settling_time_s = 0.0;
  }
}

// the part of the joint displacement that the task Jacobian (at the end) does not see: |(I - Ja^+ Ja) dq|
double finalNullSpaceMotion(MultibodyImpl& m, const Controller& ctl, const SimulationEnd& end, const RobotModel& robot,
                            const RobotState& state) {
  st::State s = end.state;
  const Eigen::VectorXd q0 = state.q;
  Eigen::VectorXd dq(static_cast<Eigen::Index>(robot.dof()));
  for (size_t j = 0; j < robot.dof(); ++j) dq[static_cast<Eigen::Index>(j)] = m.joints[j].getOneQ(s, 0) - q0[static_cast<Eigen::Index>(j)];
  const auto nt = static_cast<Eigen::Index>(ctl.rows.size());
  Eigen::MatrixXd Ja(nt, static_cast<Eigen::Index>(robot.dof()));
  m.system.realize(s, st::Stage::Position);
  const Eigen::MatrixXd J6 = frameJacobianVW(m.matter, s, ctl.body_index, ctl.station);  // rows [v; w]
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl.rows[static_cast<size_t>(r)];
    for (size_t j = 0; j < robot.dof(); ++j) Ja(r, static_cast<Eigen::Index>(j)) = J6(row, ctl.arm_u[j]);
  }
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(Ja.cols(), Ja.cols()) - Ja.completeOrthogonalDecomposition().pseudoInverse() * Ja;
  return (P * dq).norm();
}

void addWarnings(const RobotModel& robot, const ImpedanceOptions& o, ImpedanceResult& res) {
  if (!res.reached_63)
    res.warnings.push_back("the response did not reach 63 % of the step within duration_s: raise it");
  else if (res.time_constant_s < 20 * o.sample_s)
    res.warnings.push_back("the 63 % time is less than 20 samples: lower sample_s for accurate step metrics");
  for (size_t j = 0; j < robot.dof(); ++j) {
    const double lim = robot.joints[j].limits.torque;
    if (lim > 0 && res.peak_torque_Nm[j] > lim)
      res.warnings.push_back("joint '" + robot.joints[j].name + "' needs " + fmtNum(res.peak_torque_Nm[j]) + " N m, over its limit " +
                             fmtNum(lim) + " N m");
  }
}

}  // namespace

void summarise(MultibodyImpl& m, const Controller& ctl, const SimulationEnd& end, const RobotModel& robot, const RobotState& state,
               const ImpedanceOptions& o, ImpedanceResult& res) {
  stepMetrics(res);
  const auto nt = static_cast<Eigen::Index>(ctl.rows.size());
  Eigen::VectorXd ef(nt);
  for (Eigen::Index r = 0; r < nt; ++r) {
    const int row = ctl.rows[static_cast<size_t>(r)];
    ef[r] = row < 3 ? (end.last_x - ctl.xd)[row] : 0;
  }
  res.steady_state_error_m = ef.norm();
  res.steady_state_error_rad = o.axes == TaskAxes::All ? end.final_rot_err : 0;
  res.final_null_space_motion_rad = finalNullSpaceMotion(m, ctl, end, robot, state);
  addWarnings(robot, o, res);
  if (!res.min_limit_joint.empty() && res.min_limit_distance < 0)
    res.warnings.push_back(
        "joint '" + res.min_limit_joint + "' went " + fmtShort(-res.min_limit_distance) +
        " rad (m if prismatic) past its limit (min_limit_distance < 0): the end stops did not hold it (off, or in the null space of a "
        "task that leaves none)");
  if (res.min_pair_distance_m && *res.min_pair_distance_m < 0)
    res.warnings.push_back("a point pair of the collision avoidance (eq. 9-10) interpenetrated by " + fmtShort(-*res.min_pair_distance_m) +
                           " m (min_pair_distance_m < 0): the avoidance did not keep it apart");
}

}  // namespace impedance
}  // namespace hstool
