// Loader: every bad input is an InputError naming the file and the JSON path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {

const char* kBase = R"({
  "format": "hs-tool/robot/1", "name": "t",
  "links": [ {"name": "l1", "mass": 2.0, "shape": {"type": "rod", "length": 0.8}},
             {"name": "l2", "mass": 1.5, "shape": {"type": "rod", "length": 0.6}} ],
  "joints": [ {"name": "j1", "parent": "base", "child": "l1"},
              {"name": "j2", "parent": "l1", "child": "l2", "origin": {"xyz": [0.8, 0, 0]}} ]
})";

// Applies --set style overrides to the base robot and returns the error (or "" if it loads).
std::string errorOf(const Json& doc) {
  try {
    parseRobot(doc, "r.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string errorWith(const std::string& path, const std::string& value) {
  Json d = Json::parse(kBase);
  applyOverride(d, {path, value}, "r.json");
  return errorOf(d);
}

}  // namespace

TEST(Loader, BaseRobotLoadsWithShapeInertia) {
  RobotModel r = parseRobot(Json::parse(kBase), "r.json");
  ASSERT_EQ(r.joints.size(), 2u);
  // closed form: uniform rod about its centre, m L^2 / 12; COM at L/2
  EXPECT_NEAR(r.links[0].inertia.izz, 2.0 * 0.64 / 12, 1e-15);
  EXPECT_NEAR(r.links[0].com.x(), 0.4, 1e-15);
  EXPECT_EQ(r.joints[0].mode, JointMode::Active);
}

TEST(Loader, ValueErrorsNameThePath) {
  EXPECT_EQ(errorWith("links.1.mass", "-1"), "r.json: /links/1/mass: must be > 0 (got -1)");
  EXPECT_EQ(errorWith("links.0.mass", "0"), "r.json: /links/0/mass: must be > 0 (got 0)");
  EXPECT_EQ(errorWith("links.0.mass", "\"heavy\""), "r.json: /links/0/mass: expected a number, got a string");
  EXPECT_EQ(errorWith("joints.1.mode", "\"activ\""),
            "r.json: /joints/1/mode: unknown value 'activ'; expected one of: active hybrid passive compliant (did you mean 'active'?)");
  EXPECT_EQ(errorWith("joints.1.parent", "\"l3\""), "r.json: /joints/1/parent: unknown link 'l3'; did you mean 'l1'?");
  Json d = Json::parse(kBase);
  EXPECT_THROW(applyOverride(d, {"links.0.shape.length", "1e999"}, "r.json"), InputError);  // overflow
}

TEST(Loader, UnknownKeyHasDidYouMean) {
  Json d = Json::parse(kBase);
  d["links"][0]["mas"] = 3;
  EXPECT_EQ(errorOf(d), "r.json: /links/0/mas: unknown key 'mas'; did you mean 'mass'?");
}

TEST(Loader, StructuralErrors) {
  Json d = Json::parse(kBase);
  d["links"][1]["name"] = "l1";
  EXPECT_EQ(errorOf(d), "r.json: /links/1/name: duplicate link name 'l1'");

  d = Json::parse(kBase);
  d["joints"][0]["parent"] = "l2";  // l1 <- l2 <- l1: a cycle, nothing reaches the base
  EXPECT_NE(errorOf(d).find("r.json: /joints/0: joint 'j1' is not connected to the base"), std::string::npos) << errorOf(d);

  d = Json::parse(kBase);
  d["joints"][1]["axis"] = {0, 0, 2};
  EXPECT_EQ(errorOf(d), "r.json: /joints/1/axis: must be a unit vector (norm 2), e.g. [0, 0, 1]");

  d = Json::parse(kBase);
  d["joints"][1]["mode"] = "hybrid";
  EXPECT_NE(errorOf(d).find("/joints/1/clutch: a hybrid joint needs"), std::string::npos);

  d = Json::parse(kBase);
  d["links"][0]["inertia"] = {{"ixx", 1}, {"iyy", 1}, {"izz", 3}};
  EXPECT_NE(errorOf(d).find("/links/0/inertia: principal moments violate the triangle inequality"), std::string::npos);
}

TEST(Loader, DegreeKeysConvert) {
  Json d = Json::parse(kBase);
  d["joints"][1]["origin"]["rpy_deg"] = {0, 0, 90};
  d["joints"][1]["limits"] = {{"lower_deg", -90}, {"upper_deg", 45}};
  RobotModel r = parseRobot(d, "r.json");
  EXPECT_NEAR(r.joints[1].limits.lower, -M_PI / 2, 1e-15);
  EXPECT_NEAR(r.joints[1].origin.R(1, 0), 1.0, 1e-15);  // Rz(90 deg) maps x to y
  d["joints"][1]["limits"]["lower"] = -1;
  EXPECT_NE(errorOf(d).find("give either 'lower' (rad) or 'lower_deg', not both"), std::string::npos);
}

TEST(Loader, OverridePaths) {
  Json d = Json::parse(kBase);
  applyOverride(d, {"links.1.mass", "4.5"}, "r.json");
  EXPECT_EQ(d["links"][1]["mass"].get<double>(), 4.5);
  applyOverride(d, {"name", "renamed"}, "r.json");  // bare word -> string
  EXPECT_EQ(d["name"], "renamed");
  try {
    applyOverride(d, {"linkz.1.mass", "1"}, "r.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "r.json: --set linkz.1.mass: no key 'linkz' here; did you mean 'links'?");
  }
  EXPECT_THROW(applyOverride(d, {"links.7.mass", "1"}, "r.json"), InputError);
  EXPECT_THROW(applyOverride(d, {"links", "1"}, "r.json"), InputError);  // not a scalar
  EXPECT_THROW(parseOverride("novalue"), InputError);
}

TEST(Loader, NumberListParsing) {
  auto v = parseNumberList("0,-1.5, 2", "--q");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[1], -1.5);
  EXPECT_THROW(parseNumberList("0,,1", "--q"), InputError);
  EXPECT_THROW(parseNumberList("0,a", "--q"), InputError);
}

TEST(Loader, EditDistanceSuggestions) {
  EXPECT_EQ(editDistance("mass", "mas"), 1u);
  EXPECT_EQ(closest("stifness", {"stiffness", "damping"}), "stiffness");
  EXPECT_EQ(closest("zzzzzz", {"mass"}), "");
}

TEST(Loader, SetCreatesAKeyTheFormatAcceptsAndRefusesOneItDoesNot) {
  // Review of issue 14, finding 5: `--set base.yaw_deg=30` on a scenario without "base" was taken for
  // a typo of "name" (main: "no key 'base' here; did you mean 'name'?"). "base" is a key of the
  // scenario format (its base pose and velocity), so it is created; a key no format level accepts is
  // still a typo, named with the nearest accepted key.
  const std::string S = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-link3-hybrid.json";
  Scenario sc = loadConfig(S, {{"robot", "../robots/seed000-planar3-diffdrive.json"}, {"base.yaw_deg", "30"}, {"base.x", "2"}});
  EXPECT_NEAR(sc.state.base_yaw, M_PI / 6, 1e-12);
  EXPECT_EQ(sc.state.base_x, 2);
  // on the fixed-base robot the base is created and then validated like a written one
  try {
    loadConfig(S, {{"base.yaw_deg", "30"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/base: the robot's base is fixed"), std::string::npos) << e.what();
  }
  try {
    loadConfig(S, {{"bsae.yaw_deg", "30"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no key 'bsae' here; did you mean 'base'?"), std::string::npos) << e.what();
  }
  // a robot file's top level: "tool" and "base" are robot keys, "toll" is not
  Json d = Json::parse(kBase);
  applyOverride(d, {"tool.link", "l2"}, "r.json");
  EXPECT_EQ(d["tool"]["link"], "l2");
  applyOverride(d, {"base.mass", "3"}, "r.json");
  EXPECT_EQ(d["base"]["mass"], 3);
  try {
    applyOverride(d, {"toll.link", "l2"}, "r.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "r.json: --set toll.link: no key 'toll' here; did you mean 'tool'?");
  }
  // the table is the validator's: a key outside it is unknown, with the nearest key of the table
  Json r = Json::parse(kBase);
  r["toll"] = 1;
  EXPECT_NE(errorOf(r).find("/toll: unknown key 'toll'; did you mean 'tool'?"), std::string::npos) << errorOf(r);
}

TEST(Loader, SetBuildsArrayElementsThatAreObjects) {
  // Review of issue 14, finding 5: `--set speed_limit.points.0.link=...` could not build an array
  // element that is an object. The next index of an array (= its size) now appends an object when a
  // key follows it (an array when an index follows); later --set of the same element fill it in.
  const std::string S = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-link3-hybrid.json";
  Scenario sc = loadConfig(S, {{"speed_limit.points.0.link", "link3"},
                               {"speed_limit.points.0.distance", "0.5"},
                               {"speed_limit.points.0.normal_world.0", "0"},
                               {"speed_limit.points.0.normal_world.1", "1"},
                               {"speed_limit.points.0.normal_world.2", "0"},
                               {"speed_limit.points.1.link", "link2"},
                               {"speed_limit.points.1.xyz.0", "0.2"},
                               {"speed_limit.points.1.xyz.1", "0"},
                               {"speed_limit.points.1.xyz.2", "0"}});
  const Json& pts = sc.blocks.at("speed_limit")["points"];
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0]["link"], "link3");
  EXPECT_EQ(pts[0]["distance"], 0.5);
  EXPECT_EQ(pts[0]["normal_world"], Json::array({0, 1, 0}));
  EXPECT_EQ(pts[1]["xyz"], Json::array({0.2, 0, 0}));
  // out of order is still refused, and says which index comes next
  try {
    loadConfig(S, {{"speed_limit.points.1.link", "link3"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'1' is not an index of this array of 0 (elements are added in order: the next is 0)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Topology, ParentJointsSubtreesAndChainsAreTheTreesOwn) {
  // The one tree walk (issue 16): UR3e is a serial chain j0 (on the base) ... j5, so joint k's parent
  // joint is k - 1, k is in the subtree of j iff k >= j, and the chain of j5 is 5, 4, ..., 0 (read
  // off the robot file). A model assembled by hand without buildTopology gives the same answers.
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  const RobotModel& r = sc.robot;
  ASSERT_EQ(r.parent_joint.size(), 6u);
  RobotModel by_hand = r;
  by_hand.parent_joint.clear();
  for (const RobotModel* m : {&r, static_cast<const RobotModel*>(&by_hand)}) {
    for (int k = 0; k < 6; ++k) {
      EXPECT_EQ(m->parentJoint(k), k - 1);
      for (int j = 0; j < 6; ++j) EXPECT_EQ(m->inSubtree(j, k), k >= j) << j << " " << k;
    }
    EXPECT_EQ(m->chainToBase(5), (std::vector<int>{5, 4, 3, 2, 1, 0}));
    EXPECT_TRUE(m->chainToBase(-1).empty());
  }
}
