#!/usr/bin/env bash
# Size the soft cover of seed 000's link 3 and plot the thickness it needs against the person's speed.
# hs-tool cover-thickness simulates every hit of a grid (person speeds x the contact points 0.3, 0.5,
# 0.7 m of sec. 4.2, 50 kg, the 0.045 s clutch release; configs/scenarios/seed000-cover-thickness.json)
# and recommends max(kinematic bound v (delay + release), largest compression) / usable ratio (0.7).
#
#   bash examples/cover-thickness.sh                         # speeds 0.05 ... 0.5 m/s (the paper's top speed)
#   SPEED_MAX=1.0 bash examples/cover-thickness.sh           # faster people (see the note printed at 0.7 m/s)
#
# With a linear cover law (seed 000 eq. 5) and a person starting from rest against the cover, the
# compression, hence the thickness, grows in proportion to the speed; the script says where the curve
# leaves that line, the sign of a hit outside the contact model (a link that swings far and is hit
# again, docs/formats.md: the model assumes small rotations) or of another law.
#
# Environment: HS_TOOL, OUT, SPEED_MIN (default 0.05), SPEED_MAX (0.5), SPEED_STEP (0.05) in m/s,
# JOBS (threads, default 1), QUICK=1 (speeds 0.1, 0.3, 0.5).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$(command -v hs-tool || echo "$ROOT/build/apps/hs-tool/hs-tool")}
OUT=${OUT:-$ROOT/examples/out/cover-thickness}
SCENARIO=$ROOT/configs/scenarios/seed000-cover-thickness.json
if [ "${QUICK:-0}" = "1" ]; then
  SPEED_MIN=${SPEED_MIN:-0.1} SPEED_MAX=${SPEED_MAX:-0.5} SPEED_STEP=${SPEED_STEP:-0.2}
else
  SPEED_MIN=${SPEED_MIN:-0.05} SPEED_MAX=${SPEED_MAX:-0.5} SPEED_STEP=${SPEED_STEP:-0.05}
fi
JOBS=${JOBS:-1}
mkdir -p "$OUT"

"$HS" cover-thickness --config "$SCENARIO" --set cover_thickness.speeds.from="$SPEED_MIN" \
  --set cover_thickness.speeds.to="$SPEED_MAX" --set cover_thickness.speeds.step="$SPEED_STEP" --jobs "$JOBS" \
  --output "$OUT/cover.json" --series "$OUT/thickness-vs-speed.csv" --plot "$OUT/thickness-vs-speed.svg" 2> "$OUT/cover.log"

echo "link 3 cover (k = 800 N/m, c = 100 N s/m), hits at 0.3/0.5/0.7 m, 50 kg, speeds $SPEED_MIN to $SPEED_MAX m/s:"
jq -r '.usable_ratio as $u | .links[] | "  kinematic bound (release time x top speed): \(.kinematic_thickness_m * 1000) mm",
  "  largest compression: \(.dynamic_compression_m * 1000 | . * 100 | round / 100) mm (at \(.governing_case.speed_m_per_s) m/s, \(.governing_case.distance_m) m, \(.governing_case.strategy))",
  "  recommended thickness: \(.recommended_thickness_m * 1000 | . * 10 | round / 10) mm (usable ratio \($u))",
  "  clearance at that thickness: \(.min_clearance_m * 1000 | round) mm (\(.clearance_pair))",
  "  peak force: \(.peak_force_at_recommended_N * 1000 | round / 1000) N against the \(.force_limit_N) N limit: \(.verdict)",
  (if .softest_cover then "  softest cover meeting the limit: k = \(.softest_cover.stiffness_N_per_m | round) N/m, c = \(.softest_cover.damping_Ns_per_m | round) N s/m, \(.softest_cover.thickness_m * 1000 | . * 10 | round / 10) mm thick" else empty end)' \
  "$OUT/cover.json"
echo "required thickness against speed ($OUT/thickness-vs-speed.csv):"
awk -F, 'NR > 1 { printf "  %5.2f m/s  %6.1f mm  (%.2f mm per 0.1 m/s)\n", $1, $2 * 1000, $2 * 100 / $1 }' "$OUT/thickness-vs-speed.csv"
awk -F, 'NR == 2 { r0 = $2 / $1 }
         NR > 2 && !told && ($2 / $1 > 1.05 * r0 || $2 / $1 < r0 / 1.05) {
           printf "note: from %s m/s the thickness is no longer proportional to the speed (%.1f instead of %.1f mm):\n", $1, $2 * 1000, r0 * $1 * 1000
           print  "      the governing hit is outside the linear, small-rotation case; run hs-tool impact on it and read its warnings."
           told = 1 }' "$OUT/thickness-vs-speed.csv"

# The paper (seed 000 sec. 4.1): 0.045 s x 0.5 m/s = 0.0225 m deformed during the release, hence
# "more than 0.05-0.06 m". Compare at 0.5 m/s when the grid has it.
at05=$(awk -F, 'NR > 1 && $1 == 0.5 { printf "%.1f", $2 * 1000 }' "$OUT/thickness-vs-speed.csv")
if [ -n "$at05" ]; then
  echo "paper (sec. 4.1) at 0.5 m/s: 22.5 mm deformed in the 0.045 s release, cover of 50-60 mm recommended;"
  echo "hs-tool at 0.5 m/s: $at05 mm (the cover keeps compressing after the release until the person stops;"
  echo "docs/validation.md: 65.5 mm from the closed form's 45.86 mm at 0.3 m / 0.7)."
fi
echo "plot: $OUT/thickness-vs-speed.svg"
