// Impact simulation (seed 000 sec. 2.2, 4.2-4.3; seed 001). See docs/validation.md for the checks.
#include "hstool/analyses/impact.hpp"

#include <array>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <tuple>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/analyses/iso15066.hpp"
#include "hstool/multibody/multibody.hpp"
#include "multibody/multibody_impl.hpp"

namespace st = SimTK;

namespace hstool {

const char* toString(ImpactStrategy s) {
  switch (s) {
    case ImpactStrategy::Hybrid: return "hybrid";
    case ImpactStrategy::Instant: return "instant";
    case ImpactStrategy::Rigid: return "rigid";
  }
  return "?";
}

const char* toString(BaseMode m) {
  switch (m) {
    case BaseMode::Braked: return "braked";
    case BaseMode::Driven: return "driven";
    case BaseMode::Free: return "free";
  }
  return "?";
}

namespace {

// Step budgets (docs/formats.md, "Limits"): deterministic bounds on the work of one impact run. The
// reduced path's steps cost about a microsecond, the Simbody path's tens: both stay within seconds.
constexpr long kReducedStepBudget = 2000000;
constexpr long kSimbodyStepBudget = 300000;

/// True when joint k lies in the subtree of joint j (k == j included).
bool inSubtree(const RobotModel& r, int j, int k) {
  while (k >= 0) {
    if (k == j) return true;
    const std::string& p = r.joints[static_cast<size_t>(k)].parent;
    if (p == "base") return false;
    k = r.jointOfChild(p);
  }
  return false;
}

int findHybridAtOrProximal(const RobotModel& r, int j) {
  while (j >= 0) {
    if (r.joints[static_cast<size_t>(j)].mode == JointMode::Hybrid) return j;
    const std::string& p = r.joints[static_cast<size_t>(j)].parent;
    if (p == "base") return -1;
    j = r.jointOfChild(p);
  }
  return -1;
}

}  // namespace

ImpactOptions parseImpactOptions(const Scenario& sc) {
  auto it = sc.blocks.find("impact");
  if (it == sc.blocks.end())
    throw InputError(sc.file, "/impact", "the scenario has no \"impact\" block (see man hs-tool-impact)");
  const RobotModel& r = sc.robot;
  JsonView v(it->second, sc.file, "/impact");
  v.requireObject();
  ImpactOptions o;

  // --- contact point and normal
  JsonView c = v.at("contact");
  c.requireObject();
  o.link = c.string("link");
  int li = r.linkIndex(o.link);
  if (li < 0) c.failKey("link", unknownName("link", o.link, r.linkNames()));
  const Link& link = r.links[static_cast<size_t>(li)];
  bool has_d = c.has("distance"), has_xyz = c.has("xyz");
  if (has_d == has_xyz) c.fail("give the contact point as \"distance\" (m along the link from its joint) or \"xyz\" (link frame), one of them");
  if (has_d) {
    o.distance = c.number("distance", Check::NonNegative);
    double L = link.shape.extentX();
    if (L <= 0) c.failKey("distance", "link '" + o.link + "' has no shape with a length; give the point as \"xyz\"");
    if (o.distance > L + 1e-12)
      c.failKey("distance", "the contact point is beyond the link: " + fmtNum(o.distance) + " m > length " + fmtNum(L) + " m");
    o.point_link = Eigen::Vector3d(o.distance, 0, 0);
  } else {
    o.point_link = *c.vec3("xyz");
  }
  const Joint& jc = r.joints[static_cast<size_t>(r.jointOfChild(o.link))];
  if (c.has("normal") && c.has("normal_world")) c.failKey("normal_world", "give \"normal\" (link frame) or \"normal_world\", not both");
  if (auto nw = c.vec3("normal_world")) {
    double nn = nw->norm();
    if (std::abs(nn - 1) > 1e-6) c.failKey("normal_world", "must be a unit vector (norm " + fmtNum(nn) + ")");
    o.normal_world = *nw / nn;
  } else if (auto n = c.vec3("normal")) {
    double nn = n->norm();
    if (std::abs(nn - 1) > 1e-6) c.failKey("normal", "must be a unit vector (norm " + fmtNum(nn) + ")");
    o.normal_link = *n / nn;
  } else {
    // Default: perpendicular to the link (its x axis) in the plane of motion of its joint.
    Eigen::Vector3d axis_link = jc.post.R.transpose() * jc.axis;
    Eigen::Vector3d n0 = axis_link.cross(Eigen::Vector3d::UnitX());
    if (n0.norm() < 1e-9) c.fail("the link's x axis is parallel to its joint axis: give \"normal\" (link frame)");
    o.normal_link = n0.normalized();
  }
  c.finish();

  // --- the other party (a body region sets the person's mass, body stiffness and force limit)
  bool has_h = v.has("human"), has_b = v.has("barrier");
  if (has_h == has_b) v.fail("give either \"human\": {mass, speed} or \"barrier\": {} (one of them)");
  const BodyRegion* region = nullptr;
  if (has_h) {
    JsonView h = v.at("human");
    h.requireObject();
    if (auto rg = h.get("region")) {
      std::string id = rg->string();
      region = findBodyRegion(id);
      if (!region) rg->fail(unknownName("body region", id, bodyRegionIds()));
      o.body_region = region->id;
    }
    o.human_mass = region ? h.number("mass", region->m_H_kg, Check::Positive) : h.number("mass", Check::Positive);
    o.human_speed = h.number("speed", Check::Positive);
    if (auto ar = h.get("area")) {
      if (!region) ar->fail("a specific area needs a \"region\"");
      std::string an = ar->string();
      const BodyArea* area = region->findArea(an);
      if (!area) {
        std::vector<std::string> names;
        for (const auto& x : region->areas) names.push_back(x.name);
        ar->fail(unknownName("area of '" + region->id + "'", an, names));
      }
      o.body_area = area->name;
    }
    if (auto ca = h.get("contact_area_cm2")) o.contact_area_cm2 = ca->number(Check::Positive);
    h.finish();
  } else {
    JsonView b = v.at("barrier");
    b.requireObject();
    b.finish();
    o.barrier = true;
  }

  // --- cover and contact law
  std::optional<Cover> cover = link.cover;
  if (auto cv = v.get("cover")) {
    cv->requireObject();
    Cover cc = cover.value_or(Cover{});
    cc.thickness = cv->number("thickness", cover ? cover->thickness : 0.0, Check::Positive);
    cc.stiffness = cv->number("stiffness", cover ? cover->stiffness : 0.0, Check::Positive);
    cc.damping = cv->number("damping", cover ? cover->damping : 0.0, Check::NonNegative);
    if (!(cc.thickness > 0 && cc.stiffness > 0))
      cv->fail("link '" + o.link + "' has no cover: give thickness (m) and stiffness (N/m)");
    cv->finish();
    cover = cc;
  }
  if (!cover) v.failKey("cover", "link '" + o.link + "' has no cover in the robot file; give \"cover\": {thickness, stiffness, damping}");
  o.cover_thickness = cover->thickness;
  o.cover_stiffness = cover->stiffness;
  o.body_stiffness = v.number("body_stiffness", region ? region->kNperM() : 0.0, Check::NonNegative);
  std::string law = v.choice("law", {"kelvin-voigt", "hunt-crossley"}, "kelvin-voigt");
  if (law == "kelvin-voigt") {
    o.law.type = ContactLawType::KelvinVoigt;
    o.law.stiffness = seriesStiffness(cover->stiffness, o.body_stiffness);
    o.law.damping = cover->damping;
    for (const char* k : {"exponent", "hc_stiffness", "hc_damping"})
      if (v.has(k)) v.failKey(k, "only for \"law\": \"hunt-crossley\"");
  } else {
    o.law.type = ContactLawType::HuntCrossley;
    o.law.exponent = v.numberIn("exponent", 1.5, 1.0, 3.0);
    o.law.stiffness = v.number("hc_stiffness", Check::Positive);
    o.law.hc_damping = v.number("hc_damping", Check::NonNegative);
    if (v.has("body_stiffness") || region)
      v.failKey(region ? "human" : "body_stiffness", "a series body stiffness (given, or from a body region) is defined for the linear (kelvin-voigt) law only");
    o.body_stiffness = 0;
  }

  // --- strategy
  int jci = r.jointOfChild(o.link);
  int hyb = findHybridAtOrProximal(r, jci);
  std::string strat = v.choice("strategy", {"hybrid", "instant", "rigid"}, hyb >= 0 ? "hybrid" : "rigid");
  o.strategy = strat == "hybrid" ? ImpactStrategy::Hybrid : strat == "instant" ? ImpactStrategy::Instant : ImpactStrategy::Rigid;
  if (auto rj = v.get("release_joint")) {
    std::string name = rj->string();
    int k = r.jointIndex(name);
    if (k < 0) rj->fail(unknownName("joint", name, r.jointNames()));
    if (!inSubtree(r, k, jci)) rj->fail("joint '" + name + "' is not at or proximal to the contact link '" + o.link + "'");
    if (r.joints[static_cast<size_t>(k)].mode != JointMode::Hybrid) rj->fail("joint '" + name + "' is not a hybrid joint (it has no clutch)");
    if (o.strategy == ImpactStrategy::Rigid) rj->fail("a release joint needs strategy hybrid or instant");
    hyb = k;
  }
  if (o.strategy != ImpactStrategy::Rigid) {
    if (hyb < 0)
      v.failKey("strategy", "no hybrid joint at or proximal to link '" + o.link + "' to release; use \"rigid\"");
    o.release_joint = hyb;
  }
  o.detection_delay = v.number("detection_delay", 0.0, Check::NonNegative);

  // --- base
  std::string bm = v.choice("base", {"braked", "driven", "free"}, "braked");
  o.base_mode = bm == "braked" ? BaseMode::Braked : bm == "driven" ? BaseMode::Driven : BaseMode::Free;
  if (!r.base.moving() && o.base_mode != BaseMode::Braked) v.failKey("base", "the robot's base is fixed");
  if (o.base_mode == BaseMode::Braked && (sc.state.base_vx != 0 || sc.state.base_vy != 0 || sc.state.base_wz != 0))
    v.failKey("base", "the scenario gives the base a velocity, which a braked base would stop at touch: use \"driven\" or \"free\"");
  if (r.base.type == BaseType::DiffDrive && o.base_mode != BaseMode::Braked) {
    // seed 000 eq. 6-7, seed 003 eq. 2: the wheels roll along the heading, never along the axle
    const double vlat = -sc.state.base_vx * std::sin(sc.state.base_yaw) + sc.state.base_vy * std::cos(sc.state.base_yaw);
    if (std::abs(vlat) > 1e-9)
      throw InputError(sc.file, "/base", "the diff-drive base's velocity has a sideways component of " + fmtNum(vlat) +
                                             " m/s (along its wheel axle): a differential-drive base cannot slide; give vx, vy along the heading (yaw)");
  }
  o.gravity_compensation = v.boolean("gravity_compensation", true);

  // --- limit: a number, "seed000-pain", or "iso15066:<region>"; a body region gives its own by default
  if (auto fl = v.get("force_limit")) {
    // against a barrier the contact is quasi-static (clamping): a region without a transient limit
    // (skull/forehead, face) is accepted there, its F_QS holding the whole contact
    ForceLimit f = parseForceLimit(*fl, o.barrier);
    o.force_limit = f.value_N;
    o.force_limit_source = f.source;
    if (o.barrier && f.region) o.quasi_static_limit = f.region->f_qs_N;  // ISO/TS 15066 Table A.2
    o.quasi_static_only = f.quasi_static_only;
  } else if (region) {
    if (region->transientPermitted()) {
      o.force_limit = *region->f_transient_N;
      o.force_limit_source = "iso15066:" + region->id;
    } else {
      o.contact_not_permitted = true;
      o.force_limit = 0;
      o.force_limit_source = "iso15066:" + region->id + " (no transient contact permitted)";
    }
  }
  if (o.contact_area_cm2 > 0) {
    if (!region) v.failKey("human", "contact_area_cm2 needs a body \"region\" for its pressure limit");
    const BodyArea& area = o.body_area.empty() ? region->weakestArea() : *region->findArea(o.body_area);
    o.body_area = area.name;
    if (auto pt = region->pTransient(area)) o.pressure_limit = *pt;
  }

  // --- integration
  o.duration = v.number("duration", 3.0, Check::Positive);
  o.settle_time = v.number("settle_time", 0.1, Check::NonNegative);
  o.accuracy = v.numberIn("accuracy", 1e-7, 1e-14, 1e-2);
  o.max_step = v.number("max_step", 0.0, Check::NonNegative);
  o.integrator = v.choice("integrator", {"auto", "simbody", "reduced"}, "auto");
  o.source_file = sc.file;
  if (o.max_step != 0 && o.max_step < 1e-7) v.failKey("max_step", "must be 0 (automatic) or >= 1e-7 s (got " + fmtNum(o.max_step) + ")");
  v.allow({"description"});
  v.finish();
  return o;
}

namespace {

/// Compression and its rate: delta = thickness - (h - c) . n0 with c the link point, h the
/// other party's surface point, n0 the outward normal at first touch (world-fixed).
struct ContactGeometry {
  st::MobilizedBody link;
  st::Vec3 station;
  st::MobilizedBody human;  // invalid handle for a barrier
  bool barrier = false;
  st::Vec3 n0, h0, c0;  // h0 = c0 + thickness n0: the person touches the cover at t = 0
  double thickness = 0;
  void eval(const st::State& s, double& delta, double& delta_dot) const {
    st::Vec3 c = link.findStationLocationInGround(s, station);
    st::Vec3 cd = link.findStationVelocityInGround(s, station);
    st::Vec3 h = barrier ? h0 : human.getBodyOriginLocation(s);
    st::Vec3 hd = barrier ? st::Vec3(0) : human.getBodyOriginVelocity(s);
    // thickness - (h - c) . n0, written so that it is exactly 0 at first touch (no rounding residue)
    delta = st::dot(c - c0, n0) - st::dot(h - h0, n0);
    delta_dot = -st::dot(hd - cd, n0);
  }
  /// d^2 delta / dt^2 (needs the state realized through accelerations).
  double deltaDdot(const st::State& s) const {
    st::Vec3 ca = link.findStationAccelerationInGround(s, station);
    st::Vec3 ha = barrier ? st::Vec3(0) : human.getBodyOriginAcceleration(s);
    return -st::dot(ha - ca, n0);
  }
};

class ContactForceImpl : public st::Force::Custom::Implementation {
 public:
  ContactForceImpl(ContactGeometry g, ContactLaw law, st::Vec3 person_weight)
      : g_(std::move(g)), law_(law), person_weight_(person_weight) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>& bodyForces, st::Vector_<st::Vec3>&,
                 st::Vector&) const override {
    // The person walks on at their speed: the floor carries their weight, so the robot's gravity
    // field must not pull them along the slider (cancel it).
    if (!g_.barrier) g_.human.applyForceToBodyPoint(s, st::Vec3(0), -person_weight_, bodyForces);
    double d, dd;
    g_.eval(s, d, dd);
    double F = contactForce(law_, d, dd);
    if (F == 0) return;
    g_.link.applyForceToBodyPoint(s, g_.station, -F * g_.n0, bodyForces);
    if (!g_.barrier) g_.human.applyForceToBodyPoint(s, st::Vec3(0), F * g_.n0, bodyForces);
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }

