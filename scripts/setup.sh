#!/usr/bin/env bash
# Installs the Debian 12 packages hs-tool needs to build and test (only the missing ones, so a
# second run is fast), then configures and builds into ${HSTOOL_BUILD_DIR:-build}.
# Extra arguments go to the CMake configure step, e.g. scripts/setup.sh -DHSTOOL_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."

PKGS=(build-essential cmake pkg-config
      libsimbody-dev libeigen3-dev libcli11-dev nlohmann-json3-dev libcgal-dev
      liburdfdom-dev liborocos-kdl-dev
      libgtest-dev libgmock-dev googletest libbenchmark-dev
      python3 python3-jsonschema clang-format jq
      chromium-headless-shell)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

BUILD=${HSTOOL_BUILD_DIR:-build}
# HSTOOL_UNITY: a clean build compiles the library a batch of files at a time (about half the time)
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DHSTOOL_UNITY=ON "$@" >&2
cmake --build "$BUILD" -j2 >&2
