#include "hstool/model/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <utility>

#include <Eigen/Eigenvalues>

#include "hstool/core/error.hpp"
#include "hstool/model/urdf.hpp"

namespace hstool {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- the formats' top-level keys

// The one table of the keys each format accepts at its top level: the validators below allow exactly
// these (a key outside them is "unknown"), and --set creates a missing key on the way only if it is
// one of them (else it is taken for a typo).
const std::vector<std::string>& robotTopLevelKeys() {
  static const std::vector<std::string> keys = {"format", "name",   "source", "description", "$schema", "notes", "gravity", "base",
                                                "links",  "joints", "dh",     "tool",        "urdf",    "root",  "tip",     "covers"};
  return keys;
}

const std::vector<std::string>& knownScenarioBlocks() {
  static const std::vector<std::string> blocks = {"impact",   "speed_limit", "cover_thickness", "passive_select", "manipulability",
                                                  "recovery", "admittance",  "impedance",       "assess"};
  return blocks;
}

const std::vector<std::string>& scenarioTopLevelKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"format", "robot", "name", "description", "source", "$schema", "notes",
                                  "q",      "q_deg", "qdot", "qdot_deg",    "base",   "payload"};
    for (const auto& b : knownScenarioBlocks()) k.push_back(b);
    return k;
  }();
  return keys;
}

// ---------------------------------------------------------------- overrides

Override parseOverride(const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", "", "expected KEY=VALUE with a dotted key (e.g. impact.human.speed=0.4), got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

/// Where an override walks: the document's file, the pointer so far and the path as the user typed it.
struct OverrideWalk {
  const std::string& file;
  std::string ptr;
  const std::string& shown;
  const std::vector<std::string>& parts;
};

bool isIndex(const std::string& k) { return !k.empty() && k.find_first_not_of("0123456789") == std::string::npos; }

/// One step into an array: an existing index, or the next element (index = size), added so that an
/// array is built in order: as the value when this is the last segment, else as an object (the next
/// segment a key) or an array (an index).
Json* stepIntoArray(Json* cur, const OverrideWalk& w, size_t i) {
  const std::string& k = w.parts[i];
  const bool last = i + 1 == w.parts.size();
  char* end = nullptr;
  long idx = std::strtol(k.c_str(), &end, 10);
  const bool append = *end == '\0' && idx >= 0 && static_cast<size_t>(idx) == cur->size();
  if (!append && (*end != '\0' || idx < 0 || static_cast<size_t>(idx) >= cur->size()))
    throw InputError(w.file, w.ptr,
                     w.shown + ": '" + k + "' is not an index of this array of " + std::to_string(cur->size()) +
                         (*end == '\0' ? " (elements are added in order: the next is " + std::to_string(cur->size()) + ")" : ""));
  if (append) cur->push_back(last ? Json(nullptr) : isIndex(w.parts[i + 1]) ? Json::array() : Json::object());
  return &(*cur)[static_cast<size_t>(idx)];
}

/// A missing key on the way may be created only if it is not a typo: where the format's keys at this
/// level are known (fk), a key outside them is a typo (with the nearest of them); elsewhere a key close
/// to an existing one is taken for a typo.
void refuseTypo(const Json& cur, const OverrideWalk& w, const std::string& k, const std::vector<std::string>* fk) {
  if (fk) {
    if (std::find(fk->begin(), fk->end(), k) == fk->end()) {
      std::string near = closest(k, *fk);
      std::string msg = w.shown + ": no key '" + k + "' here";
      if (!near.empty())
        msg += "; did you mean '" + near + "'?";
      else {
        msg += "; expected one of:";
        for (const auto& x : *fk) msg += " " + x;
      }
      throw InputError(w.file, w.ptr, msg);
    }
  } else {
    std::vector<std::string> keys;
    for (auto it = cur.begin(); it != cur.end(); ++it) keys.push_back(it.key());
    std::string near = closest(k, keys);
    if (!near.empty()) throw InputError(w.file, w.ptr, w.shown + ": no key '" + k + "' here; did you mean '" + near + "'?");
  }
}

/// The value of an override: JSON when it parses (duplicate keys and deep nesting refused), else a
/// bare word as a string; a number that overflows is refused.
/// An overlay's "joints" and "covers" are keyed by the URDF's names: a new key there is not taken for a
/// typo of a listed one (it is checked against the URDF's names, with a did-you-mean, when parsed).
bool urdfNamed(const Json& doc, const std::string& ptr) {
  for (const std::string pre : {"", "/robot"}) {
    if (ptr != pre + "/joints" && ptr != pre + "/covers") continue;
    const Json* r = pre.empty() ? &doc : doc.contains("robot") ? &doc["robot"] : nullptr;
    if (r && r->is_object() && r->contains("urdf")) return true;
  }
  return false;
}

Json overrideValue(const Override& o, const OverrideWalk& w) {
  Json v;
  if (Json::accept(o.value)) {
    v = parseJsonChecked(o.value, w.file, w.ptr);  // duplicate keys and deep nesting refused here too
  } else {
    try {
      const Json probe = Json::parse(o.value);  // not accepted: only an overflow gets this far
      v = probe.is_string() ? probe : Json(o.value);
    } catch (const Json::parse_error&) {
      v = o.value;                      // a bare word: a string
    } catch (const Json::exception&) {  // e.g. 1e999: number overflow
      throw InputError(w.file, w.ptr, w.shown + ": '" + o.value + "' must be a finite number");
    }
  }
  return v;
}

}  // namespace

