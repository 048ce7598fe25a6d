#include "hstool/model/model.hpp"

#include <cmath>

namespace hstool {

Transform Transform::fromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  // URDF: fixed-axis roll (x), pitch (y), yaw (z): R = Rz(yaw) * Ry(pitch) * Rx(roll).
  Transform t;
  t.R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  t.p = xyz;
  return t;
}

Eigen::Matrix3d Inertia::matrix() const {
  Eigen::Matrix3d I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return I;
}

namespace {
Inertia inShapeFrame(const Shape& s, double m);
}

bool Shape::placed() const { return origin.R != Eigen::Matrix3d::Identity() || origin.p != Eigen::Vector3d::Zero(); }

Inertia Shape::inertiaAboutCentroid(double m) const {
  const Inertia local = inShapeFrame(*this, m);
  if (!placed()) return local;
  return Inertia::fromMatrix(origin.R * local.matrix() * origin.R.transpose());
}

namespace {
/// The inertia about the centroid in the shape's own frame.
Inertia inShapeFrame(const Shape& s, double m) {
  const double length = s.length, radius = s.radius, inner_radius = s.inner_radius;
  const Eigen::Vector3d& size = s.size;
  Inertia I;
  switch (s.type) {
    case ShapeType::None:
      break;
    case ShapeType::Rod:  // thin rod along x
      I.iyy = I.izz = m * length * length / 12.0;
      break;
    case ShapeType::Cylinder:  // solid cylinder along x
      I.ixx = m * radius * radius / 2.0;
      I.iyy = I.izz = m * (3 * radius * radius + length * length) / 12.0;
      break;
    case ShapeType::HollowCylinder: {  // thick-walled tube along x
      double r2 = radius * radius + inner_radius * inner_radius;
      I.ixx = m * r2 / 2.0;
      I.iyy = I.izz = m * (3 * r2 + length * length) / 12.0;
      break;
    }
    case ShapeType::Box:
      I.ixx = m * (size.y() * size.y() + size.z() * size.z()) / 12.0;
      I.iyy = m * (size.x() * size.x() + size.z() * size.z()) / 12.0;
      I.izz = m * (size.x() * size.x() + size.y() * size.y()) / 12.0;
      break;
    case ShapeType::Sphere:
      I.ixx = I.iyy = I.izz = 0.4 * m * radius * radius;
      break;
  }
  return I;
}
}  // namespace

Eigen::Vector3d Shape::centroid() const {
  switch (type) {
    case ShapeType::Rod:
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      return origin.apply(Eigen::Vector3d(length / 2.0, 0, 0));
    default:
      return origin.apply(Eigen::Vector3d::Zero());
  }
}

double Shape::extentX() const {
  if (placed()) return 0;
  switch (type) {
    case ShapeType::Rod:
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      return length;
    case ShapeType::Box:
      return size.x();
    default:
      return 0;
  }
}

const char* toString(JointType t) { return t == JointType::Revolute ? "revolute" : "prismatic"; }

const char* toString(JointMode m) {
  switch (m) {
    case JointMode::Active:
      return "active";
    case JointMode::Hybrid:
      return "hybrid";
    case JointMode::Passive:
      return "passive";
    case JointMode::Compliant:
      return "compliant";
  }
  return "?";
}

const char* toString(BaseType t) {
  switch (t) {
    case BaseType::Fixed:
      return "fixed";
    case BaseType::DiffDrive:
      return "diff-drive";
    case BaseType::Omni:
      return "omni";
    case BaseType::PlanarFree:
      return "planar-free";
    case BaseType::Slider:
      return "slider";
    case BaseType::FreeFloating:
      return "free-floating";
  }
  return "?";
}

int RobotModel::linkIndex(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotModel::jointIndex(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotModel::jointOfChild(const std::string& link) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].child == link) return static_cast<int>(i);
  return -1;
}

void RobotModel::buildTopology() {
  parent_joint.assign(joints.size(), -1);
  for (size_t j = 0; j < joints.size(); ++j) parent_joint[j] = joints[j].parent == "base" ? -1 : jointOfChild(joints[j].parent);
}

int RobotModel::parentJoint(int j) const {
  if (parent_joint.size() == joints.size()) return parent_joint[static_cast<size_t>(j)];
  const std::string& p = joints[static_cast<size_t>(j)].parent;
  return p == "base" ? -1 : jointOfChild(p);
}

bool RobotModel::inSubtree(int j, int k) const {
  for (; k >= 0; k = parentJoint(k))
    if (k == j) return true;
  return false;
}

std::vector<int> RobotModel::chainToBase(int j) const {
  std::vector<int> c;
  for (; j >= 0; j = parentJoint(j)) c.push_back(j);
  return c;
}

std::vector<std::string> RobotModel::linkNames() const {
  std::vector<std::string> n;
  for (const auto& l : links) n.push_back(l.name);
  return n;
}

std::vector<std::string> RobotModel::jointNames() const {
  std::vector<std::string> n;
  for (const auto& j : joints) n.push_back(j.name);
  return n;
}

double RobotModel::totalMass() const {
  double m = 0;
  for (const auto& l : links) m += l.mass;
  if (base.moving()) {
    m += base.mass;
    for (const auto& w : base.reaction_wheels) m += w.mass;
  }
  return m;
}

Inertia Inertia::fromMatrix(const Eigen::Matrix3d& I) {
  Inertia r;
  r.ixx = I(0, 0), r.iyy = I(1, 1), r.izz = I(2, 2), r.ixy = I(0, 1), r.ixz = I(0, 2), r.iyz = I(1, 2);
  return r;
}

Eigen::Matrix3d parallelAxis(const Eigen::Matrix3d& Ii, double m, const Eigen::Vector3d& ci, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = ci - c;
  return Ii + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

void RobotModel::addPayload(const Payload& p) {
  Link& L = links.at(static_cast<size_t>(linkIndex(tool->link)));
  const Eigen::Vector3d c2 = tool->offset.apply(p.com);                                         // payload COM, link frame
  const Eigen::Matrix3d I2 = tool->offset.R * p.inertia.matrix() * tool->offset.R.transpose();  // its axes, link frame
  const double m = L.mass + p.mass;
  const Eigen::Vector3d c = (L.mass * L.com + p.mass * c2) / m;
  L.inertia = Inertia::fromMatrix(parallelAxis(L.inertia.matrix(), L.mass, L.com, c) + parallelAxis(I2, p.mass, c2, c));
  L.mass = m;
  L.com = c;
  payload = p;
  payload->link = L.name;
}

}  // namespace hstool
