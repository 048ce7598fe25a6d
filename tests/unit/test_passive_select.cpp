// passive-select: seed 004 sec. 4.1 statements, an independent planar solve, seed 000's distance rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {

// Independent planar model of seed 004 Table 1 (not the implementation): coordinates
// [x, y, theta, q1, q2, q3] at a posture q (joint angles about z; the stretched one by default); base 500 kg, Izz 100 kg m^2, plus the
// locked reaction wheel (1 kg at the base centre, spin inertia 0.1); links 10 kg, Izz 1.05 kg m^2 about their centres, 1 m, mounted at
// (0.5, 0). M = sum m Jv^T Jv + I Jw^T Jw; partition: theta and the active joints have zero acceleration, x, y and the passive joint are
// free.
struct PlanarModel {
  Eigen::Matrix<double, 6, 6> M;
  Eigen::Matrix<double, 2, 6> Jtool;  // tool point velocity
  Eigen::Matrix<double, 1, 6> Jw3;    // link 3 angular velocity
};
PlanarModel planarModel(const Eigen::Vector3d& q, double m_base, double I_base) {
  auto perp = [](Eigen::Vector2d v) { return Eigen::Vector2d(-v.y(), v.x()); };
  Eigen::Vector2d joint[3], dir[3];
  double ang = 0;
  Eigen::Vector2d p(0.5, 0);
  for (int i = 0; i < 3; ++i) {
    ang += q[i];
    joint[i] = p;
    dir[i] = Eigen::Vector2d(std::cos(ang), std::sin(ang));
    p += dir[i];
  }
  auto Jv = [&](Eigen::Vector2d pt, int upto) {  // point on link `upto` (-1: base)
    Eigen::Matrix<double, 2, 6> J = Eigen::Matrix<double, 2, 6>::Zero();
    J.col(0) << 1, 0;
    J.col(1) << 0, 1;
    J.col(2) = perp(pt);
    for (int j = 0; j <= upto; ++j) J.col(3 + j) = perp(pt - joint[j]);
    return J;
  };
  auto Jw = [](int upto) {
    Eigen::Matrix<double, 1, 6> J = Eigen::Matrix<double, 1, 6>::Zero();
    J(2) = 1;
    for (int j = 0; j <= upto; ++j) J(3 + j) = 1;
    return J;
  };
  PlanarModel pm;
  pm.M = m_base * Jv({0, 0}, -1).transpose() * Jv({0, 0}, -1) + I_base * Jw(-1).transpose() * Jw(-1);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d c = joint[i] + 0.5 * dir[i];
    pm.M += 10 * Jv(c, i).transpose() * Jv(c, i) + 1.05 * Jw(i).transpose() * Jw(i);
  }
  pm.Jtool = Jv(joint[2] + dir[2], 2);
  pm.Jw3 = Jw(2);
  return pm;
}

struct PlanarSolve {
  double reaction = 0;  // N m about z the attitude control supplies
  Eigen::Matrix<double, 6, 1> acc = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector2d tool_accel = Eigen::Vector2d::Zero();
  double tool_alpha = 0;
};
// extra: a generalized force added at the coordinates (e.g. a friction torque at a passive joint)
PlanarSolve planarSolve(const Eigen::Vector3d& q, const std::vector<int>& passive, double fx, double fy, double tz, double m_base = 501,
                        double I_base = 100.1, const Eigen::Matrix<double, 6, 1>& extra = Eigen::Matrix<double, 6, 1>::Zero()) {
  const PlanarModel pm = planarModel(q, m_base, I_base);
  const Eigen::Matrix<double, 6, 6>& M = pm.M;
  Eigen::Matrix<double, 6, 1> f = pm.Jtool.transpose() * Eigen::Vector2d(fx, fy) + pm.Jw3.transpose() * tz + extra;
  std::vector<int> U = {0, 1};
  for (int p : passive) U.push_back(3 + p);
  Eigen::MatrixXd Muu(U.size(), U.size());
  Eigen::VectorXd fu(U.size());
  for (size_t a = 0; a < U.size(); ++a) {
    fu[static_cast<Eigen::Index>(a)] = f[U[a]];
    for (size_t b = 0; b < U.size(); ++b) Muu(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = M(U[a], U[b]);
  }
  Eigen::VectorXd au = Muu.lu().solve(fu);
  PlanarSolve r;
  for (size_t a = 0; a < U.size(); ++a) r.acc[U[a]] = au[static_cast<Eigen::Index>(a)];
  r.reaction = (M * r.acc - f)[2];  // the generalized force the attitude control supplies about z
  r.tool_accel = pm.Jtool * r.acc;
  r.tool_alpha = (pm.Jw3 * r.acc)(0);
  return r;
}

double planarReactionTorque(const std::vector<int>& passive, double fx, double fy, double tz, double m_base = 501, double I_base = 100.1) {
  return planarSolve(Eigen::Vector3d::Zero(), passive, fx, fy, tz, m_base, I_base).reaction;
}

}  // namespace

namespace {

Scenario seed004() {
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed004-passive-select.json");
  return sc;
}

double reaction(const Scenario& sc, std::vector<int> passive, double fx, double fy, double tz) {
  Eigen::Matrix<double, 6, 1> w;
  w << fx, fy, 0, 0, 0, tz;
  return wrenchResponse(sc.robot, sc.state, passive, w).base_torque.z();
}

}  // namespace

TEST(PassiveSelect, Seed004UnitTorqueAllActiveIsExactlyOne) {
  // seed 004 sec. 4.1 / issue 6: with every joint active the arm is rigid, the base translates freely
  // and a unit torque at the tool needs exactly 1 N m from the wheel.
  Scenario sc = seed004();
  EXPECT_NEAR(std::abs(reaction(sc, {}, 0, 0, 1)), 1.0, 1e-12);
  EXPECT_NEAR(reaction(sc, {}, 0, 0, 1), planarReactionTorque({}, 0, 0, 1), 1e-9);
}

TEST(PassiveSelect, Seed004TorqueJoint1PassiveSmallerJoint3PassiveLarger) {
  // seed 004 sec. 4.1: joint 1 passive lowers the wheel torque for a tool torque, joint 3 raises it.
  Scenario sc = seed004();
  double r1 = reaction(sc, {0}, 0, 0, 1), r3 = reaction(sc, {2}, 0, 0, 1);
  EXPECT_LT(std::abs(r1), 1.0);
  EXPECT_GT(std::abs(r3), 1.0);
  // numbers of this model (0.2445, 3.4206 N m), cross-checked against the hand-written planar solve
  EXPECT_NEAR(std::abs(r1), 0.244468951, 1e-6);
  EXPECT_NEAR(std::abs(r3), 3.420606973, 1e-6);
  for (int p = 0; p < 3; ++p) EXPECT_NEAR(reaction(sc, {p}, 0, 0, 1), planarReactionTorque({p}, 0, 0, 1), 1e-9) << "joint " << p + 1;
}

