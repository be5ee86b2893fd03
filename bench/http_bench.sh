#!/usr/bin/env bash
# HTTP benchmarks of `pkbarrier serve` (issue 3), figures in bench/RESULTS.md.
#   (a) a cached ~10 KB result, GET /v1/results/{hash}: wrk -t2 -c32 -d15s --latency
#       (keep-alive); targets >= 3,000 requests/s and p99 <= 10 ms;
#   (b) a cold `dispersal` analysis through HTTP, POST /v1/analyses with Prefer: wait=30,
#       RUNS distinct requests (the pursuer speed varies so the cache never hits); target
#       p50 <= 100 ms;
#   (c) SIGTERM; the server must exit 0.
# Builds nothing: expects build/server/pkbarrier (tools/build.sh) and wrk, curl on PATH
# (tools/install_deps.sh). Only 127.0.0.1 traffic. Exit status 0 when every run worked
# (whether the targets are met is printed, not enforced: the machines are shared).
# Environment: PKB_BIN (the executable), RUNS (default 25), WRK_DURATION (default 15s),
# HTTP_THREADS (default 64: each keep-alive connection holds one HTTP thread, so the
# pool must exceed wrk's 32 connections; the service's default is 16).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${PKB_BIN:-build/server/pkbarrier}
RUNS=${RUNS:-25}
WRK_DURATION=${WRK_DURATION:-15s}
HTTP_THREADS=${HTTP_THREADS:-64}
for tool in wrk curl; do
  command -v "$tool" >/dev/null || { echo "http_bench: $tool is missing (tools/install_deps.sh)" >&2; exit 2; }
done
[ -x "$BIN" ] || { echo "http_bench: $BIN not built (tools/build.sh)" >&2; exit 2; }

work=$(mktemp -d)
log="$work/server.log"
# shellcheck source=bench/serve_lib.sh
source bench/serve_lib.sh
pkb_cleanup_extra() { rm -rf "$work"; }
pkb_start_server http_bench "$BIN" "$log" --workers 2 --http-threads "$HTTP_THREADS"
base="http://127.0.0.1:$port"
echo "http_bench: server pid $pid on $base (workers 2, http threads $HTTP_THREADS)"

# (a) the cached result: end points of six ν values, ~8.6 KB of result JSON.
game='"game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}}'
request="{\"kind\":\"endpoints\",$game,\"nu\":[-0.4,-0.3,-0.2,-0.15,-0.1,-0.05]}"
code=$(curl -s -o "$work/prime.json" -D "$work/prime.headers" -w '%{http_code}' -H 'Content-Type: application/json' \
  -H 'Prefer: wait=30' --data "$request" "$base/v1/analyses")
[ "$code" = 200 ] || { echo "http_bench: priming answered $code" >&2; exit 1; }
hash=$(sed -n 's/^[Ee][Tt][Aa][Gg]: *"\([0-9a-f]*\)".*/\1/p' "$work/prime.headers")
size=$(curl -sf "$base/v1/results/$hash" | wc -c)
echo "http_bench: (a) GET /v1/results/$hash ($size bytes)"
wrk -t2 -c32 -d"$WRK_DURATION" --latency "$base/v1/results/$hash" | tee "$work/wrk.txt"
rps=$(awk '/^Requests\/sec:/ {print $2}' "$work/wrk.txt")
# wrk prints latencies as 812.00us / 1.23ms / 1.05s: to milliseconds.
to_ms() { awk -v v="$1" 'BEGIN { n = v + 0; if (v ~ /us$/) n /= 1000; else if (v ~ /ms$/) n += 0; else if (v ~ /s$/) n *= 1000; printf "%.2f", n }'; }
p50a=$(to_ms "$(awk '$1 == "50%" {print $2}' "$work/wrk.txt")")
p99a=$(to_ms "$(awk '$1 == "99%" {print $2}' "$work/wrk.txt")")
errors=$(awk '/Socket errors|Non-2xx/ {print}' "$work/wrk.txt")

# (b) cold dispersal analyses, each request distinct (and never seen by this server).
echo "http_bench: (b) $RUNS cold dispersal analyses, Prefer: wait=30"
: >"$work/cold.txt"
for i in $(seq "$RUNS"); do
  speed=$(awk -v i="$i" 'BEGIN { printf "%.3f", 850 + 0.137 * i }')
  body="{\"kind\":\"dispersal\",\"game\":{\"pursuer\":{\"speed_ft_s\":$speed},\"evader\":{\"speed_ft_s\":780}}}"
  out=$(curl -s -o /dev/null -w '%{http_code} %{time_total}' -H 'Content-Type: application/json' \
    -H 'Prefer: wait=30' --data "$body" "$base/v1/analyses")
  [ "${out%% *}" = 200 ] || { echo "http_bench: dispersal $i answered ${out%% *}" >&2; exit 1; }
  echo "${out#* }" >>"$work/cold.txt"
done
read -r p50b minb maxb < <(sort -g "$work/cold.txt" | awk '{ v[NR] = $1 * 1000 } END {
  m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f %.1f %.1f\n", m, v[1], v[NR] }')
hits=$(curl -sf "$base/metrics" | awk '$1 == "pkbarrier_cache_hits_total" {print $2}')

# (c) SIGTERM.
kill -TERM "$pid"
set +e
wait "$pid"
rc=$?
set -e
grep -q '"event":"stopped"' "$log" && stopped=yes || stopped=no

verdict() { awk -v ok="$1" 'BEGIN { print (ok ? "met" : "NOT met") }'; }
echo
echo "== summary ($(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)) =="
echo "(a) cached ${size}-byte result, wrk -t2 -c32 -d$WRK_DURATION: $rps requests/s, p50 $p50a ms, p99 $p99a ms" \
  "[>= 3000 req/s: $(verdict "$(awk -v r="$rps" 'BEGIN{print (r >= 3000)}')"); p99 <= 10 ms: $(verdict "$(awk -v p="$p99a" 'BEGIN{print (p <= 10)}')")]"
[ -z "$errors" ] || echo "    wrk: $errors"
echo "(b) cold dispersal via Prefer: wait=30, $RUNS distinct requests: p50 $p50b ms (min $minb, max $maxb; cache hits $hits)" \
  "[p50 <= 100 ms: $(verdict "$(awk -v p="$p50b" 'BEGIN{print (p <= 100)}')")]"
echo "(c) SIGTERM: exit code $rc, stopped log line: $stopped [exit 0: $(verdict "$([ "$rc" = 0 ] && echo 1 || echo 0)")]"
[ "$rc" = 0 ]
