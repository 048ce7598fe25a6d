#!/usr/bin/env bash
# Which joint of the seed-000 arm should go passive when a person hits link 3?
# hs-tool passive-select ranks each candidate (j1, j2, j3, and the all-active arm as the baseline) by
# seed 000's distance rule (sec. 2.2.3, l_lim = 0.3 m, an assumption: the paper gives no value), by
# the simulated hit (instant release: peak force, then the torque left at the held proximal joints),
# by seed 004's base-reaction criterion (sec. 3.1) and by the task deformation (sec. 3.2), for hits
# at several points along link 3 (configs/scenarios/seed000-passive-select.json).
#
#   bash examples/passive-joint.sh                  # hits at 0.2, 0.5, 0.7 m
#   DISTANCES="0.1 0.3 0.9" L_LIM=0.5 bash examples/passive-joint.sh
#
# Environment: HS_TOOL, OUT, DISTANCES (m from joint 3), L_LIM (m), QUICK (accepted; already fast).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$(command -v hs-tool || echo "$ROOT/build/apps/hs-tool/hs-tool")}
OUT=${OUT:-$ROOT/examples/out/passive-joint}
SCENARIO=$ROOT/configs/scenarios/seed000-passive-select.json
read -r -a DIST <<< "${DISTANCES:-0.2 0.5 0.7}"
L_LIM=${L_LIM:-0.3}
mkdir -p "$OUT"

echo "contact_distance_m,distance_rule,simulated_peak_force,base_reaction,task_deformation" > "$OUT/selected.csv"
for l in "${DIST[@]}"; do
  "$HS" passive-select --config "$SCENARIO" --set impact.contact.distance="$l" --set passive_select.l_lim="$L_LIM" \
    --output "$OUT/passive-select-$l.json" 2> "$OUT/passive-select-$l.log"
  # The simulated criterion's hits again through impact, for how far the released joint turns: the
  # contact model assumes small rotations (docs/formats.md; passive-select repeats impact's warning).
  for j in $(jq -r '.candidates[] | select(.rank_simulated != null) | .passive' "$OUT/passive-select-$l.json"); do
    "$HS" impact --config "$SCENARIO" --set impact.contact.distance="$l" --set impact.release_joint="$j" \
      --output "$OUT/impact-$l-$j.json" 2> "$OUT/impact-$l-$j.log" || [ $? -eq 4 ]
  done
  jq -r --arg l "$l" '[$l, .selected.distance_rule, .selected.simulated_peak_force, .selected.base_reaction,
                       .selected.task_deformation] | join(",")' "$OUT/passive-select-$l.json" >> "$OUT/selected.csv"
done

echo "seed-000 arm, a 50 kg person at 0.5 m/s hits link 3; l_lim = $L_LIM m"
for l in "${DIST[@]}"; do
  echo "hit at $l m from joint 3:"
  printf '  %-18s %10s %18s %14s %20s %20s\n' "passive" "peak F" "held-joint torque" "joint turns" "base torque per" "tool accel. per"
  printf '  %-18s %10s %18s %14s %20s %20s\n' "" "(N)" "(N m)" "(deg)" "unit wrench (N m)" "unit wr. (m/s^2)"
  jq -r '.candidates[] | [.passive + (if .distance_rule then " (rule)" else "" end), .peak_force_N, .proximal_torque_Nm,
         .reaction_worst_Nm_per_unit, .deformation_worst_m_per_s2_per_unit] | @tsv' "$OUT/passive-select-$l.json" |
  while IFS=$'\t' read -r name peak torque reaction deform; do
    j=${name% (rule)} turn=-
    [ -f "$OUT/impact-$l-$j.json" ] &&
      turn=$(jq --arg j "$j" '.joints[] | select(.name == $j) | .max_excursion_rad * 180 / 3.141592653589793 | round' "$OUT/impact-$l-$j.json")
    printf '  %-18s %10.2f %18.2f %14s %20.4f %20.4f\n' "$name" "$peak" "$torque" "$turn" "$reaction" "$deform"
  done
  jq -r '.selected | "  chosen: distance rule \(.distance_rule), simulated hit \(.simulated_peak_force), base reaction \(.base_reaction), task deformation \(.task_deformation)"' \
    "$OUT/passive-select-$l.json"
done
echo "paper (seed 000 sec. 2.2.2-2.2.3): release the hit link's own joint (j3) when l > l_lim, else a proximal one, so"
echo "that the force does not reach the proximal joints. hs-tool: an instant release meets the person with c v = 50 N at"
echo "touch; releasing j3 still leaves its pivot reaction on the held joints (F/4 x 2.5 m = 31.25 N m at j1 for a hit at"
echo "0.5 m), releasing j1 leaves none (the base takes it), so every criterion but the rule picks j1. The reaction and"
echo "deformation criteria load the tool, not the hit point: they do not change with l. 'joint turns' is the released"
echo "joint's largest excursion in impact's run of the same hit; past about 20 deg the contact model (a fixed point on the"
echo "link, a world-fixed normal) no longer holds and that row's force and torque are not to be trusted."
echo "files: $OUT/selected.csv, $OUT/passive-select-<l>.json"
