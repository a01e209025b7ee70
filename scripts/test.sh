#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): installs the dependencies, builds evbatch
# with its tests and runs them all with CTest. Tests that need ../shared (the SMAL_r set) or
# Debian's libcgal-demo meshes skip with a message when those are absent.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
BUILD_DIR=${BUILD_DIR:-$root/build-test} bash "$root/scripts/build.sh" -DEVBATCH_BUILD_TESTS=ON
cd "${BUILD_DIR:-$root/build-test}"
ctest --output-on-failure --timeout 1200 -j "${JOBS:-2}"
