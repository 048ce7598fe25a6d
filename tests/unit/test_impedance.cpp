// impedance (seed 002 sec. III-A): the double diagonalization of footnote 2 and the simulated step
// against the linear closed loop of a hand-derived planar 2R.
#include <algorithm>
#include <cmath>
#include <cstdio>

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

// ---- issue 21, seed 002: the potentials of sec. III-B (eq. 11-13, 17) and their task priorities (eq. 21-23)

namespace {
// the 2R of tests/cli/data/two-link.json (l 0.8, 0.6 m; limits j1 +-170 deg, j2 +-150 deg; gravity 0),
// planar task axes at the tool
ImpedanceOptions twoLinkOptions() {
  ImpedanceOptions o;
  o.link = "l2";
  o.point_m = Eigen::Vector3d(0.6, 0, 0);
  o.axes = TaskAxes::XY;
  o.accuracy = 1e-9;
  return o;
}
Eigen::Vector3d twoLinkTool(double q1, double q2) {
  return Eigen::Vector3d(0.8 * std::cos(q1) + 0.6 * std::cos(q1 + q2), 0.8 * std::sin(q1) + 0.6 * std::sin(q1 + q2), 0);
}
// central differences of an energy over the arm joints
template <class F>
Eigen::VectorXd fdGradient(const RobotState& s0, F energy, double h) {
  Eigen::VectorXd g(s0.q.size());
  for (Eigen::Index k = 0; k < s0.q.size(); ++k) {
    RobotState a = s0, b = s0;
    a.q[k] += h;
    b.q[k] -= h;
    g[k] = (energy(a) - energy(b)) / (2 * h);
  }
  return g;
}
}  // namespace

TEST(Impedance, EndStopTorqueIsMinusTheFiniteDifferenceGradientOfItsEnergy) {
  // seed 002 eq. 17: tau_lim = -(dV_lim/dq)^T. V_lim by hand: 1/2 k rho (rho - d)^2 / d per active side.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  o.end_stops.on = true;
  o.end_stops.activation_rad = 0.3;
  o.end_stops.stiffness_Nm_per_rad = 20;
  RobotState s = sc.state;
  s.q << -170 * M_PI / 180 + 0.2, 150 * M_PI / 180 - 0.1;  // j1 0.2 rad above its lower limit, j2 0.1 below its upper
  s.qdot.setZero();
  const ImpedanceTerms t = impedanceTermsAt(sc.robot, s, o);
  const double rho = 0.3, k = 20;
  auto V = [&](double d) { return 0.5 * k * rho * (rho - d) * (rho - d) / d; };  // hand calculation
  EXPECT_NEAR(t.end_stop_energy_J, V(0.2) + V(0.1), 1e-9);
  const Eigen::VectorXd g = fdGradient(
      s, [&](const RobotState& x) { return impedanceTermsAt(sc.robot, x, o).end_stop_energy_J; }, 1e-6);
  EXPECT_NEAR((t.end_stop_torque_Nm + g).norm(), 0, 1e-6 * g.norm()) << t.end_stop_torque_Nm.transpose() << " vs " << -g.transpose();
  EXPECT_GT(t.end_stop_torque_Nm[0], 0);  // pushes j1 up, away from its lower limit
  EXPECT_LT(t.end_stop_torque_Nm[1], 0);  // pushes j2 down, away from its upper limit
  // outside the activation distance: nothing
  s.q << 0.3, 1.0;
  const ImpedanceTerms z = impedanceTermsAt(sc.robot, s, o);
  EXPECT_EQ(z.end_stop_energy_J, 0);
  EXPECT_EQ(z.end_stop_torque_Nm.norm(), 0);
}

