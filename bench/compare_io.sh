#!/usr/bin/env bash
# Side-by-side read times of cloudforge, PCL 1.13 and Open3D 0.16 on the same files, in one run,
# with the ratios the foundation issue targets. Usage: bench/compare_io.sh [POINTS] [RUNS]
# (defaults 10000000 and 5). Needs `scripts/setup.sh --bench` (libpcl-dev, python3-open3d).
set -euo pipefail
points=${1:-10000000}
runs=${2:-5}
source "$(dirname "$0")/compare_common.sh" read_timer
g++ -O2 -std=c++17 "$root/bench/peers/pcl_read.cpp" -o "$work/pcl_read" \
  $(pkg-config --cflags --libs pcl_io pcl_common) -w
timer="$build/bench/read_timer"
"$timer" make "$points" "$work"

median() { awk '{print $1}'; }
printf '%-20s %10s %10s %10s %10s %10s %10s %10s %10s\n' file cloudforge pcl open3d \
  copy warmcopy pcl/ours o3d/ours ours/warm
for f in xyz_binary.pcd xyz_binary.ply xyz_compressed.pcd; do
  path="$work/$f"
  cat "$path" >/dev/null  # warm the page cache for every reader alike
  ours=$("$timer" ours "$path" "$runs" | median)
  pcl=$("$work/pcl_read" "$path" "$runs" | median)
  o3d=$(/usr/bin/python3 "$root/bench/peers/open3d_read.py" "$path" "$runs" | median)
  copy=$("$timer" copy "$path" "$runs" | median)
  warm=$("$timer" warmcopy "$path" "$runs" | median)
  awk -v f="$f" -v a="$ours" -v p="$pcl" -v o="$o3d" -v c="$copy" -v w="$warm" 'BEGIN {
    printf "%-20s %9.3fs %9.3fs %9.3fs %9.3fs %9.3fs %9.2fx %9.2fx %9.2fx\n", f, a, p, o, c, w, p/a, o/a, a/w }'
done
echo "copy: the file read into a fresh buffer; warmcopy: into a buffer already in memory"
echo "($points points, median of $runs runs, $(nproc) cores, $(date -u +%F))"
