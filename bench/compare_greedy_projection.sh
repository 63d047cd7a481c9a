#!/usr/bin/env bash
# Side-by-side greedy projection triangulation of cloudforge and PCL 1.13 on the same clouds, in
# one run (issue 14's target: at most half PCL's time at equal or better Chamfer to the true
# mesh). Clouds: N points with normals sampled uniformly from stanford-bunny.obj and fandisk.obj
# (Open3D's sample_points_uniformly, seed 1: bench/peers/open3d_surface.py make), noise 0 and
# 0.2% of the bbox diagonal along the normals, N = 20k and 100k, written as binary PCD and read
# by both sides before timing. The same parameters on both sides: mu 2.5, search radius 3 x the
# cloud's mean nearest-neighbour distance, 100 neighbours, surface angle 45, triangle angles
# 10 / 120 degrees, normal consistency off. Each side prints its median time over RUNS runs (the
# call including its kd-tree build) and writes its mesh; `cloudforge compare MESH TRUTH` scores
# both alike (100k samples of each surface, exact point-to-surface): Chamfer (mean of both
# directions), the F-score at 0.5% of the diagonal. `ours` uses every core, `ours_1t` one thread;
# PCL's GreedyProjectionTriangulation is single-threaded.
# Usage: bench/compare_greedy_projection.sh [RUNS] (default 3). Needs `scripts/setup.sh --bench`
# (libpcl-dev, python3-open3d) and $CLOUDFORGE_DATA (default ../shared/data). Builds into build/
# unless CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
runs=${1:-3}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" greedy_projection_timer
ours="$build/bench/greedy_projection_timer"
if [[ -n "${CLOUDFORGE_BUILD_DIR:-}" ]]; then
  ninja -C "$build" cloudforge >/dev/null
else
  "$root/scripts/build.sh" cloudforge >/dev/null
fi
cf="$build/cloudforge"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_greedy_projection.cpp" -o "$work/pcl_greedy_projection" \
  $(pkg-config --cflags --libs pcl_surface pcl_io pcl_search pcl_kdtree pcl_common) -w
o3d() { /usr/bin/python3 "$root/bench/peers/open3d_surface.py" "$@"; }
score() {  # MESH TRUTH: "chamfer fscore"
  "$cf" -q compare "$1" "$2" --json | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.4g %.4f" % (j["chamfer"], j["fscore"]))'
}

printf '%-28s %9s %9s %9s %8s %8s %8s %10s %10s %6s %6s\n' cloud ours ours_1t pcl pcl/ours \
  tris tris_pcl chamfer chamfer_pcl F F_pcl
for mesh in stanford-bunny fandisk; do
  truth="$data/meshes/$mesh.obj"
  [[ -f "$truth" ]] || { echo "compare_greedy_projection: $truth not found" >&2; exit 1; }
  for n in 20000 100000; do
    for noise in 0 0.002; do
      name="$mesh-$n-$noise"
      cloud="$work/$name.pcd"
      o3d make "$truth" "$n" "$noise" "$cloud"
      r=$(/usr/bin/python3 -c "print(3 * $(o3d spacing "$cloud"))")
      read -r s_ours tris < <("$ours" "$cloud" "$work/ours.ply" "$runs" 2.5 "$r" 100)
      read -r s_1t _ < <("$ours" "$cloud" "$work/ours_1t.ply" "$runs" 2.5 "$r" 100 1)
      read -r s_pcl tris_pcl < <("$work/pcl_greedy_projection" "$cloud" "$work/pcl.ply" "$runs" \
        2.5 "$r" 100 2>/dev/null)
      read -r c_ours f_ours < <(score "$work/ours.ply" "$truth")
      read -r c_pcl f_pcl < <(score "$work/pcl.ply" "$truth")
      awk -v name="$name" -v a="$s_ours" -v s="$s_1t" -v p="$s_pcl" -v t="$tris" -v tp="$tris_pcl" \
        -v c="$c_ours" -v cp="$c_pcl" -v f="$f_ours" -v fp="$f_pcl" 'BEGIN {
        printf "%-28s %8.3fs %8.3fs %8.3fs %7.2fx %8d %8d %10s %10s %6s %6s\n", name, a, s, p,
          p / a, t, tp, c, cp, f, fp
      }'
    done
  done
done
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
