#!/usr/bin/env bash
# Side-by-side tracked RGB-D fusion (KinectFusion style: the camera tracked from the first frame
# alone, each frame fused at the pose found) of cloudforge and Open3D 0.16 in one run, on a
# synthetic sequence with a known trajectory: the Stanford bunny at statue size (60 cm) seen by
# FRAMES cameras on a full orbit (radius 1.2 m, 0.4 m up, bobbing), Kinect depth noise (1.2 mm +
# 1.9 mm (z - 0.4)^2), 16-bit millimetre depth and 8-bit RGB PNGs (bench/rgbd_sequence_writer).
# Ours: the rgbd.fuse stage without poses (`cloudforge run`), frame_to_model and frame_to_frame,
# geometry-only odometry (photometric_weight 0, its default). Open3D: what its Python offers,
# compute_rgbd_odometry frame to frame chained (hybrid Jacobian, default OdometryOption, seeded
# by the last motion as ours) into a ScalableTSDFVolume (RGB8, its default 16^3 blocks).
# Same voxel 6 mm, truncation 24 mm, depth limit 3 m on both sides.
# Timed on both sides: reading the PNGs + tracking + integration (`track_s`; ours from the
# stage's events, up to its last "N of N frames" progress), and meshing apart (`mesh_ms`); not
# the writing. Scores: ATE (RMS camera position error, mm, the truth in the first camera's
# frame, no alignment), RPE (RMS error of each frame-to-frame motion, mm and degrees), and the
# fused mesh against the faces of the true mesh some camera saw (`cloudforge compare`, 100k
# samples a side): Chamfer (mm and % of the bunny's bounding-box diagonal), F-score at 5 mm.
# `*_1t`: one thread (ours --threads 1, Open3D OMP_NUM_THREADS=1).
# Usage: bench/compare_rgbd_trajectory.sh [FRAMES] [WIDTH] (default 60 640; 320 = the tests'
# half Kinect, f = 262.5). Needs `scripts/setup.sh --bench` (python3-open3d) and
# $CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
frames=${1:-60}
width=${2:-640}
voxel=0.006
trunc=0.024
max_depth=3
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" rgbd_sequence_writer
if [[ -n "${CLOUDFORGE_BUILD_DIR:-}" ]]; then
  ninja -C "$build" cloudforge_cli >/dev/null
else
  "$root/scripts/build.sh" cloudforge_cli >/dev/null
fi
mesh=$data/meshes/stanford-bunny.obj
[[ -f "$mesh" ]] || { echo "compare_rgbd_trajectory: $mesh not found" >&2; exit 1; }
seq=$work/seq
py=/usr/bin/python3
written=$("$build/bench/rgbd_sequence_writer" "$mesh" "$seq" "$frames" "$width" 7)
read -r _ w h focal diagonal <<<"$written"