 private:
  ContactGeometry g_;
  ContactLaw law_;
  st::Vec3 person_weight_;
};

/// Ideal gravity feed-forward of compliant joints: tau_j = g_j(q) for the listed mobilities, so a
/// compliant servo holds its set-point against gravity and only its spring acts on deviations.
class GravityCompensationImpl : public st::Force::Custom::Implementation {
 public:
  GravityCompensationImpl(const st::SimbodyMatterSubsystem& matter, st::Vec3 g, std::vector<int> us)
      : matter_(matter), g_(g), us_(std::move(us)) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>&, st::Vector_<st::Vec3>&, st::Vector& mobilityForces) const override {
    st::Vector gen;
    matter_.multiplyBySystemJacobianTranspose(s, gravityBodyForces(matter_, s, g_), gen);
    for (int u : us_) mobilityForces[u] -= gen[u];  // cancel gravity's generalized force
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return true; }

 private:
  const st::SimbodyMatterSubsystem& matter_;
  st::Vec3 g_;
  std::vector<int> us_;
};


/// The contact law evaluated without its no-tension clip (negative once the bodies pull apart);
/// continuous through the loss of contact, unlike the force itself.
double unclippedLaw(const ContactLaw& law, double delta, double delta_dot) {
  if (law.type == ContactLawType::KelvinVoigt) return law.stiffness * delta + law.damping * delta_dot;
  double p = std::copysign(std::pow(std::abs(delta), law.exponent), delta);
  return law.stiffness * p * (1.0 + 1.5 * law.hc_damping * delta_dot);
}

/// dF/dt of the (unclipped) law along a trajectory with delta, delta', delta''.
double lawRate(const ContactLaw& law, double d, double dd, double ddd) {
  if (law.type == ContactLawType::KelvinVoigt) return law.stiffness * dd + law.damping * ddd;
  if (d <= 0) return 0;
  double n = law.exponent, c = law.hc_damping;
  return law.stiffness * (n * std::pow(d, n - 1) * dd * (1 + 1.5 * c * dd) + std::pow(d, n) * 1.5 * c * ddd);
}

/// Maximum of sampled values V(T) with their time derivatives D, refined inside the step where the
/// derivative changes sign by the cubic Hermite interpolant (exact for cubics; the integrator's own
/// steps are far apart compared with a 1 ms grid, so a parabola through samples is not enough).
/// Not across a switching instant (t_switch) or a step where the quantity is clipped to zero.
/// The maximum at sample k (a local maximum of the samples), refined in the steps on either side.
std::pair<double, double> refinedMaximumAt(const std::vector<double>& T, const std::vector<double>& V,
                                           const std::vector<double>& D, double t_switch, size_t k) {
  std::pair<double, double> best{T[k], V[k]};
  for (size_t a : {k > 0 ? k - 1 : k, k}) {
    size_t b = a + 1;
    if (b >= V.size() || a == b) continue;
    if (!(V[a] > 0 && V[b] > 0) || !(D[a] > 0 && D[b] < 0)) continue;
    if (t_switch >= T[a] && t_switch <= T[b]) continue;  // a kink: no smooth interpolant
    double h = T[b] - T[a];
    // p(x) = h00 V_a + h10 h D_a + h01 V_b + h11 h D_b, x in [0, 1]; p'(x) = A x^2 + B x + C
    double A = 6 * V[a] + 3 * h * D[a] - 6 * V[b] + 3 * h * D[b];
    double B = -6 * V[a] - 4 * h * D[a] + 6 * V[b] - 2 * h * D[b];
    double C = h * D[a];
    double x = -1;
    if (std::abs(A) < 1e-300) x = -C / B;
    else {
      double disc = B * B - 4 * A * C;
      if (disc < 0) continue;
      double sq = std::sqrt(disc);
      for (double r : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)})
        if (r > 0 && r < 1 && (x < 0 || r < x)) x = r;  // first root: the maximum (p' goes + to -)
    }
    if (!(x > 0 && x < 1)) continue;
    double x2 = x * x, x3 = x2 * x;
    double p = (2 * x3 - 3 * x2 + 1) * V[a] + (x3 - 2 * x2 + x) * h * D[a] + (-2 * x3 + 3 * x2) * V[b] + (x3 - x2) * h * D[b];
    if (p > best.second) best = {T[a] + x * h, p};
  }
  return best;
}

std::pair<double, double> refinedMaximum(const std::vector<double>& T, const std::vector<double>& V,
                                         const std::vector<double>& D, double t_switch) {
  return refinedMaximumAt(T, V, D, t_switch, static_cast<size_t>(std::max_element(V.begin(), V.end()) - V.begin()));
}