TEST(PassiveSelect, Seed004UnitForceAlongYEveryPassiveJointReducesTheReaction) {
  // seed 004 sec. 4.1: for a force along y every single passive joint lowers the reaction torque.
  Scenario sc = seed004();
  double all = std::abs(reaction(sc, {}, 0, 1, 0));
  EXPECT_NEAR(reaction(sc, {}, 0, 1, 0), planarReactionTorque({}, 0, 1, 0), 1e-9);
  for (int p = 0; p < 3; ++p) {
    double r = reaction(sc, {p}, 0, 1, 0);
    EXPECT_LT(std::abs(r), all) << "joint " << p + 1;
    EXPECT_NEAR(r, planarReactionTorque({p}, 0, 1, 0), 1e-9) << "joint " << p + 1;
  }
  PassiveSelectResult res = analysePassiveSelect(sc, parsePassiveSelectOptions(sc, 0, {0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(res.selected_reaction, "j1");
}

TEST(PassiveSelect, DistanceRuleChoosesAProximalJointForAContactNearTheJoint) {
  // seed 000 sec. 2.2.3: l > l_lim switches joint i, otherwise the nearest proximal joint whose
  // distance to the contact point meets l_lim (the stretched seed-000 arm: joint 2 is 1.2 m away).
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-passive-select.json");
  sc.blocks["passive_select"]["contact"] = {{"link", "link3"}, {"distance", 0.2}};
  sc.blocks["passive_select"]["l_lim"] = 0.3;
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  EXPECT_EQ(r.selected_distance_rule, "j2");
  sc.blocks["passive_select"]["contact"]["distance"] = 0.5;
  r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  EXPECT_EQ(r.selected_distance_rule, "j3");
}

TEST(PassiveSelect, SimulatedCriterionUsesTheImpactNumbers) {
  // the peak force of candidate j3 is the impact subcommand's for j3 released at the same contact
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-passive-select.json");
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  ImpactOptions io = parseImpactOptions(sc);
  ImpactResult ir = analyseImpact(sc.robot, sc.state, io);
  const PassiveCandidate* j3 = nullptr;
  for (const auto& c : r.candidates)
    if (c.name == "j3") j3 = &c;
  ASSERT_NE(j3, nullptr);
  EXPECT_EQ(*j3->peak_force_N, ir.peak_force_N);
  EXPECT_FALSE(r.candidates[0].rank_simulated);  // the all-active baseline is not ranked
}

TEST(PassiveSelect, CandidatesCarryTheirSimulatedImpactsWarnings) {
  // a hit 0.2 m along link 3: releasing j3 lets the link swing far (the impact subcommand warns about
  // the small-rotation contact model); the ranking on that simulation must carry the same warning
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-passive-select.json",
                           {parseOverride("impact.contact.distance=0.2")});
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  ImpactOptions io = parseImpactOptions(sc);
  io.release_joint = sc.robot.jointIndex("j3");
  io.strategy = ImpactStrategy::Instant;
  const ImpactResult ir = analyseImpact(sc.robot, sc.state, io);
  ASSERT_FALSE(ir.warnings.empty());
  for (const auto& w : ir.warnings)
    EXPECT_NE(std::find(r.warnings.begin(), r.warnings.end(), "simulated impact of candidate 'j3': " + w), r.warnings.end()) << w;
}

TEST(PassiveSelect, BadInput) {
  Scenario sc = seed004();
  sc.blocks["passive_select"] = Json{{"contact", {{"link", "link9"}, {"distance", 0.5}}}};
  EXPECT_THROW(parsePassiveSelectOptions(sc), InputError);
  sc.blocks["passive_select"] = Json{{"wrench", {1, 2, 3}}};
  try {
    parsePassiveSelectOptions(sc);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/passive_select/wrench: expected an array of 6 numbers, got 3"), std::string::npos);
  }
  sc.blocks["passive_select"] = Json::object();
  EXPECT_THROW(parsePassiveSelectOptions(sc, 4), InputError);  // 4 > 3 joints
}

TEST(PassiveSelect, Seed004WorstCaseIsOverThePlanarWrenchesAndRanksAsThePlanarSolve) {
  // issue 14 item 3: the planar free-floating arm of seed 004 is loaded by the plane's unit forces
  // along x and y and the unit moment about z (seed 004 sec. 4.1); before, the min-max over all six
  // picked the out-of-plane Fz (3.387 N m about y for every candidate, j1 and j2 tied).
  // Reference: the hand-written planar solve above (planarReactionTorque, seed 004 Table 1),
  // worst = max over {Fx, Fy, Mz} of |reaction about z|.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");  // rank by the worst case, not by the shipped wrench
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  ASSERT_EQ(r.wrench_set.wrenches.size(), 3u);
  EXPECT_EQ(r.wrench_set.wrenches[0].name, "Fx");
  EXPECT_EQ(r.wrench_set.wrenches[1].name, "Fy");
  EXPECT_EQ(r.wrench_set.wrenches[2].name, "Mz");
  const std::vector<std::vector<int>> sets = {{}, {0}, {1}, {2}};
  ASSERT_EQ(r.candidates.size(), sets.size());
  std::vector<double> worst;
  for (size_t i = 0; i < sets.size(); ++i) {
    const double w = std::max({std::abs(planarReactionTorque(sets[i], 1, 0, 0)), std::abs(planarReactionTorque(sets[i], 0, 1, 0)),
                               std::abs(planarReactionTorque(sets[i], 0, 0, 1))});
    worst.push_back(w);
    EXPECT_NEAR(r.candidates[i].reaction_worst, w, 1e-9) << r.candidates[i].name;
    EXPECT_NEAR(r.candidates[i].reaction_worst_resisted, w, 1e-9) << r.candidates[i].name;  // all about z: the wheel's axis
    EXPECT_TRUE(r.candidates[i].unresisted.empty()) << r.candidates[i].name;
    EXPECT_FALSE(r.candidates[i].reaction_worst_normalized);  // the paper gives no saturation torque
  }
  // the planar solve's numbers: all active 3.387 (Fy), j1 0.2445 (Mz), j2 1.0815 (Mz), j3 3.4206 (Mz)
  EXPECT_NEAR(worst[1], 0.244468951, 1e-6);
  EXPECT_NEAR(worst[2], 1.081479, 1e-5);
  EXPECT_NEAR(worst[3], 3.420606973, 1e-6);
  // ranks as the planar solve orders the candidates (the all-active baseline is not ranked)
  for (size_t i = 1; i < sets.size(); ++i) {
    int rank = 1;
    for (size_t k = 1; k < sets.size(); ++k) rank += worst[k] < worst[i] ? 1 : 0;
    EXPECT_EQ(r.candidates[i].rank_reaction, rank) << r.candidates[i].name;
  }
  EXPECT_EQ(r.selected_reaction, "j1");
  EXPECT_EQ(r.reaction_ranked_by, "reaction_worst_resisted_Nm_per_unit");
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("'rw_z' has no max_torque: reaction_worst_normalized is null"), std::string::npos);
}

TEST(PassiveSelect, WorstCaseNormalizedByTheWheelSaturationAndUnresistedComponentsReported) {
  // issue 14 item 3: each component is divided by the saturation of the wheel that resists it
  // (seed 004 eq. 23); components no wheel resists are reported, not divided.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  sc.robot.base.reaction_wheels[0].max_torque = 0.5;  // N m, a test value
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  EXPECT_EQ(r.reaction_ranked_by, "reaction_worst_normalized");
  const std::vector<std::vector<int>> sets = {{}, {0}, {1}, {2}};
  for (size_t i = 0; i < sets.size(); ++i) {
    const double w = std::max({std::abs(planarReactionTorque(sets[i], 1, 0, 0)), std::abs(planarReactionTorque(sets[i], 0, 1, 0)),
                               std::abs(planarReactionTorque(sets[i], 0, 0, 1))});
    ASSERT_TRUE(r.candidates[i].reaction_worst_normalized);
    EXPECT_NEAR(*r.candidates[i].reaction_worst_normalized, w / 0.5, 1e-9);
  }
  // all six explicitly: the out-of-plane torques have no wheel. Closed forms (the arm cannot move out
  // of its plane, so the whole robot is one rigid body that translates freely with its attitude held):
  // a unit Mx needs 1 N m about x; a unit Fz at the tool needs |(r_tool - r_G) x F| = 3.5 - 60/531 m
  // about y (G: 501 kg at the base centre, 10 kg at x = 1, 2, 3 m; the tool at 3.5 m).
  sc.blocks["passive_select"]["worst_case_wrenches"] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  EXPECT_EQ(r.wrench_set.reason, "the scenario's passive_select.worst_case_wrenches");
  for (size_t i = 0; i < sets.size(); ++i) {
    const auto& u = r.candidates[i].unresisted;
    ASSERT_EQ(u.size(), 2u) << r.candidates[i].name;
    EXPECT_EQ(u[0].component, "Mx");
    EXPECT_NEAR(u[0].worst_Nm_per_unit, 1.0, 1e-9);
    EXPECT_EQ(u[1].component, "My");
    EXPECT_NEAR(u[1].worst_Nm_per_unit, 3.5 - 60.0 / 531.0, 1e-9);
    const double w = std::max({std::abs(planarReactionTorque(sets[i], 1, 0, 0)), std::abs(planarReactionTorque(sets[i], 0, 1, 0)),
                               std::abs(planarReactionTorque(sets[i], 0, 0, 1))});
    EXPECT_NEAR(*r.candidates[i].reaction_worst_normalized, w / 0.5, 1e-9);  // the out-of-plane wrenches load no wheel
  }
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("unresisted") != std::string::npos;
  EXPECT_TRUE(warned);
  sc.blocks["passive_select"]["worst_case_wrenches"] = {"Fx", "Fq"};
  EXPECT_THROW(parsePassiveSelectOptions(sc), InputError);
}

TEST(PassiveSelect, TheWrenchSetFollowsTheModel) {
  // planar: the seed-000 arm (joints about z, no gravity) and seed 004; spatial: the UR3e (its
  // shoulder turns about a horizontal axis) and the seed-004 arm with gravity along z
  Scenario s0 = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed000-passive-select.json");
  WrenchSet w0 = worstCaseWrenches(s0.robot, s0.state, parsePassiveSelectOptions(s0));
  ASSERT_EQ(w0.wrenches.size(), 3u);
  EXPECT_EQ(w0.wrenches[2].name, "Mz");
  Scenario ur = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/ur3e-q1.json");
  WrenchSet wu = worstCaseWrenches(ur.robot, ur.state, PassiveSelectOptions{});
  EXPECT_EQ(wu.wrenches.size(), 6u);
  EXPECT_EQ(wu.reason.rfind("spatial robot", 0), 0u);
  Scenario s4 = seed004();
  s4.robot.gravity = Eigen::Vector3d(0, 0, -9.81);
  EXPECT_EQ(worstCaseWrenches(s4.robot, s4.state, PassiveSelectOptions{}).wrenches.size(), 6u);
  s4.robot.gravity = Eigen::Vector3d(0, -9.81, 0);  // in the plane: still planar
  EXPECT_EQ(worstCaseWrenches(s4.robot, s4.state, PassiveSelectOptions{}).wrenches.size(), 3u);
}

TEST(PassiveSelect, PlanarDependsOnTheJointAxesAndGravityNotOnTheWheels) {
  // Review of issue 14, finding 2: seed 004's planar arm on a base with reaction wheels about x, y and
  // z was classed "spatial" (six wrenches, the out-of-plane Fz tying the candidates again). The plane
  // comes from the joint axes (all about z) and gravity (zero): the loads are Fx, Fy, Mz, every
  // reaction is about z, and the ranks are the hand-written planar solve's (j1, j2, j3). The two added
  // wheels (copies of rw_z: 1 kg at the base centre, transverse inertia 0.05 kg m^2 about z each) make
  // the planar solve's base 503 kg and 100.2 kg m^2.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  for (const char* ax : {"x", "y"}) {
    ReactionWheel w = sc.robot.base.reaction_wheels[0];
    w.name = std::string("rw_") + ax;
    w.axis = ax[0] == 'x' ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    sc.robot.base.reaction_wheels.push_back(w);
  }
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  ASSERT_EQ(r.wrench_set.wrenches.size(), 3u);
  EXPECT_EQ(r.wrench_set.reason.rfind("planar robot", 0), 0u) << r.wrench_set.reason;
  const std::vector<std::vector<int>> sets = {{}, {0}, {1}, {2}};
  for (size_t i = 0; i < sets.size(); ++i) {
    const double w = std::max({std::abs(planarReactionTorque(sets[i], 1, 0, 0, 503, 100.2)),
                               std::abs(planarReactionTorque(sets[i], 0, 1, 0, 503, 100.2)),
                               std::abs(planarReactionTorque(sets[i], 0, 0, 1, 503, 100.2))});
    EXPECT_NEAR(r.candidates[i].reaction_worst_resisted, w, 1e-9) << r.candidates[i].name;
    EXPECT_TRUE(r.candidates[i].unresisted.empty());
  }
  EXPECT_EQ(r.candidates[1].rank_reaction, 1);
  EXPECT_EQ(r.candidates[2].rank_reaction, 2);
  EXPECT_EQ(r.candidates[3].rank_reaction, 3);
  EXPECT_EQ(r.selected_reaction, "j1");
  for (const auto& c : r.candidates) EXPECT_TRUE(c.tied_reaction.empty()) << c.name;
}

