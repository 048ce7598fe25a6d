#include "hstool/analyses/speed_limit.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "hstool/analyses/contact.hpp"
#include "hstool/core/error.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

SpeedLimitOptions parseSpeedLimitOptions(const Scenario& sc) {
  const RobotModel& r = sc.robot;
  SpeedLimitOptions o;
  o.file = sc.file;
  Json empty = Json::object();
  auto it = sc.blocks.find("speed_limit");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/speed_limit");
  v.requireObject();
  if (auto pts = v.get("points")) {
    o.points_given = true;
    if (pts->size() == 0) pts->fail("give at least one point");
    for (size_t i = 0; i < pts->size(); ++i) {
      JsonView p = (*pts)[i];
      p.requireObject();
      SpeedPoint sp;
      sp.name = p.string("name", "");
      if (p.has("link")) {
        sp.link = p.string("link");
        if (r.linkIndex(sp.link) < 0) p.failKey("link", unknownName("link", sp.link, r.linkNames()));
        bool hd = p.has("distance"), hx = p.has("xyz");
        if (hd == hx) p.fail("give the point as \"distance\" (m along the link's x axis) or \"xyz\" (link frame)");
        sp.point_link = hd ? Eigen::Vector3d(p.number("distance", Check::NonNegative), 0, 0) : *p.vec3("xyz");
        if (hd) {
          double len = r.links[static_cast<size_t>(r.linkIndex(sp.link))].shape.extentX();
          if (len > 0 && sp.point_link.x() > len + 1e-12)
            p.failKey("distance", "the point is beyond the link: " + fmtNum(sp.point_link.x()) + " m > length " + fmtNum(len) + " m");
        }
        if (sp.name.empty()) sp.name = sp.link;
      } else {
        if (!r.tool) p.fail("the robot has no tool point: give \"link\" and \"xyz\"");
        if (p.has("xyz") || p.has("distance")) p.fail("a point without \"link\" is the tool point; give \"link\" to place another");
        sp.link = r.tool->link;
        sp.point_link = r.tool->offset.p;
        if (sp.name.empty()) sp.name = "tool";
      }
      if (auto n = p.vec3("normal_world")) {
        double nn = n->norm();
        if (std::abs(nn - 1) > 1e-6) p.failKey("normal_world", "must be a unit vector (norm " + fmtNum(nn) + ")");
        sp.normal_world = *n / nn;
      }
      sp.use_cover = p.boolean("cover", true);
      p.finish();
      o.points.push_back(sp);
    }
  } else {
    if (!r.tool) v.fail("the robot has no tool point: give \"points\"");
    o.points.push_back({"tool", r.tool->link, r.tool->offset.p, std::nullopt, true});
  }
  if (auto rg = v.get("regions")) {
    if (rg->size() == 0) rg->fail("give at least one body region");
    for (size_t i = 0; i < rg->size(); ++i) {
      std::string id = (*rg)[i].string();
      const BodyRegion* b = findBodyRegion(id);
      if (!b) (*rg)[i].fail(unknownName("body region", id, bodyRegionIds()));
      o.regions.push_back(b);
    }
  } else {
    for (const auto& b : isoBodyRegions()) o.regions.push_back(&b);
  }
  if (v.has("contact_area_cm2")) o.contact_area_cm2 = v.number("contact_area_cm2", Check::Positive);
  o.payload_kg = v.number("payload_kg", 0.0, Check::NonNegative);
  if (auto lk = v.get("locked")) {
    for (size_t i = 0; i < lk->size(); ++i) {
      std::string n = (*lk)[i].string();
      int j = r.jointIndex(n);
      if (j < 0) (*lk)[i].fail(unknownName("joint", n, r.jointNames()));
      o.locked_joints.push_back(j);
    }
  }
  o.base_free = v.boolean("base_free", false);
  if (o.base_free && !r.base.moving()) v.failKey("base_free", "the robot's base is fixed");
  v.finish();
  return o;
}

