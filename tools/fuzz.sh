#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang++-14 (-fsanitize=fuzzer, ASan,
# UBSan) in build-fuzz/ and runs request_fuzzer for PKB_FUZZ_SECONDS (default 60) seconds
# over the seeds in tests/fuzz/corpus. Any crash, sanitizer report, leak, uncaught
# exception, timeout (> 10 s for one input) or out-of-memory fails the script; the
# reproducer is left in build-fuzz/artifacts/ (rerun: build-fuzz/request_fuzzer <file>).
# New inputs go to build-fuzz/corpus (kept between runs), never into the checked-in seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${PKB_FUZZ_SECONDS:-60}
build_dir=${PKB_FUZZ_BUILD_DIR:-build-fuzz}
cxx=${PKB_FUZZ_CXX:-clang++-14}
case "$seconds" in
  ''|*[!0-9]*) echo "fuzz: PKB_FUZZ_SECONDS must be a whole number of seconds" >&2; exit 1 ;;
esac
if [ "$seconds" -eq 0 ]; then  # libFuzzer would read 0 as "no limit"
  echo "fuzz: skipped (PKB_FUZZ_SECONDS=0)"
  exit 0
fi
command -v "$cxx" >/dev/null || { echo "fuzz: $cxx not found (tools/install_deps.sh installs clang-14)" >&2; exit 1; }

cmake -S tests/fuzz -B "$build_dir" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" -j"$(nproc)" --target request_fuzzer

mkdir -p "$build_dir/corpus" "$build_dir/artifacts"
rm -f "$build_dir"/artifacts/*
echo "fuzz: request_fuzzer for ${seconds} s"
# The first corpus directory receives new inputs; the seeds are only read.
log="$build_dir/request_fuzzer.log"
set +e
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build_dir/request_fuzzer" "$build_dir/corpus" tests/fuzz/corpus \
    -dict=tests/fuzz/request.dict -max_len=65536 -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix="$build_dir/artifacts/" -print_final_stats=1 >"$log" 2>&1
status=$?
set -e
# The summary: start and end lines, final stats, and any report.
grep -E "^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::|ERROR|SUMMARY|request_fuzzer:|Test unit written" "$log" || true
if [ "$status" -ne 0 ] || compgen -G "$build_dir/artifacts/*" >/dev/null; then
  echo "fuzz: request_fuzzer FAILED (exit $status); log: $build_dir/request_fuzzer.log, reproducers:" >&2
  ls -l "$build_dir/artifacts" >&2
  exit 1
fi
echo "fuzz: no crash in ${seconds} s"
