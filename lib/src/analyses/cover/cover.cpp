// cover-thickness (seed 000 sec. 4.1): the cover must absorb the approach during detection and
// release (the kinematic bound v (t_release + t_stop)) and the simulated compression of every hit of
// the grid; the recommendation divides the larger by the usable ratio (the foam bottoms out beyond
// it) and adds the margin. The driver: simulate the grid, size each link, check the clearance, verdicts.
#include <algorithm>
#include <cstdio>

#include "cover_internal.hpp"
#include "hstool/analyses/contact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/sweep.hpp"

namespace hstool {

namespace {

/// Every hit of the grid through the impact analysis (the same output for any thread count).
std::vector<ImpactResult> simulateHits(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o) {
  std::vector<ImpactResult> results(o.hits.size());
  parallelFor(o.hits.size(), o.jobs, [&](size_t i) { results[i] = analyseImpact(robot, state, o.hits[i].io); });
  return results;
}

/// The hit with a softer cover: its own stiffness and damping scaled by s, the body in series as before.
ImpactResult softerHit(const RobotModel& robot, const RobotState& state, const CoverHit& h, double s) {
  ImpactOptions io = h.io;
  if (io.law.type == ContactLawType::KelvinVoigt)
    io.law.stiffness = seriesStiffness(s * io.cover_stiffness_N_per_m, io.body_stiffness_N_per_m);
  else
    io.law.stiffness *= s;
  io.law.damping *= s;
  return analyseImpact(robot, state, io);
}

/// No thickness of this material satisfies the force limit (the peak does not depend on the thickness
/// before the cover bottoms out): the softest material that would — the cover's stiffness and damping
/// scaled by s found by bisection on the worst-force hit — and the thickness it needs over the link's hits.
void softestCover(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o, size_t li, size_t wi, double tmax,
                  CoverLinkResult& lr) {
  const CoverHit& w = o.hits[wi];
  double lo = 0, hi = 1;
  for (int it = 0; it < 30; ++it) {
    double mid = 0.5 * (lo + hi);
    if (softerHit(robot, state, w, mid).peak_force_N <= w.io.force_limit_N)
      lo = mid;
    else
      hi = mid;
  }
  if (lo <= 0) return;
  lr.softest_stiffness = (w.io.law.type == ContactLawType::KelvinVoigt ? w.io.cover_stiffness_N_per_m : w.io.law.stiffness) * lo;
  lr.softest_damping = w.io.law.damping * lo;
  double dmax = 0;
  for (size_t i = 0; i < o.hits.size(); ++i)
    if (o.hits[i].link == li) dmax = std::max(dmax, softerHit(robot, state, o.hits[i], lo).max_compression_m);
  lr.thickness_for_softest_m = std::max(tmax, dmax) / o.usable_ratio + o.margin_m;
}

/// One link: its cases, the kinematic bound (seed 000 sec. 4.1: the approach during detection and
/// release, plus the stop), the largest compression, the recommendation and the force check.
CoverLinkResult sizeLink(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o, size_t li,
                         const std::vector<ImpactResult>& results) {
  CoverLinkResult lr;
  lr.link = o.links[li];
  double tmax = 0;
  bool any_release = false;
  double best_c = -1, best_f = -1;
  for (size_t i = 0; i < o.hits.size(); ++i) {
    if (o.hits[i].link != li) continue;
    CoverCase c = o.hits[i].c;
    const ImpactResult& r = results[i];
    c.max_compression_m = r.max_compression_m;
    c.peak_force_N = r.peak_force_N;
    c.force_limit_N = r.force_limit_N;
    c.approach_speed = r.approach_speed_m_per_s;
    c.damping = o.hits[i].io.law.damping;
    lr.cases.push_back(c);
    // the case's own warnings (e.g. a joint that swung far outside the small-rotation contact model,
    // a cover that bottomed out): the recommendation rests on them
    for (const auto& w : r.warnings)
      lr.notes.push_back("hit at " + fmtNum(c.distance) + " m, " + fmtNum(c.speed) + " m/s, " + fmtNum(c.mass) + " kg (" + c.strategy +
                         "): " + w);
    if (r.release_time_s >= 0) {
      any_release = true;
      tmax = std::max(tmax, r.approach_speed_m_per_s * (r.release_time_s + o.stop_time_s));
    }
    if (c.max_compression_m > best_c) {
      best_c = c.max_compression_m;
      lr.governing = c;
    }
    if (c.peak_force_N > best_f) {
      best_f = c.peak_force_N;
      lr.worst_force = c;
    }
  }
  if (any_release) lr.kinematic_thickness_m = tmax;
  lr.dynamic_compression_m = best_c;
  lr.recommended_thickness_m = std::max(tmax, best_c) / o.usable_ratio + o.margin_m;
  // The Kelvin-Voigt and Hunt-Crossley laws do not depend on the thickness until the cover bottoms
  // out, which the recommendation excludes by construction: the peak force at the recommended
  // thickness is the simulated one.
  lr.peak_force_at_recommended_N = best_f;
  lr.force_limit_N = lr.worst_force.force_limit_N;
  lr.force_ok = true;
  for (const auto& c : lr.cases) lr.force_ok = lr.force_ok && c.peak_force_N <= c.force_limit_N;
  if (lr.force_ok) return lr;
  const CoverCase& w = lr.worst_force;
  lr.first_touch_exceeds = w.damping * w.approach_speed > w.force_limit_N;
  lr.notes.push_back(lr.first_touch_exceeds
                         ? "no thickness of this material can satisfy the limit: the Kelvin-Voigt jump c*v at first touch (" +
                               fmtNum(w.damping * w.approach_speed) + " N) already exceeds it"
                         : "no thickness of this material can satisfy the limit: the peak force does not depend on the thickness");
  size_t wi = 0;
  for (size_t i = 0; i < o.hits.size(); ++i)
    if (o.hits[i].link == li && results[i].peak_force_N == best_f) {
      wi = i;
      break;
    }
  softestCover(robot, state, o, li, wi, tmax, lr);
  return lr;
}

/// pass: the force limit holds in every hit and the covers do not overlap.
void verdicts(CoverThicknessResult& res) {
  for (auto& lr : res.links) {
    bool fits = !lr.min_clearance_m || *lr.min_clearance_m >= 0;
    if (!fits)
      lr.notes.push_back("at the recommended thickness the covers of " + lr.clearance_pair + " overlap (configuration " +
                         std::to_string(lr.clearance_configuration) + ")");
    lr.verdict = lr.force_ok && fits ? "pass" : "fail";
  }
}

}  // namespace

CoverThicknessResult analyseCoverThickness(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o) {
  CoverThicknessResult res;
  res.usable_ratio = o.usable_ratio;
  res.margin = o.margin_m;
  const std::vector<ImpactResult> results = simulateHits(robot, state, o);
  for (size_t li = 0; li < o.links.size(); ++li) res.links.push_back(sizeLink(robot, state, o, li, results));
  if (o.clearance) checkClearance(robot, state, o, res);
  verdicts(res);
  return res;
}

}  // namespace hstool
