#!/usr/bin/env bash
# Sets up, builds everything with warnings as errors and runs the whole test suite. Real-data
# tests read $CLOUDFORGE_DATA (default: ../shared/data beside the repository) and skip without it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
if [[ -z "${CLOUDFORGE_DATA:-}" ]]; then
  for candidate in "$root/../shared/data" "$root/../../shared/data" /work/shared/data; do
    if [[ -d "$candidate" ]]; then export CLOUDFORGE_DATA=$(cd "$candidate" && pwd); break; fi
  done
fi
echo "test: CLOUDFORGE_DATA=${CLOUDFORGE_DATA:-(unset: real-data tests will skip)}" >&2
"$root/scripts/build.sh"
ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)" --timeout 300
