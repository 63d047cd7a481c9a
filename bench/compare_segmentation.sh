#!/usr/bin/env bash
# Side-by-side plane segmentation of cloudforge, PCL 1.13 and Open3D 0.16 on the same cloud, in
# one run (issue 15's target: inliers within 0.5% of PCL's SACSegmentation, plane normal within
# 0.1 degree, at least 2x faster than the faster peer): clouds/table_scene_mug_stereo_textured.pcd
# as x y z, plane threshold 0.01 m, the same max iterations (MAX_ITER) and confidence 0.99 on
# every side. `ours` uses every core, `ours_1t` one thread; PCL's SACSegmentation is
# single-threaded, Open3D's segment_plane parallel (OpenMP). Each side prints its median time over
# RUNS runs, its inlier count and plane; the table gives the inlier difference to PCL in per cent
# and the angle between the normals in degrees.
# Usage: bench/compare_segmentation.sh [RUNS] [MAX_ITER] (default 20, 1000). Needs
# `scripts/setup.sh --bench` (libpcl-dev, python3-open3d) and $CLOUDFORGE_DATA (default
# ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
runs=${1:-20}
max_iter=${2:-1000}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" sac_timer
ours="$build/bench/sac_timer"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_sac.cpp" -o "$work/pcl_sac" \
  $(pkg-config --cflags --libs pcl_segmentation pcl_filters pcl_io pcl_common) -w

f="$data/clouds/table_scene_mug_stereo_textured.pcd"
[[ -f "$f" ]] || { echo "compare_segmentation: $f not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
threshold=0.01
cat "$f" >/dev/null  # warm the page cache for every side alike
p=$("$work/pcl_sac" "$f" "$runs" "$threshold" "$max_iter" 2>/dev/null)
printf '%-10s %10s %9s %9s %10s %11s %10s\n' side time inliers "vs_pcl%" "angle_deg" "pcl/side" \
  iterations
row() {  # NAME "SECONDS INLIERS NX NY NZ D ITERATIONS"
  awk -v name="$1" -v s="$2" -v p="$p" 'BEGIN {
    split(s, S, " "); split(p, P, " ")
    # atan2(|a x b|, |a . b|): exact for normals of any sign and any rounding of their length
    dot = S[3] * P[3] + S[4] * P[4] + S[5] * P[5]; if (dot < 0) dot = -dot
    cx = S[4] * P[5] - S[5] * P[4]; cy = S[5] * P[3] - S[3] * P[5]; cz = S[3] * P[4] - S[4] * P[3]
    angle = atan2(sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / 3.14159265358979
    printf "%-10s %8.2fms %9d %+8.3f%% %10.4f %10.2fx %10d\n", name, S[1] * 1e3, S[2],
      (S[2] - P[2]) * 100 / P[2], angle, P[1] / S[1], S[7]
  }'
}
row ours "$("$ours" "$f" "$runs" "$threshold" "$max_iter")"
row ours_1t "$("$ours" "$f" "$runs" "$threshold" "$max_iter" 1)"
row ours_msac "$("$ours" "$f" "$runs" "$threshold" "$max_iter" 0 msac)"
row ours_lo "$("$ours" "$f" "$runs" "$threshold" "$max_iter" 0 lo_ransac)"
row pcl "$p"
row open3d "$(/usr/bin/python3 "$root/bench/peers/open3d_segmentation.py" "$f" "$runs" \
  "$threshold" "$max_iter")"
echo "(median of $runs runs; max iterations $max_iter; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
