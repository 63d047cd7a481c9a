#!/usr/bin/env bash
# Side-by-side clustering of cloudforge, PCL 1.13 and Open3D 0.16 on the same input, in one run
# (issue 15's targets): milk_cartoon_all_small_clorox.pcd with the table removed by a fixed
# plane (PCL's SACSegmentation plane, threshold 0.01; every side reads the same file of the
# remaining points), then
#   euclidean  tolerance 0.02, 100 .. 25000 points: ours vs PCL's EuclideanClusterExtraction,
#              compared as sets of index sets
#   dbscan     eps 0.02, min_points 10: ours vs Open3D's cluster_dbscan, labels compared up to
#              renumbering (and for identity: our numbering is Open3D's)
# and DBSCAN on 5M points sampled from the Stanford bunny (eps 0.0005, min_points 10) with our
# peak memory (/usr/bin/time -v); Open3D is not run there (it keeps every neighbourhood).
# `ours` uses every core, `ours_1t` one thread; PCL's clustering is single-threaded, Open3D's
# neighbourhoods are found with OpenMP on every core and its clusters grown serially.
# Usage: bench/compare_clustering.sh [RUNS] (default 5). Needs `scripts/setup.sh --bench` and
# $CLOUDFORGE_DATA (default ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR
# names another build folder.
set -euo pipefail
runs=${1:-5}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" cluster_timer
ours="$build/bench/cluster_timer"
# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 "$root/bench/peers/pcl_clusters.cpp" -o "$work/pcl_clusters" \
  $(pkg-config --cflags --libs pcl_segmentation pcl_io pcl_common pcl_kdtree pcl_search \
    pcl_filters pcl_sample_consensus) -w

scene="$data/clouds/milk_cartoon_all_small_clorox.pcd"
bunny="$data/meshes/stanford-bunny.obj"
for f in "$scene" "$bunny"; do
  [[ -f "$f" ]] || { echo "compare_clustering: $f not found (set CLOUDFORGE_DATA)" >&2; exit 1; }
done
plane=(0.008397 -0.822465 -0.568754 0.463100)  # pcl_clusters plane "$scene" 0.01
echo "PCL's table plane now: $("$work/pcl_clusters" plane "$scene" 0.01) (fixed: ${plane[*]})"
objects="$work/objects.pcd"
kept=$("$work/pcl_clusters" table "$scene" "$objects" "${plane[@]}" 0.01)
echo "points off the table: $kept"

# Sets of index sets (PCL's and our lists) or labels up to renumbering (Open3D's and ours).
same_sets() { [[ "$(sort "$1")" == "$(sort "$2")" ]] && echo yes || echo no; }
same_labels() {
  python3 - "$1" "$2" <<'PY'
import sys
a = open(sys.argv[1]).read().split()
b = open(sys.argv[2]).read().split()
ok = len(a) == len(b)
fwd, back = {}, {}
for x, y in zip(a, b):
    if (x == "-1") != (y == "-1") or fwd.setdefault(x, y) != y or back.setdefault(y, x) != x:
        ok = False
        break
print(("identical" if a == b else "yes") if ok else "no")
PY
}

printf '%-10s %9s %9s %9s %-7s %8s %9s %-9s\n' method ours ours_1t peer peer ratio clusters same
a=$("$ours" euclidean "$objects" "$runs" 0.02 100 25000 "$work/ours_ec.txt")
s=$("$ours" euclidean "$objects" "$runs" 0.02 100 25000 "$work/ours_ec_1t.txt" 1)
p=$("$work/pcl_clusters" euclidean "$objects" "$runs" 0.02 100 25000 "$work/pcl_ec.txt")
same=$(same_sets "$work/ours_ec.txt" "$work/pcl_ec.txt")
awk -v a="$a" -v s="$s" -v p="$p" -v same="$same" 'BEGIN { split(a, A, " "); split(s, S, " ");
  split(p, P, " "); printf "%-10s %8.1fms %8.1fms %8.1fms %-7s %7.2fx %4d/%-4d %-9s\n",
  "euclidean", A[1] * 1e3, S[1] * 1e3, P[1] * 1e3, "pcl", P[1] / A[1], A[2], P[2], same }'
a=$("$ours" dbscan "$objects" "$runs" 0.02 10 "$work/ours_db.txt")
s=$("$ours" dbscan "$objects" "$runs" 0.02 10 "$work/ours_db_1t.txt" 1)
p=$(cd "$root/bench/peers" && /usr/bin/python3 open3d_clusters.py "$objects" "$runs" 0.02 10 \
  "$work/o3d_db.txt" 2>/dev/null)
same=$(same_labels "$work/ours_db.txt" "$work/o3d_db.txt")
awk -v a="$a" -v s="$s" -v p="$p" -v same="$same" 'BEGIN { split(a, A, " "); split(s, S, " ");
  split(p, P, " "); printf "%-10s %8.1fms %8.1fms %8.1fms %-7s %7.2fx %4d/%-4d %-9s\n",
  "dbscan", A[1] * 1e3, S[1] * 1e3, P[1] * 1e3, "open3d", P[1] / A[1], A[2], P[2], same }'

/usr/bin/time -v "$ours" dbscan-mesh "$bunny" 5000000 0.0005 10 >"$work/big.txt" \
  2>"$work/big_time.txt"
read -r seconds clusters noise <"$work/big.txt"
rss=$(awk -F': ' '/Maximum resident/ { printf "%.0f", $2 / 1024 }' "$work/big_time.txt")
echo "dbscan 5M bunny points (eps 0.0005, min_points 10): ${seconds}s, $clusters clusters," \
  "$noise noise, peak RSS ${rss} MB (sampling included)"
echo "(median of $runs runs; $(nproc) cores; load average at the end:" \
  "$(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%F))"
