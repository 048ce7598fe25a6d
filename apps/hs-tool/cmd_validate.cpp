// hs-tool validate: check robot and scenario files, one line per file.
#include <iostream>

#include "commands.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerValidate(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand("validate", "check robot and scenario files; one line per file, exit 3 if any is invalid");
  sub->footer("Example:\n  hs-tool validate configs/robots/*.json configs/scenarios/*.json");
  sub->add_option("files", *files, "robot or scenario JSON files")->required();
  return {sub, [files]() {
            bool all_ok = true;
            for (const auto& f : *files) {
              try {
                Scenario sc = loadConfig(f);
                std::cout << "ok: " << f << ": " << (sc.is_robot_file ? "robot '" : "scenario '") << sc.name << "' (" << sc.robot.dof()
                          << " joints, base " << toString(sc.robot.base.type) << ")\n";
              } catch (const InputError& e) {
                all_ok = false;
                std::cout << "invalid: " << e.what() << "\n";
              }
            }
            return all_ok ? 0 : static_cast<int>(kExitInvalidInput);
          }};
}

}  // namespace hstool::cli
