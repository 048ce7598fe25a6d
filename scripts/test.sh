#!/usr/bin/env bash
# Set-up, build and run every test: the release build, then (unless HSTOOL_SKIP_SANITIZE=1) the
# same suite under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
bash scripts/check-style.sh  # formatting, layers, function length (issue 16)
ctest --test-dir build -j2 --output-on-failure

if [ "${HSTOOL_SKIP_SANITIZE:-0}" != "1" ]; then
  start=$(date +%s)
  # -O1 without debug info: the sanitizers need no -O2, and debug info makes the Simbody/CGAL TUs slow to build
  HSTOOL_BUILD_DIR=build-asan bash scripts/setup.sh -DHSTOOL_SANITIZE=ON -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp" \
    ctest --test-dir build-asan -j2 --output-on-failure
  echo "sanitizer build + tests took $(( $(date +%s) - start )) s" >&2
fi
