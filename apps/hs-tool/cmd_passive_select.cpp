// hs-tool passive-select: which joint should go passive, ranked by every criterion of seeds 000 and 004;
// the configuration sweep (seed 004 Figs. 4-5) and the online selection (sec. 4.2, Fig. 7).
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/sweep.hpp"

namespace hstool::cli {

namespace {

struct Opts {
  ConfigOptions c;
  int max_passive = 0;
  std::string wrench;
  std::vector<std::string> grid;
  std::string path_from, path_to;
  int steps = 0;
  bool online = false, check = false;
  std::string series, plot;
};

/// The configurations of --grid (manipulability's convention: JOINT=FROM:TO:STEP or JOINT=A,B,C, rad;
/// JOINT_deg=... in degrees; first axis slowest) or of --path-from-deg/--path-to-deg/--steps (the
/// straight line in joint space, s = 0 ... 1), each within the joint limits, with the plot's abscissa.
void sweepStates(const Opts& o, const Scenario& sc, std::vector<RobotState>& states, std::vector<double>& x, std::string& x_name) {
  const RobotModel& r = sc.robot;
  auto within = [&](const RobotState& s, const char* opt) {
    for (size_t j = 0; j < r.joints.size(); ++j) {
      const double v = s.q[static_cast<Eigen::Index>(j)];
      if (v < r.joints[j].limits.lower - 1e-12 || v > r.joints[j].limits.upper + 1e-12)
        throw InputError(opt, "", "joint '" + r.joints[j].name + "' at " + fmtNum(v) + " rad is outside its limits");
    }
  };
  if (!o.grid.empty()) {
    std::vector<SweepAxis> axes;
    std::vector<std::pair<int, double>> js;
    for (const auto& g : o.grid) {
      SweepAxis a = parseSweep(g, "--grid");
      std::string name = a.key;
      double scale = 1;
      if (name.size() > 4 && name.compare(name.size() - 4, 4, "_deg") == 0) {
        name = name.substr(0, name.size() - 4);
        scale = M_PI / 180;
      }
      const int j = r.jointIndex(name);
      if (j < 0) throw InputError("--grid", "", unknownName("joint", name, r.jointNames()));
      for (const auto& p : js)
        if (p.first == j) throw InputError("--grid " + a.key, "", "joint '" + name + "' is gridded twice; give one --grid per joint");
      for (const auto& v : a.values) {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !std::isfinite(x))
          throw InputError("--grid " + a.key, "", "expected finite numbers, got '" + v + "'");
      }
      js.push_back({j, scale});
      axes.push_back(a);
    }
    x_name = axes.size() == 1 ? "q_" + r.joints[static_cast<size_t>(js[0].first)].name + (js[0].second == 1 ? "_rad" : "_deg") : "point";
    const auto grid = sweepGrid(axes);
    for (size_t i = 0; i < grid.size(); ++i) {
      RobotState s = sc.state;
      for (size_t k = 0; k < grid[i].size(); ++k)
        s.q[static_cast<Eigen::Index>(js[k].first)] = std::strtod(grid[i][k].value.c_str(), nullptr) * js[k].second;
      within(s, "--grid");
      states.push_back(s);
      x.push_back(axes.size() == 1 ? std::strtod(grid[i][0].value.c_str(), nullptr) : static_cast<double>(i));
    }
    return;
  }
  const auto a = parseNumberList(o.path_from, "--path-from-deg"), b = parseNumberList(o.path_to, "--path-to-deg");
  if (a.size() != r.joints.size() || b.size() != r.joints.size())
    throw InputError("--path-from-deg/--path-to-deg", "", "expected " + std::to_string(r.joints.size()) + " joint values each (deg)");
  if (o.steps < 2 || o.steps > 100000) throw InputError("--steps", "", "expected 2 ... 100000 configurations along the path");
  x_name = "s";
  for (int i = 0; i < o.steps; ++i) {
    const double s = static_cast<double>(i) / (o.steps - 1);
    RobotState st = sc.state;
    for (size_t j = 0; j < r.joints.size(); ++j) st.q[static_cast<Eigen::Index>(j)] = ((1 - s) * a[j] + s * b[j]) * M_PI / 180;
    within(st, i == 0 ? "--path-from-deg" : (i == o.steps - 1 ? "--path-to-deg" : "--path-from-deg/--path-to-deg"));
    states.push_back(st);
    x.push_back(s);
  }
}

int run(const Opts& o) {
  Scenario sc = loadChecked(o.c);
  std::vector<double> w;
  if (!o.wrench.empty()) w = parseNumberList(o.wrench, "--wrench");
  PassiveSelectOptions opts = parsePassiveSelectOptions(sc, o.max_passive, w);
  const bool sweep = !o.grid.empty() || !o.path_from.empty() || !o.path_to.empty();
  // flags that do not apply (CLI11 refuses --online or --wrench with a sweep, --grid with a path: exit 2)
  auto usage = [](const std::string& m) {
    std::cerr << "hs-tool: error: " << m << "\n";
    return static_cast<int>(kExitUsage);
  };
  if (o.online && o.c.format == "csv") return usage("--format csv: --online writes JSON (its time series: --series)");
  if (o.check && !o.online) return usage("--check: exits 4 when a joint leaves its limits in --online's run; give --online");
  if (o.steps != 0 && o.path_from.empty()) throw InputError("--steps", "", "counts the configurations of --path-from-deg/--path-to-deg");
  if (!o.series.empty() && !o.online) throw InputError("--series", "", "the time series is --online's");
  if (!o.plot.empty() && !sweep && !o.online) throw InputError("--plot", "", "plots a sweep (--grid, --path-from-deg) or --online");
  if (o.online) {
    const bool own = !sc.robot.file.empty() && sc.robot.file != sc.file;  // the robot in its own file, else in the scenario's "robot"
    const std::string rf = own ? sc.robot.file : sc.file, pre = own ? "" : "/robot";
    if (sc.robot.base.type != BaseType::FreeFloating)
      throw InputError(rf, pre + "/base/type",
                       "the online selection (--online, seed 004 sec. 4.2) needs a free-floating base (this one is " +
                           std::string(toString(sc.robot.base.type)) + ")");
    if (sc.robot.base.reaction_wheels.empty())
      throw InputError(rf, pre + "/base/reaction_wheels", "the online selection (--online, seed 004 sec. 4.2) needs reaction wheels");
    const OnlineResult r = simulateOnline(sc.robot, sc.state, opts);
    writeText(toJsonText(toJson(r)), o.c.output);
    if (!o.series.empty()) writeText(seriesCsv(r), o.series);
    if (!o.plot.empty()) writeText(plotSvg(r), o.plot);
    return o.check && !r.joints_outside_limits.empty() ? static_cast<int>(kExitLimitExceeded) : 0;
  }
  if (sweep) {
    std::vector<RobotState> states;
    std::vector<double> x;
    std::string x_name;
    sweepStates(o, sc, states, x, x_name);
    const PassiveSweepResult r = sweepPassiveSelect(sc.robot, states, x, x_name, opts);
    writeText(o.c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o.c.output);
    if (!o.plot.empty()) writeText(plotSvg(r), o.plot);
    return 0;
  }
  PassiveSelectResult r = analysePassiveSelect(sc, opts);
  writeText(o.c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o.c.output);
  return 0;
}

}  // namespace

