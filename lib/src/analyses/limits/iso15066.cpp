#include "hstool/analyses/iso15066.hpp"

#include <algorithm>

#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"

namespace hstool {

const char* const kIso15066Source =
    "ISO/TS 15066:2016 Annex A, Tables A.2 (p, F quasi-static; transient = 2x, footnote c) and A.3 (k, m_H), "
    "as collected in shared/reference/iso-ts-15066.md (cross-checked: davideferrari95/blind_handover_controller, "
    "Svarny et al. arXiv 2009.01036, ISO 10218-2:2025 Annex A PFL calculator)";

const std::vector<BodyRegion>& isoBodyRegions() {
  // Quasi-static pressures in N/cm^2; F in N; k in N/mm; m_H in kg. Transient force = 2 x F_qs except
  // skull/forehead and face (no transient contact permitted).
  static const std::vector<BodyRegion> regions = {
      {"skull-forehead", "skull/forehead", {{"middle of forehead", 130}, {"temple", 110}}, 130, std::nullopt, 150, 4.4},
      {"face", "face", {{"masticatory muscle", 110}}, 65, std::nullopt, 75, 4.4},
      {"neck", "neck", {{"neck muscle", 140}, {"seventh neck muscle", 210}}, 150, 300, 50, 1.2},
      {"back-shoulders", "back/shoulders", {{"shoulder joint", 160}, {"fifth lumbar vertebra", 210}}, 210, 420, 35, 40},
      {"chest", "chest", {{"sternum", 120}, {"pectoral muscle", 170}}, 140, 280, 25, 40},
      {"abdomen", "abdomen", {{"abdominal muscle", 140}}, 110, 220, 10, 40},
      {"pelvis", "pelvis", {{"pelvic bone", 210}}, 180, 360, 25, 40},
      {"upper-arm-elbow", "upper arm/elbow", {{"deltoid muscle", 190}, {"humerus", 220}}, 150, 300, 30, 3},
      {"lower-arm-wrist", "lower arm/wrist", {{"radial bone", 190}, {"forearm muscle", 180}, {"arm nerve", 180}}, 160, 320, 40, 2},
      {"hand-fingers",
       "hand/fingers",
       {{"forefinger pad (dominant)", 300},
        {"forefinger pad (non-dominant)", 270},
        {"forefinger end joint (dominant)", 280},
        {"forefinger end joint (non-dominant)", 220},
        {"thenar eminence", 200},
        {"palm (dominant)", 260},
        {"palm (non-dominant)", 260},
        {"back of the hand (dominant)", 200},
        {"back of the hand (non-dominant)", 190}},
       140,
       280,
       75,
       0.6},
      {"thigh-knee", "thigh/knee", {{"thigh muscle", 250}, {"kneecap", 220}}, 220, 440, 50, 75},
      {"lower-leg", "lower leg", {{"middle of shin", 220}, {"calf muscle", 210}}, 130, 260, 60, 75},
  };
  return regions;
}

std::optional<double> BodyRegion::pTransient(const BodyArea& a) const {
  if (!transientPermitted()) return std::nullopt;
  return 2.0 * a.p_qs_N_per_cm2;
}

const BodyArea& BodyRegion::weakestArea() const {
  return *std::min_element(areas.begin(), areas.end(),
                           [](const BodyArea& x, const BodyArea& y) { return x.p_qs_N_per_cm2 < y.p_qs_N_per_cm2; });
}

const BodyArea* BodyRegion::findArea(const std::string& n) const {
  for (const auto& a : areas)
    if (a.name == n) return &a;
  return nullptr;
}

const BodyRegion* findBodyRegion(const std::string& id) {
  for (const auto& r : isoBodyRegions())
    if (r.id == id || r.name == id) return &r;
  return nullptr;
}

std::vector<std::string> bodyRegionIds() {
  std::vector<std::string> ids;
  for (const auto& r : isoBodyRegions()) ids.push_back(r.id);
  return ids;
}

ForceLimit parseForceLimit(const JsonView& v, bool quasi_static_contact) {
  ForceLimit fl;
  if (!v.isString()) {
    fl.value_N = v.number(Check::Positive);
    fl.source = "scenario";
    return fl;
  }
  std::string s = v.string();
  if (s == "seed000-pain") return fl;  // seed 000 sec. 4.2 (Yamada et al. 1997): 50 N
  const std::string prefix = "iso15066:";
  if (s.rfind(prefix, 0) == 0) {
    std::string id = s.substr(prefix.size());
    const BodyRegion* r = findBodyRegion(id);
    if (!r) v.fail(unknownName("body region", id, bodyRegionIds()));
    fl.region = r;
    if (!r->transientPermitted()) {
      if (!quasi_static_contact)
        v.fail("ISO/TS 15066 permits no transient contact for '" + r->id + "': there is no force limit to check against");
      // quasi-static contact (clamping against a barrier): Table A.2's F_QS holds, and with no
      // transient allowance it holds the whole contact, the first peak included
      fl.value_N = r->f_qs_N;
      fl.source = s + " (quasi-static only: no transient contact permitted, F_QS holds the whole contact)";
      fl.quasi_static_only = true;
      return fl;
    }
    fl.value_N = *r->f_transient_N;
    fl.source = s;
    fl.region = r;
    return fl;
  }
  v.fail("unknown limit '" + s + "'; expected a number (N), \"seed000-pain\" or \"iso15066:<region>\"");
}

Table limitsToTable(const std::vector<const BodyRegion*>& regions) {
  Table t;
  t.header = {"region", "area", "p_qs_N_per_cm2", "p_transient_N_per_cm2", "f_qs_N", "f_transient_N", "k_N_per_mm", "m_H_kg"};
  for (const BodyRegion* r : regions)
    for (const auto& a : r->areas) {
      auto pt = r->pTransient(a);
      t.rows.push_back({r->id, a.name, a.p_qs_N_per_cm2, pt ? Table::Cell(*pt) : Table::Cell("not permitted"), r->f_qs_N,
                        r->f_transient_N ? Table::Cell(*r->f_transient_N) : Table::Cell("not permitted"), r->k_N_per_mm, r->m_H_kg});
    }
  return t;
}

OJson limitsToJson(const std::vector<const BodyRegion*>& regions) {
  OJson j;
  j["source"] = kIso15066Source;
  OJson arr = OJson::array();
  for (const BodyRegion* r : regions) {
    OJson areas = OJson::array();
    for (const auto& a : r->areas) {
      auto pt = r->pTransient(a);
      areas.push_back(
          OJson{{"name", a.name}, {"p_qs_N_per_cm2", a.p_qs_N_per_cm2}, {"p_transient_N_per_cm2", pt ? OJson(*pt) : OJson(nullptr)}});
    }
    OJson rj{{"region", r->id},
             {"name", r->name},
             {"f_qs_N", r->f_qs_N},
             {"f_transient_N", r->f_transient_N ? OJson(*r->f_transient_N) : OJson(nullptr)},
             {"k_N_per_mm", r->k_N_per_mm},
             {"m_H_kg", r->m_H_kg},
             {"areas", areas}};
    if (!r->transientPermitted()) rj["note"] = "no transient contact permitted";
    arr.push_back(rj);
  }
  j["regions"] = arr;
  j["limit_sets"] = OJson::array(
      {OJson{{"name", "seed000-pain"}, {"force_N", 50.0}, {"source", "seed 000 sec. 4.2 (pain tolerance after Yamada et al. 1997)"}},
       OJson{{"name", "iso15066:<region>"}, {"force_N", "the region's transient force limit"}, {"source", "ISO/TS 15066 Table A.2"}}});
  return j;
}

}  // namespace hstool
