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

# 3. Physics: below bottoming the cover law (seed 000 eq. 5) is linear and every hit starts from
#    rest, and with the 0.045 s release the peak is at the release instant while the link is held, so
#    for one mass and contact point the peak force is proportional to the speed: peak / speed is the
#    same for every draw of that mass and distance (relative 1e-6).
pairs=$(awk -F, 'NR > 1 && $7 == "false" { q = $4 / $3; g = $2 " kg at " $9 " m"
           if (!(g in ref)) ref[g] = q
           else { c++; d = q / ref[g] - 1; if (d < 0) d = -d
                  if (d > 1e-6) { print "mass " g ": " q " vs " ref[g] > "/dev/stderr"; bad = 1 } } }
         END { print c + 0; exit bad }' "$r") || fail "peak / speed differs within a mass and distance"
[ "$pairs" -gt 0 ] || fail "no (mass, distance) drawn twice: the proportionality check compared nothing"
ok "peak force proportional to speed within every mass and distance ($pairs comparisons)"

# 4. Deterministic: the same seed and N give byte-identical files, with another thread count.
OUT1=$OUT
OUT=$OUT1-again
run_example monte-carlo JOBS=2
for f in draws.csv results.csv summary.txt; do
  cmp "$OUT1/$f" "$OUT/$f" || fail "$f differs between two runs"
done
ok "draws, results and summary byte-identical on a second run (JOBS=2)"
