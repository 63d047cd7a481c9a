#!/usr/bin/env bash
# Regenerates tests/fixtures/pcl_reference.txt: what PCL 1.13 reads from every PCD file in
# $CLOUDFORGE_DATA (needs libpcl-dev). Usage: tools/pcl_reference/make_fixture.sh [DATA_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
data=${1:-${CLOUDFORGE_DATA:-$root/../shared/data}}
build=$(mktemp -d)
trap 'rm -rf "$build"' EXIT
g++ -O2 -std=c++17 "$here/pcl_reference.cpp" -o "$build/pcl_reference" \
  $(pkg-config --cflags --libs pcl_io pcl_common) -w
cd "$data"
files=$(find clouds rgbd -name '*.pcd' | sort)
{
  echo "# Produced by tools/pcl_reference/make_fixture.sh with PCL $(pkg-config --modversion pcl_io)"
  # shellcheck disable=SC2086
  "$build/pcl_reference" $files | sed 's|^file \([^ ]*\)|file \1|'
} > "$root/tests/fixtures/pcl_reference.txt"
echo "wrote $root/tests/fixtures/pcl_reference.txt"
