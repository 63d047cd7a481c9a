#!/usr/bin/env bash
# Side-by-side supervoxels of cloudforge and PCL 1.13 (SupervoxelClustering::extract, no
# single-camera transform) on the same finite points, in one run: milk_cartoon_all_small_clorox.pcd
# and table_scene_mug_stereo_textured.pcd with PCL's tutorial parameters (voxel 0.008, seed 0.1,
# colour 0.2, spatial 0.4, normal 1.0). Printed per file: median time and supervoxel count of
#   ours      every core, every finite point labelled (label_every_voxel, the default)
#   ours_1t   one thread, same result
#   ours_pcl  every core, label_every_voxel off (voxels no seed reached unlabelled, as PCL's)
#   pcl       single-threaded
# with the points each labels and the supervoxels we grew from voxels no seed reached.
# Usage: bench/compare_supervoxels.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench` and
# $CLOUDFORGE_DATA (default ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR
# names another build folder.
set -euo pipefail
runs=${1:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" supervoxel_timer
ours="$build/bench/supervoxel_timer"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_supervoxels.cpp" -o "$work/pcl_supervoxels" \
  $(pkg-config --cflags --libs pcl_segmentation pcl_io pcl_common pcl_kdtree pcl_search \
    pcl_octree pcl_filters) -w
params=(0.008 0.1 0.2 0.4 1.0)

printf '%-32s %9s %9s %9s %9s %7s %11s %15s %8s\n' file ours ours_1t ours_pcl pcl ratio \
  supervoxels labelled unseeded
for name in milk_cartoon_all_small_clorox table_scene_mug_stereo_textured; do
  file="$data/clouds/$name.pcd"
  [[ -f "$file" ]] || { echo "compare_supervoxels: $file not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
  a=$("$ours" "$file" "$runs" "${params[@]}")
  s=$("$ours" "$file" "$runs" "${params[@]}" 1)
  r=$("$ours" "$file" "$runs" "${params[@]}" 0 1)
  p=$("$work/pcl_supervoxels" "$file" "$runs" "${params[@]}")
  # ratio: PCL's time over ours on every core; supervoxels and labelled: ours/ours_pcl/pcl.
  awk -v n="$name" -v a="$a" -v s="$s" -v r="$r" -v p="$p" 'BEGIN { split(a, A, " ");
    split(s, S, " "); split(r, R, " "); split(p, P, " ");
    printf "%-32s %7.1fms %7.1fms %7.1fms %7.1fms %6.2fx %3d/%3d/%3d %5.1f/%4.1f/%4.1f%% %8d\n",
    n, A[1] * 1e3, S[1] * 1e3, R[1] * 1e3, P[1] * 1e3, P[1] / A[1], A[2], R[2], P[2],
    100 * A[3] / A[4], 100 * R[3] / R[4], 100 * P[3] / P[4], A[5] }'
done
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
