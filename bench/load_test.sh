#!/usr/bin/env bash
# Load test of `pkbarrier serve` (issue 3), figures in bench/RESULTS.md: starts a server on
# 127.0.0.1 with a small queue (--queue-capacity 16, 2 workers, otherwise the defaults),
# runs build/bench/load_test (64 clients submitting mixed analyses for 60 s, then every
# accepted operation followed to done), stops the server with SIGTERM and checks it exits 0.
# Builds nothing (tools/build.sh builds both programs). Exit status: load_test's, or 1 when
# the server did not exit 0.
# Environment: PKB_BIN, LOAD_TEST (the programs), CLIENTS (64), DURATION_S (60), QUEUE (16),
# DATA_DIR (unset: a fresh temporary data directory, the durable default; set and empty:
# --data-dir '', everything in memory; otherwise that directory).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${PKB_BIN:-build/server/pkbarrier}
LOAD_TEST=${LOAD_TEST:-build/bench/load_test}
CLIENTS=${CLIENTS:-64}
DURATION_S=${DURATION_S:-60}
QUEUE=${QUEUE:-16}
for f in "$BIN" "$LOAD_TEST"; do
  [ -x "$f" ] || { echo "load_test.sh: $f not built (tools/build.sh)" >&2; exit 2; }
done
log=$(mktemp)
# shellcheck source=bench/serve_lib.sh
source bench/serve_lib.sh
pkb_cleanup_extra() { rm -f "$log"; }
data=()
if [ -n "${DATA_DIR+x}" ]; then data=(--data-dir "$DATA_DIR"); fi
pkb_start_server load_test.sh "$BIN" "$log" --workers 2 --queue-capacity "$QUEUE" "${data[@]}"
echo "load_test.sh: server pid $pid on 127.0.0.1:$port (workers 2, queue capacity $QUEUE)"
set +e
"$LOAD_TEST" --port "$port" --clients "$CLIENTS" --duration-s "$DURATION_S"
rc=$?
echo
echo "server metrics:"
curl -sf "http://127.0.0.1:$port/metrics" | grep -E '^(pkbarrier_cache_(hits|misses)_total|pkbarrier_operation_duration_seconds_(count|sum)|pkbarrier_queue_wait_seconds_(count|sum)|pkbarrier_http_requests_total\{.*route="/v1/analyses")'
echo "server peak RSS: $(awk '/^VmHWM/ {print $2, $3}' "/proc/$pid/status")"
kill -TERM "$pid"
wait "$pid"
server_rc=$?
set -e
echo "server exit code after SIGTERM: $server_rc"
[ "$server_rc" = 0 ] || rc=1
exit "$rc"
