#!/usr/bin/env bash
# Issue 14's adaptive meshing chain against meshing the full cloud, in one run: N points with
# normals sampled from stanford-bunny.obj and fandisk.obj (Open3D's sampler, seed 1), then
#   full      reconstruction of every point, then quadric simplification to FACES faces
#   adaptive  filters.adaptive_octree (surface variation, tau 0.001, cells from the finest
#             Poisson cell up to 4x it), reconstruction, then simplification to FACES faces when
#             the mesh has more
# for two reconstructions: surface.poisson (depth DEPTH) and surface.greedy_projection (search
# radius 5x the mean spacing of its input). Seconds: each stage's wall time as `cloudforge`
# prints it, summed. Accuracy of the final mesh against the true mesh by `cloudforge compare`:
# mean distance both ways and the F-score at 0.5% of the diagonal.
# Usage: bench/compare_adaptive_meshing.sh [N] [FACES] [DEPTH] (default 1000000 200000 9).
# Needs `scripts/setup.sh --bench` (Open3D samples the meshes) and $CLOUDFORGE_DATA.
set -euo pipefail
n=${1:-1000000}
faces=${2:-200000}
depth=${3:-9}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" cloudforge
cf="$build/cloudforge"
o3d() { /usr/bin/python3 "$root/bench/peers/open3d_surface.py" "$@"; }
seconds() { sed -n 's/.*(\([0-9.]*\) s)$/\1/p' <<<"$1"; }
step() {  # STAGE ARGS...: runs `cloudforge STAGE ARGS`, adds its seconds to $total
  local line
  line=$("$cf" "$@")
  total=$(/usr/bin/python3 -c "print($total + $(seconds "$line"))")
}
faces_of() { "$cf" info "$1" | sed -n 's/.*vertices, \([0-9]*\) triangles.*/\1/p'; }
accuracy() {  # OUT TRUTH: "to_truth from_truth fscore"
  "$cf" -q compare "$1" "$2" --json | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.3g %.3g %.4f" % (j["a_to_b"]["mean"], j["b_to_a"]["mean"], j["fscore"]))'
}
reconstruct() {  # METHOD IN OUT
  if [[ $1 == poisson ]]; then
    step mesh poisson "$2" "$3" --depth "$depth"
  else
    step mesh greedy_projection "$2" "$3" --search-radius "$(/usr/bin/python3 -c "print(5 * $(o3d spacing "$2"))")"
  fi
}
printf '%-16s %-8s %-9s %9s %9s %8s %10s %10s %7s\n' mesh method chain points faces seconds \
  to_truth from_truth F
for mesh in stanford-bunny fandisk; do
  truth="$data/meshes/$mesh.obj"
  cloud="$work/$mesh.ply"
  o3d make "$truth" "$n" 0 "$cloud"
  extent=$("$cf" info "$cloud" | awk '/extent/ {m = $2; if ($3 > m) m = $3; if ($4 > m) m = $4; print m}')
  cell=$(/usr/bin/python3 -c "print($extent * 1.1 / 2 ** $depth)")
  for method in poisson greedy_projection; do
    for chain in full adaptive; do
      total=0
      input=$cloud
      if [[ $chain == adaptive ]]; then
        input="$work/adaptive.ply"
        step filter adaptive_octree "$cloud" "$input" --criterion surface_variation --tau 0.001 \
          --min-cell-size "$cell" --max-cell-size "$(/usr/bin/python3 -c "print(4 * $cell)")" \
          --min-points 8
      fi
      reconstruct "$method" "$input" "$work/mesh.ply"
      out="$work/mesh.ply"
      if (($(faces_of "$out") > faces)); then
        step mesh simplify_quadric "$out" "$work/simple.ply" --target-faces "$faces"
        out="$work/simple.ply"
      fi
      points=$("$cf" info "$input" | awk '/^  points/ {print $2}')
      read -r to from f < <(accuracy "$out" "$truth")
      printf '%-16s %-8s %-9s %9s %9s %8.2f %10s %10s %7s\n' "$mesh" "${method%%_*}" "$chain" \
        "$points" "$(faces_of "$out")" "$total" "$to" "$from" "$f"
    done
  done
done
echo "($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%F))"
