# Sourced by bench/compare_*.sh: installs the peers, builds the timer program TARGET into build/
# (or $CLOUDFORGE_BUILD_DIR), sets root, data, build and a scratch folder `work` removed on exit,
# and gives every side all cores.
# Usage (after `set -euo pipefail`): source "$(dirname "$0")/compare_common.sh" TARGET [--optional]
# With --optional a TARGET that does not build (not written yet) is only reported; the caller
# checks for "$build/bench/TARGET" itself.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
data=${CLOUDFORGE_DATA:-$root/../shared/data}
"$root/scripts/setup.sh" --bench
if [[ -n "${CLOUDFORGE_BUILD_DIR:-}" ]]; then
  build=$CLOUDFORGE_BUILD_DIR
  build_target() { ninja -C "$build" "$1" >/dev/null; }
else
  build=$root/build
  build_target() { "$root/scripts/build.sh" "$1" >/dev/null; }
fi
if ! build_target "$1"; then
  if [[ "${2:-}" != --optional ]]; then exit 1; fi
  echo "note: $1 did not build; cloudforge's side is skipped" >&2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=$(nproc)
