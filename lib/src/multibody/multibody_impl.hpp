// Internal: the Simbody objects behind hstool::Multibody. Only lib/src includes this header.
#pragma once
#include <Simbody.h>

#include <map>
#include <string>
#include <vector>

#include "hstool/model/model.hpp"

namespace hstool {

inline SimTK::Vec3 toSim(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
SimTK::Rotation toSim(const Eigen::Matrix3d& R);
SimTK::Transform toSim(const Transform& X);
Eigen::MatrixXd toEigen(const SimTK::Matrix& M);
Eigen::Matrix3d toEigen(const SimTK::Rotation& R);
/// The frame Jacobian of `station` (body frame) on body b at state s: 6 x nu, rows [v; w] in the
/// world frame. Simbody's native rows are [w; v]; this is the one place that reorders them.
Eigen::MatrixXd frameJacobianVW(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, SimTK::MobilizedBodyIndex b,
                                const SimTK::Vec3& station);
/// Gravity on every body as spatial forces [moment about the body origin; force], ground frame.
SimTK::Vector_<SimTK::SpatialVec> gravityBodyForces(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s,
                                                    const SimTK::Vec3& g);
/// The same into `F` (resized to the number of bodies; no allocation once sized: for force elements
/// that evaluate it at every realization).
void gravityBodyForces(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, const SimTK::Vec3& g,
                       SimTK::Vector_<SimTK::SpatialVec>& F);

/// The (time, q, u) a cached per-state computation was made for (Motion/Force implementations that
/// Simbody calls several times per evaluation).
struct StateKey {
  double t = -1;
  SimTK::Vector q, u;
  bool matches(const SimTK::State& s) const {
    if (s.getTime() != t || s.getQ().size() != q.size() || s.getU().size() != u.size()) return false;
    for (int i = 0; i < q.size(); ++i)
      if (s.getQ()[i] != q[i]) return false;
    for (int i = 0; i < u.size(); ++i)
      if (s.getU()[i] != u[i]) return false;
    return true;
  }
  void set(const SimTK::State& s) {
    t = s.getTime();
    q = s.getQ();
    u = s.getU();
  }
  void clear() { t = -1; }
};

struct MultibodyImpl {
  const RobotModel& model;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody baseBody;  ///< Ground for a fixed base
  /// The arm mount frame in baseBody's frame.
  SimTK::Transform X_base_mount;
  std::vector<SimTK::MobilizedBody> joints;  ///< per arm joint (model order): the child's mobilized body
  std::vector<SimTK::MobilizedBody> wheels;  ///< reaction wheels
  std::map<std::string, int> linkJoint;      ///< link name -> joint index
  /// Transform from the child's Simbody body frame to the link frame (identity in practice: the
  /// Simbody body frame IS the link frame; M frames carry the joint geometry).
  std::vector<std::string> coordNames;
  std::vector<int> jointU;
  std::vector<int> baseU;
  SimTK::State state;
  bool topologyRealized = false;

  explicit MultibodyImpl(const RobotModel& m) : model(m) {}

  /// Mobilized body and the point's transform for a link name ("base" = the mount frame).
  const SimTK::MobilizedBody& body(const std::string& link) const;
  SimTK::Vec3 stationOnBody(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Adds a diff-drive base's no-slip constraint to the system (in an `extend` callback, before the
  /// topology is realized): the base frame origin, the midpoint of the wheel axle, has no velocity
  /// along the base y axis (the axle) — the constraint whose allowed motions are
  /// Multibody::diffDriveBasis() (seed 000 eq. 6-7, seed 003 eq. 2).
  void addBaseNoSlipConstraint();
  /// Adds arm joint j's drive rotor (in an `extend` callback; issue 17): a body with the drive's
  /// reflected inertia B on a pin in Ground, its angle tied to the joint's by a coordinate coupler
  /// (q_rotor = q_j). Its kinetic energy is B q_j'^2 / 2: exactly the diagonal term M_jj + B of
  /// Multibody::massMatrix. Disable the returned constraint when a clutch opens (the rotor then spins
  /// on alone). Its mobility is numbered after the robot's (nuRobot); `rotor` receives its body.
  SimTK::Constraint addDriveRotor(size_t j, SimTK::MobilizedBody& rotor);
  int nu_robot = 0;  ///< mobilities of the base, the arm joints and the reaction wheels
  /// Realizes the topology, makes the default state and fills coordinate bookkeeping.
  void finalize();
};

}  // namespace hstool
