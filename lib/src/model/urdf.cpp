// Robots from URDF (issue 18, docs/formats.md "Robots from URDF"). urdfdom parses the XML; this file
// alone includes it. The result is a plain hs-tool robot document, so a URDF robot and its imported JSON
// are the same model by construction.
#include "hstool/model/urdf.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

namespace hstool {
namespace {

namespace fs = std::filesystem;

std::string linkPtr(const std::string& name) { return "/robot/link[@name='" + name + "']"; }
std::string jointPtr(const std::string& name) { return "/robot/joint[@name='" + name + "']"; }

/// console_bridge is urdfdom's logger: its messages are captured (never printed) and turned into an
/// InputError (errors) or warnings. The handler is global, hence the mutex.
struct Capture : console_bridge::OutputHandler {
  std::vector<std::string> errors, warnings;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors.push_back(text);
    else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      warnings.push_back(text);
  }
};

urdf::ModelInterfaceSharedPtr parseFile(const std::string& path, std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the URDF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  Capture cap;
  console_bridge::useOutputHandler(&cap);
  urdf::ModelInterfaceSharedPtr m;
  try {
    m = urdf::parseURDF(ss.str());
  } catch (const std::exception& e) {
    cap.errors.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  // Any error counts, even with a model returned: urdfdom keeps a link whose <inertial> failed to parse
  // (with mass 0 or a zero tensor), which must not pass as data.
  if (!cap.errors.empty() || !m) {
    std::string msg = "invalid URDF";
    for (const auto& e : cap.errors) msg += ": " + e;
    throw InputError(path, "", msg);
  }
  if (warnings)
    for (const auto& w : cap.warnings) warnings->push_back("urdfdom: " + w);
  return m;
}

Transform toTransform(const urdf::Pose& p) {
  Transform t;
  t.R = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  t.p = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

/// Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF, Transform::fromXyzRpy). At (or within
/// 1e-9 of) pitch = +-pi/2 only roll - yaw is defined: yaw = 0 is taken, which reproduces R to ~1e-9 x
/// |cos pitch| (the UR5's 1.57079632679 pitches: 1e-12).
Eigen::Vector3d rpyOf(const Eigen::Matrix3d& R) {
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  if (cp < 1e-9) return {std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0};
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

OJson vec(const Eigen::Vector3d& v) { return OJson::array({v.x(), v.y(), v.z()}); }
OJson xyzRpy(const Transform& t) { return OJson{{"xyz", vec(t.p)}, {"rpy", vec(rpyOf(t.R))}}; }

/// Mass properties accumulated in a body frame: the parts (a link's own inertial each), combined by the
/// parallel-axis theorem about the combined CoM (so a single point mass stays exactly a point mass).
struct MassProps {
  struct Part {
    double m;
    Eigen::Vector3d c;   ///< CoM in the body frame
    Eigen::Matrix3d Ic;  ///< about the part's CoM, body axes
  };
  std::vector<Part> parts;
  double mass = 0;
  void add(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
    parts.push_back({m, c, Ic});
    mass += m;
  }
  Eigen::Vector3d com() const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (const auto& p : parts) s += p.m * p.c;
    return mass > 0 ? Eigen::Vector3d(s / mass) : Eigen::Vector3d::Zero();
  }
  Eigen::Matrix3d inertiaAboutCom() const {
    // parallel-axis theorem (model.hpp): I = sum I_i + m_i (|d_i|^2 E - d_i d_i^T), d_i = c_i - c
    const Eigen::Vector3d c = com();
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (const auto& p : parts) I += parallelAxis(p.Ic, p.m, p.c, c);
    return I;
  }
};

/// The same realizability rule as a JSON inertia (docs/formats.md, Links), naming the URDF link.
void checkTensor(const std::string& file, const std::string& link, const Eigen::Matrix3d& I) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Eigen::Vector3d e = es.eigenvalues();
  const double tol = 1e-9 + 1e-6 * e.cwiseAbs().maxCoeff();
  const std::string where = linkPtr(link) + "/inertial/inertia";
  if (e.minCoeff() < -tol)
    throw InputError(file, where,
                     "inertia tensor is not positive semi-definite (principal moments " + fmtNum(e[0]) + ", " + fmtNum(e[1]) + ", " +
                         fmtNum(e[2]) + ")");
  if (e[0] + e[1] < e[2] - tol)
    throw InputError(
        file, where,
        "principal moments violate the triangle inequality (" + fmtNum(e[0]) + " + " + fmtNum(e[1]) + " < " + fmtNum(e[2]) + ")");
}

/// A link's own mass properties in its link frame (URDF: the tensor about the CoM in the inertial
/// frame `origin`; rotated into the link axes, R I R^T). Null inertial: nothing.
void addInertial(const std::string& file, const urdf::Link& l, const Transform& X_body_link, MassProps& body) {
  if (!l.inertial) return;
  const urdf::Inertial& in = *l.inertial;
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!std::isfinite(in.mass) || in.mass < 0)
    throw InputError(file, linkPtr(l.name) + "/inertial/mass", "mass must be >= 0, got " + fmtNum(in.mass));
  if (!I.allFinite()) throw InputError(file, linkPtr(l.name) + "/inertial/inertia", "inertia entries must be finite numbers");
  if (in.mass == 0 && I.cwiseAbs().maxCoeff() > 0)
    throw InputError(file, linkPtr(l.name) + "/inertial", "an inertia tensor without mass (mass 0) is not physical");
  checkTensor(file, l.name, I);
  const Transform X_link_inertial = toTransform(in.origin);
  const Eigen::Matrix3d R = X_body_link.R * X_link_inertial.R;
  body.add(in.mass, X_body_link.apply(X_link_inertial.p), R * I * R.transpose());
}

/// The collision geometry of one body: its box, cylinder and sphere elements as hs-tool shapes in the
/// body frame, and the links whose mesh elements are not used.
struct BodyGeometry {
  std::vector<Shape> primitives;
  std::set<std::string> mesh_links;
};

/// A link's <collision> elements into its body (URDF: the element's own origin in the link frame; a
/// cylinder lies along its z axis, centred; hs-tool's along x from 0, hence the extra rotation and shift).
void addCollision(const std::string& file, const urdf::Link& l, const Transform& X_body_link, BodyGeometry& g) {
  std::vector<urdf::CollisionSharedPtr> elems = l.collision_array;
  if (elems.empty() && l.collision) elems.push_back(l.collision);
  for (size_t i = 0; i < elems.size(); ++i) {
    const urdf::Collision& c = *elems[i];
    if (!c.geometry) continue;
    const std::string where = linkPtr(l.name) + "/collision[" + std::to_string(i + 1) + "]/geometry";
    auto dim = [&](double x, const char* what) {
      if (!std::isfinite(x) || !(x > 0) || x > 1e3)
        throw InputError(file, where, std::string(what) + " must be > 0 and <= 1000 m, got " + fmtNum(x));
      return x;
    };
    const Transform X = X_body_link * toTransform(c.origin);
    Shape s;
    switch (c.geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c.geometry);
        s.type = ShapeType::Box;
        s.size = Eigen::Vector3d(dim(b.dim.x, "box size x"), dim(b.dim.y, "box size y"), dim(b.dim.z, "box size z"));
        s.origin = X;
        break;
      }
      case urdf::Geometry::SPHERE:
        s.type = ShapeType::Sphere;
        s.radius = dim(static_cast<const urdf::Sphere&>(*c.geometry).radius, "sphere radius");
        s.origin = X;
        break;
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(*c.geometry);
        s.type = ShapeType::Cylinder;
        s.length = dim(cy.length, "cylinder length");
        s.radius = dim(cy.radius, "cylinder radius");
        // the shape frame: x along the URDF cylinder's z (a rotation of -90 deg about y), origin at its
        // lower end cap's centre
        Transform T;
        T.R << 0, 0, -1, 0, 1, 0, 1, 0, 0;
        T.p = Eigen::Vector3d(0, 0, -s.length / 2);
        s.origin = X * T;
        break;
      }
      case urdf::Geometry::MESH:
        g.mesh_links.insert(l.name);
        continue;
    }
    g.primitives.push_back(s);
  }
}

