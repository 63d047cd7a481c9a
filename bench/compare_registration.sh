#!/usr/bin/env bash
# Side-by-side pairwise registration of cloudforge, PCL 1.13 and Open3D 0.16 on the same trials,
# in one run (issue 13's targets). The trial set: two partial, noisy, overlapping clouds of
# stanford-bunny.obj per trial and an initial guess off by 10/20/30/45/60/90 degrees about a random
# axis, TRIALS per angle (`registration_trials make`: scan_mesh views 60-120 degrees apart with
# 40-70% overlap, 0.5 mm noise; bench/registration_trials.cpp). Every side reads
# DIR/trials.txt (`id source.pcd target.pcd group init[16] truth[16]`, 4x4 row-major, source ->
# target) and prints `id seconds m[16]`; seconds cover registration with the normals, features
# and trees it needs, not reading. bench/score_registration.py scores them: success = rotation
# error < 1 degree and translation error < 1% of the source's bbox diagonal. Fine methods start
# from the guess; global ones (ransac, fgr) ignore it. Last, the real scans bun0.pcd -> bun4.pcd
# registered globally (no guess) by each global method: their transforms side by side.
# Usage: [FINE_PEERS="pcl o3d"] [GLOBAL_TRIALS=N] [PCL_GLOBAL_TRIALS=1]
#   bench/compare_registration.sh [TRIALS] (default 20). Needs `scripts/setup.sh --bench` (libpcl-dev, python3-open3d) and $CLOUDFORGE_DATA
# (default ../shared/data). Builds into build/ unless CLOUDFORGE_BUILD_DIR names another build
# folder.
set -euo pipefail
trials=${1:-20}
# shellcheck source-path=SCRIPTDIR source=compare_common.sh
source "$(dirname "$0")/compare_common.sh" registration_trials
ours="$build/bench/registration_trials"

# One parameter set for every side; distances are fractions of each trial's source bbox
# diagonal (see bench/peers/pcl_registration.cpp for what each means to PCL and Open3D).
params=(--max-corr 0.02 --iterations 100 --rel-eps 1e-6 --normal-k 20 --voxel 0.02
  --ransac-iterations 100000)
pcl_fine=(icp icp_plane gicp)
o3d_fine=(icp icp_plane icp_multiscale gicp)
ours_fine=(icp_multiscale icp icp_plane gicp)  # the first is the `cloudforge` column
pcl_global=(ransac)
o3d_global=(ransac fgr)
ours_global=(ransac fgr)

# shellcheck disable=SC2046  # pkg-config's flags are meant to split
g++ -O2 -std=c++17 -fopenmp "$root/bench/peers/pcl_registration.cpp" -o "$work/pcl_registration" \
  $(pkg-config --cflags --libs pcl_registration pcl_features pcl_filters pcl_io pcl_common \
    pcl_search pcl_kdtree) -w
side() {  # SIDE DIR METHOD: runs one method of one side on a trial set
  case $1 in
    pcl) "$work/pcl_registration" "$2" "$3" "${params[@]}" 2>/dev/null ;;
    o3d) /usr/bin/python3 "$root/bench/peers/open3d_registration.py" "$2" "$3" "${params[@]}" ;;
    cloudforge) "$ours" run "$2" "$3" "${params[@]}" ;;
  esac
}

set_dir="$work/trials"
mkdir -p "$set_dir"
mesh="$data/meshes/stanford-bunny.obj"
"$ours" make "$set_dir" "$mesh" "$trials"

runs=()  # NAME=FILE for the scorer, per table
run_all() {  # DIR then SIDE:METHOD:NAME...; a method that fails is reported and left out
  local dir=$1 entry s m name
  shift
  runs=()
  for entry in "$@"; do
    IFS=: read -r s m name <<<"$entry"
    echo "running $s $m" >&2
    if side "$s" "$dir" "$m" >"$dir/$name.out"; then
      runs+=("$name=$dir/$name.out")
    else
      echo "note: $s $m failed; left out" >&2
    fi
  done
}
entries() {  # SIDE METHOD...: SIDE:METHOD:NAME, ours' first method named `cloudforge`
  local s=$1 m
  shift
  for m in "$@"; do
    if [[ $s == cloudforge && $m == "$1" ]]; then echo "$s:$m:cloudforge"; else echo "$s:$m:${s}_$m"; fi
  done
}
score() { /usr/bin/python3 "$root/bench/score_registration.py" "$1" "${runs[@]}" --detail; }

