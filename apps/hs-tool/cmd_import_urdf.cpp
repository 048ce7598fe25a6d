// hs-tool import-urdf: a URDF robot as plain hs-tool robot JSON (issue 18).
#include <iostream>

#include "commands.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/urdf.hpp"

namespace hstool::cli {

Command registerImportUrdf(CLI::App& app) {
  struct Opts {
    std::string file, output;
    UrdfOptions urdf;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("import-urdf", "write a URDF robot as an hs-tool robot JSON (fixed joints merged into their parent links)");
  sub->footer(
      "Example:\n  hs-tool import-urdf tests/data/urdf/ur5_robot.urdf --tip tool0 -o ur5.json && hs-tool validate ur5.json\n"
      "--tip keeps only the chain from the root to that link and makes its frame the tool.");
  sub->add_option("file", o->file, "the URDF file")->required();
  sub->add_option("--root", o->urdf.root, "the link that becomes the fixed base (default: the URDF's root link)");
  sub->add_option("--tip", o->urdf.tip, "import only the chain from the root to this link; its frame becomes the tool");
  sub->add_option("-o,--output", o->output, "output file (default: standard output)");
  return {sub, [o]() {
            std::vector<std::string> warnings;
            const OJson doc = urdfToRobotJson(o->file, o->urdf, &warnings);
            for (const auto& w : warnings) std::cerr << "hs-tool: warning: " << w << "\n";
            writeText(doc.dump(2) + "\n", o->output);
            return 0;
          }};
}

}  // namespace hstool::cli
