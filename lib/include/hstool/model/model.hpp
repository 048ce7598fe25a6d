// The validated robot model: plain structs in SI units, immutable after loading.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hstool {

/// A rigid transform: rotation R and translation p (x_parent = R * x_child + p).
struct Transform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  static Transform fromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);  ///< URDF convention
  Transform operator*(const Transform& o) const { return {R * o.R, R * o.p + p}; }
  Transform inverse() const { return {R.transpose(), -R.transpose() * p}; }
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return R * x + p; }
};

/// Inertia tensor about the centre of mass, in the link frame (kg m^2).
struct Inertia {
  double ixx = 0, iyy = 0, izz = 0, ixy = 0, ixz = 0, iyz = 0;
  Eigen::Matrix3d matrix() const;
  static Inertia fromMatrix(const Eigen::Matrix3d& I);  ///< the upper triangle of a symmetric tensor
};

/// The parallel-axis theorem: the inertia about point c of a body of mass m whose inertia about its
/// own CoM ci is Ii (same axes): Ii + m (|d|^2 E - d d^T), d = ci - c. The one combiner of mass
/// properties (payloads, URDF fixed-joint merges).
Eigen::Matrix3d parallelAxis(const Eigen::Matrix3d& Ii, double m, const Eigen::Vector3d& ci, const Eigen::Vector3d& c);

enum class ShapeType { None, Rod, Cylinder, HollowCylinder, Box, Sphere };

/// Link geometry; also the source of the inertia when none is given.
/// In its own frame, rods and cylinders lie along x from the origin (0..length); boxes and spheres are
/// centred on the origin. `origin` places that frame in the link frame (identity unless the file gives
/// one: URDF collision primitives have their own origin).
struct Shape {
  ShapeType type = ShapeType::None;
  double length = 0;                               ///< rod, cylinder, hollow cylinder (m)
  double radius = 0;                               ///< cylinder, hollow cylinder (outer), sphere (m)
  double inner_radius = 0;                         ///< hollow cylinder (m)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box edge lengths (m)
  Transform origin;  ///< pose of the shape's own frame in the link frame (identity: the placement described above)
  /// Inertia of a body of mass m with this shape about its own centroid, in the link frame.
  Inertia inertiaAboutCentroid(double mass) const;
  /// Centroid in the link frame.
  Eigen::Vector3d centroid() const;
  /// Extent along the link's x axis from its origin: the length of a rod or cylinder, a box's x
  /// size; 0 for shapes without one (sphere, none) and for a shape with an `origin` (its axis is not
  /// the link's x axis: points on it are given as xyz).
  double extentX() const;
  /// True when `origin` is not the identity.
  bool placed() const;
};

/// A soft cover on a link (seed 000 sec. 2.2, 4.1).
struct Cover {
  double thickness = 0;  ///< m
  double stiffness = 0;  ///< N/m
  double damping = 0;    ///< N s/m
};

struct Link {
  std::string name;
  double mass = 0;                                ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< m, link frame
  Inertia inertia;                                ///< about the COM, link frame
  Shape shape;
  std::optional<Cover> cover;
};

enum class JointType { Revolute, Prismatic };
enum class JointMode { Active, Hybrid, Passive, Compliant };
const char* toString(JointType t);
const char* toString(JointMode m);

/// A joint's drive: motor and gearbox (issue 17). Its reflected inertia n^2 I_r is added to the
/// joint's diagonal entry of M(q) while the drive is engaged (the standard diagonal approximation: the
/// rotor's gyroscopic coupling to the other joints, of order I_r n, is left out; docs/formats.md).
struct Drive {
  double reflected_inertia = 0;  ///< joint side, kg m^2 (kg for a prismatic joint): n^2 I_r
  double rotor_inertia = 0;      ///< motor side, kg m^2, as given (0: reflected_inertia given directly)
  double gear_ratio = 0;         ///< n > 0, as given (0: reflected_inertia given directly)
  double friction = 0;           ///< Coulomb friction at the joint, N m (N)
  double viscous = 0;            ///< viscous friction at the joint, N m s/rad (N s/m)
  std::string source;            ///< where the numbers come from
};

struct JointLimits {
  double lower = -1e9, upper = 1e9;  ///< rad or m
  double velocity = 0;               ///< rad/s or m/s; 0 = not given
  double torque = 0;                 ///< N m or N; 0 = not given
};

