#!/usr/bin/env bash
# Browser test of the HTML report: opens report/index.html and one pair page of a real
# run in headless Chromium (from disk, no network), fails on console errors or missing content,
# and saves screenshots into docs/report/.
#
# Usage: scripts/report-screenshots.sh [RUN_DIR] [PAIR_STEM]
#        scripts/report-screenshots.sh --page FILE NEEDLE...
#   RUN_DIR    an evbatch output folder that holds report/ (default: out/zoo)
#   PAIR_STEM  pair page to open, e.g. bull__cow (default: the first pair page with wrong pairs
#              and a returned electors-voting pair)
#   --page     checks one self-contained page the same way (no console errors, every NEEDLE in
#              the DOM, no network or scripts), e.g. the nightly trend page. Report pages may
#              load only report/assets/ scripts (the 3D view), which report-3d-check.sh runs.
# Environment: SCREENSHOT_DIR (default docs/report), CHROMIUM (default: chromium).
# Installs Debian's chromium when missing and running as root.
set -euo pipefail
cd "$(dirname "$0")/.."
page_file=""
if [[ ${1:-} == --page ]]; then
  page_file=${2:?--page needs a file}
  shift 2
  page_needles=("$@")
  set --
fi
run_dir=${1:-out/zoo}
report="$run_dir/report"
shots=${SCREENSHOT_DIR:-docs/report}
browser=${CHROMIUM:-chromium}

# shellcheck source=lib/need-chromium.sh
source scripts/lib/need-chromium.sh  # the working directory is the repository root
need_chromium report-screenshots "$browser"
if [[ -z $page_file ]]; then
[[ -f "$report/index.html" ]] || { echo "report-screenshots: $report/index.html missing" >&2; exit 1; }

