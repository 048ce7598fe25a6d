// Simbody-free forward kinematics and the composite-rigid-body mass matrix (issue 22); see
// hstool/model/kinematics.hpp. The geometry mirrors lib/src/multibody/multibody.cpp joint by joint.
#include "hstool/model/kinematics.hpp"

#include <Eigen/Geometry>

#include "hstool/core/error.hpp"

namespace hstool {

std::vector<bool> drivesEngagedByMode(const RobotModel& r) {
  std::vector<bool> e(r.joints.size(), false);
  for (size_t j = 0; j < r.joints.size(); ++j) e[j] = r.joints[j].mode != JointMode::Passive;
  return e;
}

void throwNoInertiaAbout(const RobotModel& r, size_t j, const std::string& role) {
  throw InputError(r.file, "/links/" + std::to_string(r.linkIndex(r.joints[j].child)),
                   "link '" + r.joints[j].child + "' has no inertia about joint '" + r.joints[j].name + "', which is " + role +
                       ": give it a shape or an inertia (its dynamics would be singular)");
}

Kinematics::Kinematics(const RobotModel& robot) : r_(robot) {
  const size_t n = r_.joints.size();
  parent_.resize(n);
  u_.resize(n);
  for (size_t j = 0; j < n; ++j) {
    parent_[j] = r_.parentJoint(static_cast<int>(j));
    u_[j] = r_.joints[j].axis.normalized();
    const Link& L = r_.links[static_cast<size_t>(r_.linkIndex(r_.joints[j].child))];
    mass_.push_back(L.mass);
    com_.push_back(L.com);
    inertia_.push_back(L.inertia.matrix());
  }
  engaged_by_mode_ = drivesEngagedByMode(r_);
  q_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  qdot_ = q_;
  X_.resize(n);
  o_.resize(n);
  a_.resize(n);
  update();
}

void Kinematics::setState(const RobotState& s) {
  q_ = s.q;
  qdot_ = s.qdot;
  const Base& b = r_.base;
  X_base_ = Transform();
  v_base_.setZero();
  w_base_.setZero();
  if (b.type == BaseType::Slider) {
    X_base_.p = b.slider_axis.normalized() * s.base_x;
    v_base_ = b.slider_axis.normalized() * s.base_vx;
  } else if (b.moving()) {  // planar bases and free-floating: yaw about z, (x, y, 0)
    X_base_.R = Eigen::AngleAxisd(s.base_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_base_.p = Eigen::Vector3d(s.base_x, s.base_y, 0);
    v_base_ = Eigen::Vector3d(s.base_vx, s.base_vy, 0);
    w_base_ = Eigen::Vector3d(0, 0, s.base_wz);
  }
  update();
}

void Kinematics::setArmQ(const Eigen::VectorXd& q) {
  if (q.size() != q_.size()) throw AnalysisError("setArmQ: expected " + std::to_string(q_.size()) + " joint values");
  q_ = q;
  update();
}

void Kinematics::update() {
  X_mount_ = X_base_ * r_.base.mount;
  for (size_t j = 0; j < X_.size(); ++j) {
    const Joint& J = r_.joints[j];
    const Transform Xo = pose(parent_[j]) * J.origin;  // the joint frame before the motion
    o_[j] = Xo.p;
    a_[j] = Xo.R * u_[j];
    const double qj = q_[static_cast<Eigen::Index>(j)];
    Transform motion;
    if (J.type == JointType::Revolute)
      motion.R = Eigen::AngleAxisd(qj, u_[j]).toRotationMatrix();
    else
      motion.p = qj * u_[j];
    X_[j] = Xo * motion * J.post;
  }
}

int Kinematics::frame(const std::string& link) const {
  if (link == "base") return -1;
  const int j = r_.jointOfChild(link);
  if (j < 0) throw AnalysisError("unknown link '" + link + "'");
  return j;
}

Eigen::Vector3d Kinematics::pointVelocityInWorld(const std::string& link, const Eigen::Vector3d& p_link) const {
  const int f = frame(link);
  const Eigen::Vector3d p = pose(f).apply(p_link);
  Eigen::Vector3d v = v_base_ + w_base_.cross(p - X_base_.p);
  for (int i = f; i >= 0; i = parent_[static_cast<size_t>(i)]) {
    const size_t k = static_cast<size_t>(i);
    const double qd = qdot_[i];
    if (r_.joints[k].type == JointType::Revolute)
      v += qd * a_[k].cross(p - o_[k]);
    else
      v += qd * a_[k];
  }
  return v;
}

void Kinematics::frameJacobian(int f, const Eigen::Vector3d& p_link, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const {
  const Eigen::Vector3d p = pose(f).apply(p_link);
  J.setZero(6, q_.size());
  for (int i = f; i >= 0; i = parent_[static_cast<size_t>(i)]) {
    const size_t k = static_cast<size_t>(i);
    if (r_.joints[k].type == JointType::Revolute) {
      J.col(i).head<3>() = a_[k].cross(p - o_[k]);
      J.col(i).tail<3>() = a_[k];
    } else {
      J.col(i).head<3>() = a_[k];
    }
  }
}

Eigen::MatrixXd Kinematics::frameJacobian(const std::string& link, const Eigen::Vector3d& p_link) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  frameJacobian(frame(link), p_link, J);
  return J;
}

Eigen::MatrixXd Kinematics::stationJacobian(const std::string& link, const Eigen::Vector3d& p_link) const {
  return frameJacobian(link, p_link).topRows(3);
}

// Composite-rigid-body algorithm about each joint's origin P = o_j: the subtree of joint j moving at
// unit rate of joint j has linear momentum L and angular momentum H about P (revolute: L = a_j x h,
// H = I_P a_j with h = sum m (c - P), I_P the subtree's inertia about P; prismatic: L = m a_j,
// H = h x a_j), and M_ij (i = j or inboard of it) is the power of that momentum in joint i's unit
// motion: revolute i: a_i . H + (a_i x (P - o_i)) . L; prismatic i: a_i . L (Featherstone 2008, ch. 6).
void Kinematics::rigidMassMatrix(Eigen::MatrixXd& M) const {
  const size_t n = X_.size();
  M.setZero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  std::vector<double> mc(n, 0.0);
  std::vector<Eigen::Vector3d> h(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> IP(n, Eigen::Matrix3d::Zero());
  for (size_t k = 0; k < n; ++k) {  // each body into the composites of the joints inboard of it
    const double m = mass_[k];
    const Eigen::Vector3d c = X_[k].apply(com_[k]);
    const Eigen::Matrix3d Iw = X_[k].R * inertia_[k] * X_[k].R.transpose();
    for (int i = static_cast<int>(k); i >= 0; i = parent_[static_cast<size_t>(i)]) {
      const size_t j = static_cast<size_t>(i);
      mc[j] += m;
      h[j] += m * (c - o_[j]);
      IP[j] += parallelAxis(Iw, m, c, o_[j]);
    }
  }
  for (size_t j = 0; j < n; ++j) {
    const bool rev_j = r_.joints[j].type == JointType::Revolute;
    const Eigen::Vector3d Lm = rev_j ? Eigen::Vector3d(a_[j].cross(h[j])) : Eigen::Vector3d(mc[j] * a_[j]);
    const Eigen::Vector3d H = rev_j ? Eigen::Vector3d(IP[j] * a_[j]) : Eigen::Vector3d(h[j].cross(a_[j]));
    for (int ii = static_cast<int>(j); ii >= 0; ii = parent_[static_cast<size_t>(ii)]) {
      const size_t i = static_cast<size_t>(ii);
      const double Mij = r_.joints[i].type == JointType::Revolute ? a_[i].dot(H) + a_[i].cross(o_[j] - o_[i]).dot(Lm) : a_[i].dot(Lm);
      M(ii, static_cast<Eigen::Index>(j)) = Mij;
      M(static_cast<Eigen::Index>(j), ii) = Mij;
    }
  }
}

Eigen::MatrixXd Kinematics::rigidMassMatrix() const {
  Eigen::MatrixXd M;
  rigidMassMatrix(M);
  return M;
}

Eigen::MatrixXd Kinematics::massMatrix(const std::vector<bool>& engaged) const {
  Eigen::MatrixXd M = rigidMassMatrix();
  for (size_t j = 0; j < r_.joints.size(); ++j)
    if (j < engaged.size() && engaged[j] && r_.joints[j].drive)
      M(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)) += r_.joints[j].drive->reflected_inertia;
  return M;
}

}  // namespace hstool
