// The summary and the verdict of `hs-tool impact` from the sampled run: peaks (seed 001's "impulse
// force", the first local maximum, and the largest force), impulse, contact duration and mean force
// (seed 001's "average contact force"), the quasi-static force against a barrier (ISO/TS 15066
// quasi-static contact, Table A.2 F_QS), the verdict and its warnings.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "hstool/core/error.hpp"
#include "hstool/numerics/peaks.hpp"
#include "impact_internal.hpp"

namespace hstool::impact_detail {

namespace {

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

}  // namespace

/// Peaks, impulse, contact duration, time above the limit, mean force and the approach energies.
/// Returns the index of the first local maximum.
size_t summarisePeaks(const ImpactOptions& o, const ContactRun& run, double t_kink, ImpactResult& res) {
  const auto& T = res.series.t;
  const auto& Fv = res.series.force;
  const auto& dF = run.dF;
  const auto& dDelta = run.dDelta;
  const auto& raw = run.raw;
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
  res.peak_at_end_of_window =
      res.force_rising_at_end && static_cast<size_t>(std::max_element(Fv.begin(), Fv.end()) - Fv.begin()) + 1 == Fv.size();
  res.max_compression_m = std::max(0.0, refinedMaximum(T, res.series.compression, dDelta, t_kink).second);
  res.bottomed_out = res.max_compression_m >= o.law.bottom_compression;
  for (size_t k = 1; k < T.size(); ++k) {
    double dt = T[k] - T[k - 1], f0 = Fv[k - 1], f1 = Fv[k];
    res.impulse_Ns += 0.5 * (f0 + f1) * dt;
    // Time above a level, with the crossing found by linear interpolation. For the contact itself
    // the unclipped law value (continuous through the loss of contact) locates the crossing; the
    // clipped force would put it at the next sample.
    res.contact_duration_s += timeAbove(raw[k - 1], raw[k], 0.0, dt);
    if (!o.contact_not_permitted) res.time_above_limit_s += timeAbove(f0, f1, o.force_limit_N, dt);
  }
  if (run.exact_impulse_Ns) res.impulse_Ns = *run.exact_impulse_Ns;
  res.mean_force_N = res.contact_duration_s > 0 ? res.impulse_Ns / res.contact_duration_s : 0.0;
  // the approach energy, with the joints as at touch and after the release (named by their masses)
  const double v_app = res.approach_speed_m_per_s;
  if (res.reduced_mass_at_touch_kg) res.energy_at_touch_J = 0.5 * *res.reduced_mass_at_touch_kg * v_app * v_app;
  if (res.reduced_mass_after_release_kg) res.energy_after_release_J = 0.5 * *res.reduced_mass_after_release_kg * v_app * v_app;
  return k_first;
}

/// Against a barrier (quasi-static contact, ISO/TS 15066): the largest force after the transient
/// window, which runs from the first peak to the first local minimum after it or half a contact period
/// later, whichever comes first.
void quasiStaticForce(const ContactRun& run, size_t k_first, double t_kink, double half_period, ImpactResult& res) {
  const auto& T = res.series.t;
  const auto& Fv = res.series.force;
  const auto& dF = run.dF;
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

/// The verdict: a person is hit and pushed away (transient contact: the largest force against the
/// limit); a barrier clamps (ISO/TS 15066 quasi-static contact: with a named body region the first
/// peak against its transient limit and the force after that transient against F_QS).
void verdict(const ImpactOptions& o, ImpactResult& res) {
  res.contact_type = o.barrier ? "quasi-static" : "transient";
  if (o.barrier && o.quasi_static_only) {
    res.quasi_static_limit_N = o.quasi_static_limit_N;
    res.pass = res.peak_force_N <= o.quasi_static_limit_N;
    res.verdict_basis =
        "quasi-static contact (barrier) of a body region with no transient contact permitted, ISO/TS 15066: the whole "
        "contact, its first peak included, held to F_QS (peak_force_N <= quasi_static_limit_N)";
  } else if (o.barrier && o.quasi_static_limit_N > 0) {
    res.quasi_static_limit_N = o.quasi_static_limit_N;
    res.pass = res.first_peak_N <= o.force_limit_N && *res.quasi_static_force_N <= o.quasi_static_limit_N;
    res.verdict_basis =
        "quasi-static contact (barrier), ISO/TS 15066: first_peak_N <= force_limit_N (transient) and quasi_static_force_N <= "
        "quasi_static_limit_N";
  } else {
    res.pass = !o.contact_not_permitted && res.peak_force_N <= o.force_limit_N;
    res.verdict_basis = o.contact_not_permitted ? "no transient contact permitted for the body region"
                                                : "peak_force_N <= force_limit_N (the largest force of the run)";
  }
}

/// What makes the force unbounded or the run incomplete: a drive into the contact, a force still
/// rising or a contact still on at the end of the window, a cover bottomed out; the pressure check.
void verdictWarnings(const ImpactOptions& o, ImpactResult& res) {
  const auto& Fv = res.series.force;
  const std::string other = o.barrier ? "the barrier" : "the person";
  if (res.driven_into_contact) {
    // the drive keeps closing the gap: the contact force has no upper bound, whatever this window shows
    res.pass = false;
    res.verdict_basis = "unbounded: a drive (driven base or moving held joint) pushes the contact point on into " + other + " at " +
                        fmtNum(res.drive_approach_speed_m_per_s) + " m/s; the force grows without bound (" + res.verdict_basis + ")";
    res.warnings.push_back(
        std::string("a drive (") + (o.base_mode == BaseMode::Driven ? "the driven base" : "a held joint's set rate") +
        ") keeps moving the contact point toward " + other + " at " + fmtNum(res.drive_approach_speed_m_per_s) +
        " m/s whatever the force (driven_into_contact): the contact force has no upper bound" +
        (o.barrier ? "" : " once the person cannot give way (clamping)") +
        "; peak_force_N, mean_force_N and quasi_static_force_N depend on impact.duration and bound nothing; verdict fail");
  }
  if (res.force_rising_at_end) {
    res.pass = false;
    res.warnings.push_back("the run ended at duration = " + fmtNum(o.duration_s) + " s with the contact force still rising (" +
                           fmtNum(Fv.back()) + " N): the force is not bounded by this window" +
                           (res.peak_at_end_of_window ? " (peak_force_N is its end value)" : "") +
                           "; verdict fail (lengthen impact.duration; a base driven into a barrier pushes on without end)");
  } else if (res.ended_by == "duration" && res.in_contact_at_end) {
    res.pass = false;
    res.warnings.push_back(
        "the run ended at duration = " + fmtNum(o.duration_s) + " s still in contact (" + fmtNum(Fv.back()) +
        " N, falling; in_contact_at_end): the force after the window is unknown, and peak_force_N and mean_force_N cover "
        "this window only; verdict fail (lengthen impact.duration)");
  } else if (res.ended_by == "duration") {
    res.warnings.push_back("the run ended at duration = " + fmtNum(o.duration_s) + " s out of contact but less than settle_time = " +
                           fmtNum(o.settle_time_s) + " s after the contact was lost: a later contact is not covered");
  }
  if (res.bottomed_out) {
    // Past its usable compression the cover is solid: the law goes on with the body's stiffness added
    // (issue 17), so the force, the impulse and the verdict are those of the hit on the hard core.
    res.warnings.push_back("the cover bottomed out (compression " + fmtNum(res.max_compression_m) +
                           " m >= " + fmtNum(o.law.bottom_compression) + " m, usable compression " + fmtNum(o.usable_compression_m) +
                           " m of thickness " + fmtNum(o.cover_thickness_m) + " m): past it the person meets the link's hard core, " +
                           "the force law continues with " + fmtNum(o.bottom_stiffness_N_per_m) + " N/m added (" +
                           o.bottom_stiffness_source + ")");
    if (o.bottom_stiffness_is_default)
      res.warnings.push_back("no body region or stiffness given: the stiffness past the bottomed-out cover is the hard default " +
                             fmtNum(o.bottom_stiffness_N_per_m) +
                             " N/m (the stiffest region of ISO/TS 15066 Table A.2, skull/forehead: the safe side); give " +
                             "human.region or impact.bottom_stiffness for the body part that is hit");
  }
  // review of issue 17, finding 5: a foam densifies at about 70 % strain (cover-thickness's usable_ratio),
  // so with the thickness taken as usable the bottoming may come earlier than modelled
  if (!res.bottomed_out && !o.usable_compression_given && o.cover_thickness_m > 0 && res.max_compression_m > 0.7 * o.law.bottom_compression)
    res.warnings.push_back(
        "the cover was compressed to " + fmtNum(std::round(100 * res.max_compression_m / o.law.bottom_compression)) +
        " % of its usable compression (its thickness, by default): foams densify at about 70 % strain (cover-thickness's "
        "usable_ratio), past which the force rises steeply; give impact.cover.usable_compression for this cover");
  if (o.contact_area_cm2 > 0) {
    res.peak_pressure_N_per_cm2 = res.peak_force_N / o.contact_area_cm2;  // uniform over the contact area
    if (o.pressure_limit_N_per_cm2 > 0 && res.peak_pressure_N_per_cm2 > o.pressure_limit_N_per_cm2) res.pass = false;
  }
}

/// The joints' peak loads and excursions (with their roles) and the small-rotation warning.
namespace {

/// What the backdriven model leaves out (issue 17): the servos' reaction and the drives' Coulomb
/// friction, both of which would stiffen the arm, so the force can be lower than on the robot.
void driveWarnings(const RobotModel& robot, const Roles& roles, ImpactResult& res) {
  if (!roles.anyBackdriven()) return;
  std::string names;
  for (size_t j = 0; j < robot.joints.size(); ++j)
    if (roles.backdriven[j]) names += (names.empty() ? "'" : ", '") + robot.joints[j].name + "'";
  res.warnings.push_back("held_joints = backdriven: joint(s) " + names +
                         " move with their drives' reflected inertia and their servos' reaction over the contact is neglected, so the "
                         "force can be lower than on the robot (held_joints = locked is the upper bound)");
  for (size_t j = 0; j < robot.joints.size(); ++j)
    if (roles.backdriven[j] && robot.joints[j].drive->friction > 0)
      res.warnings.push_back("joint '" + robot.joints[j].name + "': its drive's Coulomb friction " +
                             fmtNum(robot.joints[j].drive->friction) +
                             " N m is not simulated (it would resist the backdriving and raise the force)");
}

}  // namespace

void jointSummary(const RobotModel& robot, const Roles& roles, const ContactRun& run, ImpactResult& res) {
  const size_t nj = robot.joints.size();
  const auto& role = roles.role;
  const auto& peak_tau = run.peak_tau;
  const auto& excursion = run.excursion;
  const auto& Fv = res.series.force;
  for (size_t j = 0; j < nj; ++j) {
    const std::string r = std::string(toString(role[j])) + (roles.backdriven[j] ? " (backdriven)" : "");
    res.joints.push_back({robot.joints[j].name, r, robot.joints[j].type == JointType::Revolute, peak_tau[j], excursion[j]});
  }
  driveWarnings(robot, roles, res);
  // The contact is a material point of the link against a plane moving along the world-fixed normal
  // (the small-rotation reading of seed 000 eq. 4-5); say so when a joint swung far during contact.
  for (const auto& jt : res.joints)
    if (jt.revolute && jt.max_excursion > 0.35)
      res.warnings.push_back("joint '" + jt.name + "' turned " + fmtNum(std::round(jt.max_excursion * 180 / M_PI)) +
                             " deg while in contact: the contact model (fixed contact point, world-fixed normal) assumes small rotations");
  for (double x : Fv)
    if (!std::isfinite(x)) throw AnalysisError("non-finite contact force in the simulation");
}

}  // namespace hstool::impact_detail