TEST(Impedance, SingularityTorqueIsMinusTheFiniteDifferenceGradientOfItsEnergy) {
  // seed 002 eq. 11-13 on the 2R's planar task Jacobian: m = sqrt(det(J J^T)) = |det J| = l1 l2 |sin q2|
  // (hand calculation), V = k_s (m - m_0)^2 below m_0, tau = -(dV/dq)^T.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  o.singularity.on = true;
  o.singularity.k_s = 50;
  o.singularity.m_0 = 0.3;
  RobotState s = sc.state;
  s.q << 0.4, 20 * M_PI / 180;
  s.qdot.setZero();
  const ImpedanceTerms t = impedanceTermsAt(sc.robot, s, o);
  const double m = 0.8 * 0.6 * std::sin(20 * M_PI / 180);
  EXPECT_NEAR(t.manipulability, m, 1e-12);
  EXPECT_NEAR(t.singularity_energy_J, 50 * (m - 0.3) * (m - 0.3), 1e-10);
  const Eigen::VectorXd g = fdGradient(
      s, [&](const RobotState& x) { return impedanceTermsAt(sc.robot, x, o).singularity_energy_J; }, 1e-5);
  EXPECT_NEAR((t.singularity_torque_Nm + g).norm(), 0, 1e-6 * g.norm()) << t.singularity_torque_Nm.transpose() << " vs " << -g.transpose();
  // by hand: dV/dq2 = 2 k_s (m - m_0) l1 l2 cos q2, dV/dq1 = 0
  EXPECT_NEAR(t.singularity_torque_Nm[1], -2 * 50 * (m - 0.3) * 0.48 * std::cos(20 * M_PI / 180), 1e-6);
  EXPECT_NEAR(t.singularity_torque_Nm[0], 0, 1e-7);
}

TEST(Impedance, RunTowardAJointLimitStopsShortOfIt) {
  // a set-point 0.25 m from the 2R's shoulder needs cos q2 = (0.25^2 - l1^2 - l2^2) / (2 l1 l2), q2 = 167.6 deg, beyond
  // j2's 150 deg limit. The simulated plant has no end stops of its own: with the end stops in the null
  // space of the (non-redundant) task they have no effect (N = 0) and j2 passes 150 deg; at the main level
  // (eq. 21's top priority) the arm stops short of the limit.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 30 * M_PI / 180, 120 * M_PI / 180;
  s.qdot.setZero();
  const Eigen::Vector3d x0 = twoLinkTool(s.q[0], s.q[1]);
  o.step_m = x0 * (0.25 / x0.norm() - 1);
  o.duration_s = 3;
  o.end_stops.on = true;
  o.end_stops.activation_rad = 0.3;
  o.end_stops.stiffness_Nm_per_rad = 20;
  o.end_stops.damping_Nms_per_rad = 1;
  const double upper = 150 * M_PI / 180;
  auto maxQ2 = [](const ImpedanceResult& r) {
    double q = -1e9;
    for (const auto& x : r.q) q = std::max(q, x[1]);
    return q;
  };
  o.end_stops.space = TermSpace::Null;
  const ImpedanceResult free_run = analyseImpedance(sc.robot, s, o);
  EXPECT_GT(maxQ2(free_run), upper + 0.1);
  // review 002 #3: past the limit is reported (the set-point needs q2 = 167.6 deg > 150 deg, hand calculation
  // above), and a null-space potential leaves max_energy_increase_J uncertified (null in the JSON)
  EXPECT_LT(free_run.min_limit_distance, 0);
  EXPECT_TRUE(std::any_of(free_run.warnings.begin(), free_run.warnings.end(),
                          [](const std::string& w) { return w.find("joint 'j2' went") != std::string::npos; }));
  EXPECT_FALSE(free_run.energy_note.empty());
  EXPECT_TRUE(toJson(free_run)["potentials"]["max_energy_increase_J"].is_null());
  o.end_stops.space = TermSpace::Main;
  const ImpedanceResult r = analyseImpedance(sc.robot, s, o);
  EXPECT_LT(maxQ2(r), upper);
  EXPECT_GT(r.min_limit_distance, 0);
  EXPECT_EQ(r.min_limit_joint, "j2");
  EXPECT_EQ(r.main_space_terms.size(), 2u);  // the impedance and the end stops
  EXPECT_TRUE(r.energy_note.empty());
  // review 002 #10: the series' min_limit_distance column exists because j1, j2 have limits; without any
  // limited joint it is left out (as the JSON's null), never written as 0
  EXPECT_NE(seriesCsv(r).find("min_limit_distance"), std::string::npos);
  ImpedanceResult nolim = r;
  nolim.min_limit_joint.clear();
  EXPECT_EQ(seriesCsv(nolim).find("min_limit_distance"), std::string::npos);
  EXPECT_TRUE(std::none_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) { return w.find("went") != std::string::npos; }));
}

