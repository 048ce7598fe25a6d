#!/usr/bin/env bash
# The code's shape, checked before the tests (issue 16): clang-format (the checked-in .clang-format;
# `clang-format -i FILE` fixes a file), the layers (scripts/check-layers.sh: a layer includes only
# those below it) and the function length in lib/ (scripts/function-length.py: at most 80 lines,
# or named with its reason). Exit 1 with every violation listed.
set -uo pipefail
cd "$(dirname "$0")/.."
rc=0
command -v clang-format >/dev/null || { echo "check-style: clang-format is needed (Debian: clang-format; scripts/setup.sh installs it)" >&2; exit 2; }
mapfile -t files < <(git ls-files 'lib/*.cpp' 'lib/*.hpp' 'apps/*.cpp' 'apps/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp' 'bench/*.hpp')
if ! clang-format --dry-run --Werror "${files[@]}" 2>/tmp/check-style.$$; then
  grep -E "^[^ ].*: (error|warning):" /tmp/check-style.$$ | cut -d: -f1 | sort -u | sed 's/^/check-style: not formatted: /' >&2
  echo "check-style: run clang-format -i on the files above" >&2
  rc=1
fi
rm -f /tmp/check-style.$$
bash scripts/check-layers.sh || rc=1
python3 scripts/function-length.py || rc=1
[ $rc -eq 0 ] && echo "check-style: formatting, layers and function length ok" >&2
exit $rc
