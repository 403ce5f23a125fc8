#!/usr/bin/env bash
# Installs the browser tests' npm packages (playwright-core, jpeg-js) from package-lock.json
# into tests/web/node_modules; skips when they are already there (idempotent).
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v npm >/dev/null; then
  echo "web tests: npm is missing (scripts/install-deps.sh installs it); skipping"
  exit 0
fi
if [ -f node_modules/.package-lock.json ] && cmp -s package-lock.json node_modules/.semvtr-lock; then
  echo "web tests: npm packages are installed"
  exit 0
fi
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json node_modules/.semvtr-lock