namespace {
double vmax(double F, double mu, double k) { return F / std::sqrt(mu * k); }  // ISO/TS 15066 A.3

/// The covered limit: the A.3 energy balance with the cover (k_c, thickness t) in series with the body
/// (k_b), allowing the cover to bottom out at F_b = k_c t, after which the body spring alone continues:
///   F_lim <= F_b:  v = F_lim / sqrt(mu k_s)
///   F_lim >  F_b:  1/2 mu v^2 = F_b^2/(2 k_s) + (F_lim^2 - F_b^2)/(2 k_b)
/// and the cover's damping jump at first touch, c v <= F_lim. Returns v and which bound governs.
std::pair<double, TransientLimit::CoveredBy> coveredLimit(double F, double mu, const Cover& c, double kb) {
  const double ks = seriesStiffness(c.stiffness, kb), Fb = c.stiffness * c.thickness;
  double v = F <= Fb ? F / std::sqrt(mu * ks) : std::sqrt((Fb * Fb / ks + (F * F - Fb * Fb) / kb) / mu);
  TransientLimit::CoveredBy by = F <= Fb ? TransientLimit::CoveredBy::Force : TransientLimit::CoveredBy::ForceBottomedOut;
  if (c.damping > 0 && F / c.damping < v) {
    v = F / c.damping;
    by = TransientLimit::CoveredBy::Damping;
  }
  return {v, by};
}
}  // namespace

TransientLimit transientLimit(const BodyRegion& b, const std::optional<double>& mR, const Cover* cover, double contact_area_cm2) {
  TransientLimit l;
  l.mu_kg = mR ? 1.0 / (1.0 / b.m_H_kg + 1.0 / *mR) : b.m_H_kg;  // A.3 reduced mass
  l.k_body_N_per_m = b.kNperM();
  if (cover) {
    l.k_covered_N_per_m = seriesStiffness(cover->stiffness, l.k_body_N_per_m);
    l.bottom_out_force_N = cover->stiffness * cover->thickness;
  }
  if (!b.transientPermitted()) return l;
  const double F = *b.f_transient_N;
  l.v_max_bare = vmax(F, l.mu_kg, l.k_body_N_per_m);
  if (cover) {
    auto [vc, by] = coveredLimit(F, l.mu_kg, *cover, l.k_body_N_per_m);
    l.v_max_covered = vc;
    l.covered_by = by;
  }
  l.v_max = l.v_max_covered ? l.v_max_covered : l.v_max_bare;
  if (contact_area_cm2 > 0) {
    const double Fp = *b.pTransient(b.weakestArea()) * contact_area_cm2;  // p_max A
    const double k_gov = l.k_covered_N_per_m.value_or(l.k_body_N_per_m);
    l.v_max_pressure = cover ? coveredLimit(Fp, l.mu_kg, *cover, l.k_body_N_per_m).first : vmax(Fp, l.mu_kg, k_gov);
    if (*l.v_max_pressure < *l.v_max) l.v_max = l.v_max_pressure;
  }
  // A.3: the energy transferred at the limit, 1/2 mu v_max^2 (= F^2/(2k) without bottoming out)
  l.energy_limit_J = 0.5 * l.mu_kg * *l.v_max * *l.v_max;
  return l;
}

std::string coveredLimitedByText(const TransientLimit& l) {
  switch (l.covered_by) {
    case TransientLimit::CoveredBy::Force:
      return "force";
    case TransientLimit::CoveredBy::ForceBottomedOut:
      return "force (cover bottoms out at " + fmtNum(l.bottom_out_force_N) + " N)";
    case TransientLimit::CoveredBy::Damping:
      return "damping jump c v at first touch";
    default:
      return "";
  }
}

IsoSimpleMass isoSimpleMass(const RobotModel& robot, const std::vector<int>& locked_joints, bool base_free) {
  // The standard's simple estimate m_R = M/2 + m_L, M = mass of the moving parts: the links with a
  // free (not locked) joint on their chain to the base.
  IsoSimpleMass m;
  for (const auto& l : robot.links) {
    bool moves = false;
    for (int j : robot.chainToBase(robot.jointOfChild(l.name)))
      moves = moves || std::find(locked_joints.begin(), locked_joints.end(), j) == locked_joints.end();
    // a scenario's payload (merged into the tool link, issue 17) is the standard's m_L, not part of M
    const double m_payload = robot.payload && robot.payload->link == l.name ? robot.payload->mass : 0.0;
    if (moves || base_free) {
      m.moving_kg += l.mass - m_payload;  // a free base carries every link
      m.payload_kg += m_payload;
    }
  }
  if (base_free) m.moving_kg += robot.base.mass;  // and itself (review of issue 14, finding 9)
  return m;
}

