#!/usr/bin/env bash
# Runs the paper's experiments in the simulator with both profiles and prints one summary line
# each. Usage: scripts/experiments.sh OUT_DIR [SEMVTR_BINARY]   (needs ../shared/worlds)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:?usage: scripts/experiments.sh OUT_DIR [SEMVTR_BINARY]}"
bin="${2:-build/default/app/semvtr}"
w=../shared/worlds
run() {  # name teach repeat trials profile
  "$bin" experiment --teach "$w/$2.json" --repeat "$w/$3.json" --trials "$4" --jobs 2 \
    --profile "$5" --seed 1 --out "$out/$1-$5" > /dev/null 2> "$out/$1-$5.log"
  python3 - "$out/$1-$5/results.json" "$1" "$5" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); s = r["summary"]
print(f"{sys.argv[2]:<12} {sys.argv[3]:<8} {s['successes']:>3}/{s['trials']:<3} "
      f"err {s['median_endpoint_error_m']:.2f} m  time {s['mean_completion_time_s']:.1f} s  "
      f"reloc {s['mean_relocalized_after_s']:.1f} s  wall {s['wall_s']:.1f} s  {s['outcomes']}")
PY
}
mkdir -p "$out"
for p in default paper; do
  run exp1 sfu-arena sfu-arena 100 "$p"
  run spotlights sfu-arena sfu-arena-spotlights 50 "$p"
  run moved sfu-arena sfu-arena-moved 50 "$p"
  run loop office-loop office-loop 50 "$p"
done
