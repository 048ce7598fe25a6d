// hs-tool speed-limit: ISO/TS 15066 permissible speeds at robot points, per body region.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hstool/analyses/iso15066.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"

namespace hstool::cli {

Command registerSpeedLimit(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string trajectory;
    bool check = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("speed-limit", "ISO/TS 15066 maximum permissible speed at robot points for each body region");
  sub->footer(
      "Examples:\n"
      "  hs-tool speed-limit --config configs/scenarios/ur3e-speed-limit.json --format csv\n"
      "  hs-tool speed-limit --config s.json --trajectory q.csv --check   # columns q_<joint>[,qdot_<joint>]\n"
      "v_max = F_transient / sqrt(mu k), mu = (1/m_H + 1/m_R)^-1 (ISO/TS 15066 Annex A.3); exit 4 with --check\n"
      "when a point's current speed exceeds its limit.");
  addConfigOptions(sub, o->c);
  sub->add_option("--trajectory", o->trajectory, "CSV of configurations (q_<joint>, optional qdot_<joint>), one row each");
  sub->add_flag("--check", o->check, "exit 4 when any current speed exceeds its limit");
  return {
      sub, [o]() {
        Scenario sc = loadChecked(o->c);
        SpeedLimitOptions opts = parseSpeedLimitOptions(sc);
        // A trajectory streams: a row is read, analysed and written before the next (memory flat)
        std::unique_ptr<TrajectoryReader> traj;
        if (!o->trajectory.empty()) traj = std::make_unique<TrajectoryReader>(o->trajectory, sc.robot, sc.state);
        SpeedLimitAnalysis analysis(sc.robot, opts);
        TextSink out(o->c.output);
        const bool csv = o->c.format == "csv";
        if (csv) {
          Table t;
          t.header = speedLimitCsvHeader();
          out.write(toCsvText(t, true));
        } else {
          OJson head;
          head["source"] = kIso15066Source;
          std::string h = toJsonText(head);  // "{\n  \"source\": ...\n}\n": reopen it for the rows
          out.write(h.substr(0, h.size() - 3) + ",\n  \"rows\": [\n");
        }
        bool any_fail = false, first = true;
        size_t index = 0;
        RobotState s = sc.state;
        for (int sample = 0; traj ? traj->next(s) : sample == 0; ++sample) {
          std::string text;
          for (const auto& row : analysis.rows(s, sample, traj != nullptr)) {
            any_fail = any_fail || row.verdict != "pass";
            if (csv) {
              Table t;
              t.header = speedLimitCsvHeader();
              t.rows.push_back(speedLimitCsvRow(row));
              text += toCsvText(t, false);
            } else {
              text += (first ? "" : ",\n") + toJsonElementText(toJson(row), 2, "/rows/" + std::to_string(index++));
              first = false;
            }
          }
          out.write(text);
        }
        if (!csv) out.write("\n  ]\n}\n");
        out.close();
        if (any_fail) {
          std::cerr
              << "hs-tool: a point's speed exceeds its ISO/TS 15066 limit (or meets a region where no transient contact is permitted)\n";
          if (o->check) return static_cast<int>(kExitLimitExceeded);
        }
        return 0;
      }};
}

}  // namespace hstool::cli
