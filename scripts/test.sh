#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): installs the dependencies, builds evbatch
# with its tests and runs them all with CTest. Tests that need ../shared (the SMAL_r set) or
# Debian's libcgal-demo meshes skip with a message when those are absent.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh" --test
BUILD_DIR=${BUILD_DIR:-$root/build-test} bash "$root/scripts/build.sh" -DEVBATCH_BUILD_TESTS=ON
build_dir=${BUILD_DIR:-$root/build-test}
(cd "$build_dir" && ctest --output-on-failure --timeout 1200 -j "${JOBS:-2}")

# The benchmark regression checker's and the robustness benchmark's own tests (standard-library
# Python; the latter drives build_dir's evbatch_mesh_variant on meshes it writes itself).
python3 "$root/scripts/tests/test_bench_compare.py"
EVBATCH_MESH_VARIANT="$build_dir/core/mesh/evbatch_mesh_variant" \
  python3 "$root/scripts/tests/test_robustness.py"

# The report in a real browser: a small real zoo run, then headless Chromium loads every page,
# checks for console errors and broken links, and saves screenshots.
export EVBATCH_ROOT="$root"
report_run=$(mktemp -d)
trap 'rm -rf "$report_run"' EXIT
bash "$root/scripts/fetch-zoo-meshes.sh" "$root/data/zoo" >/dev/null
cat > "$report_run/zoo-small.json" <<JSON
{"name": "zoo-small",
 "models": [
  {"id": "cow", "mesh": "$root/data/zoo/meshes/cow.off", "landmarks": "$root/configs/zoo/landmarks/cow.landmarks.json", "class": "quadruped"},
  {"id": "elephant", "mesh": "$root/data/zoo/meshes/elephant.off", "landmarks": "$root/configs/zoo/landmarks/elephant.landmarks.json", "class": "quadruped"},
  {"id": "triceratops", "mesh": "$root/data/zoo/meshes/triceratops.off", "landmarks": "$root/configs/zoo/landmarks/triceratops.landmarks.json", "class": "quadruped"}],
 "pairs": "all", "output_dir": "$report_run/out", "cache_dir": "$report_run/cache"}
JSON
"$build_dir/pipeline/evbatch" --config "$report_run/zoo-small.json" --quiet
SCREENSHOT_DIR="$report_run/shots" bash "$root/scripts/report-screenshots.sh" "$report_run/out"

# The nightly trend page from two records with quality figures (this run's summary, and the same
# with precision 0.02 lower, which the comparison must flag), in the same headless Chromium.
history="$report_run/history"
mkdir -p "$history"
python3 - "$report_run/out/summary.json" "$history" <<'PY'
import copy, json, os, sys
sys.path.insert(0, os.path.join(os.environ.get("EVBATCH_ROOT", "."), "scripts"))
import bench_compare
summary = json.load(open(sys.argv[1]))
worse = copy.deepcopy(summary)
for counts in worse["methods"].values():
    if isinstance(counts.get("precision"), (int, float)):
        counts["precision"] = max(0.0, counts["precision"] - 0.02)
for i, (s, commit, date) in enumerate([(summary, "1111111", "2026-12-01T03:00:00+00:00"),
                                       (worse, "2222222", "2026-12-02T03:00:00+00:00")]):
    record = bench_compare.make_record(bench_compare.quality_figures({"zoo": s}), commit,
                                       machine={"nproc": 2}, date=date)
    json.dump(record, open(os.path.join(sys.argv[2], f"record-{i}.json"), "w"))
PY
if python3 "$root/scripts/bench_compare.py" compare --baseline "$history/record-0.json" \
    --current "$history/record-1.json" >"$report_run/compare.txt"; then
  echo "nightly comparison missed a 0.02 precision drop" >&2; cat "$report_run/compare.txt" >&2; exit 1
fi
bash "$root/scripts/nightly-bench" --history "$history"
SCREENSHOT_DIR="$report_run/shots" bash "$root/scripts/report-screenshots.sh" --page \
  "$history/index.html" "evbatch nightly trends" "quality/zoo/collection_consistency/precision" "<svg"
echo "browser test: passed"