TEST(PassiveSelect, TiedRanksAreFlaggedAndWarned) {
  // Review of issue 14, finding 2: the same three-wheel robot loaded by all six unit wrenches. Every
  // component is resisted; a unit Fz at the tool needs 3.5 - 60/533 m = 3.387 N m about y for j1 and
  // for j2 passive (their axes are about z: the arm takes Fz as a rigid body, closed form as in the
  // saturation test above, with the two added 1 kg wheels), more than their planar worst cases
  // (0.24, 1.08), so j1 and j2 tie; j3's planar 3.42 N m is larger: rank 3.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  sc.blocks["passive_select"]["worst_case_wrenches"] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  for (const char* ax : {"x", "y"}) {
    ReactionWheel w = sc.robot.base.reaction_wheels[0];
    w.name = std::string("rw_") + ax;
    w.axis = ax[0] == 'x' ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    sc.robot.base.reaction_wheels.push_back(w);
  }
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  const double lever = 3.5 - 60.0 / 533.0;
  EXPECT_NEAR(r.candidates[1].reaction_worst_resisted, lever, 1e-9);
  EXPECT_NEAR(r.candidates[2].reaction_worst_resisted, lever, 1e-9);
  EXPECT_NEAR(r.candidates[3].reaction_worst_resisted, std::abs(planarReactionTorque({2}, 0, 0, 1, 503, 100.2)), 1e-9);
  ASSERT_EQ(r.candidates[1].tied_reaction, std::vector<std::string>{"j2"});
  ASSERT_EQ(r.candidates[2].tied_reaction, std::vector<std::string>{"j1"});
  EXPECT_TRUE(r.candidates[3].tied_reaction.empty());
  EXPECT_EQ(r.candidates[3].rank_reaction, 3);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("tied on the rank_reaction ranking") != std::string::npos;
  EXPECT_TRUE(warned);
  OJson j = toJson(r);
  EXPECT_EQ(j["candidates"][1]["rank_reaction_tied_with"], OJson::array({"j2"}));
}

