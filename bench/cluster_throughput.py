#!/usr/bin/env python3
"""What the distributed store costs (issue 13), figures in bench/RESULTS.md.

Runs the same work two ways on this machine, alternating, ROUNDS times:
  in-process  `pkbarrier serve --workers 2 --data-dir ''`
  cluster     redis-server (AOF, appendfsync everysec, as docker/compose.yaml) +
              `pkbarrier serve --workers 0 --store …` + 2 × `pkbarrier worker --workers 1`
and measures, on each:
  batch       a batch of BATCH distinct endpoints analyses (POST /v1/batches), from the
              submission to every item done (polled through GET /v1/batches/{id}): jobs/s
  latency     SINGLES distinct dispersal analyses one after the other with `Prefer: wait=30`
              (the submission answers with the result): the median and p90 round trip, ms
Prints one line per round and the medians. Builds nothing (tools/build.sh builds
build/server/pkbarrier). Environment: PKB_BIN, BATCH (200), SINGLES (30), ROUNDS (3).
"""
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

BIN = os.environ.get("PKB_BIN", "build/server/pkbarrier")
BATCH = int(os.environ.get("BATCH", "200"))
SINGLES = int(os.environ.get("SINGLES", "30"))
ROUNDS = int(os.environ.get("ROUNDS", "3"))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http(port, method, path, body=None, headers=None, timeout=60):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method)
    req.add_header("Content-Type", "application/json")
    for k, v in (headers or {}).items():
        req.add_header(k, v)
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


def wait_ready(port, proc, seconds=20):
    until = time.time() + seconds
    while time.time() < until:
        if proc.poll() is not None:
            sys.exit(f"cluster_throughput: a process exited ({proc.returncode}) before it was ready")
        try:
            if http(port, "GET", "/readyz", timeout=2)[0] == 200:
                return
        except OSError:
            pass
        time.sleep(0.05)
    sys.exit(f"cluster_throughput: port {port} not ready in {seconds} s")


def start(args, log):
    return subprocess.Popen([BIN] + args, stdout=subprocess.DEVNULL, stderr=log)


def endpoints(i, salt):
    return {"kind": "endpoints",
            "game": {"pursuer": {"speed_ft_s": 800 + (i % 100)}, "evader": {"speed_ft_s": 700 + i // 100 + salt},
                     "target": {"contour_semi_minor_ft": 2000}},
            "nu": {"min": -1, "max": 0.4, "count": 15}}


def dispersal(i, salt):
    return {"kind": "dispersal",
            "game": {"pursuer": {"speed_ft_s": 850 + i}, "evader": {"speed_ft_s": 760 + salt},
                     "target": {"pk": 0.5555555555555556}}}


def measure(port, salt):
    t0 = time.time()
    status, batch = http(port, "POST", "/v1/batches", {"items": [endpoints(i, salt) for i in range(BATCH)]})
    assert status == 202, batch
    while True:
        status, b = http(port, "GET", "/v1/" + batch["name"])
        states = [item["state"] for item in b["items"]]
        if all(s in ("succeeded", "failed", "cancelled") for s in states):
            break
        time.sleep(0.02)
    batch_s = time.time() - t0
    assert all(s == "succeeded" for s in states), states
    rtts = []
    for i in range(SINGLES):
        t = time.time()
        status, r = http(port, "POST", "/v1/analyses", dispersal(i, salt), {"Prefer": "wait=30"})
        rtts.append((time.time() - t) * 1000)
        assert status in (200, 422), (status, r)
    rtts.sort()
    return BATCH / batch_s, statistics.median(rtts), rtts[int(0.9 * (len(rtts) - 1))]


def in_process(salt, log):
    port = free_port()
    api = start(["serve", "--port", str(port), "--workers", "2", "--data-dir", ""], log)
    try:
        wait_ready(port, api)
        return measure(port, salt)
    finally:
        api.terminate()
        api.wait()


def cluster(salt, log):
    work = tempfile.mkdtemp(prefix="pkb_cluster_bench_")
    rport, port = free_port(), free_port()
    redis = subprocess.Popen(["redis-server", "--port", str(rport), "--bind", "127.0.0.1", "--dir", work, "--save", "",
                              "--appendonly", "yes", "--appendfsync", "everysec"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs = [redis]
    try:
        time.sleep(0.3)
        store = f"redis://127.0.0.1:{rport}"
        api = start(["serve", "--port", str(port), "--workers", "0", "--store", store], log)
        procs.append(api)
        wait_ready(port, api)
        for _ in range(2):
            wport = free_port()
            w = start(["worker", "--port", str(wport), "--workers", "1", "--store", store], log)
            procs.append(w)
            wait_ready(wport, w)
        return measure(port, salt)
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait()
        shutil.rmtree(work, ignore_errors=True)


def main():
    if not os.access(BIN, os.X_OK) or shutil.which("redis-server") is None:
        sys.exit(f"cluster_throughput: needs {BIN} (tools/build.sh) and redis-server (tools/install_deps.sh)")
    results = {"in-process": [], "cluster": []}
    with open(os.devnull, "w") as log:
        for r in range(ROUNDS):
            for name, run in (("in-process", in_process), ("cluster", cluster)):
                jobs_s, p50, p90 = run(0, log)  # fresh stores each time: the same work, no cache hits
                results[name].append((jobs_s, p50, p90))
                print(f"round {r + 1} {name:10s}: batch of {BATCH} endpoints {jobs_s:7.1f} jobs/s; "
                      f"{SINGLES} dispersals with Prefer: wait: median {p50:6.1f} ms, p90 {p90:6.1f} ms", flush=True)
    print()
    for name, rows in results.items():
        print(f"median {name:10s}: {statistics.median(x[0] for x in rows):7.1f} jobs/s; "
              f"round trip median {statistics.median(x[1] for x in rows):6.1f} ms, "
              f"p90 {statistics.median(x[2] for x in rows):6.1f} ms")


if __name__ == "__main__":
    main()
