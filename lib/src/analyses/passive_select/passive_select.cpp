#include "hstool/analyses/passive_select.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

PassiveSelectOptions parsePassiveSelectOptions(const Scenario& sc, int max_passive_cli, const std::vector<double>& wrench_cli) {
  const RobotModel& r = sc.robot;
  PassiveSelectOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("passive_select");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/passive_select");
  v.requireObject();
  const Json* imp = sc.blocks.count("impact") ? &sc.blocks.at("impact") : nullptr;
  if (auto c = v.get("contact")) {
    c->requireObject();
    o.contact_link = c->string("link");
    if (r.linkIndex(o.contact_link) < 0) c->failKey("link", unknownName("link", o.contact_link, r.linkNames()));
    o.contact_distance = c->number("distance", Check::NonNegative);
    c->finish();
  } else if (imp) {
    ImpactOptions io = parseImpactOptions(sc);  // validates the block (file and path in its errors)
    if (io.distance_m >= 0) {
      o.contact_link = io.link;
      o.contact_distance = io.distance_m;
    }
  }
  o.l_lim = v.number("l_lim", 0.0, Check::NonNegative);
  if (auto cs = v.get("candidates")) {
    if (cs->size() == 0) cs->fail("give at least one joint");
    for (size_t i = 0; i < cs->size(); ++i) {
      std::string n = (*cs)[i].string();
      int j = r.jointIndex(n);
      if (j < 0) (*cs)[i].fail(unknownName("joint", n, r.jointNames()));
      o.candidates.push_back(j);
    }
  } else {
    o.candidates.resize(r.dof());
    std::iota(o.candidates.begin(), o.candidates.end(), 0);
  }
  auto mp = v.get("max_passive");
  o.max_passive = mp ? mp->integer(1, 64) : 1;
  if (max_passive_cli > 0) o.max_passive = max_passive_cli;
  if (o.max_passive > static_cast<int>(o.candidates.size()))
    throw InputError(max_passive_cli > 0 ? "--max-passive" : sc.file, max_passive_cli > 0 ? "" : "/passive_select/max_passive",
                     "larger than the number of candidate joints (" + std::to_string(o.candidates.size()) + ")");
  // a wrench is at most 1e6 N or N m per component (docs/formats.md, Ranges): beyond, the response overflows
  if (auto w = v.numbers("wrench", 6)) {
    for (size_t i = 0; i < 6; ++i)
      if (std::abs((*w)[i]) > 1e6) v.child("wrench")[i].fail("must be at most 1e6 N or N m in magnitude (got " + fmtNum((*w)[i]) + ")");
    o.wrench = Eigen::Matrix<double, 6, 1>(w->data());
  }
  if (!wrench_cli.empty()) {  // the command line wins
    if (wrench_cli.size() != 6) throw InputError("--wrench", "", "expected 6 values fx,fy,fz,tx,ty,tz (N, N m), got " + std::to_string(wrench_cli.size()));
    for (double x : wrench_cli)
      if (std::abs(x) > 1e6) throw InputError("--wrench", "", "each component must be at most 1e6 N or N m in magnitude (got " + fmtNum(x) + ")");
    o.wrench = Eigen::Matrix<double, 6, 1>(wrench_cli.data());
  }
  if (auto ws = v.get("worst_case_wrenches")) {
    static const std::vector<std::string> known = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    if (ws->size() == 0) ws->fail("give at least one of \"Fx\", \"Fy\", \"Fz\", \"Mx\", \"My\", \"Mz\" (world axes)");
    for (size_t i = 0; i < ws->size(); ++i) {
      std::string n = (*ws)[i].string();
      if (std::find(known.begin(), known.end(), n) == known.end())
        (*ws)[i].fail(unknownName("wrench component", n, known) + " (one of Fx, Fy, Fz, Mx, My, Mz: world axes)");
      if (std::find(o.worst_case_wrenches.begin(), o.worst_case_wrenches.end(), n) != o.worst_case_wrenches.end())
        (*ws)[i].fail("'" + n + "' is listed twice");
      o.worst_case_wrenches.push_back(n);
    }
  }
  o.simulate = v.boolean("simulate", imp != nullptr && !o.contact_link.empty());
  if (o.simulate && !imp) v.failKey("simulate", "the simulated criterion needs the scenario's \"impact\" block");
  if (!r.tool) v.fail("the robot has no tool point (the wrench acts there)");
  v.finish();
  return o;
}

