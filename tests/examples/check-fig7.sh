#!/usr/bin/env bash
# ctest example.fig7: examples/fig7.sh runs, and its numbers agree with references it does not use.
# Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
run_example fig7

# 1. Peaks against the piecewise closed form of seed 000 eq. (4)-(5) (tests/cli/expected/
#    closed_form_seed000.py, the hybrid rows of seed000-sec42-sweep.csv / docs/validation.md: 62.057 N at
#    every point), within that golden file's tolerance (0.2 %: the simulation keeps the finite rotation).
gold=$ROOT/tests/cli/expected/seed000-sec42-sweep.csv
gp=$(col "$gold" peak_force_N) gt=$(col "$gold" time_of_peak_s) gc=$(col "$gold" max_compression_m)
for l in 0.3 0.5 0.7; do
  row=$(awk -F, -v l="$l" '$1 == l && $2 == "hybrid"' "$gold")
  [ -n "$row" ] || fail "no hybrid row for $l m in $gold"
  mine=$(awk -F, -v l="$l" '$1 == l' "$OUT/peaks.csv")
  near "$(echo "$mine" | cut -d, -f2)" "$(echo "$row" | cut -d, -f"$gp")" 2e-3 "peak force at $l m (closed form)"
  near "$(echo "$mine" | cut -d, -f3)" "$(echo "$row" | cut -d, -f"$gt")" 1e-6 "time of peak at $l m (the release instant)"
  near "$(echo "$mine" | cut -d, -f4)" "$(echo "$row" | cut -d, -f"$gc")" 2e-3 "max compression at $l m (closed form)"
done

# 2. The time series: at touch the cover is uncompressed and closes at the person's speed, so the
#    Kelvin-Voigt force is c v = 100 N s/m x 0.5 m/s = 50 N (seed 000 eq. 5, by hand); and the largest
#    sample is the reported peak (the release instant is a step of the series).
for l in 0.3 0.5 0.7; do
  s=$OUT/series-$l.csv
  tc=$(col "$s" t_s) fc=$(col "$s" force_N)
  near "$(awk -F, -v c="$fc" 'NR == 2 { print $c }' "$s")" 50 1e-9 "force at touch, $l m (c v)"
  near "$(awk -F, -v c="$tc" 'NR == 2 { print $c }' "$s")" 0 1e-9 "first sample at t = 0, $l m"
  smax=$(awk -F, -v c="$fc" 'NR > 1 && $c > m { m = $c } END { print m }' "$s")
  near "$smax" "$(jq .peak_force_N "$OUT/impact-$l.json")" 1e-6 "largest series sample = peak_force_N, $l m"
done

# 3. The plots are well-formed SVG; the composed one has the three curves.
well_formed "$OUT/fig7.svg" "$OUT"/force-*.svg
n=$(grep -c '<polyline' "$OUT/fig7.svg")
[ "$n" -eq 3 ] || fail "fig7.svg has $n polylines, expected 3"
ok "fig7.svg has 3 curves"
