#!/usr/bin/env bash
# The main job on built-in sample data: set up, build, then pipelines/scan_to_model.json: four
# synthetic scans of the sample scene, each in its own scanner frame (poses unknown), with range
# noise and 1% outliers, registered without a guess, fused, cleaned, meshed by screened Poisson,
# simplified and coloured, written as PLY and glTF; then the result measured against the scene's
# true surface and poses (`cloudforge compare`), and the command to look at it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" cloudforge >/dev/null
out="$root/out/scan_to_model"
cf="$root/build/cloudforge"
"$cf" run "$root/pipelines/scan_to_model.json" --var out="$out" --workdir "$out/run" --mkdir
"$cf" compare "$out/model.ply" "$out/truth.ply" --poses "$out/poses.json" \
  --true-poses "$out/true_poses.json"
echo "results in $out: model.ply and model.glb (the coloured mesh), poses.json (each scan's pose),"
echo "truth.ply and true_poses.json (the ground truth); run events and previews in $out/run"
echo "look at it: $cf view $out/model.ply"
