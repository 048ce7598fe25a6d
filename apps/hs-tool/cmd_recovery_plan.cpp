// hs-tool recovery-plan: get the end effector back on task after a collision released a hybrid joint
// (seed 000 sec. 3.2, 4.4-4.5).
#include "commands.hpp"
#include "hstool/analyses/recovery.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerRecoveryPlan(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string series, plot;
    bool check = false, plan_only = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("recovery-plan",
                                     "plan and verify the recovery after a collision released a hybrid joint (arm-only or base-assisted)");
  sub->footer(
      "Examples:\n"
      "  hs-tool recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json | jq .simulation.final_tool_error_m\n"
      "  hs-tool recovery-plan --config configs/scenarios/seed000-experiment-recovery.json --series r.csv --plot r.svg\n"
      "  hs-tool recovery-plan --config s.json --set recovery.times_s.rotate=8 --check\n"
      "  hs-tool recovery-plan --config s.json --set recovery.robustness=false --set recovery.control=open-loop\n"
      "The plan works in the horizontal x-y plane: the passive body's centre of percussion P is held still while the body\n"
      "turns (rotate) or moved along the body's line with seed 000's eq. 27 (translate). Exit 1 (with the reason) when the\n"
      "recovery is infeasible, a joint or base limit exceeded in the nominal run included; exit 4 with --check when the recovery ends\n"
      "outside its tolerance or not at rest (recovery.tolerance_m, tolerance_rad, rest_speed_m_s, rest_rate_rad_s). \"recovered\"\n"
      "also needs the robustness check: the same plan on perturbed robots (passive friction, mass and inertia errors, a sensing\n"
      "delay; recovery.robustness); a perturbed run that exceeds a limit is \"not recovered\", not exit 1.");
  addConfigOptions(sub, o->c);
  sub->add_option("--series", o->series,
                  "write the simulated time series (tool, passive joint, P, angles, joints, torques, base) as CSV to FILE");
  sub->add_option("--plot", o->plot, "write an SVG of the tool, passive-joint and base paths in the plane to FILE");
  sub->add_flag("--check", o->check,
                "exit 4 when the simulated recovery ends outside its tolerance (a limit exceeded is exit 1 whatever --check)");
  sub->add_flag("--plan-only", o->plan_only, "plan without the verifying simulation");
  return {sub, [o]() {
            Scenario sc = loadChecked(o->c);
            RecoveryOptions opts = parseRecoveryOptions(sc);
            if (o->plan_only) opts.simulate = false;
            if (!opts.simulate && (!o->series.empty() || !o->plot.empty() || o->check))
              throw InputError("--series/--plot/--check", "", "need the simulation (drop --plan-only or recovery.simulate = false)");
            RobotState start = opts.start == RecoveryStart::Impact ? stateAfterImpact(sc) : sc.state;
            RecoveryResult r = planRecovery(sc.robot, start, opts);
            r.scenario = sc.name;
            if (o->c.format == "csv") {
              writeText(toCsvText(toTable(r)), o->c.output);
            } else {
              writeText(toJsonText(toJson(r)), o->c.output);
            }
            if (!o->series.empty()) writeText(seriesCsv(r), o->series);
            if (!o->plot.empty()) writeText(plotSvg(r), o->plot);
            if (o->check && !r.recovered) return static_cast<int>(kExitLimitExceeded);
            return 0;
          }};
}

}  // namespace hstool::cli