TEST(Impedance, RunTowardTheStretchedSingularityKeepsTheManipulability) {
  // a set-point 1.6 m out, beyond the 2R's 1.4 m reach: without the potential the arm stretches into its
  // singularity (q2 -> 0, the run stops there); with eq. 12-13 at the main level it comes to rest where
  // the spring's pull on q2 balances the potential. Hand calculation of that rest (the arm along the
  // set-point, F = K (R_d - r) radial): K (R_d - r) l1 l2 sin q2 / r = 2 k_s (m_0 - l1 l2 sin q2) l1 l2 cos q2,
  // r^2 = l1^2 + l2^2 + 2 l1 l2 cos q2; solved here by bisection.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 0, 60 * M_PI / 180;
  s.qdot.setZero();
  const Eigen::Vector3d x0 = twoLinkTool(s.q[0], s.q[1]);
  const double Rd = 1.6, K = 500, ks = 500, m0 = 0.2, l12 = 0.48;
  o.step_m = x0 * (Rd / x0.norm() - 1);
  o.duration_s = 4;
  EXPECT_THROW(analyseImpedance(sc.robot, s, o), AnalysisError);
  o.singularity.on = true;
  o.singularity.k_s = ks;
  o.singularity.m_0 = m0;
  o.singularity.space = TermSpace::Main;
  const ImpedanceResult r = analyseImpedance(sc.robot, s, o);
  auto balance = [&](double q2) {
    const double rr = std::sqrt(0.64 + 0.36 + 2 * l12 * std::cos(q2)), mm = l12 * std::sin(q2);
    return K * (Rd - rr) * mm / rr - 2 * ks * (m0 - mm) * l12 * std::cos(q2);
  };
  double a = 1e-6, b = std::asin(m0 / l12);  // balance(a) < 0 < balance(b)
  for (int i = 0; i < 100; ++i) ((balance(0.5 * (a + b)) < 0) ? a : b) = 0.5 * (a + b);
  const double m_rest = l12 * std::sin(0.5 * (a + b));
  EXPECT_NEAR(r.manipulability.back(), m_rest, 2e-3 * m_rest);
  EXPECT_LT(r.manipulability.back(), m0);  // the potential acts only below m_0, so the rest is below it
  // the dynamic approach overshoots the rest (the task modes have zeta = 0.7) but stays well away from
  // the singularity that stops the run without the potential (measured: 0.80 m_rest)
  EXPECT_GT(r.min_manipulability, 0.5 * m_rest);
  std::printf("stretched run: m_rest (hand) %.6g, final m %.6g, min m %.6g\n", m_rest, r.manipulability.back(), r.min_manipulability);
}

