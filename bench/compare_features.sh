#!/usr/bin/env bash
# Side-by-side normals and FPFH of cloudforge, PCL 1.13 and Open3D 0.16 on the same files, in one
# run: speed (kNN k = 30 normals on table_scene_mug_stereo_textured.pcd's finite points and on a
# 1M-point noisy sphere, integral-image normals on the organized 640x480 table scene, FPFH on the
# table scene) and accuracy (mean and 95th-percentile unoriented angular error against the true
# normals: a noisy unit sphere of 100k points at sigma 0.002 and 0.01, 100k points sampled from
# fandisk.obj with face normals as truth, a synthetic 640x480 depth image of planes and a
# cylinder). All sides read the same PCD files (bench_features make) as x y z; times include
# building search trees and are medians of RUNS runs taken in rounds (ours, PCL, Open3D).
# Usage: bench/compare_features.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench`
# (libpcl-dev, python3-open3d) and $CLOUDFORGE_DATA (default ../shared/data). Builds into build/
# unless CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
runs=${1:-5}
source "$(dirname "$0")/compare_common.sh" bench_features
ours="$build/bench/bench_features"
g++ -O2 -std=c++17 -fopenmp "$root/bench/peers/pcl_features.cpp" -o "$work/pcl_features" \
  $(pkg-config --cflags --libs pcl_features pcl_io pcl_common pcl_search pcl_kdtree) -w
pcl="$work/pcl_features"
o3d() { /usr/bin/python3 "$root/bench/peers/open3d_features.py" "$@"; }
table="$data/clouds/table_scene_mug_stereo_textured.pcd"
"$ours" make "$work" "$table" "$data/meshes/fandisk.obj"

# median of one column of numbers
med() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }

echo "== speed (seconds, median of $runs rounds; ratio = peer / ours) =="
printf '%-34s %10s %10s %10s %9s %9s\n' case cloudforge pcl open3d pcl/ours o3d/ours
speed() {  # name, then three commands as strings (open3d may be "-")
  local name=$1 a=$2 p=$3 o=$4 ta="" tp="" to=""
  for ((i = 0; i < runs; ++i)); do
    ta+="$(eval "$a") "
    tp+="$(eval "$p") "
    if [[ $o != - ]]; then to+="$(eval "$o") "; fi
  done
  local ma mp mo
  ma=$(tr ' ' '\n' <<<"$ta" | grep . | med)
  mp=$(tr ' ' '\n' <<<"$tp" | grep . | med)
  mo=$(if [[ $o != - ]]; then tr ' ' '\n' <<<"$to" | grep . | med; else echo nan; fi)
  awk -v n="$name" -v a="$ma" -v p="$mp" -v o="$mo" 'BEGIN {
    printf "%-34s %9.4fs %9.4fs %9ss %8.2fx %8sx\n", n, a, p, (o == "nan" ? "-" : sprintf("%.4f", o)),
      p / a, (o == "nan" ? "-" : sprintf("%.2f", o / a)) }'
}
speed "normals k30 table (finite points)" "$ours normals $work/table_finite.pcd 30 1 $work/o.f32" \
  "$pcl normals $work/table_finite.pcd 30 1 $work/p.f32" "o3d normals $work/table_finite.pcd 30 1 $work/d.f32"
speed "normals k30 sphere 1M" "$ours normals $work/sphere_1m.pcd 30 1 $work/o.f32" \
  "$pcl normals $work/sphere_1m.pcd 30 1 $work/p.f32" "o3d normals $work/sphere_1m.pcd 30 1 $work/d.f32"
speed "integral normals table 640x480" "$ours integral $table 1 $work/o.f32" \
  "$pcl integral $table 1 $work/p.f32" "-"
speed "fpfh r=0.01 table (finite points)" "$ours fpfh $work/table_finite.pcd 0.01 1" \
  "$pcl fpfh $work/table_finite.pcd 0.01 1" "o3d fpfh $work/table_finite.pcd 0.01 1"

echo
echo "== accuracy (unoriented angular error vs truth, degrees: mean / p95 / NaN count) =="
printf '%-28s %-24s %-24s %-24s\n' case cloudforge pcl open3d
accuracy() {  # name, file, k
  local name=$1 f=$2 k=$3
  "$ours" normals "$f" "$k" 1 "$work/o.f32" >/dev/null
  "$pcl" normals "$f" "$k" 1 "$work/p.f32" >/dev/null
  o3d normals "$f" "$k" 1 "$work/d.f32" >/dev/null
  printf '%-28s %-24s %-24s %-24s\n' "$name" "$("$ours" error "$f" "$work/o.f32")" \
    "$("$ours" error "$f" "$work/p.f32")" "$("$ours" error "$f" "$work/d.f32")"
}
accuracy "sphere sigma 0.002, k30" "$work/sphere_0.002.pcd" 30
accuracy "sphere sigma 0.01, k30" "$work/sphere_0.01.pcd" 30
accuracy "fandisk samples, k30" "$work/fandisk_samples.pcd" 30
accuracy "depth scene, kNN k30" "$work/depth_scene.pcd" 30
"$ours" integral "$work/depth_scene.pcd" 1 "$work/o.f32" >/dev/null
"$pcl" integral "$work/depth_scene.pcd" 1 "$work/p.f32" >/dev/null
printf '%-28s %-24s %-24s %-24s\n' "depth scene, integral" "$("$ours" error "$work/depth_scene.pcd" "$work/o.f32")" \
  "$("$ours" error "$work/depth_scene.pcd" "$work/p.f32")" "-"
"$pcl" integral "$work/depth_scene.pcd" 1 "$work/p.f32" 11 >/dev/null
printf '%-28s %-24s %-24s %-24s\n' "depth scene, integral 11x11" "$("$ours" error "$work/depth_scene.pcd" "$work/o.f32")" \
  "$("$ours" error "$work/depth_scene.pcd" "$work/p.f32")" "-"
"$ours" integral "$work/depth_scene.pcd" 1 "$work/o.f32" 3 >/dev/null
printf '%-28s %-24s %-24s %-24s\n' "depth scene, integral min 3" "$("$ours" error "$work/depth_scene.pcd" "$work/o.f32")" "-" "-"
for f in fandisk_samples sphere_0.002; do  # ours with the robust re-fit (refine_iterations 5)
  "$ours" normals "$work/$f.pcd" 30 1 "$work/o.f32" 5 >/dev/null
  printf '%-28s %-24s %-24s %-24s\n' "$f, k30, refined x5" "$("$ours" error "$work/$f.pcd" "$work/o.f32")" "-" "-"
done
echo "(integral: covariance method, depth change factor 0.02; ours an 11 x 11 window (half width 5),"
echo " PCL NormalSmoothingSize 10: a 10 x 10 window (x - 5 .. x + 4); '11x11': PCL at 11, the same"
echo " window as ours; 'min 3': ours with min_smoothing_size 3, NaN where no 7 x 7 window fits)"
echo "($(nproc) cores, $(date -u +%F))"
