// Loading and validating robot descriptions and scenarios (docs/formats.md).
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/json_reader.hpp"
#include "hstool/model/model.hpp"

namespace hstool {

inline constexpr const char* kRobotFormat = "hs-tool/robot/1";
inline constexpr const char* kScenarioFormat = "hs-tool/scenario/1";

/// A `--set path=value` override: dotted path (array indices as numbers), value as JSON text
/// (a bare word that is not JSON is taken as a string).
struct Override {
  std::string path;
  std::string value;
};
/// Parses "a.b.c=value"; InputError (file "--set") when malformed.
Override parseOverride(const std::string& text);
/// Applies one override to a JSON document. Missing keys on the way are created (objects, or arrays
/// when the next segment is an index) unless they are typos: at a document's top level (and a
/// scenario's inline robot) a key the format does not accept (scenarioTopLevelKeys,
/// robotTopLevelKeys), deeper a key close to an existing one. An array's next index (= its size)
/// appends an element: the value, or an object / array when a key / an index follows.
/// docs/formats.md, "Overrides".
void applyOverride(Json& doc, const Override& o, const std::string& file, const std::string& what = "--set");

/// Builds and validates a RobotModel from a parsed robot document.
RobotModel parseRobot(const Json& doc, const std::string& file);
RobotModel loadRobot(const std::string& path, const std::vector<Override>& overrides = {});

/// The state a scenario puts the robot in.
struct RobotState {
  Eigen::VectorXd q, qdot;                       ///< arm joints, rad or m (and per second), in model.joints order
  double base_x = 0, base_y = 0, base_yaw = 0;   ///< base pose in the world (m, rad)
  double base_vx = 0, base_vy = 0, base_wz = 0;  ///< base velocity in the world (m/s, rad/s)
};

/// A loaded scenario (or a bare robot file, which gives a scenario with q = 0 and no blocks).
struct Scenario {
  std::string name, file;  ///< file: the scenario's path (for messages)
  RobotModel robot;
  RobotState state;
  /// Analysis blocks ("impact", ...) as raw JSON, to be validated by the analysis that reads them.
  std::map<std::string, Json> blocks;
  Json doc;  ///< the scenario document after overrides (robot inline)
  bool is_robot_file = false;
};

/// Refuses a configuration outside the joint limits. A scenario's own q is checked when it is loaded;
/// a robot file used as a config puts every joint at q = 0 and is checked here (by the analyses
/// that need a valid configuration), the error naming the robot file and the joint's /limits.
void checkStateWithinLimits(const Scenario& sc);

/// Names of the analysis blocks a scenario may contain.
const std::vector<std::string>& knownScenarioBlocks();
/// The keys each format accepts at its top level (the scenario's include the analysis blocks): the one
/// table the validators and --set use.
const std::vector<std::string>& scenarioTopLevelKeys();
const std::vector<std::string>& robotTopLevelKeys();

/// Loads a robot or scenario file (told apart by "format"), applying overrides first.
/// Overrides whose path starts with "robot." go to the robot document when a scenario names it by path.
Scenario loadConfig(const std::string& path, const std::vector<Override>& overrides = {});

/// Parses a comma-separated list of numbers ("0,-1.5,2") for --q / --q-deg.
std::vector<double> parseNumberList(const std::string& text, const std::string& option);

}  // namespace hstool
