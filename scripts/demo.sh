#!/usr/bin/env bash
# The main job on built-in sample data: set up, build, synthesize range scans of the sample scene,
# write them as PCD and PLY, and describe them.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" cloudforge >/dev/null
out="$root/out/sample"
cf="$root/build/cloudforge"
"$cf" sample "$out" --scans 3
"$cf" info "$out/scan_00.pcd" "$out/scan_00.ply"
"$cf" convert "$out/scan_00.pcd" "$out/scan_00.xyz" --quiet
echo "results in $out"
