// hs-tool: safety analysis and design for human-symbiotic robots.
#include <iostream>

#include "commands.hpp"
#include "hstool/core/error.hpp"

int main(int argc, char** argv) {
  using namespace hstool;
  CLI::App app{"hs-tool " HSTOOL_VERSION
               " - safety analysis and design for human-symbiotic mobile manipulators.\n"
               "Reads a robot or scenario JSON, runs a Simbody analysis, writes JSON or CSV.\n"
               "Example: hs-tool info --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0",
               "hs-tool"};
  app.set_version_flag("-V,--version", std::string("hs-tool ") + HSTOOL_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 1 analysis failed, 2 usage, 3 invalid input, 4 limit exceeded (--check).\n"
      "See man hs-tool and man hs-tool-<subcommand>.");
  std::vector<cli::Command> cmds = {cli::registerInfo(app),          cli::registerValidate(app),       cli::registerImpact(app),
                                    cli::registerSpeedLimit(app),    cli::registerLimits(app),         cli::registerCoverThickness(app),
                                    cli::registerPassiveSelect(app), cli::registerManipulability(app), cli::registerRecoveryPlan(app),
                                    cli::registerAdmittance(app),    cli::registerImpedance(app),      cli::registerImportUrdf(app),
                                    cli::registerAssess(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  try {
    for (auto& c : cmds)
      if (c.app->parsed()) {
        const int rc = c.run();
        std::cout.flush();  // what went to stdout directly (validate) must have arrived too
        if (!std::cout) throw OutputError("<stdout>", "write failed");
        return rc;
      }
  } catch (const OutputError& e) {
    std::cerr << "hs-tool: error: " << e.what() << "\n";
    return kExitAnalysisFailed;
  } catch (const InputError& e) {
    std::cerr << "hs-tool: error: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const AnalysisError& e) {
    std::cerr << "hs-tool: analysis failed: " << e.what() << "\n";
    return kExitAnalysisFailed;
  } catch (const std::bad_alloc&) {
    std::cerr << "hs-tool: analysis failed: out of memory\n";
    return kExitAnalysisFailed;
  } catch (const std::exception& e) {
    // An error the analyses did not anticipate (they wrap what they expect): its reason, not the
    // library's source file and line (docs/architecture.md, "Errors").
    std::cerr << "hs-tool: analysis failed: the simulation library refused the case: " << libraryReason(e.what()) << "\n";
    return kExitAnalysisFailed;
  }
  return kExitUsage;
}
