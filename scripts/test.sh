#!/usr/bin/env bash
# Sets up, builds everything with warnings as errors, runs the whole test suite, then the checks
# CI enforces: C++ formatting (clang-format 14), the module layering (scripts/layering.txt), the
# web front end (eslint, prettier, npm test) and the installed package (scripts/check_install.sh:
# cmake --install into a temporary prefix, examples/ built and run against it). Every step runs;
# the script fails when any of them failed.
#
# Real-data tests read $CLOUDFORGE_DATA, else ../shared/data beside the repository when it
# exists, and skip without it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
if [[ -z "${CLOUDFORGE_DATA:-}" && -d "$root/../shared/data" ]]; then
  export CLOUDFORGE_DATA=$(cd "$root/../shared/data" && pwd)
fi
echo "test: CLOUDFORGE_DATA=${CLOUDFORGE_DATA:-(unset: real-data tests will skip)}" >&2
"$root/scripts/build.sh"
failed=()
step() {  # NAME COMMAND...: runs the command, timed; a failure is reported at the end
  local name=$1 start=$SECONDS
  shift
  echo "test: == $name" >&2
  if "$@"; then
    echo "test: == $name: ok ($((SECONDS - start)) s)" >&2
  else
    echo "test: == $name: FAILED ($((SECONDS - start)) s)" >&2
    failed+=("$name")
  fi
}
step ctest ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)" --timeout 300
export CLOUDFORGE_BUILD_DIR=$root/build  # built above: the checks do not rebuild
step format "$root/scripts/check_format.sh"
step layering "$root/scripts/check_layering.py"
step web "$root/scripts/check_web.sh"
step install "$root/scripts/check_install.sh"
if ((${#failed[@]})); then
  echo "test: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "test: all passed" >&2
