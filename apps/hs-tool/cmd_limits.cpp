// hs-tool limits: the body-model table hs-tool assumes (ISO/TS 15066 Annex A) and the named limit sets.
#include "commands.hpp"
#include "hstool/analyses/iso15066.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"

namespace hstool::cli {

Command registerLimits(CLI::App& app) {
  struct Opts {
    std::string region, format = "json", output;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("limits", "print the ISO/TS 15066 body-region limits and the named force-limit sets");
  sub->footer("Examples:\n  hs-tool limits --format csv\n  hs-tool limits --region hand-fingers | jq .regions[0].areas");
  sub->add_option("--region", o->region, "one body region (e.g. chest, hand-fingers)");
  sub->add_option("-f,--format", o->format, "output format")->check(CLI::IsMember({"json", "csv"}))->default_val("json");
  sub->add_option("-o,--output", o->output, "write the output to FILE instead of stdout");
  return {sub, [o]() {
            std::vector<const BodyRegion*> regions;
            if (!o->region.empty()) {
              const BodyRegion* r = findBodyRegion(o->region);
              if (!r) throw InputError("--region", "", unknownName("body region", o->region, bodyRegionIds()));
              regions.push_back(r);
            } else {
              for (const auto& r : isoBodyRegions()) regions.push_back(&r);
            }
            writeText(o->format == "csv" ? toCsvText(limitsToTable(regions)) : toJsonText(limitsToJson(regions)), o->output);
            return 0;
          }};
}

}  // namespace hstool::cli
