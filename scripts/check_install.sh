#!/usr/bin/env bash
# Installs the build (build/, or $CLOUDFORGE_BUILD_DIR) into a temporary prefix and checks the
# installed package as a consumer sees it:
#   - the layout: library, public headers, CLI, web bundle, CMake package files;
#   - examples/read_filter_write and examples/knn_query, each configured on its own with
#     find_package(cloudforge REQUIRED) against that prefix only, built with -Werror, run on a
#     generated grid and their output checked against what the grid must give (voxel centroids,
#     brute-force nearest neighbours);
#   - one file including every installed header, linked with cloudforge::viewer too;
#   - the installed CLI reads the example's output and serves the installed web bundle (and the
#     build-tree CLI still serves the build folder's).
# Builds the CLI first (a no-op after scripts/build.sh). Run by scripts/test.sh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${CLOUDFORGE_BUILD_DIR:-$root/build}
if [[ -z "${CLOUDFORGE_BUILD_DIR:-}" ]]; then
  "$root/scripts/build.sh" cloudforge_cli >/dev/null
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/cloudforge-install.XXXXXX")
server_pid=
cleanup() {
  if [[ -n "$server_pid" ]]; then kill "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "install: FAILED: $*" >&2
  exit 1
}
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || {
  cat "$work/install.log" >&2
  fail "cmake --install $build"
}
for f in include/cloudforge/core/point_cloud.hpp include/cloudforge/search/kdtree.hpp \
  bin/cloudforge share/cloudforge/web/index.html share/cloudforge/web/app.js \
  lib/cmake/cloudforge/cloudforgeConfig.cmake lib/cmake/cloudforge/cloudforgeConfigVersion.cmake \
  lib/cmake/cloudforge/cloudforgeTargets.cmake; do
  [[ -e "$prefix/$f" ]] || fail "$f was not installed"
done
headers=$(cd "$prefix/include" && find cloudforge -type f | sort)
expected=$(cd "$root/include" && find cloudforge -type f | sort)
[[ "$headers" == "$expected" ]] || fail "installed headers differ from include/: $(diff <(echo "$expected") <(echo "$headers") | head -5)"

# A consumer's configure + build, with nothing of the source or build tree on its paths.
consumer() {  # SOURCE_DIR BUILD_DIR
  cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror" >"$2.log" 2>&1 &&
    ninja -C "$2" >>"$2.log" 2>&1 || {
    cat "$2.log" >&2
    fail "building $1 against the installed package"
  }
}
consumer "$root/examples/read_filter_write" "$work/read_filter_write"
consumer "$root/examples/knn_query" "$work/knn_query"
mkdir -p "$work/headers"
cat >"$work/headers/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.25)
project(cloudforge_headers LANGUAGES CXX)
find_package(cloudforge 0.1 REQUIRED)
add_executable(headers main.cpp)
target_compile_features(headers PRIVATE cxx_std_20)
target_link_libraries(headers PRIVATE cloudforge::cloudforge cloudforge::viewer)
EOF
{
  for h in $headers; do echo "#include \"$h\""; done
  echo 'int main() { return cloudforge::viewer::is_loopback_host("localhost") ? 0 : 1; }'
} >"$work/headers/main.cpp"
consumer "$work/headers" "$work/headers-build"
"$work/headers-build/headers" || fail "the all-headers program (cloudforge::viewer) failed"

# A 10 x 10 x 10 grid, spacing 0.1 m, offset 0.05: 0.2 m voxels hold 8 points each (125 voxels,
# centroids at 0.1 + 0.2 i; no point on a voxel boundary).
grid=$work/grid.xyz
python3 - "$grid" <<'EOF'
import sys
with open(sys.argv[1], "w") as f:
    for i in range(10):
        for j in range(10):
            for k in range(10):
                f.write(f"{0.05 + 0.1 * i:.2f} {0.05 + 0.1 * j:.2f} {0.05 + 0.1 * k:.2f}\n")
EOF
"$work/read_filter_write/read_filter_write" "$grid" "$work/voxels.xyz" 0.2 >"$work/rfw.out" ||
  fail "read_filter_write: $(cat "$work/rfw.out")"