TEST(PassiveSelect, TheUnresistedTorqueRanksFirst) {
  // Review of issue 14, finding 3: seed 004 with joint 2 turned about y (z wheel only; no longer
  // planar: six wrenches). A unit moment My at the tool, or a unit Fz, loads the base attitude about y,
  // which no wheel resists. Hand derivation for j2 passive (Lagrange, small motions from rest, the
  // attitude held, the base translation free): the proximal body (base 500 + wheel 1 + link 1 10 kg =
  // 511 kg, its first mass moment about the origin 10 kg x 1 m) translates along z (z), the outboard
  // body B (links 2 and 3, 20 kg, centre at x = 2.5 m, I_yy about its centre 2 x 1.041667 + 2 x 10 x
  // 0.5^2) turns about j2 at x = 1.5 m (theta, about y: a point d beyond j2 moves by -theta d along z).
  //   [[531, -20], [-20, 20 + I_B]] [z'', theta''] = [Q_z, Q_theta]
  // unit My at the tool: Q = (0, 1); unit Fz: Q = (1, -2). The attitude torque about y from the
  // angular momentum balance about the origin: T_y + M_ext = -10 z'' - 2.5 * 20 (z'' - theta'') + I_B theta''
  // with M_ext = 1 (My) or -3.5 (Fz at x = 3.5 m). For j1 (and j3, and all active) passive about z,
  // Fz meets a rigid body: 3.5 - 60/531 = 3.387 N m about y. So the unresisted worst is 1.082 N m for j2
  // and 3.387 for j1: j2 ranks first, although j1's resisted reaction is lower.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  sc.robot.joints[1].axis = Eigen::Vector3d::UnitY();
  const double IB = 2 * 1.041667 + 2 * 10 * 0.25;
  Eigen::Matrix2d A;
  A << 531, -20, -20, 20 + IB;
  auto Ty = [&](double Qz, double Qt, double Mext) {
    const Eigen::Vector2d a = A.inverse() * Eigen::Vector2d(Qz, Qt);
    return -10 * a[0] - 50 * (a[0] - a[1]) + IB * a[1] - Mext;
  };
  const double j2_worst = std::max(std::abs(Ty(0, 1, 1)), std::abs(Ty(1, -2, -3.5)));  // 1.082 (My)
  PassiveSelectResult r = analysePassiveSelect(sc, parsePassiveSelectOptions(sc));
  ASSERT_EQ(r.wrench_set.wrenches.size(), 6u);
  const PassiveCandidate& j1 = r.candidates[1];
  const PassiveCandidate& j2 = r.candidates[2];
  EXPECT_NEAR(j1.unresisted_worst, 3.5 - 60.0 / 531.0, 1e-9);
  EXPECT_NEAR(j2.unresisted_worst, j2_worst, 1e-6);
  EXPECT_NEAR(j2_worst, 1.082, 5e-4);
  EXPECT_LT(j1.reaction_worst_resisted, j2.reaction_worst_resisted);  // the resisted part alone would pick j1
  EXPECT_EQ(r.selected_reaction, "j2");
  EXPECT_EQ(j2.rank_reaction, 1);
  EXPECT_EQ(r.reaction_ranked_by, "unresisted_worst_Nm_per_unit, then reaction_worst_resisted_Nm_per_unit");
  EXPECT_NE(r.reaction_ranking_reason.find("unresisted"), std::string::npos);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("would select j1") != std::string::npos;
  EXPECT_TRUE(warned);
}

// ---- issue 21, seed 004: the configuration sweep (Figs. 4-5), the online selection (sec. 4.2,
// Fig. 7), the passive joints' friction (eq. 12)

namespace {

std::vector<RobotState> j2Sweep(const Scenario& sc, const std::vector<double>& deg, std::vector<double>& x) {
  std::vector<RobotState> states;
  for (double d : deg) {
    RobotState s = sc.state;
    s.q[1] = d * M_PI / 180;
    states.push_back(s);
    x.push_back(d);
  }
  return states;
}

}  // namespace

