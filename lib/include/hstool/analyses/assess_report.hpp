// `hs-tool assess --report FILE.html`: the assessment as one self-contained HTML page (inline CSS and
// SVG, no scripts, no external assets), for a safety engineer's file. docs/formats.md, "assess report".
#pragma once
#include <string>
#include <vector>

#include "hstool/analyses/assess.hpp"

namespace hstool {

/// What the report says about where the numbers come from (all optional).
struct AssessReportContext {
  std::string robot_name, robot_file, robot_source;
  std::string scenario_name, scenario_file, scenario_source;
  std::string command;                ///< the command line that produced the report
  std::vector<std::string> warnings;  ///< loading's warnings (a URDF overlay's import), shown beside the assessment's
};

/// The page. Deterministic (same result, same bytes). The ratio-over-time plots keep every sample's
/// maximum: where several samples share a pixel column the column shows their largest ratio (and
/// smallest), so no peak is lost to the drawing.
std::string assessHtmlReport(const AssessResult& r, const AssessReportContext& ctx);

}  // namespace hstool
