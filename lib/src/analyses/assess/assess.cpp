// The assessment driver: the trajectory, the per-sample kinematics and effective masses, the point x
// region evaluations, and the summaries (docs/formats.md, "The assess block").
#include "hstool/analyses/assess.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

std::vector<Eigen::VectorXd> centralDifferences(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q) {
  const size_t n = q.size();
  if (n < 2 || t.size() != n) throw AnalysisError("centralDifferences: need at least two rows with a time each");
  std::vector<Eigen::VectorXd> d(n);
  d[0] = (q[1] - q[0]) / (t[1] - t[0]);  // one-sided at the ends
  d[n - 1] = (q[n - 1] - q[n - 2]) / (t[n - 1] - t[n - 2]);
  // inside: the three-point formula for non-uniform steps (second order for any h1, h2; for equal
  // steps it is (q+ - q-) / 2h)
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h1 = t[i] - t[i - 1], h2 = t[i + 1] - t[i];
    d[i] = (h1 * h1 * q[i + 1] - h2 * h2 * q[i - 1] + (h2 * h2 - h1 * h1) * q[i]) / (h1 * h2 * (h1 + h2));
  }
  return d;
}

AssessTrajectory readAssessTrajectory(const std::string& path, const RobotModel& robot, const RobotState& base) {
  TrajectoryReader r(path, robot, base, true);
  if (!r.hasTime()) r.fail("assess needs a t_s column (s): the violation intervals and the differenced velocities are in time");
  const size_t nq = robot.joints.size(), nqd = r.qdotColumns();
  if (nqd != 0 && nqd != nq)
    r.fail("give qdot_<joint> for every joint or for none (" + std::to_string(nqd) + " of " + std::to_string(nq) + " given)");
  AssessTrajectory tr;
  tr.file = path;
  RobotState s;
  while (r.next(s)) {
    const double t = r.time();
    if (!tr.t_s.empty() && !(t > tr.t_s.back()))
      r.fail("t_s must increase from row to row (" + fmtNum(t) + " after " + fmtNum(tr.t_s.back()) + ")");
    tr.t_s.push_back(t);
    tr.states.push_back(s);
    if (r.hasSegment()) tr.segments.push_back(r.segment());
  }
  if (nqd == nq) {
    tr.velocity_source = "qdot columns";
    return tr;
  }
  if (tr.states.size() < 2) r.fail("one row and no qdot columns: the velocities need qdot_<joint> columns or at least two rows");
  std::vector<Eigen::VectorXd> q;
  for (const auto& st : tr.states) q.push_back(st.q);
  const std::vector<Eigen::VectorXd> qd = centralDifferences(tr.t_s, q);
  for (size_t i = 0; i < qd.size(); ++i) tr.states[i].qdot = qd[i];
  tr.velocity_source = "central differences of q over t_s (one-sided at the ends): no qdot columns";
  return tr;
}

AssessTrajectory scenarioTrajectory(const Scenario& sc) {
  AssessTrajectory tr;
  tr.t_s = {0.0};
  tr.states = {sc.state};
  tr.velocity_source = "scenario qdot (one configuration)";
  return tr;
}