/// Index of the first local maximum of a positive sampled force (a sample not below the one before
/// and above the one after; the first sample counts when the force falls from it). The last sample
/// when the force never falls (it rose, or stayed, to the end); 0 for an all-zero series.
size_t firstLocalMaximum(const std::vector<double>& V) {
  for (size_t k = 0; k + 1 < V.size(); ++k)
    if (V[k] > 0 && (k == 0 || V[k] >= V[k - 1]) && V[k] > V[k + 1]) return k;
  for (size_t k = V.size(); k-- > 0;)
    if (V[k] > 0) return k;
  return 0;
}

/// The end of a contact: force and compression at zero for settle_time after the contact began.
struct SeparationWatch {
  bool started = false;
  double zero_since = -1;
  bool separated(double F, double d, double t, double settle) {
    if (F > 0) started = true;
    if (started && F == 0 && d <= 0) {
      if (zero_since < 0) zero_since = t;
      return t - zero_since >= settle - 1e-12;
    }
    zero_since = -1;
    return false;
  }
};

// ---------------------------------------------------------------- reduced contact-phase integrator
// When the robot has at most one free joint during the hit (the released revolute joint; every other
// joint held or blocked, the base braked or fixed, nothing moving at touch but that joint) and the
// other party is a person on a line, the system is 2 DOF: the released subtree's angle about its fixed
// axis and the person's travel. Integrated here with an adaptive Dormand-Prince 5(4) on Eigen-free
// scalar state, the held joints' torques from the subtree's momentum balance at each sample. Same
// model, same sampling rule (a sample per accepted step, the release instant a step boundary), same
// summary code as the Simbody path; the unit test ImpactReduced.* compares the two.
struct ReducedBody {
  double m = 0;
  Eigen::Vector3d r0 = Eigen::Vector3d::Zero();   // COM at touch (world)
  Eigen::Matrix3d I0 = Eigen::Matrix3d::Zero();   // inertia about the COM at touch (world)
  bool moving = false;                            // in the released subtree
  std::vector<int> inboard;                       // joints whose outboard set contains the body
};
struct ReducedModel {
  bool ok = false;
  std::string why;
  int rel = -1;
  Eigen::Vector3d O = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::UnitZ();  // released axis (world)
  double I = 0, damping = 0, m_sub = 0;
  Eigen::Vector3d G0 = Eigen::Vector3d::Zero();  // subtree COM at touch
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();  // contact station at touch
  bool contact_moves = false;
  double w0 = 0;
  std::vector<ReducedBody> bodies;
  std::vector<Eigen::Vector3d> p0, a0;  // joint origins and axes at touch (world)
  std::vector<bool> joint_moves;        // joint rides on the released subtree
  std::vector<int> contact_inboard;     // joints inboard of the contact link
};

Eigen::Matrix3d rotAbout(const Eigen::Vector3d& a, double th) { return Eigen::AngleAxisd(th, a).toRotationMatrix(); }

ReducedModel reducedModel(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const std::vector<std::string>& role,
                          int rel, double t_rel, const Multibody& probe) {
  ReducedModel M;
  const size_t nj = robot.dof();
  auto no = [&](const std::string& w) { M.why = w; return M; };
  if (o.barrier) return no("a barrier (the robot would have to move into it)");
  if (robot.base.moving() && o.base_mode != BaseMode::Braked) return no("the base moves");
  if (!robot.base.reaction_wheels.empty()) return no("reaction wheels");
  for (size_t j = 0; j < nj; ++j) {
    if (role[j] == "passive" || role[j] == "compliant") return no("joint '" + robot.joints[j].name + "' is " + role[j]);
    const double qd = state.qdot[static_cast<Eigen::Index>(j)];
    if (qd != 0 && !(static_cast<int>(j) == rel && t_rel == 0)) return no("joint '" + robot.joints[j].name + "' moves at touch");
  }
  for (size_t j = 0; j < nj; ++j)
    if (robot.joints[j].type != JointType::Revolute) return no("a prismatic joint ('" + robot.joints[j].name + "')");
  M.rel = rel;
  M.p0.resize(nj);
  M.a0.resize(nj);
  M.joint_moves.assign(nj, false);
  for (size_t j = 0; j < nj; ++j) {
    const Joint& J = robot.joints[j];
    M.p0[j] = probe.pointInWorld(J.parent, J.origin.p);
    M.a0[j] = (probe.linkRotation(J.child) * (J.post.R.transpose() * J.axis)).normalized();
    M.joint_moves[j] = rel >= 0 && inSubtree(robot, rel, static_cast<int>(j)) && static_cast<int>(j) != rel;
  }
  if (rel >= 0) {
    M.O = M.p0[static_cast<size_t>(rel)];
    M.a = M.a0[static_cast<size_t>(rel)];
    M.damping = robot.joints[static_cast<size_t>(rel)].damping;
    M.w0 = state.qdot[rel];
  }
  Eigen::Matrix3d IO = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < nj; ++j) {
    const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(robot.joints[j].child))];
    ReducedBody b;
    b.m = L.mass;
    b.r0 = probe.pointInWorld(L.name, L.com);
    const Eigen::Matrix3d R = probe.linkRotation(L.name);
    b.I0 = R * L.inertia.matrix() * R.transpose();
    b.moving = rel >= 0 && inSubtree(robot, rel, static_cast<int>(j));
    for (size_t k = 0; k < nj; ++k)
      if (inSubtree(robot, static_cast<int>(k), static_cast<int>(j))) b.inboard.push_back(static_cast<int>(k));
    if (b.moving) {
      const Eigen::Vector3d d = b.r0 - M.O;
      IO += b.I0 + b.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
      M.m_sub += b.m;
      M.G0 += b.m * b.r0;
    }
    M.bodies.push_back(b);
  }
  if (M.m_sub > 0) M.G0 /= M.m_sub;
  M.I = M.a.dot(IO * M.a);
  if (rel >= 0 && !(M.I > 1e-12)) return no("no inertia about the released joint");
  M.c0 = probe.pointInWorld(o.link, o.point_link);
  const int cj = robot.jointOfChild(o.link);
  M.contact_moves = rel >= 0 && cj >= 0 && inSubtree(robot, rel, cj);
  for (size_t k = 0; k < nj; ++k)
    if (cj >= 0 && inSubtree(robot, static_cast<int>(k), cj)) M.contact_inboard.push_back(static_cast<int>(k));
  M.ok = true;
  return M;
}

struct ReducedState {
  double th = 0, w = 0, s = 0, v = 0;  // released angle change, rate; person travel (along -n0), speed
};

