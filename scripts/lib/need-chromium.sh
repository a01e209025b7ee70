# Sourced by the scripts that drive a headless Chromium (report-3d-check.sh,
# report-screenshots.sh). need_chromium NAME BROWSER: returns when BROWSER runs; installs the
# Debian chromium package (and a font) when missing and running as root; otherwise says how to
# get it, naming the calling script, and exits 2.
need_chromium() {
  local name=$1 browser=$2
  command -v "$browser" >/dev/null && return 0
  if [[ $(id -u) -eq 0 ]]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core
  else
    echo "$name: $browser not found (apt-get install chromium as root)" >&2
    exit 2
  fi
}