namespace {

Eigen::Matrix3d cross(const Eigen::Vector3d& r) {
  Eigen::Matrix3d X;
  X << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return X;
}

/// What one sample gives each link with points: the link frame's motion and mobility.
struct LinkKinematics {
  Eigen::Vector3d v0, w;          ///< velocity of the link origin, angular velocity (world)
  Eigen::Matrix3d R;              ///< link orientation
  Eigen::Matrix<double, 6, 6> K;  ///< J6 A J6^T: the link origin's spatial mobility ([v; w] rows)
};

/// The points grouped by link, and for each point x region the index of its per-link-region entry.
struct Plan {
  std::vector<std::string> links;             ///< links with points, model order
  std::vector<std::vector<int>> link_points;  ///< per link: point indices
  std::vector<std::vector<int>> entry;        ///< per point, per k-th region: index into per_link_region
  std::vector<const Cover*> cover;            ///< per point
  /// per point, per k-th region: v_max with ISO/TS 15066 A.3's m_R = M/2 + m_L (constant over the run)
  std::vector<std::vector<double>> v_max_iso_simple;
};

Plan makePlan(const RobotModel& robot, AssessResult& res, double contact_area_cm2) {
  Plan p;
  p.entry.resize(res.points.size());
  p.cover.resize(res.points.size());
  for (const Link& l : robot.links) {
    std::vector<int> idx;
    for (size_t i = 0; i < res.points.size(); ++i)
      if (res.points[i].link == l.name) idx.push_back(static_cast<int>(i));
    if (idx.empty()) continue;
    p.links.push_back(l.name);
    p.link_points.push_back(idx);
    const std::vector<int>& regions = res.points[static_cast<size_t>(idx[0])].regions;  // a link's points share its regions
    std::vector<int> first;
    for (int ri : regions) {
      first.push_back(static_cast<int>(res.per_link_region.size()));
      res.per_link_region.push_back({l.name, ri, AssessRow{}});
    }
    for (int pi : idx) {
      p.entry[static_cast<size_t>(pi)] = first;
      const ContactPoint& cp = res.points[static_cast<size_t>(pi)];
      p.cover[static_cast<size_t>(pi)] = cp.use_cover && l.cover ? &*l.cover : nullptr;
    }
  }
  p.v_max_iso_simple.resize(res.points.size());
  for (size_t pi = 0; pi < res.points.size(); ++pi)
    for (int ri : res.points[pi].regions)
      p.v_max_iso_simple[pi].push_back(
          *transientLimit(*res.regions[static_cast<size_t>(ri)], res.m_R_iso_simple_kg, p.cover[pi], contact_area_cm2).v_max);
  return p;
}

/// One sample: each link's kinematics from one frame Jacobian, the points' mobilities by the shift
/// J_p = J_v - [r]x J_w (so S K S^T with S = [I, -[r]x]), m_R by effectiveMassFromMobility, and each
/// region's TransientLimit (speed-limit's).
class SampleEvaluator {
 public:
  SampleEvaluator(const RobotModel& robot, const AssessOptions& o, AssessResult& res, const Plan& plan)
      : o_(o), res_(res), plan_(plan), mb_(robot) {}

  void run(size_t si, double t, const RobotState& state, AssessSampleWorst& sw,
           const std::function<void(const AssessResult&, const AssessRow&)>& all_rows) {
    mb_.setState(state);
    const Eigen::MatrixXd A = allowedInverseMass(mb_.massMatrix(), mb_.effectiveMassBasis(o_.locked_joints, o_.base_free));
    const Eigen::VectorXd u = mb_.velocities();
    sw.region_max_ratio.assign(res_.regions.size(), 0.0);
    for (size_t li = 0; li < plan_.links.size(); ++li) {
      const std::string& link = plan_.links[li];
      const Eigen::MatrixXd J6 = mb_.frameJacobian(link, Eigen::Vector3d::Zero());
      LinkKinematics k;
      const Eigen::VectorXd tw = J6 * u;
      k.v0 = tw.head<3>();
      k.w = tw.tail<3>();
      k.R = mb_.linkRotation(link);
      k.K = J6 * A * J6.transpose();
      for (int pi : plan_.link_points[li]) point(si, t, static_cast<size_t>(pi), k, sw, all_rows);
    }
  }

