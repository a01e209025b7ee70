#!/usr/bin/env bash
# Unpack the evbatch "zoo" meshes from Debian's libcgal-demo data archive into DEST/meshes/.
#
#   scripts/fetch-zoo-meshes.sh DEST        (the zoo config expects DEST = <repo>/data/zoo)
#
# Only the zoo meshes are extracted: quadrupeds bear bull camel cow diplodocus elephant triceratops,
# the biped dino, humanoids man homer armadillo, and pig (pig.off and pig.stl; both are open meshes
# and the pig is not in configs/zoo.json, see docs/landmarks.md). Idempotent: files already
# present with the archive's content are left alone.
set -euo pipefail

ARCHIVE=${EVBATCH_CGAL_DATA_ARCHIVE:-/usr/share/doc/libcgal-dev/data.tar.gz}
MESHES=(bear bull camel cow dino diplodocus elephant pig triceratops man homer armadillo)
EXTRA_FILES=(pig.stl)

die() { echo "fetch-zoo-meshes: error: $*" >&2; exit 1; }

[[ $# -eq 1 ]] || die "usage: $0 DEST   (meshes go to DEST/meshes/)"
DEST=$1

if [[ ! -f $ARCHIVE ]]; then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "fetch-zoo-meshes: $ARCHIVE is absent; installing libcgal-demo" >&2
    apt-get install -y libcgal-demo >&2 || die "apt-get install -y libcgal-demo failed"
  fi
  [[ -f $ARCHIVE ]] || die "$ARCHIVE not found: install the Debian package libcgal-demo (as root: apt-get install -y libcgal-demo)"
fi

members=()
for m in "${MESHES[@]}"; do members+=("data/meshes/$m.off"); done
for f in "${EXTRA_FILES[@]}"; do members+=("data/meshes/$f"); done

mkdir -p "$DEST/meshes" || die "cannot create $DEST/meshes"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/evbatch-zoo.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

tar -xzf "$ARCHIVE" -C "$tmp" "${members[@]}" \
  || die "could not extract ${members[*]} from $ARCHIVE (is it the libcgal-demo data archive?)"

updated=0
for member in "${members[@]}"; do
  name=${member##*/}
  src=$tmp/$member
  [[ -s $src ]] || die "$member is missing or empty in $ARCHIVE"
  if ! cmp -s "$src" "$DEST/meshes/$name"; then
    cp "$src" "$DEST/meshes/$name.part" && mv -f "$DEST/meshes/$name.part" "$DEST/meshes/$name"
    updated=$((updated + 1))
  fi
done
echo "fetch-zoo-meshes: ${#members[@]} meshes in $DEST/meshes ($updated updated)"
