#!/usr/bin/env bash
# Installs every Debian package the build, the tests, the CI checks and the main job need (npm
# packages come from web/package-lock.json, installed by the build). Idempotent; run as
# root or with sudo on Debian 12. `scripts/setup.sh --bench` also installs the peers the
# side-by-side benchmarks compare against (PCL, Open3D: several hundred MB).
set -euo pipefail
packages=(cmake ninja-build g++ ccache pkg-config
  libeigen3-dev libnanoflann-dev liblzf-dev libceres-dev libcli11-dev nlohmann-json3-dev libtbb-dev
  libqhull-dev libtinygltf-dev libpng-dev libtiff-dev libjpeg62-turbo-dev libopenexr-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-features2d-dev libopencv-calib3d-dev libexiv2-dev libmetis-dev
  libgtest-dev libbenchmark-dev clang libclang-rt-14-dev util-linux
  libcpp-httplib-dev nodejs chromium
  clang-format python3 curl)  # the checks: scripts/check_format.sh, check_layering.py, check_install.sh
# npm: Debian's package, unless a node installation that bundles npm (NodeSource) provides it;
# the two conflict, so only ask for it when there is no npm at all.
if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libpcl-dev pcl-tools python3-open3d hyperfine colmap)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
sudo=()
if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