TEST(PassiveSelect, Seed004SweepPointsEqualThePlanarSolveAtTheirAngles) {
  // Figs. 4-5: the sweep's reaction (signed, about z) and tool acceleration along the wrench, per
  // candidate and unit wrench (Fx, Fy, Mz), at every point; reference: the hand-written planar solve
  // (planarSolve, seed 004 Table 1) at the same joint angles, and the single-configuration analysis.
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  const PassiveSelectOptions o = parsePassiveSelectOptions(sc);
  std::vector<double> x;
  const std::vector<RobotState> states = j2Sweep(sc, {-180, -135, -90, -30, 0, 45, 120, 180}, x);
  const PassiveSweepResult r = sweepPassiveSelect(sc.robot, states, x, "q_j2_deg", o);
  ASSERT_EQ(r.points.size(), states.size());
  ASSERT_EQ(r.candidate_names.size(), 4u);
  ASSERT_EQ(r.wrench_set.wrenches.size(), 3u);
  const std::vector<std::vector<int>> sets = {{}, {0}, {1}, {2}};
  const double w[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (size_t p = 0; p < states.size(); ++p) {
    const Eigen::Vector3d q = states[p].q;
    for (size_t c = 0; c < sets.size(); ++c)
      for (int k = 0; k < 3; ++k) {
        const PlanarSolve ps = planarSolve(q, sets[c], w[k][0], w[k][1], w[k][2]);
        EXPECT_NEAR(r.points[p].reaction_Nm[c][static_cast<size_t>(k)], ps.reaction, 1e-9) << x[p] << " " << c << " " << k;
        const double along = k < 2 ? ps.tool_accel[k] : ps.tool_alpha;
        EXPECT_NEAR(r.points[p].tool_accel[c][static_cast<size_t>(k)], along, 1e-9) << x[p] << " " << c << " " << k;
      }
    // the single-configuration analysis at this point: the same worst case per candidate
    Scenario at = sc;
    at.state = states[p];
    const PassiveSelectResult single = analysePassiveSelect(at, o);
    for (size_t c = 0; c < sets.size(); ++c) {
      double worst = 0;
      for (double v : r.points[p].reaction_Nm[c]) worst = std::max(worst, std::abs(v));
      EXPECT_NEAR(single.candidates[c].reaction_worst, worst, 1e-9);
    }
  }
  // at q2 = 0 (stretched) the points are the stretched test's numbers (the planar solve above)
  EXPECT_NEAR(std::abs(r.points[4].reaction_Nm[1][2]), 0.244468951, 1e-6);
  EXPECT_NEAR(std::abs(r.points[4].reaction_Nm[3][2]), 3.420606973, 1e-6);
  EXPECT_EQ(r.points[4].selected_reaction[2], "j1");
  // the writers: one CSV row per point and candidate, and an SVG with a panel per wrench and measure
  const Table t = toTable(r);
  EXPECT_EQ(t.rows.size(), states.size() * 4);
  EXPECT_EQ(t.header[1], "sweep_q_j2_deg");
  const std::string svg = plotSvg(r);
  EXPECT_NE(svg.find("base reaction, unit Mz (Fig. 4)"), std::string::npos);
  EXPECT_NE(svg.find("tool acceleration, unit Fy (Fig. 5)"), std::string::npos);
}

TEST(PassiveSelect, Seed004SweepFollowsTheTextOfSec41AlongThePath) {
  // seed 004 sec. 4.1 along the straight joint path from a bent posture to the stretched one (Fig. 3's
  // angles are lost in extraction but for a "60 deg"; here q = (60, -60, -60) deg, assumed):
  // "when a force along the Y direction is applied, any of the three joints can operate in passive
  // mode to reduce the reaction" and, for the torque about Z, joint 1 reduces it, joint 3 magnifies
  // it. Checked at every point of the path where they hold (validation.md says where they do not).
  Scenario sc = seed004();
  sc.blocks["passive_select"].erase("wrench");
  std::vector<RobotState> states;
  std::vector<double> x;
  for (int i = 0; i <= 10; ++i) {
    const double s = i / 10.0;
    RobotState st = sc.state;
    st.q = (1 - s) * Eigen::Vector3d(60, -60, -60) * M_PI / 180;
    states.push_back(st);
    x.push_back(s);
  }
  const PassiveSweepResult r = sweepPassiveSelect(sc.robot, states, x, "s", parsePassiveSelectOptions(sc));
  // Fx: "selection of the first joint ... results in negligible reduction" (here: the all-active Fx
  // reaction is itself below 0.033 N m on this path, and j1 changes it by less than 0.05 N m)
  // The thresholds (0.05 N m, s > 0.15, 1.0 N m) are not the paper's: they are where the hand-written
  // planar solve (Table 1) puts the statements on this path, checked here against it at every point
  // (review 004 item 12), so they are regression bounds of this model read from the planar solve.
  const std::vector<std::vector<int>> sets = {{}, {0}, {1}, {2}};
  for (size_t i = 0; i < r.points.size(); ++i) {
    const auto& p = r.points[i];
    const Eigen::Vector3d q = states[i].q;
    for (size_t c = 0; c < 4; ++c)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(p.reaction_Nm[c][static_cast<size_t>(k)], planarSolve(q, sets[c], k == 0, k == 1, k == 2).reaction, 1e-9);
    const double fx_change = std::abs(planarSolve(q, {0}, 1, 0, 0).reaction - planarSolve(q, {}, 1, 0, 0).reaction);
    EXPECT_LT(fx_change, 0.05) << p.x;  // "negligible" on this path per the planar solve
    for (size_t c = 1; c < 4; ++c) EXPECT_LT(std::abs(p.reaction_Nm[c][1]), std::abs(p.reaction_Nm[0][1])) << p.x << " j" << c;
    EXPECT_LT(std::abs(p.reaction_Nm[1][2]), std::abs(p.reaction_Nm[0][2])) << p.x;  // Mz: j1 lowers it
    // Mz: j3 raises it where the planar solve says so: from s = 0.2 on (at s = 0, 0.1 it lowers it: 0.35, 0.79 N m)
    const bool j3_raises = std::abs(planarSolve(q, {2}, 0, 0, 1).reaction) > std::abs(planarSolve(q, {}, 0, 0, 1).reaction);
    EXPECT_EQ(j3_raises, p.x > 0.15) << p.x;
    EXPECT_EQ(std::abs(p.reaction_Nm[3][2]) > std::abs(p.reaction_Nm[0][2]), j3_raises) << p.x;
  }
}

namespace {

Scenario seed004Online(double magnitude, double kp, double kd, const std::vector<std::string>& seq, const std::vector<double>& q_deg) {
  Scenario sc = seed004();
  sc.blocks["passive_select"] = Json{{"online", {{"sequence", seq}, {"magnitude", magnitude}, {"kp", kp}, {"kd", kd}, {"step_s", 1e-3}}}};
  for (size_t j = 0; j < 3; ++j) sc.state.q[static_cast<Eigen::Index>(j)] = q_deg[j] * M_PI / 180;
  return sc;
}

}  // namespace

TEST(PassiveSelect, Seed004OnlineAllActiveIsTheRigidRobotsReaction) {
  // hand calculation: all joints active on their set-point (no error, so no motion) make the robot one
  // rigid body that translates freely with its attitude held: stretched along x, a unit Fx at the tool
  // passes through the centre of mass (0 N m), a unit Fy needs its lever 3.5 - 60/531 m, a unit Mz
  // 1 N m, constant over each segment.
  Scenario sc = seed004Online(1, 100, 20, {"Fx", "Fy", "Mz"}, {0, 0, 0});
  const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
  const double expect[3] = {0, 3.5 - 60.0 / 531.0, 1};
  ASSERT_EQ(r.segments.size(), 3u);
  for (const auto& s : r.samples) EXPECT_NEAR(std::abs(s.wheel_torque_all_active[0]), expect[s.segment], 1e-9) << s.t;
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(r.segments[k].peak_wheel_torque_all_active, expect[k], 1e-9);
  // the selection (eq. 26 at the stretched posture): Fx loads no joint (none is switched), Fy and Mz: j1
  EXPECT_EQ(r.segments[0].passive, "none");
  EXPECT_EQ(r.segments[1].passive, "j1");
  EXPECT_EQ(r.segments[2].passive, "j1");
  EXPECT_LT(r.segments[2].peak_wheel_torque, 1.0);
}

TEST(PassiveSelect, Seed004OnlineSteadyPartApproachesTheStaticReaction) {
  // sec. 4.2 vs sec. 3.1: within each segment, once the re-activated joint's error has decayed (stiff
  // gains, kp = 400 1/s^2, kd = 40 1/s: e^(-20 t)(1 + 20 t) < 1e-7 after 1 s), the wheel torque equals
  // the static reaction of the selected set (eq. 22) up to the motion the small wrench causes (1e-2 N
  // or N m: displacements ~1e-3 rad, velocity terms ~1e-6): relative 2e-3. At t = 0 (at rest, on the
  // set-point) it is the static reaction exactly.
  const double mag = 1e-2;
  Scenario sc = seed004Online(mag, 400, 40, {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}, {60, -60, -60});
  const PassiveSelectOptions o = parsePassiveSelectOptions(sc);
  const OnlineResult r = simulateOnline(sc.robot, sc.state, o);
  ASSERT_EQ(r.segments.size(), 6u);
  EXPECT_NEAR(r.samples[0].wheel_torque[0], r.segments[0].static_selected[0], 1e-12);
  int switched = 0;
  for (const auto& sg : r.segments) {
    const double st = sg.static_selected[0];
    EXPECT_NEAR(sg.end_wheel_torque[0], st, 2e-3 * std::max(std::abs(sg.static_all_active[0]), mag)) << sg.wrench;
    EXPECT_LE(std::abs(st), std::abs(sg.static_all_active[0]) + 1e-12) << sg.wrench;  // the selection never raises it
    switched += sg.passive != "none";
  }
  EXPECT_GE(switched, 2);  // the in-plane wrenches switch a joint
  // the out-of-plane segments (Fz, Mx, My) load no joint about z: nothing is switched, and their
  // attitude torque about x/y is unresisted by the single wheel (reported)
  EXPECT_EQ(r.segments[2].passive, "none");
  EXPECT_EQ(r.segments[3].passive, "none");
  EXPECT_EQ(r.segments[4].passive, "none");
  EXPECT_GT(r.segments[3].static_unresisted_Nm, 0.9 * mag);
  EXPECT_FALSE(r.warnings.empty());
}

TEST(PassiveSelect, Seed004OnlineReactivationErrorIsTheAccumulatedPassiveMotion) {
  // sec. 4.2: the joint leaving passive mode carries its accumulated error into the active
  // controller. Hand check: from rest, a passive joint under a small constant wrench moves by
  // e = a T^2 / 2 in a segment of T = 1 s, a its initial acceleration from the planar solve (stretched
  // arm, unit-scaled Mz 1e-3 N m, j1 passive); then a segment of Fz (out of the plane: none passive) re-activates it.
  const double mag = 1e-3;
  Scenario sc = seed004Online(mag, 100, 20, {"Mz", "Fz"}, {0, 0, 0});
  const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
  ASSERT_EQ(r.segments[0].passive, "j1");
  ASSERT_EQ(r.segments[1].reactivated, "j1");
  const double a = planarSolve(Eigen::Vector3d::Zero(), {0}, 0, 0, mag).acc[3];
  EXPECT_NEAR(r.segments[1].reactivated_error_deg, a / 2 * 180 / M_PI, 1e-3 * std::abs(a / 2 * 180 / M_PI));
  // the re-activation's transient: the Fz segment's peak about z is far above its static reaction (0: Fz
  // loads no joint about z), and it decays: the end is below 1 % of the peak
  // the first sample after the switch (review 004 item 11), hand model: from rest under a constant
  // acceleration a, j1 reaches e = a T^2 / 2 and e' = a T at T = 1 s; re-activated it is driven at
  // q1'' = -kp e - kd e' (eq. 15, e = q - q_set here) with j2, j3 held and the base translating
  // freely; Fz loads nothing in the plane and the velocity terms are O(e'^2) ~ 1e-12: the planar
  // model's reaction to that prescribed acceleration, (M a)_theta with M_UU a_U = -M_U1 a_1.
  {
    const double e = a / 2, ed = a, a1 = -100 * e - 20 * ed;
    const Eigen::Matrix<double, 6, 6> M = planarModel(Eigen::Vector3d(e, 0, 0), 501, 100.1).M;
    const Eigen::Vector2d axy = -M.block<2, 2>(0, 0).lu().solve(M.block<2, 1>(0, 3) * a1);
    const double hand = M(2, 0) * axy[0] + M(2, 1) * axy[1] + M(2, 3) * a1;
    size_t first = 0;
    while (r.samples[first].segment != 1) ++first;
    EXPECT_NEAR(r.samples[first].t, 1.0, 1e-12);
    EXPECT_NEAR(r.samples[first].wheel_torque[0], hand, 1e-2 * std::abs(hand));
    EXPECT_NEAR(r.segments[1].reactivation_peak_wheel_torque, std::abs(hand), 1e-2 * std::abs(hand));  // the peak is at the switch
  }
  // it decays: after the re-activation window (7 / sigma, sigma = kd / 2 = 10 1/s when critically damped:
  // (1 + 7) e^-7 = 0.7 % of the error left) the steady peak is below 1 % of the transient's; the
  // static reaction of this segment is 0 (Fz loads no joint about z)
  EXPECT_NEAR(r.segments[1].reactivation_window_s, 0.7, 1e-12);
  EXPECT_LT(r.segments[1].steady_peak_wheel_torque, 0.01 * r.segments[1].reactivation_peak_wheel_torque);
  EXPECT_NEAR(r.segments[1].static_selected[0], 0.0, 1e-12);
  EXPECT_LT(std::abs(r.segments[1].end_wheel_torque[0]), 0.01 * r.segments[1].peak_wheel_torque);
  const std::string csv = seriesCsv(r);
  EXPECT_EQ(csv.rfind("t_s,segment,wrench,passive,q_j1_deg", 0), 0u);
  EXPECT_NE(plotSvg(r).find("Fig. 7"), std::string::npos);
}

TEST(PassiveSelect, Seed004PassiveFrictionAppearsInTheBaseReactionAsThePlanarModelSays) {
  // eq. 12 (the residual friction of a passive joint, off by default): a viscous torque -F_v qd and a
  // Coulomb -F_c sgn(qd) at the passive joint 1, moving at 0.5 rad/s, change the attitude torque by
  // the planar model's response to that generalized force (closed form: the reaction is linear in it,
  // so the velocity terms cancel in the difference): Delta = (M a - f)_theta with M_UU a_U = e_j1 tau_f.
  Scenario sc = seed004();
  RobotState s = sc.state;
  s.qdot = Eigen::Vector3d(0.5, 0, 0);
  const Eigen::VectorXd q_set = s.q;
  Eigen::Matrix<double, 6, 1> W;
  W << 0, 1, 0, 0, 0, 0;
  OnlineOptions off, visc, coul;
  visc.friction.viscous_Nms_per_rad = 2;
  coul.friction.coulomb_Nm = 0.3;
  const double base = instantaneousResponse(sc.robot, s, {0}, W, q_set, off).base_torque.z();
  for (const auto& [on, tau_f] : {std::pair<OnlineOptions, double>{visc, -2 * 0.5}, {coul, -0.3}}) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e[3] = tau_f;
    const double delta = planarSolve(Eigen::Vector3d::Zero(), {0}, 0, 0, 0, 501, 100.1, e).reaction;
    const InstantResponse ir = instantaneousResponse(sc.robot, s, {0}, W, q_set, on);
    EXPECT_NEAR(ir.base_torque.z() - base, delta, 1e-9);
    EXPECT_GT(std::abs(delta), 1e-3);
  }
  // at rest the friction vanishes (qd = 0): the static criterion is unchanged
  s.qdot.setZero();
  EXPECT_NEAR(instantaneousResponse(sc.robot, s, {0}, W, q_set, visc).base_torque.z(),
              instantaneousResponse(sc.robot, s, {0}, W, q_set, off).base_torque.z(), 1e-12);
  EXPECT_NEAR(instantaneousResponse(sc.robot, s, {0}, W, q_set, off).base_torque.z(), planarReactionTorque({0}, 0, 1, 0), 1e-9);
  // eq. 12's shape: F_c + (F_s - F_c) exp(-(qd/v_s)^2) at speeds >> v_eps, plus F_v qd
  PassiveFriction f;
  f.coulomb_Nm = 0.3;
  f.static_Nm = 0.5;
  f.viscous_Nms_per_rad = 2;
  f.stribeck_velocity_rad_s = 0.1;
  EXPECT_NEAR(f.torque(0.1), (0.3 + 0.2 * std::exp(-1.0)) + 0.2, 1e-9);
  EXPECT_NEAR(f.torque(-1.0), -(0.3 + 0.2 * std::exp(-100.0)) - 2, 1e-9);
}

