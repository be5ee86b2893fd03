#!/usr/bin/env bash
# Configures and builds pkbarrier in build/ (Release, warnings as errors).
# Usage: tools/build.sh [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${PKB_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DPKB_WARNINGS_AS_ERRORS=ON "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
