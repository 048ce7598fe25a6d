// ISO/TS 15066 body model and speed-limit against shared/reference/iso-ts-15066.md and hand checks.
#include <gtest/gtest.h>

#include <cmath>

#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/iso15066.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

struct RegionRef {
  const char* id;
  double f_qs, f_t, k, m_H;  // f_t < 0: not permitted
  std::vector<double> p_qs;  // the specific areas, in the reference's order
};

class IsoTable : public ::testing::TestWithParam<RegionRef> {};

TEST_P(IsoTable, RegionMatchesTheReference) {
  // shared/reference/iso-ts-15066.md, Tables A.2/A.3; transient = 2 x quasi-static (footnote c).
  const RegionRef& ref = GetParam();
  const BodyRegion* r = findBodyRegion(ref.id);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->f_qs_N, ref.f_qs);
  if (ref.f_t < 0) {
    EXPECT_FALSE(r->transientPermitted());
  } else {
    ASSERT_TRUE(r->transientPermitted());
    EXPECT_EQ(*r->f_transient_N, ref.f_t);
  }
  EXPECT_EQ(r->k_N_per_mm, ref.k);
  EXPECT_EQ(r->m_H_kg, ref.m_H);
  ASSERT_EQ(r->areas.size(), ref.p_qs.size());
  for (size_t i = 0; i < ref.p_qs.size(); ++i) {
    EXPECT_EQ(r->areas[i].p_qs_N_per_cm2, ref.p_qs[i]) << r->areas[i].name;
    if (ref.f_t > 0) {
      EXPECT_EQ(*r->pTransient(r->areas[i]), 2 * ref.p_qs[i]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllTwelveRegions, IsoTable,
    ::testing::Values(RegionRef{"skull-forehead", 130, -1, 150, 4.4, {130, 110}}, RegionRef{"face", 65, -1, 75, 4.4, {110}},
                      RegionRef{"neck", 150, 300, 50, 1.2, {140, 210}}, RegionRef{"back-shoulders", 210, 420, 35, 40, {160, 210}},
                      RegionRef{"chest", 140, 280, 25, 40, {120, 170}}, RegionRef{"abdomen", 110, 220, 10, 40, {140}},
                      RegionRef{"pelvis", 180, 360, 25, 40, {210}}, RegionRef{"upper-arm-elbow", 150, 300, 30, 3, {190, 220}},
                      RegionRef{"lower-arm-wrist", 160, 320, 40, 2, {190, 180, 180}},
                      RegionRef{"hand-fingers", 140, 280, 75, 0.6, {300, 270, 280, 220, 200, 260, 260, 200, 190}},
                      RegionRef{"thigh-knee", 220, 440, 50, 75, {250, 220}}, RegionRef{"lower-leg", 130, 260, 60, 75, {220, 210}}));

TEST(Iso15066, TwelveRegionsAndTwentyNineAreas) {
  size_t areas = 0;
  for (const auto& r : isoBodyRegions()) areas += r.areas.size();
  EXPECT_EQ(isoBodyRegions().size(), 12u);
  EXPECT_EQ(areas, 29u);
}

namespace {

Scenario sliderScenario(const Json& block, double qdot = 0.5) {
  // one 10 kg body on a prismatic joint along x: the effective mass along x is 10 kg exactly
  Json robot = Json::parse(R"({"format": "hs-tool/robot/1", "name": "slider",
    "links": [{"name": "c", "mass": 10, "shape": {"type": "box", "size": [0.2, 0.2, 0.2]},
               "cover": {"thickness": 0.1, "stiffness": 5000, "damping": 10}}],
    "joints": [{"name": "x", "type": "prismatic", "parent": "base", "child": "c", "axis": [1, 0, 0]}],
    "tool": {"link": "c", "xyz": [0.1, 0, 0]}})");
  Scenario sc;
  sc.file = "s.json";
  sc.robot = parseRobot(robot, "r.json");
  sc.state.q = Eigen::VectorXd::Zero(1);
  sc.state.qdot = Eigen::VectorXd::Constant(1, qdot);
  sc.blocks["speed_limit"] = block;
  return sc;
}

Json block(std::vector<std::string> regions, bool cover) {
  return Json{{"points", Json::array({Json{{"name", "tool"}, {"normal_world", {1, 0, 0}}, {"cover", cover}}})}, {"regions", regions}};
}

}  // namespace

TEST(SpeedLimit, HandCheckAndTwoMoreRegions) {
  // issue 4 hand check: hand/fingers against m_R = 10 kg: mu = 0.5660 kg, v_max = 280/sqrt(0.5660*75000) = 1.359 m/s.
  // chest: mu = (1/40 + 1/10)^-1 = 8 kg, v_max = 280/sqrt(8*25000) = 0.6261 m/s.
  // lower arm/wrist: mu = (1/2 + 1/10)^-1 = 1.6667 kg, v_max = 320/sqrt(1.6667*40000) = 1.2394 m/s.
  Scenario sc = sliderScenario(block({"hand-fingers", "chest", "lower-arm-wrist"}, false));
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_NEAR(*r.rows[0].m_R_kg, 10.0, 1e-12);
  EXPECT_NEAR(r.rows[0].mu_kg, 0.5660, 5e-5);
  EXPECT_NEAR(*r.rows[0].v_max, 1.359, 5e-4);
  EXPECT_NEAR(r.rows[1].mu_kg, 8.0, 1e-12);
  EXPECT_NEAR(*r.rows[1].v_max, 0.6261, 5e-5);
  EXPECT_NEAR(r.rows[2].mu_kg, 1.6667, 5e-5);
  EXPECT_NEAR(*r.rows[2].v_max, 1.2394, 5e-5);
  EXPECT_NEAR(r.rows[0].speed_m_per_s, 0.5, 1e-12);
  EXPECT_NEAR(r.rows[0].m_R_simple_kg, 5.0, 1e-12);  // M/2 + m_L with M = 10 kg
}

TEST(SpeedLimit, EffectiveMassIsTheMultibodyOneAtAnArmPoint) {
  // The speed-limit m_R is 1/(u^T J M^-1 J^T u) computed here independently from M(q) and J(q).
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/ur3e.json");
  sc.state.q << 0, -2 * M_PI / 3, -M_PI / 2, -5 * M_PI / 6, -M_PI / 2, 0;
  sc.blocks["speed_limit"] = Json{{"points", Json::array({Json{{"normal_world", {0, 0, -1}}}})}, {"regions", {"chest"}}};
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  Multibody mb(sc.robot);
  mb.setState(sc.state);
  Eigen::MatrixXd M = mb.massMatrix();
  Eigen::MatrixXd J = mb.stationJacobian("link6", Eigen::Vector3d::Zero());
  Eigen::Vector3d u(0, 0, -1);
  double inv = (u.transpose() * J * M.inverse() * J.transpose() * u)(0, 0);
  EXPECT_NEAR(*r.rows[0].m_R_kg, 1.0 / inv, 1e-9 / inv);
}

TEST(SpeedLimit, CoverRaisesEveryLimitAndEnergyMatchesFSquaredOver2k) {
  // series stiffness 1/k = 1/k_cover + 1/k_body is softer than the body alone, so v_max is higher;
  // at v_max the transferred energy 0.5 mu v_max^2 equals F^2/(2k) (ISO/TS 15066 A.3).
  Scenario sc = sliderScenario(block({}, true));
  sc.blocks["speed_limit"].erase("regions");
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  ASSERT_EQ(r.rows.size(), 12u);
  for (const auto& row : r.rows) {
    if (!row.f_transient_N) {
      EXPECT_FALSE(row.v_max.has_value()) << row.region;  // never a number
      EXPECT_EQ(row.verdict, "not-permitted");
      continue;
    }
    ASSERT_TRUE(row.v_max_covered && row.v_max_bare);
    EXPECT_GT(*row.v_max_covered, *row.v_max_bare) << row.region;
    EXPECT_NEAR(0.5 * row.mu_kg * *row.v_max * *row.v_max, *row.energy_limit_J, 1e-9 * *row.energy_limit_J) << row.region;
    double k = *row.k_covered_N_per_m;
    EXPECT_NEAR(*row.energy_limit_J, *row.f_transient_N * *row.f_transient_N / (2 * k), 1e-9 * *row.energy_limit_J);
  }
}

TEST(SpeedLimit, ThinCoverBottomsOutAndDampingJumpLimits) {
  // hand check of the covered bound: seed-000-like cover k_c = 800 N/m, t = 0.06 m, c = 100 N s/m on a
  // 10 kg slider against the chest (F_T = 280 N, k_b = 25000 N/m, m_H = 40 kg, mu = 8 kg): the cover
  // bottoms out at F_b = 48 N, so 1/2 mu v^2 = F_b^2/(2 k_s) + (F_T^2 - F_b^2)/(2 k_b) -> v = 0.8672 m/s
  // (k_s = 775.2 N/m), above the bare 0.6261 m/s and below the damping bound F_T / c = 2.8 m/s; with
  // c = 400 N s/m the damping bound binds: 0.7 m/s.
  Scenario sc = sliderScenario(block({"chest"}, true));
  sc.robot.links[0].cover = Cover{0.06, 800, 100};
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  double ks = 1 / (1 / 800.0 + 1 / 25000.0), Fb = 48, mu = 8;
  double v = std::sqrt((Fb * Fb / ks + (280.0 * 280 - Fb * Fb) / 25000) / mu);
  EXPECT_NEAR(*r.rows[0].v_max_covered, v, 1e-12);
  EXPECT_NEAR(v, 0.8672, 1e-4);
  EXPECT_GT(*r.rows[0].v_max_covered, *r.rows[0].v_max_bare);  // the bottomed-out cover still helps
  sc.robot.links[0].cover = Cover{0.06, 800, 400};
  r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  EXPECT_NEAR(*r.rows[0].v_max_covered, 280.0 / 400, 1e-12);
  EXPECT_EQ(r.rows[0].covered_limited_by, "damping jump c v at first touch");
}

TEST(SpeedLimit, PressureLimitWithAContactArea) {
  // p_max A / sqrt(mu k): hand/fingers' weakest area (back of the non-dominant hand, 2 x 190 N/cm^2) over 0.5 cm^2 = 190 N < 280 N.
  Json b = block({"hand-fingers"}, false);
  b["contact_area_cm2"] = 0.5;
  Scenario sc = sliderScenario(b);
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  double mu = 1 / (1 / 0.6 + 1 / 10.0);
  EXPECT_NEAR(*r.rows[0].v_max_pressure, 190 / std::sqrt(mu * 75000), 1e-9);
  EXPECT_NEAR(*r.rows[0].v_max, *r.rows[0].v_max_pressure, 1e-15);
}

TEST(SpeedLimit, BadInput) {
  auto err = [](const Json& b) {
    Scenario sc = sliderScenario(b);
    try {
      parseSpeedLimitOptions(sc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err(block({"chst"}, false)), "s.json: /speed_limit/regions/0: unknown body region 'chst'; did you mean 'chest'?");
  Json b = block({"chest"}, false);
  b["contact_area_cm2"] = 0;
  EXPECT_EQ(err(b), "s.json: /speed_limit/contact_area_cm2: must be > 0 (got 0)");
  // a force limit for a region without a transient limit is refused, never a number
  Json fl = "iso15066:skull-forehead";
  try {
    parseForceLimit(JsonView(fl, "s.json", "/impact/force_limit"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("permits no transient contact for 'skull-forehead'"), std::string::npos);
  }
}

TEST(ImpactWithRegion, RegionSetsMassStiffnessAndLimitAndFaceIsNeverANumber) {
  // chest: m_H = 40 kg, k = 25 N/mm in series with the cover (800 N/m): 1/k = 1/800 + 1/25000;
  // the verdict compares with the transient limit 280 N. face: no transient contact permitted.
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-fixed.json");
  sc.blocks["impact"] =
      Json{{"contact", {{"link", "link3"}, {"distance", 0.5}}}, {"human", {{"region", "chest"}, {"speed", 0.5}}}, {"strategy", "instant"}};
  ImpactOptions o = parseImpactOptions(sc);
  EXPECT_EQ(o.human_mass_kg, 40.0);
  EXPECT_EQ(o.body_stiffness_N_per_m, 25000.0);
  EXPECT_NEAR(o.law.stiffness, 1 / (1 / 800.0 + 1 / 25000.0), 1e-9);
  EXPECT_EQ(o.force_limit_N, 280.0);
  EXPECT_EQ(o.force_limit_source, "iso15066:chest");
  sc.blocks["impact"]["human"]["region"] = "face";
  o = parseImpactOptions(sc);
  EXPECT_TRUE(o.contact_not_permitted);
  ImpactResult r = analyseImpact(sc.robot, sc.state, o);
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(toJson(r)["force_limit_N"].is_null());
  EXPECT_EQ(toJson(r)["verdict"], "fail");
}

TEST(SpeedLimit, FreeDiffDriveBaseKeepsItsNoSlipConstraint) {
  // Issue 14 item 1, hand derivation: seed000-planar3-diffdrive at q = 0, every arm joint locked,
  // base_free: a sideways contact at 0.1 m on link 1 meets I_yaw / d^2 (the base rolls forward and
  // yaws; every mass lies on the heading line, so no v-w coupling), I_yaw = 60.6 kg m^2 about the
  // base origin (box 20 (0.5^2 + 0.4^2)/12, rods 3 (1.5^2)/3, 3/12 + 3 * 2^2, 5/12 + 5 * 3^2): 6060 kg;
  // a forward contact at the tip of link 3 meets the whole 31 kg.
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-diffdrive.json");
  sc.blocks["speed_limit"] =
      Json{{"points", Json::array({Json{{"name", "side"}, {"link", "link1"}, {"distance", 0.1}, {"normal_world", {0, 1, 0}}},
                                   Json{{"name", "tip"}, {"link", "link3"}, {"distance", 1.0}, {"normal_world", {1, 0, 0}}}})},
           {"regions", {"chest"}},
           {"locked", {"j1", "j2", "j3"}},
           {"base_free", true}};
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  ASSERT_EQ(r.rows.size(), 2u);
  const double Iyaw = 20 * (0.25 + 0.16) / 12 + 3 * 2.25 / 3 + (3.0 / 12 + 3 * 4) + (5.0 / 12 + 5 * 9);
  EXPECT_NEAR(*r.rows[0].m_R_kg, Iyaw / 0.01, 1e-9 * Iyaw / 0.01);
  EXPECT_NEAR(*r.rows[1].m_R_kg, 31.0, 1e-9 * 31);
  // review of issue 14, finding 9: with the base free the simple estimate M/2 counts the base and every
  // link (box 20 + rods 3 + 3 + 5 kg = 31 kg: 15.5 kg), not only the links behind an unlocked joint (0)
  EXPECT_NEAR(r.rows[0].m_R_simple_kg, 31.0 / 2, 1e-12);
}

TEST(SpeedLimit, ADirectionNoJointCanMoveIsAWallAndMuIsThePersonsMass) {
  // Review of issue 14, finding 9 (was an analysis error): the planar robot cannot move link 1 along z,
  // so m_R is infinite there (null in the output) and mu = m_H (chest 40 kg, ISO/TS 15066 Table A.3);
  // bare v_max = F / sqrt(mu k) = 280 / sqrt(40 * 25000) = 0.28 m/s (eq. A.6, hand calculation).
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/robots/seed000-planar3-diffdrive.json");
  sc.blocks["speed_limit"] =
      Json{{"points", Json::array({Json{{"name", "up"}, {"link", "link1"}, {"distance", 0.1}, {"normal_world", {0, 0, 1}}}})},
           {"regions", {"chest"}}};
  SpeedLimitResult r = analyseSpeedLimit(sc.robot, {sc.state}, parseSpeedLimitOptions(sc));
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_FALSE(r.rows[0].m_R_kg.has_value());
  EXPECT_DOUBLE_EQ(r.rows[0].mu_kg, 40.0);
  ASSERT_TRUE(r.rows[0].v_max_bare.has_value());
  EXPECT_NEAR(*r.rows[0].v_max_bare, 0.28, 1e-12);
  EXPECT_TRUE(toJson(r)["rows"][0]["m_R_kg"].is_null());
}

TEST(Config, ADiffDriveBaseVelocityAlongTheAxleIsRefused) {
  // Review of issue 14, finding 9: the no-slip constraint (seed 000 eq. 6-7) holds for the initial
  // velocity too: at yaw 90 deg the heading is +y, so vx = 0.3 m/s is all along the axle; vy is allowed.
  const std::string f = std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-link3-hybrid.json";
  const Override robot{"robot", "../robots/seed000-planar3-diffdrive.json"};
  EXPECT_THROW(loadConfig(f, {robot, {"base.yaw_deg", "90"}, {"base.vx", "0.3"}}), InputError);
  EXPECT_THROW(loadConfig(f, {robot, {"base.vy", "0.3"}}), InputError);
  EXPECT_NO_THROW(loadConfig(f, {robot, {"base.yaw_deg", "90"}, {"base.vy", "0.3"}}));
}
