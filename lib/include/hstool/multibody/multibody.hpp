// The one place where a RobotModel becomes a Simbody system (Simbody stays behind this header).
//
// Conventions (docs/architecture.md):
//  * Generalized coordinates: the base's mobilities first (if the base moves), then the arm joints in
//    model order, then reaction wheels. coordinateNames() names every mobility (velocity index).
//  * All vectors are in the world (Simbody Ground) frame unless the name says otherwise.
//  * Frame Jacobians returned here have rows [v; w] (linear first); Simbody's native order is [w; v].
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/config.hpp"
#include "hstool/model/model.hpp"

namespace hstool {

struct MultibodyImpl;  // Simbody objects; see lib/src/multibody_impl.hpp

/// Effective mass at a point along the unit direction u (world) when the system's velocities are
/// restricted to u = N z (N: nu x k, its columns the allowed motions; every other motion held):
///   m = 1 / (u^T J N (N^T M N)^-1 N^T J^T u)
/// (Khatib 1995; ISO/TS 15066 A.3, with the constraint projection). M is the system mass matrix, J the
/// 3 x nu station Jacobian of the point. N selecting the free mobilities (unit columns) gives the
/// classic 1 / (u^T J_F M_FF^-1 J_F^T u); a wheeled base's no-slip constraint enters through N
/// (Multibody::allowedVelocities). nullopt when nothing can move along u (an immovable robot). The one
/// implementation used by impact, speed-limit, manipulability, passive-select and cover-thickness.
std::optional<double> effectiveMass(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J, const Eigen::Vector3d& u, const Eigen::MatrixXd& N);
/// The two halves of effectiveMass, for many points of one configuration (assess): the inverse mass of
/// the allowed motions A = N (N^T M N)^-1 N^T (nu x nu, once per configuration), and, with a point's
/// mobility J A J^T (3 x 3; J its station Jacobian), m = 1 / (u^T J A J^T u), nullopt when that is
/// <= 1e-12 (nothing moves the point along u). effectiveMass is exactly these two steps.
Eigen::MatrixXd allowedInverseMass(const Eigen::MatrixXd& M, const Eigen::MatrixXd& N);
std::optional<double> effectiveMassFromMobility(const Eigen::Matrix3d& point_mobility, const Eigen::Vector3d& u);

/// The diff-drive base's allowed velocities (seed 000 eq. 6-7, seed 003 eq. 2) in the planar
/// base mobilities [yaw, x, y] (Simbody's Planar order): columns (v, omega), v the forward speed of
/// the axle midpoint along the heading (cos yaw, sin yaw), omega the yaw rate. The one definition:
/// Multibody::diffDriveBasis, recovery-plan's and impedance's platforms use it.
Eigen::Matrix<double, 3, 2> diffDriveMap(double yaw);

/// Per joint (model order): is its drive engaged when the joint works in its mode? Active, hybrid
/// (clutch closed) and compliant joints: yes (a compliant joint's rotor sits behind its spring, which a
/// stiff spring lets it take part through over a contact: counted, the upper bound of the effective
/// mass; impact simulates the spring and holds the rotor behind it instead); passive: no drive
/// (review of issue 17, finding 4; docs/formats.md).
std::vector<bool> drivesEngagedByMode(const RobotModel& r);

class Multibody {
 public:
  /// Builds the Simbody system. `extend` (internal use by analyses in lib/src) may add bodies and
  /// forces before the topology is realized.
  explicit Multibody(const RobotModel& model, const std::function<void(MultibodyImpl&)>& extend = {});
  ~Multibody();
  Multibody(const Multibody&) = delete;
  Multibody& operator=(const Multibody&) = delete;

  const RobotModel& model() const;
  int nu() const;  ///< number of mobilities (velocities)
  const std::vector<std::string>& coordinateNames() const;
  /// Velocity index of the arm joint j (model order) in the system's u vector.
  int jointU(int joint) const;
  /// Velocity indices of the base mobilities (empty for a fixed base).
  std::vector<int> baseU() const;

  /// Sets the configuration and rates from a scenario state (arm joints and base pose).
  void setState(const RobotState& s);
  void setArmQ(const Eigen::VectorXd& q);

