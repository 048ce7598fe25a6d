// Issue 22: the Simbody-free kinematics (hstool/model/kinematics.hpp) cross-checked against two
// independent implementations: the Simbody system of hstool::Multibody (every function, every shipped
// robot, random states) and Orocos KDL 1.5 (ChainJntToJacSolver, ChainDynParam::JntToMass; test-only)
// on the UR3e. Relative differences are ||a - b|| / ||b|| (Frobenius), at 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "analyses/impact/impact_internal.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"
#include "hstool/model/kinematics.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

std::string src(const std::string& rel) { return std::string(HSTOOL_SOURCE_DIR) + "/" + rel; }

double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}
// absolute floor for quantities that are zero (a velocity at rest, a Jacobian column of a joint
// outboard of the point): 1e-12 of the unit (m, m/s, kg m^2)
bool close(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a - b).norm() <= 1e-12 * std::max(b.norm(), 1.0);
}

RobotState randomState(const RobotModel& r, std::mt19937& rng) {
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), rate(-2, 2), pos(-3, 3);
  RobotState s;
  s.q.resize(static_cast<Eigen::Index>(r.dof()));
  s.qdot.resize(s.q.size());
  for (Eigen::Index i = 0; i < s.q.size(); ++i) {
    const auto& J = r.joints[static_cast<size_t>(i)];
    s.q[i] = J.type == JointType::Revolute ? ang(rng) : 0.2 * pos(rng);
    s.qdot[i] = rate(rng);
  }
  if (r.base.moving()) {
    s.base_x = pos(rng), s.base_y = pos(rng), s.base_yaw = ang(rng);
    s.base_vx = rate(rng), s.base_vy = rate(rng), s.base_wz = rate(rng);
    if (r.base.type == BaseType::Slider) s.base_y = s.base_yaw = s.base_vy = s.base_wz = 0;
  }
  return s;
}

/// The arm columns (rows) of a Simbody matrix over the system mobilities.
Eigen::MatrixXd armCols(const Multibody& mb, const Eigen::MatrixXd& A) {
  Eigen::MatrixXd out(A.rows(), static_cast<Eigen::Index>(mb.model().dof()));
  for (Eigen::Index j = 0; j < out.cols(); ++j) out.col(j) = A.col(mb.jointU(static_cast<int>(j)));
  return out;
}
Eigen::MatrixXd armBlock(const Multibody& mb, const Eigen::MatrixXd& M) {
  const Eigen::Index n = static_cast<Eigen::Index>(mb.model().dof());
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) out(i, j) = M(mb.jointU(static_cast<int>(i)), mb.jointU(static_cast<int>(j)));
  return out;
}

struct Worst {
  double pose = 0, vel = 0, axes = 0, jac = 0, mass = 0;
  int states = 0;
};

