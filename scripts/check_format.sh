#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what clang-format 14 makes of it (.clang-format at
# the root). Other clang-format versions format some constructs differently, so only 14 is used
# ($CLANG_FORMAT overrides). On failure it prints the command that fixes the files.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tool=${CLANG_FORMAT:-}
if [[ -z "$tool" ]]; then
  for candidate in clang-format-14 clang-format; do
    if command -v "$candidate" >/dev/null && "$candidate" --version | grep -q 'version 14\.'; then
      tool=$candidate
      break
    fi
  done
fi
if [[ -z "$tool" ]]; then
  echo "format: clang-format 14 not found (scripts/setup.sh installs clang-format)" >&2
  exit 1
fi
patterns=('*.c' '*.cc' '*.cpp' '*.cxx' '*.h' '*.hh' '*.hpp' '*.hxx' '*.ipp' '*.inl')
count=$(git ls-files -- "${patterns[@]}" | wc -l)
if ! git ls-files -z -- "${patterns[@]}" | xargs -0 -P "$(nproc)" -n 50 "$tool" --dry-run --Werror; then
  echo "format: the files above are not clang-format clean; fix them with:" >&2
  echo "  git ls-files -z -- $(printf "'%s' " "${patterns[@]}")| xargs -0 $tool -i" >&2
  exit 1
fi
echo "format: $count C++ files clean ($tool)" >&2
