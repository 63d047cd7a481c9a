#!/usr/bin/env bash
# Side-by-side main job (issue 17): pipelines/scan_to_model.json against Open3D 0.16 doing the
# same steps (bench/peers/open3d_scan_to_model.py) on the same four scan files (written by
# bench/scan_to_model_inputs.json: scanner frames, noise, 1% outliers, with the truth). Ours runs the shipped
# pipeline with its synthetic scans swapped for readers of those files. Both models and pose
# files are then measured by `cloudforge compare` against the scene's truth: wall time, pose
# errors, Chamfer, F-score, normal consistency.
# Usage: bench/compare_scan_to_model.sh. Needs `scripts/setup.sh --bench`.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" cloudforge_cli
cf=$build/cloudforge
"$cf" run "$root/bench/scan_to_model_inputs.json" --var out="$work" -q
# The shipped chain with readers instead of the scanner, and without the truth stages.
/usr/bin/python3 - "$root/pipelines/scan_to_model.json" "$work" >"$work/files.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))["pipeline"]
out = []
for s in stages:
    if s["type"] == "synth.range_scan":
        out.append({"type": "readers.pcd", "tag": s["tag"], "filename": f"{sys.argv[2]}/{s['tag']}.pcd"})
    elif s.get("tag") not in ("truth", "truth_ply"):
        out.append(s)
print(json.dumps({"pipeline": out}))
PY
ours=$( { /usr/bin/time -f %e "$cf" run "$work/files.json" --var out="$work" -q >/dev/null; } 2>&1 | tail -1)
o3d=$(/usr/bin/python3 "$root/bench/peers/open3d_scan_to_model.py" "$work" "$work"/scan{0,1,2,3}.pcd)
printf '%-8s %8s %10s %10s %9s %8s %8s\n' side time "max rot" "max trans" chamfer F-score normals
for side in ours open3d; do
  if [[ $side == ours ]]; then model=$work/model.ply poses=$work/poses.json t=$ours
  else model=$work/o3d_model.ply poses=$work/o3d_poses.json t=$o3d; fi
  "$cf" compare "$model" "$work/truth.ply" --poses "$poses" \
    --true-poses "$work/true_poses.json" --json >"$work/$side.json"
  /usr/bin/python3 - "$work/$side.json" "$side" "$t" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:<8} {float(sys.argv[3]):7.2f}s {j['poses']['max_rotation_deg']:9.4f}° "
      f"{j['poses']['max_translation'] * 1000:8.2f}mm {j['chamfer'] * 1000:7.2f}mm "
      f"{j['fscore']:8.4f} {j['normal_consistency']:8.4f}")
PY
done
echo "Open3D / ours: $(awk -v p="$o3d" -v o="$ours" 'BEGIN{printf "%.1fx", p/o}') ($(nproc) cores;" \
  "ours includes process start and PCD reads; load average $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