Worst againstSimbody(const RobotModel& r, int states, unsigned seed) {
  Multibody mb(r);
  Kinematics kin(r);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pt(-0.3, 0.3);
  std::bernoulli_distribution coin(0.5);
  Worst w;
  std::vector<std::string> frames = r.linkNames();
  frames.insert(frames.begin(), "base");
  for (int k = 0; k < states; ++k, ++w.states) {
    const RobotState s = randomState(r, rng);
    mb.setState(s);
    kin.setState(s);
    for (const std::string& link : frames) {
      const Eigen::Vector3d p(pt(rng), pt(rng), pt(rng));
      EXPECT_TRUE(close(kin.pointInWorld(link, p), mb.pointInWorld(link, p))) << r.name << " " << link;
      EXPECT_TRUE(close(kin.linkRotation(link), mb.linkRotation(link))) << r.name << " " << link;
      EXPECT_TRUE(close(kin.pointVelocityInWorld(link, p), mb.pointVelocityInWorld(link, p))) << r.name << " " << link;
      EXPECT_TRUE(close(kin.frameJacobian(link, p), armCols(mb, mb.frameJacobian(link, p)))) << r.name << " " << link;
      EXPECT_TRUE(close(kin.stationJacobian(link, p), armCols(mb, mb.stationJacobian(link, p)))) << r.name << " " << link;
      w.pose = std::max(
          {w.pose, relDiff(kin.pointInWorld(link, p), mb.pointInWorld(link, p)), relDiff(kin.linkRotation(link), mb.linkRotation(link))});
      w.vel = std::max(w.vel, relDiff(kin.pointVelocityInWorld(link, p), mb.pointVelocityInWorld(link, p)));
      if (link != "base") w.jac = std::max(w.jac, relDiff(kin.frameJacobian(link, p), armCols(mb, mb.frameJacobian(link, p))));
    }
    for (size_t j = 0; j < r.dof(); ++j) {  // as impact's reduced model reads them from the probe
      const Joint& J = r.joints[j];
      const Eigen::Vector3d o = mb.pointInWorld(J.parent, J.origin.p);
      const Eigen::Vector3d a = (mb.linkRotation(J.child) * (J.post.R.transpose() * J.axis)).normalized();
      EXPECT_TRUE(close(kin.jointOrigin(j), o)) << r.name << " joint " << J.name;
      EXPECT_TRUE(close(kin.jointAxis(j), a)) << r.name << " joint " << J.name;
      w.axes = std::max({w.axes, relDiff(kin.jointOrigin(j), o), relDiff(kin.jointAxis(j), a)});
    }
    std::vector<bool> engaged(r.dof());
    for (size_t j = 0; j < r.dof(); ++j) engaged[j] = coin(rng);
    const Eigen::MatrixXd Mr = armBlock(mb, mb.rigidMassMatrix()), Me = armBlock(mb, mb.massMatrix(engaged));
    EXPECT_LT(relDiff(kin.rigidMassMatrix(), Mr), 1e-12) << r.name;
    EXPECT_LT(relDiff(kin.massMatrix(engaged), Me), 1e-12) << r.name;
    EXPECT_LT(relDiff(kin.massMatrix(), armBlock(mb, mb.massMatrix())), 1e-12) << r.name;
    w.mass = std::max({w.mass, relDiff(kin.rigidMassMatrix(), Mr), relDiff(kin.massMatrix(engaged), Me)});
  }
  return w;
}

}  // namespace

// Every shipped robot file (fixed, wheeled, slider-free and free-floating bases; DH, URDF-style and
// URDF-imported: ur3e, seed 000's planar arms, ur5 and panda from their URDFs), 25 random states each.
TEST(Kinematics, MatchesSimbodyOnShippedRobots) {
  int robots = 0;
  std::printf("%-36s %6s %10s %10s %10s %10s %10s\n", "robot", "states", "poses", "velocities", "axes", "jacobians", "mass");
  for (const auto& e : std::filesystem::directory_iterator(src("configs/robots"))) {
    if (e.path().extension() != ".json") continue;
    const Scenario sc = loadConfig(e.path().string());
    const Worst w = againstSimbody(sc.robot, 25, 22u + static_cast<unsigned>(robots));
    std::printf("%-36s %6d %10.2g %10.2g %10.2g %10.2g %10.2g\n", e.path().filename().string().c_str(), w.states, w.pose, w.vel, w.axes,
                w.jac, w.mass);
    ++robots;
  }
  EXPECT_GE(robots, 10);
}

