// hs-tool cover-thickness: how thick the soft cover must be, and whether it fits (seed 000 sec. 4.1).
#include <iostream>

#include "commands.hpp"
#include "hstool/analyses/cover.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerCoverThickness(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    int jobs = 1;
    std::string series, plot;
    bool check = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "cover-thickness", "size the soft cover of covered links: kinematic bound, simulated compression, force check, clearance");
  sub->footer(
      "Examples:\n"
      "  hs-tool cover-thickness --config configs/scenarios/seed000-cover-thickness.json\n"
      "  hs-tool cover-thickness --config s.json --format csv --series t.csv --plot t.svg\n"
      "recommended = max(v (delay + release + stop), simulated max compression) / usable_ratio + margin;\n"
      "exit 4 with --check when a link fails its force limit or its covers collide.");
  addConfigOptions(sub, o->c);
  sub->add_option("-j,--jobs", o->jobs, "threads for the simulated hits (same output for any N)")
      ->check(CLI::Range(1, 256))
      ->default_val(1);
  sub->add_option("--series", o->series, "CSV of the required thickness against the person's speed");
  sub->add_option("--plot", o->plot, "SVG of the required thickness against the person's speed");
  sub->add_flag("--check", o->check, "exit 4 when any link fails");
  return {sub, [o]() {
            Scenario sc = loadChecked(o->c);
            CoverThicknessOptions opts = parseCoverThicknessOptions(sc, o->jobs);
            CoverThicknessResult r = analyseCoverThickness(sc.robot, sc.state, opts);
            writeText(o->c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o->c.output);
            if (!o->series.empty()) writeText(seriesCsv(r), o->series);
            if (!o->plot.empty()) writeText(plotSvg(r), o->plot);
            bool fail = false;
            for (const auto& l : r.links) {
              fail = fail || l.verdict != "pass";
              for (const auto& n : l.notes) std::cerr << "hs-tool: " << l.link << ": " << n << "\n";
            }
            if (fail && o->check) return static_cast<int>(kExitLimitExceeded);
            return 0;
          }};
}

}  // namespace hstool::cli
