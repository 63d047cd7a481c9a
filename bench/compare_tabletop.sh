#!/usr/bin/env bash
# Side-by-side tabletop walk-through of cloudforge and PCL 1.13 on the same scene, in one run
# (issue 15): the steps of pipelines/tabletop.json (pass-through, voxel grid, RANSAC table plane,
# prism over its convex hull, Euclidean clusters), each side in memory on the scene read before
# timing. Prints the time of the whole chain, the table's inlier count, the points above it and
# the objects' sizes. `ours` uses every core, `ours_1t` one thread; PCL's chain is
# single-threaded.
# Usage: bench/compare_tabletop.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench` and
# $CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
runs=${1:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" tabletop_timer
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_tabletop.cpp" -o "$work/pcl_tabletop" \
  $(pkg-config --cflags --libs pcl_segmentation pcl_io pcl_common pcl_kdtree pcl_search \
    pcl_filters pcl_sample_consensus pcl_surface) -w
for scene in milk_cartoon_all_small_clorox table_scene_mug_stereo_textured; do
  file="$data/clouds/$scene.pcd"
  [[ -f "$file" ]] || { echo "compare_tabletop: $file not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
  echo "$scene:"
  printf '  %-8s %10s %7s %7s  %s\n' side time table above "objects (points, largest first)"
  for side in ours ours_1t pcl; do
    case $side in
      ours) line=$("$build/bench/tabletop_timer" "$file" "$runs") ;;
      ours_1t) line=$("$build/bench/tabletop_timer" "$file" "$runs" 1) ;;
      pcl) line=$("$work/pcl_tabletop" "$file" "$runs") ;;
    esac
    read -r seconds table above sizes <<<"$line"
    printf '  %-8s %8.1fms %7s %7s  %s\n' "$side" "$(awk -v s="$seconds" 'BEGIN{print s*1e3}')" \
      "$table" "$above" "$sizes"
    [[ $side == ours ]] && ours_s=$seconds
    [[ $side == pcl ]] && echo "  PCL / ours: $(awk -v p="$seconds" -v o="$ours_s" 'BEGIN{printf "%.2fx", p/o}')"
  done
done
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
