#!/usr/bin/env bash
# Installs a test's npm packages from its package-lock.json into DIR/node_modules; skips when
# they are already there (idempotent). Usage: scripts/npm-ci.sh DIR NAME   (NAME for messages)
set -euo pipefail
dir="${1:?usage: scripts/npm-ci.sh DIR NAME}"
name="${2:-$dir}"
cd "$dir"
if ! command -v npm >/dev/null; then
  echo "$name: npm is missing (scripts/install-deps.sh installs it); skipping"
  exit 0
fi
if [ -f node_modules/.package-lock.json ] && cmp -s package-lock.json node_modules/.semvtr-lock; then
  echo "$name: npm packages are installed"
  exit 0
fi
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json node_modules/.semvtr-lock
