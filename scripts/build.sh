#!/usr/bin/env bash
# Configures and builds cloudforge into build/ (Release, warnings as errors). Extra arguments go
# to ninja (e.g. a target name).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCLOUDFORGE_WERROR=ON >/dev/null
ninja -C "$root/build" "$@"
