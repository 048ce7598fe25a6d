// hs-tool impact: how hard is the hit (seed 000 sec. 2.2, 4.2-4.3; seed 001).
#include <algorithm>
#include <atomic>
#include <cstdlib>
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
  std::string points;
  int jobs = 1;
  std::string series, plot;
  bool check = false, no_header = false, quiet = false, verbose = false;
  std::string shard;
};

/// The points of a run: the grid of the --sweep axes, or the rows of a --points file.
struct Points {
  std::vector<SweepAxis> axes;
  PointList list;
  bool is_list = false;
  size_t size() const { return is_list ? list.size() : gridSize(axes); }
  std::vector<std::string> keys() const {
    if (is_list) return list.keys();
    std::vector<std::string> k;
    for (const auto& a : axes) k.push_back(a.key);
    return k;
  }
  std::vector<Override> at(size_t i) const { return is_list ? list.point(i) : gridPoint(axes, i); }
  /// The point as messages name it: "sweep point KEY=V, ..." or "FILE:LINE: KEY=V, ...".
  std::string where(size_t i, const std::vector<Override>& point) const {
    std::string at;
    for (const auto& p : point) at += (at.empty() ? "" : ", ") + p.path + "=" + p.value;
    return is_list ? list.file() + ":" + std::to_string(list.line(i)) + ": " + at : "sweep point " + at;
  }
  /// The point as an analysis error names it: "sweep point N" or "FILE:LINE".
  std::string number(size_t i) const {
    return is_list ? list.file() + ":" + std::to_string(list.line(i)) : "sweep point " + std::to_string(i + 1);
  }
};

/// Loads a point's scenario and impact options: the --set overrides, then the point's; an input error
/// names the point. Parse once: when every key of the points lies in the impact block, the scenario
/// (with the --set overrides) is loaded and checked once, and a point applies its overrides to a copy
/// of that impact block and reads only the block, against the loaded robot and state
/// (parseImpactOptions: every check and derived default stays there). Other keys (robot.*, q_deg,
/// state, payload, ...), or a base that does not load, take the full path: the whole scenario loaded
/// per point, as HSTOOL_SWEEP_FULL_PARSE=1 forces (for the tests that compare the two).
class PointLoader {
 public:
  PointLoader(const ImpactCliOptions& o, const std::vector<Override>& base, const Points& pts) : o_(o), base_(base), pts_(pts) {
    const auto keys = pts.keys();
    const char* full = std::getenv("HSTOOL_SWEEP_FULL_PARSE");
    fast_ = !keys.empty() && !(full && std::string(full) == "1");
    for (const auto& k : keys) fast_ = fast_ && k.size() > 7 && k.compare(0, 7, "impact.") == 0;
    if (!fast_) return;
    try {
      sc_ = loadConfig(o.c.config, base);
      checkStateWithinLimits(sc_);
      fast_ = !sc_.is_robot_file;
    } catch (const std::exception&) {
      fast_ = false;  // the full path reports the error as today, naming the first point
    }
    if (!fast_) return;
    impact_doc_["format"] = kScenarioFormat;  // applyOverride checks the scenario's top-level keys
    if (auto it = sc_.blocks.find("impact"); it != sc_.blocks.end()) impact_doc_["impact"] = it->second;
  }

  /// Point i's options, and the scenario to run them on: the shared one, or `own` loaded for it.
  const Scenario& load(size_t i, Scenario& own, ImpactOptions& op) const {
    const std::vector<Override> point = pts_.at(i);
    try {
      if (fast_) {
        Json doc = impact_doc_;
        for (const auto& p : point) applyOverride(doc, p, sc_.file);
        warnOnce(i, sc_);
        op = parseImpactOptions(sc_, doc["impact"]);
        return sc_;
      }
      std::vector<Override> ov = base_;
      ov.insert(ov.end(), point.begin(), point.end());
      own = loadConfig(o_.c.config, ov);
      warnOnce(i, own);
      checkStateWithinLimits(own);
      op = parseImpactOptions(own);
      return own;
    } catch (const InputError& e) {
      if (point.empty()) throw;
      throw InputError(e.file(), e.pointer(), e.message() + " (" + pts_.where(i, point) + ")");
    }
  }

 private:
  /// The robot's load warnings, once, when point 0 is loaded (as before: a later shard has none).
  void warnOnce(size_t i, const Scenario& sc) const {
    if (i != 0 || warned_.exchange(true)) return;
    for (const auto& w : sc.robot.load_warnings) std::cerr << "hs-tool: warning: " << sc.robot.file << ": " << w << "\n";
  }

  const ImpactCliOptions& o_;
  const std::vector<Override>& base_;
  const Points& pts_;
  bool fast_ = false;
  Scenario sc_;
  Json impact_doc_ = Json::object();
  mutable std::atomic<bool> warned_{false};
};

/// The CSV header: the swept keys, then the impact columns of `r` (its joints name some of them).
Table sweepCsvHeader(const Points& pts, const ImpactResult& r) {
  Table t;
  t.header = pts.keys();
  auto h = csvHeader(r);
  t.header.insert(t.header.end(), h.begin(), h.end());
  return t;
}