void runReduced(const RobotModel& robot, const RobotState& state, const ImpactOptions& o, const ReducedModel& M, double t_rel, double h,
                const Eigen::Vector3d& n0, ImpactResult& res, std::vector<double>& raw, std::vector<double>& dF, std::vector<double>& dDelta,
                std::vector<double>& peak_tau, std::vector<double>& excursion, long& steps, double& t_end) {
  const size_t nj = robot.dof();
  const Eigen::Vector3d g = robot.gravity;
  const double mh = o.human_mass;
  const double d_off = 0;  // the person starts touching the cover: h0 = c0 + thickness n0
  bool released = t_rel == 0;
  // geometry of the contact point and the subtree for an angle th
  auto contactPoint = [&](double th) -> Eigen::Vector3d {
    if (!M.contact_moves || th == 0) return M.c0;
    return M.O + rotAbout(M.a, th) * (M.c0 - M.O);
  };
  struct Eval {
    double d, dd, F, thdd, sdd, ddd;
    Eigen::Vector3d c, cdot;
  };
  auto eval = [&](const ReducedState& y, bool free) {
    Eval e{};
    e.c = contactPoint(y.th);
    e.cdot = (M.contact_moves && free) ? Eigen::Vector3d(y.w * M.a.cross(e.c - M.O)) : Eigen::Vector3d::Zero();
    // delta = thickness - (h - c) . n0 with the person at h = h0 - s n0, h0 = c0 + thickness n0
    e.d = d_off + y.s + (e.c - M.c0).dot(n0);
    e.dd = y.v + e.cdot.dot(n0);
    e.F = contactForce(o.law, e.d, e.dd);
    e.sdd = -e.F / mh;
    e.thdd = 0;
    if (free) {
      double tau = -M.damping * y.w;
      if (M.contact_moves) tau += M.a.dot((e.c - M.O).cross(Eigen::Vector3d(-e.F * n0)));
      if (g.squaredNorm() > 0) {
        const Eigen::Vector3d G = y.th == 0 ? M.G0 : Eigen::Vector3d(M.O + rotAbout(M.a, y.th) * (M.G0 - M.O));
        tau += M.a.dot((G - M.O).cross(Eigen::Vector3d(M.m_sub * g)));
      }
      e.thdd = tau / M.I;
    }
    Eigen::Vector3d cdd = Eigen::Vector3d::Zero();
    if (M.contact_moves && free) cdd = e.thdd * M.a.cross(e.c - M.O) + y.w * y.w * M.a.cross(M.a.cross(e.c - M.O));
    e.ddd = e.sdd + cdd.dot(n0);
    return e;
  };
  auto deriv = [&](const ReducedState& y, bool free) {
    Eval e = eval(y, free);
    return std::array<double, 4>{free ? y.w : 0.0, free ? e.thdd : 0.0, y.v, e.sdd};
  };
  // held and blocked joints: the torque about each joint's axis that keeps its outboard bodies on
  // their motion (momentum balance about the joint origin, gravity and the contact force external);
  // the released joint, once free, carries only its damping
  auto torques = [&](const ReducedState& y, const Eval& e, bool free, std::vector<double>& tau) {
    tau.assign(nj, 0.0);
    const Eigen::Matrix3d R = free && y.th != 0 ? rotAbout(M.a, y.th) : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d wv = (free ? y.w : 0.0) * M.a, av = (free ? e.thdd : 0.0) * M.a;
    std::vector<Eigen::Vector3d> r(M.bodies.size()), f(M.bodies.size()), mom(M.bodies.size());
    for (size_t b = 0; b < M.bodies.size(); ++b) {
      const ReducedBody& B = M.bodies[b];
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      Eigen::Matrix3d Iw = B.I0;
      r[b] = B.r0;
      Eigen::Vector3d hdot = Eigen::Vector3d::Zero();
      if (B.moving && free) {
        r[b] = M.O + R * (B.r0 - M.O);
        Iw = R * B.I0 * R.transpose();
        acc = av.cross(r[b] - M.O) + wv.cross(wv.cross(r[b] - M.O));
        hdot = Iw * av + wv.cross(Iw * wv);
      }
      f[b] = B.m * (acc - g);  // net force needed minus gravity's: what the joints and contact supply
      mom[b] = hdot;
    }
    const Eigen::Vector3d Fc = -e.F * n0;
    for (size_t j = 0; j < nj; ++j) {
      if (static_cast<int>(j) == M.rel && free) {
        tau[j] = M.damping * y.w;
        continue;
      }
      const Eigen::Vector3d pj = M.joint_moves[j] && free ? Eigen::Vector3d(M.O + R * (M.p0[j] - M.O)) : M.p0[j];
      const Eigen::Vector3d aj = M.joint_moves[j] && free ? Eigen::Vector3d(R * M.a0[j]) : M.a0[j];
      Eigen::Vector3d T = Eigen::Vector3d::Zero();
      for (size_t b = 0; b < M.bodies.size(); ++b) {
        const auto& in = M.bodies[b].inboard;
        if (std::find(in.begin(), in.end(), static_cast<int>(j)) == in.end()) continue;
        T += (r[b] - pj).cross(f[b]) + mom[b];
      }
      if (std::find(M.contact_inboard.begin(), M.contact_inboard.end(), static_cast<int>(j)) != M.contact_inboard.end())
        T -= (e.c - pj).cross(Fc);
      tau[j] = aj.dot(T);
    }
  };

  ReducedState y;
  y.v = o.human_speed;
  y.w = released ? M.w0 : 0.0;
  {
    Eval e0 = eval(y, released);
    if (!(e0.dd > 1e-12))
      throw AnalysisError("the contact point on '" + o.link + "' is not approaching the person (relative normal speed " + fmtNum(e0.dd) +
                          " m/s once the joints are held as their roles say)");
    res.approach_speed_m_per_s = e0.dd;
  }
  res.integrator = "DormandPrince45 (reduced: released joint + person)";
  res.accuracy = o.accuracy;
  std::vector<double> tau;
  const Eigen::VectorXd q0 = state.q;
  auto sample = [&](double t, const ReducedState& s, bool free) {
    if (!res.series.t.empty() && t == res.series.t.back()) return;
    Eval e = eval(s, free);
    raw.push_back(e.F > 0 ? e.F : unclippedLaw(o.law, e.d, e.dd));
    dF.push_back(lawRate(o.law, e.d, e.dd, e.ddd));
    dDelta.push_back(e.dd);
    torques(s, e, free, tau);
    std::vector<double> q(nj), qd(nj);
    for (size_t j = 0; j < nj; ++j) {
      q[j] = q0[static_cast<Eigen::Index>(j)];
      qd[j] = 0;
      if (static_cast<int>(j) == M.rel) {
        q[j] += s.th;  // the angle about the joint's own (world) axis
        qd[j] = free ? s.w : 0;
      }
      if (e.F > 0) {  // the impact's loads: while in contact (after separation gravity alone acts)
        peak_tau[j] = std::max(peak_tau[j], std::abs(tau[j]));
        excursion[j] = std::max(excursion[j], std::abs(q[j] - q0[static_cast<Eigen::Index>(j)]));
      }
    }
    res.series.t.push_back(t);
    res.series.force.push_back(e.F);
    res.series.compression.push_back(e.d);
    res.series.q.push_back(std::move(q));
    res.series.qdot.push_back(std::move(qd));
  };
  // Dormand-Prince 5(4), error per component scaled by (atol + rtol |y|)
  static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  static const double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  static const double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
  (void)c2; (void)c3; (void)c4; (void)c5;
  auto add = [](const ReducedState& y, double hh, std::initializer_list<std::pair<double, const std::array<double, 4>*>> ks) {
    std::array<double, 4> s{y.th, y.w, y.s, y.v};
    for (const auto& [c, k] : ks)
      for (int i = 0; i < 4; ++i) s[static_cast<size_t>(i)] += hh * c * (*k)[static_cast<size_t>(i)];
    return ReducedState{s[0], s[1], s[2], s[3]};
  };
  // scales: the contact's time scale makes the step; the tolerance is relative to the state's size
  const double len = std::max(o.cover_thickness, 1e-3), vel = std::max(o.human_speed, 1e-3);
  const std::array<double, 4> scale{len / std::max(1e-3, (M.c0 - M.O).norm()), vel / std::max(1e-3, (M.c0 - M.O).norm()), len, vel};
  double t = 0, hs = std::min(h, 1e-4);
  sample(0, y, released);
  SeparationWatch sep;
  sep.started = res.series.force.back() > 0;
  res.ended_by = "duration";
  while (t < o.duration - 1e-15) {
    const bool free = released;
    double limit = o.duration;
    if (!released && t_rel > 0) limit = std::min(limit, t_rel);
    double hh = std::min({hs, h, limit - t});
    for (;;) {
      auto k1 = deriv(y, free);
      auto k2 = deriv(add(y, hh, {{a21, &k1}}), free);
      auto k3 = deriv(add(y, hh, {{a31, &k1}, {a32, &k2}}), free);
      auto k4 = deriv(add(y, hh, {{a41, &k1}, {a42, &k2}, {a43, &k3}}), free);
      auto k5 = deriv(add(y, hh, {{a51, &k1}, {a52, &k2}, {a53, &k3}, {a54, &k4}}), free);
      auto k6 = deriv(add(y, hh, {{a61, &k1}, {a62, &k2}, {a63, &k3}, {a64, &k4}, {a65, &k5}}), free);
      ReducedState yn = add(y, hh, {{b1, &k1}, {b3, &k3}, {b4, &k4}, {b5, &k5}, {b6, &k6}});
      auto k7 = deriv(yn, free);
      double err = 0;
      const std::array<double, 4> yo{y.th, y.w, y.s, y.v}, ynv{yn.th, yn.w, yn.s, yn.v};
      for (size_t i = 0; i < 4; ++i) {
        const double ei = hh * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
        const double sc = o.accuracy * (scale[i] + std::max(std::abs(yo[i]), std::abs(ynv[i])));
        err = std::max(err, std::abs(ei) / sc);
      }
      if (!std::isfinite(err)) throw AnalysisError("the reduced impact integrator failed at t = " + fmtNum(t) + " s");
      if (err > 1 && hh < 1e-12)
        throw AnalysisError("the reduced impact integrator cannot meet accuracy " + fmtNum(o.accuracy) + " at t = " + fmtNum(t) +
                            " s (step below 1e-12 s): raise impact.accuracy or use impact.integrator = simbody");
      if (err <= 1) {
        t += hh;
        if (limit - t < 1e-13) t = limit;
        y = yn;
        ++steps;
        hs = hh * std::clamp(0.9 * std::pow(std::max(err, 1e-12), -0.2), 0.2, 5.0);
        break;
      }
      hh *= std::clamp(0.9 * std::pow(err, -0.25), 0.1, 0.9);
    }
    if (steps > kReducedStepBudget)
      throw AnalysisError("more than " + fmtNum(static_cast<double>(kReducedStepBudget)) + " integrator steps before t = " + fmtNum(t) + " s: shorten duration or raise max_step");
    if (!released && t_rel > 0 && t >= t_rel) {
      sample(t, y, false);  // the held state at t_rel
      released = true;
      y.w = 0;
    } else {
      sample(t, y, released);
    }
    if (sep.separated(res.series.force.back(), res.series.compression.back(), t, o.settle_time)) { res.ended_by = "separation"; break; }
  }
  t_end = t;
}

}  // namespace