TEST(PassiveSelect, Seed004ServicerStandInHasTable2sNumbersAndTheRigidBodyReaction) {
  // Table 2 (seed 004): base 1000 kg, links 35.01 + 30 + 22.69 + 21.38 + 16.75 + 26.17 + 18.07 kg, three
  // 1 kg wheels: 1173.07 kg (the geometry is a stand-in: the DH table is the paper's reference [21]).
  // Hand calculation: all joints active (no error, no motion) make a rigid body whose attitude is held,
  // so a unit moment about a world axis at the tool needs exactly 1 N m from that axis's wheel.
  Scenario sc = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed004-servicer7-online.json");
  double m = sc.robot.base.mass;
  for (const auto& l : sc.robot.links) m += l.mass;
  for (const auto& w : sc.robot.base.reaction_wheels) m += w.mass;
  EXPECT_NEAR(m, 1173.07, 1e-9);
  ASSERT_EQ(sc.robot.base.reaction_wheels.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.robot.links[2].inertia.iyy, 3.378);
  sc.blocks["passive_select"]["online"]["sequence"] = {"Mx", "My", "Mz"};
  sc.blocks["passive_select"]["online"]["step_s"] = 0.002;
  const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
  for (const auto& s : r.samples)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(s.wheel_torque_all_active[k]), k == s.segment ? 1.0 : 0.0, 1e-9) << s.t;
  for (const auto& sg : r.segments)  // the selection never raises the static reaction (eq. 26)
    EXPECT_LE(sg.static_selected.cwiseAbs().maxCoeff(), sg.static_all_active.cwiseAbs().maxCoeff() + 1e-12) << sg.wrench;
}

