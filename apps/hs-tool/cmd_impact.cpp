// hs-tool impact: how hard is the hit (seed 000 sec. 2.2, 4.2-4.3; seed 001).
#include <iostream>

#include <unistd.h>

#include "commands.hpp"
#include "hstool/core/error.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/io/sweep.hpp"

namespace hstool::cli {

Command registerImpact(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::vector<std::string> sweeps;
    int jobs = 1;
    std::string series, plot;
    bool check = false, no_header = false, quiet = false, verbose = false;
    std::string shard;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("impact", "simulate a person or a barrier hitting a covered link; peak force, compression, verdict");
  sub->footer(
      "Examples:\n"
      "  hs-tool impact --config configs/scenarios/seed000-link3-hybrid.json | jq .peak_force_N\n"
      "  hs-tool impact --config s.json --sweep impact.human.speed=0.1:1.0:0.1 --format csv > sweep.csv\n"
      "  hs-tool impact --config s.json --series force.csv --plot force.svg --check\n"
      "  hs-tool impact --config s.json --sweep impact.human.speed=0.1:1.0:0.001 --format csv --shard 2/8 --no-header\n"
      "Sweeps stream their rows (memory does not grow with the grid). Exit 4 with --check when any scenario exceeds its force limit.");
  addConfigOptions(sub, o->c);
  sub->add_option("--sweep", o->sweeps, "sweep a scenario scalar: KEY=FROM:TO:STEP or KEY=A,B,C (repeat for a grid)");
  sub->add_option("-j,--jobs", o->jobs, "threads for sweeps (same output for any N)")->check(CLI::Range(1, 256))->default_val(1);
  sub->add_option("--series", o->series, "write the time series (t_s, force_N, compression_m, q, qdot) as CSV to FILE");
  sub->add_option("--plot", o->plot, "write an SVG plot of force over time with the limit to FILE");
  sub->add_flag("--check", o->check, "exit 4 when any scenario fails its force limit");
  sub->add_flag("--no-header", o->no_header, "CSV without the header row");
  sub->add_option("--shard", o->shard, "run the K-th of N contiguous slices of the sweep grid (K/N, 1 <= K <= N); with --format csv, "
                  "slices 1..N concatenated (2..N with --no-header) equal the unsharded output");
  sub->add_flag("-q,--quiet", o->quiet, "no progress bar on stderr (it is shown for sweeps when stderr is a terminal)");
  sub->add_flag("--verbose", o->verbose, "in a sweep, print every scenario's warnings (default: each kind of warning once, with a count)");
  return {sub, [o]() {
            std::vector<Override> base;
            for (const auto& s : o->c.sets) base.push_back(parseOverride(s));
            std::vector<SweepAxis> axes;
            for (const auto& s : o->sweeps) axes.push_back(parseSweep(s));
            checkSweepKeys(axes, base);
            const size_t grid_n = gridSize(axes);  // points are made on demand: the grid is never held
            if (grid_n > 1 && (!o->series.empty() || !o->plot.empty()))
              throw InputError("--series/--plot", "", "a time series needs a single scenario (no --sweep with several values)");
            // --shard K/N: the K-th of N contiguous slices of the grid (concatenated in order, the
            // slices' outputs are the unsharded output; later slices with --no-header for CSV)
            size_t first = 0, last = grid_n;
            if (!o->shard.empty()) {
              Shard sh = parseShard(o->shard);
              first = grid_n * static_cast<size_t>(sh.k - 1) / static_cast<size_t>(sh.n);
              last = grid_n * static_cast<size_t>(sh.k) / static_cast<size_t>(sh.n);
              if (axes.empty()) throw InputError("--shard", "", "needs a --sweep to slice");
              if (o->c.format != "csv") throw InputError("--shard", "", "needs --format csv (the slices' rows concatenate)");
            }
            JsonFileCache cache;  // the scenario and robot files are parsed once for the whole grid
            auto load = [&](size_t i, Scenario& sc, ImpactOptions& op) {
              const std::vector<Override> point = gridPoint(axes, i);
              std::vector<Override> ov = base;
              ov.insert(ov.end(), point.begin(), point.end());
              try {
                sc = loadConfig(o->c.config, ov);
                checkStateWithinLimits(sc);
                op = parseImpactOptions(sc);
              } catch (const InputError& e) {
                if (point.empty()) throw;
                std::string at;
                for (const auto& p : point) at += (at.empty() ? "" : ", ") + p.path + "=" + p.value;
                throw InputError(e.file(), e.pointer(), e.message() + " (sweep point " + at + ")");
              }
            };
            // Validate every grid point of the slice first (in order), so an input error is reported
            // before any simulation and names the swept key; nothing is kept.
            // (on the threads, a block at a time; parallelFor rethrows the lowest failing index's error)
            if (last - first > 1)
              for (size_t b0 = first; b0 < last; b0 += 4096)
                parallelFor(std::min(last, b0 + 4096) - b0, o->jobs, [&](size_t i) {
                  Scenario sc;
                  ImpactOptions op;
                  load(b0 + i, sc, op);
                });
            TextSink out(o->c.output);
            const bool csv = o->c.format == "csv";
            const bool progress = last - first > 1 && isatty(STDERR_FILENO) && !o->quiet;
            bool any_fail = false, header_done = false;
            WarningSummary warnings;  // a sweep's warnings, each kind once (printed at the end)
            // Stream: chunks of scenarios run on the threads, their rows written in grid order.
            const size_t chunk = 128;  // fixed, so that even a failing sweep writes the same rows for any --jobs
            std::vector<Scenario> scs;
            std::vector<ImpactOptions> opts;
            std::vector<ImpactResult> results;
            if (!csv && !axes.empty()) out.write("[\n");
            for (size_t c0 = first; c0 < last; c0 += chunk) {
              const size_t c1 = std::min(last, c0 + chunk), m = c1 - c0;
              scs.assign(m, Scenario{});
              opts.assign(m, ImpactOptions{});
              results.assign(m, ImpactResult{});
              std::vector<std::string> text(m);  // each scenario's row (or JSON element), formatted on the threads
              std::vector<std::string> csv_header;
              for (const auto& a : axes) csv_header.push_back(a.key);
              parallelFor(m, o->jobs, [&](size_t i) {
                load(c0 + i, scs[i], opts[i]);
                try {
                  results[i] = analyseImpact(scs[i].robot, scs[i].state, opts[i]);
                } catch (const InputError& e) {
                  if (grid_n == 1) throw;
                  throw InputError(e.file(), e.pointer(), e.message() + " (sweep point " + std::to_string(c0 + i + 1) + ")");
                } catch (const AnalysisError& e) {
                  if (grid_n == 1) throw;
                  throw AnalysisError(std::string(e.what()) + " (sweep point " + std::to_string(c0 + i + 1) + ")");
                }
                const size_t gi = c0 + i;
                if (csv) {
                  Table t;
                  t.header = csv_header;
                  auto h = csvHeader(results[i]);
                  t.header.insert(t.header.end(), h.begin(), h.end());
                  std::vector<Table::Cell> row;
                  for (const auto& p : gridPoint(axes, gi)) row.emplace_back(p.value);
                  auto cells = csvRow(results[i]);
                  row.insert(row.end(), cells.begin(), cells.end());
                  t.rows.push_back(std::move(row));
                  text[i] = toCsvText(t, false);
                } else if (!axes.empty()) {
                  OJson j;
                  OJson sw;
                  for (const auto& p : gridPoint(axes, gi)) {
                    Json v;
                    try { v = Json::parse(p.value); } catch (...) { v = p.value; }
                    sw[p.path] = v;
                  }
                  j["sweep"] = sw;
                  j["scenario"] = scs[i].name;
                  OJson r = toJson(results[i]);
                  for (auto it = r.begin(); it != r.end(); ++it) j[it.key()] = it.value();
                  text[i] = toJsonArrayElementText(j, gi) + (gi + 1 < last ? ",\n" : "\n");
                }
              });
              for (size_t i = 0; i < m; ++i) {
                any_fail = any_fail || !results[i].pass;
                for (const auto& w : results[i].warnings) {
                  if (grid_n > 1 && !o->verbose) warnings.add(c0 + i + 1, w);
                  else std::cerr << "hs-tool: warning: " << (grid_n > 1 ? "scenario " + std::to_string(c0 + i + 1) + ": " : std::string()) << w << "\n";
                }
              }
              if (csv && !header_done && !o->no_header) {
                Table t;
                t.header = csv_header;
                auto h = csvHeader(results[0]);
                t.header.insert(t.header.end(), h.begin(), h.end());
                out.write(toCsvText(t, true));
              }
              header_done = true;
              if (csv || !axes.empty()) {
                std::string block;
                for (auto& x : text) block += x;
                out.write(block);
              } else {
                OJson j, r = toJson(results[0]);
                j["scenario"] = scs[0].name;
                for (auto it = r.begin(); it != r.end(); ++it) j[it.key()] = it.value();
                out.write(toJsonText(j));
              }
              if (progress) {
                const size_t done = c1 - first, total = last - first;
                const int width = 40, fill = static_cast<int>(width * done / total);
                std::cerr << "\r[" << std::string(static_cast<size_t>(fill), '#') << std::string(static_cast<size_t>(width - fill), ' ') << "] " << done << "/"
                          << total << " scenarios" << std::flush;
              }
              if (last - first == 1) {
                if (!o->series.empty()) writeText(seriesCsv(results[0], scs[0].robot), o->series);
                if (!o->plot.empty()) writeText(plotSvg(results[0]), o->plot);
              }
            }
            if (csv && !header_done && !o->no_header) {  // an empty slice still carries the header
              Scenario sc;
              ImpactOptions op;
              load(std::min(first, grid_n - 1), sc, op);
              ImpactResult r;
              for (const auto& J : sc.robot.joints) r.joints.push_back({J.name, "", J.type == JointType::Revolute, 0, 0});
              Table t;
              for (const auto& a : axes) t.header.push_back(a.key);
              auto h = csvHeader(r);
              t.header.insert(t.header.end(), h.begin(), h.end());
              out.write(toCsvText(t, true));
            }
            if (progress) std::cerr << "\n";
            for (const auto& w : warnings.lines(last - first)) std::cerr << "hs-tool: warning: " << w << "\n";
            if (!csv && !axes.empty()) out.write("]\n");
            out.close();
            if (any_fail) {
              std::cerr << "hs-tool: " << (grid_n > 1 ? "some scenarios fail" : "verdict fail")
                        << " (the force exceeds the force limit, the cover bottomed out, the run ended still in contact, or a drive pushes on "
                           "into the contact: see verdict_basis and the warnings)\n";
              if (o->check) return static_cast<int>(kExitLimitExceeded);
            }
            return 0;
          }};
}

}  // namespace hstool::cli