# FINE_PEERS="o3d" leaves PCL's fine methods out (they take 5-30 s a trial: ~50 min for 20 per
# angle); the global table always has both peers.
mapfile -t fine < <(entries cloudforge "${ours_fine[@]}"
  for peer in ${FINE_PEERS:-pcl o3d}; do
    case $peer in pcl) entries pcl "${pcl_fine[@]}" ;; o3d) entries o3d "${o3d_fine[@]}" ;; esac
  done)
run_all "$set_dir" "${fine[@]}"
echo "== fine registration from the initial guess (cloudforge = ours' ${ours_fine[0]}) =="
score "$set_dir"

# Global methods ignore the guess: the trials of a group are just more pairs. Ours and Open3D run
# the first GLOBAL_TRIALS of each group (default: all); PCL's SampleConsensusPrerejective always
# runs all its 100000 iterations (~2 min a trial here), so it gets its own table on the first
# PCL_GLOBAL_TRIALS (default 1) of each group, side by side with ours on the same trials.
subset() {  # NAME K: a trial set of the first K trials of each group, sharing the clouds
  local dir="$work/$1"
  mkdir -p "$dir"
  awk -v k="$2" '++n[$4] <= k' "$set_dir/trials.txt" >"$dir/trials.txt"
  while read -r _ src tgt _; do ln -s "$set_dir/$src" "$set_dir/$tgt" "$dir/"; done <"$dir/trials.txt"
  echo "$dir"
}
global_dir=$(subset global_trials "${GLOBAL_TRIALS:-$trials}")
mapfile -t global < <(entries cloudforge "${ours_global[@]}"; entries o3d "${o3d_global[@]}")
run_all "$global_dir" "${global[@]}"
echo "== global + fine registration, guess ignored (cloudforge = ours' ${ours_global[0]}) =="
score "$global_dir"
pcl_dir=$(subset pcl_global_trials "${PCL_GLOBAL_TRIALS:-1}")  # 0: no PCL global table
mapfile -t pcl_global_runs < <(entries cloudforge "${ours_global[0]}"; entries pcl "${pcl_global[@]}")
run_all "$pcl_dir" "${pcl_global_runs[@]}"
echo "== the same with PCL, on the first ${PCL_GLOBAL_TRIALS:-1} trial(s) of each group =="
score "$pcl_dir"
global+=("${pcl_global_runs[@]:1}")  # the bun0 -> bun4 table below has every global method

echo "== real scans: bun0.pcd -> bun4.pcd (transform, row-major) =="
echo "global + fine, no guess; then fine from a hand-made guess: 34 degrees about -y, t (0.04 0 0.04)"
bun_trial() {  # DIR GROUP GUESS[16]: a one-trial set of bun0 -> bun4 (truth unknown: identity)
  mkdir -p "$1"
  ln -s "$data/clouds/bun0.pcd" "$data/clouds/bun4.pcd" "$1/"
  echo "bun0_bun4 bun0.pcd bun4.pcd $2 $3 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" >"$1/trials.txt"
}
bun_trial "$work/bun_global" global "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"
bun_trial "$work/bun_guess" guess "0.829 0 -0.559 0.04 0 1 0 0 0.559 0 0.829 0.04 0 0 0 1"
bun_runs=()
run_all "$work/bun_global" "${global[@]}"
bun_runs+=("${runs[@]}")
run_all "$work/bun_guess" "${fine[@]}"
bun_runs+=("${runs[@]}")
for r in "${bun_runs[@]}"; do
  awk -v n="${r%%=*}" '{printf "%-22s %7.3fs", n, $2; for (i = 3; i <= 14; ++i) printf " %9.5f", $i
    print ""}' "${r#*=}"
done
echo "($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%F))"
