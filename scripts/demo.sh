#!/usr/bin/env bash
# The main job on built-in sample data: set up, build, run the sample pipeline (three synthetic
# organized range scans of the sample scene, merged, downsampled, cleaned of outliers, written as
# PCD and PLY) and describe the results.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" cloudforge >/dev/null
out="$root/out/sample"
cf="$root/build/cloudforge"
"$cf" run "$root/pipelines/sample_scene.json" --var out="$out" --workdir "$out/run"
"$cf" info "$out/scene_raw.pcd" "$out/scene.ply"
echo "results in $out (scene_raw.pcd, scene.pcd, scene.ply; run events and previews in $out/run)"
