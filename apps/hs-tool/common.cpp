#include "commands.hpp"

namespace hstool::cli {

void addConfigOptions(CLI::App* sub, ConfigOptions& o, bool with_format) {
  sub->add_option("-c,--config", o.config, "robot or scenario JSON file")->required();
  sub->add_option("--set", o.sets, "override a scalar of the config by its dotted path, e.g. --set impact.human.speed=0.4 or --set robot.links.2.mass=4 (repeatable)");
  if (with_format)
    sub->add_option("-f,--format", o.format, "output format")->check(CLI::IsMember({"json", "csv"}))->default_val("json");
  sub->add_option("-o,--output", o.output, "write the output to FILE instead of stdout");
}

Scenario loadWithOverrides(const ConfigOptions& o) {
  std::vector<Override> ov;
  for (const auto& s : o.sets) ov.push_back(parseOverride(s));
  return loadConfig(o.config, ov);
}

}  // namespace hstool::cli