grep -q "read 1000 points, wrote 125 points" "$work/rfw.out" || fail "read_filter_write said: $(cat "$work/rfw.out")"
python3 - "$work/voxels.xyz" <<'EOF' || fail "read_filter_write wrote wrong centroids"
import sys
points = [tuple(map(float, line.split()[:3])) for line in open(sys.argv[1]) if not line.startswith("#")]
want = sorted((0.1 + 0.2 * i, 0.1 + 0.2 * j, 0.1 + 0.2 * k) for i in range(5) for j in range(5) for k in range(5))
got = sorted(points)
ok = len(got) == 125 and all(abs(a - b) < 1e-5 for p, q in zip(got, want) for a, b in zip(p, q))
if not ok:
    print(f"install: {len(got)} points, first {got[:3]}", file=sys.stderr)
sys.exit(0 if ok else 1)
EOF
"$work/knn_query/knn_query" "$grid" 7 0.3137 0.4219 0.5753 >"$work/knn.out" || fail "knn_query: $(cat "$work/knn.out")"
"$work/knn_query/knn_query" "$grid" 3 >"$work/knn_self.out" || fail "knn_query (self): $(cat "$work/knn_self.out")"
python3 - "$grid" "$work/knn.out" "$work/knn_self.out" <<'EOF' || fail "knn_query's neighbours differ from brute force"
import sys
points = [tuple(map(float, line.split())) for line in open(sys.argv[1])]
def rows(path):
    return [(int(r[0]), float(r[1])) for r in (line.split() for line in open(path))]
def brute(q, k):
    d = sorted((sum((a - b) ** 2 for a, b in zip(p, q)), i) for i, p in enumerate(points))
    return [(i, s ** 0.5) for s, i in d[:k]]
ok = True
for got, want in ((rows(sys.argv[2]), brute((0.3137, 0.4219, 0.5753), 7)), (rows(sys.argv[3]), brute(points[0], 3))):
    if [i for i, _ in got] != [i for i, _ in want] or any(abs(a[1] - b[1]) > 1e-5 for a, b in zip(got, want)):
        print(f"install: knn_query gave {got}, brute force {want}", file=sys.stderr)
        ok = False
sys.exit(0 if ok else 1)
EOF

# The installed CLI: reads what the example wrote, and serves the installed bundle (marked here,
# so a build-tree bundle served instead is told apart).
info=$("$prefix/bin/cloudforge" info "$work/voxels.xyz") || fail "installed cloudforge info"
grep -q "125" <<<"$info" || fail "installed cloudforge info says: $info"
echo "<!-- installed bundle -->" >>"$prefix/share/cloudforge/web/index.html"
page() {  # CLI: the viewer's index page, served by `CLI view`
  env -u CLOUDFORGE_WEB_DIR "$1" view "$work/voxels.xyz" --port 0 >"$work/view.out" 2>&1 &
  server_pid=$!
  local url=
  for _ in $(seq 100); do
    url=$(grep -o 'http://[^ ]*/' "$work/view.out" | head -1) && [[ -n "$url" ]] && break
    kill -0 "$server_pid" 2>/dev/null || break
    sleep 0.1
  done
  [[ -n "$url" ]] || fail "$1 view printed no URL: $(cat "$work/view.out")"
  curl -fsS "$url" || fail "GET $url from $1 view"
  kill -INT "$server_pid" && wait "$server_pid" || true
  server_pid=
}
page "$prefix/bin/cloudforge" >"$work/installed.html"
grep -q "installed bundle" "$work/installed.html" ||
  fail "the installed CLI does not serve the installed web bundle"
page "$build/cloudforge" >"$work/build.html"
grep -q "<html" "$work/build.html" || fail "the build-tree CLI serves no page"
if grep -q "installed bundle" "$work/build.html"; then
  fail "the build-tree CLI serves the installed bundle"
fi
echo "install: installed into a temporary prefix; both examples built against it and gave the expected output; the installed CLI serves its bundle" >&2
