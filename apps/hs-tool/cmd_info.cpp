// hs-tool info: the model in words and numbers at a configuration.
#include "commands.hpp"
#include "hstool/analyses/info.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerInfo(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string q, q_deg;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("info", "describe a robot: DOF, joints and modes, mass, tool pose, M(q), g(q), tool Jacobian");
  sub->footer(
      "Example:\n  hs-tool info --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0 | jq .tool\n"
      "A scenario file gives its q; --q / --q-deg override it (comma-separated, one per arm joint).");
  addConfigOptions(sub, o->c);
  auto* qo = sub->add_option("--q", o->q, "joint positions (rad, m for prismatic), comma-separated");
  sub->add_option("--q-deg", o->q_deg, "joint positions in degrees (m for prismatic), comma-separated")->excludes(qo);
  return {sub, [o]() {
            Scenario sc = loadWithOverrides(o->c);
            applyQOption(sc, o->q, o->q_deg, /*check_limits=*/false);
            InfoResult r = analyseInfo(sc.robot, sc.state);
            writeText(o->c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(sc.robot, r)), o->c.output);
            return 0;
          }};
}

}  // namespace hstool::cli