/// One shape for a body: its only primitive, or the box (along the body frame's axes) that encloses
/// all of them (larger than the body: the safe side for clearances and contact points).
std::optional<Shape> bodyShape(const std::string& name, const BodyGeometry& g, std::vector<std::string>& warnings) {
  if (g.primitives.empty()) return std::nullopt;
  if (g.primitives.size() == 1) return g.primitives.front();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(HUGE_VAL), hi = -lo;
  for (const auto& p : g.primitives) {
    // the primitive's core points in the body frame, grown by its radius on every axis (a box's
    // corners; a sphere's centre; a cylinder's axis ends: the bound of its capsule, which holds it)
    std::vector<Eigen::Vector3d> core;
    double r = p.radius;
    if (p.type == ShapeType::Box) {
      r = 0;
      for (int i = 0; i < 8; ++i)
        core.push_back(p.origin.apply(
            Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * p.size.x(), (i & 2 ? 0.5 : -0.5) * p.size.y(), (i & 4 ? 0.5 : -0.5) * p.size.z())));
    } else if (p.type == ShapeType::Sphere) {
      core.push_back(p.origin.apply(Eigen::Vector3d::Zero()));
    } else {
      core = {p.origin.apply(Eigen::Vector3d::Zero()), p.origin.apply(Eigen::Vector3d(p.length, 0, 0))};
    }
    for (const auto& v : core) {
      lo = lo.cwiseMin(v - Eigen::Vector3d::Constant(r));
      hi = hi.cwiseMax(v + Eigen::Vector3d::Constant(r));
    }
  }
  Shape box;
  box.type = ShapeType::Box;
  box.size = hi - lo;
  box.origin.p = (hi + lo) / 2;
  warnings.push_back("link '" + name + "': its " + std::to_string(g.primitives.size()) +
                     " collision primitives are enclosed by one box along the link frame's axes (hs-tool has one shape per link): "
                     "larger than the link, the safe side for clearances and contact points");
  return box;
}

