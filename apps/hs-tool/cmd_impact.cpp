// hs-tool impact: how hard is the hit (seed 000 sec. 2.2, 4.2-4.3; seed 001).
#include <iostream>

#include "commands.hpp"
#include "hstool/error.hpp"
#include "hstool/impact.hpp"
#include "hstool/sweep.hpp"

namespace hstool::cli {

Command registerImpact(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::vector<std::string> sweeps;
    int jobs = 1;
    std::string series, plot;
    bool check = false, no_header = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("impact", "simulate a person or a barrier hitting a covered link; peak force, compression, verdict");
  sub->footer(
      "Examples:\n"
      "  hs-tool impact --config configs/scenarios/seed000-link3-hybrid.json | jq .peak_force_N\n"
      "  hs-tool impact --config s.json --sweep impact.human.speed=0.1:1.0:0.1 --format csv > sweep.csv\n"
      "  hs-tool impact --config s.json --series force.csv --plot force.svg --check\n"
      "Exit 4 with --check when any scenario exceeds its force limit.");
  addConfigOptions(sub, o->c);
  sub->add_option("--sweep", o->sweeps, "sweep a scenario scalar: KEY=FROM:TO:STEP or KEY=A,B,C (repeat for a grid)");
  sub->add_option("-j,--jobs", o->jobs, "threads for sweeps (same output for any N)")->check(CLI::Range(1, 256))->default_val(1);
  sub->add_option("--series", o->series, "write the time series (t_s, force_N, compression_m, q, qdot) as CSV to FILE");
  sub->add_option("--plot", o->plot, "write an SVG plot of force over time with the limit to FILE");
  sub->add_flag("--check", o->check, "exit 4 when any scenario fails its force limit");
  sub->add_flag("--no-header", o->no_header, "CSV without the header row");
  return {sub, [o]() {
            std::vector<Override> base;
            for (const auto& s : o->c.sets) base.push_back(parseOverride(s));
            std::vector<SweepAxis> axes;
            for (const auto& s : o->sweeps) axes.push_back(parseSweep(s));
            auto grid = sweepGrid(axes);
            if (grid.size() > 1 && (!o->series.empty() || !o->plot.empty()))
              throw InputError("--series/--plot", "", "a time series needs a single scenario (no --sweep with several values)");
            // Load and validate every grid point first (in order), so an input error is reported
            // before any simulation and names the swept key.
            std::vector<Scenario> scs;
            std::vector<ImpactOptions> opts;
            scs.reserve(grid.size());
            for (const auto& point : grid) {
              std::vector<Override> ov = base;
              ov.insert(ov.end(), point.begin(), point.end());
              try {
                scs.push_back(loadConfig(o->c.config, ov));
                opts.push_back(parseImpactOptions(scs.back()));
              } catch (const InputError& e) {
                if (point.empty()) throw;
                std::string at;
                for (const auto& p : point) at += (at.empty() ? "" : ", ") + p.path + "=" + p.value;
                throw InputError(e.file(), e.pointer(), e.message() + " (sweep point " + at + ")");
              }
            }
            std::vector<ImpactResult> results(grid.size());
            parallelFor(grid.size(), o->jobs, [&](size_t i) { results[i] = analyseImpact(scs[i].robot, scs[i].state, opts[i]); });
            bool any_fail = false;
            for (size_t i = 0; i < results.size(); ++i) {
              any_fail = any_fail || !results[i].pass;
              for (const auto& w : results[i].warnings)
                std::cerr << "hs-tool: warning: " << (grid.size() > 1 ? "scenario " + std::to_string(i + 1) + ": " : std::string()) << w << "\n";
            }
            std::string text;
            if (o->c.format == "csv") {
              Table t;
              for (const auto& a : axes) t.header.push_back(a.key);
              auto h = impactCsvHeader(results[0]);
              t.header.insert(t.header.end(), h.begin(), h.end());
              for (size_t i = 0; i < results.size(); ++i) {
                std::vector<Table::Cell> row;
                for (const auto& p : grid[i]) row.emplace_back(p.value);
                auto cells = impactCsvRow(results[i]);
                row.insert(row.end(), cells.begin(), cells.end());
                t.rows.push_back(std::move(row));
              }
              text = toCsvText(t, !o->no_header);
            } else if (axes.empty()) {
              OJson j, r = impactToJson(results[0]);
              j["scenario"] = scs[0].name;
              for (auto it = r.begin(); it != r.end(); ++it) j[it.key()] = it.value();
              text = toJsonText(j);
            } else {
              OJson arr = OJson::array();
              for (size_t i = 0; i < results.size(); ++i) {
                OJson j;
                OJson sw;
                for (const auto& p : grid[i]) {
                  Json v;
                  try { v = Json::parse(p.value); } catch (...) { v = p.value; }
                  sw[p.path] = v;
                }
                j["sweep"] = sw;
                j["scenario"] = scs[i].name;
                OJson r = impactToJson(results[i]);
                for (auto it = r.begin(); it != r.end(); ++it) j[it.key()] = it.value();
                arr.push_back(j);
              }
              text = toJsonText(arr);
            }
            writeText(text, o->c.output);
            if (!o->series.empty()) writeText(impactSeriesCsv(scs[0].robot, results[0]), o->series);
            if (!o->plot.empty()) writeText(impactPlotSvg(results[0]), o->plot);
            if (any_fail) {
              std::cerr << "hs-tool: " << (grid.size() > 1 ? "some scenarios exceed" : "the peak force exceeds") << " the force limit\n";
              if (o->check) return static_cast<int>(kExitLimitExceeded);
            }
            return 0;
          }};
}

}  // namespace hstool::cli
