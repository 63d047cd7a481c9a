#!/usr/bin/env bash
# Side-by-side region growing and organized multi-plane segmentation of cloudforge and PCL 1.13
# on the same input, in one run (bench/region_growing_timer.cpp, bench/peers/pcl_region_growing
# .cpp; each side's file says exactly what its timing covers):
#   smooth  RegionGrowing on the finite points of table_scene_mug_stereo_textured.pcd and
#           milk_cartoon_all_small_clorox.pcd: k 30 (normals and growing), 3 degrees, curvature
#           0.05, 50 .. 1000000 points. time: the growing with its kd-tree and kNN lists;
#           prep: the normals (ours add_normals, PCL's NormalEstimation), not in time.
#   color   RegionGrowingRGB on milk_cartoon_all_small_clorox.pcd: point colour 10, region colour
#           6, distance 0.05 m, k 30, 100 region neighbours, 600 .. 1000000 points (one run:
#           PCL's merging takes half a minute); prep 0.
#   planes  OrganizedMultiPlaneSegmentation on table_scene_mug_stereo_textured.pcd: integral
#           normals (covariance, half window 10 px = PCL's smoothing size 20, depth change 0.02),
#           1000 inliers, 3 degrees, 0.02 m, curvature 0.01. time: normals + planes + boundaries;
#           prep: planes + boundaries on given normals.
# `ours` uses every core, `ours_1t` one thread; every PCL class here is single-threaded. The
# agreement columns compare segments as point sets (bench/score_segments.py): the row's 5
# largest sizes, the Jaccard overlap of each with its best-matching segment on the other side
# (ours rows: PCL's; PCL rows: ours), that overlap averaged over all the row's segments by size,
# and whether the two sets of segments are identical. `pcl@ours` is PCL's algorithm run on our
# normals and curvature, so the algorithms alone are compared (its time: one run).
#   milk~   the smooth and color cases on the milk scene jittered by 20 um (no distance ties), one
#           run each.
# Usage: bench/compare_region_growing.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench` and
# $CLOUDFORGE_DATA (default ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR
# names another build folder.
set -euo pipefail
runs=${1:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" region_growing_timer
ours="$build/bench/region_growing_timer"
peer="$work/pcl_region_growing"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_region_growing.cpp" -o "$peer" \
  $(pkg-config --cflags --libs pcl_segmentation pcl_features pcl_io pcl_common pcl_kdtree \
    pcl_search pcl_filters) -w

table="$data/clouds/table_scene_mug_stereo_textured.pcd"
milk="$data/clouds/milk_cartoon_all_small_clorox.pcd"
for f in "$table" "$milk"; do
  [[ -f "$f" ]] || { echo "compare_region_growing: $f missing (set CLOUDFORGE_DATA)" >&2; exit 1; }
  cat "$f" >/dev/null  # warm the page cache for every side alike
done

printf '%-13s %-8s %9s %9s %8s %5s %-34s %-30s %6s %-4s\n' case side time prep pcl/side \
  segs largest jaccard_top5 wjacc same
# row CASE SIDE "SECONDS SEGMENTS PREP" PCL_SECONDS SEGMENTS_FILE PCL_SEGMENTS_FILE
row() {
  local score
  score=$(python3 "$root/bench/score_segments.py" "$5" "$6")
  awk -v c="$1" -v side="$2" -v s="$3" -v p="$4" -v score="$score" 'BEGIN {
    split(s, S, " "); split(score, A, " ")
    printf "%-13s %-8s %7.1fms %7.1fms %7.2fx %5d %-34s %-30s %6s %-4s\n", c, side, S[1] * 1e3,
      S[3] * 1e3, p / S[1], S[2], A[4], A[6], A[7], A[3] }'
}
# block CASE MODE FILE RUNS ARGS...: ours, ours_1t, pcl and (smooth, planes) pcl@ours rows.
block() {
  local name=$1 mode=$2 file=$3 n=$4 o o1 p q=""
  shift 4
  local extra=() normals=()
  if [[ $mode != color ]]; then extra=(-) && normals=("$work/normals.bin"); fi
  o=$("$ours" "$mode" "$file" "$n" "$@" "$work/ours.txt" "${normals[@]}")
  o1=$("$ours" "$mode" "$file" "$n" "$@" "$work/ours_1t.txt" "${extra[@]}" 1)
  p=$("$peer" "$mode" "$file" "$n" "$@" "$work/pcl.txt" 2>/dev/null)
  [[ $mode != color ]] && q=$("$peer" "$mode" "$file" 1 "$@" "$work/pcl_on_ours.txt" \
    "${normals[@]}" 2>/dev/null)
  local pt=${p%% *}
  row "$name" ours "$o" "$pt" "$work/ours.txt" "$work/pcl.txt"
  row "$name" ours_1t "$o1" "$pt" "$work/ours_1t.txt" "$work/pcl.txt"
  row "$name" pcl "$p" "$pt" "$work/pcl.txt" "$work/ours.txt"
  [[ -z $q ]] || row "$name" pcl@ours "$q" "$pt" "$work/pcl_on_ours.txt" "$work/ours.txt"
}
block "smooth table" smooth "$table" "$runs" 30 3 0.05 50 1000000
block "smooth milk" smooth "$milk" "$runs" 30 3 0.05 50 1000000
block "color milk" color "$milk" 1 10 6 0.05 30 100 600 1000000
block "planes table" planes "$table" "$runs" 1000 3 0.02 0.01 10 0.02
# The milk scene's finite points moved by 20 um (seeded): no two distances tie any more, so the
# kNN lists no longer depend on how each side orders ties; `same` should read yes.
jitter="$work/milk_jitter.pcd"
/usr/bin/python3 - "$milk" "$jitter" <<'PY'
import sys
import numpy as np
import open3d as o3d
cloud = o3d.io.read_point_cloud(sys.argv[1])
keep = np.isfinite(np.asarray(cloud.points)).all(1)
points = np.asarray(cloud.points)[keep]
out = o3d.geometry.PointCloud()
noise = np.random.default_rng(1).normal(0, 2e-5, points.shape)
out.points = o3d.utility.Vector3dVector(points + noise)
out.colors = o3d.utility.Vector3dVector(np.asarray(cloud.colors)[keep])
o3d.io.write_point_cloud(sys.argv[2], out)
PY
block "smooth milk~" smooth "$jitter" 1 30 3 0.05 50 1000000
block "color milk~" color "$jitter" 1 10 6 0.05 30 100 600 1000000
echo "(pcl/side: PCL's time over the row's; median of $runs runs (color, milk~, pcl@ours: 1);" \
  "$(nproc) cores; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
