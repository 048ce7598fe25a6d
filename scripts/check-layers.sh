#!/usr/bin/env bash
# The folder layout is the architecture (docs/architecture.md): a layer may include only itself and
# the layers below it. core < model < {multibody, geometry, numerics, io} < analyses; apps/ may
# include everything; the four middle layers do not include each other. Prints every violation.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 - <<'PY'
import re, subprocess, sys
rank = {"core": 0, "model": 1, "multibody": 2, "geometry": 2, "numerics": 2, "io": 2, "analyses": 3}
files = subprocess.check_output(["git", "ls-files", "lib"]).decode().split()
bad = []
for f in files:
    m = re.match(r"lib/(?:include/hstool|src)/([a-z_]+)/", f)
    if not m or not f.endswith((".cpp", ".hpp")):
        continue
    own = m.group(1)
    if own not in rank:
        bad.append(f"{f}: folder '{own}' is not a layer")
        continue
    for n, line in enumerate(open(f), 1):
        inc = re.match(r'\s*#include "(?:hstool/)?([a-z_]+)/', line)
        if not inc:
            continue
        dep = inc.group(1)
        if dep not in rank or dep == own:
            continue
        if rank[dep] > rank[own] or (rank[dep] == rank[own]):
            bad.append(f"{f}:{n}: layer '{own}' includes '{dep}'")
for b in bad:
    print("check-layers:", b)
sys.exit(1 if bad else 0)
PY