OJson shapeJson(const Shape& s) {
  OJson o;
  switch (s.type) {
    case ShapeType::Box:
      o = OJson{{"type", "box"}, {"size", vec(s.size)}};
      break;
    case ShapeType::Sphere:
      o = OJson{{"type", "sphere"}, {"radius", s.radius}};
      break;
    default:
      o = OJson{{"type", "cylinder"}, {"length", s.length}, {"radius", s.radius}};
      break;
  }
  if (s.placed()) o["origin"] = xyzRpy(s.origin);
  return o;
}

/// What the import takes from the URDF tree: the links in depth-first order from the root, each with
/// its body and frame in it, and the moving joints (parents first).
struct Walk {
  std::string file;
  std::set<std::string> keep;  ///< links imported (all below the root, or the root -> tip chain)
  std::vector<std::string> order;
  std::map<std::string, Tool> frame;  ///< link -> (body, frame in the body)
  std::map<std::string, MassProps> bodies;
  std::map<std::string, BodyGeometry> geometry;
  std::vector<urdf::JointConstSharedPtr> joints;
};

void refuseJointKind(const std::string& file, const urdf::Joint& j) {
  if (j.type == urdf::Joint::FLOATING)
    throw InputError(file, jointPtr(j.name),
                     "a floating joint is not imported: describe a free-flying base with \"base\": {\"type\": \"free-floating\"} "
                     "in an hs-tool robot file and import the arm from its first link (--root)");
  if (j.type == urdf::Joint::PLANAR)
    throw InputError(file, jointPtr(j.name),
                     "a planar joint is not imported: describe a planar base with \"base\": {\"type\": \"planar-free\"} (or "
                     "\"omni\", \"diff-drive\") and import the arm from the link above it (--root)");
  if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS && j.type != urdf::Joint::PRISMATIC &&
      j.type != urdf::Joint::FIXED)
    throw InputError(file, jointPtr(j.name), "unknown joint type");
  if (j.mimic)
    throw InputError(file, jointPtr(j.name) + "/mimic",
                     "mimic joints are not supported (hs-tool has no coupled joints): import a chain that leaves the joint "
                     "out (--tip), or make the joint fixed at its working position in a copy of the URDF");
}

