#!/usr/bin/env bash
# clang-tidy (.clang-tidy: the names the code follows, a few checks for likely bugs) over the
# project's sources, with the compile commands of a configured build folder.
# Usage: scripts/check_tidy.sh [--all] [BUILD_DIR]   (BUILD_DIR default: build/default)
#   By default the sources CI checks: core, storage and datafiles (src/), the pure part whose
#   headers everything includes (headers are checked where a checked source includes them).
#   --all: every source of the project, tests and all (docs/developing.md: how long each takes).
# JOBS (default 2) clang-tidy processes at a time. Exit 1 on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
dirs='core/src|storage/src|datafiles/src'
if [ "${1:-}" = --all ]; then
  dirs='app|bench|core|datafiles|detector|drone|fuzz|server|storage|tests'
  shift
fi
build="${1:-build/default}"
if ! command -v run-clang-tidy >/dev/null || ! command -v clang-tidy >/dev/null; then
  echo "check_tidy: clang-tidy is missing (scripts/install-deps.sh installs it)" >&2
  exit 2
fi
if [ ! -f "$build/compile_commands.json" ]; then
  echo "check_tidy: $build/compile_commands.json is missing (configure first: cmake --preset default)" >&2
  exit 2
fi
# Findings in the project's own headers count; not in the build folder's or the system's.
headers="^$root/(app|bench|core|datafiles|detector|drone|fuzz|server|storage|tests)/"
start=$(date +%s)
status=0
run-clang-tidy -quiet -p "$build" -j "${JOBS:-2}" -header-filter="$headers" "^$root/($dirs)/" \
  > "$build/clang-tidy.log" 2>&1 || status=$?
# Each file's invocation line, then its findings (in colour: run-clang-tidy asks for it); print
# the findings only.
sed -i 's/\x1b\[[0-9;]*m//g' "$build/clang-tidy.log"
grep -v -e '^clang-tidy' -e 'warnings generated\.$' -e '^Suppressed [0-9]* warnings' \
  -e '^Use -header-filter=' -e '^$' "$build/clang-tidy.log" || true
echo "check_tidy: $(grep -c '^clang-tidy' "$build/clang-tidy.log") files in $(($(date +%s) - start)) s" \
  "($([ $status -eq 0 ] && echo clean || echo findings above), log: $build/clang-tidy.log)"
exit $status
