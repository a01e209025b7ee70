#!/usr/bin/env bash
# Configures and builds evbatch (Release) into BUILD_DIR (default: build). Extra args go to cmake.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# CGAL translation units need ~1.5 GiB each; the machines here have 2 cores.
cmake --build "$build_dir" --parallel "${JOBS:-$(nproc)}"
