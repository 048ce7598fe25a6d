// hs-tool impact: how hard is the hit (seed 000 sec. 2.2, 4.2-4.3; seed 001).
#include <algorithm>
#include <iostream>

#include <unistd.h>

#include "commands.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/sweep.hpp"
#include "hstool/io/sweep_runner.hpp"

namespace hstool::cli {

namespace {

struct ImpactCliOptions {
  ConfigOptions c;
  std::vector<std::string> sweeps;
  int jobs = 1;
  std::string series, plot;
  bool check = false, no_header = false, quiet = false, verbose = false;
  std::string shard;
};

/// Grid point i's scenario and impact options: the --set overrides, then the point's; an input error
/// names the sweep point.
void loadPoint(const ImpactCliOptions& o, const std::vector<Override>& base, const std::vector<SweepAxis>& axes, size_t i, Scenario& sc,
               ImpactOptions& op) {
  const std::vector<Override> point = gridPoint(axes, i);
  std::vector<Override> ov = base;
  ov.insert(ov.end(), point.begin(), point.end());
  try {
    sc = loadConfig(o.c.config, ov);
    if (i == 0)
      for (const auto& w : sc.robot.load_warnings) std::cerr << "hs-tool: warning: " << sc.robot.file << ": " << w << "\n";
    checkStateWithinLimits(sc);
    op = parseImpactOptions(sc);
  } catch (const InputError& e) {
    if (point.empty()) throw;
    std::string at;
    for (const auto& p : point) at += (at.empty() ? "" : ", ") + p.path + "=" + p.value;
    throw InputError(e.file(), e.pointer(), e.message() + " (sweep point " + at + ")");
  }
}

/// The CSV header: the swept keys, then the impact columns of `r` (its joints name some of them).
Table sweepCsvHeader(const std::vector<SweepAxis>& axes, const ImpactResult& r) {
  Table t;
  for (const auto& a : axes) t.header.push_back(a.key);
  auto h = csvHeader(r);
  t.header.insert(t.header.end(), h.begin(), h.end());
  return t;
}

/// One grid point's row: its sweep values and the impact result, as CSV or JSON.
SweepRow formatPoint(const std::vector<SweepAxis>& axes, bool csv, size_t gi, const Scenario& sc, const ImpactResult& r, bool with_header) {
  SweepRow row;
  row.pass = r.pass;
  row.warnings = r.warnings;
  if (csv) {
    Table t = sweepCsvHeader(axes, r);
    if (with_header) row.csv_header = toCsvText(t, true);
    std::vector<Table::Cell> cells;
    for (const auto& p : gridPoint(axes, gi)) cells.emplace_back(p.value);
    auto rc = csvRow(r);
    cells.insert(cells.end(), rc.begin(), rc.end());
    t.rows.push_back(std::move(cells));
    row.text = toCsvText(t, false);
    return row;
  }
  OJson j;
  if (!axes.empty()) {
    OJson sw;
    for (const auto& p : gridPoint(axes, gi)) {
      Json v;
      try {
        v = Json::parse(p.value);
      } catch (...) {
        v = p.value;
      }
      sw[p.path] = v;
    }
    j["sweep"] = sw;
  }
  j["scenario"] = sc.name;
  OJson res = toJson(r);
  for (auto it = res.begin(); it != res.end(); ++it) j[it.key()] = it.value();
  row.text = axes.empty() ? toJsonText(j) : toJsonArrayElementText(j, gi);
  return row;
}

int runImpact(const ImpactCliOptions& o) {
  std::vector<Override> base;
  for (const auto& s : o.c.sets) base.push_back(parseOverride(s));
  std::vector<SweepAxis> axes;
  for (const auto& s : o.sweeps) axes.push_back(parseSweep(s));
  checkSweepKeys(axes, base);
  SweepRunOptions ro;
  ro.grid_n = gridSize(axes);  // points are made on demand: the grid is never held
  if (ro.grid_n > 1 && (!o.series.empty() || !o.plot.empty()))
    throw InputError("--series/--plot", "", "a time series needs a single scenario (no --sweep with several values)");
  ro.slice = {0, ro.grid_n};
  if (!o.shard.empty()) {
    ro.slice = shardSlice(ro.grid_n, parseShard(o.shard));
    if (axes.empty()) throw InputError("--shard", "", "needs a --sweep to slice");
    if (o.c.format != "csv") throw InputError("--shard", "", "needs --format csv (the slices' rows concatenate)");
  }
  ro.jobs = o.jobs;
  ro.csv = o.c.format == "csv";
  ro.swept = !axes.empty();
  ro.header = !o.no_header;
  ro.progress = ro.slice.last - ro.slice.first > 1 && isatty(STDERR_FILENO) && !o.quiet;
  ro.verbose = o.verbose;
  JsonFileCache cache;  // the scenario and robot files are parsed once for the whole grid
  Scenario single_sc;
  ImpactResult single_r;
  SweepHandlers h;
  h.validate = [&](size_t i) {
    Scenario sc;
    ImpactOptions op;
    loadPoint(o, base, axes, i, sc, op);
  };
  h.run = [&](size_t i, bool with_header) {
    Scenario sc;
    ImpactOptions op;
    loadPoint(o, base, axes, i, sc, op);
    ImpactResult r;
    try {
      r = analyseImpact(sc.robot, sc.state, op);
    } catch (const InputError& e) {
      if (ro.grid_n == 1) throw;
      throw InputError(e.file(), e.pointer(), e.message() + " (sweep point " + std::to_string(i + 1) + ")");
    } catch (const AnalysisError& e) {
      if (ro.grid_n == 1) throw;
      throw AnalysisError(std::string(e.what()) + " (sweep point " + std::to_string(i + 1) + ")");
    }
    SweepRow row = formatPoint(axes, ro.csv, i, sc, r, with_header);
    if (ro.slice.last - ro.slice.first == 1) {
      single_sc = std::move(sc);
      single_r = std::move(r);
    }
    return row;
  };
  h.empty_header = [&]() {
    Scenario sc;
    ImpactOptions op;
    loadPoint(o, base, axes, std::min(ro.slice.first, ro.grid_n - 1), sc, op);
    ImpactResult r;
    for (const auto& J : sc.robot.joints) r.joints.push_back({J.name, "", J.type == JointType::Revolute, 0, 0});
    return toCsvText(sweepCsvHeader(axes, r), true);
  };
  h.single_done = [&]() {
    if (!o.series.empty()) writeText(seriesCsv(single_r, single_sc.robot), o.series);
    if (!o.plot.empty()) writeText(plotSvg(single_r), o.plot);
  };
  TextSink out(o.c.output);
  const bool any_fail = runSweep(ro, h, out);
  out.close();
  if (any_fail) {
    std::cerr << "hs-tool: " << (ro.grid_n > 1 ? "some scenarios fail" : "verdict fail")
              << " (the force exceeds the force limit (a bottomed-out cover: the hit on the hard core), the run ended still in contact, or "
                 "a drive pushes on "
                 "into the contact: see verdict_basis and the warnings)\n";
    if (o.check) return static_cast<int>(kExitLimitExceeded);
  }
  return 0;
}

}  // namespace

Command registerImpact(CLI::App& app) {
  auto o = std::make_shared<ImpactCliOptions>();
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
  sub->add_option("--shard", o->shard,
                  "run the K-th of N contiguous slices of the sweep grid (K/N, 1 <= K <= N); with --format csv, "
                  "slices 1..N concatenated (2..N with --no-header) equal the unsharded output");
  sub->add_flag("-q,--quiet", o->quiet, "no progress bar on stderr (it is shown for sweeps when stderr is a terminal)");
  sub->add_flag("--verbose", o->verbose, "in a sweep, print every scenario's warnings (default: each kind of warning once, with a count)");
  return {sub, [o]() { return runImpact(*o); }};
}

}  // namespace hstool::cli