SpeedLimitAnalysis::SpeedLimitAnalysis(const RobotModel& robot, const SpeedLimitOptions& o)
    : robot_(robot), o_(o), mb_(std::make_unique<Multibody>(robot)) {
  const IsoSimpleMass m = isoSimpleMass(robot, o.locked_joints, o.base_free);
  moving_mass_ = m.moving_kg;
  payload_mass_ = m.payload_kg;
}

SpeedLimitAnalysis::~SpeedLimitAnalysis() = default;

std::vector<SpeedLimitRow> SpeedLimitAnalysis::rows(const RobotState& state, int si, bool in_trajectory) {
  const RobotModel& robot = robot_;
  const SpeedLimitOptions& o = o_;
  Multibody& mb = *mb_;
  std::vector<SpeedLimitRow> out;
  mb.setState(state);
  for (size_t pi = 0; pi < o.points.size(); ++pi) {
    const SpeedPoint& p = o.points[pi];
    Eigen::Vector3d vel = mb.pointVelocityInWorld(p.link, p.point_link);
    Eigen::Vector3d u;
    const std::string row_text = in_trajectory ? " in trajectory row " + std::to_string(si + 1) : std::string();
    if (p.normal_world)
      u = *p.normal_world;
    else if (vel.norm() > 1e-12)
      u = vel.normalized();
    else if (o.points_given)
      throw InputError(o.file, "/speed_limit/points/" + std::to_string(pi),
                       "point '" + p.name + "' is at rest" + row_text + ": give \"normal_world\" for its contact direction");
    else
      throw InputError(
          o.file, "",
          "the tool point (the default speed-limit point) is at rest" + row_text +
              ": give the robot a velocity (qdot) or a scenario with \"speed_limit\": {\"points\": [{\"normal_world\": [x, y, z]}]}");
    std::optional<double> mR = mb.effectiveMassAt(p.link, p.point_link, u, o.locked_joints, o.base_free);
    // !mR: no joint can move the point along u; the robot is a wall there and the person's mass
    // alone is the reduced mass (review of issue 14, finding 9: was an error)
    const Link& link = robot.links[static_cast<size_t>(robot.linkIndex(p.link))];
    const std::optional<Cover>& cover = p.use_cover ? link.cover : std::nullopt;
    for (const BodyRegion* b : o.regions) {
      SpeedLimitRow row;
      row.sample = si;
      row.point = p.name;
      row.region = b->id;
      if (mR) row.m_R_kg = *mR + o.payload_kg;
      row.m_R_simple_kg = moving_mass_ / 2 + payload_mass_ + o.payload_kg;  // ISO/TS 15066 A.3: M/2 + m_L
      row.m_H_kg = b->m_H_kg;
      const TransientLimit l = transientLimit(*b, row.m_R_kg, cover ? &*cover : nullptr, o.contact_area_cm2);
      row.mu_kg = l.mu_kg;
      row.k_body_N_per_m = l.k_body_N_per_m;
      row.k_covered_N_per_m = l.k_covered_N_per_m;
      row.speed_m_per_s = vel.dot(u);
      row.energy_J = 0.5 * row.mu_kg * row.speed_m_per_s * row.speed_m_per_s;
      if (!b->transientPermitted()) {
        row.verdict = row.speed_m_per_s > 0 ? "not-permitted" : "pass";
      } else {
        row.f_transient_N = b->f_transient_N;
        row.v_max_bare = l.v_max_bare;
        row.v_max_covered = l.v_max_covered;
        row.covered_limited_by = coveredLimitedByText(l);
        row.v_max_pressure = l.v_max_pressure;
        row.v_max = l.v_max;
        row.energy_limit_J = l.energy_limit_J;
        row.verdict = row.speed_m_per_s <= *row.v_max ? "pass" : "fail";
      }
      out.push_back(row);
    }
  }
  return out;
}