// Review of issue 22, finding 1: no shipped robot has a prismatic joint, so a branched fixture with
// two prismatic joints (one on a tilted axis, one outboard of a revolute joint), rpy origins, a
// non-z revolute axis and drives on both kinds: every function against Simbody, 40 random states.
TEST(Kinematics, MatchesSimbodyWithPrismaticJointsOnABranchedTree) {
  const RobotModel r = parseRobot(Json::parse(R"({"format": "hs-tool/robot/1", "name": "prismatic-tree", "gravity": [0, 0, -9.81],
    "links": [{"name": "s", "mass": 3, "com": [0.01, 0.02, -0.03], "inertia": {"ixx": 0.02, "iyy": 0.03, "izz": 0.04, "ixy": 0.001}},
              {"name": "a", "mass": 1.2, "com": [0.1, 0, 0.02], "inertia": {"ixx": 0.01, "iyy": 0.015, "izz": 0.012}},
              {"name": "t", "mass": 0.7, "com": [0, 0.05, 0], "inertia": {"ixx": 0.004, "iyy": 0.003, "izz": 0.005}},
              {"name": "b", "mass": 0.9, "com": [0.02, 0.02, 0.1], "inertia": {"ixx": 0.006, "iyy": 0.007, "izz": 0.002}}],
    "joints": [{"name": "lift", "type": "prismatic", "parent": "base", "child": "s", "axis": [0, 0.6, 0.8],
                "origin": {"xyz": [0.1, -0.2, 0.3], "rpy": [0.3, -0.2, 0.5]}, "drive": {"reflected_inertia": 2.5, "viscous": 3}},
               {"name": "elbow", "parent": "s", "child": "a", "axis": [1, 0, 0], "origin": {"xyz": [0, 0.1, 0.2], "rpy": [0, 0.4, 0]},
                "drive": {"reflected_inertia": 0.05, "viscous": 0.5}},
               {"name": "slide", "type": "prismatic", "parent": "a", "child": "t", "axis": [1, 0, 0], "origin": {"xyz": [0.3, 0, 0]}},
               {"name": "side", "parent": "s", "child": "b", "axis": [0, 0, 1], "origin": {"xyz": [0, -0.1, 0.1], "rpy": [-0.7, 0, 0.2]}}],
    "tool": {"link": "t", "xyz": [0.05, 0, 0]}})"),
                                  "inline-prismatic.json");
  const Worst w = againstSimbody(r, 40, 4242u);
  EXPECT_EQ(w.states, 40);
  std::printf("prismatic-tree: poses %.2g velocities %.2g axes %.2g jacobians %.2g mass %.2g\n", w.pose, w.vel, w.axes, w.jac, w.mass);
}

