// impedance (seed 002 sec. III-A): the double diagonalization of footnote 2 and the simulated step
// against the linear closed loop of a hand-derived planar 2R.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "hstool/analyses/impedance.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {
const std::string kSrc = HSTOOL_SOURCE_DIR;
// damping ratio of each eigenvalue of [[0, I], [-L^-1 K, -L^-1 D]]: -Re(s) / |s|
std::vector<double> modalDampingRatios(const Eigen::MatrixXd& L, const Eigen::MatrixXd& K, const Eigen::MatrixXd& D) {
  const auto n = L.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = Eigen::MatrixXd::Identity(n, n);
  A.bottomLeftCorner(n, n) = -L.inverse() * K;
  A.bottomRightCorner(n, n) = -L.inverse() * D;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  std::vector<double> z;
  for (Eigen::Index i = 0; i < 2 * n; ++i) z.push_back(-es.eigenvalues()[i].real() / std::abs(es.eigenvalues()[i]));
  return z;
}
}  // namespace

TEST(Impedance, DiagonalInertiaGivesTwoZetaSqrtKLambda) {
  // footnote 2 with a diagonal Lambda: Q = diag(sqrt(Lambda_ii)), K0_ii = k_i / Lambda_ii, so
  // D_ii = 2 zeta sqrt(k_i Lambda_ii) (the 1-DOF critical damping scaled by zeta)
  Eigen::Matrix2d L = Eigen::Vector2d(3.0, 0.7).asDiagonal(), K = Eigen::Vector2d(500, 200).asDiagonal();
  for (double zeta : {0.3, 0.7, 1.0}) {
    DoubleDiagonalization d = doubleDiagonalize(L, K, zeta);
    EXPECT_NEAR(d.D(0, 0), 2 * zeta * std::sqrt(500 * 3.0), 1e-9);
    EXPECT_NEAR(d.D(1, 1), 2 * zeta * std::sqrt(200 * 0.7), 1e-9);
    EXPECT_NEAR(d.D(0, 1), 0, 1e-9);
    EXPECT_NEAR((d.Q.transpose() * d.Q - L).norm(), 0, 1e-9);
  }
}

TEST(Impedance, NonDiagonalInertiaModesAllHaveTheDesignedDampingRatio) {
  // a coupled Lambda (SPD, not diagonal) and an anisotropic K: every closed-loop mode of
  // Lambda x'' + D x' + K x = 0 has damping ratio zeta (generalized eigenproblem / state matrix)
  Eigen::Matrix3d L;
  L << 2.0, 0.6, -0.3, 0.6, 1.2, 0.25, -0.3, 0.25, 0.9;
  Eigen::Matrix3d K = Eigen::Vector3d(500, 300, 800).asDiagonal();
  for (double zeta : {0.2, 0.7, 0.95}) {
    DoubleDiagonalization d = doubleDiagonalize(L, K, zeta);
    for (double z : modalDampingRatios(L, K, d.D)) EXPECT_NEAR(z, zeta, 1e-6);
    EXPECT_NEAR((d.Q.transpose() * d.Q - L).norm(), 0, 1e-9);
    EXPECT_NEAR((d.Q.transpose() * d.k0.asDiagonal() * d.Q - K).norm(), 0, 1e-9);
  }
}

