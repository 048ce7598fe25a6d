// impedance (seed 002 sec. III-A): the double diagonalization of footnote 2 and the simulated step
// against the linear closed loop of a hand-derived planar 2R.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "hstool/config.hpp"
#include "hstool/error.hpp"
#include "hstool/impedance.hpp"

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
  o.point = Eigen::Vector3d(0.6, 0, 0);
  o.axes = "xy";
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
  J << -l1 * std::sin(q1) - l2 * std::sin(q1 + q2), -l2 * std::sin(q1 + q2), l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l2 * std::cos(q1 + q2);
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
  o.axes = "xy";
  o.link = "link3";
  o.point = Eigen::Vector3d(1, 0, 0);
  o.step_m = Eigen::Vector3d(0.01, 0.005, 0);
  o.duration_s = 0.002;
  o.sample_s = 0.002;
  o.accuracy = 1e-12;
  o.null_damping = 0;
  ImpedanceResult a = analyseImpedance(robot, s, o);
  o.null_damping = 20;
  ImpedanceResult b = analyseImpedance(robot, s, o);
  ASSERT_EQ(a.t.size(), 2u);
  EXPECT_LT((a.tool[1] - b.tool[1]).norm(), 1e-7);
  EXPECT_TRUE(a.redundant);
  o.duration_s = 1.5;
  o.accuracy = 1e-8;
  o.null_damping = 0;
  ImpedanceResult c = analyseImpedance(robot, s, o);
  o.null_damping = 20;
  ImpedanceResult d = analyseImpedance(robot, s, o);
  EXPECT_GT(c.null_speed.back(), 10 * d.null_speed.back());
}