# "TRACKED ATE_MM RPE_MM RPE_DEG CHAMFER_MM CHAMFER_PCT FSCORE" of TRAJECTORY and MESH.
score() {
  local trajectory compared ate rpe_mm rpe_deg tracked chamfer fscore
  trajectory=$($py "$root/bench/score_rgbd_trajectory.py" "$seq/gt_poses.txt" "$1")
  compared=$("$build/cloudforge" -q compare "$2" "$seq/gt_observed_frame0.ply" \
    --threshold 0.005 --json | $py -c 'import json, sys
c = json.load(sys.stdin)
print(c["chamfer"], c["fscore"])')
  read -r ate rpe_mm rpe_deg tracked <<<"$trajectory"
  read -r chamfer fscore <<<"$compared"
  awk -v k="$tracked" -v a="$ate" -v rm="$rpe_mm" -v rd="$rpe_deg" -v c="$chamfer" \
    -v f="$fscore" -v d="$diagonal" \
    'BEGIN { printf "%d %s %s %s %.2f %.3f %.4f\n", k, a, rm, rd, c * 1e3, 100 * c / d, f }'
}

# Ours, one run of rgbd.fuse: prints "TRACK_S MESH_S" from its events. Args: NAME TRACKING THREADS.
ours() {
  cat >"$work/$1.json" <<EOF
{"pipeline": [{"type": "rgbd.fuse", "depth": "$seq/frames/*_depth.png",
  "colour": "$seq/frames/*_rgb.png", "intrinsics": "$seq/intrinsics.json", "poses": "",
  "tracking": "$2", "trajectory_out": "$work/$1_traj.txt", "voxel_length": $voxel,
  "sdf_trunc": $trunc, "max_depth": $max_depth},
 {"type": "writers.ply", "filename": "$work/$1.ply"}]}
EOF
  "$build/cloudforge" -q --threads "$3" run "$work/$1.json" --events "$work/$1.events" >/dev/null
  $py -c 'import json, sys
events = [json.loads(line) for line in open(sys.argv[1])]
fuse = [e for e in events if e.get("stage") == "rgbd.fuse"]
start = next(e["time"] for e in fuse if e["event"] == "stage_started")
fused = max(e["time"] for e in fuse if e["event"] == "progress" and " frames" in e["message"])
end = next(e["time"] for e in fuse if e["event"] == "stage_finished")
print(f"{fused - start:.6f} {end - fused:.6f}")' "$work/$1.events"
}

declare -A time_of
rows=()
for run in "ours_f2m frame_to_model 0" "ours_f2f frame_to_frame 0" \
  "ours_f2m_1t frame_to_model 1" "ours_f2f_1t frame_to_frame 1"; do
  read -r name tracking threads <<<"$run"
  timed=$(ours "$name" "$tracking" "$threads")
  read -r track_s mesh_s <<<"$timed"
  time_of[$name]=$track_s
  rows+=("$name $track_s $mesh_s $(score "$work/${name}_traj.txt" "$work/$name.ply")")
done
for threads in "$(nproc)" 1; do
  name=open3d
  [[ $threads == 1 ]] && name=open3d_1t
  timed=$(OMP_NUM_THREADS=$threads $py "$root/bench/peers/open3d_rgbd_trajectory.py" "$seq" \
    "$voxel" "$trunc" "$max_depth" "$work/${name}_traj.txt" "$work/$name.ply" 2>/dev/null)
  read -r read_s odometry_s integrate_s mesh_s _ _ <<<"$timed"
  track_s=$(awk -v a="$read_s" -v b="$odometry_s" -v c="$integrate_s" \
    'BEGIN { printf "%.6f", a + b + c }')
  time_of[$name]=$track_s
  echo "$name: reading $read_s s, odometry $odometry_s s, integration $integrate_s s"
  rows+=("$name $track_s $mesh_s $(score "$work/${name}_traj.txt" "$work/$name.ply")")
done

echo "$frames frames ${w}x${h} f=$focal, bunny bounding-box diagonal" \
  "$(awk -v d="$diagonal" 'BEGIN { printf "%.0f", d * 1e3 }') mm"
printf '%-12s %8s %9s %8s %5s %7s %7s %8s %9s %8s %7s\n' side track_s ms/frame mesh_ms lost \
  ATE_mm RPE_mm RPE_deg chamf_mm chamf_% F@5mm
for row in "${rows[@]}"; do
  read -r name track_s mesh_s tracked ate rpe_mm rpe_deg chamfer pct fscore <<<"$row"
  awk -v n="$name" -v t="$track_s" -v m="$mesh_s" -v f="$frames" -v k="$tracked" -v a="$ate" \
    -v rm="$rpe_mm" -v rd="$rpe_deg" -v c="$chamfer" -v p="$pct" -v s="$fscore" \
    'BEGIN { printf "%-12s %8.2f %9.1f %8.1f %5d %7.2f %7.2f %8.3f %9.2f %8.3f %7.4f\n",
             n, t, 1e3 * t / f, 1e3 * m, f - k, a, rm, rd, c, p, s }'
done
ratio() { awk -v p="${time_of[$1]}" -v a="${time_of[$2]}" 'BEGIN { printf "%.2fx", p / a }'; }
echo "track_s, Open3D / ours: frame_to_frame $(ratio open3d ours_f2f) (1 thread each" \
  "$(ratio open3d_1t ours_f2f_1t)), frame_to_model $(ratio open3d ours_f2m) (1 thread each" \
  "$(ratio open3d_1t ours_f2m_1t))"
echo "(voxel $voxel m, sdf_trunc $trunc m, max depth $max_depth m; $(nproc) cores; load average" \
  "at the end: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
