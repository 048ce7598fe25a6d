// ISO/TS 15066:2016 Annex A body model (Tables A.2, A.3) and the named force-limit sets.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "hstool/model/json_reader.hpp"

namespace hstool {

struct BodyArea {
  std::string name;
  double p_qs_N_per_cm2;  ///< maximum permissible quasi-static pressure
};

struct BodyRegion {
  std::string id;    ///< e.g. "hand-fingers"
  std::string name;  ///< e.g. "hand/fingers"
  std::vector<BodyArea> areas;
  double f_qs_N;                        ///< maximum permissible quasi-static force
  std::optional<double> f_transient_N;  ///< 2 x F_qs; none for skull/forehead and face
  double k_N_per_mm;                    ///< effective spring constant
  double m_H_kg;                        ///< effective mass
  double kNperM() const { return k_N_per_mm * 1000.0; }
  bool transientPermitted() const { return f_transient_N.has_value(); }
  /// Transient pressure limit (2 x p_qs) of an area, N/cm^2; none when no transient contact is permitted.
  std::optional<double> pTransient(const BodyArea& a) const;
  /// The area with the lowest quasi-static pressure (the conservative choice when none is named).
  const BodyArea& weakestArea() const;
  const BodyArea* findArea(const std::string& name) const;
};

/// Where the data comes from (written into every output that uses it).
extern const char* const kIso15066Source;

/// The 12 body regions in the standard's order.
const std::vector<BodyRegion>& isoBodyRegions();
/// The region with this id (or its standard name); nullptr if none.
const BodyRegion* findBodyRegion(const std::string& id);
std::vector<std::string> bodyRegionIds();

/// A force limit and where it comes from: a number, "seed000-pain" (50 N), or "iso15066:<region>".
struct ForceLimit {
  double value_N = 50;
  std::string source = "seed000-pain";
  const BodyRegion* region = nullptr;  ///< for iso15066:<region>
  /// a region with no transient limit (skull/forehead, face) read for quasi-static contact: value_N is
  /// its F_QS, which holds the whole contact
  bool quasi_static_only = false;
};
/// Reads a force_limit value at `v` (InputError with the path on an unknown set or region). A region
/// where no transient contact is permitted is refused, except for quasi-static contact (a barrier:
/// clamping), where its F_QS is returned with quasi_static_only.
ForceLimit parseForceLimit(const JsonView& v, bool quasi_static_contact = false);

/// The table as hs-tool assumes it: JSON (regions with their areas, and the named limit sets) or CSV
/// (one row per specific area).
OJson limitsToJson(const std::vector<const BodyRegion*>& regions);
struct Table;
Table limitsToTable(const std::vector<const BodyRegion*>& regions);

}  // namespace hstool
