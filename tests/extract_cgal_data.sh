#!/bin/sh
# Extracts the few surfaces of CGAL's sample data that tests and examples use
# (never committed) into DEST, default <source>/build/cgal-data:
#
#   tests/extract_cgal_data.sh [DEST]
#
# The data comes from Debian's libcgal-demo package
# (/usr/share/doc/libcgal-dev/data.tar.gz), or from $CGAL_DATA_TARBALL.
# Idempotent and safe to run concurrently: files already there are kept, new
# ones are extracted to a temporary folder and renamed into place.
# Exit status: 0 when every file is in DEST, 2 when the tarball is missing.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
dest=${1:-"$here/../build/cgal-data"}
tarball=${CGAL_DATA_TARBALL:-/usr/share/doc/libcgal-dev/data.tar.gz}
files="elephant.off"

missing=""
for f in $files; do
  [ -f "$dest/$f" ] || missing="$missing $f"
done
[ -z "$missing" ] && exit 0

if [ ! -f "$tarball" ]; then
  echo "extract_cgal_data: $tarball not found (apt-get install libcgal-demo, or set CGAL_DATA_TARBALL)" >&2
  exit 2
fi

mkdir -p "$dest"
tmp=$(mktemp -d "$dest/.extract.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
members=""
for f in $missing; do members="$members data/meshes/$f"; done
# shellcheck disable=SC2086  # one word per member
tar -xzf "$tarball" -C "$tmp" $members
for f in $missing; do
  mv -f "$tmp/data/meshes/$f" "$dest/$f"
  echo "extract_cgal_data: $dest/$f"
done
