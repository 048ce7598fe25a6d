// passive-select: the rankings of the candidates by each criterion, with their ties (a tie within a
// relative 1e-9 is reported, its order is arbitrary).
#include <algorithm>
#include <cmath>

#include "hstool/core/error.hpp"
#include "passive_select_steps.hpp"

namespace hstool {
namespace passive_select {

namespace {

constexpr double kTieRel = 1e-9;
bool sameValue(double a, double b) { return std::abs(a - b) <= kTieRel * std::max(std::abs(a), std::abs(b)); }
/// -1, 0, 1: a before b, tied, a after b
int compareKeys(const RankKey& a, const RankKey& b) {
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (!sameValue(a[i], b[i])) return a[i] < b[i] ? -1 : 1;
  return 0;
}

}  // namespace

std::vector<std::string> rank(std::vector<PassiveCandidate>& cs, const std::function<std::optional<RankKey>(const PassiveCandidate&)>& key,
                              int PassiveCandidate::*field, std::vector<std::string> PassiveCandidate::*tied) {
  std::vector<size_t> idx;
  std::vector<RankKey> keys(cs.size());
  for (size_t i = 1; i < cs.size(); ++i)
    if (auto k = key(cs[i])) {
      keys[i] = *k;
      idx.push_back(i);
    }
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return compareKeys(keys[a], keys[b]) < 0; });
  for (size_t k = 0; k < idx.size(); ++k) cs[idx[k]].*field = static_cast<int>(k + 1);
  std::vector<std::string> groups;
  for (size_t a = 0; a < idx.size();) {
    size_t b = a + 1;
    while (b < idx.size() && compareKeys(keys[idx[a]], keys[idx[b]]) == 0) ++b;
    if (b - a > 1) {
      std::string g;
      for (size_t x = a; x < b; ++x) {
        g += (x > a ? " = " : "") + cs[idx[x]].name;
        for (size_t y = a; y < b; ++y)
          if (y != x) (cs[idx[x]].*tied).push_back(cs[idx[y]].name);
      }
      groups.push_back(g + " (ranks " + std::to_string(a + 1) + "-" + std::to_string(b) + ")");
    }
    a = b;
  }
  return groups;
}

void warnTies(std::vector<std::string>& warnings, const std::vector<std::string>& groups, const std::string& criterion) {
  if (groups.empty()) return;
  std::string g;
  for (const auto& x : groups) g += (g.empty() ? "" : "; ") + x;
  warnings.push_back("tied on the " + criterion + " ranking (equal within a relative 1e-9): " + g +
                     "; their order (the candidates' order) is arbitrary: see each candidate's \"" + criterion + "_tied_with\"");
}

void rankSimulated(PassiveSelectResult& res) {
  // ranks: simulated by peak force, then by the torque reaching the proximal joints
  warnTies(res.warnings,
           rank(
               res.candidates,
               [](const PassiveCandidate& c) -> std::optional<RankKey> {
                 if (!c.peak_force_N) return std::nullopt;
                 return RankKey{*c.peak_force_N, c.proximal_torque_Nm.value_or(0)};
               },
               &PassiveCandidate::rank_simulated, &PassiveCandidate::tied_simulated),
           "rank_simulated");
}

