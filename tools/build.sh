#!/usr/bin/env bash
# Configures and builds pkbarrier in build/ (Release, warnings as errors).
# The binary embeds the dashboard and Plotly.js (npm plotly.js-dist-min, pinned in
# package-lock.json): node_modules/ is installed with `npm ci` when it lacks it.
# Usage: tools/build.sh [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f node_modules/plotly.js-dist-min/plotly.min.js ] || [ ! -f node_modules/playwright-core/package.json ]; then
  command -v npm >/dev/null || { echo "build: npm not found, needed for node_modules/plotly.js-dist-min (tools/install_deps.sh installs it)" >&2; exit 1; }
  echo "build: npm ci (Plotly.js for the dashboard)"
  npm ci --no-audit --no-fund
fi
build_dir=${PKB_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DPKB_WARNINGS_AS_ERRORS=ON "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
