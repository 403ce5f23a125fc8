#!/usr/bin/env bash
# Installs what is missing, builds the semvtr binary and runs the operator server.
# Usage: scripts/start.sh [semvtr serve options...]   e.g. scripts/start.sh --port 8081
# Open the printed operator URL in a browser. Ctrl-C lands the drone and exits.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default --target semvtr
exec build/default/app/semvtr serve "$@"