namespace {

/// What the reaction rank uses: its second key (the resisted part) and whether the worst
/// unresisted component comes first.
struct ReactionBasis {
  bool by_resisted = false;       ///< free-floating with reaction wheels: the part they resist
  bool unresisted_first = false;  ///< the worst unresisted component decides first
  std::string second;             ///< the field of the second key
};

ReactionBasis reactionBasis(const PassiveSelectResult& res, const PassiveSelectOptions& o, const RobotModel& robot,
                            const ReactionResistance& rr) {
  ReactionBasis b;
  b.by_resisted = rr.floating && !robot.base.reaction_wheels.empty();
  bool any_unresisted = false;
  for (const auto& c : res.candidates) any_unresisted = any_unresisted || !c.unresisted.empty();
  b.second = o.wrench        ? "reaction_for_wrench_Nm"
             : rr.all_sat    ? "reaction_worst_normalized"
             : b.by_resisted ? "reaction_worst_resisted_Nm_per_unit"
                             : "reaction_worst_Nm_per_unit";
  b.unresisted_first = !o.wrench && b.by_resisted && any_unresisted;
  return b;
}

/// Why the reaction is ranked the way it is (for the output).
std::string reactionRankingReason(const ReactionBasis& b, const PassiveSelectOptions& o, const ReactionResistance& rr) {
  if (o.wrench) return "the given wrench: its whole base reaction (resisted and unresisted parts)";
  if (b.unresisted_first)
    return "a component of the base reaction is unresisted (no reaction wheel about it) for some candidate: the "
           "largest unresisted torque decides first (lower is better: no actuator holds it), then " +
           b.second;
  if (b.by_resisted) return "every component of the reaction is resisted by the reaction wheels: " + b.second;
  if (rr.floating) return "no reaction wheels: the whole reaction, all of it unresisted";
  return "a held base: the mount resists every component";
}

using SecondKey = std::function<std::optional<double>(const PassiveCandidate&)>;

/// With the unresisted torque first: the order of the resisted part alone, and a warning where it
/// would choose differently.
void warnReactionOrder(PassiveSelectResult& res, const SecondKey& secondKey, const std::string& second) {
  std::vector<PassiveCandidate> alt = res.candidates;
  for (auto& c : alt) c.tied_reaction.clear();
  rank(
      alt,
      [&](const PassiveCandidate& c) -> std::optional<RankKey> {
        auto k2 = secondKey(c);
        return k2 ? std::optional<RankKey>(RankKey{*k2}) : std::nullopt;
      },
      &PassiveCandidate::rank_reaction, &PassiveCandidate::tied_reaction);
  std::string first_now, first_alt;
  bool differ = false;
  for (size_t i = 0; i < alt.size(); ++i) {
    differ = differ || alt[i].rank_reaction != res.candidates[i].rank_reaction;
    if (res.candidates[i].rank_reaction == 1) first_now = res.candidates[i].name;
    if (alt[i].rank_reaction == 1) first_alt = alt[i].name;
  }
  if (differ)
    res.warnings.push_back("the reaction ranking puts the unresisted torque first (selected: " + first_now + "); ranked by " + second +
                           " alone the order differs" + (first_alt != first_now ? " and would select " + first_alt : "") +
                           ": that candidate leaves more torque that no actuator holds (see \"unresisted\")");
}

}  // namespace

void rankReaction(PassiveSelectResult& res, const PassiveSelectOptions& o, const RobotModel& robot, const ReactionResistance& rr) {
  // The reaction (review of issue 14, finding 3): first the worst unresisted component (a torque no
  // actuator holds: a safety ranking must not hide it, and the passive joint choice changes it), then
  // the resisted part: for the given wrench its whole reaction (unresisted part included); else over the
  // worst case normalized by the wheels' saturations (seed 004 eq. 23), or without saturations the
  // resisted part in N m per unit.
  const ReactionBasis b = reactionBasis(res, o, robot, rr);
  const bool all_sat = rr.all_sat, by_resisted = b.by_resisted;
  SecondKey secondKey = [&](const PassiveCandidate& c) -> std::optional<double> {
    if (o.wrench) return c.reaction_for_wrench;
    if (all_sat) return c.reaction_worst_normalized;
    return by_resisted ? c.reaction_worst_resisted : c.reaction_worst;
  };
  res.reaction_ranked_by = b.unresisted_first ? "unresisted_worst_Nm_per_unit, then " + b.second : b.second;
  res.reaction_ranking_reason = reactionRankingReason(b, o, rr);
  warnTies(res.warnings,
           rank(
               res.candidates,
               [&](const PassiveCandidate& c) -> std::optional<RankKey> {
                 auto k2 = secondKey(c);
                 if (!k2) return std::nullopt;
                 return b.unresisted_first ? RankKey{c.unresisted_worst, *k2} : RankKey{*k2};
               },
               &PassiveCandidate::rank_reaction, &PassiveCandidate::tied_reaction),
           "rank_reaction");
  if (b.unresisted_first) warnReactionOrder(res, secondKey, b.second);
  bool any = false;
  for (const auto& c : res.candidates) any = any || !c.unresisted.empty();
  if (any)
    res.warnings.push_back(
        "a component of the base reaction is unresisted for some wrench of the worst case (see each candidate's "
        "\"unresisted\"): no actuator holds the attitude about it" +
        std::string(b.unresisted_first ? "; the reaction rank puts it first" : ""));
}

void rankDeformation(PassiveSelectResult& res, const PassiveSelectOptions& o) {
  warnTies(res.warnings,
           rank(
               res.candidates,
               [&](const PassiveCandidate& c) -> std::optional<RankKey> {
                 return RankKey{o.wrench ? *c.deformation_for_wrench : c.deformation_worst};
               },
               &PassiveCandidate::rank_deformation, &PassiveCandidate::tied_deformation),
           "rank_deformation");
}

void selectFirst(PassiveSelectResult& res) {
  for (const auto& c : res.candidates) {
    if (c.distance_rule) res.selected_distance_rule = c.name;
    if (c.rank_simulated == 1) res.selected_simulated = c.name;
    if (c.rank_reaction == 1) res.selected_reaction = c.name;
    if (c.rank_deformation == 1) res.selected_deformation = c.name;
  }
}

}  // namespace passive_select
}  // namespace hstool