TEST(Impedance, EnergyDoesNotIncreaseWithoutExternalInput) {
  // passivity of the impedance + the potentials at the main level (seed 002 sec. III: every term is a
  // potential gradient or a damping): the 2R starts displaced from its set-point at rest (no set-point
  // motion, gravity 0 and compensated, base fixed), folding into j2's end stop with the singularity
  // potential active near the fold (m = 0.24 at q2 = 150 deg < m_0 = 0.3). The total energy T + 1/2 e^T K e
  // + V_lim + V_sa may not rise over any earlier sample by more than the integrator's error
  // (1e-7 of the initial energy; accuracy 1e-9).
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 30 * M_PI / 180, 120 * M_PI / 180;
  s.qdot.setZero();
  const Eigen::Vector3d x0 = twoLinkTool(s.q[0], s.q[1]);
  o.step_m = x0 * (0.25 / x0.norm() - 1);
  o.duration_s = 3;
  o.end_stops = {true, 0.3, 20, 1, TermSpace::Main};
  o.singularity = {true, 50, 0.3, TermSpace::Main};
  const ImpedanceResult r = analyseImpedance(sc.robot, s, o);
  ASSERT_GT(r.energy_J.size(), 1000u);
  EXPECT_NEAR(r.energy_J.front(), 0.5 * 500 * o.step_m.squaredNorm(), 1e-9);  // at rest: the spring alone
  // the set-point is out of reach behind the end stop: the rest keeps spring and end-stop energy
  EXPECT_LT(r.energy_J.back(), r.energy_J.front());
  EXPECT_LE(r.max_energy_increase_J, 1e-7 * r.energy_J.front());
  std::printf("passivity run: E0 %.6g J, E_end %.6g J, largest rise %.3g J\n", r.energy_J.front(), r.energy_J.back(),
              r.max_energy_increase_J);
}

