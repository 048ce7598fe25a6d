// Robots from URDF (issue 18): urdfdom parses the file, this builds the same RobotModel the JSON
// loader builds (docs/formats.md, "Robots from URDF").
#pragma once
#include <map>
#include <string>
#include <vector>

#include "hstool/model/json_reader.hpp"
#include "hstool/model/model.hpp"

namespace hstool {

struct UrdfOptions {
  std::string root;  ///< the link that becomes the fixed base; empty: the URDF's root link
  std::string tip;   ///< empty: the whole tree below the root; else only the chain root -> tip (the tool frame)
  /// Where an unusable root or tip is reported: empty, the URDF file and the link element (import-urdf's
  /// --root, --tip); else this robot file and its /root, /tip (an overlay).
  std::string overlay_file = {};
};

/// The URDF as a plain hs-tool robot document ("hs-tool/robot/1"): links with mass, com and inertia
/// (fixed joints merged into the parent body), joints with origin, axis, limits and damping, the tool
/// frame when a tip is given, a "source" naming the URDF file. `warnings` (may be null) receives what
/// the import approximated (point masses, links left out of the chain). InputError (exit 3) naming the
/// file and the URDF element for anything that cannot be imported faithfully.
OJson urdfToRobotJson(const std::string& path, const UrdfOptions& opt, std::vector<std::string>* warnings = nullptr);

/// What a URDF import keeps beside the model.
struct UrdfExtras {
  /// Every imported URDF link by name -> the hs-tool link it belongs to ("base" for the links fixed to
  /// the root) and its frame there. A fixed joint's child (tool0, a flange) is merged into its parent
  /// body, so this is where its name still resolves (for a tool, a contact or a speed-limit point).
  std::map<std::string, Tool> frames;
  std::vector<std::string> warnings;  ///< what the import approximated (point masses, links left out)
};

/// Loads a URDF into a RobotModel: parseRobot() on urdfToRobotJson(), so the model is exactly the one
/// the imported JSON gives (file = the URDF path). `extras` (may be null) receives the named frames and
/// the warnings.
RobotModel loadUrdf(const std::string& path, const UrdfOptions& opt = {}, UrdfExtras* extras = nullptr);

/// A robot overlay (docs/formats.md, "Robot overlay on a URDF"): a robot document with a top-level
/// "urdf" key, expanded into the plain robot document (the URDF imported with the overlay's root and
/// tip, its joints, covers, tool, base and gravity applied). Overlay names are checked against the
/// URDF's with a did-you-mean; errors name `file` and the overlay's JSON path.
Json expandUrdfOverlay(const Json& doc, const std::string& file, UrdfExtras* extras = nullptr);

/// parseRobot() on expandUrdfOverlay(), with errors in the generated document mapped back to the
/// overlay's paths (/joints/NAME/..., /covers/LINK/...). parseRobot() calls this for a "urdf" key.
RobotModel parseUrdfOverlay(const Json& doc, const std::string& file);

}  // namespace hstool
