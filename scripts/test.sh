#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): installs the dependencies, builds evbatch
# with its tests and runs them all with CTest. Tests that need ../shared (the SMAL_r set) or
# Debian's libcgal-demo meshes skip with a message when those are absent.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh" --test
BUILD_DIR=${BUILD_DIR:-$root/build-test} bash "$root/scripts/build.sh" -DEVBATCH_BUILD_TESTS=ON
build_dir=${BUILD_DIR:-$root/build-test}
# The browser and Slurm checks run below and in .ci/run, never from ctest (registered only with
# -DEVBATCH_TEST_SCRIPTS=ON: tests/CMakeLists.txt).
(cd "$build_dir" && ctest --output-on-failure --timeout 1200 -j "${JOBS:-2}" \
  --label-exclude '^(browser|slurm)$')

# The benchmark regression checker's, the scale benchmark's (with a stand-in evbatch), the
# augmented zoo's and the robustness benchmark's own tests (standard-library Python; the last
# drives build_dir's evbatch_mesh_variant on meshes it writes itself).
python3 "$root/scripts/tests/test_bench_compare.py"
python3 "$root/scripts/tests/test_scale_bench.py"
python3 "$root/scripts/tests/test_augment_zoo.py"
EVBATCH_MESH_VARIANT="$build_dir/core/mesh/evbatch_mesh_variant" \
  python3 "$root/scripts/tests/test_robustness.py"

# The report and the nightly trend page in headless Chromium (scripts/browser-test.sh).
EVBATCH="$build_dir/pipeline/evbatch" bash "$root/scripts/browser-test.sh"
