#!/usr/bin/env bash
# Installs what is missing, builds everything and runs every test.
# Usage: scripts/test.sh [default|ci|asan|tsan]   (ci: default with warnings as errors, what
# .ci/run builds, and the format and clang-tidy checks; tsan: the server, storage and Bebop suites)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-default}"
bash scripts/install-deps.sh
bash scripts/setup-models.sh
bash tests/web/setup.sh
bash tests/bebop/node_client/setup.sh
[ "$preset" != ci ] || bash scripts/format.sh --check
cmake --preset "$preset"
cmake --build --preset "$preset"
ctest --preset "$preset"
[ "$preset" != ci ] || bash scripts/check_tidy.sh "build/$preset"