WrenchResponse wrenchResponse(const RobotModel& robot_in, const RobotState& state, const std::vector<int>& passive,
                              const Eigen::Matrix<double, 6, 1>& W) {
  // A fixed (or wheeled) base becomes a free base held still, so that its six mobilities carry the
  // mount's reaction; its mass does not matter (its accelerations are zero).
  RobotModel robot = robot_in;
  const bool floating = robot.base.type == BaseType::FreeFloating;
  if (!floating) {
    Base b;
    b.type = BaseType::FreeFloating;
    b.mass = 1;
    b.inertia.ixx = b.inertia.iyy = b.inertia.izz = 1;
    b.mount = robot.base.mount;
    robot.base = b;
  }
  Multibody mb(robot);
  RobotState s = state;
  s.qdot.setZero();  // the static response
  s.base_vx = s.base_vy = s.base_wz = 0;
  mb.setState(s);
  const Eigen::MatrixXd M = mb.massMatrix();
  const Eigen::MatrixXd J = mb.frameJacobian(robot.tool->link, robot.tool->offset.p);  // rows [v; w]
  const Eigen::VectorXd f = J.transpose() * W;  // generalized force of the wrench
  const std::vector<int> bu = mb.baseU();      // [wx, wy, wz, vx, vy, vz]
  std::vector<int> U;                           // unknown accelerations
  for (int j : passive) U.push_back(mb.jointU(j));
  if (floating)
    for (int k = 3; k < 6; ++k) U.push_back(bu[static_cast<size_t>(k)]);  // translation free, attitude held
  WrenchResponse r;
  Eigen::VectorXd a = Eigen::VectorXd::Zero(M.rows());
  if (!U.empty()) {
    const Eigen::Index n = static_cast<Eigen::Index>(U.size());
    Eigen::MatrixXd Muu(n, n);
    Eigen::VectorXd fu(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      fu[i] = f[U[static_cast<size_t>(i)]];
      for (Eigen::Index k = 0; k < n; ++k) Muu(i, k) = M(U[static_cast<size_t>(i)], U[static_cast<size_t>(k)]);
    }
    std::vector<int> passive_u;
    for (int j : passive) passive_u.push_back(mb.jointU(j));
    mb.requireInertiaAboutFreeJoints(passive_u, "passive here");
    Eigen::VectorXd au = Muu.ldlt().solve(fu);  // M_UU a_U = f_U (no other force acts on the free mobilities)
    for (Eigen::Index i = 0; i < n; ++i) a[U[static_cast<size_t>(i)]] = au[i];
  }
  // What the held mobilities must supply: tau_K = (M a - f)_K; the base's are the reaction.
  const Eigen::VectorXd tau = M * a - f;
  r.base_torque = Eigen::Vector3d(tau[bu[0]], tau[bu[1]], tau[bu[2]]);
  if (!floating) r.base_force = Eigen::Vector3d(tau[bu[3]], tau[bu[4]], tau[bu[5]]);
  const Eigen::VectorXd acc = J * a;
  r.tool_accel = acc.head<3>();
  r.tool_ang_accel = acc.tail<3>();
  return r;
}

namespace {

const char* kComponent[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};

/// The base body's orientation in the world (the mount frame is fixed in it).
Eigen::Matrix3d baseRotation(const Multibody& mb, const RobotModel& r) {
  return mb.linkRotation("base") * r.base.mount.R.transpose();
}

std::string axisName(const char* kind, const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(a[k]) - 1) < 1e-12) return std::string(kind) + "xyz"[k];
  return std::string(kind) + "(" + fmtNum(a.x()) + ", " + fmtNum(a.y()) + ", " + fmtNum(a.z()) + ")";
}

}  // namespace