 private:
  void point(size_t si, double t, size_t pi, const LinkKinematics& k, AssessSampleWorst& sw,
             const std::function<void(const AssessResult&, const AssessRow&)>& all_rows) {
    const ContactPoint& cp = res_.points[pi];
    const Eigen::Vector3d r = k.R * cp.xyz_link;
    const Eigen::Vector3d v = k.v0 + k.w.cross(r);
    if (!v.allFinite() || !std::isfinite(v.norm()))
      throw AnalysisError("sample " + std::to_string(si) + " (t = " + fmtNum(t) + " s): the velocity of point '" + cp.name +
                          "' is not finite (check the trajectory's qdot or its time steps)");
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    if (cp.normal_world)
      n = *cp.normal_world;
    else if (v.norm() > 1e-12)
      n = v.normalized();
    else if (!all_rows)
      return;  // at rest: every ratio is 0
    Eigen::Matrix<double, 3, 6> S;
    S << Eigen::Matrix3d::Identity(), -cross(r);
    const Eigen::Matrix3d mobility = S * k.K * S.transpose();
    AssessRow row;
    row.sample = static_cast<int>(si);
    row.t_s = t;
    row.point = static_cast<int>(pi);
    const double speed_along_n = std::max(0.0, v.dot(n));
    std::optional<double> m_R_along_n;
    if (n.squaredNorm() > 0) m_R_along_n = effectiveMassFromMobility(mobility, n);
    const Cover* cover = plan_.cover[pi];
    // A bare point without a fixed normal: the worst normal in closed form. With Q = P + E/m_H (P the
    // point's mobility), mu(n) = 1 / (n^T Q n) for a unit n and v_max = F' / sqrt(mu k) (F' the force or
    // the pressure limit, both independent of n), so the ratio is (v.n) sqrt(k) / (F' sqrt(n^T Q n)),
    // largest at n ∝ Q^-1 v (Cauchy-Schwarz), sqrt(v^T Q^-1 v) sqrt(k) / F'. A covered point keeps the
    // velocity direction (its limit depends on mu through the cover's bottoming: no closed form; warned).
    const bool worst_normal = !cp.normal_world && !cover && v.norm() > 1e-12;
    for (size_t kr = 0; kr < cp.regions.size(); ++kr) {
      const int ri = cp.regions[kr];
      row.region = ri;
      row.normal_world = n;
      row.speed_m_per_s = speed_along_n;
      row.m_R_kg = m_R_along_n;
      if (worst_normal) {
        const Eigen::Matrix3d Q = mobility + Eigen::Matrix3d::Identity() / res_.regions[static_cast<size_t>(ri)]->m_H_kg;
        const Eigen::Vector3d w = Q.ldlt().solve(v);
        if (w.allFinite() && w.norm() > 0) {
          row.normal_world = w.normalized();
          row.speed_m_per_s = std::max(0.0, v.dot(row.normal_world));
          row.m_R_kg = effectiveMassFromMobility(mobility, row.normal_world);
        }
      }
      row.limit = transientLimit(*res_.regions[static_cast<size_t>(ri)], row.m_R_kg, cover, o_.contact_area_cm2);
      row.ratio = row.speed_m_per_s / *row.limit.v_max;
      if (!std::isfinite(row.ratio))
        throw AnalysisError("sample " + std::to_string(si) + " (t = " + fmtNum(t) + " s), point '" + cp.name +
                            "': the ratio is not finite (speed " + fmtNum(row.speed_m_per_s) + " m/s)");
      // with the constant m_R = M/2 + m_L the worst normal is the velocity direction (the whole speed)
      row.ratio_iso_simple_m_R = speed_along_n / plan_.v_max_iso_simple[pi][kr];
      res_.max_ratio_iso_simple_m_R = std::max(res_.max_ratio_iso_simple_m_R, row.ratio_iso_simple_m_R);
      row.energy_J = 0.5 * row.limit.mu_kg * row.speed_m_per_s * row.speed_m_per_s;
      if (all_rows) all_rows(res_, row);
      double& rm = sw.region_max_ratio[static_cast<size_t>(ri)];
      rm = std::max(rm, row.ratio);
      if (row.ratio > sw.worst.ratio) sw.worst = row;
      AssessRow& e = res_.per_link_region[static_cast<size_t>(plan_.entry[pi][kr])].worst;
      if (row.ratio > e.ratio) e = row;
    }
  }

  const AssessOptions& o_;
  AssessResult& res_;
  const Plan& plan_;
  Multibody mb_;
};

/// What the model leaves out that can make a ratio too low (the unsafe side), said in the output.
void modelWarnings(const RobotModel& robot, const AssessOptions& o, const AssessTrajectory& traj, AssessResult& res) {
  std::string no_drive;
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const Joint& jt = robot.joints[j];
    const bool locked = std::find(o.locked_joints.begin(), o.locked_joints.end(), static_cast<int>(j)) != o.locked_joints.end();
    if (jt.mode != JointMode::Passive && !jt.drive && !locked) no_drive += (no_drive.empty() ? "'" : ", '") + jt.name + "'";
  }
  if (!no_drive.empty())
    res.warnings.push_back("joints " + no_drive +
                           " have no drive (rotor inertia): m_R leaves the reflected inertia out, so it is under-stated and v_max "
                           "over-stated (the unsafe side); give each joint a \"drive\" block (docs/formats.md)");
  if (!(o.contact_area_cm2 > 0))
    res.warnings.push_back(
        "the pressure limits are not checked (no assess.contact_area_cm2): at edges, corners and other small contact areas "
        "ISO/TS 15066's pressure limit can govern, so v_max may be over-stated there (the unsafe side)");
  if (traj.velocity_source.rfind("central differences", 0) == 0)
    res.warnings.push_back(
        "the velocities are differenced from q (no qdot columns): differencing and sampling under-state the speed's peaks "
        "between samples (the unsafe side); give qdot columns at a fine time step");
  bool covered_free_normal = false;
  for (const auto& p : res.points) {
    const Link* l = robot.linkIndex(p.link) >= 0 ? &robot.links[static_cast<size_t>(robot.linkIndex(p.link))] : nullptr;
    covered_free_normal = covered_free_normal || (p.use_cover && l && l->cover && !p.normal_world);
  }
  if (covered_free_normal)
    res.warnings.push_back(
        "on covered points the contact normal is the point's velocity direction (bare points take the worst normal in closed "
        "form): the largest ratio over all normals can be higher where that direction is not an eigenvector of the point's "
        "mobility, so the covered points' ratios may be under-stated (the unsafe side; a review measured up to +0.6 % on a "
        "run's maximum for bare links with the velocity direction)");
}

