#!/usr/bin/env bash
# ctest example.monte-carlo: examples/monte-carlo.sh runs, is deterministic, and its P(exceed) is the
# fraction counted again here from the results by another criterion.
# Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
run_example monte-carlo JOBS=1
r=$OUT/results.csv
n=$(awk -F': ' '$1 == "draws" { split($2, a, " "); print a[1] }' "$OUT/summary.txt")
p=$(awk -F': ' '$1 == "P(exceed)" { print $2 }' "$OUT/summary.txt")
se=$(awk -F': ' '$1 == "standard error" { print $2 }' "$OUT/summary.txt")

# 1. Every draw simulated once, the masses and speeds within the stated bounds.
[ "$(($(wc -l < "$r") - 1))" -eq "$n" ] || fail "results.csv has $(($(wc -l < "$r") - 1)) rows for $n draws"
[ "$(tail -n +2 "$r" | cut -d, -f1 | sort -n -u | wc -l)" -eq "$n" ] || fail "a sample is missing or repeated"
awk -F, 'NR > 1 && ($2 < 40 || $2 > 130 || $3 < 0.1 || $3 > 0.6 || $9 < 0.3 || $9 > 0.9) { exit 1 }' "$r" || fail "a draw outside the bounds"
ok "$n draws, each once, within [40, 130] kg, [0.1, 0.6] m/s and [0.3, 0.9] m"

# 2. P(exceed) in [0, 1] and equal to the fraction of rows whose peak force exceeds the limit (the
#    example counts the verdict column; here the two force columns are compared), the standard error
#    sqrt(p (1 - p) / n) recomputed.
awk -v p="$p" 'BEGIN { exit !(p >= 0 && p <= 1) }' || fail "P(exceed) = $p is not a probability"
count=$(awk -F, 'NR > 1 && $4 + 0 > $5 + 0 { c++ } END { print c + 0 }' "$r")
near "$p" "$(awk -v c="$count" -v n="$n" 'BEGIN { printf "%.4f", c / n }')" 1e-9 "P(exceed) = peak > limit count / n"
near "$se" "$(awk -v c="$count" -v n="$n" 'BEGIN { q = c / n; printf "%.4f", sqrt(q * (1 - q) / n) }')" 1e-9 "binomial standard error"

# 3. Physics, per draw against a closed form (review of issue 22, finding 1): until the clutch opens
#    at t_r = 0.045 s the link is held, so the person is a mass m on the Kelvin-Voigt cover (seed 000
#    eq. 5, k = 800 N/m, c = 100 N s/m; configs/scenarios/seed000-link3-hybrid.json):
#    m x'' + c x' + k x = 0, x(0) = 0, x'(0) = v, and below bottoming the peak is F(t_r) = k x + c x'
#    (seed 000 sec. 4.2: the peak at the release), whatever the contact point (relative 1e-6).
checked=$(awk -F, 'NR > 1 && $7 == "false" { m = $2; v = $3; k = 800; c = 100; t = 0.045
           wn = sqrt(k / m); z = c / (2 * sqrt(k * m)); wd = wn * sqrt(1 - z * z); e = exp(-z * wn * t)
           x = v / wd * e * sin(wd * t); xd = v * e * (cos(wd * t) - z * wn / wd * sin(wd * t)); F = k * x + c * xd
           d = $4 / F - 1; if (d < 0) d = -d
           if (d > 1e-6) { print "sample " $1 ": peak " $4 " N, closed form " F " N" > "/dev/stderr"; bad = 1 }; n++ }
         END { print n + 0; exit bad }' "$r") || fail "a peak force differs from the held-link closed form"
[ "$checked" -gt 0 ] || fail "no draw below bottoming: the closed-form check compared nothing"
ok "peak force equals the held-link closed form F(0.045 s) in every draw below bottoming ($checked draws)"
# ... and the rows come back in the draws' order (finding 2): mass, speed and distance row by row
paste -d, <(tail -n +2 "$OUT/draws.csv") <(tail -n +2 "$r") |
  awk -F, -v nd="$(head -1 "$OUT/draws.csv" | awk -F, '{ print NF }')" '{ if ($2 != $(nd + 2) || $3 != $(nd + 3)) { print "row " NR ": draw " $0 > "/dev/stderr"; exit 1 } }' ||
  fail "results.csv rows are not in the draws' order"
ok "results.csv rows in the draws' order"

# 4. Deterministic: the same seed and N give byte-identical files, with another thread count.
OUT1=$OUT
OUT=$OUT1-again
run_example monte-carlo JOBS=2
for f in draws.csv results.csv summary.txt; do
  cmp "$OUT1/$f" "$OUT/$f" || fail "$f differs between two runs"
done
ok "draws, results and summary byte-identical on a second run (JOBS=2)"