WrenchSet worstCaseWrenches(const RobotModel& robot, const RobotState& state, const PassiveSelectOptions& o) {
  WrenchSet ws;
  auto unit = [](int k) {
    UnitWrench u;
    u.name = kComponent[k];
    u.w[k] = 1;
    return u;
  };
  if (!o.worst_case_wrenches.empty()) {
    for (const auto& n : o.worst_case_wrenches)
      for (int k = 0; k < 6; ++k)
        if (n == kComponent[k]) ws.wrenches.push_back(unit(k));
    ws.reason = "the scenario's passive_select.worst_case_wrenches";
    return ws;
  }
  // planar? every revolute axis parallel to one n (world, at this configuration), prismatic axes
  // across it, gravity zero or across it. The reaction wheels do not enter: they decide which
  // components of the reaction are resisted, not the directions the arm can be loaded in.
  Multibody mb(robot);
  RobotState s = state;
  mb.setState(s);
  std::optional<Eigen::Vector3d> n;
  std::string why_not, first;
  for (const auto& J : robot.joints) {
    if (J.type != JointType::Revolute) continue;
    const Eigen::Vector3d a = mb.linkRotation(J.child) * (J.post.R.transpose() * J.axis);
    if (!n) {
      n = a;
      first = J.name;
    } else if (a.cross(*n).norm() > 1e-9) {
      why_not = "the axes of joints '" + first + "' and '" + J.name + "' are not parallel";
      break;
    }
  }
  if (!n && why_not.empty()) why_not = "no revolute joint gives a plane";
  if (why_not.empty())
    for (const auto& J : robot.joints)
      if (J.type == JointType::Prismatic && std::abs((mb.linkRotation(J.child) * (J.post.R.transpose() * J.axis)).dot(*n)) > 1e-9) {
        why_not = "the prismatic joint '" + J.name + "' moves out of the plane of the revolute joints";
        break;
      }
  if (why_not.empty() && std::abs(robot.gravity.dot(*n)) > 1e-9 * std::max(1.0, robot.gravity.norm()))
    why_not = "gravity has a component along the joint axes";
  if (!why_not.empty()) {
    for (int k = 0; k < 6; ++k) ws.wrenches.push_back(unit(k));
    ws.reason = "spatial robot (" + why_not + "): all six unit wrenches";
    return ws;
  }
  // the plane's two forces and the moment about its normal (world axes when n is one)
  Eigen::Vector3d nn = n->normalized();
  int axis = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(nn[k]) - 1) < 1e-9) axis = k;
  Eigen::Vector3d e1, e2;
  if (axis >= 0) {
    nn = Eigen::Vector3d::Unit(axis);
    e1 = Eigen::Vector3d::Unit((axis + 1) % 3);
    e2 = Eigen::Vector3d::Unit((axis + 2) % 3);
    if (axis == 1) std::swap(e1, e2);  // about y: x then z (about z: x, y; about x: y, z)
  } else {
    Eigen::Vector3d ref = std::abs(nn.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (ref - ref.dot(nn) * nn).normalized();
    e2 = nn.cross(e1);
  }
  for (const auto& [kind, d] : {std::pair<const char*, Eigen::Vector3d>{"F", e1}, {"F", e2}, {"M", nn}}) {
    UnitWrench u;
    u.name = axisName(kind, d);
    if (kind[0] == 'F') u.w.head<3>() = d;
    else u.w.tail<3>() = d;
    ws.wrenches.push_back(u);
  }
  ws.reason = "planar robot: every revolute joint axis along " + axisName("", nn) + (robot.gravity.norm() > 0 ? ", gravity in the plane" : ", no gravity") +
              ": the plane's two unit forces and the unit moment about its normal (seed 004 sec. 4.1)";
  return ws;
}

