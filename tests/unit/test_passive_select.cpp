// passive-select: seed 004 sec. 4.1 statements, an independent planar solve, seed 000's distance rule.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "hstool/config.hpp"
#include "hstool/error.hpp"
#include "hstool/impact.hpp"
#include "hstool/passive_select.hpp"

using namespace hstool;

namespace {

// Independent planar model of seed 004 Table 1 (not the implementation): coordinates
// [x, y, theta, q1, q2, q3] at the stretched posture; base 500 kg, Izz 100 kg m^2, plus the locked
// reaction wheel (1 kg at the base centre, spin inertia 0.1); links 10 kg, Izz 1.05 kg m^2 about
// their centres, 1 m, mounted at (0.5, 0). M = sum m Jv^T Jv + I Jw^T Jw; partition: theta and the
// active joints have zero acceleration, x, y and the passive joint are free.
double planarReactionTorque(const std::vector<int>& passive, double fx, double fy, double tz) {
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
  Eigen::Matrix<double, 6, 6> M = 501 * Jv({0, 0}, -1).transpose() * Jv({0, 0}, -1) + 100.1 * Jw(-1).transpose() * Jw(-1);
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
