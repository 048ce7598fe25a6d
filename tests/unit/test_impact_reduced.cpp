// The reduced contact-phase integrator (released joint + person, lib/src/impact.cpp) against the
// Simbody path on the same scenarios: the same model written twice, one general (Simbody), one
// specialised (2 DOF, Eigen); they must agree to the integrators' accuracy.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hstool/analyses/impact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {
const std::string kSrc = HSTOOL_SOURCE_DIR;

void compare(const std::string& scenario, const std::vector<Override>& ov, const std::string& what) {
  std::vector<Override> a = ov, b = ov;
  a.push_back({"impact.integrator", "simbody"});
  b.push_back({"impact.integrator", "reduced"});
  Scenario sa = loadConfig(kSrc + "/configs/scenarios/" + scenario, a), sb = loadConfig(kSrc + "/configs/scenarios/" + scenario, b);
  ImpactResult ra = analyseImpact(sa.robot, sa.state, parseImpactOptions(sa));
  ImpactResult rb = analyseImpact(sb.robot, sb.state, parseImpactOptions(sb));
  EXPECT_NE(ra.integrator, rb.integrator) << what;
  EXPECT_NEAR(rb.peak_force_N, ra.peak_force_N, 1e-5 * ra.peak_force_N) << what;  // issue 10 asks 0.1 %
  EXPECT_NEAR(rb.time_of_peak_s, ra.time_of_peak_s, 1e-4 + 1e-4 * ra.time_of_peak_s) << what;
  EXPECT_NEAR(rb.max_compression_m, ra.max_compression_m, 1e-5 * ra.max_compression_m) << what;
  EXPECT_NEAR(rb.contact_duration_s, ra.contact_duration_s, 2e-3 * ra.contact_duration_s) << what;
  // the reduced path's impulse is exact (m_h (v0 - v_end), review of issue 22, finding 1), the
  // Simbody path's a trapezoid over its samples: 0.33 % off at its default step on seed 000's
  // instant hit at 0.7 m (ImpactReduced.ImpulseIsThePersonsMomentumChange converges it)
  EXPECT_NEAR(rb.impulse_Ns, ra.impulse_Ns, 5e-3 * ra.impulse_Ns) << what;
  EXPECT_NEAR(rb.approach_speed_m_per_s, ra.approach_speed_m_per_s, 1e-12) << what;
  EXPECT_EQ(rb.pass, ra.pass) << what;
  ASSERT_EQ(rb.joints.size(), ra.joints.size());
  for (size_t j = 0; j < ra.joints.size(); ++j) {
    EXPECT_NEAR(rb.joints[j].peak_torque, ra.joints[j].peak_torque, 1e-3 * std::max(1.0, ra.joints[j].peak_torque))
        << what << " joint " << j;
    // the excursion is the largest |q - q0| over the samples in contact: the last such sample falls
    // at each integrator's own step, so it agrees to the step (10 %), not to the accuracy; it only
    // feeds the 20-degree small-rotation warning
    EXPECT_NEAR(rb.joints[j].max_excursion, ra.joints[j].max_excursion, 0.1 * std::max(1e-3, ra.joints[j].max_excursion))
        << what << " joint " << j;
  }
}
}  // namespace

TEST(ImpactReduced, Seed000LinkThreeAllStrategiesAndPoints) {
  for (const char* st : {"instant", "hybrid", "rigid"})
    for (const char* d : {"0.3", "0.5", "0.7"})
      compare("seed000-link3-hybrid.json", {{"impact.strategy", st}, {"impact.contact.distance", d}}, std::string(st) + " at " + d);
}

// The reduced path's impulse m_h (v0 - v_end) against the Simbody path's sampled impulse with its
// step refined 1000-fold (max_step 1e-5 s: the trapezoid's error falls as h^2), and on the rigid hit
// (no release: the person bounces off a held link) against the same at 1e-5 s.
TEST(ImpactReduced, ImpulseIsThePersonsMomentumChange) {
  for (const char* st : {"instant", "rigid"}) {
    std::vector<Override> a = {{"impact.strategy", st}, {"impact.contact.distance", "0.7"}}, b = a;
    a.push_back({"impact.integrator", "simbody"});
    a.push_back({"impact.max_step", "1e-5"});
    b.push_back({"impact.integrator", "reduced"});
    Scenario sa = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", a);
    Scenario sb = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", b);
    const ImpactResult ra = analyseImpact(sa.robot, sa.state, parseImpactOptions(sa));
    const ImpactResult rb = analyseImpact(sb.robot, sb.state, parseImpactOptions(sb));
    EXPECT_NEAR(rb.impulse_Ns, ra.impulse_Ns, 1e-5 * ra.impulse_Ns) << st;
    // and the time above the 50 N limit: the closed form's limit crossings are samples (finding 1)
    if (std::string(st) == "rigid") EXPECT_NEAR(rb.time_above_limit_s, ra.time_above_limit_s, 1e-5 * ra.time_above_limit_s) << st;
    std::printf("%s: impulse %.9g vs %.9g N s, time above the limit %.9g vs %.9g s\n", st, rb.impulse_Ns, ra.impulse_Ns,
                rb.time_above_limit_s, ra.time_above_limit_s);
  }
}

