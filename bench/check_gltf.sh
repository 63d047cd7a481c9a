#!/usr/bin/env bash
# Open3D 0.16 reads the GLB files we write: each mesh of $CLOUDFORGE_DATA/meshes converted with
# `cloudforge convert`, read by o3d.io.read_triangle_mesh (vertex and triangle counts must match
# the file's accessors), and the median read times of both sides. Usage: bench/check_gltf.sh
# [RUNS] (default 5). Exits 1 on a mismatch; skips (exit 0) without Open3D or the data.
set -euo pipefail
runs=${1:-5}
if ! /usr/bin/python3 -c 'import open3d' 2>/dev/null; then
  echo "skip: Open3D (python3-open3d) not installed"
  exit 0
fi
source "$(dirname "$0")/compare_common.sh" read_timer
"$root/scripts/build.sh" cloudforge >/dev/null
[[ -d "$data/meshes" ]] || { echo "skip: no $data/meshes"; exit 0; }
status=0
printf '%-22s %9s %9s %10s %10s %9s  %s\n' mesh o3d-verts triangles cloudforge open3d o3d/ours check
for mesh in "$data"/meshes/*.obj "$data"/meshes/*.ply; do
  [[ -f "$mesh" ]] || continue
  glb="$work/$(basename "${mesh%.*}").glb"
  "$build/cloudforge" -q convert "$mesh" "$glb"
  read -r ours triangles < <("$build/bench/read_timer" mesh "$glb" "$runs")
  ours_vertices=$("$build/cloudforge" info --json "$glb" | python3 -c 'import json, sys; print(json.load(sys.stdin)[0]["vertices"])')
  read -r o3d vertices o3d_triangles check rest < <(/usr/bin/python3 "$root/bench/peers/open3d_gltf.py" "$glb" "$runs" "$ours_vertices")
  [[ "$check" == OK && "$o3d_triangles" == "$triangles" ]] || status=1
  awk -v m="$(basename "$mesh")" -v v="$vertices" -v t="$triangles" -v a="$ours" -v o="$o3d" -v c="$check $rest" 'BEGIN {
    printf "%-22s %9d %9d %9.4fs %9.4fs %8.2fx  %s\n", m, v, t, a, o, o/a, c }'
done
echo "(o3d-verts: Open3D's; file: the GLB's POSITION count, UV seams split; median of $runs runs, $(nproc) cores, $(date -u +%F))"
exit $status
