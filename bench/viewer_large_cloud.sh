#!/usr/bin/env bash
# The large-cloud viewer figures of docs/BENCHMARKS.md: a synthetic terrain cloud of POINTS points
# (default 50M, xyz + rgb binary PCD, written under ${TMPDIR:-/tmp} and removed afterwards), then
#   1. cold open: `cloudforge view` from launch to the first LOD node served, the tree built;
#   2. warm open: the same served from its on-disk cache without reading the file (twice);
#   3. headless chromium (software WebGL): time to first frame, bytes moved, orbit frame time
#      (skipped without chromium or the web packages).
# Also the LOD build rate on its own (bench_lod, 1 and 2 threads) and the hash rate.
# usage: bench/viewer_large_cloud.sh [POINTS]
set -euo pipefail
points=${1:-50000000}
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" cloudforge large_cloud_writer bench_lod >/dev/null
cf="$root/build/cloudforge"
work=$(mktemp -d "${TMPDIR:-/tmp}/cloudforge-large.XXXXXX")
trap 'rm -rf "$work"' EXIT
export XDG_CACHE_HOME="$work/xdg"  # the fallback cache, should the folder not be writable
cloud="$work/terrain.pcd"
echo "== writing $points points" >&2
"$root/build/bench/large_cloud_writer" "$points" "$cloud"
echo "file: $(du -h "$cloud" | cut -f1)  cores: $(nproc)  load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== cold open (LOD tree built)"
python3 "$root/bench/viewer_open_timer.py" "$cf" "$cloud"
echo "cache: $(du -h "$work/.terrain.pcd.cloudforge-lod" | cut -f1)"
echo "== warm open (served from the cache, the file not read)"
python3 "$root/bench/viewer_open_timer.py" "$cf" "$cloud"
python3 "$root/bench/viewer_open_timer.py" "$cf" "$cloud"
deps="$root/build/web/deps/node_modules"
if command -v chromium >/dev/null && [[ -d "$deps/playwright-core" ]]; then
  echo "== headless chromium (warm server, software WebGL)"
  CLOUDFORGE_LOD_CACHE=beside NODE_PATH="$deps" node "$root/bench/viewer_orbit.cjs" --cli "$cf" --file "$cloud"
else
  echo "== headless chromium skipped (no chromium or no $deps/playwright-core)"
fi
echo "== LOD build and hash alone ($((points < 20000000 ? points : 16000000)) points)"
CLOUDFORGE_BENCH_POINTS=$((points < 20000000 ? points : 16000000)) "$root/build/bench/bench_lod" \
  --benchmark_filter='BM_BuildLodTree/(1|2)/|Hash' 2>/dev/null | grep -E "^BM_"
