#!/usr/bin/env bash
# Installs node-bebop (the independent client of tests/bebop/node_client/flight.mjs) from
# package-lock.json into tests/bebop/node_client/node_modules; skips when it is already there.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v npm >/dev/null; then
  echo "node-bebop test: npm is missing (scripts/install-deps.sh installs it); skipping"
  exit 0
fi
if [ -f node_modules/.package-lock.json ] && cmp -s package-lock.json node_modules/.semvtr-lock; then
  echo "node-bebop test: npm packages are installed"
  exit 0
fi
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json node_modules/.semvtr-lock