TEST(PassiveSelect, Seed004OnlineMinReductionKeepsAJointActiveForASmallGain) {
  // the planar solve (stretched, unit Mz): j1 passive lowers the wheel torque from 1 to 0.2445 N m, a
  // reduction by 0.7555 of the all-active one; min_reduction 0.7 still switches it, 0.8 does not.
  const double reduction = 1 - std::abs(planarReactionTorque({0}, 0, 0, 1)) / std::abs(planarReactionTorque({}, 0, 0, 1));
  EXPECT_NEAR(reduction, 1 - 0.244468951, 1e-6);
  for (const auto& [mr, expect] : {std::pair<double, const char*>{0.7, "j1"}, {0.8, "none"}}) {
    Scenario sc = seed004Online(1, 100, 20, {"Mz"}, {0, 0, 0});
    sc.blocks["passive_select"]["online"]["min_reduction"] = mr;
    sc.blocks["passive_select"]["online"]["step_s"] = 0.01;
    const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
    EXPECT_EQ(r.segments[0].passive, expect) << mr;
  }
}

TEST(PassiveSelect, Seed004OnlineRefusesAStepAtWhichRk4IsUnstable) {
  // review 004 items 3-4. Closed form: RK4 on y' = lambda y is stable for |h lambda| <= 2.785 on the
  // real axis; the active error dynamics e'' + kd e' + kp e = 0 have roots of size ~kd (kd^2 >> kp) or
  // sqrt(kp) (underdamped), the regularized Coulomb friction a slope F_c / v_eps over the joint's
  // inertia. The check refuses h * rate > 2 (exit 3 at /passive_select/online/step_s).
  auto refused = [](Scenario sc) {
    try {
      simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
    } catch (const InputError& e) {
      return e.pointer() == "/passive_select/online/step_s";
    }
    return false;
  };
  EXPECT_TRUE(refused(seed004Online(1, 100, 5000, {"Mz"}, {0, 0, 0})));   // h kd = 5
  EXPECT_TRUE(refused(seed004Online(1, 1e8, 2e4, {"Mz"}, {0, 0, 0})));    // h kd = 20, h sqrt(kp) = 10
  EXPECT_FALSE(refused(seed004Online(1, 100, 1500, {"Mz"}, {0, 0, 0})));  // h kd = 1.5: stable, kept
  // the servicer's wrist roll j7 (effective inertia ~0.135 kg m^2, review 004: I ~ 0.14): Coulomb 2 N m with
  // v_eps 1e-3 rad/s is a rate 2 / (1e-3 * 0.135) ~ 1.5e4 1/s, so h = 1e-3 is refused and h = 1e-4 kept
  Scenario sv = loadConfig(std::string(HSTOOL_SOURCE_DIR) + "/configs/scenarios/seed004-servicer7-online.json");
  sv.blocks["passive_select"]["online"]["sequence"] = {"Mz"};
  sv.blocks["passive_select"]["online"]["passive_friction"] = {{"coulomb_Nm", 2.0}};
  EXPECT_TRUE(refused(sv));
  sv.blocks["passive_select"]["online"]["passive_friction"] = {{"viscous_Nms_per_rad", 450.0}};  // 450 / 0.135 * 1e-3 = 3.3
  EXPECT_TRUE(refused(sv));
  sv.blocks["passive_select"]["online"]["passive_friction"] = {{"viscous_Nms_per_rad", 200.0}};  // 1.48: kept
  EXPECT_FALSE(refused(sv));
}