/// A joint connects parent and child. Geometry (see docs/formats.md):
///   X_parent_child(q) = origin * Motion(axis, q) * post
/// `origin` is the joint frame in the parent link frame (URDF `origin`), `axis` is a unit vector in
/// the joint frame, `post` places the child link frame relative to the moved joint frame
/// (identity for URDF-style descriptions; the DH translation/twist for DH descriptions).
struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  std::string parent, child;
  Transform origin, post;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  JointMode mode = JointMode::Active;
  double release_time = 0;     ///< s, hybrid joints: clutch release time
  double stiffness = 0;        ///< N m/rad (or N/m), compliant joints
  double damping = 0;          ///< N m s/rad (or N s/m), compliant and passive joints (viscous friction)
  std::optional<Drive> drive;  ///< motor and gearbox; a hybrid joint's clutch disconnects it; none on passive joints
  JointLimits limits;
};

enum class BaseType { Fixed, DiffDrive, Omni, PlanarFree, Slider, FreeFloating };
const char* toString(BaseType t);

struct ReactionWheel {
  std::string name;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< spin axis in the base frame
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();    ///< position in the base frame
  double mass = 0;                                  ///< kg
  double spin_inertia = 0;                          ///< kg m^2 about the spin axis
  double transverse_inertia = 0;                    ///< kg m^2 about axes across the spin axis
  double max_torque = 0;                            ///< N m, saturation (0 = not given)
};

/// Motion limits of a diff-drive base (docs/formats.md, base "limits"); 0 = not given (unchecked).
struct BaseLimits {
  double speed = 0;         ///< m/s, |v| of the base frame along its heading
  double acceleration = 0;  ///< m/s^2, |dv/dt|
  double yaw_rate = 0;      ///< rad/s, |omega|
  double wheel_speed = 0;   ///< rad/s, each wheel
  double wheel_torque = 0;  ///< N m, each wheel
};

struct Base {
  BaseType type = BaseType::Fixed;
  double mass = 0;                                ///< kg (moving bases)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< base frame
  Inertia inertia;
  Shape shape;
  Transform mount;                                         ///< arm mount (the "base" link frame) in the base frame
  double wheel_radius = 0, track = 0;                      ///< m, diff-drive
  Eigen::Vector3d slider_axis = Eigen::Vector3d::UnitX();  ///< slider base: translation direction (world)
  std::vector<ReactionWheel> reaction_wheels;
  BaseLimits limits;  ///< diff-drive only
  bool moving() const { return type != BaseType::Fixed; }
};

struct Tool {
  std::string link;
  Transform offset;  ///< tool frame in the link frame
};

/// A payload fixed to the tool frame (a scenario's `payload`, issue 17). The loader merges it into
/// the tool link's mass properties, so it is part of M(q) and g(q) everywhere; it is kept here too
/// for ISO/TS 15066's m_L (speed-limit) and for the reports.
struct Payload {
  double mass = 0;                                ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< m, tool frame
  Inertia inertia;                                ///< about its COM, tool frame axes
  std::string link;                               ///< the tool link it was merged into
};

/// The validated robot. Joints are stored in topological order (every parent before its child);
/// link 0 is the implicit "base" link (the arm mount), not listed in `links`.
struct RobotModel {
  std::string name, source, file;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< m/s^2, world frame
  Base base;
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::optional<Tool> tool;
  std::optional<Payload> payload;          ///< already merged into the tool link's mass properties
  std::vector<std::string> load_warnings;  ///< what loading approximated (a URDF overlay's import warnings)

  int linkIndex(const std::string& name) const;     ///< -1 if unknown; "base" is not a link
  int jointIndex(const std::string& name) const;    ///< -1 if unknown
  int jointOfChild(const std::string& link) const;  ///< index of the joint whose child is `link`
  // Topology (the one tree walk): per joint, the joint whose child is its parent link (-1: the
  // base). Computed once by buildTopology() when the loader builds the model; a model assembled
  // by hand without it is walked by parent names instead (the same answers).
  std::vector<int> parent_joint;
  void buildTopology();
  int parentJoint(int j) const;               ///< -1: joint j hangs from the base
  bool inSubtree(int j, int k) const;         ///< joint k is joint j or distal to it
  std::vector<int> chainToBase(int j) const;  ///< j, its parent joint, ..., the joint on the base (empty for -1)
  std::vector<std::string> linkNames() const;
  std::vector<std::string> jointNames() const;
  double totalMass() const;  ///< links (a payload included) + moving base + wheels
  /// Merges a payload into the tool link (mass, COM, inertia by the parallel-axis theorem) and records
  /// it in `payload`. Requires a tool; call once.
  void addPayload(const Payload& p);
  size_t dof() const { return joints.size(); }
};

}  // namespace hstool