void applyOverride(Json& doc, const Override& o, const std::string& file, const std::string& what) {
  // Messages show the path as the user typed it (with a "robot." prefix that was stripped).
  const std::string shown = what.size() > 6 && what.compare(what.size() - 6, 6, "robot.") == 0 ? what + o.path : what + " " + o.path;
  std::vector<std::string> parts;
  std::stringstream ss(o.path);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  if (parts.empty() || o.path.back() == '.') throw InputError(file, "", shown + ": empty key");
  Json* cur = &doc;
  OverrideWalk w{file, "", shown, parts};
  // the keys the format accepts at a level, where they are known: a document's top level (a scenario's
  // or a robot's, by its "format"; a robot file's may omit it) and a scenario's inline robot
  const bool scenario_doc = doc.is_object() && doc.contains("format") && doc["format"] == kScenarioFormat;
  auto formatKeys = [&](const std::string& at) -> const std::vector<std::string>* {
    if (at.empty()) return scenario_doc ? &scenarioTopLevelKeys() : &robotTopLevelKeys();
    if (at == "/robot" && scenario_doc && doc["robot"].is_object()) return &robotTopLevelKeys();
    return nullptr;
  };
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& k = parts[i];
    bool last = i + 1 == parts.size();
    if (k.empty()) throw InputError(file, w.ptr, shown + ": empty key segment");
    if (cur->is_array()) {
      cur = stepIntoArray(cur, w, i);
    } else if (cur->is_object()) {
      if (!cur->contains(k) && !last) {
        // A missing key on the way is created (an object, or an array when the next segment is an
        // index), so that a block or an array the file does not have can be given by --set; the
        // document is validated afterwards like a written one (unknown keys are errors there).
        if (!urdfNamed(doc, w.ptr)) refuseTypo(*cur, w, k, formatKeys(w.ptr));
        (*cur)[k] = isIndex(parts[i + 1]) ? Json::array() : Json::object();
      }
      cur = &(*cur)[k];
    } else {
      throw InputError(file, w.ptr, shown + ": '" + k + "' cannot be looked up in " + jsonTypeName(*cur));
    }
    w.ptr += "/" + k;
  }
  if (cur->is_object() || cur->is_array())
    throw InputError(file, w.ptr, shown + ": only scalars can be set (this is " + jsonTypeName(*cur) + ")");
  *cur = overrideValue(o, w);
}

// ---------------------------------------------------------------- robot