void summarize(AssessResult& res, const AssessTrajectory& traj) {
  for (const auto& sw : res.per_sample) {
    if (sw.worst.ratio > res.worst.ratio) res.worst = sw.worst;
    const bool bad = sw.worst.ratio > 1;
    if (!bad) continue;
    ++res.violation_samples;
    if (!res.first_violation_t_s) res.first_violation_t_s = sw.t_s;
    if (!res.violations.empty() && res.violations.back().sample_end == sw.sample - 1) {
      AssessInterval& iv = res.violations.back();
      iv.sample_end = sw.sample;
      iv.t_end_s = sw.t_s;
      if (sw.worst.ratio > iv.worst.ratio) iv.worst = sw.worst;
    } else {
      res.violations.push_back({sw.sample, sw.sample, sw.t_s, sw.t_s, sw.worst});
    }
  }
  res.max_ratio = res.worst.ratio;
  if (res.max_ratio > 0) res.speed_scale_factor = 1 / res.max_ratio;
  for (size_t i = 0; i < traj.segments.size(); ++i) {
    const AssessSampleWorst& sw = res.per_sample[i];
    if (res.segments.empty() || res.segments.back().name != traj.segments[i])
      res.segments.push_back({traj.segments[i], static_cast<int>(i), static_cast<int>(i), sw.t_s, sw.t_s, 0, std::nullopt});
    AssessSegment& seg = res.segments.back();
    seg.sample_end = static_cast<int>(i);
    seg.t_end_s = sw.t_s;
    seg.max_ratio = std::max(seg.max_ratio, sw.worst.ratio);
  }
  for (auto& seg : res.segments)
    if (seg.max_ratio > 0) seg.speed_scale_factor = 1 / seg.max_ratio;
}

}  // namespace

AssessResult analyseAssess(const RobotModel& robot, const AssessOptions& o, const AssessTrajectory& traj,
                           const std::function<void(const AssessResult&, const AssessRow&)>& all_rows) {
  AssessResult res;
  res.robot = robot.name;
  res.scenario = o.file;
  res.trajectory = traj.file;
  res.velocity_source = traj.velocity_source;
  res.spacing_m = o.spacing_m;
  res.regions = o.regions;
  ContactPointSet set = contactPoints(robot, o);
  res.points = std::move(set.points);
  res.links_not_covered = std::move(set.links_not_covered);
  res.gap_m = std::move(set.gap_m);
  for (const auto& l : res.links_not_covered)
    res.warnings.push_back("link '" + l +
                           "' has no shape (nor a contact shape): no candidate points on it, so the assessment does not cover it "
                           "(the unsafe side: give it a shape or an assess contact_shapes entry)");
  if (robot.base.moving()) res.warnings.push_back("the moving base's own body is not assessed (points are on the arm links only)");
  modelWarnings(robot, o, traj, res);
  res.m_R_iso_simple_kg = isoSimpleMass(robot, o.locked_joints, o.base_free).m_R_kg();
  const Plan plan = makePlan(robot, res, o.contact_area_cm2);
  SampleEvaluator ev(robot, o, res, plan);
  res.samples = traj.states.size();
  res.per_sample.resize(res.samples);
  for (size_t si = 0; si < res.samples; ++si) {
    AssessSampleWorst& sw = res.per_sample[si];
    sw.sample = static_cast<int>(si);
    sw.t_s = traj.t_s[si];
    if (!traj.segments.empty()) sw.segment = traj.segments[si];
    ev.run(si, sw.t_s, traj.states[si], sw, all_rows);
  }
  summarize(res, traj);
  if (res.max_ratio_iso_simple_m_R > res.max_ratio)
    res.warnings.push_back("ISO/TS 15066 A.3's own estimate of the robot's mass, m_R = M/2 + m_L = " + fmtNum(res.m_R_iso_simple_kg) +
                           " kg, gives a larger ratio (" + fmtNum(res.max_ratio_iso_simple_m_R) +
                           ") than the effective mass along the contact normal (max_ratio " + fmtNum(res.max_ratio) +
                           "): the effective mass is the physics of the hit, the standard's estimate is its simpler bound; "
                           "the verdict uses the effective mass (see max_ratio_iso_simple_m_R)");
  return res;
}

}  // namespace hstool
