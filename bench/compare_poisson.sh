#!/usr/bin/env bash
# Side-by-side screened Poisson reconstruction, cloudforge and Open3D 0.16, in one run (issue
# 14's targets). Clouds: N points with normals sampled uniformly from stanford-bunny.obj and
# fandisk.obj (Open3D's sample_points_uniformly, seed 1; bench/peers/open3d_surface.py make),
# noise 0 and 0.2% of the bbox diagonal along the normals, N = 20k and 100k. Both sides at depth
# 8, untrimmed (Open3D trims nothing); one timed call each, the reconstruction only (ours:
# bench/poisson_timer, Open3D: create_from_point_cloud_poisson). Accuracy against the true mesh
# by `cloudforge compare OUT TRUTH` (100k samples of each surface, exact point-to-surface):
# chamfer = the mean of both directions' mean distances; out->truth mean; F-score at 0.5% of the
# diagonal. trim_chamfer: ours again with trim 0.1 (vertices below a tenth of the median density
# dropped), for reference.
# With --scale: also 5M points from the bunny at depth 10, ours only, peak RSS by /usr/bin/time -v.
# Usage: bench/compare_poisson.sh [--scale]. Needs `scripts/setup.sh --bench` and $CLOUDFORGE_DATA.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" poisson_timer
cf="$root/build/cloudforge"
"$root/scripts/build.sh" cloudforge_cli >/dev/null
timer="$build/bench/poisson_timer"
o3d() { /usr/bin/python3 "$root/bench/peers/open3d_surface.py" "$@"; }
accuracy() {  # OUT TRUTH: "chamfer out_to_truth fscore" of OUT against TRUTH
  "$cf" -q compare "$1" "$2" --json | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.3g %.3g %.4f" % ((j["a_to_b"]["mean"] + j["b_to_a"]["mean"]) / 2, j["a_to_b"]["mean"],
                          j["fscore"]))'
}
printf '%-26s %8s %8s %7s %7s %10s %10s %10s %10s %6s %6s %11s\n' cloud tris_ours tris_o3d \
  s_ours s_o3d chamf_ours chamf_o3d o2t_ours o2t_o3d F_ours F_o3d trim_chamfer
for mesh in stanford-bunny fandisk; do
  for n in 20000 100000; do
    for noise in 0 0.002; do
      name="$mesh-$n-$noise"
      cloud="$work/$name.ply"
      o3d make "$data/meshes/$mesh.obj" "$n" "$noise" "$cloud"
      read -r s_ours tris_ours _ < <("$timer" "$cloud" 1 8 0 "$work/ours.ply" 2>/dev/null)
      "$timer" "$cloud" 1 8 0.1 "$work/trim.ply" >/dev/null 2>&1
      read -r s_o3d tris_o3d < <(o3d poisson "$cloud" "$work/o3d.ply" 8)
      read -r c_ours o_ours f_ours < <(accuracy "$work/ours.ply" "$data/meshes/$mesh.obj")
      read -r c_o3d o_o3d f_o3d < <(accuracy "$work/o3d.ply" "$data/meshes/$mesh.obj")
      read -r c_trim _ _ < <(accuracy "$work/trim.ply" "$data/meshes/$mesh.obj")
      printf '%-26s %8s %8s %7s %7s %10s %10s %10s %10s %6s %6s %11s\n' "$name" "$tris_ours" \
        "$tris_o3d" "$s_ours" "$s_o3d" "$c_ours" "$c_o3d" "$o_ours" "$o_o3d" "$f_ours" "$f_o3d" \
        "$c_trim"
    done
  done
done
if [[ "${1:-}" == "--scale" ]]; then
  o3d make "$data/meshes/stanford-bunny.obj" 5000000 0 "$work/bunny-5m.ply"
  /usr/bin/time -v "$timer" "$work/bunny-5m.ply" 1 10 0 "$work/scale.ply" 2>"$work/time.txt" |
    { read -r s tris verts _; echo "5M points, depth 10: $s s, $tris triangles, $verts vertices"; }
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time.txt")
  echo "peak RSS $((rss / 1024)) MiB, $((rss * 1024 / 5000000)) bytes per point"
  read -r c o f < <(accuracy "$work/scale.ply" "$data/meshes/stanford-bunny.obj")
  echo "chamfer $c, out->truth $o, F $f"
fi
echo "($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%F))"