/// Frames fixed to an imported body but off the chain (UR's `base`, `ee_link` with --tip tool0): kept by
/// name, their mass left out (and counted in the warning).
void walkFixedFrames(const urdf::ModelInterface& m, const urdf::Link& l, Walk& w) {
  const Tool here = w.frame.at(l.name);
  for (const auto& j : l.child_joints) {
    if (j->type != urdf::Joint::FIXED || w.frame.count(j->child_link_name)) continue;
    w.frame[j->child_link_name] = Tool{here.link, here.offset * toTransform(j->parent_to_joint_origin_transform)};
    walkFixedFrames(m, *m.getLink(j->child_link_name), w);
  }
}

void walkLink(const urdf::ModelInterface& m, const urdf::Link& l, Walk& w) {
  w.order.push_back(l.name);
  const Tool& here = w.frame.at(l.name);
  addInertial(w.file, l, here.offset, w.bodies[here.link]);
  addCollision(w.file, l, here.offset, w.geometry[here.link]);
  for (const auto& j : l.child_joints) {
    if (!w.keep.count(j->child_link_name)) continue;
    refuseJointKind(w.file, *j);
    const Transform origin = here.offset * toTransform(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      w.frame[j->child_link_name] = Tool{here.link, origin};
    } else {
      if (j->child_link_name == "base")
        throw InputError(w.file, linkPtr("base"), "a moving link may not be named \"base\" (hs-tool's name for the fixed base)");
      w.frame[j->child_link_name] = Tool{j->child_link_name, Transform{}};
      w.joints.push_back(j);
    }
    walkLink(m, *m.getLink(j->child_link_name), w);
  }
}

/// An unusable root or tip ("root" | "tip" = `key`): on the overlay's /root or /tip, or (import-urdf) on
/// the URDF's link element with the option's name.
[[noreturn]] void failRootTip(const std::string& urdf_file, const UrdfOptions& opt, const char* key, const std::string& link,
                              const std::string& msg) {
  if (!opt.overlay_file.empty()) throw InputError(opt.overlay_file, std::string("/") + key, msg + " (URDF " + urdf_file + ")");
  throw InputError(urdf_file, linkPtr(link), std::string("--") + key + ": " + msg);
}

std::vector<std::string> allLinkNames(const urdf::ModelInterface& m) {
  std::vector<std::string> names;
  for (const auto& [n, l] : m.links_) names.push_back(n);
  return names;
}

/// The links to import: everything below the root, or (with a tip) the chain from the root to it.
std::set<std::string> linksToImport(const urdf::ModelInterface& m, const std::string& file, const std::string& root,
                                    const UrdfOptions& opt) {
  std::set<std::string> keep;
  const std::string& tip = opt.tip;
  if (!tip.empty()) {
    auto l = m.getLink(tip);
    if (!l) failRootTip(file, opt, "tip", tip, unknownName("link", tip, allLinkNames(m)) + " in the URDF");
    for (; l && l->name != root; l = l->getParent()) keep.insert(l->name);
    if (!l) failRootTip(file, opt, "tip", tip, "the tip link '" + tip + "' is not below the root link '" + root + "'");
    keep.insert(root);
    return keep;
  }
  std::vector<urdf::LinkConstSharedPtr> stack{m.getLink(root)};
  while (!stack.empty()) {
    auto l = stack.back();
    stack.pop_back();
    keep.insert(l->name);
    for (const auto& c : l->child_links) stack.push_back(c);
  }
  return keep;
}

