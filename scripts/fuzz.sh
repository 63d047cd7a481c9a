#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and fuzzes each parser (the file formats, the
# pipeline front end, the HTTP server, the LOD cache) for SECONDS (default 60). A crash input is
# copied into tests/fixtures/fuzz_regressions/<name>/, where the test suite replays it, and the
# script fails.
# CLOUDFORGE_FUZZ_TARGETS="image pcd" builds and runs only those targets.
set -euo pipefail
seconds=${1:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-fuzz"
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link"
# -O1 with line tables only: what ASan recommends, and the whole library (for the HTTP and
# pipeline targets) compiles in about half the time of -O2 -g.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS_FUZZ="-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$sanitize" \
  -DCLOUDFORGE_BUILD_FUZZ=ON -DCLOUDFORGE_BUILD_TESTS=OFF -DCLOUDFORGE_BUILD_BENCH=OFF >/dev/null
targets=(${CLOUDFORGE_FUZZ_TARGETS:-pcd ply obj xyz poses gltf image calibration pipeline http lod_cache colmap_text})
ninja -C "$build" "${targets[@]/#/fuzz_}" make_image_seeds make_lod_cache_seeds >/dev/null
# Seed files come from the regular build's CLI (built here if the tests have not built it).
[[ -x "$root/build/cloudforge" ]] || "$root/scripts/build.sh" cloudforge >/dev/null
cf="$root/build/cloudforge"

# Seed corpora: small files of every encoding from our own writers, plus the regressions.
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{pcd,ply,obj,xyz,poses,gltf,image,calibration,pipeline,http,lod_cache,colmap_text}
"$cf" -q sample "$seeds/scan" --scans 1 --width 6 --height 4 >/dev/null
for enc in ascii binary compressed; do
  "$cf" -q convert "$seeds/scan/scan_00.pcd" "$seeds/pcd/$enc.pcd" --$enc
done
for enc in ascii binary big-endian; do
  "$cf" -q convert "$seeds/scan/scan_00.pcd" "$seeds/ply/$enc.ply" --$enc
done
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf -1 -2 -3 1\n' \
  >"$seeds/obj/quad.obj"
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n6 0 1 2 -1 1 3\n' \
  >"$seeds/ply/strips.ply"
"$cf" -q convert "$seeds/scan/scan_00.pcd" "$seeds/xyz/scan.xyz"
# glTF: a cloud in both encodings, a textured-looking mesh from the fixtures, if any.
"$cf" -q convert "$seeds/scan/scan_00.pcd" "$seeds/gltf/scan.glb"
"$cf" -q convert "$seeds/scan/scan_00.pcd" "$seeds/gltf/scan.gltf"
"$cf" -q convert "$seeds/obj/quad.obj" "$seeds/gltf/quad.glb"
cp "$root"/tests/fixtures/gltf_seeds/* "$seeds/gltf/" 2>/dev/null || true
printf 'X,Y,Z,R,G,B\n1,2,3,4,5,6\n' >"$seeds/xyz/header.csv"
# Poses: both forms, with a header, a comment and a blank line.
printf '{"frame": "scan_to_world", "poses": [{"scan": "a.pcd", "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}]}\n' \
  >"$seeds/poses/poses.json"
printf '# poses\nscan a.pcd\n1 0 0 0.5\n0 1 0 0\n0 0 1 0\n0 0 0 1\n\n0 -1 0 0\n1 0 0 0\n0 0 1 2\n0 0 0 1\n' \
  >"$seeds/poses/poses.txt"
# Images: every format, type and layout our encoders write.
"$build/fuzz/make_image_seeds" "$seeds/image"
# Calibration files: PCL's intrinsics XML and Open3D's camera JSON.
printf '<?xml version="1.0"?>\n<rgb>\n<focal_length_x>525</focal_length_x><focal_length_y>525</focal_length_y>\n<principal_point_x>320</principal_point_x><principal_point_y>240</principal_point_y>\n</rgb>\n<depth><focal_length_x>525</focal_length_x><focal_length_y>525</focal_length_y><principal_point_x>320</principal_point_x><principal_point_y>240</principal_point_y><z_multiplication_factor>0.001</z_multiplication_factor></depth>\n' \
  >"$seeds/calibration/intrinsics.xml"
printf '{"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}' \
  >"$seeds/calibration/open3d.json"
# Pipelines: the examples, and a few malformed ones (a --set / --var section after "#set").
cp "$root"/pipelines/*.json "$seeds/pipeline/"
printf '["a.pcd", {"type": "filters.delay", "seconds": 1e400}, "b.ply"]' >"$seeds/pipeline/overflow.json"
printf '[{"type": "filters.merge", "tag": "m", "inputs": ["m", 3]}, {"tag": {"x": [[]]}}' >"$seeds/pipeline/broken.json"
printf '["${in}", {"type": "filters.crop_prism", "polygon": [[0,0,0],[1,0,0],[0,1,0]]}, "o.ply"]\n#set\nfilters.crop_prism.height_max=[1,2\n#var\nin=a.obj\n' \
  >"$seeds/pipeline/overrides.json"
# HTTP: one request per route family, with ranges, a body, keep-alive and a chunked upload.
host='Host: 127.0.0.1\r\n'
printf "GET /api/layers/0/triangles.bin HTTP/1.1\r\n${host}Range: bytes=0-65535\r\n\r\n" >"$seeds/http/range"
printf "GET /api/layers/1/lod/0.bin HTTP/1.1\r\n${host}Range: bytes=-4\r\n\r\nGET /api/layers/1/lod.json HTTP/1.1\r\n${host}\r\n" >"$seeds/http/keepalive"
printf "GET /api/layers/0/points.bin HTTP/1.1\r\n${host}Range: bytes=1-2,5-\r\n\r\n" >"$seeds/http/multirange"
printf "POST /api/open?path=tri.obj HTTP/1.1\r\n${host}Content-Length: 2\r\n\r\n{}" >"$seeds/http/open"
printf "POST /api/open?path=sub/scan.xyz HTTP/1.1\r\n${host}Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n" >"$seeds/http/chunked"
printf "GET /api/files?path=sub HTTP/1.1\r\n${host}\r\nGET /api/events HTTP/1.1\r\n${host}\r\n" >"$seeds/http/files"
printf "GET /../app.js?x=%%2e%%2e HTTP/1.0\r\n\r\n" >"$seeds/http/traversal"
# The editor: validate a pipeline, save one (the harness puts the real token for @TOKEN@).
p='{"pipeline":[{"type":"readers.xyz","filename":"sub/scan.xyz"},{"type":"filters.voxel","voxel_size":0.5},"out.ply"]}'
printf "POST /api/validate HTTP/1.1\r\n${host}Content-Length: ${#p}\r\n\r\n%s" "$p" >"$seeds/http/validate"
printf "POST /api/pipeline?path=sub/p.json HTTP/1.1\r\n${host}X-Cloudforge-Token: @TOKEN@\r\nContent-Length: ${#p}\r\n\r\n%s" "$p" >"$seeds/http/save"
printf "GET /api/pipeline?path=sub/p.json HTTP/1.1\r\n${host}\r\nGET /api/stages HTTP/1.1\r\n${host}\r\n" >"$seeds/http/open_pipeline"
# LOD caches: small valid ones from the library's own writer (tests write them beside clouds).
"$build/fuzz/make_lod_cache_seeds" "$seeds/lod_cache"
# A COLMAP text model: cameras.txt, NUL, images.txt, NUL, points3D.txt (fuzz/colmap_text_fuzz_input.hpp).
printf '1 PINHOLE 100 80 50 50 50 40\n\000# images\n1 1 0 0 0 0 0 0 1 a.jpg\n10 10 1 20 20 -1\n2 1 0 0 0 1 0 0 1 b.jpg\n30 30 1\n\000# points\n1 0 0 5 10 20 30 0.5 1 0 2 0\n' \
  >"$seeds/colmap_text/model"
status=0
for name in "${targets[@]}"; do
  regress="$root/tests/fixtures/fuzz_regressions/$name"
  [[ -d "$regress" ]] && cp "$regress"/* "$seeds/$name/" 2>/dev/null || true
  corpus="$build/corpus-$name"
  mkdir -p "$corpus"
  artifacts="$build/artifacts-$name/"
  rm -rf "$artifacts" && mkdir -p "$artifacts"
  echo "fuzz: $name for ${seconds}s" >&2
  if ! "$build/fuzz/fuzz_$name" "$corpus" "$seeds/$name" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=10 -max_len=65536 -artifact_prefix="$artifacts" \
      -print_final_stats=1 2>"$build/fuzz-$name.log"; then
    status=1
    mkdir -p "$regress"
    cp "$artifacts"* "$regress/" 2>/dev/null || true
    echo "fuzz: $name found a failure; input kept in $regress" >&2
    grep -E "ERROR|SUMMARY" "$build/fuzz-$name.log" | head -5 >&2
  fi
  grep -E "stat::number_of_executed_units|cov:" "$build/fuzz-$name.log" | tail -2 >&2 || true
done
exit $status
