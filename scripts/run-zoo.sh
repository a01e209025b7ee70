#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): installs the dependencies, builds evbatch,
# fetches the default zoo's meshes from Debian's libcgal-demo and runs the main job on it.
# Outputs: out/zoo/ (summary.json, tables/, pairs/, report/). Extra args go to evbatch.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" -DEVBATCH_BUILD_TESTS=OFF -DEVBATCH_BUILD_BENCH=OFF
bash "$root/scripts/fetch-zoo-meshes.sh" "$root/data/zoo"
"$root/build/pipeline/evbatch" --config "$root/configs/zoo.json" "$@"
echo "results: $root/out/zoo/summary.json, tables in $root/out/zoo/tables/"
