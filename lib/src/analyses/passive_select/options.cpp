// passive-select: the scenario's "passive_select" block read and validated (docs/formats.md).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {

/// The contact point: the block's "contact", else the impact block's (when it names a distance).
void readContact(const Scenario& sc, JsonView& v, const Json* imp, PassiveSelectOptions& o) {
  const RobotModel& r = sc.robot;
  if (auto c = v.get("contact")) {
    c->requireObject();
    o.contact_link = c->string("link");
    if (r.linkIndex(o.contact_link) < 0) c->failKey("link", unknownName("link", o.contact_link, r.linkNames()));
    o.contact_distance_m = c->number("distance", Check::NonNegative);
    c->finish();
  } else if (imp) {
    ImpactOptions io = parseImpactOptions(sc);  // validates the block (file and path in its errors)
    if (io.distance_m >= 0) {
      o.contact_link = io.link;
      o.contact_distance_m = io.distance_m;
    }
  }
}

/// The candidate joints (default: all) and the largest set size (the command line wins).
void readCandidates(const Scenario& sc, JsonView& v, int max_passive_cli, PassiveSelectOptions& o) {
  const RobotModel& r = sc.robot;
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
}

/// The given wrench [F; T] (the command line wins); at most 1e6 N or N m per component
/// (docs/formats.md, Ranges): beyond, the response overflows.
void readWrench(JsonView& v, const std::vector<double>& wrench_cli, PassiveSelectOptions& o) {
  if (auto w = v.numbers("wrench", 6)) {
    for (size_t i = 0; i < 6; ++i)
      if (std::abs((*w)[i]) > 1e6) v.child("wrench")[i].fail("must be at most 1e6 N or N m in magnitude (got " + fmtNum((*w)[i]) + ")");
    o.wrench = Eigen::Matrix<double, 6, 1>(w->data());
  }
  if (!wrench_cli.empty()) {  // the command line wins
    if (wrench_cli.size() != 6)
      throw InputError("--wrench", "", "expected 6 values fx,fy,fz,tx,ty,tz (N, N m), got " + std::to_string(wrench_cli.size()));
    for (double x : wrench_cli)
      if (std::abs(x) > 1e6)
        throw InputError("--wrench", "", "each component must be at most 1e6 N or N m in magnitude (got " + fmtNum(x) + ")");
    o.wrench = Eigen::Matrix<double, 6, 1>(wrench_cli.data());
  }
}

/// The explicit unit wrenches of the worst case, by name (world axes), each once.
void readWorstCaseWrenches(JsonView& v, PassiveSelectOptions& o) {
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
}

/// A number within [lo, hi] (the block's ranges, docs/formats.md).
double ranged(JsonView& v, const std::string& key, double def, double lo, double hi) {
  const double x = v.number(key, def);
  if (!(x >= lo && x <= hi)) v.child(key).fail("must be within " + fmtNum(lo) + " ... " + fmtNum(hi) + " (got " + fmtNum(x) + ")");
  return x;
}

/// The passive joints' residual friction (seed 004 eq. 12; off by default).
void readFriction(JsonView& v, PassiveFriction& f) {
  auto fr = v.get("passive_friction");
  if (!fr) return;
  fr->requireObject();
  f.viscous_Nms_per_rad = ranged(*fr, "viscous_Nms_per_rad", 0, 0, 1e6);
  f.coulomb_Nm = ranged(*fr, "coulomb_Nm", 0, 0, 1e6);
  f.static_Nm = fr->get("static_Nm") ? ranged(*fr, "static_Nm", 0, 0, 1e6) : -1;
  f.stribeck_velocity_rad_s = ranged(*fr, "stribeck_velocity_rad_s", 0.01, 1e-9, 1e3);
  f.sign_velocity_rad_s = ranged(*fr, "sign_velocity_rad_s", 1e-3, 1e-9, 1e3);
  fr->finish();
}

/// The online simulation (seed 004 sec. 4.2): the wrench sequence, the gains, the steps.
void readOnline(JsonView& v, OnlineOptions& on) {
  auto ov = v.get("online");
  if (!ov) return;
  ov->requireObject();
  if (auto sq = ov->get("sequence")) {
    static const std::vector<std::string> known = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    if (sq->size() == 0 || sq->size() > 1000) sq->fail("give 1 ... 1000 of \"Fx\", \"Fy\", \"Fz\", \"Mx\", \"My\", \"Mz\"");
    on.sequence.clear();
    for (size_t i = 0; i < sq->size(); ++i) {
      std::string n = (*sq)[i].string();
      if (std::find(known.begin(), known.end(), n) == known.end()) (*sq)[i].fail(unknownName("wrench component", n, known));
      on.sequence.push_back(n);
    }
  }
  on.magnitude = ranged(*ov, "magnitude", 1, 0, 1e6);
  on.segment_s = ranged(*ov, "segment_s", 1, 1e-3, 3600);
  on.kp = ranged(*ov, "kp", 100, 0, 1e8);
  on.kd = ranged(*ov, "kd", 20, 0, 1e6);
  on.step_s = ranged(*ov, "step_s", 1e-3, 1e-6, 0.1);
  on.sample_s = ranged(*ov, "sample_s", 0.01, 1e-6, 10);
  on.min_reduction = ranged(*ov, "min_reduction", 0, 0, 1);
  if (on.step_s > on.segment_s) ov->child("step_s").fail("must not exceed segment_s");
  if (on.sample_s < on.step_s) ov->child("sample_s").fail("must be at least step_s");
  const double steps = on.segment_s * static_cast<double>(on.sequence.size()) / on.step_s;
  if (steps > 1e6) ov->fail("too many steps (" + fmtNum(steps) + " > 1e6): raise step_s or shorten the sequence");
  const double samples = on.segment_s * static_cast<double>(on.sequence.size()) / on.sample_s;
  if (samples > 1e6) ov->fail("too many samples (" + fmtNum(samples) + " > 1e6): raise sample_s or shorten the sequence");
  readFriction(*ov, on.friction);
  ov->finish();
}

}  // namespace

PassiveSelectOptions parsePassiveSelectOptions(const Scenario& sc, int max_passive_cli, const std::vector<double>& wrench_cli) {
  const RobotModel& r = sc.robot;
  PassiveSelectOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("passive_select");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/passive_select");
  v.requireObject();
  const Json* imp = sc.blocks.count("impact") ? &sc.blocks.at("impact") : nullptr;
  readContact(sc, v, imp, o);
  o.l_lim_m = v.number("l_lim", 0.0, Check::NonNegative);
  readCandidates(sc, v, max_passive_cli, o);
  readWrench(v, wrench_cli, o);
  readWorstCaseWrenches(v, o);
  readOnline(v, o.online);
  o.online.file = sc.file;
  o.simulate = v.boolean("simulate", imp != nullptr && !o.contact_link.empty());
  if (o.simulate && !imp) v.failKey("simulate", "the simulated criterion needs the scenario's \"impact\" block");
  if (!r.tool) v.fail("the robot has no tool point (the wrench acts there)");
  v.finish();
  return o;
}

}  // namespace hstool
