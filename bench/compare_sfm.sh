#!/usr/bin/env bash
# Side-by-side structure from motion (issue 18): `cloudforge sfm` against COLMAP 3.8 (Debian's,
# CPU) on the same photographs at the same image size, both starting from the folder's K.txt
# (COLMAP as --ImageReader.camera_params, refined by both), one camera for all images. Each side's
# model is measured by `cloudforge sfm-compare` against the true cameras: registered images,
# camera centre errors after a similarity alignment (median, max, truth units), rotation errors,
# mean reprojection error, points; wall time per step.
# Usage: bench/compare_sfm.sh [DATASET (herzjesu-p8)] [MAX_IMAGE_SIZE (1536)]. Needs
# `scripts/setup.sh --bench` and CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" cloudforge_cli
cf=$build/cloudforge
set_name=${1:-herzjesu-p8}
size=${2:-1536}
images=$data/images/$set_name/images
truth=$data/images/$set_name/gt_cameras
export QT_QPA_PLATFORM=offscreen  # COLMAP's command line still starts Qt
seconds() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }

# COLMAP: the pinhole prior from K.txt (fx fy cx cy, the full-size image's pixels).
k=$(awk 'NR<=3 {for (i = 1; i <= 3; i++) m[NR, i] = $i} END {printf "%s,%s,%s,%s", m[1,1], m[2,2], m[1,3], m[2,3]}' "$images/K.txt")
db=$work/colmap.db
t_extract=$(seconds colmap feature_extractor --database_path "$db" --image_path "$images" \
  --ImageReader.single_camera 1 --ImageReader.camera_model PINHOLE --ImageReader.camera_params "$k" \
  --SiftExtraction.use_gpu 0 --SiftExtraction.max_image_size "$size")
t_match=$(seconds colmap exhaustive_matcher --database_path "$db" --SiftMatching.use_gpu 0)
mkdir -p "$work/colmap_sparse" "$work/colmap_txt"
t_map=$(seconds colmap mapper --database_path "$db" --image_path "$images" \
  --output_path "$work/colmap_sparse")
colmap model_converter --input_path "$work/colmap_sparse/0" --output_path "$work/colmap_txt" \
  --output_type TXT >/dev/null
colmap_total=$(echo "$t_extract + $t_match + $t_map" | bc)

ours_total=$(seconds "$cf" sfm "$images" "$work/ours" --max-image-size "$size" -q)

printf '%-7s %8s %10s %14s %12s %12s %8s\n' side time registered "centre med/max" "rot med/max" reproj points
for side in ours colmap; do
  if [[ $side == ours ]]; then model=$work/ours t=$ours_total; else model=$work/colmap_txt t=$colmap_total; fi
  "$cf" sfm-compare "$model" "$truth" --json >"$work/$side.json"
  /usr/bin/python3 - "$work/$side.json" "$side" "$t" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:<7} {float(sys.argv[3]):7.2f}s {j['registered']:>4}/{j['images']:<5} "
      f"{j['median_centre_error']:6.4f}/{j['max_centre_error']:6.4f} "
      f"{j['median_rotation_error_deg']:5.3f}/{j['max_rotation_error_deg']:5.3f}° "
      f"{j['mean_reprojection_error']:6.3f}px {j['points']:>7}")
PY
done
echo "COLMAP steps: extract ${t_extract}s, match ${t_match}s, map ${t_map}s; COLMAP / ours: $(echo "scale=2; $colmap_total / $ours_total" | bc)x"
