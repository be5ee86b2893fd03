#!/usr/bin/env bash
# The example design study (docs/DESIGN_STUDY.md): the chapter V game swept over the pursuer's
# load limit, P_K and the evader's load limit (thesis ch. VII's 2.5 g evader) as batches of
# `pkbarrier serve` (in memory, on a free loopback port, stopped at the end), the summaries
# saved in docs/data/design_study_*.{json,csv}, the figures drawn by the dashboard's study
# view (headless Chromium) into docs/figures/design_study_*.png, and one independent check
# against `pkbarrier analyze` (docs/data/design_study_check.json).
# A few minutes on a 2-core machine. Usage: bash examples/design_study.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[ -x "$build/server/pkbarrier" ] || PKB_BUILD_DIR="$build" bash tools/build.sh
[ -f node_modules/playwright-core/package.json ] || npm ci --no-audit --no-fund
PKB_BIN="$build/server/pkbarrier" exec node examples/design_study.mjs
