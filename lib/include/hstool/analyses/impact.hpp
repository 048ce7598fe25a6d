// `hs-tool impact`: a person (or a fixed barrier) hits a covered link; hybrid joints may release.
// Seed 000 sec. 2.2 (switching logic, contact model eq. 4-5), 4.2-4.3; seed 001 (moving base into a barrier).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/analyses/contact.hpp"
#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

enum class ImpactStrategy { Hybrid, Instant, Rigid };
enum class BaseMode { Braked, Driven, Free };
const char* toString(ImpactStrategy s);
const char* toString(BaseMode m);

/// The "impact" block as read (docs/formats.md). Dimensional fields carry their unit; the JSON keys
/// are the names without it (duration_s <- "duration", human_mass_kg <- "human" "mass", ...).
struct ImpactOptions {
  // where
  std::string link;                                        ///< contact link
  Eigen::Vector3d point_link = Eigen::Vector3d::Zero();    ///< contact point on the link's core, link frame
  Eigen::Vector3d normal_link = Eigen::Vector3d::UnitY();  ///< outward surface normal at the point, link frame
  std::optional<Eigen::Vector3d> normal_world;             ///< the same in the world at first touch (overrides normal_link)
  double distance_m = -1;                                  ///< distance along the link, when given that way
  // contact
  double cover_thickness_m = 0;
  ContactLaw law;                      ///< cover law; for Kelvin-Voigt the stiffness is the series stiffness
  double cover_stiffness_N_per_m = 0;  ///< the cover alone
  double body_stiffness_N_per_m = 0;   ///< body region in series (0 = rigid body)
  /// The cover's usable compression t_c (m): the compression of the cover itself at which it is solid
  /// (default its thickness). The law's bottom_compression is the delta at which the cover reaches it.
  double usable_compression_m = 0;
  bool usable_compression_given = false;  ///< else the thickness: warned about past 70 % of it (foams densify)
  /// The stiffness (N/m) added past the bottoming kink: the body's tissue against the link's hard
  /// core ("bottom_stiffness"; default the body stiffness in series, else kHardBodyStiffness).
  double bottom_stiffness_N_per_m = 0;
  std::string bottom_stiffness_source;       ///< where it came from (the output's bottom_stiffness_source)
  bool bottom_stiffness_is_default = false;  ///< the hard default: warned about when the cover bottoms out
  // other party
  bool barrier = false;
  double human_mass_kg = 0;
  double human_speed_m_per_s = 0;       ///< toward the link
  std::string body_region;              ///< ISO/TS 15066 region id ("" = none)
  std::string body_area;                ///< specific area for the pressure check
  double contact_area_cm2 = 0;          ///< > 0 enables the pressure check
  double pressure_limit_N_per_cm2 = 0;  ///< transient, of body_area (0 = none)
  bool contact_not_permitted = false;   ///< the region permits no transient contact (skull, face)
  // what the robot does
  ImpactStrategy strategy = ImpactStrategy::Rigid;
  int release_joint = -1;        ///< joint index that the clutch opens (strategy hybrid/instant)
  double detection_delay_s = 0;  ///< from first touch to the release command
  BaseMode base_mode = BaseMode::Braked;
  bool gravity_compensation = true;  ///< compliant joints' servos cancel g(q) (they hold their set-point)
  /// "held_joints": false = "locked" (a held joint does not move: the servo's infinite stiffness, the
  /// upper bound of the force); true = "backdriven": a held joint WITH a drive moves with its links'
  /// inertia plus the drive's reflected inertia, its servo's reaction over the contact neglected
  /// (ISO/TS 15066's free-mass view; a lower estimate than locked). Held joints without a drive stay
  /// locked either way. A hybrid joint's drive is disconnected when its clutch opens.
  bool held_backdriven = false;
  // verdict
  double force_limit_N = 50;
  std::string force_limit_source = "seed000-pain";
  /// ISO/TS 15066 quasi-static force limit F_QS of the region named by "force_limit":
  /// "iso15066:<region>" against a barrier (0 = none): a push against a fixed barrier is quasi-static
  /// contact, so the force after the first transient is held to F_QS and the first peak to the
  /// transient limit (force_limit_N).
  double quasi_static_limit_N = 0;
  /// the region of "force_limit" permits no transient contact (skull/forehead, face) and the other party
  /// is a barrier: force_limit_N = quasi_static_limit_N = F_QS holds the whole contact
  bool quasi_static_only = false;
  // integration
  double duration_s = 3.0;     ///< upper bound on the simulated time
  double settle_time_s = 0.1;  ///< of zero force after separation that ends the run
  double accuracy = 1e-7;      ///< integrator relative accuracy
  double max_step_s = 0;       ///< largest integrator step (= sample spacing); 0 = automatic
  /// "auto": the reduced 2-DOF integrator when the hit allows it (at most the released revolute joint
  /// free, base braked or fixed, a person, nothing else moving at touch), else Simbody; "simbody",
  /// "reduced" force one (reduced refuses a scenario it cannot represent).
  std::string integrator = "auto";
  std::string source_file;  ///< the scenario file (for messages)
};

/// The hard default of the stiffness past a bottomed-out cover when no body region (or stiffness) is
/// given: the largest effective spring constant K of ISO/TS 15066 Table A.2 (skull/forehead,
/// 150 N/mm), the stiffest body the hard core can meet (the safe side: the highest force).
double hardBodyStiffnessNperM();

/// Reads the scenario's "impact" block (errors name the scenario file and /impact/...).
ImpactOptions parseImpactOptions(const Scenario& sc);
/// The same for `block` in place of the scenario's own "impact" block (a sweep point's overrides
/// applied to a copy of it, the scenario and robot parsed once for the sweep).
ImpactOptions parseImpactOptions(const Scenario& sc, const Json& block);