TEST(Impedance, PotentialBlocksAndASecondTcpNameTheirPath) {
  const std::string f = kSrc + "/configs/scenarios/ur3e-scout-impedance.json";
  auto pointer = [&](std::vector<Override> ov) {
    try {
      parseImpedanceOptions(loadConfig(f, ov));
    } catch (const InputError& e) {
      return e.pointer();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(pointer({{"impedance.end_stops", "{\"activation_rad\": 0}"}}), "/impedance/end_stops/activation_rad");
  EXPECT_EQ(pointer({{"impedance.end_stops", "{\"stiffness_Nm_per_rad\": -1}"}}), "/impedance/end_stops/stiffness_Nm_per_rad");
  EXPECT_EQ(pointer({{"impedance.end_stops", "{\"space\": \"side\"}"}}), "/impedance/end_stops/space");
  EXPECT_EQ(pointer({{"impedance.end_stops", "{\"gain\": 1}"}}), "/impedance/end_stops/gain");
  EXPECT_EQ(pointer({{"impedance.singularity_avoidance", "{\"m_0\": 0}"}}), "/impedance/singularity_avoidance/m_0");
  EXPECT_EQ(pointer({{"impedance.singularity_avoidance", "{\"k_s\": -2}"}}), "/impedance/singularity_avoidance/k_s");
  EXPECT_EQ(pointer({{"impedance.collision_avoidance", "{\"pairs\": []}"}}), "/impedance/collision_avoidance/pairs");
  EXPECT_EQ(pointer({{"impedance.collision_avoidance", "{\"pairs\": [{\"a\": {\"link\": \"nolink\"}, \"b\": {\"point\": [1, 0, 0]}}]}"}}),
            "/impedance/collision_avoidance/pairs/0/a/link");
  EXPECT_EQ(pointer({{"impedance.collision_avoidance",
                      "{\"pairs\": [{\"a\": {\"link\": \"link6\"}, \"b\": {\"point\": [1, 0, 0]}}], \"activation_m\": -1}"}}),
            "/impedance/collision_avoidance/activation_m");
  // review 002 #9: sizes that overflow V are refused at parse time (the UR3e's widest joint range is 720 deg,
  // 12.57 rad; m_0 <= 1e3, activation_m <= 100 m), not by a failed run
  EXPECT_EQ(pointer({{"impedance.end_stops", "{\"activation_rad\": 1e200}"}}), "/impedance/end_stops/activation_rad");
  EXPECT_EQ(pointer({{"impedance.singularity_avoidance", "{\"m_0\": 1e200}"}}), "/impedance/singularity_avoidance/m_0");
  EXPECT_EQ(pointer({{"impedance.collision_avoidance",
                      "{\"pairs\": [{\"a\": {\"link\": \"link6\"}, \"b\": {\"point\": [1, 0, 0]}}], \"activation_m\": 1e200}"}}),
            "/impedance/collision_avoidance/activation_m");
  // seed 002 eq. 4, 7 (two TCPs) are not built: a second point is refused at its path
  EXPECT_EQ(pointer({{"impedance.point", "[{\"link\": \"link6\"}, {\"link\": \"link6\"}]"}}), "/impedance/point/1");
  const ImpedanceOptions o = parseImpedanceOptions(
      loadConfig(f, {{"impedance.end_stops", "{\"space\": \"main\"}"}, {"impedance.singularity_avoidance", "{\"m_0\": 0.02}"}}));
  EXPECT_TRUE(o.end_stops.on);
  EXPECT_EQ(o.end_stops.space, TermSpace::Main);
  EXPECT_EQ(o.singularity.space, TermSpace::Null);  // the paper's place (eq. 23)
  EXPECT_EQ(o.singularity.m_0, 0.02);
  EXPECT_FALSE(parseImpedanceOptions(loadConfig(f)).potentials());  // off by default
}

TEST(Impedance, PlatformRunReportsNoPassivityNumber) {
  // review 002 #2: with the platform's admittance (eq. 2) the base bodies move under prescribed motion, so
  // calcKineticEnergy + springs is no storage function (by construction: the admittance's own 1/2 v^T M_b v
  // is not in it, and the base bodies' kinetic energy is driven by the motion): no passivity number.
  const std::string f = kSrc + "/configs/scenarios/ur3e-scout-impedance.json";
  const Scenario sc = loadConfig(f, {{"impedance.end_stops", "{\"space\": \"main\"}"}, {"impedance.duration_s", "0.05"}});
  ImpedanceOptions o = parseImpedanceOptions(sc);
  ASSERT_TRUE(o.platform);
  const ImpedanceResult r = analyseImpedance(sc.robot, sc.state, o);
  EXPECT_NE(r.energy_note.find("platform"), std::string::npos);
  EXPECT_TRUE(toJson(r)["potentials"]["max_energy_increase_J"].is_null());
}

TEST(Impedance, PointPairTorqueIsMinusTheFiniteDifferenceGradientOfItsEnergy) {
  // seed 002 eq. 9-10 on the 2R at q = (0.3, 160 deg): an obstacle point 0.08 m from the tool and a
  // self-collision pair (0.3 m along l2, 0.2 m along l1), spheres of radius sum 0.02 m, activation 0.4 m,
  // k = 500 N/m. V by hand from the points' positions (the progressive spring of eq. 17's end stops);
  // at rest the damping is 0, so tau = -(dV/dq)^T by central differences.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 0.3, 160 * M_PI / 180;
  s.qdot.setZero();
  const Eigen::Vector3d tool = twoLinkTool(s.q[0], s.q[1]), obstacle = tool + Eigen::Vector3d(0.08 * 0.6, 0.08 * 0.8, 0);
  o.collision.on = true;
  o.collision.pairs = {{"l2", "", Eigen::Vector3d(0.6, 0, 0), obstacle},
                       {"l2", "l1", Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0.2, 0, 0)}};
  o.collision.radius_m = 0.02;
  o.collision.activation_m = 0.4;
  o.collision.stiffness_N_per_m = 500;
  o.collision.damping_Ns_per_m = 10;
  const ImpedanceTerms t = impedanceTermsAt(sc.robot, s, o);
  const double q1 = s.q[0], q12 = s.q[0] + s.q[1];
  const Eigen::Vector3d pa(0.8 * std::cos(q1) + 0.3 * std::cos(q12), 0.8 * std::sin(q1) + 0.3 * std::sin(q12), 0);
  const Eigen::Vector3d pb(0.2 * std::cos(q1), 0.2 * std::sin(q1), 0);
  auto V = [](double d) { return 0.5 * 500 * 0.4 * (0.4 - d) * (0.4 - d) / d; };
  EXPECT_NEAR(t.collision_energy_J, V(0.08 - 0.02) + V((pa - pb).norm() - 0.02), 1e-9);
  EXPECT_NEAR(t.min_pair_distance_m, 0.06, 1e-12);
  const Eigen::VectorXd g = fdGradient(
      s, [&](const RobotState& x) { return impedanceTermsAt(sc.robot, x, o).collision_energy_J; }, 1e-7);
  EXPECT_NEAR((t.collision_torque_Nm + g).norm(), 0, 1e-6 * g.norm()) << t.collision_torque_Nm.transpose() << " vs " << -g.transpose();
}

TEST(Impedance, PointPairDampingActsOnTheArmRatesAlongThePair) {
  // review 002 #6: eq. 9's damping along the pair, -c (rho - d)/rho d', with d' = n^T (J_a - J_b) q'_arm, so its
  // power q'^T tau = -c zone d'^2 <= 0. Hand calculation on the 2R: obstacle 0.1 m from the tool along
  // u = (0.6, 0.8), tool Jacobian J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]] (b is a world point,
  // J_b = 0), n = -u; the spring part is the same at any q' (the FD test above), so tau(q') - tau(0) is the damping.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 0.3, 1.2;
  s.qdot.setZero();
  const Eigen::Vector3d u(0.6, 0.8, 0), tool = twoLinkTool(s.q[0], s.q[1]);
  o.collision.on = true;
  o.collision.pairs = {{"l2", "", Eigen::Vector3d(0.6, 0, 0), tool + 0.1 * u}};
  o.collision.radius_m = 0.02;
  o.collision.activation_m = 0.2;
  o.collision.damping_Ns_per_m = 30;
  const ImpedanceTerms t0 = impedanceTermsAt(sc.robot, s, o);
  s.qdot << 0.7, -0.4;
  const ImpedanceTerms t1 = impedanceTermsAt(sc.robot, s, o);
  const double s1 = std::sin(s.q[0]), c1 = std::cos(s.q[0]), s12 = std::sin(s.q[0] + s.q[1]), c12 = std::cos(s.q[0] + s.q[1]);
  Eigen::Matrix2d J;
  J << -0.8 * s1 - 0.6 * s12, -0.6 * s12, 0.8 * c1 + 0.6 * c12, 0.6 * c12;
  const Eigen::Vector2d n = -u.head<2>(), qd = s.qdot;
  const double ddot = n.dot(J * qd), zone = 1 - (0.1 - 0.02) / 0.2;
  const Eigen::Vector2d expected = J.transpose() * n * (-30 * zone * ddot);
  EXPECT_NEAR((t1.collision_torque_Nm - t0.collision_torque_Nm - expected).norm(), 0, 1e-9 * expected.norm()) << expected.transpose();
  EXPECT_LT(qd.dot(t1.collision_torque_Nm - t0.collision_torque_Nm), 0);  // dissipative
}

TEST(Impedance, PairInContactAtTheStartNamesItsPath) {
  // review 002 #9: pair 1 puts the obstacle on the tool point itself (surface distance -radius by
  // construction); pair 0 is 1 m away. An input error (exit 3) at that pair's path, naming the file.
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  o.source_file = "scenario.json";
  RobotState s = sc.state;
  s.q << 0.3, 1.0;
  s.qdot.setZero();
  const Eigen::Vector3d tool = twoLinkTool(s.q[0], s.q[1]);
  o.collision.on = true;
  o.collision.pairs = {{"l2", "", Eigen::Vector3d(0.6, 0, 0), tool + Eigen::Vector3d(1, 0, 0)},
                       {"l2", "", Eigen::Vector3d(0.6, 0, 0), tool}};
  o.collision.radius_m = 0.02;
  try {
    analyseImpedance(sc.robot, s, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/impedance/collision_avoidance/pairs/1");
    EXPECT_EQ(e.file(), "scenario.json");
    EXPECT_NE(e.message().find("-0.02 m"), std::string::npos) << e.message();
  }
}

TEST(Impedance, PairThatNoArmJointMovesIsRefused) {
  // review 002 #11: the 2R's base link is moved by neither j1 nor j2 (by the robot's tree), so a pair from it to
  // a world point keeps its distance whatever q: refused at its path, exit 3
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  o.source_file = "scenario.json";
  o.collision.on = true;
  o.collision.pairs = {{"l2", "", Eigen::Vector3d(0.6, 0, 0), Eigen::Vector3d(5, 0, 0)},
                       {"base", "", Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 0, 0)}};
  try {
    analyseImpedance(sc.robot, sc.state, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/impedance/collision_avoidance/pairs/1");
  }
}

TEST(Impedance, RunPastAnObstacleNeverTouchesItAndStaysPassive) {
  // a 0.2 m step of the 2R's tool along x with an obstacle sphere (radius sum 0.04 m) 0.1 m ahead, on the
  // path's midpoint; activation 0.05 m, so start and set-point (both 0.06 m from the surface) are outside
  // it. A repulsive field on a point obstacle has no equilibrium in front of it that the arm's coupling
  // keeps (the front is a saddle): eq. 9-10 at the main level (eq. 21's tight avoidance) must keep the
  // surface distance above 0 while the tool goes round it to its set-point, and the closed loop stays
  // passive (no rise of the total energy above 1e-7 of the start's 1/2 K |step|^2 = 10 J).
  Scenario sc = loadConfig(kSrc + "/tests/cli/data/two-link.json");
  ImpedanceOptions o = twoLinkOptions();
  RobotState s = sc.state;
  s.q << 30 * M_PI / 180, 90 * M_PI / 180;
  s.qdot.setZero();
  const Eigen::Vector3d x0 = twoLinkTool(s.q[0], s.q[1]);
  o.step_m = Eigen::Vector3d(0.2, 0, 0);
  o.duration_s = 3;
  o.collision.on = true;
  o.collision.pairs = {{"l2", "", Eigen::Vector3d(0.6, 0, 0), x0 + Eigen::Vector3d(0.1, 0, 0)}};
  o.collision.radius_m = 0.04;
  o.collision.activation_m = 0.05;
  o.collision.stiffness_N_per_m = 1000;
  o.collision.damping_Ns_per_m = 20;
  const ImpedanceResult r = analyseImpedance(sc.robot, s, o);
  ASSERT_TRUE(r.min_pair_distance_m.has_value());
  EXPECT_GT(*r.min_pair_distance_m, 0);
  EXPECT_NEAR(r.progress.back(), 1, 0.02);  // round it, at the set-point
  EXPECT_NEAR(r.energy_J.front(), 0.5 * 500 * 0.04, 1e-9);
  EXPECT_LE(r.max_energy_increase_J, 1e-7 * r.energy_J.front());
  // the same pair in the null space of the non-redundant task (N = 0) has no effect: the straight path
  // runs through the sphere
  o.collision.space = TermSpace::Null;
  const ImpedanceResult through = analyseImpedance(sc.robot, s, o);
  EXPECT_LT(*through.min_pair_distance_m, 0);
  // review 002 #1: the pair is listed at the level it acts on, and the N = 0 warning counts it (the 2R has
  // 2 joints for 2 task axes: not redundant by construction, so the warning is expected by counting)
  EXPECT_EQ(r.main_space_terms.back(), "point-pair collision avoidance (eq. 9-10)");
  EXPECT_TRUE(r.warnings.empty() || r.warnings.front().find("N = 0") == std::string::npos);
  EXPECT_EQ(through.null_space_terms.back(), "point-pair collision avoidance (eq. 9-10)");
  EXPECT_TRUE(std::any_of(through.warnings.begin(), through.warnings.end(),
                          [](const std::string& w) { return w.find("not redundant") != std::string::npos; }));
  std::printf("obstacle run: min surface distance %.4g m, final progress %.4g, largest energy rise %.3g J\n", *r.min_pair_distance_m,
              r.progress.back(), r.max_energy_increase_J);
}

TEST(Impedance, NullSpacePotentialDoesNotDisturbTheTaskButAMainOneDoes) {
  // eq. 21-23 as stated (TermSpace): a term in the null space enters as N tau with the dynamically
  // consistent N, so it gives no task acceleration (J M^-1 N = 0); at the main level it does. The
  // redundant planar 3R (2 task axes) at rest, the singularity potential active at the start
  // (m_0 = 2.5 above its m = 1.80): over 2 ms the tool with the null-space term matches the run without
  // it to the third-order effect of the different joint velocities (< 1e-7 m, as the null-space damping
  // test above); at the main level it moves the tool by more (> 1e-6 m).
  RobotModel robot = loadRobot(kSrc + "/configs/robots/seed000-planar3-fixed.json");
  RobotState s;
  s.q = Eigen::Vector3d(27.76, 113.24, -120.99) * M_PI / 180;
  s.qdot = Eigen::Vector3d::Zero();
  ImpedanceOptions o;
  o.axes = TaskAxes::XY;
  o.link = "link3";
  o.point_m = Eigen::Vector3d(1, 0, 0);
  o.step_m = Eigen::Vector3d(0.01, 0.005, 0);
  o.duration_s = 0.002;
  o.sample_s = 0.002;
  o.accuracy = 1e-12;
  o.null_damping_Nms_per_rad = 0;
  const ImpedanceResult a = analyseImpedance(robot, s, o);
  o.singularity = {true, 20, 2.5, TermSpace::Null};
  const ImpedanceTerms t = impedanceTermsAt(robot, s, o);
  ASSERT_GT(t.singularity_torque_Nm.norm(), 1.0);  // the potential acts here
  const ImpedanceResult b = analyseImpedance(robot, s, o);
  o.singularity.space = TermSpace::Main;
  const ImpedanceResult c = analyseImpedance(robot, s, o);
  EXPECT_LT((a.tool[1] - b.tool[1]).norm(), 1e-7);
  EXPECT_GT((a.tool[1] - c.tool[1]).norm(), 1e-6);
  // review 002 #5: the null-space term must act (dropping N tau_null would make b equal a). Closed form: the
  // task torque J^T F alone gives no null-space speed, (I - J^+ J) M^-1 J^T = M^-1 J^T - M^-1 J^T Lambda J M^-1 J^T
  // = 0, so a's null_speed is 0 up to second order in t while b's grows as t (I - J^+ J) M^-1 N tau_sa != 0.
  EXPECT_GT(b.null_speed.back(), 100 * a.null_speed.back() + 1e-9);
  std::printf("null-space speed at 2 ms: %.3g rad/s (null-space potential), %.3g rad/s (none)\n", b.null_speed.back(), a.null_speed.back());
  EXPECT_EQ(b.null_space_terms.back(), "singularity avoidance (eq. 11-13)");
  EXPECT_EQ(c.main_space_terms.back(), "singularity avoidance (eq. 11-13)");
  std::printf("null vs main: tool offset %.3g m (null), %.3g m (main), |tau_sa| %.4g N m\n", (a.tool[1] - b.tool[1]).norm(),
              (a.tool[1] - c.tool[1]).norm(), t.singularity_torque_Nm.norm());
}