Command registerPassiveSelect(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "passive-select",
      "rank the joints (or sets) that could go passive: distance rule, simulated peak force, base reaction, task deformation");
  sub->footer(
      "Examples:\n"
      "  hs-tool passive-select --config configs/scenarios/seed004-passive-select.json\n"
      "  hs-tool passive-select --config configs/scenarios/seed000-passive-select.json --format csv --max-passive 2\n"
      "  hs-tool passive-select --config s.json --wrench 0,1,0,0,0,0   # fx,fy,fz (N), tx,ty,tz (N m) at the tool, world\n"
      "  hs-tool passive-select --config configs/scenarios/seed004-passive-select.json --grid j2_deg=-180:180:5 --format csv --plot "
      "f4.svg\n"
      "  hs-tool passive-select --config configs/scenarios/seed004-online.json --online --series t.csv --plot f7.svg\n"
      "Sets of N passive joints: the number of candidates grows as the binomial coefficient (n choose N).");
  addConfigOptions(sub, o->c);
  CLI::Option* mp =
      sub->add_option("--max-passive", o->max_passive, "largest number of joints passive at once (default 1, or the scenario's)")
          ->check(CLI::PositiveNumber);
  CLI::Option* wr = sub->add_option("--wrench", o->wrench, "the disturbance at the tool: fx,fy,fz,tx,ty,tz (world frame)");
  CLI::Option* gr =
      sub->add_option("--grid", o->grid,
                      "sweep (seed 004 Figs. 4-5): a grid over joint values, JOINT=FROM:TO:STEP or JOINT=A,B,C (rad; JOINT_deg=... in "
                      "degrees), repeatable");
  CLI::Option* pf =
      sub->add_option("--path-from-deg", o->path_from, "sweep along the straight joint-space path from these joint values (deg)");
  CLI::Option* pt = sub->add_option("--path-to-deg", o->path_to, "... to these (deg)");
  CLI::Option* ns = sub->add_option("--steps", o->steps, "configurations along the path (>= 2)");
  CLI::Option* on =
      sub->add_flag("--online", o->online, "the online selection (seed 004 sec. 4.2): simulate the switching wrench sequence");
  gr->excludes(pf)->excludes(pt)->excludes(ns);                                            // give either --grid or the path
  wr->excludes(gr)->excludes(pf)->excludes(pt);                                            // the sweep uses the unit wrenches only
  on->excludes(gr)->excludes(pf)->excludes(pt)->excludes(ns)->excludes(wr)->excludes(mp);  // online: its sequence, one joint
  sub->add_flag("--check", o->check, "with --online: exit 4 when a joint leaves its limits during the run");
  sub->add_option("--series", o->series, "with --online: CSV time series");
  sub->add_option("--plot", o->plot, "SVG: the sweep's reactions and tool accelerations, or --online's wheel torques");
  return {sub, [o]() { return run(*o); }};
}

}  // namespace hstool::cli
