#!/usr/bin/env bash
# Side-by-side filter and search times of cloudforge, PCL 1.13 and Open3D 0.16 on the same clouds,
# in one run, with the ratios issue 4 targets: voxel grid, statistical and radius outlier removal
# and k-nearest (k = 10) over every point, on table_scene_mug_stereo_textured.pcd (its 209k finite
# points) and a synthetic 5M-point cloud (four merged scans of the built-in scene, 0.5% outliers).
# Every side works on the finite points as x y z only, loaded before timing; times include
# building kd-trees. Each number is the median of RUNS runs (RUNS_LARGE on the 5M cloud), taken in
# rounds that run cloudforge, PCL and Open3D once each, so that a change in the machine's load
# (these machines are shared) hits every side alike.
# Usage: bench/compare_filters.sh [RUNS] [RUNS_LARGE] (defaults 5 and 3). Needs
# `scripts/setup.sh --bench` (libpcl-dev, python3-open3d) and $CLOUDFORGE_DATA (default
# ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
runs=${1:-5}
runs_large=${2:-3}
source "$(dirname "$0")/compare_common.sh" filter_timer
timer="$build/bench/filter_timer"
g++ -O2 -std=c++17 -fopenmp "$root/bench/peers/pcl_filters.cpp" -o "$work/pcl_filters" \
  $(pkg-config --cflags --libs pcl_io pcl_common pcl_filters pcl_search pcl_kdtree) -w
"$timer" make 5000000 "$work/synthetic_5m.pcd"
table="$data/clouds/table_scene_mug_stereo_textured.pcd"
[[ -f "$table" ]] || { echo "compare_filters: $table not found (set CLOUDFORGE_DATA)" >&2; exit 1; }

printf '%-9s %-14s %9s %9s %9s %9s %9s %9s  %9s %9s %9s\n' cloud operation cloudforge pcl open3d \
  pcl/ours o3d/ours best/ours n_ours n_pcl n_o3d
median() {  # the line with the median first field
  sort -g -k1,1 | awk '{ line[NR] = $0 } END { print line[int((NR + 1) / 2)] }'
}
row() {  # row NAME FILE RUNS OP ARGS...
  local name=$1 file=$2 n=$3 op=$4
  shift 4
  cat "$file" >/dev/null  # warm the page cache for every side alike
  local r ours="" pcl="" o3d=""
  for ((r = 0; r < n; ++r)); do
    ours+="$("$timer" "$op" "$file" 1 "$@")"$'\n'
    pcl+="$("$work/pcl_filters" "$op" "$file" 1 "$@")"$'\n'
    o3d+="$(/usr/bin/python3 "$root/bench/peers/open3d_filters.py" "$op" "$file" 1 "$@")"$'\n'
  done
  ours=$(printf '%s' "$ours" | median)
  pcl=$(printf '%s' "$pcl" | median)
  o3d=$(printf '%s' "$o3d" | median)
  awk -v name="$name" -v op="$op $*" -v a="$ours" -v p="$pcl" -v o="$o3d" 'BEGIN {
    split(a, A, " "); split(p, P, " "); split(o, O, " ")
    best = P[1] < O[1] ? P[1] : O[1]
    printf "%-9s %-14s %8.3fs %8.3fs %8.3fs %8.2fx %8.2fx %8.2fx  %9d %9d %9d\n", name, op,
      A[1], P[1], O[1], P[1] / A[1], O[1] / A[1], best / A[1], A[2], P[2], O[2]
    if (A[3] + 0 != 0) {
      printf "%-24s sum of squared neighbour distances: %s %s %s\n", "", A[3], P[3], O[3]
    }
  }'
}
for cloud in table synthetic; do
  file=$table n=$runs
  [[ $cloud == table ]] || file=$work/synthetic_5m.pcd n=$runs_large
  row "$cloud" "$file" "$n" voxel 0.01
  row "$cloud" "$file" "$n" sor 50 1
  row "$cloud" "$file" "$n" ror 0.01 5
  row "$cloud" "$file" "$n" knn 10
done
echo "(median of $runs runs on table_scene, $runs_large on synthetic_5m; $(nproc) cores;" \
  "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
echo "n_* = voxels / points kept / neighbours found. Open3D's statistical outlier removal averages"
echo "over the point itself and its k - 1 nearest others (PCL and cloudforge: the k nearest others),"
echo "so its count differs; its voxel lattice is anchored at the cloud's minimum corner (PCL's at 0)."
