#!/usr/bin/env bash
# Installs node-bebop (the independent client of flight.mjs) into tests/bebop/node_client/node_modules.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exec bash "$here/../../../scripts/npm-ci.sh" "$here" "node-bebop test"
