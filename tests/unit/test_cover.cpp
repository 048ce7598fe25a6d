// cover-thickness: seed 000 sec. 4.1 rule, simulated compression, CGAL clearances against closed forms.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "hstool/analyses/cover.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/geometry/geometry.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {
Scenario seed000(const Json& cover_block) {
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-fixed.json");
  sc.file = "s.json";
  sc.blocks["impact"] =
      Json{{"contact", {{"link", "link3"}, {"distance", 0.5}}}, {"human", {{"mass", 50}, {"speed", 0.5}}}, {"strategy", "hybrid"}};
  sc.blocks["cover_thickness"] = cover_block;
  return sc;
}
}  // namespace

TEST(CoverThickness, KinematicBoundIsReleaseTimesSpeed) {
  // seed 000 sec. 4.1: 0.045 s x 0.5 m/s = 0.0225 m exactly
  Scenario sc = seed000(Json{{"links", {"link3"}}, {"speeds", {0.5}}, {"distances", {0.5}}, {"clearance", false}});
  CoverThicknessResult r = analyseCoverThickness(sc.robot, sc.state, parseCoverThicknessOptions(sc));
  ASSERT_EQ(r.links.size(), 1u);
  ASSERT_TRUE(r.links[0].kinematic_thickness_m.has_value());
  EXPECT_DOUBLE_EQ(*r.links[0].kinematic_thickness_m, 0.0225);
}

TEST(CoverThickness, DynamicCompressionIsTheImpactOneAndTheClosedForm) {
  // governing case = the impact subcommand's max_compression_m for that case; with instant release
  // the single free link 3 is the reduced-mass oscillator: at l = 0.7 m, mu = 3.1847 kg,
  // max compression 11.679 mm (closed form, tests/cli/expected/closed_form_seed000.py); the simulation
  // keeps the link's finite rotation, within 0.1 %.
  Scenario sc =
      seed000(Json{{"links", {"link3"}}, {"speeds", {0.5}}, {"distances", {0.7}}, {"strategies", {"instant"}}, {"clearance", false}});
  CoverThicknessResult r = analyseCoverThickness(sc.robot, sc.state, parseCoverThicknessOptions(sc));
  const CoverLinkResult& l = r.links[0];
  Scenario si = sc;
  si.blocks["impact"]["contact"]["distance"] = 0.7;
  si.blocks["impact"]["strategy"] = "instant";
  ImpactResult ir = analyseImpact(si.robot, si.state, parseImpactOptions(si));
  EXPECT_EQ(l.dynamic_compression_m, ir.max_compression_m);
  EXPECT_NEAR(l.dynamic_compression_m, 0.01167886461, 1e-3 * 0.01167886461);
  EXPECT_NEAR(l.recommended_thickness_m, l.dynamic_compression_m / 0.7, 1e-15);  // default usable ratio 0.7
}

TEST(Geometry, ParallelCylindersClearanceIsDistanceMinusRadiiAndThicknesses) {
  // closed form: two parallel cylinders (radii 0.04, 0.03) with axes 0.5 m apart, covers 0.02 and 0.01 m:
  // clearance = 0.5 - 0.04 - 0.03 - 0.02 - 0.01 = 0.40 m
  Shape cyl;
  cyl.type = ShapeType::Cylinder;
  cyl.length = 1.0;
  cyl.radius = 0.04;
  Shape cyl2 = cyl;
  cyl2.radius = 0.03;
  ConvexCore a = *shapeCore(cyl);
  ConvexCore b = transformed(*shapeCore(cyl2), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0.5, 0));
  EXPECT_NEAR(clearance(a, 0.02, b, 0.01), 0.40, 1e-6);
  // rotated about their common direction: still 0.5 m apart
  Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ConvexCore c = transformed(*shapeCore(cyl2), R, Eigen::Vector3d(-0.3, 0.5 * std::cos(0.2), 0.5 * std::sin(0.2)));
  EXPECT_NEAR(clearance(a, 0.02, c, 0.01), 0.40, 1e-6);
}

TEST(Geometry, BoxesClearanceIsEdgeDistanceMinusThicknesses) {
  // unit cubes centred at (0,0,0) and (3, 2.5, 0.3): gaps 2 (x) and 1.5 (y), z overlapping, so the
  // nearest features are parallel edges sqrt(2^2 + 1.5^2) = 2.5 m apart; covers 0.05 + 0.1
  Shape box;
  box.type = ShapeType::Box;
  box.size = Eigen::Vector3d(1, 1, 1);
  ConvexCore a = *shapeCore(box);
  ConvexCore b = transformed(*shapeCore(box), Eigen::Matrix3d::Identity(), Eigen::Vector3d(3, 2.5, 0.3));
  EXPECT_NEAR(clearance(a, 0.05, b, 0.1), 2.5 - 0.15, 1e-6);
  EXPECT_NEAR(hullDistance(a.vertices, a.vertices), 0.0, 1e-12);  // intersecting: 0
}

TEST(CoverThickness, NotesCarryEachHitsWarnings) {
  // a 1 m/s hit 0.3 m along link 3 with the clutch released swings the link far (impact warns that
  // its contact model assumes small rotations): the recommendation's notes carry that hit's warnings
  Scenario sc = seed000(Json{{"links", {"link3"}}, {"speeds", {1.0}}, {"distances", {0.3}}, {"clearance", false}});
  const CoverThicknessOptions o = parseCoverThicknessOptions(sc);
  CoverThicknessResult r = analyseCoverThickness(sc.robot, sc.state, o);
  ASSERT_EQ(o.hits.size(), 1u);
  const ImpactResult ir = analyseImpact(sc.robot, sc.state, o.hits[0].io);  // the same hit, run alone
  ASSERT_FALSE(ir.warnings.empty());
  const auto& notes = r.links[0].notes;
  for (const auto& w : ir.warnings)
    EXPECT_NE(std::find(notes.begin(), notes.end(), "hit at 0.3 m, 1 m/s, 50 kg (hybrid): " + w), notes.end()) << w;
}

TEST(CoverThickness, BadInput) {
  auto err = [](Json blk) {
    Scenario sc = seed000(blk);
    try {
      parseCoverThicknessOptions(sc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err(Json{{"usable_ratio", 0}}), "s.json: /cover_thickness/usable_ratio: must be in (0, 1] (got 0)");
  EXPECT_EQ(err(Json{{"usable_ratio", -0.5}}), "s.json: /cover_thickness/usable_ratio: must be in (0, 1] (got -0.5)");
  EXPECT_EQ(err(Json{{"speeds", {{"from", 0.5}, {"to", 0.1}, {"step", 0.1}}}}),
            "s.json: /cover_thickness/speeds: empty range: to (0.1) < from (0.5)");
  EXPECT_EQ(err(Json{{"speeds", Json::array()}}), "s.json: /cover_thickness/speeds: empty list: give at least one value");
  // a covered link without geometry when clearance is asked for
  Scenario sc = seed000(Json::object());
  sc.robot.links[0].shape = Shape{};
  try {
    parseCoverThicknessOptions(sc);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/cover_thickness/clearance: link 'link1' has a cover but no shape"), std::string::npos);
  }
}
