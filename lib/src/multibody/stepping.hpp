// Internal (lib/src): the one guarded stepping of a Simbody integrator, shared by impact, recovery-plan
// and impedance. Work is bounded in integrator steps (deterministic: a run fails the same way on every
// machine), and every failure leaves as an AnalysisError that says what was being simulated and when,
// with the library's reason but never its file and line (docs/formats.md, "Limits").
#pragma once
#include <Simbody.h>

#include <functional>
#include <string>

#include "hstool/core/error.hpp"

namespace hstool {

/// What a simulation may refine (the defaults: the budget in steps taken, the messages below).
struct GuardedStepperPolicy {
  /// count the steps attempted (accepted and rejected: Integrator::getNumStepsAttempted) instead
  /// of those taken, so a loop that keeps rejecting its trial steps also meets the budget
  bool count_attempted = false;
  /// the message when the budget is exceeded, from the budget and the integrator's time
  std::function<std::string(long budget, double t)> budget_message;
  /// called with a library exception from a step, before the default message; it may throw a
  /// more specific AnalysisError (what the simulation recorded about the failing state)
  std::function<void(const std::exception& e, double t)> on_failure;
};

class GuardedStepper {
 public:
  using Policy = GuardedStepperPolicy;

  /// `what` names the simulation in messages ("the impact simulation", ...); `budget` is the most
  /// integrator steps it may take in all (Integrator::getNumStepsTaken over the stepper's life, plus
  /// `steps_before`, steps of earlier integrators of the same run).
  GuardedStepper(SimTK::Integrator& integ, std::string what, long budget, long steps_before = 0, Policy policy = {})
      : integ_(integ), what_(std::move(what)), budget_(budget), before_(steps_before), policy_(std::move(policy)) {}

  /// One Integrator::stepTo(t, t_event) (t_event < 0: none); the step budget checked after it.
  SimTK::Integrator::SuccessfulStepStatus stepTo(double t, double t_event = -1) {
    SimTK::Integrator::SuccessfulStepStatus st;
    try {
      st = t_event >= 0 ? integ_.stepTo(t, t_event) : integ_.stepTo(t);
    } catch (const AnalysisError&) {
      throw;
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      if (policy_.on_failure) policy_.on_failure(e, integ_.getTime());
      throw AnalysisError(what_ + " failed at t = " + fmtNum(integ_.getTime()) + " s: " + libraryReason(e.what()));
    }
    if (steps() > budget_) {
      if (policy_.budget_message) throw AnalysisError(policy_.budget_message(budget_, integ_.getTime()));
      throw AnalysisError(what_ + ": more than " + fmtNum(static_cast<double>(budget_)) + " integrator steps by t = " +
                          fmtNum(integ_.getTime()) + " s (a stiff or fast system; see docs/formats.md, Limits)");
    }
    return st;
  }

  /// Steps until the integrator's time reaches t (EndOfSimulation before it is an error).
  void advanceTo(double t) {
    while (t > integ_.getTime() + 1e-13)
      if (stepTo(t) == SimTK::Integrator::EndOfSimulation)
        throw AnalysisError(what_ + " stopped early at t = " + fmtNum(integ_.getTime()) + " s");
  }

  long steps() const { return before_ + (policy_.count_attempted ? integ_.getNumStepsAttempted() : integ_.getNumStepsTaken()); }

 private:
  SimTK::Integrator& integ_;
  std::string what_;
  long budget_, before_;
  Policy policy_;
};

}  // namespace hstool
