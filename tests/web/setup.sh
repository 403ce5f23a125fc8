#!/usr/bin/env bash
# Installs the browser tests' npm packages (playwright-core, jpeg-js) into tests/web/node_modules.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exec bash "$here/../../scripts/npm-ci.sh" "$here" "web tests"
