# Shared by bench/http_bench.sh and bench/load_test.sh (sourced, not run): start
# `pkbarrier serve` on a free 127.0.0.1 port and wait until it is ready.
#   pkb_start_server NAME BIN LOG [serve flags...]
# sets $port and $pid, installs an EXIT trap that stops the server (SIGTERM) unless the
# caller already did, and exits 1 (with the server's log) if it never becomes ready.
# A binary that has a durable store (--data-dir) gets a fresh temporary one unless the flags
# name it (so no run reads an earlier run's operations); an older binary runs as it is.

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
  local data=()
  pkb_data_dir=""
  if [[ " $* " != *" --data-dir "* ]] && "$bin" serve --help 2>/dev/null | grep -q -- "--data-dir"; then
    pkb_data_dir=$(mktemp -d)
    data=(--data-dir "$pkb_data_dir")
  fi
  "$bin" serve --host 127.0.0.1 --port "$port" "${data[@]}" "$@" 2>"$log" &
  pid=$!
  trap 'if kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid"; wait "$pid" || true; fi; [ -z "$pkb_data_dir" ] || rm -rf "$pkb_data_dir"; pkb_cleanup_extra' EXIT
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
