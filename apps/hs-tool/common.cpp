#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

void addConfigOptions(CLI::App* sub, ConfigOptions& o, bool with_format) {
  sub->add_option("-c,--config", o.config, "robot or scenario JSON file")->required();
  sub->add_option(
      "--set", o.sets,
      "override a scalar of the config by its dotted path, e.g. --set impact.human.speed=0.4 or --set robot.links.2.mass=4 (repeatable)");
  if (with_format) sub->add_option("-f,--format", o.format, "output format")->check(CLI::IsMember({"json", "csv"}))->default_val("json");
  sub->add_option("-o,--output", o.output, "write the output to FILE instead of stdout");
}

Scenario loadWithOverrides(const ConfigOptions& o) {
  std::vector<Override> ov;
  for (const auto& s : o.sets) ov.push_back(parseOverride(s));
  Scenario sc = loadConfig(o.config, ov);
  for (const auto& w : sc.robot.load_warnings) std::cerr << "hs-tool: warning: " << sc.robot.file << ": " << w << "\n";
  return sc;
}

void applyQOption(Scenario& sc, const std::string& q, const std::string& q_deg, bool check_limits) {
  const std::string& text = !q.empty() ? q : q_deg;
  if (text.empty()) {
    if (check_limits) checkStateWithinLimits(sc);  // a robot file's q = 0 must be within the limits too
    return;
  }
  const std::string opt = !q.empty() ? "--q" : "--q-deg";
  std::vector<double> vals = parseNumberList(text, opt);
  if (vals.size() != sc.robot.dof())
    throw InputError(opt, "",
                     "expected " + std::to_string(sc.robot.dof()) + " values (one per arm joint), got " + std::to_string(vals.size()));
  for (size_t i = 0; i < vals.size(); ++i) {
    double v = q.empty() && sc.robot.joints[i].type == JointType::Revolute ? vals[i] * M_PI / 180.0 : vals[i];
    if (!std::isfinite(v)) throw InputError(opt, "", "value " + std::to_string(i + 1) + " (" + fmtNum(vals[i]) + " deg) is out of range");
    const auto& L = sc.robot.joints[i].limits;
    if (check_limits && (v < L.lower - 1e-12 || v > L.upper + 1e-12))
      throw InputError(opt, "", "joint '" + sc.robot.joints[i].name + "' at " + fmtNum(v) + " is outside its limits");
    sc.state.q[static_cast<Eigen::Index>(i)] = v;
  }
}

Scenario loadChecked(const ConfigOptions& o) {
  Scenario sc = loadWithOverrides(o);
  checkStateWithinLimits(sc);
  return sc;
}

}  // namespace hstool::cli
