// `hs-tool manipulability`: the indices at one configuration as a driver over named steps: the task
// Jacobian, the kinematic indices (seed 002 eq. 11), the dynamic indices (Yoshikawa 1985, Khatib
// 1995), the whole-body Jacobian (seed 003 eq. 1-3), the gravity load and seed 003's objectives
// (eq. 29-38), the singularity potential (seed 002 eq. 12). The optimizer is in optimize.cpp.
#include "hstool/analyses/manipulability.hpp"
#include "hstool/analyses/task_axes.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/model/kinematics.hpp"
#include "hstool/multibody/multibody.hpp"
#include "manipulability_steps.hpp"

namespace hstool {

namespace {

using manipulability::diffDriveColumns;

/// The frame Jacobian at the point (rows [v; w]) and its arm columns (base and wheels held).
struct ArmJacobian {
  Eigen::MatrixXd full, arm;
};
/// A fixed base without reaction wheels (issue 22): the arm joints are all the mobilities, and the
/// Jacobian and the mass matrix come from the model's own kinematics (`kin`, null otherwise).
ArmJacobian armJacobian(Multibody& mb, const Kinematics* kin, const ManipulabilityOptions& o, size_t n) {
  ArmJacobian J;
  if (kin) {
    J.arm = kin->frameJacobian(o.link, o.point_link_m);
    J.full = J.arm;
    return J;
  }
  J.full = mb.frameJacobian(o.link, o.point_link_m);
  J.arm = Eigen::MatrixXd(6, static_cast<Eigen::Index>(n));
  for (size_t j = 0; j < n; ++j) J.arm.col(static_cast<Eigen::Index>(j)) = J.full.col(mb.jointU(static_cast<int>(j)));
  return J;
}

/// The singular values and axes of res.J, Yoshikawa's index (seed 002 eq. 11: sqrt(det(J J^T)) =
/// the product of the singular values, 0 when rank-deficient) and the condition number.
void kinematicIndices(ManipulabilityResult& res) {
  res.rows = static_cast<int>(res.J.rows());
  res.cols = static_cast<int>(res.J.cols());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(res.J, Eigen::ComputeFullU);
  res.singular_values = svd.singularValues();
  res.principal_axes = svd.matrixU();
  const Eigen::Index r = std::min(res.J.rows(), res.J.cols());
  res.yoshikawa = res.J.rows() > res.J.cols() ? 0.0 : res.singular_values.head(r).prod();
  const double smax = res.singular_values.size() ? res.singular_values[0] : 0;
  res.sigma_min = res.J.rows() > res.J.cols() ? 0.0 : res.singular_values[r - 1];
  const double tiny = 1e-12 * std::max(1.0, smax);
  if (res.sigma_min > tiny) res.condition = smax / res.sigma_min;
  res.inverse_condition = smax > 0 ? res.sigma_min / smax : 0;
  if (!res.condition) res.notes.push_back("the Jacobian is singular here (sigma_min = " + fmtNum(res.sigma_min) + ")");
}

/// The dynamic indices with the listed joints held: sqrt(det(J M^-1 M^-T J^T)) (Yoshikawa 1985) and
/// the operational-space inertia Lambda = (J M^-1 J^T)^-1 of the chosen rows (Khatib 1995).
void dynamicIndices(ManipulabilityResult& res, Multibody& mb, const Kinematics* kin, const ManipulabilityOptions& o, size_t n) {
  const Eigen::MatrixXd M = kin ? kin->massMatrix() : mb.massMatrix();
  auto jointU = [&](int j) { return kin ? j : mb.jointU(j); };
  std::vector<int> freeU;
  for (size_t j = 0; j < n; ++j)
    if (std::find(o.locked_joints.begin(), o.locked_joints.end(), static_cast<int>(j)) == o.locked_joints.end())
      freeU.push_back(jointU(static_cast<int>(j)));
  const Eigen::Index nf = static_cast<Eigen::Index>(freeU.size());
  Eigen::MatrixXd Mf(nf, nf), Jf(res.J.rows(), nf);
  for (Eigen::Index a = 0; a < nf; ++a) {
    for (Eigen::Index b = 0; b < nf; ++b) Mf(a, b) = M(freeU[static_cast<size_t>(a)], freeU[static_cast<size_t>(b)]);
    int col = -1;
    for (size_t j = 0; j < n; ++j)
      if (jointU(static_cast<int>(j)) == freeU[static_cast<size_t>(a)]) col = static_cast<int>(j);
    Jf.col(a) = res.J.col(col);
  }
  if (nf == 0) return;
  Eigen::MatrixXd MinvJt = Mf.ldlt().solve(Jf.transpose());  // M^-1 J^T
  Eigen::MatrixXd JMinv = MinvJt.transpose();
  double det = (JMinv * JMinv.transpose()).determinant();
  res.dynamic_manipulability = det > 0 ? std::sqrt(det) : 0.0;
  // operational-space inertia of the chosen rows: Lambda = (J M^-1 J^T)^-1 (Khatib 1995)
  Eigen::MatrixXd Linv = Jf * MinvJt;
  Eigen::JacobiSVD<Eigen::MatrixXd> ls(Linv);
  const Eigen::Index k = ls.singularValues().size();
  if (k > 0 && ls.singularValues()[k - 1] > 1e-12 * std::max(1.0, ls.singularValues()[0]))
    res.lambda = Linv.inverse();
  else
    res.notes.push_back("the operational-space inertia is undefined here (J M^-1 J^T is singular): reported as null");
}

/// The effective masses along the options' directions with the locked joints held (Khatib 1995;
/// Multibody::effectiveMassAt, or on `kin` the same effectiveMass and inertia check).
void effectiveMasses(ManipulabilityResult& res, const Multibody& mb, const Kinematics* kin, const ManipulabilityOptions& o) {
  const RobotModel& r = mb.model();
  for (const auto& u : o.directions) {
    if (!kin) {
      res.effective_masses.push_back({u, mb.effectiveMassAt(o.link, o.point_link_m, u, o.locked_joints, false)});
      continue;
    }
    const Eigen::MatrixXd Mr = kin->rigidMassMatrix();
    std::vector<Eigen::Index> free;
    for (size_t j = 0; j < r.dof(); ++j)
      if (std::find(o.locked_joints.begin(), o.locked_joints.end(), static_cast<int>(j)) == o.locked_joints.end()) {
        const Eigen::Index k = static_cast<Eigen::Index>(j);
        if (!(Mr(k, k) > 1e-12)) throwNoInertiaAbout(r, j, "free (not locked) for this effective mass");
        free.push_back(k);
      }
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(r.dof()), static_cast<Eigen::Index>(free.size()));
    for (size_t c = 0; c < free.size(); ++c) N(free[c], static_cast<Eigen::Index>(c)) = 1;
    res.effective_masses.push_back({u, effectiveMass(kin->massMatrix(), kin->stationJacobian(o.link, o.point_link_m), u, N)});
  }
}

/// The whole-body Jacobian with a moving base (seed 003 eq. 1-3): diff-drive [J_b P(psi), J_m] over
/// (v, omega, q); other moving bases: their mobilities directly.
void wholeBodyJacobian(ManipulabilityResult& res, const Multibody& mb, const ArmJacobian& J, size_t n) {
  const RobotModel& robot = mb.model();
  if (!robot.base.moving()) return;
  const std::vector<int> bu = mb.baseU();
  const bool dd = robot.base.type == BaseType::DiffDrive;
  const Eigen::Index nb = dd ? 2 : static_cast<Eigen::Index>(bu.size());
  Eigen::MatrixXd Jw(6, nb + static_cast<Eigen::Index>(n));
  if (dd) {
    Jw.leftCols(2) = diffDriveColumns(mb, J.full);
  } else {
    for (Eigen::Index k = 0; k < nb; ++k) Jw.col(k) = J.full.col(bu[static_cast<size_t>(k)]);
  }
  for (size_t j = 0; j < n; ++j) Jw.col(nb + static_cast<Eigen::Index>(j)) = J.arm.col(static_cast<Eigen::Index>(j));
  res.whole_body_jacobian = Jw;
  res.whole_body_columns = dd ? "v (m/s), omega (rad/s), then the arm joints" : "the base mobilities (Simbody order), then the arm joints";
}

/// The gravity holding torques g(q) and their share of the torque limits.
void gravityLoad(ManipulabilityResult& res, Multibody& mb, size_t n) {
  const RobotModel& robot = mb.model();
  Eigen::VectorXd g = mb.gravityTorques();
  res.gravity_torques = Eigen::VectorXd(static_cast<Eigen::Index>(n));
  res.gravity_ratio.assign(n, std::nullopt);
  for (size_t j = 0; j < n; ++j) {
    res.gravity_torques[static_cast<Eigen::Index>(j)] = g[mb.jointU(static_cast<int>(j))];
    double lim = robot.joints[j].limits.torque;
    if (lim > 0) res.gravity_ratio[j] = g[mb.jointU(static_cast<int>(j))] / lim;
  }
}

/// seed 003: F1 = det(J_m J_m^T) (eq. 29) on the 6 x n Jacobian; F2 (eq. 36) and F3 (eq. 37) on the
/// translational block J_v with the 3 x 3 K_opt: F2 = (delta^T K J_v W W J_v^T K delta)^-1,
/// F3 = dx_g^T dx_g with dx_g = K^-1 G_m and G_m = (J_v^T)^+ g (eq. 33); F = w1 a1 F1 + w2 a2 F2 - w3 a3 F3.
void seed003Objectives(ManipulabilityResult& res, const Eigen::MatrixXd& Jarm, const ManipulabilityOptions& o) {
  res.F1 = (Jarm * Jarm.transpose()).determinant();
  const Eigen::MatrixXd Jv = Jarm.topRows(3);
  Eigen::Vector3d Gm = Jv.transpose().completeOrthogonalDecomposition().solve(res.gravity_torques);
  Eigen::Vector3d dxg = o.K_opt_N_per_m.inverse() * Gm;
  res.F3 = dxg.squaredNorm();
  if (!o.W_lim) {
    res.notes.push_back("seed003.F2 and seed003.F are null: they need " + o.W_lim_missing);
    return;
  }
  const Eigen::MatrixXd W = o.W_lim->asDiagonal();
  double q2 = o.delta.dot(o.K_opt_N_per_m * Jv * W * W * Jv.transpose() * o.K_opt_N_per_m * o.delta);
  res.F2 = q2 > 0 ? 1.0 / q2 : 0.0;
  if (!(q2 > 0)) res.notes.push_back("F2 is undefined (no joint moves the point along delta): reported as 0");
  res.F = o.w1 * o.a1 * res.F1 + o.w2 * o.a2 * *res.F2 - o.w3 * o.a3 * res.F3;
}

}  // namespace

