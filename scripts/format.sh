#!/usr/bin/env bash
# Formats every C++ source of the repository with .clang-format, or with --check lists the
# files whose formatting differs and exits 1 (nothing is changed).
#   scripts/format.sh            format in place
#   scripts/format.sh --check    report only
#   scripts/format.sh [--check] FILE...   only these files
# The version is pinned: another clang-format major version formats some constructs
# differently. CLANG_FORMAT overrides the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format-19}
if ! command -v "$clang_format" >/dev/null; then
  echo "format.sh: $clang_format not found (scripts/setup.sh installs it)" >&2
  exit 2
fi
check=0
if [ "${1:-}" = --check ]; then
  check=1
  shift
fi
if (($#)); then
  files=("$@")
else
  mapfile -t files < <(git ls-files -- '*.cpp' '*.h' '*.hpp' ':!:tests/browser/**')
fi
if ((check)); then
  differ=()
  for f in "${files[@]}"; do
    "$clang_format" --style=file "$f" | cmp -s - "$f" || differ+=("$f")
  done
  if ((${#differ[@]})); then
    printf 'format.sh: not formatted: %s\n' "${differ[@]}" >&2
    echo "format.sh: ${#differ[@]} of ${#files[@]} files differ (run scripts/format.sh)" >&2
    exit 1
  fi
  echo "format.sh: all ${#files[@]} files formatted"
else
  "$clang_format" --style=file -i "${files[@]}"
  echo "format.sh: formatted ${#files[@]} files"
fi
