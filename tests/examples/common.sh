# Helpers for the example checks (sourced by check-*.sh): run an example in QUICK mode into its
# build-tree folder, then check its outputs with reasons independent of the example's own arithmetic.
# The caller sets HS_TOOL, OUT, ROOT (the source tree) and PYTHON (may be empty).
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }
case ${PYTHON:-} in *NOTFOUND) PYTHON= ;; esac
[ -x "$HS_TOOL" ] || fail "HS_TOOL=$HS_TOOL is not an executable"
[ -d "$ROOT/examples" ] || fail "ROOT=$ROOT is not the source tree"
# near A B REL WHAT: |A - B| <= REL * max(|B|, 1e-12)
near() {
  awk -v a="$1" -v b="$2" -v r="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; if (s < 1e-12) s = 1e-12
                                         exit !(d <= r * s) }' || fail "$4: $1, expected $2 (relative tolerance $3)"
  ok "$4: $1 (expected $2, tolerance $3)"
}
# well_formed FILE...: each file is well-formed XML with an <svg> root (python3's xml.etree; tests only)
well_formed() {
  if [ -z "${PYTHON:-}" ]; then echo "skip: no python3 for the XML check"; return 0; fi
  for f in "$@"; do
    "$PYTHON" -c 'import sys, xml.etree.ElementTree as E
r = E.parse(sys.argv[1]).getroot()
sys.exit(0 if r.tag == "{http://www.w3.org/2000/svg}svg" else "root is " + r.tag)' "$f" || fail "$f is not a well-formed SVG"
    ok "$(basename "$f") is well-formed XML with an <svg> root"
  done
}
# run_example NAME [VAR=VALUE...]: examples/NAME.sh with QUICK=1 into $OUT (files are overwritten,
# nothing is deleted), failing on a non-zero exit; prints its run time.
run_example() {
  local name=$1 start end
  shift
  mkdir -p "$OUT"
  start=$(date +%s.%N)
  env QUICK=1 HS_TOOL="$HS_TOOL" OUT="$OUT" "$@" bash "$ROOT/examples/$name.sh" || fail "examples/$name.sh exited with $?"
  end=$(date +%s.%N)
  echo "examples/$name.sh (QUICK=1) took $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s"
}
# col FILE NAME: the column number of NAME in a CSV header
col() { head -1 "$1" | tr ',' '\n' | grep -n -x -F "$2" | cut -d: -f1; }