// Hand check (tests/cli/data/slider-10kg.json, the issue 4 fixture): one 10 kg body on a prismatic
// joint along x: M = [10] kg, the point Jacobian along x is 1 whatever q.
TEST(Kinematics, SliderMassMatrixIsTheBodyMass) {
  const Scenario sc = loadConfig(src("tests/cli/data/slider-10kg.json"));
  Kinematics kin(sc.robot);
  Eigen::VectorXd q(1);
  q << 0.37;
  kin.setArmQ(q);
  EXPECT_NEAR(kin.rigidMassMatrix()(0, 0), 10.0, 1e-12);
  const Eigen::MatrixXd J = kin.stationJacobian("carriage", Eigen::Vector3d(0.1, 0, 0));
  EXPECT_NEAR(J(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(J(1, 0), 0.0, 1e-15);
  EXPECT_NEAR(kin.pointInWorld("carriage", Eigen::Vector3d(0.1, 0, 0)).x(), 0.47, 1e-15);
}

TEST(Kinematics, UnknownLinkAndWrongSize) {
  const Scenario sc = loadConfig(src("configs/robots/ur3e.json"));
  Kinematics kin(sc.robot);
  EXPECT_ANY_THROW(kin.pointInWorld("nope", Eigen::Vector3d::Zero()));
  EXPECT_ANY_THROW(kin.setArmQ(Eigen::VectorXd::Zero(3)));
}

namespace {

KDL::Frame kdlFrame(const Transform& X) {
  const Eigen::Matrix3d& R = X.R;
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(X.p.x(), X.p.y(), X.p.z()));
}

/// A KDL chain from the model's serial joints to `tip` (a point of the last link): a fixed segment
/// for the mount, then per joint the segment whose pose is origin * Motion(axis, q) * post (KDL's
/// joint rotates about its axis through the origin, both in the parent frame: F.p and F.M axis).
KDL::Chain kdlChain(const RobotModel& r, const Eigen::Vector3d& tip) {
  KDL::Chain c;
  c.addSegment(KDL::Segment("mount", KDL::Joint(KDL::Joint::None), kdlFrame(r.base.mount)));
  for (const Joint& J : r.joints) {
    const Link& L = r.links[static_cast<size_t>(r.linkIndex(J.child))];
    const KDL::Frame F = kdlFrame(J.origin);
    const Eigen::Vector3d u = J.axis.normalized();
    const KDL::Vector axis = F.M * KDL::Vector(u.x(), u.y(), u.z());
    const KDL::Joint kj(J.name, F.p, axis, J.type == JointType::Revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    const Eigen::Matrix3d I = L.inertia.matrix();  // about the COM, link frame
    const KDL::RigidBodyInertia rbi(L.mass, KDL::Vector(L.com.x(), L.com.y(), L.com.z()),
                                    KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    c.addSegment(KDL::Segment(J.child, kj, F * kdlFrame(J.post), rbi));
  }
  c.addSegment(KDL::Segment("tip", KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(tip.x(), tip.y(), tip.z()))));
  return c;
}

}  // namespace

// Orocos KDL, an independent implementation (its own CRBA and Jacobian), on the UR3e: the frame
// Jacobian at a point of link6 and the rigid mass matrix at 200 random configurations.
TEST(Kinematics, MatchesKdlOnUr3e) {
  const Scenario sc = loadConfig(src("configs/robots/ur3e.json"));
  const RobotModel& r = sc.robot;
  const Eigen::Vector3d tip(0.01, -0.02, 0.05);
  const KDL::Chain chain = kdlChain(r, tip);
  ASSERT_EQ(chain.getNrOfJoints(), r.dof());
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  KDL::ChainJntToJacSolver jac(chain);
  Kinematics kin(r);
  std::mt19937 rng(2222);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI);
  const size_t n = r.dof();
  double wJ = 0, wM = 0;
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd q(n);
    KDL::JntArray qk(static_cast<unsigned>(n));
    for (size_t i = 0; i < n; ++i) q[static_cast<Eigen::Index>(i)] = qk(static_cast<unsigned>(i)) = ang(rng);
    kin.setArmQ(q);
    KDL::Jacobian Jk(static_cast<unsigned>(n));
    KDL::JntSpaceInertiaMatrix Mk(static_cast<unsigned>(n));
    ASSERT_EQ(jac.JntToJac(qk, Jk), 0);
    ASSERT_EQ(dyn.JntToMass(qk, Mk), 0);
    wJ = std::max(wJ, relDiff(kin.frameJacobian(r.joints.back().child, tip), Jk.data));
    wM = std::max(wM, relDiff(kin.rigidMassMatrix(), Mk.data));
  }
  std::printf("KDL cross-check ur3e, 200 configurations: worst relative difference J %.3g, M %.3g\n", wJ, wM);
  EXPECT_LT(wJ, 1e-12);
  EXPECT_LT(wM, 1e-12);
}

// ---- impact's reduced path without a Simbody system (issue 22): the touch geometry, the effective
// masses (closed form M_jj / (n . (a x (c - O)))^2 against effectiveMass(M, J, n, N) on the Simbody
// probe), the stiffness bound and the 2-DOF model from Kinematics against the same functions on the
// Simbody probe, on random reduced-path hits of shipped scenarios.
namespace {

using namespace hstool::impact_detail;

// cond: m_e = M_jj / (n . v)^2 with v = a x (c - O) carries the rounding of n . v amplified by
// (|v| / |n . v|)^2 (a normal nearly across the point's motion: 8e5 kg on one UR5 hit, 1.6e-12 apart)
bool closeOpt(const std::optional<double>& a, const std::optional<double>& b, double cond = 1) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::abs(*a - *b) <= 1e-12 * std::max(cond, 1.0) * std::abs(*b);
}
bool closeNum(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(b), 1.0); }