TEST(Impedance, SmallStepOfAPlanarTwoLinkFollowsTheHandDerivedLinearLoop) {
  // the 2R of tests/cli/data/two-link.json (m 2, 1.5 kg; l 0.8, 0.6 m; uniform rods) at q = (30, 60) deg:
  // M(q) by Spong's closed form, J by hand, Lambda = (J M^-1 J^T)^-1, D from footnote 2 (checked above),
  // then x'' = -Lambda^-1 (K x + D x') integrated here by RK4 from x(0) = -step (1 mm along x).
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  sc.state.q << 30 * M_PI / 180, 60 * M_PI / 180;
  ImpedanceOptions o;
  o.link = "l2";
  o.point_m = Eigen::Vector3d(0.6, 0, 0);
  o.axes = TaskAxes::XY;
  o.step_m = Eigen::Vector3d(0.001, 0, 0);
  o.duration_s = 1;
  o.sample_s = 0.002;
  o.accuracy = 1e-9;
  ImpedanceResult r = analyseImpedance(sc.robot, sc.state, o);
  const double m1 = 2.0, l1 = 0.8, m2 = 1.5, l2 = 0.6, c1 = l1 / 2, c2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  const double q1 = sc.state.q[0], q2 = sc.state.q[1];
  Eigen::Matrix2d M;
  M(0, 0) = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q2)) + I1 + I2;
  M(0, 1) = M(1, 0) = m2 * (c2 * c2 + l1 * c2 * std::cos(q2)) + I2;
  M(1, 1) = m2 * c2 * c2 + I2;
  Eigen::Matrix2d J;
  J << -l1 * std::sin(q1) - l2 * std::sin(q1 + q2), -l2 * std::sin(q1 + q2), l1 * std::cos(q1) + l2 * std::cos(q1 + q2),
      l2 * std::cos(q1 + q2);
  const Eigen::Matrix2d L = (J * M.inverse() * J.transpose()).inverse();
  EXPECT_NEAR((r.Lambda - L).norm(), 0, 1e-9 * L.norm());
  const Eigen::Matrix2d K = Eigen::Vector2d(500, 500).asDiagonal();
  const Eigen::Matrix2d D = doubleDiagonalize(L, K, 0.7).D, Li = L.inverse();
  Eigen::Vector4d y(-0.001, 0, 0, 0);  // x - x_d, x'
  auto f = [&](const Eigen::Vector4d& s) {
    Eigen::Vector4d d;
    d.head<2>() = s.tail<2>();
    d.tail<2>() = -Li * (K * s.head<2>() + D * s.tail<2>());
    return d;
  };
  double worst = 0;
  const double h = 1e-4;
  size_t k = 0;
  for (int i = 0; i <= 10000 && k < r.t.size(); ++i) {
    const double t = i * h;
    if (std::abs(t - r.t[k]) < 1e-9) {
      const double progress = 1 + y[0] / 0.001;
      worst = std::max(worst, std::abs(r.progress[k] - progress));
      ++k;
    }
    Eigen::Vector4d k1 = f(y), k2 = f(y + h / 2 * k1), k3 = f(y + h / 2 * k2), k4 = f(y + h * k3);
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_GT(k, 400u);
  EXPECT_LT(worst, 2e-3);  // 0.2 % of the step: the 1 mm step's nonlinearity (J, Lambda change along it)
  EXPECT_NEAR(r.time_constant_s, r.linear_time_constant_s, 2e-3);
  EXPECT_LT(r.steady_state_error_m, 1e-6);  // gravity compensated, no friction: the spring closes the error
}

