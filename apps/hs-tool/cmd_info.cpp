// hs-tool info: the model in words and numbers at a configuration.
#include "commands.hpp"
#include "hstool/error.hpp"
#include "hstool/info.hpp"

namespace hstool::cli {

Command registerInfo(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string q, q_deg;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("info", "describe a robot: DOF, joints and modes, mass, tool pose, M(q), g(q), tool Jacobian");
  sub->footer("Example:\n  hs-tool info --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0 | jq .tool\n"
              "A scenario file gives its q; --q / --q-deg override it (comma-separated, one per arm joint).");
  addConfigOptions(sub, o->c);
  auto* qo = sub->add_option("--q", o->q, "joint positions (rad, m for prismatic), comma-separated");
  sub->add_option("--q-deg", o->q_deg, "joint positions in degrees (m for prismatic), comma-separated")->excludes(qo);
  return {sub, [o]() {
            Scenario sc = loadWithOverrides(o->c);
            const std::string& text = !o->q.empty() ? o->q : o->q_deg;
            if (!text.empty()) {
              std::string opt = !o->q.empty() ? "--q" : "--q-deg";
              std::vector<double> q = parseNumberList(text, opt);
              if (q.size() != sc.robot.dof())
                throw InputError(opt, "", "expected " + std::to_string(sc.robot.dof()) + " values (one per arm joint), got " + std::to_string(q.size()));
              for (size_t i = 0; i < q.size(); ++i) {
                double v = q[i];
                if (!o->q_deg.empty() && sc.robot.joints[i].type == JointType::Revolute) v *= M_PI / 180.0;
                sc.state.q[static_cast<Eigen::Index>(i)] = v;
              }
            }
            InfoResult r = analyseInfo(sc.robot, sc.state);
            writeText(o->c.format == "csv" ? toCsvText(infoToTable(r)) : toJsonText(infoToJson(sc.robot, r)), o->c.output);
            return 0;
          }};
}

}  // namespace hstool::cli
