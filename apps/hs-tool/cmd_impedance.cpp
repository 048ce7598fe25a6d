// hs-tool impedance: seed 002's Cartesian impedance: double-diagonalization damping and a simulated set-point step.
#include "commands.hpp"
#include "hstool/analyses/impedance.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerImpedance(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string q, q_deg, series;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("impedance", "seed 002's Cartesian impedance: damping by double diagonalization, modes, simulated step response");
  sub->footer(
      "Examples:\n"
      "  hs-tool impedance --config configs/scenarios/ur3e-scout-impedance.json | jq .step_response\n"
      "  hs-tool impedance --config configs/scenarios/ur3e-scout-impedance.json --set impedance.damping_ratio=1 --series step.csv\n"
      "tau = J^T (-K dx - D dx') + g(q) + N (-D_q qdot), N = I - J^T (J^+)^T with J^+ weighted by M^-1; D from Q^T Q = Lambda,\n"
      "K = Q^T K0 Q, D = 2 Q^T diag(zeta sqrt(k0)) Q. A platform block lets the base follow M_b v' + D_b v = tau_b.");
  addConfigOptions(sub, o->c);
  auto* qo = sub->add_option("--q", o->q, "joint positions (rad), comma-separated");
  sub->add_option("--q-deg", o->q_deg, "joint positions in degrees, comma-separated")->excludes(qo);
  sub->add_option("--series", o->series,
                  "write the step response (t_s, progress, tool and base positions, null-space speed) as CSV to FILE");
  return {sub, [o]() {
            Scenario sc = loadWithOverrides(o->c);
            applyQOption(sc, o->q, o->q_deg, /*check_limits=*/true);
            ImpedanceOptions opts = parseImpedanceOptions(sc);
            ImpedanceResult r = analyseImpedance(sc.robot, sc.state, opts);
            r.scenario = sc.name;
            writeText(o->c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o->c.output);
            if (!o->series.empty()) writeText(seriesCsv(r), o->series);
            return 0;
          }};
}

}  // namespace hstool::cli
