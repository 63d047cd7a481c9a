#!/usr/bin/env bash
# Side-by-side organized fast mesh of cloudforge and PCL 1.13 on the same organized PCDs, in one
# run (issue 14's target: at most half PCL's time, the same faces): the three RGB-D frames in
# rgbd/ and clouds/table_scene_mug_stereo_textured.pcd, each as x y z read before timing. Both
# sides use the adaptive cut and triangle pixel size 1, with three limit settings:
#   shadow   the 15-degree shadow test alone
#   length   the edge-length limit 0.01 + 0.01 d^2 m alone (d = the larger depth of the edge)
#   both     both: PCL's isShadowed lets a set edge limit overwrite its angle verdict, so PCL
#            applies the length limit only and keeps more faces (a difference, not a tie)
# Each side prints its median time over RUNS runs, its face count and an order-free checksum of
# its oriented faces (bench/face_checksum.hpp): same = equal checksums. `ours` uses every core,
# `ours_1t` one thread; PCL's OrganizedFastMesh is single-threaded. PCL is timed into a polygon
# list (no mesh cloud); ours includes compacting the vertices to the pixels the faces use.
# Usage: bench/compare_organized_mesh.sh [RUNS] (default 20). Needs `scripts/setup.sh --bench`
# (libpcl-dev) and $CLOUDFORGE_DATA (default ../shared/data). Builds into build/ unless
# CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
runs=${1:-20}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" organized_mesh_timer
ours="$build/bench/organized_mesh_timer"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_organized_mesh.cpp" -o "$work/pcl_organized_mesh" \
  $(pkg-config --cflags --libs pcl_surface pcl_io pcl_common) -w

files=("$data"/rgbd/frame_*.pcd "$data/clouds/table_scene_mug_stereo_textured.pcd")
for f in "${files[@]}"; do
  [[ -f "$f" ]] || { echo "compare_organized_mesh: $f not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
done
declare -A limits=([shadow]="15 0 0 0" [length]="0 0.01 0 0.01" [both]="15 0.01 0 0.01")

printf '%-34s %-7s %9s %9s %9s %8s %9s %9s %5s\n' cloud limits ours ours_1t pcl pcl/ours \
  faces faces_pcl same
for f in "${files[@]}"; do
  for name in shadow length both; do
    read -r -a args <<<"${limits[$name]}"
    cat "$f" >/dev/null  # warm the page cache for both sides alike
    a=$("$ours" "$f" "$runs" "${args[@]}")
    s=$("$ours" "$f" "$runs" "${args[@]}" 1)
    p=$("$work/pcl_organized_mesh" "$f" "$runs" "${args[@]}" 2>/dev/null)
    awk -v file="$(basename "$f" .pcd)" -v name="$name" -v a="$a" -v s="$s" -v p="$p" 'BEGIN {
      split(a, A, " "); split(s, S, " "); split(p, P, " ")
      printf "%-34s %-7s %8.2fms %8.2fms %8.2fms %7.2fx %9d %9d %5s\n", file, name, A[1] * 1e3,
        S[1] * 1e3, P[1] * 1e3, P[1] / A[1], A[2], P[2], (A[3] "" == P[3] "" ? "yes" : "no")
    }'
  done
done
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