namespace {

/// Joints on the chain from the base to joint j (j included), nearest first.
std::vector<int> chainToBase(const RobotModel& r, int j) {
  std::vector<int> c;
  while (j >= 0) {
    c.push_back(j);
    const std::string& p = r.joints[static_cast<size_t>(j)].parent;
    j = p == "base" ? -1 : r.jointOfChild(p);
  }
  return c;
}

/// A ranking key: compared component by component (lexicographic), two components equal when they
/// agree within a relative 1e-9 (kTieRel).
using RankKey = std::vector<double>;
constexpr double kTieRel = 1e-9;
bool sameValue(double a, double b) { return std::abs(a - b) <= kTieRel * std::max(std::abs(a), std::abs(b)); }
/// -1, 0, 1: a before b, tied, a after b
int compareKeys(const RankKey& a, const RankKey& b) {
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (!sameValue(a[i], b[i])) return a[i] < b[i] ? -1 : 1;
  return 0;
}

/// Ranks the candidates (the baseline, index 0, is a reference, not a choice) by the key, lower first;
/// ties keep the candidates' order and are recorded in `tied` (the other candidates with the same key).
/// Returns the tie groups' names ("j1 = j2"), for a warning.
std::vector<std::string> rank(std::vector<PassiveCandidate>& cs, const std::function<std::optional<RankKey>(const PassiveCandidate&)>& key,
                              int PassiveCandidate::*field, std::vector<std::string> PassiveCandidate::*tied) {
  std::vector<size_t> idx;
  std::vector<RankKey> keys(cs.size());
  for (size_t i = 1; i < cs.size(); ++i)
    if (auto k = key(cs[i])) {
      keys[i] = *k;
      idx.push_back(i);
    }
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return compareKeys(keys[a], keys[b]) < 0; });
  for (size_t k = 0; k < idx.size(); ++k) cs[idx[k]].*field = static_cast<int>(k + 1);
  std::vector<std::string> groups;
  for (size_t a = 0; a < idx.size();) {
    size_t b = a + 1;
    while (b < idx.size() && compareKeys(keys[idx[a]], keys[idx[b]]) == 0) ++b;
    if (b - a > 1) {
      std::string g;
      for (size_t x = a; x < b; ++x) {
        g += (x > a ? " = " : "") + cs[idx[x]].name;
        for (size_t y = a; y < b; ++y)
          if (y != x) (cs[idx[x]].*tied).push_back(cs[idx[y]].name);
      }
      groups.push_back(g + " (ranks " + std::to_string(a + 1) + "-" + std::to_string(b) + ")");
    }
    a = b;
  }
  return groups;
}

void warnTies(std::vector<std::string>& warnings, const std::vector<std::string>& groups, const std::string& criterion) {
  if (groups.empty()) return;
  std::string g;
  for (const auto& x : groups) g += (g.empty() ? "" : "; ") + x;
  warnings.push_back("tied on the " + criterion + " ranking (equal within a relative 1e-9): " + g +
                     "; their order (the candidates' order) is arbitrary: see each candidate's \"" + criterion + "_tied_with\"");
}

}  // namespace

