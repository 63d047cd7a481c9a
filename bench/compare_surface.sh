#!/usr/bin/env bash
# Side-by-side surface reconstruction, cloudforge and Open3D 0.16, in one run (issue 14's
# targets). Clouds: N points with normals sampled uniformly from stanford-bunny.obj and
# fandisk.obj (Open3D's sample_points_uniformly, seed 1), noise 0 and 0.2% of the bbox diagonal
# along the normals, N = 20k and 100k. Ball pivoting with the same radii on both sides (r, 2r, 4r
# for r = the cloud's mean nearest-neighbour distance); seconds cover the reconstruction only
# (ours: the stage's wall time as `cloudforge mesh` prints it; Open3D: the call). Accuracy of
# each output against the true mesh by `cloudforge compare OUT TRUTH` (100k samples of each
# surface, exact point-to-surface): mean and max distance of the output's surface to the truth,
# and the F-score at 0.5% of the diagonal.
# Usage: bench/compare_surface.sh. Needs `scripts/setup.sh --bench` and $CLOUDFORGE_DATA.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" cloudforge
cf="$build/cloudforge"
o3d() { /usr/bin/python3 "$root/bench/peers/open3d_surface.py" "$@"; }
accuracy() {  # OUT TRUTH: "mean max fscore" of OUT against TRUTH
  "$cf" -q compare "$1" "$2" --json | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
d = j["a_to_b"]
print("%.3g %.3g %.4f" % (d["mean"], d["max"], j["fscore"]))'
}
printf '%-24s %9s %9s %7s %7s %10s %10s %8s %8s %6s %6s\n' cloud tris_ours tris_o3d s_ours s_o3d \
  mean_ours mean_o3d max_ours max_o3d F_ours F_o3d
for mesh in stanford-bunny fandisk; do
  for n in 20000 100000; do
    for noise in 0 0.002; do
      name="$mesh-$n-$noise"
      cloud="$work/$name.ply"
      o3d make "$data/meshes/$mesh.obj" "$n" "$noise" "$cloud"
      r=$(o3d spacing "$cloud")
      r2=$(/usr/bin/python3 -c "print(2 * $r)")
      r4=$(/usr/bin/python3 -c "print(4 * $r)")
      ours_line=$("$cf" mesh ball_pivoting "$cloud" "$work/ours.ply" --radius "$r" --balls 3)
      s_ours=$(sed -n 's/.*(\([0-9.]*\) s)$/\1/p' <<<"$ours_line")
      tris_ours=$(sed -n 's/.*vertices, \([0-9]*\) triangles.*/\1/p' <<<"$ours_line")
      read -r s_o3d tris_o3d < <(o3d bpa "$cloud" "$work/o3d.ply" "$r" "$r2" "$r4")
      read -r mean_ours max_ours f_ours < <(accuracy "$work/ours.ply" "$data/meshes/$mesh.obj")
      read -r mean_o3d max_o3d f_o3d < <(accuracy "$work/o3d.ply" "$data/meshes/$mesh.obj")
      printf '%-24s %9s %9s %7s %7s %10s %10s %8s %8s %6s %6s\n' "$name" "$tris_ours" "$tris_o3d" \
        "$s_ours" "$s_o3d" "$mean_ours" "$mean_o3d" "$max_ours" "$max_o3d" "$f_ours" "$f_o3d"
    done
  done
done
echo "($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%F))"
