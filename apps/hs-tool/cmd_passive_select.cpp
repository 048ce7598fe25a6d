// hs-tool passive-select: which joint should go passive, ranked by every criterion of seeds 000 and 004.
#include "commands.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerPassiveSelect(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    int max_passive = 0;
    std::string wrench;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "passive-select",
      "rank the joints (or sets) that could go passive: distance rule, simulated peak force, base reaction, task deformation");
  sub->footer(
      "Examples:\n"
      "  hs-tool passive-select --config configs/scenarios/seed004-passive-select.json\n"
      "  hs-tool passive-select --config configs/scenarios/seed000-passive-select.json --format csv --max-passive 2\n"
      "  hs-tool passive-select --config s.json --wrench 0,1,0,0,0,0   # fx,fy,fz (N), tx,ty,tz (N m) at the tool, world\n"
      "Sets of N passive joints: the number of candidates grows as the binomial coefficient (n choose N).");
  addConfigOptions(sub, o->c);
  sub->add_option("--max-passive", o->max_passive, "largest number of joints passive at once (default 1, or the scenario's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--wrench", o->wrench, "the disturbance at the tool: fx,fy,fz,tx,ty,tz (world frame)");
  return {sub, [o]() {
            Scenario sc = loadChecked(o->c);
            std::vector<double> w;
            if (!o->wrench.empty()) w = parseNumberList(o->wrench, "--wrench");
            PassiveSelectOptions opts = parsePassiveSelectOptions(sc, o->max_passive, w);
            PassiveSelectResult r = analysePassiveSelect(sc, opts);
            writeText(o->c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o->c.output);
            return 0;
          }};
}

}  // namespace hstool::cli