namespace {

// Physical ranges of robot and scenario values (docs/formats.md, "Ranges"). Finite values far outside
// them (a mass of 1e-320 kg, a CoM at 1e308 m, a rod 1e30 m long) would pass every other check and
// then break the dynamics (Simbody refuses them, or the integrator never finishes): refused here.
struct Range {
  double lo, hi;  ///< |x| must be <= hi; x must be >= lo when lo > 0 (a positive quantity)
  const char* unit;
};
constexpr Range kMassR{1e-6, 1e6, "kg"};
constexpr Range kLengthR{0, 1e3, "m"};  // positions, offsets, shape dimensions
constexpr Range kInertiaR{0, 1e6, "kg m^2"};
constexpr Range kStiffnessR{0, 1e9, "N/m or N m/rad"};
constexpr Range kDampingR{0, 1e9, "N s/m or N m s/rad"};
constexpr Range kTimeR{0, 10, "s"};
constexpr Range kGravityR{0, 100, "m/s^2"};
constexpr Range kRateR{0, 1e3, "rad/s or m/s"};
constexpr Range kEffortR{0, 1e6, "N m or N"};
constexpr Range kBasePositionR{0, 1e6, "m"};
constexpr Range kGearRatioR{0, 1e5, "(motor turns per joint turn)"};

void checkRange(const JsonView& node, double x, const Range& r) {
  if (r.lo > 0 && x > 0 && x < r.lo)
    node.fail("must be at least " + fmtNum(r.lo) + " " + r.unit + " (got " + fmtNum(x) + "; hs-tool's range, docs/formats.md)");
  if (std::abs(x) > r.hi)
    node.fail("must be at most " + fmtNum(r.hi) + " " + r.unit + " in magnitude (got " + fmtNum(x) + "; hs-tool's range, docs/formats.md)");
}
/// A member number with its check (Positive, ...) and its physical range.
double ranged(const JsonView& v, const std::string& key, const Range& r, Check c = Check::Any) {
  const double x = v.number(key, c);
  checkRange(v.child(key), x, r);
  return x;
}
double ranged(const JsonView& v, const std::string& key, double def, const Range& r, Check c = Check::Any) {
  return v.has(key) ? ranged(v, key, r, c) : def;
}
Eigen::Vector3d rangedVec3(const JsonView& v, const std::string& key, const Eigen::Vector3d& def, const Range& r) {
  auto a = v.vec3(key);
  if (!a) return def;
  for (int i = 0; i < 3; ++i) checkRange(v.child(key)[static_cast<size_t>(i)], (*a)[i], r);
  return *a;
}

Eigen::Vector3d requireUnitAxis(const JsonView& obj, const std::string& key, const Eigen::Vector3d& def) {
  auto a = obj.vec3(key);
  if (!a) return def;
  double n = a->norm();
  // Decision (docs/formats.md): axes must be unit vectors; rounding up to 1e-6 is normalized silently,
  // anything else is refused so that a typo cannot silently change a joint.
  if (std::abs(n - 1.0) > 1e-6) obj.failKey(key, "must be a unit vector (norm " + fmtNum(n) + "), e.g. [0, 0, 1]");
  return *a / n;
}

Transform readXyzRpy(const JsonView& v) {
  v.requireObject();
  Eigen::Vector3d xyz = rangedVec3(v, "xyz", Eigen::Vector3d::Zero(), kLengthR);
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (auto r = v.numbers("rpy", 3, true)) rpy = Eigen::Vector3d((*r)[0], (*r)[1], (*r)[2]);
  v.finish();
  return Transform::fromXyzRpy(xyz, rpy);
}

Inertia readInertia(const JsonView& v) {
  v.requireObject();
  Inertia I;
  I.ixx = ranged(v, "ixx", 0.0, kInertiaR, Check::NonNegative);
  I.iyy = ranged(v, "iyy", 0.0, kInertiaR, Check::NonNegative);
  I.izz = ranged(v, "izz", 0.0, kInertiaR, Check::NonNegative);
  I.ixy = ranged(v, "ixy", 0.0, kInertiaR);
  I.ixz = ranged(v, "ixz", 0.0, kInertiaR);
  I.iyz = ranged(v, "iyz", 0.0, kInertiaR);
  v.finish();
  // Physical realizability: principal moments obey the triangle inequality (checked on the
  // eigenvalues, with a small tolerance for rounded published values).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I.matrix());
  Eigen::Vector3d e = es.eigenvalues();
  double tol = 1e-9 + 1e-6 * e.cwiseAbs().maxCoeff();
  if (e.minCoeff() < -tol)
    v.fail("inertia tensor is not positive semi-definite (principal moments " + fmtNum(e[0]) + ", " + fmtNum(e[1]) + ", " + fmtNum(e[2]) +
           ")");
  if (e[0] + e[1] < e[2] - tol)
    v.fail("principal moments violate the triangle inequality (" + fmtNum(e[0]) + " + " + fmtNum(e[1]) + " < " + fmtNum(e[2]) + ")");
  return I;
}

Shape readShape(const JsonView& v) {
  v.requireObject();
  Shape s;
  std::string t = v.choice("type", {"rod", "cylinder", "hollow-cylinder", "box", "sphere"});
  if (t == "rod") {
    s.type = ShapeType::Rod;
    s.length = ranged(v, "length", kLengthR, Check::Positive);
  } else if (t == "cylinder") {
    s.type = ShapeType::Cylinder;
    s.length = ranged(v, "length", kLengthR, Check::Positive);
    s.radius = v.has("diameter") ? ranged(v, "diameter", kLengthR, Check::Positive) / 2 : ranged(v, "radius", kLengthR, Check::Positive);
  } else if (t == "hollow-cylinder") {
    s.type = ShapeType::HollowCylinder;
    s.length = ranged(v, "length", kLengthR, Check::Positive);
    s.radius = v.has("diameter") ? ranged(v, "diameter", kLengthR, Check::Positive) / 2 : ranged(v, "radius", kLengthR, Check::Positive);
    s.inner_radius = v.number("inner_radius", Check::NonNegative);
    if (s.inner_radius >= s.radius)
      v.failKey("inner_radius", "must be smaller than the outer radius " + fmtNum(s.radius) + " (got " + fmtNum(s.inner_radius) + ")");
  } else if (t == "box") {
    s.type = ShapeType::Box;
    auto sz = v.numbers("size", 3);
    if (!sz) v.failKey("size", "required key is missing (edge lengths [x, y, z] in m)");
    for (int i = 0; i < 3; ++i)
      if (!((*sz)[i] > 0))
        v.child("size")[i].fail("must be > 0 (got " + fmtNum((*sz)[i]) + ")");
      else
        checkRange(v.child("size")[static_cast<size_t>(i)], (*sz)[i], kLengthR);
    s.size = Eigen::Vector3d((*sz)[0], (*sz)[1], (*sz)[2]);
  } else {
    s.type = ShapeType::Sphere;
    s.radius = ranged(v, "radius", kLengthR, Check::Positive);
  }
  if (auto o = v.get("origin")) s.origin = readXyzRpy(*o);
  v.finish();
  return s;
}

Cover readCover(const JsonView& v) {
  v.requireObject();
  Cover c;
  c.thickness = ranged(v, "thickness", kLengthR, Check::Positive);
  c.stiffness = ranged(v, "stiffness", kStiffnessR, Check::Positive);
  c.damping = ranged(v, "damping", kDampingR, Check::NonNegative);
  v.allow({"material", "source"});
  if (auto m = v.get("material")) m->string();
  if (auto s = v.get("source")) s->string();
  v.finish();
  return c;
}

void readMassProps(const JsonView& v, double& mass, Eigen::Vector3d& com, Inertia& inertia, Shape& shape, bool mass_required) {
  if (mass_required || v.has("mass")) mass = ranged(v, "mass", kMassR, Check::Positive);
  if (auto s = v.get("shape")) shape = readShape(*s);
  com = v.has("com") ? rangedVec3(v, "com", Eigen::Vector3d::Zero(), kLengthR) : shape.centroid();
  if (auto in = v.get("inertia"))
    inertia = readInertia(*in);
  else
    inertia = shape.inertiaAboutCentroid(mass);
}

std::string checkName(const JsonView& v, const std::string& key) {
  std::string n = v.string(key);
  if (n.empty()) v.failKey(key, "must not be empty");
  for (char ch : n)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      v.failKey(key, "names may use letters, digits, '_' and '-' only (got '" + n + "')");
  return n;
}

JointLimits readLimits(const JsonView& v, JointType type) {
  v.requireObject();
  JointLimits L;
  bool rev = type == JointType::Revolute;
  std::optional<double> lo, hi;
  if (rev) {
    lo = v.angle("lower");
    hi = v.angle("upper");
  } else {
    if (v.has("lower")) lo = v.number("lower");
    if (v.has("upper")) hi = v.number("upper");
  }
  if (lo) L.lower = *lo;
  if (hi) L.upper = *hi;
  if (L.lower > L.upper) v.failKey("upper", "must be >= lower (" + fmtNum(L.lower) + "), got " + fmtNum(L.upper));
  if (rev) {
    auto vel = v.angle("velocity");
    if (vel) {
      if (*vel < 0) v.failKey(v.has("velocity") ? "velocity" : "velocity_deg", "must be >= 0");
      checkRange(v.child(v.has("velocity") ? "velocity" : "velocity_deg"), *vel, kRateR);
      L.velocity = *vel;
    }
  } else {
    L.velocity = ranged(v, "velocity", 0.0, kRateR, Check::NonNegative);
  }
  L.torque = ranged(v, rev ? "torque" : "force", 0.0, kEffortR, Check::NonNegative);
  v.finish();
  return L;
}

/// A joint's `drive` block (issue 17): rotor_inertia with gear_ratio, or reflected_inertia.
Drive readDrive(const JsonView& v) {
  v.requireObject();
  Drive d;
  const bool direct = v.has("reflected_inertia");
  if (direct && (v.has("rotor_inertia") || v.has("gear_ratio")))
    v.failKey("reflected_inertia", "give either reflected_inertia (joint side) or rotor_inertia with gear_ratio, not both");
  if (direct) {
    d.reflected_inertia = ranged(v, "reflected_inertia", kInertiaR, Check::NonNegative);
  } else {
    if (!v.has("rotor_inertia") || !v.has("gear_ratio"))
      v.fail(
          "a drive needs \"rotor_inertia\" (kg m^2, motor side) and \"gear_ratio\" (> 0), or \"reflected_inertia\" (kg m^2, joint side)");
    d.rotor_inertia = ranged(v, "rotor_inertia", kInertiaR, Check::NonNegative);
    d.gear_ratio = ranged(v, "gear_ratio", kGearRatioR, Check::Positive);
    d.reflected_inertia = d.gear_ratio * d.gear_ratio * d.rotor_inertia;  // n^2 I_r
    checkRange(v.child("rotor_inertia"), d.reflected_inertia, kInertiaR);
  }
  d.friction = ranged(v, "friction", 0.0, kEffortR, Check::NonNegative);
  d.viscous = ranged(v, "viscous", 0.0, kDampingR, Check::NonNegative);
  d.source = v.string("source", "");
  v.finish();
  return d;
}

Joint readJoint(const JsonView& v, bool dh) {
  v.requireObject();
  Joint j;
  j.name = checkName(v, "name");
  std::string t = v.choice("type", {"revolute", "prismatic"}, "revolute");
  j.type = t == "revolute" ? JointType::Revolute : JointType::Prismatic;
  j.parent = checkName(v, "parent");
  j.child = checkName(v, "child");
  if (j.parent == j.child) v.failKey("child", "a joint cannot connect link '" + j.child + "' to itself");
  if (dh) {
    if (v.has("origin")) v.failKey("origin", "not allowed when the robot is described by \"dh\" (the DH row places the joint)");
    if (v.has("axis")) v.failKey("axis", "not allowed when the robot is described by \"dh\" (DH joints move about/along z)");
  } else {
    if (auto o = v.get("origin")) j.origin = readXyzRpy(*o);
    j.axis = requireUnitAxis(v, "axis", Eigen::Vector3d::UnitZ());
  }
  std::string m = v.choice("mode", {"active", "hybrid", "passive", "compliant"}, "active");
  j.mode = m == "active"    ? JointMode::Active
           : m == "hybrid"  ? JointMode::Hybrid
           : m == "passive" ? JointMode::Passive
                            : JointMode::Compliant;
  if (auto c = v.get("clutch")) {
    c->requireObject();
    j.release_time = ranged(*c, "release_time", kTimeR, Check::NonNegative);
    c->finish();
    if (j.mode != JointMode::Hybrid) v.failKey("clutch", "only hybrid joints have a clutch (mode is '" + m + "')");
  } else if (j.mode == JointMode::Hybrid) {
    v.failKey("clutch", "a hybrid joint needs \"clutch\": {\"release_time\": s} (seed 000 measured 0.045 s)");
  }
  if (j.mode == JointMode::Compliant) {
    j.stiffness = ranged(v, "stiffness", kStiffnessR, Check::Positive);
  } else if (v.has("stiffness")) {
    v.failKey("stiffness", "only compliant joints have a stiffness (mode is '" + m + "')");
  }
  j.damping = ranged(v, "damping", 0.0, kDampingR, Check::NonNegative);
  if (auto d = v.get("drive")) {
    // Decision (docs/formats.md): a passive joint has no motor engaged, so a drive there would be
    // silently unused: refused. A hybrid joint's clutch is what disconnects its drive.
    if (j.mode == JointMode::Passive)
      v.failKey("drive",
                "a passive joint carries no drive (no motor is engaged): remove \"drive\", or make the joint \"hybrid\" if a clutch "
                "disconnects its motor");
    j.drive = readDrive(*d);
  }
  if (auto l = v.get("limits")) j.limits = readLimits(*l, j.type);
  v.finish();
  return j;
}

ReactionWheel readWheel(const JsonView& v) {
  v.requireObject();
  ReactionWheel w;
  w.name = checkName(v, "name");
  w.axis = requireUnitAxis(v, "axis", Eigen::Vector3d::UnitZ());
  w.xyz = rangedVec3(v, "xyz", Eigen::Vector3d::Zero(), kLengthR);
  w.mass = ranged(v, "mass", kMassR, Check::Positive);
  w.spin_inertia = ranged(v, "spin_inertia", kInertiaR, Check::Positive);
  w.transverse_inertia = ranged(v, "transverse_inertia", w.spin_inertia / 2, kInertiaR, Check::NonNegative);
  w.max_torque = ranged(v, "max_torque", 0.0, kEffortR, Check::NonNegative);
  v.finish();
  return w;
}

Base readBase(const JsonView& v) {
  v.requireObject();
  Base b;
  std::string t = v.choice("type", {"fixed", "diff-drive", "omni", "planar-free", "slider", "free-floating"}, "fixed");
  b.type = t == "fixed"         ? BaseType::Fixed
           : t == "diff-drive"  ? BaseType::DiffDrive
           : t == "omni"        ? BaseType::Omni
           : t == "planar-free" ? BaseType::PlanarFree
           : t == "slider"      ? BaseType::Slider
                                : BaseType::FreeFloating;
  if (auto m = v.get("mount")) b.mount = readXyzRpy(*m);
  v.allow({"name", "source"});
  if (b.moving()) {
    readMassProps(v, b.mass, b.com, b.inertia, b.shape, true);
  } else {
    for (const char* k : {"mass", "inertia", "com", "shape", "wheel_radius", "track", "axis", "reaction_wheels", "limits"})
      if (v.has(k)) v.failKey(k, "a fixed base takes only \"mount\" (set \"type\" to a moving base to give it mass or wheels)");
  }
  if (b.type == BaseType::DiffDrive) {
    b.wheel_radius = ranged(v, "wheel_radius", kLengthR, Check::Positive);
    b.track = ranged(v, "track", kLengthR, Check::Positive);
    if (auto l = v.get("limits")) {  // all optional; absent = not checked (the analyses say so)
      l->requireObject();
      l->allow({"source"});
      b.limits.speed = l->number("speed_m_per_s", 0.0, Check::Positive);
      b.limits.acceleration = l->number("acceleration_m_per_s2", 0.0, Check::Positive);
      b.limits.yaw_rate = l->number("yaw_rate_rad_per_s", 0.0, Check::Positive);
      b.limits.wheel_speed = l->number("wheel_speed_rad_per_s", 0.0, Check::Positive);
      b.limits.wheel_torque = l->number("wheel_torque_Nm", 0.0, Check::Positive);
      l->finish();
    }
  } else {
    if (v.has("limits")) v.failKey("limits", "only a diff-drive base has motion limits");
    for (const char* k : {"wheel_radius", "track"})
      if (v.has(k)) v.failKey(k, std::string("only a diff-drive base has a ") + k);
  }
  if (b.type == BaseType::Slider)
    b.slider_axis = requireUnitAxis(v, "axis", Eigen::Vector3d::UnitX());
  else if (v.has("axis"))
    v.failKey("axis", "only a slider base has an axis");
  if (auto rw = v.get("reaction_wheels")) {
    if (b.type != BaseType::FreeFloating) v.failKey("reaction_wheels", "reaction wheels belong to a free-floating base");
    std::set<std::string> names;
    for (size_t i = 0; i < rw->size(); ++i) {
      b.reaction_wheels.push_back(readWheel((*rw)[i]));
      if (!names.insert(b.reaction_wheels.back().name).second)
        (*rw)[i].failKey("name", "duplicate reaction wheel name '" + b.reaction_wheels.back().name + "'");
    }
  }
  v.finish();
  return b;
}

// DH: each row turns joint i's geometry into origin * Motion(z, q) * post.
void applyDh(const JsonView& v, RobotModel& r) {
  v.requireObject();
  std::string conv = v.choice("convention", {"standard", "modified"});
  JsonView rows = v.at("rows");
  if (rows.size() != r.joints.size())
    rows.fail("expected one row per joint (" + std::to_string(r.joints.size()) + "), got " + std::to_string(rows.size()));
  v.finish();
  for (size_t i = 0; i < r.joints.size(); ++i) {
    JsonView row = rows[i];
    row.requireObject();
    Joint& j = r.joints[i];
    std::string expect_parent = i == 0 ? "base" : r.joints[i - 1].child;
    if (j.parent != expect_parent)
      throw InputError(r.file, "/joints/" + std::to_string(i) + "/parent",
                       "a DH chain is serial: expected parent '" + expect_parent + "', got '" + j.parent + "'");
    double a = ranged(row, "a", kLengthR), d = ranged(row, "d", kLengthR);
    double alpha = row.angle("alpha").value_or(0.0), theta = row.angle("theta").value_or(0.0);
    row.finish();
    auto Rz = [](double t) {
      Transform x;
      x.R = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      return x;
    };
    auto Rx = [](double t) {
      Transform x;
      x.R = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()).toRotationMatrix();
      return x;
    };
    auto Tz = [](double s) {
      Transform x;
      x.p = Eigen::Vector3d(0, 0, s);
      return x;
    };
    auto Tx = [](double s) {
      Transform x;
      x.p = Eigen::Vector3d(s, 0, 0);
      return x;
    };
    j.axis = Eigen::Vector3d::UnitZ();
    bool rev = j.type == JointType::Revolute;
    if (conv == "standard") {
      // Standard DH: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); the link frame i is at the distal end.
      j.origin = rev ? Rz(theta) : Rz(theta) * Tz(d);
      j.post = rev ? Tz(d) * Tx(a) * Rx(alpha) : Tx(a) * Rx(alpha);
    } else {
      // Modified (Craig) DH: A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i).
      j.origin = rev ? Rx(alpha) * Tx(a) * Rz(theta) : Rx(alpha) * Tx(a) * Rz(theta) * Tz(d);
      j.post = rev ? Tz(d) : Transform();
    }
  }
}

