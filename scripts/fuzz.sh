#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan) and runs each harness for SECONDS
# (default 600) on its corpus fuzz/corpus/<harness>/, which is only read: what libFuzzer finds
# goes to a scratch folder, as do crash files. Prints executions per harness; exits 1 when a
# harness found a crash, a leak, a timeout or an out-of-memory (docs/reliability.md).
# Usage: scripts/fuzz.sh [SECONDS] [HARNESS...]
#   FUZZ_OUT=dir         scratch folder (default build/fuzz/runs/<date-time>)
#   FUZZ_KEEP_GOING=1    go on past findings (libFuzzer's fork mode), e.g. past a known bug
#   FUZZ_BUILD_JOBS=n    parallel compile jobs (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
shift $(( $# > 0 ? 1 : 0 ))
all=(bebop_frame bebop_event bebop_handshake rtp_h264 keyframe_codec route_file manifest_json
     world_json http_api ws_message)
harnesses=("${@:-${all[@]}}")
out="${FUZZ_OUT:-build/fuzz/runs/$(date +%Y%m%d-%H%M%S)}"

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "${FUZZ_BUILD_JOBS:-2}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
command -v llvm-symbolizer >/dev/null && export ASAN_SYMBOLIZER_PATH="$(command -v llvm-symbolizer)"
mode=()
[ "${FUZZ_KEEP_GOING:-0}" = 1 ] && mode=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)

failed=0
summary=()
for h in "${harnesses[@]}"; do
  dir="$out/$h"
  mkdir -p "$dir/corpus" "$dir/findings"
  dict=()
  [ -f "fuzz/dict/$h.dict" ] && dict=(-dict="fuzz/dict/$h.dict")
  echo "fuzz: $h for ${seconds} s (log: $dir/log)"
  start=$(date +%s)
  rc=0
  "build/fuzz/fuzz/fuzz_$h" "${mode[@]}" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$dir/findings/" "$dir/corpus" "fuzz/corpus/$h" \
    >"$dir/log" 2>&1 || rc=$?
  took=$(( $(date +%s) - start ))
  # libFuzzer's final stats count the executions; in fork mode, its last "#123: cov: ..." line.
  execs=$(grep -oE 'number_of_executed_units: *[0-9]+' "$dir/log" | tail -1 | grep -oE '[0-9]+$' ||
          grep -oE '#[0-9]+: cov:' "$dir/log" | tail -1 | tr -dc '0-9' || true)
  findings=$(find "$dir/findings" -type f | wc -l)
  if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ]; then
    failed=1
    grep -m3 -E 'ERROR: |runtime error|fuzz invariant|terminate called|what\(\)' "$dir/log" | sed 's/^/  /' || true
  fi
  summary+=("$(printf '%-16s %12s execs %6s s %8s exec/s  findings: %s' "$h" "${execs:-0}" "$took" \
    "$(( ${execs:-0} / (took > 0 ? took : 1) ))" "$findings")")
done
echo
echo "fuzz: results in $out"
printf '%s\n' "${summary[@]}"
exit "$failed"
