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
// [x, y, theta, q1, q2, q3] at the stretched posture; base 500 kg, Izz 100 kg m^2, plus the locked
// reaction wheel (1 kg at the base centre, spin inertia 0.1); links 10 kg, Izz 1.05 kg m^2 about
// their centres, 1 m, mounted at (0.5, 0). M = sum m Jv^T Jv + I Jw^T Jw; partition: theta and the
// active joints have zero acceleration, x, y and the passive joint are free.
double planarReactionTorque(const std::vector<int>& passive, double fx, double fy, double tz, double m_base = 501, double I_base = 100.1) {
  auto perp = [](Eigen::Vector2d v) { return Eigen::Vector2d(-v.y(), v.x()); };
  const Eigen::Vector2d joint[3] = {{0.5, 0}, {1.5, 0}, {2.5, 0}};
  auto Jv = [&](Eigen::Vector2d p, int upto) {  // point on link `upto` (-1: base)
    Eigen::Matrix<double, 2, 6> J = Eigen::Matrix<double, 2, 6>::Zero();
    J.col(0) << 1, 0;
    J.col(1) << 0, 1;
    J.col(2) = perp(p);
    for (int j = 0; j <= upto; ++j) J.col(3 + j) = perp(p - joint[j]);
    return J;
  };
  auto Jw = [](int upto) {
    Eigen::Matrix<double, 1, 6> J = Eigen::Matrix<double, 1, 6>::Zero();
    J(2) = 1;
    for (int j = 0; j <= upto; ++j) J(3 + j) = 1;
    return J;
  };
  Eigen::Matrix<double, 6, 6> M = m_base * Jv({0, 0}, -1).transpose() * Jv({0, 0}, -1) + I_base * Jw(-1).transpose() * Jw(-1);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector2d c(1.0 + i, 0);
    M += 10 * Jv(c, i).transpose() * Jv(c, i) + 1.05 * Jw(i).transpose() * Jw(i);
  }
  Eigen::Matrix<double, 6, 1> f = Jv({3.5, 0}, 2).transpose() * Eigen::Vector2d(fx, fy) + Jw(2).transpose() * tz;
  std::vector<int> U = {0, 1};
  for (int p : passive) U.push_back(3 + p);
  Eigen::MatrixXd Muu(U.size(), U.size());
  Eigen::VectorXd fu(U.size());
  for (size_t a = 0; a < U.size(); ++a) {
    fu[static_cast<Eigen::Index>(a)] = f[U[a]];
    for (size_t b = 0; b < U.size(); ++b) Muu(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = M(U[a], U[b]);
  }
  Eigen::VectorXd au = Muu.lu().solve(fu);
  Eigen::Matrix<double, 6, 1> acc = Eigen::Matrix<double, 6, 1>::Zero();
  for (size_t a = 0; a < U.size(); ++a) acc[U[a]] = au[static_cast<Eigen::Index>(a)];
  return (M * acc - f)[2];  // the generalized force the attitude control supplies about z
}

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