/// The links (at least one; unique names, "base" reserved) with their mass properties and covers;
/// `names` gets every link's name ("base" included).
std::vector<Link> readLinks(const JsonView& v, std::set<std::string>& names) {
  std::vector<Link> out;
  JsonView links = v.at("links");
  if (links.size() == 0) links.fail("a robot needs at least one link");
  for (size_t i = 0; i < links.size(); ++i) {
    JsonView l = links[i];
    l.requireObject();
    Link link;
    link.name = checkName(l, "name");
    if (link.name == "base") l.failKey("name", "'base' is reserved for the arm mount frame");
    if (!names.insert(link.name).second) l.failKey("name", "duplicate link name '" + link.name + "'");
    readMassProps(l, link.mass, link.com, link.inertia, link.shape, true);
    if (auto c = l.get("cover")) link.cover = readCover(*c);
    l.allow({"description"});
    l.finish();
    out.push_back(link);
  }
  return out;
}

/// The joints as written (unique names; parent and child among the links; one parent joint per link).
std::vector<Joint> readJoints(const JsonView& v, bool dh, const std::set<std::string>& names) {
  JsonView joints = v.at("joints");
  std::vector<Joint> js;
  std::set<std::string> jnames;
  std::map<std::string, size_t> child_of;  // child link -> joint index
  for (size_t i = 0; i < joints.size(); ++i) {
    JsonView jv = joints[i];
    Joint j = readJoint(jv, dh);
    if (!jnames.insert(j.name).second) jv.failKey("name", "duplicate joint name '" + j.name + "'");
    const std::vector<std::string> cands(names.begin(), names.end());
    if (!names.count(j.parent)) jv.failKey("parent", unknownName("link", j.parent, cands));
    if (j.child == "base") jv.failKey("child", "the base cannot be a child");
    if (!names.count(j.child)) jv.failKey("child", unknownName("link", j.child, cands));
    if (child_of.count(j.child))
      jv.failKey("child", "link '" + j.child + "' already has a parent joint ('" + js[child_of[j.child]].name +
                              "'): the description must be a tree");
    child_of[j.child] = i;
    js.push_back(j);
  }
  return js;
}

