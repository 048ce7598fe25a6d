#!/usr/bin/env bash
# Seed 000, Fig. 7: the contact force over time when a 50 kg person walking at 0.5 m/s hits link 3
# of the planar arm 0.3, 0.5 and 0.7 m from its hybrid joint (k = 800 N/m, c = 100 N s/m cover; the
# clutch opens 0.045 s after touch, sec. 4.1-4.2). One impact run per contact point, each with its
# time series; the three curves are drawn into one SVG with the 50 N pain limit (awk, no Python).
#
#   bash examples/fig7.sh                       # writes examples/out/fig7/
#   STRATEGY=instant bash examples/fig7.sh      # the same with a clutch that opens at touch
#
# Environment: HS_TOOL (the binary; default hs-tool on PATH, else ./build/apps/hs-tool/hs-tool),
# OUT (output folder), STRATEGY (hybrid | instant | rigid, default hybrid: the paper's arm),
# QUICK (accepted for uniformity; three runs are already fast).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$(command -v hs-tool || echo "$ROOT/build/apps/hs-tool/hs-tool")}
OUT=${OUT:-$ROOT/examples/out/fig7}
STRATEGY=${STRATEGY:-hybrid}
SCENARIO=$ROOT/configs/scenarios/seed000-link3-hybrid.json
POINTS=(0.3 0.5 0.7)
mkdir -p "$OUT"

for l in "${POINTS[@]}"; do
  "$HS" impact --config "$SCENARIO" --set impact.contact.distance="$l" --set impact.strategy="$STRATEGY" \
    --output "$OUT/impact-$l.json" --series "$OUT/series-$l.csv" --plot "$OUT/force-$l.svg" 2> "$OUT/impact-$l.log"
done

# One row per contact point, for the summary and for anyone who wants the numbers.
{
  echo "contact_distance_m,peak_force_N,time_of_peak_s,max_compression_m,contact_duration_s,time_above_limit_s,force_limit_N,verdict"
  for l in "${POINTS[@]}"; do
    jq -r --arg l "$l" '[$l, .peak_force_N, .time_of_peak_s, .max_compression_m, .contact_duration_s,
                         .time_above_limit_s, .force_limit_N, .verdict] | @csv' "$OUT/impact-$l.json"
  done
} | tr -d '"' > "$OUT/peaks.csv"
LIMIT=$(jq -r .force_limit_N "$OUT/impact-${POINTS[0]}.json")

