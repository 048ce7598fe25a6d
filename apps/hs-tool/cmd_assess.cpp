// hs-tool assess: an ISO/TS 15066 power-and-force-limiting assessment of a whole trajectory.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hstool/analyses/assess.hpp"
#include "hstool/analyses/assess_report.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"

namespace hstool::cli {

Command registerAssess(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string trajectory, all_rows, report;
    bool check = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("assess", "ISO/TS 15066 transient-contact assessment of a trajectory at points generated from the geometry");
  sub->footer(
      "Examples:\n"
      "  hs-tool assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv\n"
      "  hs-tool assess --config s.json --trajectory q.csv --format csv --check   # columns t_s,q_<joint>[,qdot_<joint>][,segment]\n"
      "Every candidate point x body region x sample: ratio = speed / v_max (ISO/TS 15066 Annex A.3); the result gives the\n"
      "worst ratio per sample, per link and region, the intervals with ratio > 1 and speed_scale_factor = 1 / max_ratio.\n"
      "Exit 4 with --check when any ratio > 1.");
  addConfigOptions(sub, o->c);
  sub->add_option("--trajectory", o->trajectory,
                  "CSV: t_s, q_<joint> (every joint), optional qdot_<joint> (every joint or none: else central differences), "
                  "optional segment");
  sub->add_option("--all-rows", o->all_rows, "also write every point x region x sample row to this CSV file (large)");
  sub->add_option("--report", o->report,
                  "also write the assessment as one self-contained HTML page (inline SVG plots, tables, assumptions) to this file");
  sub->add_flag("--check", o->check, "exit 4 when any ratio exceeds 1");
  return {sub, [o]() {
            Scenario sc = loadChecked(o->c);
            AssessOptions opts = parseAssessOptions(sc);
            const AssessTrajectory traj =
                o->trajectory.empty() ? scenarioTrajectory(sc) : readAssessTrajectory(o->trajectory, sc.robot, sc.state);
            std::unique_ptr<TextSink> rows;
            std::function<void(const AssessResult&, const AssessRow&)> sink;
            if (!o->all_rows.empty()) {
              rows = std::make_unique<TextSink>(o->all_rows);
              Table h;
              h.header = assessRowCsvHeader();
              rows->write(toCsvText(h, true));
              sink = [&rows](const AssessResult& r, const AssessRow& x) {
                Table t;
                t.header = assessRowCsvHeader();
                t.rows.push_back(assessRowCsv(r, x));
                rows->write(toCsvText(t, false));
              };
            }
            const AssessResult res = analyseAssess(sc.robot, opts, traj, sink);
            if (rows) rows->close();
            if (!o->report.empty()) {
              AssessReportContext ctx;
              ctx.robot_name = sc.robot.name;
              ctx.robot_file = sc.robot.file;
              ctx.robot_source = sc.robot.source;
              ctx.warnings = sc.robot.load_warnings;
              ctx.scenario_name = sc.name;
              ctx.scenario_file = sc.file;
              ctx.command = "hs-tool assess --config " + o->c.config + (o->trajectory.empty() ? "" : " --trajectory " + o->trajectory);
              for (const auto& s : o->c.sets) ctx.command += " --set " + s;
              writeText(assessHtmlReport(res, ctx), o->report);
            }
            writeText(o->c.format == "csv" ? toCsvText(toTable(res), true) : toJsonText(toJson(res)), o->c.output);
            for (const auto& w : res.warnings) std::cerr << "hs-tool: warning: " << w << "\n";
            if (res.any_violation()) {
              std::cerr << "hs-tool: the trajectory exceeds ISO/TS 15066's transient limits: max ratio " << formatNumber(res.max_ratio)
                        << " (first at t = " << formatNumber(*res.first_violation_t_s) << " s); speed_scale_factor "
                        << formatNumber(*res.speed_scale_factor) << "\n";
              if (o->check) return static_cast<int>(kExitLimitExceeded);
            }
            return 0;
          }};
}

}  // namespace hstool::cli