ImpactResult analyseImpact(const RobotModel& robot, const RobotState& state, const ImpactOptions& o) {
  ImpactResult res;
  res.link = o.link;
  res.strategy = toString(o.strategy);
  res.law = toString(o.law.type);
  res.contact_distance_m = o.distance;
  res.cover_thickness_m = o.cover_thickness;
  res.force_limit_N = o.force_limit;
  res.force_limit_source = o.force_limit_source;
  res.contact_permitted = !o.contact_not_permitted;
  res.body_region = o.body_region;
  res.body_area = o.body_area;
  res.body_stiffness_N_per_m = o.body_stiffness;
  res.contact_area_cm2 = o.contact_area_cm2;
  res.pressure_limit_N_per_cm2 = o.pressure_limit;
  const size_t nj = robot.joints.size();

  // ---- roles of the joints (seed 000 sec. 3.2: released joint passive, distal blocked, proximal held)
  const int rel = o.strategy == ImpactStrategy::Rigid ? -1 : o.release_joint;
  double t_rel = -1;
  if (rel >= 0) {
    res.released_joint = robot.joints[static_cast<size_t>(rel)].name;
    t_rel = o.strategy == ImpactStrategy::Instant ? 0.0 : o.detection_delay + robot.joints[static_cast<size_t>(rel)].release_time;
  }
  res.release_time_s = t_rel;
  std::vector<std::string> role(nj);
  for (size_t j = 0; j < nj; ++j) {
    const Joint& J = robot.joints[j];
    if (rel >= 0 && static_cast<int>(j) == rel) role[j] = "released";
    else if (rel >= 0 && inSubtree(robot, rel, static_cast<int>(j))) role[j] = "blocked";
    else if (J.mode == JointMode::Passive) role[j] = "passive";
    else if (J.mode == JointMode::Compliant) role[j] = "compliant";
    else role[j] = "held";
  }

  // ---- geometry and effective mass at first touch (robot alone)
  Multibody probe(robot);
  probe.setState(state);
  const Eigen::Vector3d c0 = probe.pointInWorld(o.link, o.point_link);
  const Eigen::Vector3d n0 = o.normal_world ? *o.normal_world : Eigen::Vector3d((probe.linkRotation(o.link) * o.normal_link).normalized());
  const Eigen::Vector3d cdot0 = probe.pointVelocityInWorld(o.link, o.point_link);
  double fastest_rate = 0;  // 1/s, a lower bound of the fastest rate of the system (stiffness check)
  std::string fastest_why;
  // only for the time-scale estimate; the reported approach speed comes from the locked state below
  const double approach = std::max((o.barrier ? 0.0 : o.human_speed) + cdot0.dot(n0), 1e-6);
  {
    Eigen::MatrixXd M = probe.massMatrix();
    Eigen::MatrixXd J = probe.stationJacobian(o.link, o.point_link);
    std::vector<int> free_touch, free_after;
    for (size_t j = 0; j < nj; ++j) {
      int u = probe.jointU(static_cast<int>(j));
      bool mobile = role[j] == "passive" || role[j] == "compliant";
      if (mobile || (role[j] == "released" && t_rel == 0)) free_touch.push_back(u);
      if (mobile || role[j] == "released") free_after.push_back(u);
    }
    if (o.base_mode == BaseMode::Free)
      for (int u : probe.baseU()) { free_touch.push_back(u); free_after.push_back(u); }
    for (size_t k = 0; k < probe.coordinateNames().size(); ++k) {  // reaction wheels spin freely
      for (const auto& w : robot.base.reaction_wheels)
        if (probe.coordinateNames()[k] == w.name) { free_touch.push_back(static_cast<int>(k)); free_after.push_back(static_cast<int>(k)); }
    }
    // A free joint whose outboard links have no inertia about it makes the dynamics singular.
    probe.requireInertiaAboutFreeJoints(free_after, "free in this impact");
    // allowedVelocities applies a diff-drive base's no-slip constraint when the base is free
    res.effective_mass_at_touch_kg = effectiveMass(M, J, n0, probe.allowedVelocities(free_touch));
    res.effective_mass_after_release_kg = effectiveMass(M, J, n0, probe.allowedVelocities(free_after));
    // The motions that are velocity-servoed for the whole run (review of issue 14, finding 1): a driven
    // base and the held joints that move at touch. Their share of the contact point's velocity along
    // the normal is sustained whatever the contact force: when it closes the gap, nothing bounds the
    // force (a barrier, or a person who cannot give way) and no window of the run can show a bound.
    {
      const st::Vector& u = probe.impl().state.getU();
      Eigen::VectorXd ud = Eigen::VectorXd::Zero(u.size());
      if (robot.base.moving() && o.base_mode == BaseMode::Driven)
        for (int k : probe.baseU()) ud[k] = u[k];
      for (size_t j = 0; j < nj; ++j)
        if (role[j] == "held" && state.qdot[static_cast<Eigen::Index>(j)] != 0) {
          const int k = probe.jointU(static_cast<int>(j));
          ud[k] = u[k];
        }
      res.drive_approach_speed_m_per_s = n0.dot(J * ud);
      res.driven_into_contact = res.drive_approach_speed_m_per_s > 1e-9;
    }
    // Stiffness check (issue 15): each free joint's damper c and spring k act on at most the inverse
    // inertia (N (N^T M N)^-1 N^T)_uu of its mobility, so c (M^-1)_uu and sqrt(k (M^-1)_uu) are lower
    // bounds of the system's fastest rates; an explicit integrator needs more than duration * rate / 3
    // steps (its stability limit), which is checked against the step budget below.
    const Eigen::MatrixXd N = probe.allowedVelocities(free_after);
    if (N.cols() > 0) {
      const Eigen::MatrixXd Minv = N * (N.transpose() * M * N).ldlt().solve(N.transpose());
      for (size_t j = 0; j < nj; ++j) {
        const int u = probe.jointU(static_cast<int>(j));
        if (std::find(free_after.begin(), free_after.end(), u) == free_after.end()) continue;
        const Joint& J = robot.joints[j];
        const double inv = Minv(u, u);
        if (J.damping > 0 && J.damping * inv > fastest_rate)
          fastest_rate = J.damping * inv, fastest_why = "joint '" + J.name + "''s damping " + fmtNum(J.damping);
        if (role[j] == "compliant" && std::sqrt(J.stiffness * inv) > fastest_rate)
          fastest_rate = std::sqrt(J.stiffness * inv), fastest_why = "joint '" + J.name + "''s stiffness " + fmtNum(J.stiffness);
      }
    }
  }
  const double m_h = o.barrier ? std::numeric_limits<double>::infinity() : o.human_mass;
  // closed form: reduced mass mu = m * m_e / (m + m_e); an immovable robot gives mu = m
  auto reduced = [&](std::optional<double> me) {
    if (!me) return m_h;
    if (o.barrier) return *me;
    return m_h * *me / (m_h + *me);
  };
  const double mu_touch = reduced(res.effective_mass_at_touch_kg), mu_after = reduced(res.effective_mass_after_release_kg);
  if (std::isfinite(mu_touch)) res.reduced_mass_at_touch_kg = mu_touch;
  if (std::isfinite(mu_after)) res.reduced_mass_after_release_kg = mu_after;
  if (!std::isfinite(mu_after))
    throw AnalysisError("the robot cannot move along the contact normal and the barrier is fixed: nothing to simulate");

  // ---- largest step (= sample spacing) from the contact time scales
  double h = o.max_step;
  if (h <= 0) {
    double mu = std::min(mu_touch, mu_after);
    double tc;
    if (o.law.type == ContactLawType::KelvinVoigt) {
      tc = 2 * M_PI * std::sqrt(mu / o.law.stiffness);
      if (o.law.damping > 0) tc = std::min(tc, 2 * M_PI * mu / o.law.damping);
    } else {
      double n = o.law.exponent;
      double dmax = std::pow((n + 1) * mu * approach * approach / (2 * o.law.stiffness), 1 / (n + 1));
      tc = 3 * dmax / approach;
    }
    h = std::clamp(tc / 20, 1e-6, 1e-2);
  }
  res.max_step_s = h;
  // Half a period of the contact oscillation (the quasi-static window below): pi sqrt(mu / k) for the
  // linear law (undamped: shorter than the damped one, so more of the force counts as quasi-static);
  // for Hunt-Crossley the duration of a free Hertz-type impact, about 3 d_max / v.
  double half_period = 0;
  {
    const double mu = std::min(mu_touch, mu_after);
    if (o.law.type == ContactLawType::KelvinVoigt) {
      half_period = M_PI * std::sqrt(mu / o.law.stiffness);
    } else {
      const double n = o.law.exponent;
      const double dmax = std::pow((n + 1) * mu * approach * approach / (2 * o.law.stiffness), 1 / (n + 1));
      half_period = 3 * dmax / approach;
    }
  }
  if (o.law.type == ContactLawType::KelvinVoigt) {
    const double mu = std::min(mu_touch, mu_after);
    for (double r : {std::sqrt(o.law.stiffness / mu), o.law.damping / mu})
      if (r > fastest_rate) fastest_rate = r, fastest_why = "the cover's stiffness and damping";
  }

  std::vector<double> peak_tau(nj, 0.0), excursion(nj, 0.0);
  std::vector<double> raw;  // the contact law without the no-tension clip, to locate the end of contact
  std::vector<double> dF, dDelta;  // time derivatives of force and compression, for peak refinement
  long steps = 0;
  double t = 0;
  ReducedModel reduced_model;
  if (o.integrator != "simbody") reduced_model = reducedModel(robot, state, o, role, rel, t_rel, probe);
  if (o.integrator == "reduced" && !reduced_model.ok)
    throw InputError(o.source_file, "/impact/integrator", "\"reduced\" needs at most the released joint free and a person: not with " + reduced_model.why);
  {
    const long budget = reduced_model.ok ? kReducedStepBudget : kSimbodyStepBudget;
    const double need = o.duration * fastest_rate / 3;  // an explicit method's stability limit |h lambda| < ~3
    if (need > static_cast<double>(budget))
      throw AnalysisError("the hit is too stiff to simulate: " + fastest_why + " gives time constants of " + fmtNum(1 / fastest_rate) +
                          " s, so the " + fmtNum(o.duration) + " s run needs more than " + fmtNum(std::ceil(need)) +
                          " integrator steps (budget " + fmtNum(static_cast<double>(budget)) + "); lower it, or model the joint as held");
  }
  if (reduced_model.ok) {
    runReduced(robot, state, o, reduced_model, t_rel, h, n0, res, raw, dF, dDelta, peak_tau, excursion, steps, t);
    res.steps = steps;
    res.end_time_s = t;
  } else {

  // ---- the simulation system: robot + person + contact + joint springs
  ContactGeometry geo;
  geo.station = toSim(o.point_link);
  geo.n0 = toSim(n0);
  geo.h0 = toSim(Eigen::Vector3d(c0 + o.cover_thickness * n0));
  geo.c0 = toSim(c0);
  geo.thickness = o.cover_thickness;
  geo.barrier = o.barrier;
  const bool sim_noslip = probe.baseHasNoSlip();
  Multibody sim(robot, [&](MultibodyImpl& m) {
    for (size_t j = 0; j < nj; ++j) {
      const Joint& J = robot.joints[j];
      if (role[j] == "compliant")
        st::Force::MobilityLinearSpring(m.forces, m.joints[j], st::MobilizerUIndex(0), J.stiffness, state.q[static_cast<Eigen::Index>(j)]);
      if (J.damping > 0 && (role[j] == "compliant" || role[j] == "passive" || role[j] == "released"))
        st::Force::MobilityLinearDamper(m.forces, m.joints[j], st::MobilizerUIndex(0), J.damping);
    }
    // a free diff-drive base rolls on its wheels: forward and in yaw, never along its axle
    if (o.base_mode == BaseMode::Free && sim_noslip) m.addBaseNoSlipConstraint();
    geo.link = m.body(o.link);
    if (!o.barrier) {
      st::Body::Rigid body(st::MassProperties(o.human_mass, st::Vec3(0), st::Inertia(0)));
      st::Transform X_GF(st::Rotation(st::UnitVec3(toSim(Eigen::Vector3d(-n0))), st::XAxis), geo.h0);
      geo.human = st::MobilizedBody::Slider(m.matter.updGround(), X_GF, body, st::Transform());
    }
    st::Force::Custom(m.forces, new ContactForceImpl(geo, o.law, toSim(Eigen::Vector3d(o.human_mass * robot.gravity))));
    if (o.gravity_compensation && robot.gravity.norm() > 0) {
      std::vector<int> us;
      for (size_t j = 0; j < nj; ++j)
        if (role[j] == "compliant") us.push_back(probe.jointU(static_cast<int>(j)));
      if (!us.empty()) st::Force::Custom(m.forces, new GravityCompensationImpl(m.matter, toSim(robot.gravity), us));
    }
  });
  MultibodyImpl& m = sim.impl();
  sim.setState(state);
  st::State& s0 = m.state;
  if (!o.barrier) {
    geo.human.setOneQ(s0, 0, 0.0);
    geo.human.setOneU(s0, 0, o.human_speed);
  }
  for (size_t j = 0; j < nj; ++j) {
    bool lock = role[j] == "held" || role[j] == "blocked" || (role[j] == "released" && t_rel > 0);
    if (!lock) continue;
    // Held joints (and the released one until its clutch opens) are servoed: at velocity level
    // when the scenario gives them a rate. Blocked joints are braked: their rate stops at touch.
    const double qd = state.qdot[static_cast<Eigen::Index>(j)];
    bool moving = (role[j] == "held" || role[j] == "released") && qd != 0;
    if (role[j] == "blocked" && qd != 0)
      res.warnings.push_back("joint '" + robot.joints[j].name + "' is blocked at touch: its rate " + fmtNum(qd) + " is stopped");
    m.joints[j].lock(s0, moving ? st::Motion::Velocity : st::Motion::Position);
  }
  if (robot.base.moving()) {
    if (o.base_mode == BaseMode::Braked) m.baseBody.lock(s0, st::Motion::Position);
    else if (o.base_mode == BaseMode::Driven) m.baseBody.lock(s0, st::Motion::Velocity);
  }
  m.system.realize(s0, st::Stage::Acceleration);
  {
    double d0, dd0;
    geo.eval(s0, d0, dd0);  // the approach speed the simulation starts with (after the locks)
    if (!(dd0 > 1e-12))
      throw AnalysisError("the contact point on '" + o.link + "' is not approaching the " + (o.barrier ? "barrier" : "person") +
                          " (relative normal speed " + fmtNum(dd0) + " m/s once the joints are held as their roles say)");
    res.approach_speed_m_per_s = dd0;
  }

  // ---- integrate; a sample at every internal step of the integrator (at most h apart) and at the
  // release instant, which is a scheduled event so that no step crosses it
  st::RungeKuttaMersonIntegrator integ(m.system);
  integ.setAccuracy(o.accuracy);
  integ.setMaximumStepSize(h);
  integ.setReturnEveryInternalStep(true);
  integ.initialize(s0);
  res.integrator = "RungeKuttaMerson";
  res.accuracy = o.accuracy;

  st::Vector mf;
  st::State scratch;
  bool released = t_rel == 0;  // instant: never locked
  auto sample = [&](const st::State& sIn) {
    if (!res.series.t.empty() && sIn.getTime() == res.series.t.back()) return;  // one row per instant
    const st::State* sp = &sIn;
    if (sIn.getSystemStage() < st::Stage::Acceleration) {  // motion forces need accelerations
      scratch = sIn;
      m.system.realize(scratch, st::Stage::Acceleration);
      sp = &scratch;
    }
    const st::State& s = *sp;
    double d, dd;
    geo.eval(s, d, dd);
    double F = contactForce(o.law, d, dd);
    raw.push_back(F > 0 ? F : unclippedLaw(o.law, d, dd));
    dF.push_back(lawRate(o.law, d, dd, geo.deltaDdot(s)));
    dDelta.push_back(dd);
    m.matter.findMotionForces(s, mf);
    std::vector<double> q(nj), qd(nj);
    for (size_t j = 0; j < nj; ++j) {
      q[j] = m.joints[j].getOneQ(s, 0);
      qd[j] = m.joints[j].getOneU(s, 0);
      const Joint& J = robot.joints[j];
      double tau = 0;
      if (m.joints[j].isLocked(s)) tau = mf[m.joints[j].getFirstUIndex(s)];
      else if (role[j] == "compliant") tau = J.stiffness * (q[j] - state.q[static_cast<Eigen::Index>(j)]) + J.damping * qd[j];
      else tau = J.damping * qd[j];
      if (F > 0) {  // the impact's loads: while in contact (after separation gravity alone acts)
        peak_tau[j] = std::max(peak_tau[j], std::abs(tau));
        excursion[j] = std::max(excursion[j], std::abs(q[j] - state.q[static_cast<Eigen::Index>(j)]));
      }
    }
    res.series.t.push_back(s.getTime());
    res.series.force.push_back(F);
    res.series.compression.push_back(d);
    res.series.q.push_back(std::move(q));
    res.series.qdot.push_back(std::move(qd));
  };
  sample(integ.getState());
  SeparationWatch sep;
  sep.started = res.series.force.back() > 0;
  res.ended_by = "duration";
  try {
  while (t < o.duration - 1e-15) {
    const bool release_pending = !released && t_rel > 0;
    st::Integrator::SuccessfulStepStatus status =
        release_pending ? integ.stepTo(o.duration, t_rel) : integ.stepTo(o.duration);
    if (status == st::Integrator::EndOfSimulation) break;
    t = integ.getTime();
    if (steps + integ.getNumStepsTaken() > kSimbodyStepBudget)
      throw AnalysisError("more than " + fmtNum(static_cast<double>(kSimbodyStepBudget)) + " integrator steps before t = " + fmtNum(t) +
                          " s (a stiff or fast system): shorten duration or raise max_step");
    if (release_pending && status == st::Integrator::ReachedScheduledEvent) {
      sample(integ.getState());  // the held state at t_rel: the force and the held torques peak here
      st::State s = integ.getState();
      steps += integ.getNumStepsTaken();
      m.joints[static_cast<size_t>(rel)].unlock(s);  // the clutch opens: joint i goes passive
      integ.initialize(s);
      released = true;
    } else {
      sample(integ.getState());
    }
    if (sep.separated(res.series.force.back(), res.series.compression.back(), t, o.settle_time)) { res.ended_by = "separation"; break; }
  }
  } catch (const AnalysisError&) {
    throw;
  } catch (const std::exception& e) {
    throw AnalysisError("the integrator failed at t = " + fmtNum(integ.getTime()) + " s (check for extreme masses, speeds or " +
                        "stiffnesses, or a link without inertia about a free joint): " + e.what());
  }
  steps += integ.getNumStepsTaken();
  res.steps = steps;
  res.end_time_s = t;
  }  // the Simbody path

  // ---- summary from the samples
  const auto& T = res.series.t;
  const auto& Fv = res.series.force;
  const double t_kink = t_rel > 0 ? t_rel : -1;  // the clutch opening is a kink; instant release has none
  auto [tpk, fpk] = refinedMaximum(T, Fv, dF, t_kink);
  res.peak_force_N = fpk;
  res.time_of_peak_s = tpk;
  // the first transient peak (seed 001's "impulse force"): the first local maximum after touch
  const size_t k_first = firstLocalMaximum(Fv);
  std::tie(res.time_of_first_peak_s, res.first_peak_N) = refinedMaximumAt(T, Fv, dF, t_kink, k_first);
  // With Kelvin-Voigt damping the force jumps to c v at touch; when c^2 > k mu it falls from there
  // (dF/dt(0) = v (k - c^2 / mu) < 0), so the first local maximum is that jump, not an inertial peak
  res.first_peak_at_touch = k_first == 0 && Fv.size() > 1 && Fv[0] > 0;
  res.in_contact_at_end = !Fv.empty() && Fv.back() > 0;
  // a run cut by `duration` while the force still rises bounds nothing: its peak is the window's end
  res.force_rising_at_end = res.ended_by == "duration" && !Fv.empty() && Fv.back() > 0 && dF.back() > 0;
  res.peak_at_end_of_window = res.force_rising_at_end && static_cast<size_t>(std::max_element(Fv.begin(), Fv.end()) - Fv.begin()) + 1 == Fv.size();
  res.max_compression_m = std::max(0.0, refinedMaximum(T, res.series.compression, dDelta, t_kink).second);
  res.bottomed_out = res.max_compression_m >= o.cover_thickness;
  for (size_t k = 1; k < T.size(); ++k) {
    double dt = T[k] - T[k - 1], f0 = Fv[k - 1], f1 = Fv[k];
    res.impulse_Ns += 0.5 * (f0 + f1) * dt;
    // Time above a level, with the crossing found by linear interpolation. For the contact itself
    // the unclipped law value (continuous through the loss of contact) locates the crossing; the
    // clipped force would put it at the next sample.
    auto timeAbove = [&](double a, double b, double lim) {
      if (a > lim && b > lim) return dt;
      if (a <= lim && b <= lim) return 0.0;
      return dt * (std::max(a, b) - lim) / std::abs(b - a);
    };
    res.contact_duration_s += timeAbove(raw[k - 1], raw[k], 0.0);
    if (!o.contact_not_permitted) res.time_above_limit_s += timeAbove(f0, f1, o.force_limit);
  }
  res.mean_force_N = res.contact_duration_s > 0 ? res.impulse_Ns / res.contact_duration_s : 0.0;
  // the approach energy, with the joints as at touch and after the release (named by their masses)
  const double v_app = res.approach_speed_m_per_s;
  if (res.reduced_mass_at_touch_kg) res.energy_at_touch_J = 0.5 * *res.reduced_mass_at_touch_kg * v_app * v_app;
  if (res.reduced_mass_after_release_kg) res.energy_after_release_J = 0.5 * *res.reduced_mass_after_release_kg * v_app * v_app;
  // the verdict: a person is hit and pushed away (transient contact: the largest force against the
  // limit); a barrier clamps (ISO/TS 15066 quasi-static contact: with a named body region the first
  // peak against its transient limit and the force after that transient against F_QS)
  res.contact_type = o.barrier ? "quasi-static" : "transient";
  if (o.barrier) {
    // The transient window: from the first peak to the first local minimum after it or half a contact
    // period later (pi sqrt(mu / k)), whichever comes first. Everything after it is quasi-static: the
    // largest force there (at the window's end, interpolated, or any later maximum) is held to F_QS;
    // 0 when the contact was over within the window.
    double t_qs = res.time_of_first_peak_s + half_period;
    for (size_t k = k_first + 1; k + 1 < Fv.size(); ++k)
      if (Fv[k] <= Fv[k - 1] && Fv[k] < Fv[k + 1]) {
        t_qs = std::min(t_qs, T[k]);
        break;
      }
    res.quasi_static_from_s = t_qs;
    double fqs = 0;
    size_t kb = static_cast<size_t>(std::lower_bound(T.begin(), T.end(), t_qs) - T.begin());
    if (kb < T.size()) {
      if (kb > 0 && T[kb] > t_qs) {  // the force at t_qs, inside the step [kb - 1, kb]
        const size_t a = kb - 1;
        const double hh = T[kb] - T[a], x = (t_qs - T[a]) / hh;
        double f = (1 - x) * Fv[a] + x * Fv[kb];
        if (Fv[a] > 0 && Fv[kb] > 0 && !(t_kink >= T[a] && t_kink <= T[kb])) {  // cubic Hermite with the sampled rates
          const double x2 = x * x, x3 = x2 * x;
          f = (2 * x3 - 3 * x2 + 1) * Fv[a] + (x3 - 2 * x2 + x) * hh * dF[a] + (-2 * x3 + 3 * x2) * Fv[kb] + (x3 - x2) * hh * dF[kb];
        }
        fqs = std::max(0.0, f);
      }
      const size_t k_qs = static_cast<size_t>(std::max_element(Fv.begin() + static_cast<std::ptrdiff_t>(kb), Fv.end()) - Fv.begin());
      fqs = std::max(fqs, Fv[k_qs]);
      if (k_qs > kb) fqs = std::max(fqs, refinedMaximumAt(T, Fv, dF, t_kink, k_qs).second);
    }
    res.quasi_static_force_N = fqs;
  }
  if (o.barrier && o.quasi_static_only) {
    res.quasi_static_limit_N = o.quasi_static_limit;
    res.pass = res.peak_force_N <= o.quasi_static_limit;
    res.verdict_basis = "quasi-static contact (barrier) of a body region with no transient contact permitted, ISO/TS 15066: the whole "
                        "contact, its first peak included, held to F_QS (peak_force_N <= quasi_static_limit_N)";
  } else if (o.barrier && o.quasi_static_limit > 0) {
    res.quasi_static_limit_N = o.quasi_static_limit;
    res.pass = res.first_peak_N <= o.force_limit && *res.quasi_static_force_N <= o.quasi_static_limit;
    res.verdict_basis = "quasi-static contact (barrier), ISO/TS 15066: first_peak_N <= force_limit_N (transient) and quasi_static_force_N <= quasi_static_limit_N";
  } else {
    res.pass = !o.contact_not_permitted && res.peak_force_N <= o.force_limit;
    res.verdict_basis = o.contact_not_permitted ? "no transient contact permitted for the body region"
                                                : "peak_force_N <= force_limit_N (the largest force of the run)";
  }
  const std::string other = o.barrier ? "the barrier" : "the person";
  if (res.driven_into_contact) {
    // the drive keeps closing the gap: the contact force has no upper bound, whatever this window shows
    res.pass = false;
    res.verdict_basis = "unbounded: a drive (driven base or moving held joint) pushes the contact point on into " + other +
                        " at " + fmtNum(res.drive_approach_speed_m_per_s) + " m/s; the force grows without bound (" + res.verdict_basis + ")";
    res.warnings.push_back(std::string("a drive (") + (o.base_mode == BaseMode::Driven ? "the driven base" : "a held joint's set rate") +
                           ") keeps moving the contact point toward " + other + " at " + fmtNum(res.drive_approach_speed_m_per_s) +
                           " m/s whatever the force (driven_into_contact): the contact force has no upper bound" +
                           (o.barrier ? "" : " once the person cannot give way (clamping)") +
                           "; peak_force_N, mean_force_N and quasi_static_force_N depend on impact.duration and bound nothing; verdict fail");
  }
  if (res.force_rising_at_end) {
    res.pass = false;
    res.warnings.push_back("the run ended at duration = " + fmtNum(o.duration) + " s with the contact force still rising (" + fmtNum(Fv.back()) +
                           " N): the force is not bounded by this window" + (res.peak_at_end_of_window ? " (peak_force_N is its end value)" : "") +
                           "; verdict fail (lengthen impact.duration; a base driven into a barrier pushes on without end)");
  } else if (res.ended_by == "duration" && res.in_contact_at_end) {
    res.pass = false;
    res.warnings.push_back("the run ended at duration = " + fmtNum(o.duration) + " s still in contact (" + fmtNum(Fv.back()) +
                           " N, falling; in_contact_at_end): the force after the window is unknown, and peak_force_N and mean_force_N cover "
                           "this window only; verdict fail (lengthen impact.duration)");
  } else if (res.ended_by == "duration") {
    res.warnings.push_back("the run ended at duration = " + fmtNum(o.duration) + " s out of contact but less than settle_time = " +
                           fmtNum(o.settle_time) + " s after the contact was lost: a later contact is not covered");
  }
  if (res.bottomed_out) {
    // Past its thickness the cover no longer acts: the link itself hits and the force law is void.
    res.pass = false;
    res.warnings.push_back("the cover bottomed out (compression " + fmtNum(res.max_compression_m) + " m >= thickness " +
                           fmtNum(o.cover_thickness) + " m): the contact law no longer holds; verdict fail");
  }
  if (o.contact_area_cm2 > 0) {
    res.peak_pressure_N_per_cm2 = res.peak_force_N / o.contact_area_cm2;  // uniform over the contact area
    if (o.pressure_limit > 0 && res.peak_pressure_N_per_cm2 > o.pressure_limit) res.pass = false;
  }
  for (size_t j = 0; j < nj; ++j)
    res.joints.push_back({robot.joints[j].name, role[j], robot.joints[j].type == JointType::Revolute, peak_tau[j], excursion[j]});
  // The contact is a material point of the link against a plane moving along the world-fixed normal
  // (the small-rotation reading of seed 000 eq. 4-5); say so when a joint swung far during contact.
  for (const auto& jt : res.joints)
    if (jt.revolute && jt.max_excursion > 0.35)
      res.warnings.push_back("joint '" + jt.name + "' turned " + fmtNum(std::round(jt.max_excursion * 180 / M_PI)) +
                             " deg while in contact: the contact model (fixed contact point, world-fixed normal) assumes small rotations");
  for (double x : Fv)
    if (!std::isfinite(x)) throw AnalysisError("non-finite contact force in the simulation");
  return res;
}