TEST(ImpactReduced, HuntCrossleyAndSlowAndFastPeople) {
  compare("seed000-link3-hybrid.json", {{"impact.human.speed", "0.05"}}, "0.05 m/s");
  // a 0.3 m cover: the soft law throughout (the 0.06 m one bottoms out at 2 m/s: ImpactBottoming.*)
  compare("seed000-link3-hybrid.json", {{"impact.human.speed", "2"}, {"impact.strategy", "instant"}, {"impact.cover.thickness", "0.3"}},
          "2 m/s");
  compare("seed000-link3-hybrid.json", {{"impact.law", "hunt-crossley"}, {"impact.hc_stiffness", "2e5"}, {"impact.hc_damping", "0.5"}},
          "Hunt-Crossley");
}

TEST(ImpactReduced, GravityInThePlaneAndTheExperimentArm) {
  // gravity along -y, in the arm's plane: the released link falls, the held joints carry its weight
  compare("seed000-link3-hybrid.json", {{"robot.gravity.1", "-9.81"}}, "gravity in plane, hybrid");
  compare("seed000-link3-hybrid.json", {{"robot.gravity.1", "-9.81"}, {"impact.strategy", "rigid"}}, "gravity in plane, rigid");
  compare("seed000-experiment.json", {}, "experiment (vertical axis, gravity -z)");
  compare("seed000-experiment.json", {{"impact.strategy", "instant"}}, "experiment, instant");
}

TEST(ImpactReduced, TorquePeaksAreThoseOfTheContact) {
  // a released link that keeps swinging under gravity after the person has gone: the held joints'
  // peak torques are counted while in contact, so they do not grow with the settle time
  std::vector<Override> ov{{"robot.gravity.1", "-9.81"}, {"impact.strategy", "instant"}, {"q_deg.1", "30"}, {"q_deg.2", "-60"}};
  std::vector<double> peaks;
  for (const char* settle : {"0", "0.3"}) {
    auto o2 = ov;
    o2.push_back({"impact.settle_time", settle});
    Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json", o2);
    peaks.push_back(analyseImpact(sc.robot, sc.state, parseImpactOptions(sc)).joints[1].peak_torque);
  }
  EXPECT_NEAR(peaks[0], peaks[1], 1e-9 * peaks[0]);
  compare("seed000-link3-hybrid.json", ov, "gravity against the swing");
}

TEST(ImpactReduced, PrismaticJointsTakeTheSimbodyPath) {
  // a prismatic held joint carries force, not torque: not represented on the reduced path
  Scenario s = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json",
                          {{"robot.joints.0.type", "prismatic"}, {"robot.joints.0.axis.1", "1"}, {"robot.joints.0.axis.2", "0"}});
  EXPECT_EQ(analyseImpact(s.robot, s.state, parseImpactOptions(s)).integrator.find("reduced"), std::string::npos);
}

TEST(ImpactReduced, AutoChoosesItOnlyWhereItApplies) {
  Scenario s = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json");
  EXPECT_NE(analyseImpact(s.robot, s.state, parseImpactOptions(s)).integrator.find("reduced"), std::string::npos);
  // a barrier driven into by the base (seed 001) is not 2 DOF: Simbody
  Scenario b = loadConfig(kSrc + "/configs/scenarios/seed001-config1-solid.json");
  EXPECT_EQ(analyseImpact(b.robot, b.state, parseImpactOptions(b)).integrator.find("reduced"), std::string::npos);
  Scenario f = loadConfig(kSrc + "/configs/scenarios/seed001-config1-solid.json", {{"impact.integrator", "reduced"}});
  EXPECT_THROW(analyseImpact(f.robot, f.state, parseImpactOptions(f)), InputError);
}