/// One grid point's row: its sweep values and the impact result, as CSV or JSON.
SweepRow formatPoint(const Points& pts, bool csv, size_t gi, const Scenario& sc, const ImpactResult& r, bool with_header) {
  const bool swept = pts.is_list || !pts.axes.empty();
  SweepRow row;
  row.pass = r.pass;
  row.warnings = r.warnings;
  if (csv) {
    Table t = sweepCsvHeader(pts, r);
    if (with_header) row.csv_header = toCsvText(t, true);
    std::vector<Table::Cell> cells;
    for (const auto& p : pts.at(gi)) cells.emplace_back(p.value);
    auto rc = csvRow(r);
    cells.insert(cells.end(), rc.begin(), rc.end());
    t.rows.push_back(std::move(cells));
    row.text = toCsvText(t, false);
    return row;
  }
  OJson j;
  if (swept) {
    OJson sw;
    for (const auto& p : pts.at(gi)) {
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
  row.text = swept ? toJsonArrayElementText(j, gi) : toJsonText(j);
  return row;
}

/// The points of the run: --sweep's grid or --points' rows, checked against the --set keys.
Points readPoints(const ImpactCliOptions& o, const std::vector<Override>& base) {
  Points pts;
  for (const auto& s : o.sweeps) pts.axes.push_back(parseSweep(s));
  checkSweepKeys(pts.axes, base);
  if (o.points.empty()) return pts;
  pts.list = PointList(o.points);
  pts.is_list = true;
  for (const auto& s : base)
    for (const auto& k : pts.list.keys())
      if (s.path == k)
        throw InputError("--set " + s.path, "",
                         "this key is also a column of --points " + o.points + ": the row would override it; give one of them");
  return pts;
}

int runImpact(const ImpactCliOptions& o) {
  std::vector<Override> base;
  for (const auto& s : o.c.sets) base.push_back(parseOverride(s));
  const Points pts = readPoints(o, base);
  SweepRunOptions ro;
  ro.grid_n = pts.size();  // grid points are made on demand (the grid is never held), rows from the file's text
  ro.swept = pts.is_list || !pts.axes.empty();
  if (ro.grid_n > 1 && (!o.series.empty() || !o.plot.empty()))
    throw InputError("--series/--plot", "",
                     "a time series needs a single scenario (no --sweep with several values, no --points file with several rows)");
  ro.slice = {0, ro.grid_n};
  if (!o.shard.empty()) {
    ro.slice = shardSlice(ro.grid_n, parseShard(o.shard));
    if (!ro.swept) throw InputError("--shard", "", "needs a --sweep or --points to slice");
    if (o.c.format != "csv") throw InputError("--shard", "", "needs --format csv (the slices' rows concatenate)");
  }
  ro.jobs = o.jobs;
  ro.csv = o.c.format == "csv";
  ro.header = !o.no_header;
  ro.progress = ro.slice.last - ro.slice.first > 1 && isatty(STDERR_FILENO) && !o.quiet;
  ro.verbose = o.verbose;
  JsonFileCache cache;  // the scenario and robot files are parsed once for the whole grid
  const PointLoader loader(o, base, pts);
  Scenario single_sc;
  ImpactResult single_r;
  SweepHandlers h;
  h.validate = [&](size_t i) {
    Scenario own;
    ImpactOptions op;
    loader.load(i, own, op);
  };
  h.run = [&](size_t i, bool with_header) {
    Scenario own;
    ImpactOptions op;
    const Scenario& sc = loader.load(i, own, op);
    ImpactResult r;
    try {
      r = analyseImpact(sc.robot, sc.state, op);
    } catch (const InputError& e) {
      if (ro.grid_n == 1 && !pts.is_list) throw;
      throw InputError(e.file(), e.pointer(), e.message() + " (" + pts.number(i) + ")");
    } catch (const AnalysisError& e) {
      if (ro.grid_n == 1 && !pts.is_list) throw;
      throw AnalysisError(std::string(e.what()) + " (" + pts.number(i) + ")");
    }
    SweepRow row = formatPoint(pts, ro.csv, i, sc, r, with_header);
    if (ro.slice.last - ro.slice.first == 1) {
      single_sc = sc;
      single_r = std::move(r);
    }
    return row;
  };
  h.empty_header = [&]() {
    Scenario own;
    ImpactOptions op;
    const Scenario& sc = loader.load(std::min(ro.slice.first, ro.grid_n - 1), own, op);
    ImpactResult r;
    for (const auto& J : sc.robot.joints) r.joints.push_back({J.name, "", J.type == JointType::Revolute, 0, 0});
    return toCsvText(sweepCsvHeader(pts, r), true);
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
      "  hs-tool impact --config s.json --points draws.csv --format csv --jobs 2 > results.csv\n"
      "    (draws.csv: a header 'impact.human.mass,impact.human.speed,impact.contact.distance', then one row per scenario)\n"
      "Sweeps and point lists stream their rows (memory does not grow with the grid or the list). Exit 4 with --check when any scenario "
      "exceeds its force limit.");
  addConfigOptions(sub, o->c);
  CLI::Option* sweep = sub->add_option("--sweep", o->sweeps, "sweep a scenario scalar: KEY=FROM:TO:STEP or KEY=A,B,C (repeat for a grid)");
  sub->add_option("--points", o->points,
                  "run a list of scenarios instead of a grid: a CSV file whose header names the override keys "
                  "(e.g. impact.human.mass,impact.human.speed) and whose every row is one scenario's values, run in file order")
      ->excludes(sweep)
      ->check(CLI::Validator([](std::string& v) { return v.empty() ? std::string("needs a file name (it is empty)") : std::string(); },
                             "FILE"));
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