/// r.joints in topological order from the base; links not reached form a cycle or are disconnected.
void orderJointsFromBase(const std::vector<Joint>& js, RobotModel& r, const std::string& file) {
  std::set<std::string> reached{"base"};
  std::vector<bool> placed(js.size(), false);
  bool progress = true;
  while (progress) {
    progress = false;
    for (size_t i = 0; i < js.size(); ++i) {
      if (!placed[i] && reached.count(js[i].parent)) {
        placed[i] = true;
        reached.insert(js[i].child);
        r.joints.push_back(js[i]);
        progress = true;
      }
    }
  }
  for (size_t i = 0; i < js.size(); ++i)
    if (!placed[i])
      throw InputError(
          file, "/joints/" + std::to_string(i),
          "joint '" + js[i].name + "' is not connected to the base (cycle or detached chain through link '" + js[i].parent + "')");
  for (size_t i = 0; i < r.links.size(); ++i)
    if (!reached.count(r.links[i].name))
      throw InputError(file, "/links/" + std::to_string(i), "link '" + r.links[i].name + "' has no joint connecting it to the base");
}

/// The tool point: a link and an offset (xyz, rpy) in its frame.
Tool readTool(const JsonView& t, const RobotModel& r) {
  t.requireObject();
  Tool tool;
  tool.link = t.string("link");
  if (r.linkIndex(tool.link) < 0) t.failKey("link", unknownName("link", tool.link, r.linkNames()));
  Eigen::Vector3d xyz = rangedVec3(t, "xyz", Eigen::Vector3d::Zero(), kLengthR);
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (auto rr = t.numbers("rpy", 3, true)) rpy = Eigen::Vector3d((*rr)[0], (*rr)[1], (*rr)[2]);
  tool.offset = Transform::fromXyzRpy(xyz, rpy);
  t.finish();
  return tool;
}

}  // namespace