# The plot: force (N) against time (s), one polyline per contact point, the limit dashed.
args=()
for l in "${POINTS[@]}"; do args+=("$OUT/series-$l.csv"); done
awk -F, -v limit="$LIMIT" -v title="seed 000 Fig. 7: link 3 hit at 0.3, 0.5, 0.7 m ($STRATEGY, 50 kg at 0.5 m/s)" '
  function nice(x,   e, f) {              # the smallest 1, 2 or 5 x 10^k >= x
    e = 1; while (e * 10 <= x) e *= 10; while (e > x) e /= 10
    f = x / e; return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * e
  }
  FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; s++; label[s] = FILENAME
             sub(/.*series-/, "", label[s]); sub(/\.csv$/, "", label[s]); next }
  { n[s]++; t[s, n[s]] = $col["t_s"]; f[s, n[s]] = $col["force_N"]
    if ($col["force_N"] > 0 && $col["t_s"] > tend) tend = $col["t_s"]
    if ($col["force_N"] > fmax) fmax = $col["force_N"] }
  END {
    W = 640; H = 400; L = 60; R = 20; T = 30; B = 50
    xmax = nice(tend * 1.05); ymax = nice((fmax > limit ? fmax : limit) * 1.1)
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n", W, H, W, H
    printf "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H
    printf "<text x=\"%d\" y=\"18\" text-anchor=\"middle\">%s</text>\n", W / 2, title
    printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n", L, H - B, W - R, H - B
    printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n", L, T, L, H - B
    for (i = 0; i <= 5; i++) {
      x = L + (W - L - R) * i / 5; y = H - B - (H - T - B) * i / 5
      printf "<text x=\"%.2f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n", x, H - B + 18, xmax * i / 5
      printf "<text x=\"%d\" y=\"%.2f\" text-anchor=\"end\">%g</text>\n", L - 6, y + 4, ymax * i / 5
      printf "<line x1=\"%d\" y1=\"%.2f\" x2=\"%d\" y2=\"%.2f\" stroke=\"#ddd\"/>\n", L, y, W - R, y
    }
    printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">time after touch (s)</text>\n", (L + W - R) / 2, H - 12
    printf "<text x=\"18\" y=\"%d\" text-anchor=\"middle\" transform=\"rotate(-90 18 %d)\">contact force (N)</text>\n", (T + H - B) / 2, (T + H - B) / 2
    yl = H - B - (H - T - B) * limit / ymax
    printf "<line x1=\"%d\" y1=\"%.2f\" x2=\"%d\" y2=\"%.2f\" stroke=\"red\" stroke-dasharray=\"6,4\"/>\n", L, yl, W - R, yl
    printf "<text x=\"%d\" y=\"%.2f\" text-anchor=\"end\" fill=\"red\">limit %g N</text>\n", W - R - 4, yl - 4, limit
    split("#1f77b4 #ff7f0e #2ca02c #9467bd #8c564b", colour, " ")
    for (k = 1; k <= s; k++) {
      printf "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", colour[k]
      for (j = 1; j <= n[k]; j++) if (t[k, j] <= xmax)
        printf "%.2f,%.2f ", L + (W - L - R) * t[k, j] / xmax, H - B - (H - T - B) * f[k, j] / ymax
      printf "\"/>\n"
      printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"1.5\"/>\n", W - R - 150, T + 12 + 16 * k, W - R - 125, T + 12 + 16 * k, colour[k]
      printf "<text x=\"%d\" y=\"%d\">contact at %s m</text>\n", W - R - 120, T + 16 + 16 * k, label[k]
    }
    print "</svg>"
  }' "${args[@]}" > "$OUT/fig7.svg"

# Summary, with the independent references: the piecewise closed form of seed 000 eq. (4)-(5)
# (tests/cli/expected/closed_form_seed000.py, listed in docs/validation.md) and the paper's claim.
case $STRATEGY in
  hybrid) REF=(62.057 62.057 62.057) ;;
  instant) REF=(50.145 50.000 50.000) ;;
  rigid) REF=(814.771 814.771 814.771) ;;
  *) REF=(- - -) ;;
esac
echo "seed 000 Fig. 7 ($STRATEGY release, 50 kg person at 0.5 m/s, cover k = 800 N/m, c = 100 N s/m)"
printf '%-8s %12s %12s %14s %17s %14s %8s\n' "l (m)" "peak F (N)" "closed form" "t of peak (s)" "compression (mm)" "t > limit (s)" "verdict"
i=0
while IFS=, read -r l peak tpeak comp _dur above _limit verdict; do
  printf '%-8s %12.3f %12s %14.4f %17.2f %14.4f %8s\n' "$l" "$peak" "${REF[$i]}" "$tpeak" \
    "$(awk -v c="$comp" 'BEGIN { print c * 1000 }')" "$above" "$verdict"
  i=$((i + 1))
done < <(tail -n +2 "$OUT/peaks.csv")
echo "paper (sec. 4.2, Fig. 7): the force stays under F_limit = $LIMIT N at all three points and is attenuated quickly."
echo "hs-tool: with a 0.045 s release the peak comes at the release instant, while the link is still held, and"
echo "is the same at every point; only a release at touch (STRATEGY=instant) keeps it near the limit (docs/validation.md)."
echo "plot: $OUT/fig7.svg (one curve per point; hs-tool's own plot per point: $OUT/force-<l>.svg)"
