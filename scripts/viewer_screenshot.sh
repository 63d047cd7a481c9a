#!/usr/bin/env bash
# A PNG of the browser viewer for the docs: `cloudforge view FILE... --color MODE` in headless
# chromium (as the browser tests run it), the 3D view and its legend without the side panel.
#   scripts/viewer_screenshot.sh --out docs/images/tabletop_clusters.png --color cluster_id FILE
#   scripts/viewer_screenshot.sh --out /tmp/demo.png --color cluster_id --synthetic /tmp/demo
# Options: --width W --height H (default 1280 x 800), --point-size PX (1-10, default 2).
# Uses build/ (scripts/build.sh first), or $CLOUDFORGE_BUILD_DIR.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${CLOUDFORGE_BUILD_DIR:-$root/build}
cli=$build/cloudforge
deps=$build/web/deps/node_modules
for need in "$cli" "$deps/playwright-core"; do
  [[ -e $need ]] || { echo "viewer_screenshot: $need missing: run scripts/build.sh" >&2; exit 1; }
done
export NODE_PATH=$deps${NODE_PATH:+:$NODE_PATH}
exec node "$root/web/tools/screenshot.cjs" --cli "$cli" "$@"