void expectSameReducedModel(const ReducedModel& a, const ReducedModel& b, const std::string& what) {
  EXPECT_EQ(a.ok, b.ok) << what;
  EXPECT_EQ(a.why, b.why) << what;
  EXPECT_EQ(a.rel, b.rel) << what;
  if (!a.ok || !b.ok) return;
  EXPECT_TRUE(close(a.O, b.O) && close(a.a, b.a) && close(a.G0, b.G0) && close(a.c0, b.c0)) << what;
  EXPECT_TRUE(closeNum(a.I, b.I) && closeNum(a.m_sub, b.m_sub) && closeNum(a.w0, b.w0)) << what;
  EXPECT_EQ(a.drive_engaged, b.drive_engaged) << what;
  EXPECT_EQ(a.I_drive, b.I_drive) << what;
  EXPECT_EQ(a.contact_moves, b.contact_moves) << what;
  EXPECT_EQ(a.joint_moves, b.joint_moves) << what;
  EXPECT_EQ(a.contact_inboard, b.contact_inboard) << what;
  EXPECT_EQ(a.bodies.size(), b.bodies.size()) << what;
  if (a.bodies.size() != b.bodies.size()) return;
  for (size_t k = 0; k < a.bodies.size(); ++k) {
    EXPECT_TRUE(close(a.bodies[k].r0, b.bodies[k].r0) && close(a.bodies[k].I0, b.bodies[k].I0)) << what << " body " << k;
    EXPECT_EQ(a.bodies[k].inboard, b.bodies[k].inboard) << what;
    EXPECT_EQ(a.bodies[k].moving, b.bodies[k].moving) << what;
  }
  for (size_t j = 0; j < a.p0.size(); ++j) EXPECT_TRUE(close(a.p0[j], b.p0[j]) && close(a.a0[j], b.a0[j])) << what << " joint " << j;
}

/// One random hit: the release joint, strategy, held joints, contact link, point and normal, q (and
/// the released joint's rate when it moves at touch). Returns false when it is not a reduced-path hit.
bool randomHit(const RobotModel& r, std::mt19937& rng, ImpactOptions& o, RobotState& s) {
  std::uniform_int_distribution<size_t> pick(0, r.dof() - 1);
  std::uniform_int_distribution<int> strat(0, 2);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), pt(-0.2, 0.2), rate(-1, 1);
  std::bernoulli_distribution coin(0.5);
  for (Eigen::Index i = 0; i < s.q.size(); ++i) s.q[i] = ang(rng), s.qdot[i] = 0;
  const size_t cj = pick(rng);
  o.link = r.joints[cj].child;
  o.point_link = Eigen::Vector3d(pt(rng), pt(rng), pt(rng));
  o.normal_link = Eigen::Vector3d(pt(rng), pt(rng), pt(rng)).normalized();
  o.normal_world.reset();
  o.strategy = static_cast<ImpactStrategy>(strat(rng));
  const std::vector<int> chain = r.chainToBase(static_cast<int>(cj));
  o.release_joint = chain[std::uniform_int_distribution<size_t>(0, chain.size() - 1)(rng)];
  o.held_backdriven = coin(rng);
  if (o.strategy == ImpactStrategy::Instant && coin(rng)) s.qdot[o.release_joint] = rate(rng);
  return reducedPathBlocker(r, s, o, jointRoles(r, o)).empty();
}

struct HitCount {
  int hits = 0, moving_contact = 0, with_mass = 0;
};

