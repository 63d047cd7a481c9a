#!/usr/bin/env bash
# Side-by-side quadric mesh simplification of cloudforge (simplify_quadric) and Open3D 0.16
# (simplify_quadric_decimation) on stanford-bunny.obj and fandisk.obj at RATIO of their faces, in
# one run: the median time of RUNS calls (reading and writing excluded; both sides are single-
# threaded) and the two-sided distance of each result to the original, scored alike for both by
# `simplify_timer score`: the used vertices of one mesh plus 100000 area-uniform samples on it,
# measured to the other mesh, both ways. Hausdorff = the larger maximum, mean = the mean of the two
# means, also as a share of the original's bounding-box diagonal.
# Usage: bench/compare_simplify.sh [RATIO] [RUNS] (defaults 0.1 and 5). Needs
# `scripts/setup.sh --bench` (python3-open3d) and $CLOUDFORGE_DATA (default ../shared/data).
# Builds into build/ unless CLOUDFORGE_BUILD_DIR names another build folder.
set -euo pipefail
ratio=${1:-0.1}
runs=${2:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" simplify_timer
timer="$build/bench/simplify_timer"

printf '%-8s %-10s %7s %9s %7s %12s %12s %10s %10s\n' mesh side faces seconds t/ours \
  hausdorff mean "h/diag" "mean/diag"
for name in stanford-bunny fandisk; do
  mesh="$data/meshes/$name.obj"
  [[ -f "$mesh" ]] || { echo "compare_simplify: $mesh not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
  cat "$mesh" >/dev/null  # warm the page cache for both sides alike
  diag=$(awk '$1 == "v" { for (i = 2; i <= 4; ++i) { if (!(i in lo) || $i < lo[i]) lo[i] = $i
      if (!(i in hi) || $i > hi[i]) hi[i] = $i } }
    END { print sqrt((hi[2] - lo[2])^2 + (hi[3] - lo[3])^2 + (hi[4] - lo[4])^2) }' "$mesh")
  read -r t_ours f_ours < <("$timer" run "$mesh" "$ratio" "$work/$name.ours.ply" "$runs")
  read -r t_o3d f_o3d < <(/usr/bin/python3 "$root/bench/peers/open3d_simplify.py" "$mesh" "$ratio" \
    "$work/$name.o3d.ply" "$runs")
  for side in ours o3d; do
    read -r h m _ < <("$timer" score "$mesh" "$work/$name.$side.ply")
    if [[ $side == ours ]]; then t=$t_ours f=$f_ours; else t=$t_o3d f=$f_o3d; fi
    awk -v n="${name%%-*}" -v s="$side" -v f="$f" -v t="$t" -v base="$t_ours" -v h="$h" -v m="$m" \
      -v d="$diag" 'BEGIN { printf "%-8s %-10s %7d %8.4fs %6.2fx %12.4e %12.4e %10.2e %10.2e\n",
        n, (s == "ours" ? "cloudforge" : "open3d"), f, t, t / base, h, m, h / d, m / d }'
  done
done
echo "(ratio $ratio, median of $runs runs; $(nproc) cores, load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
