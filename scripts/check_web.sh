#!/usr/bin/env bash
# The web front end's checks: ESLint (web/eslint.config.cjs), Prettier (web/.prettierrc.json)
# and the unit tests (`npm test`: node --test web/tests/unit/). The packages are the ones the
# build installs with `npm ci` from web/package-lock.json into BUILD/web/deps (build/, or
# $CLOUDFORGE_BUILD_DIR); without $CLOUDFORGE_BUILD_DIR the build is brought up to date first.
# A `cd web && npm ci` checkout works too: web/node_modules comes first on the path.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${CLOUDFORGE_BUILD_DIR:-$root/build}
if [[ -z "${CLOUDFORGE_BUILD_DIR:-}" ]]; then
  "$root/scripts/build.sh" cloudforge_web >/dev/null
fi
deps=$build/web/deps/node_modules
if [[ ! -d "$deps" && ! -d "$root/web/node_modules" ]]; then
  echo "web: no node_modules in $build/web/deps or web/ (scripts/setup.sh, then scripts/build.sh)" >&2
  exit 1
fi
cd "$root/web"
export NODE_PATH=$deps${NODE_PATH:+:$NODE_PATH}
export PATH=$deps/.bin:$PATH
status=0
npm run --silent lint || { echo "web: eslint failed (cd web && npm ci && npx eslint --fix . fixes some)" >&2; status=1; }
npm run --silent format:check || { echo "web: prettier failed (fix: cd web && npm ci && npm run format)" >&2; status=1; }
npm test --silent >"$build/web-unit-tests.log" 2>&1 || {
  cat "$build/web-unit-tests.log" >&2
  echo "web: npm test failed" >&2
  status=1
}
if ((status == 0)); then
  echo "web: eslint, prettier and $(grep -c '^ok ' "$build/web-unit-tests.log" || true) unit tests pass" >&2
fi
exit $status