pair=${2:-}
if [[ -z "$pair" ]]; then
  # The checks below need both: a wrong pair and a vote-matrix cell of a returned pair (a pair
  # with no electors has wrong baseline pairs but no chosen cell).
  pair=$(grep -l 'class="wrong"' "$report"/pairs/*.html 2>/dev/null | xargs -r grep -l 'class="chosen"' |
    sort | head -n1 | xargs -r basename -s .html)
fi
[[ -n "$pair" && -f "$report/pairs/$pair.html" ]] || { echo "report-screenshots: no pair page '$pair'" >&2; exit 1; }
fi

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
mkdir -p "$shots"
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
  --disable-component-update --disable-sync --disable-extensions --hide-scrollbars
  --user-data-dir="$profile" --enable-logging=stderr --v=0)

failures=0
# check NAME FILE HEIGHT NEEDLE...: DOM dump must contain every NEEDLE; no console errors.
check() {
  local name=$1 file=$2 height=$3
  shift 3
  local url="file://$(realpath "$file")"
  local log="$profile/$name.log" dom="$profile/$name.dom"
  timeout 60 "$browser" "${flags[@]}" --dump-dom "$url" >"$dom" 2>"$log" || {
    echo "FAIL $name: chromium --dump-dom exited $?" >&2; failures=$((failures + 1)); return; }
  # With --enable-logging=stderr every console message of the page is logged as ":CONSOLE:<line>]";
  # the report's only scripts are the 3D view's, which log nothing when all is well, so any such
  # line (or a failed load) is an error, except WebGL's own notes on a machine without a GPU.
  if grep -E ':CONSOLE[:(]|Uncaught|Failed to load|ERR_FILE_NOT_FOUND|net::ERR' "$log" |
      grep -vE 'GL Driver Message|WebGL' >"$profile/$name.err"; then
    echo "FAIL $name: console errors:" >&2; cat "$profile/$name.err" >&2; failures=$((failures + 1))
  fi
  for needle in "$@"; do
    grep -qF -- "$needle" "$dom" || { echo "FAIL $name: '$needle' not in DOM" >&2; failures=$((failures + 1)); }
  done
  timeout 60 "$browser" "${flags[@]}" --screenshot="$shots/$name.png" --window-size=1400,"$height" "$url" \
    2>>"$log" >/dev/null || { echo "FAIL $name: screenshot failed" >&2; failures=$((failures + 1)); return; }
  echo "ok $name: $shots/$name.png ($(stat -c %s "$shots/$name.png") bytes)"
}

if [[ -n $page_file ]]; then
  [[ -f $page_file ]] || { echo "report-screenshots: $page_file missing" >&2; exit 1; }
  grep -qE 'https?://|<script|<link ' "$page_file" && {
    echo "FAIL $page_file references the network or scripts" >&2; failures=$((failures + 1)); }
  check "$(basename "$page_file" .html)" "$page_file" 1200 "${page_needles[@]}"
  echo "report-screenshots: $page_file, $failures failures"
  ((failures == 0))
  exit
fi

start=$(date +%s.%N)
# Every relative link of every report page must name an existing file (pages open from disk).
broken=0
while IFS= read -r page; do
  dir=$(dirname "$page")
  while IFS= read -r href; do
    target=${href#href=\"}; target=${target%\"}
    [[ $target == http* || $target == \#* ]] && continue
    target=$(printf '%b' "${target//%/\\x}")  # undo percent-encoding
    [[ -f "$dir/$target" ]] || { echo "FAIL broken link in $page: $target" >&2; broken=$((broken + 1)); }
  done < <(grep -o 'href="[^"#]*"' "$page" | sort -u)
done < <(find "$report" -name '*.html' | sort)
failures=$((failures + broken))
grep -lE 'https?://|<link ' -r "$report" --include='*.html' && {
  echo "FAIL report pages reference the network" >&2; failures=$((failures + 1)); }
# Scripts: only the 3D view's data and the files under report/assets/, each present.
while IFS= read -r page; do
  while IFS= read -r tag; do
    if [[ $tag =~ ^\<script\ src=\"(\.\./assets/[^\"]+)\"\>$ ]]; then
      [[ -f "$(dirname "$page")/${BASH_REMATCH[1]}" ]] ||
        { echo "FAIL missing script in $page: ${BASH_REMATCH[1]}" >&2; failures=$((failures + 1)); }
    elif [[ $tag != '<script type="application/json" id="ev3d-data">' ]]; then
      echo "FAIL unexpected script in $page: $tag" >&2; failures=$((failures + 1))
    fi
  done < <(grep -o '<script[^>]*>' "$page" | sort -u)
done < <(find "$report" -name '*.html' | sort)

check index "$report/index.html" 1500 '<svg class="heatmap"' 'href="pairs/' '<h2>Methods</h2>'
check pair "$report/pairs/$pair.html" 1600 '<svg class="corr"' 'class="votes"' 'class="levels"' 'class="wrong"'
check pair-full "$report/pairs/$pair.html" 2000 'class="chosen"'
# The 3D view of every pair page (at most the first 12 besides the chosen one) in software
# WebGL: a rendered, non-blank canvas and no console errors; the chosen pair's is screenshot.
SCREENSHOT="$shots/pair-3d.png" CHROMIUM="$browser" \
  bash "$(dirname "$0")/report-3d-check.sh" "$report/pairs/$pair.html" || failures=$((failures + 1))
while IFS= read -r page; do
  [[ $page == "$report/pairs/$pair.html" ]] && continue
  CHROMIUM="$browser" bash "$(dirname "$0")/report-3d-check.sh" "$page" >/dev/null ||
    { echo "FAIL 3D view of $page" >&2; failures=$((failures + 1)); }
done < <(find "$report/pairs" -name '*.html' | sort | head -n 12)
end=$(date +%s.%N)
echo "report-screenshots: pair $pair, $(awk "BEGIN{printf \"%.1f\", $end-$start}") s, $failures failures"
((failures == 0))