double kinematicManipulability(const Eigen::MatrixXd& J) {
  // more rows than columns: det(J J^T) is 0 up to rounding (its residue is kept, clamped at 0)
  return std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
}

SingularityPotential singularityPotential(double m_kin, double k_s, double m_0) {
  SingularityPotential p;
  if (m_kin > m_0) return p;
  p.V = k_s * (m_kin - m_0) * (m_kin - m_0);
  p.dV_dm = 2 * k_s * (m_kin - m_0);
  return p;
}

ManipulabilityResult analyseManipulability(const RobotModel& robot, const RobotState& state, const ManipulabilityOptions& o) {
  Multibody mb(robot);
  return analyseManipulability(mb, state, o);
}

ManipulabilityResult analyseManipulability(Multibody& mb, const RobotState& state, const ManipulabilityOptions& o) {
  const RobotModel& robot = mb.model();
  ManipulabilityResult res;
  mb.setState(state);
  const size_t n = robot.dof();
  std::optional<Kinematics> kin;
  if (!robot.base.moving() && robot.base.reaction_wheels.empty()) {
    kin.emplace(robot);
    kin->setState(state);
  }
  const Kinematics* k = kin ? &*kin : nullptr;
  const ArmJacobian J = armJacobian(mb, k, o, n);
  res.J = selectTaskRows(J.arm, o.axes);
  kinematicIndices(res);
  dynamicIndices(res, mb, k, o, n);
  effectiveMasses(res, mb, k, o);
  wholeBodyJacobian(res, mb, J, n);
  gravityLoad(res, mb, n);
  seed003Objectives(res, J.arm, o);
  res.singularity_potential = singularityPotential(kinematicManipulability(J.arm), o.k_s, o.m_0).V;  // eq. 11-12 on the 6-row arm Jacobian
  return res;
}

}  // namespace hstool