/// Mass of the links the chain leaves out (beside or below it): the import warns, since a lighter model
/// has lower effective masses than the robot.
double massLeftOut(const urdf::ModelInterface& m, const std::set<std::string>& keep, const std::string& root) {
  double left = 0;
  std::vector<urdf::LinkConstSharedPtr> stack{m.getLink(root)};
  while (!stack.empty()) {
    auto l = stack.back();
    stack.pop_back();
    if (!keep.count(l->name) && l->inertial) left += l->inertial->mass;
    for (const auto& c : l->child_links) stack.push_back(c);
  }
  return left;
}

OJson limitsJson(const urdf::Joint& j) {
  OJson lim = OJson::object();
  const bool prismatic = j.type == urdf::Joint::PRISMATIC;
  if (!j.limits) return lim;  // continuous without <limit>
  if (j.type != urdf::Joint::CONTINUOUS) {
    lim["lower"] = j.limits->lower;
    lim["upper"] = j.limits->upper;
  }
  lim["velocity"] = j.limits->velocity;
  lim[prismatic ? "force" : "torque"] = j.limits->effort;
  return lim;
}

OJson jointJson(const std::string& file, const urdf::Joint& j, const Walk& w) {
  Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  const double n = axis.norm();
  if (!(std::abs(n - 1) <= 1e-6))
    throw InputError(file, jointPtr(j.name) + "/axis", "the axis must be a unit vector (norm " + fmtNum(n) + ")");
  if (j.limits) {
    const auto& L = *j.limits;
    if (j.type != urdf::Joint::CONTINUOUS && !(L.lower <= L.upper))
      throw InputError(file, jointPtr(j.name) + "/limit", "lower (" + fmtNum(L.lower) + ") is above upper (" + fmtNum(L.upper) + ")");
    if (!(L.velocity >= 0) || !(L.effort >= 0)) throw InputError(file, jointPtr(j.name) + "/limit", "velocity and effort must be >= 0");
  }
  OJson o{{"name", j.name},
          {"type", j.type == urdf::Joint::PRISMATIC ? "prismatic" : "revolute"},
          {"parent", w.frame.at(j.parent_link_name).link},
          {"child", j.child_link_name}};
  o["origin"] = xyzRpy(w.frame.at(j.parent_link_name).offset * toTransform(j.parent_to_joint_origin_transform));
  o["axis"] = vec(axis / n);
  const double damping = j.dynamics ? j.dynamics->damping : 0.0;
  if (!(damping >= 0)) throw InputError(file, jointPtr(j.name) + "/dynamics", "damping must be >= 0");
  if (damping > 0) o["damping"] = damping;
  OJson lim = limitsJson(j);
  if (!lim.empty()) o["limits"] = lim;
  return o;
}

OJson linkJson(const std::string& file, const std::string& name, const MassProps& b, const BodyGeometry& g,
               std::vector<std::string>& warnings) {
  if (!(b.mass > 0))
    throw InputError(file, linkPtr(name),
                     "a moving link without mass: give it an <inertial> (its joint's dynamics would be singular), or make its "
                     "joint fixed");
  const Eigen::Matrix3d I = b.inertiaAboutCom();
  if (I.cwiseAbs().maxCoeff() == 0)
    warnings.push_back("link '" + name + "' is a point mass (" + fmtNum(b.mass) + " kg, zero inertia tensor): its rotational inertia is 0");
  auto nz = [](double x) { return std::abs(x) < 1e-300 ? 0.0 : x; };
  OJson inertia{{"ixx", std::max(0.0, I(0, 0))},
                {"iyy", std::max(0.0, I(1, 1))},
                {"izz", std::max(0.0, I(2, 2))},
                {"ixy", nz(I(0, 1))},
                {"ixz", nz(I(0, 2))},
                {"iyz", nz(I(1, 2))}};
  OJson o{{"name", name}, {"mass", b.mass}, {"com", vec(b.com())}, {"inertia", inertia}};
  if (auto shape = bodyShape(name, g, warnings)) o["shape"] = shapeJson(*shape);
  return o;
}