SpeedLimitResult analyseSpeedLimit(const RobotModel& robot, const std::vector<RobotState>& states, const SpeedLimitOptions& o) {
  SpeedLimitResult res;
  SpeedLimitAnalysis a(robot, o);
  for (size_t si = 0; si < states.size(); ++si)
    for (auto& row : a.rows(states[si], static_cast<int>(si), states.size() > 1)) {
      if (row.verdict != "pass") res.any_fail = true;
      res.rows.push_back(std::move(row));
    }
  return res;
}

TrajectoryReader::TrajectoryReader(const std::string& path, const RobotModel& robot, const RobotState& base, bool allow_segment)
    : robot_(robot),
      base_(base),
      csv_(std::make_unique<CsvReader>(path, "t_s,q_<joint>,...,qdot_<joint>,... (t_s and qdot optional)")),
      t_prev_(-std::numeric_limits<double>::infinity()) {
  CsvReader& csv = *csv_;
  const std::vector<std::string>& header = csv.header();
  const size_t n = robot.joints.size();
  qcol_.assign(n, -1);
  qdcol_.assign(n, -1);
  for (size_t c = 0; c < header.size(); ++c) {
    bool known = false;
    for (size_t j = 0; j < n; ++j) {
      for (auto [prefix, cols] : {std::pair<const char*, std::vector<int>*>{"q_", &qcol_}, {"qdot_", &qdcol_}})
        if (header[c] == prefix + robot.joints[j].name) {
          if ((*cols)[j] >= 0) csv.fail("column '" + header[c] + "' appears twice");
          (*cols)[j] = static_cast<int>(c);
          known = true;
        }
    }
    if (header[c] == "t_s") {
      if (tcol_ >= 0) csv.fail("column 't_s' appears twice");
      tcol_ = static_cast<int>(c);
      known = true;
    }
    if (allow_segment && header[c] == "segment") {
      if (segcol_ >= 0) csv.fail("column 'segment' appears twice");
      segcol_ = static_cast<int>(c);
      known = true;
    }
    if (!known)
      csv.fail("unknown column '" + header[c] + "'; expected q_<joint>, qdot_<joint>" + (allow_segment ? ", t_s or segment" : " or t_s"));
  }
  for (size_t j = 0; j < n; ++j)
    if (qcol_[j] < 0) csv.fail("missing column q_" + robot.joints[j].name);
}

TrajectoryReader::~TrajectoryReader() = default;

size_t TrajectoryReader::qdotColumns() const {
  return static_cast<size_t>(std::count_if(qdcol_.begin(), qdcol_.end(), [](int c) { return c >= 0; }));
}
const std::string& TrajectoryReader::segment() const {
  static const std::string none;
  return segcol_ >= 0 && !cells_.empty() ? cells_[static_cast<size_t>(segcol_)] : none;
}
int TrajectoryReader::line() const { return csv_->line(); }
const std::string& TrajectoryReader::path() const { return csv_->path(); }
void TrajectoryReader::fail(const std::string& message) const { csv_->fail(message); }

bool TrajectoryReader::next(RobotState& s) {
  CsvReader& csv = *csv_;
  if (!csv.next(cells_)) {
    if (rows_ == 0) csv.fail("no configurations after the header");
    return false;
  }
  ++rows_;
  if (tcol_ >= 0) {  // the time column is not used for the limits, but it must be a time
    const double t = csv.number(cells_, static_cast<size_t>(tcol_));
    if (t < t_prev_) csv.fail("t_s goes backwards (" + fmtNum(t) + " after " + fmtNum(t_prev_) + ")");
    t_prev_ = t;
  }
  s = base_;
  for (size_t j = 0; j < robot_.joints.size(); ++j) {
    const auto J = static_cast<Eigen::Index>(j);
    s.q[J] = csv.number(cells_, static_cast<size_t>(qcol_[j]));
    const JointLimits& L = robot_.joints[j].limits;
    if (s.q[J] < L.lower - 1e-12 || s.q[J] > L.upper + 1e-12)
      csv.fail("joint '" + robot_.joints[j].name + "' at " + fmtNum(s.q[J]) + " is outside its limits [" + fmtNum(L.lower) + ", " +
               fmtNum(L.upper) + "]");
    if (qdcol_[j] >= 0) s.qdot[J] = csv.number(cells_, static_cast<size_t>(qdcol_[j]));
  }
  return true;
}

