#!/usr/bin/env bash
# Side-by-side convex and concave (alpha) hulls of cloudforge and PCL 1.13 (both over Qhull) on
# the same finite x y z points, in one run: PCDs from clouds/ and the Stanford bunny's vertices
# (meshes/stanford-bunny.obj, converted by our CLI). Rows:
#   convex3   ConvexHull dimension 3 (PCL with setComputeAreaVolume: Qhull's FA)
#   concave3  ConcaveHull dimension 3 at the row's alpha; ours with include_sheets, PCL's output
#   convex2 / concave2  dimension 2 on sac_plane_test.pcd
# Each side prints its median time over RUNS runs, its face count (3D: triangles; 2D: boundary
# vertices), area and volume, and an order-free checksum of its faces' sorted input indices
# (bench/face_checksum.hpp; same = the same triangles). 2D areas differ by design: PCL projects
# on a coordinate plane picked from three points, ours on the least-squares plane.
# Usage: bench/compare_hulls.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench` (libpcl-dev)
# and $CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
runs=${1:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" hull_timer
"$root/scripts/build.sh" cloudforge_cli >/dev/null
ours="$build/bench/hull_timer"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_hulls.cpp" -o "$work/pcl_hulls" \
  $(pkg-config --cflags --libs pcl_surface pcl_io pcl_common pcl_filters) -w
"$build/cloudforge" convert "$data/meshes/stanford-bunny.obj" "$work/bunny.pcd" 2>/dev/null

c=$data/clouds
rows=("convex3 $work/bunny.pcd 3" "concave3 $work/bunny.pcd 3 0.005"
  "convex3 $c/milk.pcd 3" "concave3 $c/milk.pcd 3 0.01"
  "convex3 $c/car6.pcd 3" "concave3 $c/car6.pcd 3 0.5"
  "convex3 $c/cturtle.pcd 3" "convex3 $c/table_scene_mug_stereo_textured.pcd 3"
  "convex2 $c/sac_plane_test.pcd 2" "concave2 $c/sac_plane_test.pcd 2 0.05")
printf '%-9s %-22s %6s %9s %9s %8s %8s %8s %11s %11s %10s %10s %5s\n' mode cloud alpha ours pcl \
  pcl/ours faces faces_p area area_pcl volume vol_pcl same
for row in "${rows[@]}"; do
  read -r mode file dim alpha <<<"$row"
  kind=${mode%[23]}
  cat "$file" >/dev/null  # warm the page cache for both sides alike
  a=$("$ours" "$file" "$runs" "$kind" "$dim" ${alpha:+"$alpha"})
  p=$("$work/pcl_hulls" "$file" "$runs" "$kind" "$dim" ${alpha:+"$alpha"} 2>/dev/null | tail -1)
  awk -v mode="$mode" -v file="$(basename "$file" .pcd)" -v alpha="${alpha:--}" -v a="$a" \
    -v p="$p" 'BEGIN {
    split(a, A, " "); split(p, P, " ")
    printf "%-9s %-22s %6s %8.1fms %8.1fms %7.2fx %8d %8d %11.6g %11.6g %10.4g %10.4g %5s\n",
      mode, substr(file, 1, 22), alpha, A[1] * 1e3, P[1] * 1e3, P[1] / A[1], A[2], P[2], A[4],
      P[4], A[5], P[5], (A[6] != 0 && A[6] "" == P[6] "" ? "yes" : "no")
  }'
done
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
