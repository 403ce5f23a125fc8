#!/usr/bin/env bash
# Installs the browser tests' npm packages (playwright-core, jpeg-js; eslint, @eslint/js and globals
# for scripts/lint_web.sh) into tests/web/node_modules.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exec bash "$here/../../scripts/npm-ci.sh" "$here" "web tests"