// ---------------------------------------------------------------- writers

const char* const kArmDoesNotYield = "held: the arm does not yield";

OJson impactToJson(const ImpactResult& r) {
  OJson j;
  j["link"] = r.link;
  if (r.contact_distance_m >= 0) j["contact_distance_m"] = r.contact_distance_m;
  j["strategy"] = r.strategy;
  j["released_joint"] = r.released_joint.empty() ? OJson(nullptr) : OJson(r.released_joint);
  j["release_time_s"] = r.release_time_s >= 0 ? OJson(r.release_time_s) : OJson(nullptr);
  j["contact_law"] = r.law;
  j["first_peak_N"] = r.first_peak_N;
  j["time_of_first_peak_s"] = r.time_of_first_peak_s;
  j["peak_force_N"] = r.peak_force_N;
  j["time_of_peak_s"] = r.time_of_peak_s;
  j["peak_at_end_of_window"] = r.peak_at_end_of_window;
  j["force_rising_at_end"] = r.force_rising_at_end;
  j["first_peak_at_touch"] = r.first_peak_at_touch;
  j["in_contact_at_end"] = r.in_contact_at_end;
  j["driven_into_contact"] = r.driven_into_contact;
  j["drive_approach_speed_m_per_s"] = r.drive_approach_speed_m_per_s;
  j["mean_force_N"] = r.mean_force_N;
  j["impulse_Ns"] = r.impulse_Ns;
  j["contact_duration_s"] = r.contact_duration_s;
  j["max_compression_m"] = r.max_compression_m;
  j["cover_thickness_m"] = r.cover_thickness_m;
  j["bottomed_out"] = r.bottomed_out;
  if (!r.body_region.empty()) {
    j["body_region"] = r.body_region;
    j["body_stiffness_N_per_m"] = r.body_stiffness_N_per_m;
  }
  j["force_limit_N"] = r.contact_permitted ? OJson(r.force_limit_N) : OJson(nullptr);
  j["force_limit_source"] = r.force_limit_source;
  if (r.contact_area_cm2 > 0) {
    j["contact_area_cm2"] = r.contact_area_cm2;
    j["body_area"] = r.body_area;
    j["peak_pressure_N_per_cm2"] = r.peak_pressure_N_per_cm2;
    j["pressure_limit_N_per_cm2"] = r.pressure_limit_N_per_cm2 > 0 ? OJson(r.pressure_limit_N_per_cm2) : OJson(nullptr);
  }
  j["contact_type"] = r.contact_type;
  if (r.quasi_static_force_N) {
    j["quasi_static_force_N"] = *r.quasi_static_force_N;
    j["quasi_static_from_s"] = r.quasi_static_from_s;
    j["quasi_static_limit_N"] = r.quasi_static_limit_N > 0 ? OJson(r.quasi_static_limit_N) : OJson(nullptr);
  }
  j["time_above_limit_s"] = r.time_above_limit_s;
  j["verdict"] = r.pass ? "pass" : "fail";
  j["verdict_basis"] = r.verdict_basis;
  j["approach_speed_m_per_s"] = r.approach_speed_m_per_s;
  auto mass = [](const std::optional<double>& x) { return x ? OJson(*x) : OJson(kArmDoesNotYield); };
  j["effective_mass_at_touch_kg"] = mass(r.effective_mass_at_touch_kg);
  j["reduced_mass_at_touch_kg"] = mass(r.reduced_mass_at_touch_kg);
  j["energy_at_touch_J"] = mass(r.energy_at_touch_J);
  j["effective_mass_after_release_kg"] = mass(r.effective_mass_after_release_kg);
  j["reduced_mass_after_release_kg"] = mass(r.reduced_mass_after_release_kg);
  j["energy_after_release_J"] = mass(r.energy_after_release_J);
  OJson joints = OJson::array();
  for (const auto& jt : r.joints)
    joints.push_back(OJson{{"name", jt.name}, {"role", jt.role}, {jt.revolute ? "peak_torque_Nm" : "peak_force_N", jt.peak_torque},
                           {jt.revolute ? "max_excursion_rad" : "max_excursion_m", jt.max_excursion}});
  j["joints"] = joints;
  j["integrator"] = OJson{{"method", r.integrator}, {"accuracy", r.accuracy}, {"max_step_s", r.max_step_s},
                          {"steps", r.steps}, {"end_time_s", r.end_time_s}, {"ended_by", r.ended_by}};
  j["warnings"] = r.warnings;
  return j;
}