RobotModel parseRobot(const Json& doc, const std::string& file) {
  if (doc.is_object() && doc.contains("urdf")) return parseUrdfOverlay(doc, file);  // links and joints from a URDF
  JsonView v(doc, file);
  v.requireObject();
  RobotModel r;
  r.file = file;
  std::string fmt = v.string("format", kRobotFormat);
  if (fmt != kRobotFormat) v.failKey("format", "expected \"" + std::string(kRobotFormat) + "\", got \"" + fmt + "\"");
  r.name = v.string("name");
  r.source = v.string("source", "");
  v.allow(robotTopLevelKeys());  // the one table of the format's top-level keys (each is read below)
  for (const char* k : {"root", "tip", "covers"})
    if (v.has(k)) v.failKey(k, "only a robot with \"urdf\" has this key (a robot overlay on a URDF, docs/formats.md)");
  r.gravity = rangedVec3(v, "gravity", Eigen::Vector3d::Zero(), kGravityR);
  if (auto b = v.get("base")) r.base = readBase(*b);
  std::set<std::string> names{"base"};
  r.links = readLinks(v, names);
  bool dh = v.has("dh");
  const std::vector<Joint> js = readJoints(v, dh, names);
  orderJointsFromBase(js, r, file);
  if (dh) {
    // DH rows follow the joints in the order written; require that order to be the chain order.
    for (size_t i = 0; i < js.size(); ++i)
      if (js[i].name != r.joints[i].name)
        throw InputError(file, "/joints/" + std::to_string(i), "with \"dh\", list the joints from the base outwards");
    applyDh(v.at("dh"), r);
  }
  if (auto t = v.get("tool")) r.tool = readTool(*t, r);
  v.finish();
  r.buildTopology();
  return r;
}

