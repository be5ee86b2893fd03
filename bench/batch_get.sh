#!/usr/bin/env bash
# GET of a 1,000-item batch (issue 12), figures in bench/RESULTS.md: starts a server on
# 127.0.0.1 (2 workers, otherwise the defaults), submits a sweep of 1,000 cheap `endpoints`
# analyses (pursuer speed 850.000…850.999 ft/s, NU ν each), waits until the batch is done,
# then times GET /v1/batches/{id}: REPS sequential requests (median and max, seconds) and
# REPS rounds of 8 in parallel (median and max of a round's wall time). Builds nothing.
# Environment: PKB_BIN (the server), REPS (15), NU (60: a result of ≈ 97 kB per item, so
# ≈ 97 MB of results behind the batch, within the default cache; 3 ν ≈ 5 kB, 200 ν ≈ 322 kB).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${PKB_BIN:-build/server/pkbarrier}
REPS=${REPS:-15}
NU=${NU:-60}
[ -x "$BIN" ] || { echo "batch_get.sh: $BIN not built (tools/build.sh)" >&2; exit 2; }
log=$(mktemp)
body=$(mktemp)
# shellcheck source=bench/serve_lib.sh
source bench/serve_lib.sh
pkb_cleanup_extra() { rm -f "$log" "$body"; }
pkb_start_server batch_get.sh "$BIN" "$log" --workers 2
python3 - "$body" "$NU" <<'PY'
import json, sys
base = {"kind": "endpoints",
        "game": {"pursuer": {"speed_ft_s": 850}, "evader": {"speed_ft_s": 780}, "target": {"contour_semi_minor_ft": 2000}},
        "nu": {"min": -1, "max": 0.4, "count": int(sys.argv[2])}}
speeds = [850 + i / 1000 for i in range(1000)]
json.dump({"base": base, "sweep": {"/game/pursuer/speed_ft_s": speeds}}, open(sys.argv[1], "w"))
PY
url="http://127.0.0.1:$port"
location=$(curl -sf -D - -o /dev/null -H 'Content-Type: application/json' --data-binary @"$body" "$url/v1/batches" |
  tr -d '\r' | awk -F': ' 'tolower($1) == "location" {print $2}')
[ -n "$location" ] || { echo "batch_get.sh: the batch was not accepted" >&2; cat "$log" >&2; exit 1; }
for _ in $(seq 600); do
  curl -sf "$url$location" | python3 -c 'import json,sys; sys.exit(0 if json.load(sys.stdin)["done"] else 1)' && break
  sleep 0.5
done
bytes=$(curl -sf "$url$location" | wc -c)
counts=$(curl -sf "$url$location" | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["state"], json.dumps(d["counts"]))')
seq_times=()
for _ in $(seq "$REPS"); do seq_times+=("$(curl -sf -o /dev/null -w '%{time_total}' "$url$location")"); done
par_times=()
for _ in $(seq "$REPS"); do
  # One curl, 8 transfers at once (-Z), so that process start-up is not what is timed.
  t0=$(date +%s.%N)
  curl -sf -Z --parallel-max 8 $(for _ in $(seq 8); do echo "-o /dev/null $url$location"; done)
  par_times+=("$(echo "$(date +%s.%N) - $t0" | bc)")
done
stats() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {printf "median %.4f s, max %.4f s", a[int((NR+1)/2)], a[NR]}'; }
echo "batch_get.sh: $BIN, batch of 1000 items of $NU ν, document $bytes bytes, $counts"
echo "  sequential GET:    $(stats "${seq_times[@]}")"
echo "  8 parallel GETs:   $(stats "${par_times[@]}") (wall time of the round)"