std::vector<std::string> impactCsvHeader(const ImpactResult& r) {
  std::vector<std::string> h = {"link", "contact_distance_m", "strategy", "released_joint", "release_time_s", "first_peak_N",
                                "time_of_first_peak_s", "peak_force_N", "time_of_peak_s", "peak_at_end_of_window", "force_rising_at_end",
                                "first_peak_at_touch", "in_contact_at_end", "driven_into_contact", "mean_force_N", "impulse_Ns", "contact_duration_s", "max_compression_m", "cover_thickness_m", "bottomed_out",
                                "force_limit_N", "contact_type", "quasi_static_force_N", "quasi_static_limit_N", "time_above_limit_s", "verdict",
                                "approach_speed_m_per_s", "effective_mass_at_touch_kg", "reduced_mass_at_touch_kg", "energy_at_touch_J",
                                "effective_mass_after_release_kg", "reduced_mass_after_release_kg", "energy_after_release_J"};
  for (const auto& jt : r.joints) h.push_back("peak_torque_" + jt.name + (jt.revolute ? "_Nm" : "_N"));
  return h;
}

std::vector<Table::Cell> impactCsvRow(const ImpactResult& r) {
  std::vector<Table::Cell> c;
  auto flag = [](bool b) { return Table::Cell(b ? "true" : "false"); };
  auto mass = [](const std::optional<double>& x) { return x ? Table::Cell(*x) : Table::Cell(kArmDoesNotYield); };
  c.emplace_back(r.link);
  c.emplace_back(r.contact_distance_m >= 0 ? Table::Cell(r.contact_distance_m) : Table::Cell(""));
  c.emplace_back(r.strategy);
  c.emplace_back(r.released_joint);
  c.emplace_back(r.release_time_s >= 0 ? Table::Cell(r.release_time_s) : Table::Cell(""));
  for (double x : {r.first_peak_N, r.time_of_first_peak_s, r.peak_force_N, r.time_of_peak_s}) c.emplace_back(x);
  c.push_back(flag(r.peak_at_end_of_window));
  c.push_back(flag(r.force_rising_at_end));
  c.push_back(flag(r.first_peak_at_touch));
  c.push_back(flag(r.in_contact_at_end));
  c.push_back(flag(r.driven_into_contact));
  for (double x : {r.mean_force_N, r.impulse_Ns, r.contact_duration_s, r.max_compression_m, r.cover_thickness_m}) c.emplace_back(x);
  c.push_back(flag(r.bottomed_out));
  c.emplace_back(r.contact_permitted ? Table::Cell(r.force_limit_N) : Table::Cell(""));
  c.emplace_back(r.contact_type);
  c.emplace_back(r.quasi_static_force_N ? Table::Cell(*r.quasi_static_force_N) : Table::Cell(""));
  c.emplace_back(r.quasi_static_limit_N > 0 ? Table::Cell(r.quasi_static_limit_N) : Table::Cell(""));
  c.emplace_back(r.time_above_limit_s);
  c.emplace_back(r.pass ? "pass" : "fail");
  c.emplace_back(r.approach_speed_m_per_s);
  for (const auto* x : {&r.effective_mass_at_touch_kg, &r.reduced_mass_at_touch_kg, &r.energy_at_touch_J, &r.effective_mass_after_release_kg,
                        &r.reduced_mass_after_release_kg, &r.energy_after_release_J})
    c.push_back(mass(*x));
  for (const auto& jt : r.joints) c.emplace_back(jt.peak_torque);
  return c;
}

