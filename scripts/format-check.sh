#!/usr/bin/env bash
# clang-format over every C and C++ source git tracks (the style in .clang-format): lists
# each file whose formatting differs and fails if any does. Nothing is rewritten; to fix a
# file, run clang-format -i on it. Usage: scripts/format-check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
FMT=${CLANG_FORMAT:-clang-format}
command -v "$FMT" >/dev/null || { echo "format-check: $FMT not found (apt-get install clang-format)"; exit 1; }
mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
((${#files[@]})) || { echo "format-check: no source found (not a git checkout?)"; exit 1; }
bad=()
for f in "${files[@]}"; do
  "$FMT" --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  printf 'format-check: not clang-formatted: %s\n' "${bad[@]}"
  exit 1
fi
echo "format-check: ${#files[@]} files, all clang-formatted"
