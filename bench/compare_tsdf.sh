#!/usr/bin/env bash
# Side-by-side TSDF fusion of cloudforge (TsdfVolume) and Open3D (ScalableTSDFVolume, RGB8
# colour) in one run: the three grabber frames of rgbd/ (640 x 480 Kinect, identity poses, they
# are nearly static) integrated REPEATS times each, at the same voxel length, truncation and
# depth limit. Prints per side the time per integrated frame, the mesh extraction time, vertex
# and triangle counts, and how close the two meshes are (`cloudforge compare` ours vs Open3D's:
# Chamfer, Hausdorff, F-score). `ours` uses every core, `ours_1t` one thread; Open3D's legacy
# volume runs OpenMP, `open3d` over every core (OMP_NUM_THREADS = nproc), `open3d_1t` one.
# Open3D twice: its defaults (blocks of 16^3, allocation from every 4th pixel: `o3d_s4`) and
# our work (blocks of 8^3, every pixel: `o3d_s1`); ours twice too: every pixel (`ours`) and every
# 4th (`ours_s4`, allocation_stride 4 as Open3D's default). Differences by design: our SDF is the depth
# difference along z (d - z), Open3D's the distance along the ray; our marching tetrahedra make
# about three times the triangles of its marching cubes.
# Usage: bench/compare_tsdf.sh [REPEATS] [VOXEL] [TRUNC] (default 10 0.01 0.04). Needs
# `scripts/setup.sh --bench` (python3-open3d) and $CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
repeats=${1:-10}
voxel=${2:-0.01}
trunc=${3:-0.04}
max_depth=3.0
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" tsdf_timer
"$root/scripts/build.sh" cloudforge_cli >/dev/null  # the CLI, for `cloudforge compare` below
[[ -f "$data/rgbd/intrinsics.xml" ]] || { echo "compare_tsdf: $data/rgbd not found" >&2; exit 1; }

ours() {  # OUT THREADS STRIDE (THREADS 0 = every core)
  "$build/bench/tsdf_timer" "$data/rgbd" "$repeats" "$voxel" "$trunc" "$max_depth" "$1" \
    "$work" "$2" "$3"
}
a=$(ours "$work/ours.ply" 0 1)
s=$(ours "$work/ours_1t.ply" 1 1)
a4=$(ours "$work/ours_s4.ply" 0 4)
s4=$(ours "$work/ours_s4_1t.ply" 1 4)
peer() {  # OMP_NUM_THREADS STRIDE UNIT OUT
  OMP_NUM_THREADS=$1 /usr/bin/python3 "$root/bench/peers/open3d_tsdf.py" "$work" "$repeats" \
    "$voxel" "$trunc" "$max_depth" "$4" "$2" "$3" 2>/dev/null
}
p4=$(peer "$(nproc)" 4 16 "$work/open3d.ply")
p4s=$(peer 1 4 16 "$work/open3d_s4_1t.ply")
p1=$(peer "$(nproc)" 1 8 "$work/open3d_s1.ply")
p1s=$(peer 1 1 8 "$work/open3d_s1_1t.ply")
printf '%-12s %12s %12s %10s %10s\n' side ms/frame extract_ms vertices triangles
for row in "ours $a" "ours_1t $s" "ours_s4 $a4" "ours_s4_1t $s4" "o3d_s4 $p4" "o3d_s4_1t $p4s" \
  "o3d_s1 $p1" "o3d_s1_1t $p1s"; do
  read -r name frame extract vertices triangles _ <<<"$row"
  awk -v n="$name" -v f="$frame" -v e="$extract" -v v="$vertices" -v t="$triangles" \
    'BEGIN { printf "%-12s %11.2f %11.2f %10d %10d\n", n, f * 1e3, e * 1e3, v, t }'
done
read -r _ _ _ _ blocks bytes <<<"$a"
echo "ours: $blocks blocks, $bytes bytes ($(awk -v b="$bytes" -v n="$blocks" \
  'BEGIN { printf "%.1f", b / (n * 512) }') bytes per voxel with the map)"
ratio() { awk -v a="$1" -v p="$2" 'BEGIN { split(a, A, " "); split(p, P, " "); printf "%.2fx", P[1] / A[1] }'; }
echo "integration, Open3D time / ours: Open3D's defaults (stride 4) against ours at stride 4" \
  "$(ratio "$a4" "$p4") (1 thread each $(ratio "$s4" "$p4s")), against ours at stride 1" \
  "$(ratio "$a" "$p4") (1 thread each $(ratio "$s" "$p4s")); both at stride 1" \
  "$(ratio "$a" "$p1") (1 thread each $(ratio "$s" "$p1s"))"
echo "ours vs open3d with its defaults (cloudforge compare):"
"$build/cloudforge" compare "$work/ours.ply" "$work/open3d.ply" --threshold "$voxel"
echo "($repeats repeats of 3 frames, voxel $voxel m, sdf_trunc $trunc m, max depth $max_depth m;" \
  "$(nproc) cores; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