struct JointImpact {
  std::string name;
  std::string role;  ///< held, blocked, released, passive, compliant
  bool revolute = true;
  double peak_torque = 0;    ///< |tau| max over the run, N m (or N)
  double max_excursion = 0;  ///< max |q - q0| while in contact, rad (or m)
};

struct ImpactSeries {
  std::vector<double> t, force, compression;
  std::vector<std::vector<double>> q, qdot;  ///< per sample, per arm joint
};

/// Written in place of an effective (or, against a barrier, reduced) mass or energy when the robot
/// cannot move along the contact normal: the mass is unbounded (docs/formats.md).
extern const char* const kArmDoesNotYield;

struct ImpactResult {
  std::string link, strategy, law, released_joint;
  double contact_distance_m = -1;
  /// The first local maximum of the contact force (seed 001's "impulse force"), refined between samples.
  double first_peak_N = 0, time_of_first_peak_s = 0;
  /// The largest force in the run; at the end of the window when the run ended by `duration` while
  /// the force was still rising (peak_at_end_of_window): then it bounds nothing.
  double peak_force_N = 0, time_of_peak_s = 0;
  bool peak_at_end_of_window = false;
  bool force_rising_at_end = false;  ///< the run ended by `duration` with the force still rising
  /// the first local maximum is the Kelvin-Voigt damping jump c v at t = 0 (when c^2 > k mu the force
  /// falls from touch on), not an inertial impulse peak like seed 001's
  bool first_peak_at_touch = false;
  bool in_contact_at_end = false;  ///< the force is > 0 at the last sample (with ended_by "duration": verdict fail)
  /// The approach speed along the normal that velocity-servoed motions sustain for the whole run (a
  /// driven base, held joints moving at touch; m/s); driven_into_contact when it is > 0: the drive
  /// keeps closing the gap, the force has no upper bound and the verdict is fail however the run ended.
  double drive_approach_speed_m_per_s = 0;
  bool driven_into_contact = false;
  /// impulse / contact duration (seed 001's "average contact force"); for a driven push it depends on
  /// the window (duration)
  double mean_force_N = 0;
  double impulse_Ns = 0, contact_duration_s = 0;
  /// Against a barrier (quasi-static contact): the largest force after the transient window, which
  /// runs from the first peak to the first local minimum after it or half a contact period later
  /// (pi sqrt(mu / k); Hunt-Crossley: 3 d_max / v), whichever comes first (quasi_static_from_s);
  /// 0 when the contact is over by then. nullopt for a person (transient contact).
  std::optional<double> quasi_static_force_N;
  double quasi_static_from_s = -1;  ///< the end of the transient window (barrier only)
  double quasi_static_limit_N = 0;  ///< F_QS when the verdict uses it (0: not used)
  std::string contact_type;         ///< "transient" (a person) or "quasi-static" (a barrier)
  std::string verdict_basis;        ///< what the verdict compared, in words
  double max_compression_m = 0, cover_thickness_m = 0;
  /// The cover's compression reached its usable compression (max_compression_m >= bottoming_compression_m):
  /// the force past it is the continued law with bottom_stiffness_N_per_m (a warning; the verdict is
  /// the force's, see docs/formats.md).
  bool bottomed_out = false;
  double bottoming_compression_m = 0;   ///< delta at which the cover is solid (t_c; with a body in series t_c k_c / k_s)
  double bottom_stiffness_N_per_m = 0;  ///< added past it (N/m)
  std::string bottom_stiffness_source;
  double time_above_limit_s = 0, force_limit_N = 0;
  std::string force_limit_source;
  bool contact_permitted = true;
  std::string body_region, body_area;
  double body_stiffness_N_per_m = 0, contact_area_cm2 = 0, peak_pressure_N_per_cm2 = 0, pressure_limit_N_per_cm2 = 0;
  bool pass = true;
  double approach_speed_m_per_s = 0;
  // The approach's masses and energies, twice: with the joints as they are at first touch (a hybrid
  // joint still held: what the person meets first; ISO/TS 15066 comparisons use these) and after the
  // release (the released joint free; the same as at touch when nothing is released or the release is
  // instant). Reduced mass mu = m_H m_e / (m_H + m_e) (a barrier: m_e); energy mu v^2 / 2 with v the
  // approach speed. nullopt: the robot does not yield along the normal (unbounded; against a barrier
  // the reduced mass and energy too).
  std::optional<double> effective_mass_at_touch_kg, reduced_mass_at_touch_kg, energy_at_touch_J;
  std::optional<double> effective_mass_after_release_kg, reduced_mass_after_release_kg, energy_after_release_J;
  double release_time_s = -1;  ///< when the clutch opened (-1: never)
  std::vector<JointImpact> joints;
  std::string integrator, ended_by;
  double accuracy = 0, max_step_s = 0, end_time_s = 0;
  long steps = 0;
  ImpactSeries series;
  std::vector<std::string> warnings;  ///< in the JSON output ("warnings") and on stderr: model limits the run came close to
};

ImpactResult analyseImpact(const RobotModel& robot, const RobotState& state, const ImpactOptions& o);

// Writers (writers.cpp; docs/formats.md, "impact"): the JSON object, the streamed CSV row and its
// header (one column per joint), the time series (t, force, compression, q and qdot per joint), the
// force plot.
OJson toJson(const ImpactResult& r);
std::vector<std::string> csvHeader(const ImpactResult& r);
std::vector<Table::Cell> csvRow(const ImpactResult& r);
std::string seriesCsv(const ImpactResult& r, const RobotModel& robot);
std::string plotSvg(const ImpactResult& r);

}  // namespace hstool
