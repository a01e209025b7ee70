#!/usr/bin/env bash
# Browser test of the report's 3D views (eval/assets/viewer3d.js): opens PAGE from disk in headless
# Chromium with software WebGL (SwiftShader) and checks that every <div class="ev3d"> rendered,
# i.e. ended with data-ev3d-status="ok" and data-ev3d-pixels >= MIN_PIXELS, and that the page
# logged no console messages (three.js and the viewer log nothing when all is well).
#
# Usage: scripts/report-3d-check.sh PAGE.html [MIN_PIXELS]     (MIN_PIXELS default 2000)
# Environment: SCREENSHOT=path.png also saves a 1400x1000 screenshot of the page (scrolled to the
#              element whose id is SCREENSHOT_HASH, when set);
#              CHROMIUM (default: chromium); EV3D_GL_FLAGS replaces the WebGL flags below.
# Needs chromium and python3 (scripts/install-deps.sh --test); installs chromium when missing and
# running as root. Exits 0 on success, 1 on a failed check, 2 when a tool is missing.
set -euo pipefail
page=${1:?usage: scripts/report-3d-check.sh PAGE.html [MIN_PIXELS]}
min_pixels=${2:-2000}
browser=${CHROMIUM:-chromium}
[[ -f $page ]] || { echo "report-3d-check: $page missing" >&2; exit 1; }
[[ $min_pixels =~ ^[0-9]+$ ]] || { echo "report-3d-check: MIN_PIXELS '$min_pixels' is not a number" >&2; exit 2; }
command -v python3 >/dev/null || { echo "report-3d-check: python3 not found" >&2; exit 2; }
# shellcheck source=lib/need-chromium.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/need-chromium.sh"
need_chromium report-3d-check "$browser"

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
url="file://$(realpath "$page")"
# The flags of scripts/report-screenshots.sh, plus: file access between pages' folders (the
# scripts live in report/assets/), virtual time so that the load and first frame finish before the
# DOM is dumped, and WebGL on SwiftShader through ANGLE (Chromium >= ~120 needs
# --enable-unsafe-swiftshader for it; older builds used --use-gl=swiftshader, tried second).
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
  --disable-component-update --disable-sync --disable-extensions --hide-scrollbars
  --user-data-dir="$profile" --enable-logging=stderr --v=0
  --allow-file-access-from-files --virtual-time-budget=10000)
if [[ -n ${EV3D_GL_FLAGS:-} ]]; then
  read -r -a gl_variants <<<"$EV3D_GL_FLAGS"
  gl_sets=("${gl_variants[*]}")
else
  gl_sets=("--use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader" "--use-gl=swiftshader")
fi

# Prints one line "ID<TAB>STATUS<TAB>PIXELS" per .ev3d div of the dumped DOM on stdin.
parse='
import html.parser, sys
class P(html.parser.HTMLParser):
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "div" and "ev3d" in (a.get("class") or "").split():
            print("\t".join([a.get("data-src-id") or "?", a.get("data-ev3d-status") or "unset (viewer3d.js did not run)",
                             a.get("data-ev3d-pixels") or "0"]))
P().feed(sys.stdin.read())
'
for gl in "${gl_sets[@]}"; do
  read -r -a gl_flags <<<"$gl"
  timeout 90 "$browser" "${flags[@]}" "${gl_flags[@]}" --dump-dom "$url" >"$profile/dom" 2>"$profile/log" || {
    echo "FAIL $page: chromium --dump-dom exited $?" >&2; tail -n5 "$profile/log" >&2; exit 1; }
  python3 -c "$parse" <"$profile/dom" >"$profile/divs"
  # Another WebGL flag set is tried only when no div got WebGL at all.
  grep -qvP '\tno-webgl\t' "$profile/divs" && break
  [[ -s $profile/divs ]] || break
done

failures=0
[[ -s $profile/divs ]] || { echo "FAIL $page: no <div class=\"ev3d\"> in the page" >&2; failures=$((failures + 1)); }
while IFS=$'\t' read -r id status pixels; do
  if [[ $status != ok ]]; then
    echo "FAIL $page: div ev3d data-src-id=$id: status '$status'" >&2; failures=$((failures + 1))
  elif ((pixels < min_pixels)); then
    echo "FAIL $page: div ev3d data-src-id=$id: $pixels pixels < $min_pixels" >&2; failures=$((failures + 1))
  else
    echo "ok $page: div ev3d data-src-id=$id: $pixels pixels"
  fi
done <"$profile/divs"

# Every console message of the page appears in the log as ":CONSOLE:<line>]" (this build logs
# console.log, warn and error alike at INFO). WebGL's own performance notes on SwiftShader
# (readPixels stalls, the software fallback notice) are not the page's errors.
grep -E ':CONSOLE[:(]|Uncaught|Failed to load|ERR_FILE_NOT_FOUND|net::ERR' "$profile/log" |
  grep -vE 'GL Driver Message \(OpenGL, Performance|Automatic fallback to software WebGL' >"$profile/err" || true
if [[ -s $profile/err ]]; then
  echo "FAIL $page: console errors:" >&2; cat "$profile/err" >&2; failures=$((failures + 1))
fi

if [[ -n ${SCREENSHOT:-} ]]; then
  mkdir -p "$(dirname "$SCREENSHOT")"
  if timeout 90 "$browser" "${flags[@]}" "${gl_flags[@]}" --screenshot="$(realpath -m "$SCREENSHOT")" \
      --window-size=1400,1000 "$url${SCREENSHOT_HASH:+#$SCREENSHOT_HASH}" >/dev/null 2>>"$profile/log" &&
      [[ -s $SCREENSHOT ]]; then
    echo "screenshot $SCREENSHOT ($(stat -c %s "$SCREENSHOT") bytes)"
  else
    echo "FAIL $page: screenshot failed" >&2; failures=$((failures + 1))
  fi
fi
echo "report-3d-check: $page, $(wc -l <"$profile/divs") views, WebGL flags '${gl_flags[*]}', $failures failures"
((failures == 0))