TEST(Impedance, BadInputsNameTheirPath) {
  const std::string f = kSrc + "/configs/scenarios/ur3e-scout-impedance.json";
  auto pointer = [&](std::vector<Override> ov) {
    try {
      parseImpedanceOptions(loadConfig(f, ov));
    } catch (const InputError& e) {
      return e.pointer();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(pointer({{"impedance.damping_ratio", "0"}}), "/impedance/damping_ratio");
  EXPECT_EQ(pointer({{"impedance.stiffness_N_per_m", "-500"}}), "/impedance/stiffness_N_per_m");
  EXPECT_EQ(pointer({{"impedance.platform.mass.0", "-1"}}), "/impedance/platform/mass/0");
  EXPECT_EQ(pointer({{"impedance.step.translation_m.0", "0"}}), "/impedance/step");
  EXPECT_EQ(pointer({{"impedance.step.translation_m.0", "0"}, {"impedance.step.rotation_deg", "[200, 0, 0]"}}), "/impedance/step");
  EXPECT_EQ(pointer({{"impedance.sample_s", "5"}}), "/impedance/sample_s");
}

TEST(Impedance, DynamicallyConsistentNullSpaceDampingDoesNotDisturbTheTask) {
  // seed 002 eq. 24-25 with A = M^-1: torques N tau_0 with N = I - J^T (J^+)^T produce no task
  // acceleration (J M^-1 N = 0). Two runs of the redundant planar 3R (2 task axes) from the same
  // moving state with null-space damping 0 and 20 N m s/rad: over 2 ms their tools differ only by the
  // third-order effect of the different joint velocities (< 1e-7 m; a projector that is not
  // dynamically consistent, I - J^T (J^+)^T with the plain pseudo-inverse, gives 4e-6 m here); over 1.5 s the damped run's
  // null-space motion dies out.
  RobotModel robot = loadRobot(kSrc + "/configs/robots/seed000-planar3-fixed.json");
  RobotState s;
  s.q = Eigen::Vector3d(27.76, 113.24, -120.99) * M_PI / 180;
  s.qdot = Eigen::Vector3d(0.3, -0.5, 0.4);
  ImpedanceOptions o;
  o.axes = TaskAxes::XY;
  o.link = "link3";
  o.point_m = Eigen::Vector3d(1, 0, 0);
  o.step_m = Eigen::Vector3d(0.01, 0.005, 0);
  o.duration_s = 0.002;
  o.sample_s = 0.002;
  o.accuracy = 1e-12;
  o.null_damping_Nms_per_rad = 0;
  ImpedanceResult a = analyseImpedance(robot, s, o);
  o.null_damping_Nms_per_rad = 20;
  ImpedanceResult b = analyseImpedance(robot, s, o);
  ASSERT_EQ(a.t.size(), 2u);
  EXPECT_LT((a.tool[1] - b.tool[1]).norm(), 1e-7);
  EXPECT_TRUE(a.redundant);
  o.duration_s = 1.5;
  o.accuracy = 1e-8;
  o.null_damping_Nms_per_rad = 0;
  ImpedanceResult c = analyseImpedance(robot, s, o);
  o.null_damping_Nms_per_rad = 20;
  ImpedanceResult d = analyseImpedance(robot, s, o);
  EXPECT_GT(c.null_speed.back(), 10 * d.null_speed.back());
}

// ---- robustness (issue 15)

TEST(Impedance, SingularStartIsRefusedBeforeTheDesign) {
  // seed 000's planar 3R (joints about z) with the default task axes x, y, z: no joint moves the tool
  // in z, and stretched out along x at q = 0 none moves it in x either (J has rank 1), so
  // Lambda = (J M^-1 J^T)^-1 does not exist. It was left 0 x 0 and met the 3 x 3 K (an Eigen size
  // assertion, undefined behaviour in release) before any message.
  Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed000-link3-hybrid.json");
  const ImpedanceOptions o = parseImpedanceOptions(sc);
  try {
    analyseImpedance(sc.robot, sc.state, o);
    FAIL() << "expected an AnalysisError";
  } catch (const AnalysisError& e) {
    EXPECT_NE(std::string(e.what()).find("the start configuration q = [0, 0, 0] rad is singular for the task axes x, y, z"),
              std::string::npos)
        << e.what();
  }
  // the design on its own refuses mismatched sizes instead of reading past them
  EXPECT_THROW(doubleDiagonalize(Eigen::MatrixXd(0, 0), Eigen::Matrix3d::Identity(), 0.7), AnalysisError);
}

TEST(Impedance, HeldBaseReportsItsOwnPoseForEveryBaseType) {
  // The base is locked, so its reported pose is the scenario's for every sample. Hand derivation: a
  // slider along the unit axis a at coordinate s puts the base origin at s a, unrotated (the slider's
  // frames are one rotation of x onto a on both sides); a free base is placed at (x, y) turned by yaw.
  // The old code read the planar mobilizer's q[1], q[2] for every base: a Simbody assertion for the
  // slider (one q), quaternion components for the free base.
  {
    Scenario sc = loadConfig(kSrc + "/configs/scenarios/seed001-config2-solid.json",
                             {{"robot.base.axis.0", "0.6"}, {"robot.base.axis.1", "0.8"}, {"base.x", "0.5"}});
    ImpedanceResult r = analyseImpedance(sc.robot, sc.state, parseImpedanceOptions(sc));
    ASSERT_GT(r.base.size(), 100u);
    for (const auto& b : r.base) EXPECT_LT((b - Eigen::Vector3d(0.5 * 0.6, 0.5 * 0.8, 0)).norm(), 1e-12) << b.transpose();
    EXPECT_LT(r.platform_displacement_m, 1e-12);
  }
  {
    Scenario sc = loadConfig(kSrc + "/tests/cli/data/impedance-freefloating.json");
    ImpedanceResult r = analyseImpedance(sc.robot, sc.state, parseImpedanceOptions(sc));
    ASSERT_GT(r.base.size(), 10u);
    for (const auto& b : r.base) EXPECT_LT((b - Eigen::Vector3d(0.5, -0.25, M_PI / 6)).norm(), 1e-12) << b.transpose();
    EXPECT_LT(r.platform_displacement_m, 1e-12);
    EXPECT_GT(r.progress.back(), 0.5);  // the step itself ran
  }
}

TEST(Impedance, SampleCountAndStiffnessAreCheckedBeforeAnyStep) {
  const std::string f = kSrc + "/configs/scenarios/ur3e-scout-impedance.json";
  // duration 1e308 s over sample 1e-300 s: the ratio is inf (above 1e5), refused at sample_s
  try {
    parseImpedanceOptions(loadConfig(f, {{"impedance.duration_s", "1e308"}, {"impedance.sample_s", "1e-300"}}));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/impedance/sample_s");
    EXPECT_NE(std::string(e.what()).find("inf samples"), std::string::npos) << e.what();
  }
  // 200 s / 0.002 s = 1e5 samples exactly (the division rounds above): accepted by the parser
  EXPECT_NO_THROW(parseImpedanceOptions(loadConfig(f, {{"impedance.duration_s", "200"}})));
  // K = 1e12 N/m on a task inertia of the order of 1 kg: w ~ 1e6 rad/s, so 3 s need about
  // 3 * 1e6 / 3 = 1e6 explicit steps at least (h w < 3): refused before the first step
  Scenario sc = loadConfig(f, {{"impedance.stiffness_N_per_m", "1e12"}});
  try {
    analyseImpedance(sc.robot, sc.state, parseImpedanceOptions(sc));
    FAIL() << "expected an AnalysisError";
  } catch (const AnalysisError& e) {
    EXPECT_NE(std::string(e.what()).find("too stiff to simulate"), std::string::npos) << e.what();
  }
}

TEST(Impedance, SimbodyReasonKeepsOnlyTheInnermostCause) {
  // the text Simbody 3.7 threw for a step that could not advance (captured from
  // `impedance --set robot.gravity.0=1e308` before the start check existed): two nested exceptions
  const std::string nested =
      "SimTK Exception thrown at AbstractIntegratorRep.cpp:428:\n"
      "  Integrator step failed at time 0 apparently because:\n"
      "SimTK Exception thrown at AbstractIntegratorRep.cpp:546:\n"
      "  Error detected by Simbody method AbstractIntegrator::takeOneStep(): Unable to advance time past 0.\n"
      "  (Required condition 't1 > t0' was not met.)\n";
  EXPECT_EQ(libraryReason(nested), "Unable to advance time past 0.");
  const std::string inertia =
      "SimTK Exception thrown at MassProperties.h:542:\n"
      "  Error detected by Simbody method Inertia::operator-=(): Diagonals of an Inertia matrix must satisfy the triangle inequality; got "
      "3.40808,0,0.\n"
      "  (Required condition 'Ixx+Iyy+Slop>=Izz && Ixx+Izz+Slop>=Iyy && Iyy+Izz+Slop>=Ixx' was not met.)\n";
  EXPECT_EQ(libraryReason(inertia), "Diagonals of an Inertia matrix must satisfy the triangle inequality; got 3.40808,0,0.");
  EXPECT_EQ(libraryReason("plain text"), "plain text");
}