PassiveSelectResult analysePassiveSelect(const Scenario& sc, const PassiveSelectOptions& o) {
  const RobotModel& robot = sc.robot;
  PassiveSelectResult res;
  res.reaction_kind = robot.base.type == BaseType::FreeFloating ? "attitude torque the reaction wheels must supply (free-floating base)"
                                                                  : "torque at the base mount (base held)";
  // candidate sets: all active, then every combination of 1..max_passive candidates
  std::vector<std::vector<int>> sets{{}};
  std::function<void(size_t, std::vector<int>&)> rec = [&](size_t start, std::vector<int>& cur) {
    if (!cur.empty()) sets.push_back(cur);
    if (static_cast<int>(cur.size()) == o.max_passive) return;
    for (size_t i = start; i < o.candidates.size(); ++i) {
      cur.push_back(o.candidates[i]);
      rec(i + 1, cur);
      cur.pop_back();
    }
  };
  std::vector<int> cur;
  rec(0, cur);
  std::stable_sort(sets.begin() + 1, sets.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });

  // what resists the base reaction: a free-floating base's attitude, the reaction wheels (their torques
  // u = A^+ tau, A = the wheels' axes in the world; what A cannot reach is unresisted, seed 004's
  // reaction inputs); a held base, its mount (every component, no saturation)
  const bool floating = robot.base.type == BaseType::FreeFloating;
  res.wrench_set = worstCaseWrenches(robot, sc.state, o);
  Eigen::MatrixXd A(3, static_cast<Eigen::Index>(robot.base.reaction_wheels.size()));
  bool all_sat = floating && !robot.base.reaction_wheels.empty();
  std::vector<std::string> no_sat;
  {
    Multibody mb(robot);
    mb.setState(sc.state);
    const Eigen::Matrix3d Rb = baseRotation(mb, robot);
    for (size_t i = 0; i < robot.base.reaction_wheels.size(); ++i) {
      const auto& w = robot.base.reaction_wheels[i];
      A.col(static_cast<Eigen::Index>(i)) = Rb * w.axis;
      if (!(w.max_torque > 0)) {
        all_sat = false;
        no_sat.push_back(w.name);
      }
    }
  }
  const Eigen::MatrixXd Apinv = A.cols() ? Eigen::MatrixXd(A.completeOrthogonalDecomposition().pseudoInverse()) : Eigen::MatrixXd(0, 3);
  if (floating) {
    res.reaction_resisted_by = robot.base.reaction_wheels.empty() ? "nothing: the free-floating base has no reaction wheels" : "";
    for (size_t i = 0; i < robot.base.reaction_wheels.size(); ++i) {
      const auto& w = robot.base.reaction_wheels[i];
      const Eigen::Vector3d a = A.col(static_cast<Eigen::Index>(i));
      res.reaction_resisted_by += (i ? "; " : "") + std::string("reaction wheel '") + w.name + "' about " + axisName("", a) +
                                  (w.max_torque > 0 ? " (saturation " + fmtNum(w.max_torque) + " N m)" : " (no saturation given)");
    }
    if (robot.base.reaction_wheels.empty())
      res.warnings.push_back("the free-floating base has no reaction wheels: no component of the base reaction is resisted; ranked by the whole reaction");
    else if (!no_sat.empty()) {
      std::string names;
      for (const auto& n : no_sat) names += (names.empty() ? "'" : ", '") + n + "'";
      res.warnings.push_back("reaction wheel " + names + " has no max_torque: reaction_worst_normalized is null (seed 004 eq. 23 divides by the saturation)");
    }
  } else {
    res.reaction_resisted_by = "the base mount (every component; no actuator saturation)";
  }
  const double tol = 1e-9;

  // distance rule (seed 000 sec. 2.2.3): joint i of the hit link if l > l_lim, else the nearest
  // proximal joint whose distance to the contact point meets l_lim; the joints distal to it are blocked
  int rule_joint = -1;
  if (!o.contact_link.empty()) {
    int i = robot.jointOfChild(o.contact_link);
    if (o.contact_distance > o.l_lim) {
      rule_joint = i;
    } else {
      Multibody mb(robot);
      mb.setState(sc.state);
      Eigen::Vector3d pc = mb.pointInWorld(o.contact_link, Eigen::Vector3d(o.contact_distance, 0, 0));
      for (int j : chainToBase(robot, i)) {
        if (j == i) continue;
        const Joint& J = robot.joints[static_cast<size_t>(j)];
        Eigen::Vector3d pj = mb.pointInWorld(J.parent, J.origin.p);
        if ((pc - pj).norm() >= o.l_lim) { rule_joint = j; break; }
      }
    }
  }

  std::optional<ImpactOptions> imp;
  if (o.simulate) imp = parseImpactOptions(sc);
  const int contact_joint = o.contact_link.empty() ? -1 : robot.jointOfChild(o.contact_link);
  for (const auto& set : sets) {
    PassiveCandidate c;
    c.joints = set;
    for (int j : set) c.name += (c.name.empty() ? "" : "+") + robot.joints[static_cast<size_t>(j)].name;
    if (set.empty()) c.name = "none (all active)";
    c.distance_rule = set.size() == 1 && set[0] == rule_joint;
    // reaction and deformation over the unit wrenches of the worst case
    Eigen::Vector3d unres = Eigen::Vector3d::Zero();  // per world component, the largest unresisted torque
    double norm_worst = 0;
    for (const auto& uw : res.wrench_set.wrenches) {
      WrenchResponse wr = wrenchResponse(robot, sc.state, set, uw.w);
      const Eigen::Vector3d& tau = wr.base_torque;
      c.reaction_worst = std::max(c.reaction_worst, tau.norm());
      c.deformation_worst = std::max(c.deformation_worst, wr.tool_accel.norm());
      if (floating) {
        const Eigen::VectorXd u = Apinv * tau;  // wheel torques
        const Eigen::Vector3d resisted = A * u;
        c.reaction_worst_resisted = std::max(c.reaction_worst_resisted, resisted.norm());
        unres = unres.cwiseMax((tau - resisted).cwiseAbs());
        for (size_t i = 0; all_sat && i < robot.base.reaction_wheels.size(); ++i)
          norm_worst = std::max(norm_worst, std::abs(u[static_cast<Eigen::Index>(i)]) / robot.base.reaction_wheels[i].max_torque);
      } else {
        c.reaction_worst_resisted = c.reaction_worst;
      }
    }
    if (all_sat) c.reaction_worst_normalized = norm_worst;
    for (int k = 0; k < 3; ++k)
      if (unres[k] > tol) {
        c.unresisted.push_back({kComponent[3 + k], unres[k]});
        c.unresisted_worst = std::max(c.unresisted_worst, unres[k]);
      }
    if (o.wrench) {
      WrenchResponse wr = wrenchResponse(robot, sc.state, set, *o.wrench);
      c.reaction_for_wrench = wr.base_torque.norm();
      c.deformation_for_wrench = wr.tool_accel.norm();
    }
    // simulated peak force: the single joint released at the contact (instant, or with its clutch)
    if (imp && set.size() <= 1) {
      ImpactOptions io = *imp;
      bool ok = true;
      if (set.empty()) {
        io.strategy = ImpactStrategy::Rigid;
        io.release_joint = -1;
      } else {
        const auto chain = chainToBase(robot, contact_joint);
        ok = std::find(chain.begin(), chain.end(), set[0]) != chain.end();  // only joints at or proximal to the hit link help
        io.release_joint = set[0];
        if (io.strategy == ImpactStrategy::Rigid || robot.joints[static_cast<size_t>(set[0])].mode != JointMode::Hybrid)
          io.strategy = ImpactStrategy::Instant;
      }
      if (ok) {
        ImpactResult ir = analyseImpact(robot, sc.state, io);
        c.peak_force_N = ir.peak_force_N;
        double tp = 0;  // the largest peak torque among the held joints proximal to the released one
        for (const auto& jt : ir.joints)
          if (jt.role == "held") tp = std::max(tp, jt.peak_torque);
        c.proximal_torque_Nm = tp;
      }
    }
    res.candidates.push_back(c);
  }
  // ranks: simulated by peak force, then by the torque reaching the proximal joints
  warnTies(res.warnings, rank(res.candidates, [](const PassiveCandidate& c) -> std::optional<RankKey> {
    if (!c.peak_force_N) return std::nullopt;
    return RankKey{*c.peak_force_N, c.proximal_torque_Nm.value_or(0)};
  }, &PassiveCandidate::rank_simulated, &PassiveCandidate::tied_simulated), "rank_simulated");
  // The reaction (review of issue 14, finding 3): first the worst unresisted component (a torque no
  // actuator holds: a safety ranking must not hide it, and the passive joint choice changes it), then
  // the resisted part: for the given wrench its whole reaction (unresisted part included); else over the
  // worst case normalized by the wheels' saturations (seed 004 eq. 23), or without saturations the
  // resisted part in N m per unit.
  const bool by_resisted = floating && !robot.base.reaction_wheels.empty();
  bool any_unresisted = false;
  for (const auto& c : res.candidates) any_unresisted = any_unresisted || !c.unresisted.empty();
  const std::string second = o.wrench ? "reaction_for_wrench_Nm"
                             : all_sat ? "reaction_worst_normalized"
                             : by_resisted ? "reaction_worst_resisted_Nm_per_unit"
                                           : "reaction_worst_Nm_per_unit";
  const bool unresisted_first = !o.wrench && by_resisted && any_unresisted;
  auto secondKey = [&](const PassiveCandidate& c) -> std::optional<double> {
    if (o.wrench) return c.reaction_for_wrench;
    if (all_sat) return c.reaction_worst_normalized;
    return by_resisted ? c.reaction_worst_resisted : c.reaction_worst;
  };
  res.reaction_ranked_by = unresisted_first ? "unresisted_worst_Nm_per_unit, then " + second : second;
  if (o.wrench)
    res.reaction_ranking_reason = "the given wrench: its whole base reaction (resisted and unresisted parts)";
  else if (unresisted_first)
    res.reaction_ranking_reason = "a component of the base reaction is unresisted (no reaction wheel about it) for some candidate: the "
                                  "largest unresisted torque decides first (lower is better: no actuator holds it), then " + second;
  else if (by_resisted)
    res.reaction_ranking_reason = "every component of the reaction is resisted by the reaction wheels: " + second;
  else if (floating)
    res.reaction_ranking_reason = "no reaction wheels: the whole reaction, all of it unresisted";
  else
    res.reaction_ranking_reason = "a held base: the mount resists every component";
  warnTies(res.warnings, rank(res.candidates, [&](const PassiveCandidate& c) -> std::optional<RankKey> {
    auto k2 = secondKey(c);
    if (!k2) return std::nullopt;
    return unresisted_first ? RankKey{c.unresisted_worst, *k2} : RankKey{*k2};
  }, &PassiveCandidate::rank_reaction, &PassiveCandidate::tied_reaction), "rank_reaction");
  if (unresisted_first) {
    // the order of the resisted part alone: say where it would choose differently
    std::vector<PassiveCandidate> alt = res.candidates;
    for (auto& c : alt) c.tied_reaction.clear();
    rank(alt, [&](const PassiveCandidate& c) -> std::optional<RankKey> {
      auto k2 = secondKey(c);
      return k2 ? std::optional<RankKey>(RankKey{*k2}) : std::nullopt;
    }, &PassiveCandidate::rank_reaction, &PassiveCandidate::tied_reaction);
    std::string first_now, first_alt;
    bool differ = false;
    for (size_t i = 0; i < alt.size(); ++i) {
      differ = differ || alt[i].rank_reaction != res.candidates[i].rank_reaction;
      if (res.candidates[i].rank_reaction == 1) first_now = res.candidates[i].name;
      if (alt[i].rank_reaction == 1) first_alt = alt[i].name;
    }
    if (differ)
      res.warnings.push_back("the reaction ranking puts the unresisted torque first (selected: " + first_now + "); ranked by " + second +
                             " alone the order differs" + (first_alt != first_now ? " and would select " + first_alt : "") +
                             ": that candidate leaves more torque that no actuator holds (see \"unresisted\")");
  }
  {
    bool any = false;
    for (const auto& c : res.candidates) any = any || !c.unresisted.empty();
    if (any)
      res.warnings.push_back("a component of the base reaction is unresisted for some wrench of the worst case (see each candidate's "
                             "\"unresisted\"): no actuator holds the attitude about it" +
                             std::string(unresisted_first ? "; the reaction rank puts it first" : ""));
  }
  warnTies(res.warnings, rank(res.candidates, [&](const PassiveCandidate& c) -> std::optional<RankKey> {
    return RankKey{o.wrench ? *c.deformation_for_wrench : c.deformation_worst};
  }, &PassiveCandidate::rank_deformation, &PassiveCandidate::tied_deformation), "rank_deformation");
  for (const auto& c : res.candidates) {
    if (c.distance_rule) res.selected_distance_rule = c.name;
    if (c.rank_simulated == 1) res.selected_simulated = c.name;
    if (c.rank_reaction == 1) res.selected_reaction = c.name;
    if (c.rank_deformation == 1) res.selected_deformation = c.name;
  }
  return res;
}

