#!/usr/bin/env bash
# Side-by-side RGB-D odometry of cloudforge (estimate_rgbd_odometry, geometry only "p2p" and
# hybrid with photometric_weight 0.05) and Open3D 0.16 (compute_rgbd_odometry with its hybrid and
# colour-term Jacobians, its defaults) in one run, on the grabber frames of rgbd/ (pairs 1 -> 0
# and 2 -> 1, 640 x 480 Kinect, 0.25 s apart) and on a synthetic pair with a known pose (the
# tests' box room, 6.7 cm and 2 degrees apart, millimetre depth PNGs). Both sides read the same
# PNG frames, depth limited to 4 m; times are medians of REPEATS calls, frames made beforehand.
# Prints per pair and side the time, the tracked/lost verdict and the pose error against the
# truth (synthetic) or against Open3D's hybrid result (real pairs: no truth), then the ratios.
# `*_1t`: one thread each (ours set_thread_limit(1); Open3D OMP_NUM_THREADS=1). Open3D's
# legacy odometry has no point-to-plane Jacobian, and its tensor one fails on Debian's CPU build.
# Usage: bench/compare_odometry.sh [REPEATS] (default 10). Needs `scripts/setup.sh --bench`
# (python3-open3d) and $CLOUDFORGE_DATA (default ../shared/data).
set -euo pipefail
repeats=${1:-10}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" odometry_timer
[[ -f "$data/rgbd/intrinsics.xml" ]] || { echo "compare_odometry: $data/rgbd not found" >&2; exit 1; }

tag() { sed "s/^\([^ ]*\) \([^ ]*\) /\1 $1\2$2 /"; }
{
  "$build/bench/odometry_timer" "$data/rgbd" "$repeats" "$work" | tag ours_ ""
  "$build/bench/odometry_timer" "$data/rgbd" "$repeats" "$work" 1 | grep hybrid | tag ours_ _1t
  (cd "$root/bench/peers" && /usr/bin/python3 open3d_odometry.py "$work" "$repeats" 2>/dev/null) |
    tag open3d_ ""
  (cd "$root/bench/peers" && OMP_NUM_THREADS=1 /usr/bin/python3 open3d_odometry.py "$work" \
    "$repeats" 2>/dev/null) | grep hybrid | tag open3d_ _1t
} | sed 's/ours_truth/truth/' | /usr/bin/python3 "$root/bench/score_odometry.py"
echo "($repeats repeats; $(nproc) cores; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg);" \
  "$(date -u +%F))"