std::string impactSeriesCsv(const RobotModel& robot, const ImpactResult& r) {
  Table t;
  t.header = {"t_s", "force_N", "compression_m"};
  for (const auto& J : robot.joints) t.header.push_back("q_" + J.name + (J.type == JointType::Revolute ? "_rad" : "_m"));
  for (const auto& J : robot.joints) t.header.push_back("qdot_" + J.name + (J.type == JointType::Revolute ? "_rad_per_s" : "_m_per_s"));
  for (size_t k = 0; k < r.series.t.size(); ++k) {
    std::vector<Table::Cell> row{r.series.t[k], r.series.force[k], r.series.compression[k]};
    for (double q : r.series.q[k]) row.emplace_back(q);
    for (double q : r.series.qdot[k]) row.emplace_back(q);
    t.rows.push_back(std::move(row));
  }
  return toCsvText(t);
}

std::string impactPlotSvg(const ImpactResult& r) {
  // A self-contained SVG: force over time, the limit as a dashed red line, labelled axes.
  const double W = 720, H = 420, L = 70, R = 20, Tm = 40, B = 55;
  const auto& t = r.series.t;
  const auto& f = r.series.force;
  double tmax = t.empty() ? 1 : std::max(t.back(), 1e-6);
  const bool limit_line = r.contact_permitted;
  double fmax = std::max(r.peak_force_N, limit_line ? r.force_limit_N : 0.0) * 1.1;
  if (fmax <= 0) fmax = 1;
  auto X = [&](double x) { return L + (W - L - R) * x / tmax; };
  auto Y = [&](double y) { return H - B - (H - Tm - B) * y / fmax; };
  auto num = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.4g", v); return std::string(b); };
  auto fix = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%.2f", v); return std::string(b); };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"720\" height=\"420\" viewBox=\"0 0 720 420\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<rect width=\"720\" height=\"420\" fill=\"white\"/>\n";
  s += "<text x=\"360\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Contact force on " + r.link + " (" + r.strategy +
       ", peak " + num(r.peak_force_N) + " N at " + num(r.time_of_peak_s) + " s)</text>\n";
  // axes and ticks
  s += "<line x1=\"" + fix(L) + "\" y1=\"" + fix(H - B) + "\" x2=\"" + fix(W - R) + "\" y2=\"" + fix(H - B) + "\" stroke=\"black\"/>\n";
  s += "<line x1=\"" + fix(L) + "\" y1=\"" + fix(Tm) + "\" x2=\"" + fix(L) + "\" y2=\"" + fix(H - B) + "\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    double tv = tmax * i / 5, fv = fmax * i / 5;
    s += "<text x=\"" + fix(X(tv)) + "\" y=\"" + fix(H - B + 18) + "\" text-anchor=\"middle\">" + num(tv) + "</text>\n";
    s += "<text x=\"" + fix(L - 6) + "\" y=\"" + fix(Y(fv) + 4) + "\" text-anchor=\"end\">" + num(fv) + "</text>\n";
    s += "<line x1=\"" + fix(L) + "\" y1=\"" + fix(Y(fv)) + "\" x2=\"" + fix(W - R) + "\" y2=\"" + fix(Y(fv)) + "\" stroke=\"#ddd\"/>\n";
  }
  s += "<text x=\"" + fix((L + W - R) / 2) + "\" y=\"" + fix(H - 12) + "\" text-anchor=\"middle\">time t (s)</text>\n";
  s += "<text x=\"18\" y=\"" + fix((Tm + H - B) / 2) + "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " + fix((Tm + H - B) / 2) + ")\">contact force F (N)</text>\n";
  if (limit_line) s += "<line x1=\"" + fix(L) + "\" y1=\"" + fix(Y(r.force_limit_N)) + "\" x2=\"" + fix(W - R) + "\" y2=\"" + fix(Y(r.force_limit_N)) +
       "\" stroke=\"red\" stroke-dasharray=\"6 4\"/>\n";
  if (limit_line) s += "<text x=\"" + fix(W - R - 4) + "\" y=\"" + fix(Y(r.force_limit_N) - 5) + "\" text-anchor=\"end\" fill=\"red\">limit " +
       num(r.force_limit_N) + " N (" + r.force_limit_source + ")</text>\n";
  s += "<polyline fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"1.5\" points=\"";
  size_t stride = std::max<size_t>(1, t.size() / 2000);
  for (size_t k = 0; k < t.size(); k += stride) s += fix(X(t[k])) + "," + fix(Y(f[k])) + " ";
  s += "\"/>\n</svg>\n";
  return s;
}

}  // namespace hstool