RobotModel loadRobot(const std::string& path, const std::vector<Override>& overrides) {
  Json doc = readJsonFile(path);
  for (const auto& o : overrides) applyOverride(doc, o, path);
  return parseRobot(doc, path);
}

// ---------------------------------------------------------------- scenario

namespace {

RobotState readState(const JsonView& v, const RobotModel& r) {
  RobotState s;
  size_t n = r.dof();
  s.q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  s.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  // Prismatic joints take metres even in q_deg; the message says so.
  auto readVec = [&](const std::string& key, Eigen::VectorXd& out) {
    bool r1 = v.has(key), d1 = v.has(key + "_deg");
    if (r1 && d1) v.failKey(key + "_deg", "give either '" + key + "' or '" + key + "_deg', not both");
    if (!r1 && !d1) return;
    std::string k = r1 ? key : key + "_deg";
    JsonView a = v.at(k);
    if (a.size() != n)
      a.fail("expected " + std::to_string(n) + " values (one per joint: " +
             [&] {
               std::string s2;
               for (size_t i = 0; i < n; ++i) s2 += (i ? ", " : "") + r.joints[i].name;
               return s2;
             }() +
             "), got " + std::to_string(a.size()));
    for (size_t i = 0; i < n; ++i) {
      double x = d1 && r.joints[i].type == JointType::Revolute ? a[i].degrees() : a[i].number();
      if (key == "qdot") checkRange(a[i], x, kRateR);
      out[static_cast<Eigen::Index>(i)] = x;
    }
  };
  readVec("q", s.q);
  readVec("qdot", s.qdot);
  for (size_t i = 0; i < n; ++i) {
    const auto& L = r.joints[i].limits;
    double q = s.q[static_cast<Eigen::Index>(i)];
    if (q < L.lower - 1e-12 || q > L.upper + 1e-12)
      throw InputError(
          v.file(), v.pointer() + (v.has("q") ? "/q/" : "/q_deg/") + std::to_string(i),
          "joint '" + r.joints[i].name + "' at " + fmtNum(q) + " is outside its limits [" + fmtNum(L.lower) + ", " + fmtNum(L.upper) + "]");
  }
  if (auto b = v.get("base")) {
    b->requireObject();
    s.base_x = ranged(*b, "x", 0.0, kBasePositionR);
    s.base_y = ranged(*b, "y", 0.0, kBasePositionR);
    s.base_yaw = b->angle("yaw").value_or(0.0);
    if (std::abs(s.base_yaw) > 1e3) b->failKey(b->has("yaw") ? "yaw" : "yaw_deg", "must be at most 1000 rad in magnitude");
    s.base_vx = ranged(*b, "vx", 0.0, kRateR);
    s.base_vy = ranged(*b, "vy", 0.0, kRateR);
    s.base_wz = b->angle("wz").value_or(0.0);
    if (std::abs(s.base_wz) > kRateR.hi) b->failKey(b->has("wz") ? "wz" : "wz_deg", "must be at most 1000 rad/s in magnitude");
    b->finish();
    if (!r.base.moving() && (s.base_x != 0 || s.base_y != 0 || s.base_yaw != 0 || s.base_vx != 0 || s.base_vy != 0 || s.base_wz != 0))
      b->fail("the robot's base is fixed; a base pose or velocity needs a moving base type");
    if (r.base.type == BaseType::DiffDrive) {
      // the no-slip constraint (seed 000 eq. 6-7, seed 003 eq. 2): no velocity along the axle at its midpoint
      const double lateral = -s.base_vx * std::sin(s.base_yaw) + s.base_vy * std::cos(s.base_yaw);
      if (std::abs(lateral) > 1e-9 * (1 + std::hypot(s.base_vx, s.base_vy)))
        b->fail("a differential-drive base cannot slide sideways: (vx, vy) = (" + fmtNum(s.base_vx) + ", " + fmtNum(s.base_vy) +
                ") m/s has " + fmtNum(lateral) + " m/s along the axle at yaw " + fmtNum(s.base_yaw) +
                " rad; give a velocity along the heading (cos yaw, sin yaw)");
    }
  }
  return s;
}

bool isRobotPath(const Override& o) { return o.path.rfind("robot.", 0) == 0; }

/// The overrides of the document itself (so --set format=..., --set robot=other.json take effect);
/// "robot." overrides of a scenario go to its robot once that is resolved (resolveRobot).
void applyDocumentOverrides(Json& doc, const std::string& path, const std::vector<Override>& overrides, bool scenario_file) {
  for (const auto& o : overrides) {
    if (!scenario_file) {  // a robot file has no analysis blocks: say where such a key goes
      const std::string first = o.path.substr(0, o.path.find('.'));
      const auto& kb = knownScenarioBlocks();
      if (std::find(kb.begin(), kb.end(), first) != kb.end())
        throw InputError(
            path, "",
            "--set " + o.path + ": a robot file has no \"" + first +
                "\" block: write a scenario that names this robot and holds the block (docs/formats.md), or set the robot's own keys");
    }
    if (!(scenario_file && isRobotPath(o))) applyOverride(doc, o, path);
  }
}

/// A robot file used as the configuration: every joint at q = 0, no analysis blocks.
Scenario robotFileScenario(Scenario sc, const Json& doc, const std::string& path) {
  sc.robot = parseRobot(doc, path);
  sc.is_robot_file = true;
  sc.name = sc.robot.name;
  sc.state.q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.robot.dof()));
  sc.state.qdot = sc.state.q;
  sc.doc = doc;
  return sc;
}

