#!/usr/bin/env bash
# The README's test command (and what CI runs): installs what is missing, builds with
# warnings as errors, runs every test but the benchmarks, then the dashboard's end-to-end
# test in headless Chromium (tests/e2e, screenshots in build/test-artifacts/e2e), then builds the unit tests
# again under AddressSanitizer + UndefinedBehaviorSanitizer and runs them, lints the
# OpenAPI document (Redocly CLI) and fuzzes request parsing for PKB_FUZZ_SECONDS
# (default 60) with libFuzzer + ASan/UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
echo "== build (Release, -Werror)"
PKB_BUILD_DIR=build bash tools/build.sh
echo "== tests"
ctest --test-dir build -LE Benchmark --output-on-failure -j"$(nproc)" --timeout 600
echo "== dashboard end-to-end (headless chromium)"
PKB_BIN=build/server/pkbarrier PKB_E2E_ARTIFACTS=build/test-artifacts/e2e timeout 1200 node --test tests/e2e/
if [ "${PKB_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== tests under ASan + UBSan"
  PKB_BUILD_DIR=build-asan bash tools/build.sh -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPKB_SANITIZE=ON -DPKB_BUILD_BENCH=OFF
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan -LE Benchmark --output-on-failure -j"$(nproc)" --timeout 900
fi
echo "== OpenAPI lint"
bash tools/lint_openapi.sh
echo "== fuzz (${PKB_FUZZ_SECONDS:-60} s)"
bash tools/fuzz.sh