std::vector<RobotState> readTrajectoryCsv(const std::string& path, const RobotModel& robot, const RobotState& base) {
  TrajectoryReader r(path, robot, base);
  std::vector<RobotState> out;
  RobotState s;
  while (r.next(s)) out.push_back(s);
  return out;
}

OJson toJson(const SpeedLimitRow& x) {
  OJson j;
  j["sample"] = x.sample;
  j["point"] = x.point;
  j["region"] = x.region;
  j["m_R_kg"] = optJson(x.m_R_kg);
  j["m_R_simple_kg"] = x.m_R_simple_kg;
  j["m_H_kg"] = x.m_H_kg;
  j["mu_kg"] = x.mu_kg;
  j["k_body_N_per_m"] = x.k_body_N_per_m;
  j["k_covered_N_per_m"] = optJson(x.k_covered_N_per_m);
  j["f_transient_N"] = optJson(x.f_transient_N);
  j["v_max_bare_m_per_s"] = optJson(x.v_max_bare);
  j["v_max_covered_m_per_s"] = optJson(x.v_max_covered);
  if (!x.covered_limited_by.empty()) j["covered_limited_by"] = x.covered_limited_by;
  j["v_max_pressure_m_per_s"] = optJson(x.v_max_pressure);
  j["v_max_m_per_s"] = optJson(x.v_max);
  j["energy_limit_J"] = optJson(x.energy_limit_J);
  j["speed_m_per_s"] = x.speed_m_per_s;
  j["energy_J"] = x.energy_J;
  j["verdict"] = x.verdict;
  if (x.verdict == "not-permitted" || !x.f_transient_N)
    j["note"] = "no transient contact permitted (ISO/TS 15066 Table A.2)";
  else if (!x.m_R_kg)
    j["note"] = "no joint can move the point along the contact direction: m_R infinite (null), mu = m_H";
  return j;
}

OJson toJson(const SpeedLimitResult& r) {
  OJson rows = OJson::array();
  for (const auto& x : r.rows) rows.push_back(toJson(x));
  OJson out;
  out["source"] = kIso15066Source;
  out["rows"] = rows;
  return out;
}

std::vector<std::string> speedLimitCsvHeader() {
  return {"sample",
          "point",
          "region",
          "m_R_kg",
          "m_R_simple_kg",
          "m_H_kg",
          "mu_kg",
          "k_body_N_per_m",
          "k_covered_N_per_m",
          "f_transient_N",
          "v_max_bare_m_per_s",
          "v_max_covered_m_per_s",
          "v_max_pressure_m_per_s",
          "v_max_m_per_s",
          "energy_limit_J",
          "speed_m_per_s",
          "energy_J",
          "verdict"};
}

std::vector<Table::Cell> speedLimitCsvRow(const SpeedLimitRow& x) {
  return {static_cast<double>(x.sample),
          x.point,
          x.region,
          optCell(x.m_R_kg),
          x.m_R_simple_kg,
          x.m_H_kg,
          x.mu_kg,
          x.k_body_N_per_m,
          optCell(x.k_covered_N_per_m),
          optCell(x.f_transient_N),
          optCell(x.v_max_bare),
          optCell(x.v_max_covered),
          optCell(x.v_max_pressure),
          optCell(x.v_max),
          optCell(x.energy_limit_J),
          x.speed_m_per_s,
          x.energy_J,
          x.verdict};
}

Table toTable(const SpeedLimitResult& r) {
  Table t;
  t.header = speedLimitCsvHeader();
  for (const auto& x : r.rows) t.rows.push_back(speedLimitCsvRow(x));
  return t;
}

}  // namespace hstool