/// A scenario's robot: a path relative to the scenario, or inline, with the "robot." overrides
/// applied; parsed into sc.robot (an inline robot's errors carry the scenario file and a /robot
/// prefix). Returns the robot's document.
Json resolveRobot(Json& doc, const std::string& path, const std::vector<Override>& overrides, Scenario& sc) {
  if (!doc.contains("robot")) throw InputError(path, "/robot", "required key is missing (a path to a robot file, or the robot inline)");
  std::string robot_file = path;
  Json robot_doc;
  bool robot_by_path = doc["robot"].is_string();
  if (robot_by_path) {
    fs::path rp = doc["robot"].get<std::string>();
    if (rp.is_relative()) rp = fs::path(path).parent_path() / rp;
    robot_file = rp.lexically_normal().string();
    try {
      robot_doc = readJsonFile(robot_file);
    } catch (const InputError& e) {
      throw InputError(path, "/robot", "cannot load robot: " + std::string(e.what()));
    }
    for (const auto& o : overrides)
      if (isRobotPath(o)) applyOverride(robot_doc, Override{o.path.substr(6), o.value}, robot_file, "--set robot.");
  } else if (doc["robot"].is_object()) {
    for (const auto& o : overrides)
      if (isRobotPath(o)) applyOverride(doc, o, path);
    robot_doc = doc["robot"];
  } else {
    throw InputError(path, "/robot", "expected a path (string) or an inline robot (object), got " + jsonTypeName(doc["robot"]));
  }
  if (robot_by_path) {
    sc.robot = parseRobot(robot_doc, robot_file);
  } else {
    // Inline robot: errors carry the scenario file and a /robot prefix.
    try {
      sc.robot = parseRobot(robot_doc, path);
    } catch (const InputError& e) {
      throw InputError(path, "/robot" + (e.pointer() == "/" ? std::string() : e.pointer()), e.message());
    }
  }
  return robot_doc;
}

/// A scenario's `payload` (issue 17): fixed to the tool frame.
Payload readPayload(const JsonView& v, const RobotModel& r) {
  v.requireObject();
  if (!r.tool) v.fail("a payload is fixed to the tool frame, and the robot has no \"tool\": add one to the robot");
  Payload p;
  p.mass = ranged(v, "mass", kMassR, Check::Positive);
  p.com = rangedVec3(v, "com", Eigen::Vector3d::Zero(), kLengthR);
  if (auto in = v.get("inertia")) p.inertia = readInertia(*in);
  v.allow({"name", "source"});
  if (auto n = v.get("name")) n->string();
  if (auto s = v.get("source")) s->string();
  v.finish();
  return p;
}

}  // namespace

Scenario loadConfig(const std::string& path, const std::vector<Override>& overrides) {
  Json doc = readJsonFile(path);
  Scenario sc;
  sc.file = path;
  if (!doc.is_object()) throw InputError(path, "/", "expected a JSON object, got " + jsonTypeName(doc));
  const bool scenario_file = doc.contains("format") && doc["format"] == kScenarioFormat;
  applyDocumentOverrides(doc, path, overrides, scenario_file);
  if (!doc.contains("format") || !doc["format"].is_string())
    throw InputError(path, "/format", std::string("required: \"") + kRobotFormat + "\" or \"" + kScenarioFormat + "\"");
  std::string fmt = doc["format"].get<std::string>();
  if (fmt == kRobotFormat) {
    if (scenario_file) throw InputError(path, "/format", "a scenario cannot be turned into a robot file with --set");
    return robotFileScenario(std::move(sc), doc, path);
  }
  if (fmt != kScenarioFormat)
    throw InputError(path, "/format", "expected \"" + std::string(kRobotFormat) + "\" or \"" + kScenarioFormat + "\", got \"" + fmt + "\"");

  // Resolve the robot: a path relative to the scenario, or inline.
  const Json robot_doc = resolveRobot(doc, path, overrides, sc);
  JsonView v(doc, path);
  v.string("format");
  v.at("robot");
  sc.name = v.string("name", sc.robot.name);
  v.allow(scenarioTopLevelKeys());  // the one table of the format's top-level keys (each is read here)
  sc.state = readState(v, sc.robot);
  if (auto p = v.get("payload")) sc.robot.addPayload(readPayload(*p, sc.robot));
  for (const auto& b : knownScenarioBlocks())
    if (v.has(b)) sc.blocks[b] = doc[b];
  v.finish();
  doc["robot"] = robot_doc;
  sc.doc = doc;
  return sc;
}

void checkStateWithinLimits(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  for (size_t i = 0; i < r.dof(); ++i) {
    const auto& L = r.joints[i].limits;
    const double q = sc.state.q[static_cast<Eigen::Index>(i)];
    if (!(q < L.lower - 1e-12 || q > L.upper + 1e-12)) continue;
    const std::string what =
        "joint '" + r.joints[i].name + "' at " + fmtNum(q) + " is outside its limits [" + fmtNum(L.lower) + ", " + fmtNum(L.upper) + "]";
    if (sc.is_robot_file)
      throw InputError(sc.file, "/joints/" + std::to_string(i) + "/limits",
                       what +
                           ": a robot file used as --config puts every joint at q = 0; give --q/--q-deg (where the subcommand has "
                           "them) or a scenario with \"q\"");
    throw InputError(sc.file, "/q", what);
  }
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    auto x = parseNumberText(item);
    if (!x) throw InputError(option, "", "expected comma-separated decimal numbers, got '" + text + "'");
    out.push_back(*x);
  }
  if (out.empty()) throw InputError(option, "", "expected comma-separated numbers, got nothing");
  return out;
}

}  // namespace hstool
