// Simbody-free kinematics and joint-space inertia of a RobotModel (issue 22), on Eigen alone.
//
// The geometry is exactly the one lib/src/multibody/multibody.cpp gives Simbody (docs/formats.md):
//   X_world_child(q) = X_world_parent * origin * Motion(axis, q) * post
// with the arm mount ("base" link) at X_world_base * base.mount, where X_world_base is the identity
// for a fixed base and the base pose of the state for a moving one (planar and free-floating bases:
// yaw about z and (x, y, 0); slider: base_x along slider_axis). The arm joints are the coordinates
// (model order): the Jacobians and the mass matrix have one column per arm joint and equal the arm
// columns (rows) of the Simbody system's (Multibody::jointU); the base's own mobilities and reaction
// wheels are not coordinates here. Cross-checked against Simbody and Orocos KDL in
// tests/unit/test_kinematics.cpp.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/config.hpp"
#include "hstool/model/model.hpp"

namespace hstool {

/// (Also declared in hstool/multibody/multibody.hpp.) Per joint (model order): is its drive engaged when the joint works in its mode?
/// Active, hybrid (clutch closed) and compliant joints: yes (a compliant joint's rotor sits behind its spring, which a stiff spring lets it
/// take part through over a contact: counted, the upper bound of the effective mass; impact simulates the spring and holds the rotor behind
/// it instead); passive: no drive (review of issue 17, finding 4; docs/formats.md).
std::vector<bool> drivesEngagedByMode(const RobotModel& r);

/// The one message for a free joint without inertia about it (issue 15): InputError naming the robot
/// file and the child link, `role` saying why the joint moves.
[[noreturn]] void throwNoInertiaAbout(const RobotModel& r, size_t joint, const std::string& role);

class Kinematics {
 public:
  explicit Kinematics(const RobotModel& robot);
  const RobotModel& model() const { return r_; }

  /// Configuration and rates from a scenario state: arm joints, the base pose and velocity.
  void setState(const RobotState& s);
  /// Arm configuration only (rates and base pose unchanged).
  void setArmQ(const Eigen::VectorXd& q);

  /// Pose in the world of a link frame ("base": the arm mount frame).
  const Transform& linkPose(const std::string& link) const { return pose(frame(link)); }
  Eigen::Matrix3d linkRotation(const std::string& link) const { return linkPose(link).R; }
  Eigen::Vector3d pointInWorld(const std::string& link, const Eigen::Vector3d& p_link) const { return linkPose(link).apply(p_link); }
  /// Velocity (world) of a point of a link at the current rates (base motion included).
  Eigen::Vector3d pointVelocityInWorld(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Joint j's origin (the joint frame's origin) and unit axis, world frame.
  const Eigen::Vector3d& jointOrigin(size_t j) const { return o_[j]; }
  const Eigen::Vector3d& jointAxis(size_t j) const { return a_[j]; }

  /// Station Jacobian (3 x dof, world): v_point = J qdot over the arm joints.
  Eigen::MatrixXd stationJacobian(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Frame Jacobian at a point of a link (6 x dof), rows [v; w] in the world frame.
  Eigen::MatrixXd frameJacobian(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// The same into a caller's fixed-size buffer (6 x dof, dof <= 6 columns used): no allocation.
  void frameJacobian(int frame_index, const Eigen::Vector3d& p_link, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const;

  /// Arm joint-space mass matrix M(q) (dof x dof) by the composite-rigid-body algorithm.
  Eigen::MatrixXd rigidMassMatrix() const;
  /// M(q) + the reflected inertia of the drives flagged in `engaged` on the diagonal (as
  /// Multibody::massMatrix(engaged)); massMatrix() with drivesEngagedByMode.
  Eigen::MatrixXd massMatrix(const std::vector<bool>& engaged) const;
  Eigen::MatrixXd massMatrix() const { return massMatrix(engaged_by_mode_); }
  /// Rigid M(q) into a caller's matrix (resized to dof x dof).
  void rigidMassMatrix(Eigen::MatrixXd& M) const;

  /// Frame index of a link: the joint whose child it is, -1 for "base"; throws for an unknown link.
  int frame(const std::string& link) const;
  const Transform& pose(int frame_index) const { return frame_index < 0 ? X_mount_ : X_[static_cast<size_t>(frame_index)]; }

 private:
  void update();
  const RobotModel& r_;
  std::vector<int> parent_;         // per joint: parent joint (-1: the mount)
  std::vector<Eigen::Vector3d> u_;  // per joint: unit axis in the joint frame
  std::vector<bool> engaged_by_mode_;
  std::vector<double> mass_;  // per joint: the child link's mass, COM and inertia (link frame)
  std::vector<Eigen::Vector3d> com_;
  std::vector<Eigen::Matrix3d> inertia_;
  Eigen::VectorXd q_, qdot_;
  Transform X_base_;                                                                     // base frame in the world
  Eigen::Vector3d v_base_ = Eigen::Vector3d::Zero(), w_base_ = Eigen::Vector3d::Zero();  // base origin velocity, angular velocity
  Transform X_mount_;                                                                    // the arm mount in the world
  std::vector<Transform> X_;                                                             // per joint: child link pose in the world
  std::vector<Eigen::Vector3d> o_, a_;
};

}  // namespace hstool
