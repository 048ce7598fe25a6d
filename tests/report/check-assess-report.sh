#!/usr/bin/env bash
# The assess report in a real browser (issue 19): hs-tool assess --report on the shipped UR3e
# pick-and-place, the page checked for self-containment (no script, no external asset), rendered by
# headless Chromium to the DOM and to a PNG, and the PNG checked not blank or broken (png_check.py).
# Exit 77 (ctest: skipped) when no Chromium is installed; scripts/setup.sh installs it, so .ci/run runs it.
# Usage: check-assess-report.sh HS_TOOL OUTDIR SOURCE_DIR PYTHON
set -euo pipefail
HS=$1 OUT=$2 ROOT=$3 PY=$4
CHROME=""
for c in chromium-headless-shell chromium chromium-browser; do
  if command -v "$c" >/dev/null 2>&1; then CHROME=$(command -v "$c"); break; fi
done
if [ -z "$CHROME" ]; then echo "no Chromium (chromium-headless-shell or chromium): skipped"; exit 77; fi
mkdir -p "$OUT"
cd "$ROOT"
"$HS" assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv \
  --report "$OUT/report.html" > "$OUT/assess.json"
html="$OUT/report.html"
fail() { echo "FAIL: $*" >&2; exit 1; }
grep -q '<!DOCTYPE html>' "$html" || fail "no doctype"
if grep -Eiq '<script|<link |<img |<iframe|src=|@import|url\(' "$html"; then fail "the page is not self-contained"; fi
if grep -Eo 'https?://[^" ]*' "$html" | grep -v '^http://www.w3.org/2000/svg$' | grep -q .; then fail "an external URL in the page"; fi
grep -Eq 'nan|NaN|inf[^o]' "$html" && fail "a non-finite number in the page"
# The rendered DOM: every region has its plot, the sections are there (the browser parsed the page).
flags=(--no-sandbox --disable-gpu --hide-scrollbars --no-first-run --disable-dev-shm-usage)
timeout 120 "$CHROME" "${flags[@]}" --dump-dom "file://$html" > "$OUT/dom.html" 2> "$OUT/chromium-dom.log" || fail "chromium --dump-dom failed"
regions=$(jq ".regions | length" "$OUT/assess.json")
svgs=$(grep -o '<svg' "$OUT/dom.html" | wc -l)
[ "$svgs" -eq "$regions" ] || fail "$svgs plots in the rendered page, $regions regions assessed"
for s in "Robot, scenario and trajectory" "Ratio over time per body region" "Per link and body region" "Worst cases" \
         "Method and assumptions" "speed-scaling factor"; do
  grep -q "$s" "$OUT/dom.html" || fail "section '$s' missing in the rendered page"
done
# The numbers on the page are the assessment's (the JSON output of the same run).
# (the page rounds the factor down, toward the safe side: at most the JSON's, within its 4 digits)
scale=$(jq -r ".summary.speed_scale_factor" "$OUT/assess.json")
page=$(grep -o 'factor <b>[0-9.e+-]*</b>' "$OUT/dom.html" | head -1 | sed 's/factor <b>//; s/<\/b>//')
[ -n "$page" ] || fail "no speed-scaling factor on the page"
awk -v p="$page" -v s="$scale" 'BEGIN { exit !(p <= s && p >= s * (1 - 1e-3)) }' ||
  fail "the page's speed-scaling factor $page is not the JSON's $scale rounded down"
timeout 120 "$CHROME" "${flags[@]}" --window-size=1200,2400 --screenshot="$OUT/report.png" "file://$html" \
  > "$OUT/chromium-shot.log" 2>&1 || fail "chromium --screenshot failed"
"$PY" "$ROOT/tests/report/png_check.py" "$OUT/report.png"
echo "ok: $OUT/report.png"