namespace {
OJson optRank(int r) { return r > 0 ? OJson(r) : OJson(nullptr); }
}  // namespace

OJson passiveSelectToJson(const PassiveSelectResult& r) {
  OJson out;
  out["reaction"] = r.reaction_kind;
  out["reaction_resisted_by"] = r.reaction_resisted_by;
  OJson ws = OJson::array();
  for (const auto& w : r.wrench_set.wrenches) ws.push_back(w.name);
  out["worst_case_wrenches"] = ws;
  out["worst_case_wrenches_from"] = r.wrench_set.reason;
  out["reaction_ranked_by"] = r.reaction_ranked_by;
  out["reaction_ranking_reason"] = r.reaction_ranking_reason;
  OJson sel;
  sel["distance_rule"] = r.selected_distance_rule.empty() ? OJson(nullptr) : OJson(r.selected_distance_rule);
  sel["simulated_peak_force"] = r.selected_simulated.empty() ? OJson(nullptr) : OJson(r.selected_simulated);
  sel["base_reaction"] = r.selected_reaction.empty() ? OJson(nullptr) : OJson(r.selected_reaction);
  sel["task_deformation"] = r.selected_deformation.empty() ? OJson(nullptr) : OJson(r.selected_deformation);
  out["selected"] = sel;
  OJson rows = OJson::array();
  for (const auto& c : r.candidates) {
    OJson un = OJson::array();
    for (const auto& u : c.unresisted) un.push_back(OJson{{"component", u.component}, {"worst_Nm_per_unit", u.worst_Nm_per_unit}});
    rows.push_back(OJson{{"passive", c.name},
                         {"distance_rule", c.distance_rule},
                         {"peak_force_N", optJson(c.peak_force_N)},
                         {"proximal_torque_Nm", optJson(c.proximal_torque_Nm)},
                         {"rank_simulated", optRank(c.rank_simulated)},
                         {"rank_simulated_tied_with", c.tied_simulated},
                         {"reaction_worst_Nm_per_unit", c.reaction_worst},
                         {"reaction_worst_resisted_Nm_per_unit", c.reaction_worst_resisted},
                         {"reaction_worst_normalized", optJson(c.reaction_worst_normalized)},
                         {"unresisted", un},
                         {"unresisted_worst_Nm_per_unit", c.unresisted_worst},
                         {"reaction_for_wrench_Nm", optJson(c.reaction_for_wrench)},
                         {"rank_reaction", optRank(c.rank_reaction)},
                         {"rank_reaction_tied_with", c.tied_reaction},
                         {"deformation_worst_m_per_s2_per_unit", c.deformation_worst},
                         {"deformation_for_wrench_m_per_s2", optJson(c.deformation_for_wrench)},
                         {"rank_deformation", optRank(c.rank_deformation)},
                         {"rank_deformation_tied_with", c.tied_deformation}});
  }
  out["candidates"] = rows;
  out["warnings"] = r.warnings;
  return out;
}

