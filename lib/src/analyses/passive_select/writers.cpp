// passive-select: the result as JSON and as a table (docs/formats.md).
#include "hstool/analyses/passive_select.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {
OJson optRank(int r) { return r > 0 ? OJson(r) : OJson(nullptr); }
}  // namespace

OJson toJson(const PassiveSelectResult& r) {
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

Table toTable(const PassiveSelectResult& r) {
  Table t;
  t.header = {"passive",
              "distance_rule",
              "peak_force_N",
              "proximal_torque_Nm",
              "rank_simulated",
              "rank_simulated_tied_with",
              "reaction_worst_Nm_per_unit",
              "reaction_worst_resisted_Nm_per_unit",
              "reaction_worst_normalized",
              "unresisted",
              "unresisted_worst_Nm_per_unit",
              "reaction_for_wrench_Nm",
              "rank_reaction",
              "rank_reaction_tied_with",
              "deformation_worst_m_per_s2_per_unit",
              "deformation_for_wrench_m_per_s2",
              "rank_deformation",
              "rank_deformation_tied_with"};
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
