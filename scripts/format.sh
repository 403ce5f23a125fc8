#!/usr/bin/env bash
# clang-format (.clang-format) over every C++ file git tracks.
# Usage: scripts/format.sh --check   lists the files that differ from their formatted form, exit 1 if any
#        scripts/format.sh --fix     formats them in place
# CI (scripts/test.sh ci) runs --check.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"
case "$mode" in
  --check | --fix) ;;
  *) echo "usage: scripts/format.sh --check|--fix" >&2; exit 2 ;;
esac
if ! command -v clang-format >/dev/null; then
  echo "format: clang-format is missing (scripts/install-deps.sh installs it)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h')
if [ "$mode" = --fix ]; then
  printf '%s\0' "${files[@]}" | xargs -0 -n 50 clang-format -i
  echo "format: formatted ${#files[@]} files"
  exit 0
fi
# --dry-run warns "FILE:LINE:COL: warning: code should be clang-formatted" for each change.
mapfile -t differ < <(printf '%s\0' "${files[@]}" | xargs -0 -n 50 clang-format --dry-run 2>&1 |
  sed -n 's/^\(.*\):[0-9][0-9]*:[0-9][0-9]*: warning: code should be clang-formatted.*/\1/p' | sort -u)
if [ ${#differ[@]} -gt 0 ]; then
  echo "format: ${#differ[@]} of ${#files[@]} files are not formatted (scripts/format.sh --fix formats them):"
  printf '  %s\n' "${differ[@]}"
  exit 1
fi
echo "format: all ${#files[@]} files are formatted"
