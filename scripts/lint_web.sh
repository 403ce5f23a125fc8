#!/usr/bin/env bash
# eslint over the console (web/js) and the browser tests' scripts (tests/web), by
# eslint.config.mjs. eslint is a package of tests/web (tests/web/setup.sh installs it); exit 77
# (ctest: skipped) when it is not installed. Usage: scripts/lint_web.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
eslint=tests/web/node_modules/eslint/bin/eslint.js
if [ ! -f "$eslint" ]; then
  echo "lint_web: eslint is not installed (bash tests/web/setup.sh installs it); skipping"
  exit 77
fi
exec node "$eslint" --max-warnings 0 "$@" web/js tests/web
