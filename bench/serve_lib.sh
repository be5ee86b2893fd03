# Shared by bench/http_bench.sh and bench/load_test.sh (sourced, not run): start
# `pkbarrier serve` on a free 127.0.0.1 port and wait until it is ready.
#   pkb_start_server NAME BIN LOG [serve flags...]
# sets $port and $pid, installs an EXIT trap that stops the server (SIGTERM) unless the
# caller already did, and exits 1 (with the server's log) if it never becomes ready.

pkb_start_server() {
  local name=$1 bin=$2 log=$3
  shift 3
  port=""
  local p
  for _ in $(seq 50); do
    # Below the kernel's ephemeral range (32768-60999 by default): a port there may be a
    # client connection's, which ss -l does not show and bind refuses.
    p=$((20000 + RANDOM % 12000))
    if ! ss -Hltn "sport = :$p" | grep -q .; then port=$p; break; fi
  done
  [ -n "$port" ] || { echo "$name: no free port found" >&2; exit 2; }
  "$bin" serve --host 127.0.0.1 --port "$port" "$@" 2>"$log" &
  pid=$!
  trap 'if kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid"; wait "$pid" || true; fi; pkb_cleanup_extra' EXIT
  for _ in $(seq 100); do
    curl -sf "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && return 0
    kill -0 "$pid" 2>/dev/null || { echo "$name: server exited:" >&2; cat "$log" >&2; exit 1; }
    sleep 0.1
  done
  echo "$name: server not ready" >&2
  exit 1
}

# Callers override this to remove their temporary files on exit.
pkb_cleanup_extra() { :; }