Table passiveSelectToTable(const PassiveSelectResult& r) {
  Table t;
  t.header = {"passive", "distance_rule", "peak_force_N", "proximal_torque_Nm", "rank_simulated", "rank_simulated_tied_with",
              "reaction_worst_Nm_per_unit", "reaction_worst_resisted_Nm_per_unit", "reaction_worst_normalized", "unresisted",
              "unresisted_worst_Nm_per_unit", "reaction_for_wrench_Nm", "rank_reaction", "rank_reaction_tied_with",
              "deformation_worst_m_per_s2_per_unit", "deformation_for_wrench_m_per_s2", "rank_deformation", "rank_deformation_tied_with"};
  auto names = [](const std::vector<std::string>& v) {
    std::string x;
    for (const auto& n : v) x += (x.empty() ? "" : ";") + n;
    return Table::Cell(x);
  };
  auto rk = [](int x) { return x > 0 ? Table::Cell(static_cast<double>(x)) : Table::Cell(""); };
  for (const auto& c : r.candidates) {
    std::string un;  // "My:3.5;Mx:0.1" (N m per unit)
    for (const auto& u : c.unresisted) un += (un.empty() ? "" : ";") + u.component + ":" + fmtNum(u.worst_Nm_per_unit);
    t.rows.push_back({c.name, c.distance_rule ? "true" : "false", optCell(c.peak_force_N), optCell(c.proximal_torque_Nm),
                      rk(c.rank_simulated), names(c.tied_simulated), c.reaction_worst, c.reaction_worst_resisted,
                      optCell(c.reaction_worst_normalized), un, c.unresisted_worst, optCell(c.reaction_for_wrench), rk(c.rank_reaction),
                      names(c.tied_reaction), c.deformation_worst, optCell(c.deformation_for_wrench), rk(c.rank_deformation),
                      names(c.tied_deformation)});
  }
  return t;
}

}  // namespace hstool