Walk walkUrdf(const urdf::ModelInterface& m, const std::string& path, const UrdfOptions& opt, std::vector<std::string>& warnings) {
  Walk w;
  w.file = path;
  const std::string root = opt.root.empty() ? m.getRoot()->name : opt.root;
  if (!m.getLink(root)) failRootTip(path, opt, "root", root, unknownName("link", root, allLinkNames(m)) + " in the URDF");
  w.keep = linksToImport(m, path, root, opt);
  const double left = opt.tip.empty() ? 0.0 : massLeftOut(m, w.keep, root);
  if (left > 0)
    warnings.push_back("the chain '" + root + "' -> '" + opt.tip + "' leaves out links with " + fmtNum(left) +
                       " kg beside or below it: the effective masses do not include them");
  w.frame[root] = Tool{"base", Transform{}};
  walkLink(m, *m.getLink(root), w);
  for (const auto& name : std::vector<std::string>(w.order)) walkFixedFrames(m, *m.getLink(name), w);
  if (w.joints.empty()) failRootTip(path, opt, "root", root, "no moving joint below the root link '" + root + "'");
  return w;
}

OJson buildDoc(const std::string& path, const UrdfOptions& opt, std::vector<std::string>& warnings, Walk& w) {
  const urdf::ModelInterfaceSharedPtr m = parseFile(path, &warnings);
  w = walkUrdf(*m, path, opt, warnings);
  OJson doc{{"format", kRobotFormat}, {"name", m->getName()}};
  doc["source"] = "imported from the URDF file " + path + " (hs-tool import-urdf; fixed joints merged into their parent links)";
  doc["gravity"] = OJson::array({0.0, 0.0, -9.81});  // URDF has none: ROS's convention, z up
  OJson links = OJson::array(), joints = OJson::array();
  for (const auto& j : w.joints) {
    links.push_back(linkJson(path, j->child_link_name, w.bodies.at(j->child_link_name), w.geometry[j->child_link_name], warnings));
    joints.push_back(jointJson(path, *j, w));
  }
  doc["links"] = links;
  std::string meshes;
  for (const auto& [body, g] : w.geometry)
    if (body != "base")
      for (const auto& l : g.mesh_links) meshes += (meshes.empty() ? "'" : ", '") + l + "'";
  if (!meshes.empty())
    warnings.push_back("mesh collision geometry is not used (hs-tool reads <box>, <cylinder> and <sphere>) on " + meshes +
                       ": a link without a primitive has no geometry for clearances and contact points (give it a \"shape\" in "
                       "the imported JSON)");
  doc["joints"] = joints;
  if (!opt.tip.empty()) {
    const Tool& t = w.frame.at(opt.tip);
    if (t.link == "base")
      failRootTip(path, opt, "tip", opt.tip, "the tip link '" + opt.tip + "' is fixed to the root: it cannot be the tool");
    const OJson xr = xyzRpy(t.offset);
    doc["tool"] = OJson{{"link", t.link}, {"xyz", xr["xyz"]}, {"rpy", xr["rpy"]}};
  }
  return doc;
}

}  // namespace

OJson urdfToRobotJson(const std::string& path, const UrdfOptions& opt, std::vector<std::string>* warnings_out) {
  std::vector<std::string> warnings;
  Walk w;
  OJson doc = buildDoc(path, opt, warnings, w);
  if (warnings_out) *warnings_out = warnings;
  return doc;
}

RobotModel loadUrdf(const std::string& path, const UrdfOptions& opt, UrdfExtras* extras) {
  std::vector<std::string> warnings;
  Walk w;
  const OJson doc = buildDoc(path, opt, warnings, w);
  RobotModel r = parseRobot(Json::parse(doc.dump()), path);
  if (extras) {
    extras->warnings = warnings;
    extras->frames = w.frame;  // every imported link's frame by name (the merged fixed frames included)
  }
  return r;
}

