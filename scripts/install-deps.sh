#!/usr/bin/env bash
# Installs the Debian 12 packages evbatch needs to build, test and run. Idempotent; run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libtbb-dev libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  nlohmann-json3-dev libcli11-dev libxxhash-dev libbenchmark-dev libgtest-dev libgmock-dev
  libsqlite3-dev sqlite3
  libcgal-demo
)
# clang 16 with the libFuzzer and sanitizer runtimes and llvm-symbolizer (readable reports), for
# the fuzz harnesses (scripts/fuzz.sh); Debian 12's default clang 14 cannot compile C++20 lambdas
# that capture structured bindings.
fuzz_packages=(clang-16 libclang-rt-16-dev llvm-16)
# --test: headless Chromium for the report's browser test (scripts/report-screenshots.sh);
# --fuzz: the fuzzing toolchain.
case ${1:-} in
  --test) packages+=(chromium fonts-dejavu-core python3) ;;
  --fuzz) packages+=("${fuzz_packages[@]}") ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