  /// Position (world frame) of a point given in a link's frame; link "base" is the arm mount frame.
  Eigen::Vector3d pointInWorld(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Velocity (world frame) of a point given in a link's frame, at the current rates.
  Eigen::Vector3d pointVelocityInWorld(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Orientation of a link frame in the world.
  Eigen::Matrix3d linkRotation(const std::string& link) const;
  /// Position of a world point expressed in the arm mount ("base" link) frame.
  Eigen::Vector3d worldToArmBase(const Eigen::Vector3d& p_world) const;
  /// Tool point in the world (requires a tool in the model).
  Eigen::Vector3d toolInWorld() const;

  /// True when the base has a no-slip (nonholonomic) constraint: a diff-drive base. Omni and
  /// planar-free bases have none; slider and free-floating bases move along all their mobilities.
  bool baseHasNoSlip() const;
  /// A diff-drive base's allowed motions as columns of the system velocity u (nu x 2): column 0 the
  /// forward speed v of the base frame origin (the midpoint of the wheel axle, docs/formats.md) along
  /// its heading, column 1 the yaw rate w; (yaw', x', y') = (w, v cos psi, v sin psi) in Simbody's
  /// planar order [yaw, x, y] (seed 000 eq. 6-7, seed 003 eq. 1-3). At the current heading psi.
  Eigen::MatrixXd diffDriveBasis() const;
  /// The allowed velocities (nu x k) when only the mobilities listed in `free` move: a unit column
  /// per listed mobility, except that a diff-drive base's three mobilities (all listed, or none) become
  /// the two columns of diffDriveBasis(): its wheels do not slide along the axle.
  Eigen::MatrixXd allowedVelocities(const std::vector<int>& free) const;

  /// Effective mass at a link point along u (world) with the given arm joints locked (by index);
  /// base mobilities move only when `base_free` (a diff-drive base only forward and in yaw),
  /// reaction wheels always spin freely.
  /// The one check that the dynamics are not singular (issue 15): every arm joint whose mobility is
  /// in `free_u` must have inertia about it at the current configuration (M(u, u) > 1e-12 kg m^2, or
  /// kg for a prismatic joint); else InputError naming the robot file and the child link, `role`
  /// saying why the joint moves ("free in this impact", "passive here", ...).
  void requireInertiaAboutFreeJoints(const std::vector<int>& free_u, const std::string& role) const;
  std::optional<double> effectiveMassAt(const std::string& link, const Eigen::Vector3d& p_link, const Eigen::Vector3d& u,
                                        const std::vector<int>& locked_joints, bool base_free) const;
  /// The allowed velocities N of effectiveMassAt (the arm joints not locked, the base when
  /// `base_free`, the reaction wheels), after the same inertia check.
  Eigen::MatrixXd effectiveMassBasis(const std::vector<int>& locked_joints, bool base_free) const;
  /// The system velocities u (nu) of the current state, in coordinateNames() order.
  Eigen::VectorXd velocities() const;
  /// Joint-space mass matrix of the robot as built, nu x nu: M(q) + B, B the reflected inertias n^2 I_r
  /// of the drives engaged by the joints' modes (drivesEngagedByMode) on the diagonal (issue 17; the
  /// standard diagonal approximation, docs/formats.md "drive").
  Eigen::MatrixXd massMatrix() const;
  /// The same with the drives of the joints flagged in `engaged` (model order) engaged.
  Eigen::MatrixXd massMatrix(const std::vector<bool>& engaged) const;
  /// M(q) of the rigid bodies alone (no drive inertia).
  Eigen::MatrixXd rigidMassMatrix() const;
  /// Mobilities of the robot (base, arm joints, reaction wheels): nu() less the bodies an analysis
  /// added through `extend` (impact's person and drive rotors), which are numbered after them.
  int nuRobot() const;
  /// Station (point) Jacobian, 3 x nu, world frame: v_point = J u.
  Eigen::MatrixXd stationJacobian(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Frame Jacobian at a point of a link, 6 x nu, rows [v; w] in the world frame.
  Eigen::MatrixXd frameJacobian(const std::string& link, const Eigen::Vector3d& p_link) const;
  /// Generalized forces that hold the system still against gravity: tau = g(q) (nu), i.e. the
  /// negative of the gravity generalized force. Zero rates are assumed.
  Eigen::VectorXd gravityTorques() const;
  /// Wrench each arm joint transmits to its child subtree to hold the current configuration at rest
  /// against gravity, as [force; moment] (N, N m) at the joint origin, world axes. Its component
  /// along the joint axis is the holding torque; the rest is carried by the joint's bearings.
  std::vector<Eigen::Matrix<double, 6, 1>> jointReactions() const;

  MultibodyImpl& impl() { return *impl_; }
  const MultibodyImpl& impl() const { return *impl_; }

 private:
  std::unique_ptr<MultibodyImpl> impl_;
};

}  // namespace hstool