// ---------------------------------------------------------------- the overlay

namespace {

/// The overlay's keys: the robot format's, less what the URDF gives, plus the URDF's own.
const std::vector<std::string>& overlayTopLevelKeys() {
  static const std::vector<std::string> keys = {"format", "name",   "source", "description", "$schema", "notes", "gravity",
                                                "base",   "joints", "covers", "tool",        "urdf",    "root",  "tip"};
  return keys;
}

/// The overlay's pointer for a pointer into the generated document (longest matching prefix).
using PointerMap = std::vector<std::pair<std::string, std::string>>;
std::string mapPointer(const std::string& ptr, const PointerMap& map) {
  size_t best = 0;
  std::string out = ptr;
  for (const auto& [gen, over] : map) {
    const bool prefix = ptr.compare(0, gen.size(), gen) == 0 && (ptr.size() == gen.size() || ptr[gen.size()] == '/');
    if (prefix && gen.size() > best) {
      best = gen.size();
      out = over + ptr.substr(gen.size());
    }
  }
  return out;
}

/// Overlay limits over the URDF's, key by key (a key given as X or X_deg replaces both forms).
void mergeLimits(Json& gen, const Json& over) {
  for (auto it = over.begin(); it != over.end(); ++it) {
    std::string base = it.key();
    if (base.size() > 4 && base.compare(base.size() - 4, 4, "_deg") == 0) base.resize(base.size() - 4);
    gen.erase(base);
    gen.erase(base + "_deg");
    gen[it.key()] = it.value();
  }
}

void applyJoints(const JsonView& js, Json& gen) {
  js.requireObject();
  std::vector<std::string> names;
  for (const auto& j : gen["joints"]) names.push_back(j["name"].get<std::string>());
  for (auto it = js.raw().begin(); it != js.raw().end(); ++it) {
    const auto at = std::find(names.begin(), names.end(), it.key());
    if (at == names.end()) js.failKey(it.key(), unknownName("joint", it.key(), names) + " (the URDF's moving joints)");
    const size_t i = static_cast<size_t>(at - names.begin());
    JsonView e = js.at(it.key());
    e.requireObject();
    e.allow({"mode", "clutch", "drive", "limits", "damping", "stiffness"});
    e.finish();
    Json& gj = gen["joints"][i];
    for (auto k = it.value().begin(); k != it.value().end(); ++k) {
      if (k.key() == "limits" && k.value().is_object() && gj.contains("limits"))
        mergeLimits(gj["limits"], k.value());
      else
        gj[k.key()] = k.value();
    }
  }
}

void applyCovers(const JsonView& cs, Json& gen, const UrdfExtras& ex, PointerMap& map) {
  cs.requireObject();
  std::vector<std::string> names;
  for (const auto& l : gen["links"]) names.push_back(l["name"].get<std::string>());
  for (auto it = cs.raw().begin(); it != cs.raw().end(); ++it) {
    const auto at = std::find(names.begin(), names.end(), it.key());
    if (at == names.end()) {
      const auto f = ex.frames.find(it.key());
      if (f != ex.frames.end())
        cs.failKey(it.key(), "link '" + it.key() + "' is fixed to '" + f->second.link + "' (merged into it): put the cover on '" +
                                 f->second.link + "'");
      cs.failKey(it.key(), unknownName("link", it.key(), names) + " (the URDF's moving links)");
    }
    const size_t i = static_cast<size_t>(at - names.begin());
    gen["links"][i]["cover"] = it.value();
    map.emplace_back("/links/" + std::to_string(i) + "/cover", "/covers/" + it.key());
  }
}

/// The tool on any URDF frame: its body and the frame's offset there, composed with xyz, rpy.
void applyTool(const JsonView& t, Json& gen, const UrdfExtras& ex) {
  t.requireObject();
  const std::string link = t.string("link");
  const auto f = ex.frames.find(link);
  if (f == ex.frames.end()) {
    std::vector<std::string> names;
    for (const auto& [n, fr] : ex.frames) names.push_back(n);
    t.failKey("link", unknownName("URDF link", link, names));
  }
  if (f->second.link == "base") t.failKey("link", "link '" + link + "' is fixed to the base: the tool must be on a moving link");
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
  if (auto x = t.numbers("xyz", 3)) xyz = Eigen::Vector3d((*x)[0], (*x)[1], (*x)[2]);
  if (auto r = t.numbers("rpy", 3, true)) rpy = Eigen::Vector3d((*r)[0], (*r)[1], (*r)[2]);
  t.finish();
  const Transform X = f->second.offset * Transform::fromXyzRpy(xyz, rpy);
  gen["tool"] = Json{{"link", f->second.link}, {"xyz", {X.p.x(), X.p.y(), X.p.z()}}};
  const Eigen::Vector3d r = rpyOf(X.R);
  gen["tool"]["rpy"] = {r.x(), r.y(), r.z()};
}

std::string optString(const JsonView& v, const std::string& key) { return v.has(key) ? v.string(key) : std::string(); }

Json expandOverlay(const Json& doc, const std::string& file, UrdfExtras& ex, PointerMap& map) {
  JsonView v(doc, file);
  v.requireObject();
  for (const char* k : {"links", "dh"})
    if (v.has(k))
      v.failKey(k, std::string("a robot with \"urdf\" takes its links and joints from the URDF: remove \"") + k +
                       "\" (or describe the robot without \"urdf\")");
  if (v.has("joints") && !v.child("joints").raw().is_object())
    v.failKey("joints", "with \"urdf\", \"joints\" is an object keyed by the URDF's joint names: {\"NAME\": {\"mode\": ...}}");
  fs::path up = v.string("urdf");
  if (up.is_relative()) up = fs::path(file).parent_path() / up;
  if (!fs::is_regular_file(up))
    v.failKey("urdf", "no URDF file " + up.lexically_normal().string() + " (a path relative to the robot file, or absolute)");
  const UrdfOptions opt{optString(v, "root"), optString(v, "tip"), file};
  std::vector<std::string> warnings;
  Walk w;
  const OJson gdoc = buildDoc(up.lexically_normal().string(), opt, warnings, w);
  ex.frames = w.frame;
  ex.warnings = warnings;
  Json gen = Json::parse(gdoc.dump());
  for (size_t i = 0; i < gen["joints"].size(); ++i)
    map.emplace_back("/joints/" + std::to_string(i), "/joints/" + gen["joints"][i]["name"].get<std::string>());
  for (const char* k : {"format", "name", "source", "description", "$schema", "notes", "gravity", "base"})
    if (doc.contains(k)) gen[k] = doc[k];
  if (auto j = v.get("joints")) applyJoints(*j, gen);
  if (auto c = v.get("covers")) applyCovers(*c, gen, ex, map);
  if (auto t = v.get("tool")) applyTool(*t, gen, ex);
  v.allow(overlayTopLevelKeys());
  v.finish();
  return gen;
}

}  // namespace

Json expandUrdfOverlay(const Json& doc, const std::string& file, UrdfExtras* extras) {
  UrdfExtras ex;
  PointerMap map;
  Json gen = expandOverlay(doc, file, ex, map);
  if (extras) *extras = ex;
  return gen;
}

RobotModel parseUrdfOverlay(const Json& doc, const std::string& file) {
  UrdfExtras ex;
  PointerMap map;
  const Json gen = expandOverlay(doc, file, ex, map);
  try {
    RobotModel r = parseRobot(gen, file);
    r.load_warnings = ex.warnings;  // e.g. mass left out by "tip": printed by the CLI
    return r;
  } catch (const InputError& e) {
    if (e.file() != file) throw;
    throw InputError(file, mapPointer(e.pointer(), map), e.message());
  }
}

}  // namespace hstool
