// assess outputs: JSON (summary, per link and region, violations, segments, per sample) and CSV.
#include "hstool/analyses/assess.hpp"

namespace hstool {

namespace {

const char* const kMethod =
    "ISO/TS 15066 Annex A.3 transient contact at every sample: candidate points on the links' shapes, contact normal the "
    "worst one on bare points (n ∝ Q^-1 v, Q = P + E/m_H), the velocity direction on covered points, unless normal_world fixes it, m_R = "
    "1/(u^T J N (N^T M N)^-1 "
    "N^T J^T u) with the "
    "drives and payload in M, mu = (1/m_H + 1/m_R)^-1, v_max = F_transient / sqrt(mu k) (cover in series where the link has "
    "one), ratio = speed / v_max";

OJson vec(const Eigen::Vector3d& v) { return OJson::array({v.x(), v.y(), v.z()}); }

OJson optStr(const std::string& s) { return s.empty() ? OJson(nullptr) : OJson(s); }

OJson rowJson(const AssessResult& r, const AssessRow& x) {
  OJson j;
  if (x.sample < 0) return OJson(nullptr);
  const ContactPoint& p = r.points[static_cast<size_t>(x.point)];
  const BodyRegion& b = *r.regions[static_cast<size_t>(x.region)];
  j["sample"] = x.sample;
  j["t_s"] = x.t_s;
  j["point"] = p.name;
  j["link"] = p.link;
  j["region"] = b.id;
  j["ratio"] = x.ratio;
  j["ratio_iso_simple_m_R"] = x.ratio_iso_simple_m_R;
  j["speed_m_per_s"] = x.speed_m_per_s;
  j["v_max_m_per_s"] = optJson(x.limit.v_max);
  j["normal_world"] = vec(x.normal_world);
  j["m_R_kg"] = optJson(x.m_R_kg);
  j["m_H_kg"] = b.m_H_kg;
  j["mu_kg"] = x.limit.mu_kg;
  j["k_body_N_per_m"] = x.limit.k_body_N_per_m;
  j["k_covered_N_per_m"] = optJson(x.limit.k_covered_N_per_m);
  j["f_transient_N"] = optJson(b.f_transient_N);
  j["v_max_bare_m_per_s"] = optJson(x.limit.v_max_bare);
  j["v_max_covered_m_per_s"] = optJson(x.limit.v_max_covered);
  if (x.limit.covered_by != TransientLimit::CoveredBy::None) j["covered_limited_by"] = coveredLimitedByText(x.limit);
  j["v_max_pressure_m_per_s"] = optJson(x.limit.v_max_pressure);
  j["energy_J"] = x.energy_J;
  j["energy_limit_J"] = optJson(x.limit.energy_limit_J);
  if (!x.m_R_kg) j["note"] = "no joint can move the point along the contact normal: m_R infinite (null), mu = m_H";
  return j;
}

OJson pointsJson(const AssessResult& r) {
  OJson a = OJson::array();
  for (const auto& p : r.points) {
    OJson j;
    j["name"] = p.name;
    j["link"] = p.link;
    j["kind"] = p.kind;
    j["xyz_link_m"] = vec(p.xyz_link);
    j["cover"] = p.use_cover;
    j["normal_world"] = p.normal_world ? vec(*p.normal_world) : OJson(nullptr);
    OJson rg = OJson::array();
    for (int ri : p.regions) rg.push_back(r.regions[static_cast<size_t>(ri)]->id);
    j["regions"] = rg;
    a.push_back(j);
  }
  return a;
}

OJson summaryJson(const AssessResult& r) {
  OJson s;
  s["samples"] = r.samples;
  s["contact_points"] = r.points.size();
  s["max_ratio"] = r.max_ratio;
  s["speed_scale_factor"] = optJson(r.speed_scale_factor);
  s["m_R_iso_simple_kg"] = r.m_R_iso_simple_kg;
  s["max_ratio_iso_simple_m_R"] = r.max_ratio_iso_simple_m_R;
  s["speed_scale_factor_iso_simple_m_R"] = r.max_ratio_iso_simple_m_R > 0 ? OJson(1 / r.max_ratio_iso_simple_m_R) : OJson(nullptr);
  s["compliant"] = !r.any_violation();
  s["first_violation_t_s"] = optJson(r.first_violation_t_s);
  s["violation_samples"] = r.violation_samples;
  s["violation_intervals"] = r.violations.size();
  s["worst"] = rowJson(r, r.worst);
  if (!r.speed_scale_factor) s["note"] = "no candidate point moves toward a contact: every ratio is 0 (no scaling factor)";
  return s;
}

OJson perSampleJson(const AssessResult& r) {
  OJson a = OJson::array();
  for (const auto& sw : r.per_sample) {
    OJson j;
    j["sample"] = sw.sample;
    j["t_s"] = sw.t_s;
    if (!r.segments.empty()) j["segment"] = sw.segment;
    j["max_ratio"] = sw.worst.ratio;
    const bool any = sw.worst.sample >= 0;
    j["point"] = any ? OJson(r.points[static_cast<size_t>(sw.worst.point)].name) : OJson(nullptr);
    j["link"] = any ? OJson(r.points[static_cast<size_t>(sw.worst.point)].link) : OJson(nullptr);
    j["region"] = any ? OJson(r.regions[static_cast<size_t>(sw.worst.region)]->id) : OJson(nullptr);
    j["speed_m_per_s"] = sw.worst.speed_m_per_s;
    j["v_max_m_per_s"] = any ? optJson(sw.worst.limit.v_max) : OJson(nullptr);
    j["m_R_kg"] = any ? optJson(sw.worst.m_R_kg) : OJson(nullptr);
    a.push_back(j);
  }
  return a;
}

OJson intervalsJson(const AssessResult& r) {
  OJson a = OJson::array();
  for (const auto& iv : r.violations) {
    OJson j;
    j["t_start_s"] = iv.t_start_s;
    j["t_end_s"] = iv.t_end_s;
    j["sample_start"] = iv.sample_start;
    j["sample_end"] = iv.sample_end;
    j["max_ratio"] = iv.worst.ratio;
    j["worst"] = rowJson(r, iv.worst);
    a.push_back(j);
  }
  return a;
}

OJson segmentsJson(const AssessResult& r) {
  OJson a = OJson::array();
  for (const auto& s : r.segments) {
    OJson j;
    j["segment"] = s.name;
    j["sample_start"] = s.sample_start;
    j["sample_end"] = s.sample_end;
    j["t_start_s"] = s.t_start_s;
    j["t_end_s"] = s.t_end_s;
    j["max_ratio"] = s.max_ratio;
    j["speed_scale_factor"] = optJson(s.speed_scale_factor);
    a.push_back(j);
  }
  return a;
}

}  // namespace

OJson toJson(const AssessResult& r) {
  OJson out;
  out["source"] = kIso15066Source;
  out["method"] = kMethod;
  out["robot"] = r.robot;
  out["scenario"] = r.scenario;
  out["trajectory"] = optStr(r.trajectory);
  out["velocity_source"] = r.velocity_source;
  out["spacing_m"] = r.spacing_m;
  OJson rg = OJson::array();
  for (const auto* b : r.regions) rg.push_back(b->id);
  out["regions"] = rg;
  out["summary"] = summaryJson(r);
  out["warnings"] = r.warnings;
  out["links_not_covered"] = r.links_not_covered;
  OJson gap;
  for (const auto& [link, g] : r.gap_m) gap[link] = g;
  out["point_gap_m"] = gap.is_null() ? OJson::object() : gap;
  out["per_link_region"] = OJson::array();
  for (const auto& e : r.per_link_region) {
    OJson j;
    j["link"] = e.link;
    j["region"] = r.regions[static_cast<size_t>(e.region)]->id;
    j["max_ratio"] = e.worst.ratio;
    j["worst"] = rowJson(r, e.worst);
    out["per_link_region"].push_back(j);
  }
  out["violations"] = intervalsJson(r);
  out["segments"] = segmentsJson(r);
  out["contact_points"] = pointsJson(r);
  out["per_sample"] = perSampleJson(r);
  return out;
}

Table toTable(const AssessResult& r) {
  Table t;
  t.header = {"sample", "t_s"};
  if (!r.segments.empty()) t.header.push_back("segment");
  for (const char* h : {"max_ratio", "point", "link", "region", "speed_m_per_s", "v_max_m_per_s", "m_R_kg"}) t.header.push_back(h);
  for (const auto* b : r.regions) t.header.push_back("max_ratio_" + b->id);
  for (const auto& sw : r.per_sample) {
    std::vector<Table::Cell> row = {static_cast<double>(sw.sample), sw.t_s};
    if (!r.segments.empty()) row.push_back(sw.segment);
    const bool any = sw.worst.sample >= 0;
    row.push_back(sw.worst.ratio);
    row.push_back(any ? r.points[static_cast<size_t>(sw.worst.point)].name : std::string());
    row.push_back(any ? r.points[static_cast<size_t>(sw.worst.point)].link : std::string());
    row.push_back(any ? r.regions[static_cast<size_t>(sw.worst.region)]->id : std::string());
    row.push_back(sw.worst.speed_m_per_s);
    row.push_back(any ? optCell(sw.worst.limit.v_max) : optCell(std::nullopt));
    row.push_back(any ? optCell(sw.worst.m_R_kg) : optCell(std::nullopt));
    for (double m : sw.region_max_ratio) row.push_back(m);
    t.rows.push_back(row);
  }
  return t;
}

std::vector<std::string> assessRowCsvHeader() {
  return {"sample",
          "t_s",
          "point",
          "link",
          "region",
          "ratio",
          "speed_m_per_s",
          "v_max_m_per_s",
          "m_R_kg",
          "mu_kg",
          "v_max_bare_m_per_s",
          "v_max_covered_m_per_s",
          "energy_J",
          "energy_limit_J"};
}

std::vector<Table::Cell> assessRowCsv(const AssessResult& r, const AssessRow& x) {
  return {static_cast<double>(x.sample),
          x.t_s,
          r.points[static_cast<size_t>(x.point)].name,
          r.points[static_cast<size_t>(x.point)].link,
          r.regions[static_cast<size_t>(x.region)]->id,
          x.ratio,
          x.speed_m_per_s,
          optCell(x.limit.v_max),
          optCell(x.m_R_kg),
          x.limit.mu_kg,
          optCell(x.limit.v_max_bare),
          optCell(x.limit.v_max_covered),
          x.energy_J,
          optCell(x.limit.energy_limit_J)};
}

}  // namespace hstool