HitCount compareHits(const Scenario& sc, int tries, unsigned seed) {
  const RobotModel& r = sc.robot;
  ImpactOptions o = parseImpactOptions(sc);
  std::mt19937 rng(seed);
  HitCount n;
  for (int k = 0; k < tries; ++k) {
    RobotState s = sc.state;
    if (k > 0 && !randomHit(r, rng, o, s)) continue;  // k == 0: the scenario's own hit
    const std::string what = sc.name + " hit " + std::to_string(k);
    const Roles roles = jointRoles(r, o);
    Multibody probe(r);
    probe.setState(s);
    Kinematics kin(r);
    kin.setState(s);
    const Touch tp = touchGeometry(probe, o), tk = touchGeometry(kin, o);
    EXPECT_TRUE(close(tk.c0, tp.c0) && close(tk.n0, tp.n0)) << what;
    EXPECT_TRUE(closeNum(tk.approach_estimate_m_per_s, tp.approach_estimate_m_per_s)) << what;
    const ReducedModel rp = reducedModel(r, s, o, roles, probe), rk = reducedModel(r, s, o, roles, kin);
    expectSameReducedModel(rk, rp, what);
    std::optional<Mobility> mp, mk;
    try {
      mp = mobilityAtTouch(r, s, o, roles, probe, tp.n0);
    } catch (const InputError&) {}
    try {
      mk = reducedMobility(r, roles, rk, tk.n0);
    } catch (const InputError&) {}
    EXPECT_EQ(mk.has_value(), mp.has_value()) << what;  // both throw for a joint without inertia
    if (!mp || !mk) continue;
    const Eigen::Vector3d v = rk.a.cross(rk.c0 - rk.O);
    const double cond = rk.contact_moves ? v.squaredNorm() / std::pow(tk.n0.dot(v), 2) : 1.0;
    EXPECT_TRUE(closeOpt(mk->effective_mass_at_touch_kg, mp->effective_mass_at_touch_kg, cond))
        << what << ": " << mk->effective_mass_at_touch_kg.value_or(-1) << " vs " << mp->effective_mass_at_touch_kg.value_or(-1);
    EXPECT_TRUE(closeOpt(mk->effective_mass_after_release_kg, mp->effective_mass_after_release_kg, cond))
        << what << ": " << mk->effective_mass_after_release_kg.value_or(-1) << " vs " << mp->effective_mass_after_release_kg.value_or(-1);
    EXPECT_NEAR(mk->drive_approach_speed_m_per_s, mp->drive_approach_speed_m_per_s, 1e-15) << what;
    EXPECT_TRUE(closeNum(mk->fastest_rate_per_s, mp->fastest_rate_per_s)) << what;
    EXPECT_EQ(mk->fastest_why, mp->fastest_why) << what;
    ++n.hits;
    n.moving_contact += rk.contact_moves ? 1 : 0;
    n.with_mass += mp->effective_mass_after_release_kg ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST(Kinematics, ImpactReducedPathMatchesTheSimbodyProbe) {
  int total = 0;
  for (const char* f : {"seed000-link3-hybrid.json", "seed000-link3-drive.json", "seed000-experiment.json", "ur3e-q1.json",
                        "ur5-impact.json", "panda-impact.json"}) {
    Scenario sc = loadConfig(src("configs/scenarios/") + f);
    if (!sc.blocks.count("impact"))  // a posture without a hit: the tool flange under a 20 mm cover, a 50 kg person at 0.5 m/s
      sc.blocks["impact"] = Json{{"contact", {{"link", sc.robot.joints.back().child}, {"xyz", {0.0, 0.0, 0.05}}}},
                                 {"human", {{"mass", 50.0}, {"speed", 0.5}}},
                                 {"cover", {{"thickness", 0.02}, {"stiffness", 5000.0}, {"damping", 20.0}}},
                                 {"strategy", "rigid"}};
    const HitCount n = compareHits(sc, 60, 7u + static_cast<unsigned>(total));
    std::printf("%-28s %3d reduced-path hits (%d with the contact on the moving subtree, %d with an effective mass)\n", f, n.hits,
                n.moving_contact, n.with_mass);
    EXPECT_GE(n.hits, 10) << f;
    total += n.hits;
  }
  EXPECT_GE(total, 150);
}