TEST(PassiveSelect, Seed004OnlineCoulombFrictionHoldsThePassiveJointAtTheRegularizedCreep) {
  // review 004 item 4. Stretched planar arm, unit Mz, j1 passive: the load at j1 is the moment itself,
  // 1 N m (a revolute joint about z; no gravity). Coulomb 2 N m > 1 N m holds it: in the steady state
  // (qdd = 0) 2 tanh(qd / v_eps) = 1, so the joint creeps at qd = v_eps atanh(1/2) = 5.493e-4 rad/s (closed
  // form of the tanh regularization), and the base sees the rigid robot's 1 N m (hand calculation).
  Scenario sc = seed004Online(1, 100, 20, {"Mz"}, {0, 0, 0});
  sc.blocks["passive_select"]["online"]["passive_friction"] = {{"coulomb_Nm", 2.0}};
  const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
  ASSERT_EQ(r.segments[0].passive, "j1");
  const size_t n = r.samples.size();
  const double qd = (r.samples[n - 1].q[0] - r.samples[n - 2].q[0]) / (r.samples[n - 1].t - r.samples[n - 2].t);
  EXPECT_NEAR(std::abs(qd), 1e-3 * std::atanh(0.5), 1e-3 * 1e-3 * std::atanh(0.5));
  EXPECT_NEAR(std::abs(r.segments[0].end_wheel_torque[0]), 1.0, 1e-3);
  // review 004 item 13: the creep warning also for a static (Stribeck) peak without Coulomb friction
  auto warns = [](const OnlineResult& x, const char* what) {
    bool w = false;
    for (const auto& m : x.warnings) w = w || m.find(what) != std::string::npos;
    return w;
  };
  EXPECT_TRUE(warns(r, "creeps"));
  EXPECT_TRUE(warns(r, "ignores the passive friction"));
  sc.blocks["passive_select"]["online"]["passive_friction"] = {{"static_Nm", 2.0}};
  EXPECT_TRUE(warns(simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc)), "creeps"));
}

TEST(PassiveSelect, Seed004OnlineWarnsWhenAJointLeavesItsLimitsAndRefusesAnUnresolvedStep) {
  // review 004 item 5. Hand check (as the re-activation test): from rest, j1 passive under a constant
  // Mz 1e-3 N m turns by e = a T^2 / 2 in T = 1 s, a from the planar solve. A limit inside e is left
  // (warned, recorded); one 10 % beyond it is not.
  const double mag = 1e-3;
  const double e = std::abs(planarSolve(Eigen::Vector3d::Zero(), {0}, 0, 0, mag).acc[3]) / 2;
  for (const auto& [lim, left] : {std::pair<double, bool>{0.5 * e, true}, {1.1 * e, false}}) {
    Scenario sc = seed004Online(mag, 100, 20, {"Mz"}, {0, 0, 0});
    sc.robot.joints[0].limits.lower = -lim;
    sc.robot.joints[0].limits.upper = lim;
    const OnlineResult r = simulateOnline(sc.robot, sc.state, parsePassiveSelectOptions(sc));
    EXPECT_EQ(r.joints_outside_limits.size(), left ? 1u : 0u) << lim;
    bool warned = false;
    for (const auto& w : r.warnings) warned = warned || w.find("left their limits") != std::string::npos;
    EXPECT_EQ(warned, left);
  }
  // Mz 1e6 N m: j1's acceleration is 1e6 * (2 e / 1e-3) rad/s^2 (linear in the moment), so without the
  // check its speed at T = 1 s times h = 1e-3 s would far exceed 0.1 rad per step: refused (exit 1)
  Scenario big = seed004Online(1e6, 100, 20, {"Mz"}, {0, 0, 0});
  ASSERT_GT(1e6 * (2 * e / mag) * 1.0 * 1e-3, 0.1);  // |qdot| h at the segment's end without the check
  EXPECT_THROW(simulateOnline(big.robot, big.state, parsePassiveSelectOptions(big)), AnalysisError);
}
