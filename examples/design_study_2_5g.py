#!/usr/bin/env python3
"""The design study's open point (docs/DESIGN_STUDY.md, "The 2.5 g evader against a 3 g
pursuer"): does the partition's x_DS (p = -5173 ft) bound the captured p-axis interval, or
does the coarse level set (rear end -3248 ft at tau = 30 s) miss it?

Runs, against `pkbarrier serve` (in memory, on a free loopback port, stopped at the end):
  1. capture_region level sets of the CV game (P 850 ft/s at 3 g, E 780 ft/s at 2.5 g, P_K 5/9,
     boresight tolerance 2 deg) on the design study's coarse grid and on a larger box, refined
     in psi and followed in the horizon tau (the p-axis rear end, the volume, the faces reached);
  2. simulate from states on the p axis behind x_DS (q = 0, psi = 0): P's optimal feedback on
     the longest-horizon value function against each of E's strategies (E's optimal included),
     and P's pure pursuit against E's fixed strategies.
  0. the partition itself, for its x_DS (p and the time its trajectory takes to the target);
Writes docs/data/design_study_2_5g_{partition,levelset,simulate}.csv.
About 10 minutes on the 2-core development machine (quiet). Standard library only.

Usage: python3 examples/design_study_2_5g.py [BUILD_DIR]   (default build/)
"""
import csv
import json
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GAME = {"altitude_ft": 20000,
        "pursuer": {"speed_ft_s": 850, "load_factor_max": 3},
        "evader": {"speed_ft_s": 780, "load_factor_max": 2.5},
        "target": {"pk": 0.5555555555555556, "boresight_tolerance_deg": 2}}

# The design study's coarse grid, and a box large enough that no face is reached to tau = 120 s.
STUDY_BOX = {"x": (-12000, -1000, 45), "y": (-6000, 6000, 41)}
MEDIUM_BOX = {"x": (-16000, -1000, 61), "y": (-9000, 9000, 73)}
LARGE_BOX = {"x": (-20000, -1000, 77), "y": (-12000, 12000, 97)}
LEVEL_SETS = [  # (box name, box, psi nodes over 360 deg, horizon s)
    ("study", STUDY_BOX, 72, 30), ("study", STUDY_BOX, 180, 30), ("study", STUDY_BOX, 72, 60),
    ("medium", MEDIUM_BOX, 180, 30), ("medium", MEDIUM_BOX, 360, 30), ("medium", MEDIUM_BOX, 720, 30),
    ("medium", MEDIUM_BOX, 180, 60), ("medium", MEDIUM_BOX, 360, 60), ("medium", MEDIUM_BOX, 720, 60),
    ("large", LARGE_BOX, 180, 30), ("large", LARGE_BOX, 360, 30),
    ("large", LARGE_BOX, 180, 45), ("large", LARGE_BOX, 180, 60), ("large", LARGE_BOX, 180, 90),
    ("large", LARGE_BOX, 180, 120),
]
# P's optimal feedback reads this value function (the longest horizon).
FEEDBACK = ("large", LARGE_BOX, 180, 120)
E_STRATEGIES = ["optimal", "pure_pursuit", "lead_pursuit", "hard_left", "hard_right", "straight"]


def grid(box, psi_nodes):
    (x0, x1, nx), (y0, y1, ny) = box["x"], box["y"]
    return {"x_ft": {"min": x0, "max": x1, "nodes": nx}, "y_ft": {"min": y0, "max": y1, "nodes": ny},
            "psi_nodes": psi_nodes}


class Serve:
    """`pkbarrier serve` on a free loopback port, everything in memory."""

    def __init__(self, binary):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        self.process = subprocess.Popen(
            [binary, "serve", "--host", "127.0.0.1", "--port", str(self.port), "--workers", "1",
             "--log-level", "warn", "--data-dir", ""], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        for _ in range(300):
            if self.process.poll() is not None:
                raise RuntimeError("pkbarrier serve exited: " + self.process.stderr.read().decode(errors="replace"))
            try:
                if urllib.request.urlopen(self.url("/readyz"), timeout=2).status == 200:
                    return
            except OSError:
                time.sleep(0.1)
        self.close()
        raise RuntimeError("pkbarrier serve did not become ready within 30 s")

    def url(self, path):
        return f"http://127.0.0.1:{self.port}{path}"

    def analyse(self, request, timeout_s=1800):
        """The result document of `request` (submitted async, long-polled); its wall time (s)."""
        start = time.monotonic()
        post = urllib.request.Request(self.url("/v1/analyses"), data=json.dumps(request).encode(),
                                      headers={"Content-Type": "application/json", "Prefer": "respond-async"})
        try:
            answer = json.loads(urllib.request.urlopen(post).read())
        except urllib.error.HTTPError as e:  # a refused request: say why
            raise RuntimeError(f"{request['kind']}: HTTP {e.code}: {e.read().decode(errors='replace')}") from None
        if "name" not in answer:  # a cached result is answered at once, as the document itself
            return answer, time.monotonic() - start
        while True:
            op = json.loads(urllib.request.urlopen(self.url(f"/v1/{answer['name']}?wait=30s"), timeout=60).read())
            if op["done"]:
                break
            if time.monotonic() - start > timeout_s:
                raise RuntimeError(f"{request['kind']} not done within {timeout_s} s")
        if op["metadata"]["state"] != "succeeded":
            raise RuntimeError(f"{request['kind']} {op['metadata']['state']}: {json.dumps(op.get('error'))}")
        result = urllib.request.urlopen(self.url("/v1/results/" + op["metadata"]["result_hash"])).read()
        return json.loads(result), time.monotonic() - start

    def close(self):
        self.process.terminate()
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


def partition_rows(serve):
    """The partition's x_DS: its p (ft) and t0 (s, negative: the time back from the target)."""
    game = json.loads(json.dumps(GAME))
    del game["target"]["boresight_tolerance_deg"]  # the level set's thin target; the thesis's has none
    doc, seconds = serve.analyse({"kind": "partition", "game": game})
    x_ds = doc["dispersal"].get("x_ds", {})  # the compact dispersal block has x_DS with its t0
    row = {"status": doc["status"], "x_ds_p_ft": doc["summary"].get("x_ds_p_ft"),
           "x_ds_t0_s": x_ds.get("t0_s"), "front_p_ft": doc["summary"].get("front_p_ft"),
           "pq_area_ft2": doc["summary"].get("pq_area_ft2"), "message": doc["message"], "wall_s": round(seconds, 1)}
    print(json.dumps(row), flush=True)
    return [row]


def level_set_rows(serve, x_ds_p_ft):
    rows = []
    for name, box, psi_nodes, horizon in LEVEL_SETS:
        request = {"kind": "capture_region", "game": GAME, "grid": grid(box, psi_nodes), "horizon_s": horizon,
                   "output": {"isosurface": False}}
        doc, seconds = serve.analyse(request)
        axis = doc.get("p_axis", {})
        rear = axis.get("rear_p_ft")
        g = doc["grid"]
        rows.append({"box": name, "x_ft": f"[{g['x_ft']['min']}, {g['x_ft']['max']}]",
                     "y_ft": f"[{g['y_ft']['min']}, {g['y_ft']['max']}]",
                     "nodes": g["x_ft"]["nodes"] * g["y_ft"]["nodes"] * g["psi_rad"]["nodes"],
                     "dx_ft": g["x_ft"]["spacing"], "dy_ft": g["y_ft"]["spacing"],
                     "dpsi_deg": round(360.0 / psi_nodes, 3), "horizon_s": horizon,
                     "status": doc["status"], "rear_p_ft": rear, "front_p_ft": axis.get("front_p_ft"),
                     "rear_behind_x_ds": "" if rear is None else rear < x_ds_p_ft,
                     "p_offset_ft": g["p_offset_ft"],
                     "volume_ft2_rad": doc.get("capture_volume_ft2_rad"),
                     "grid_edges_reached": " ".join(doc.get("grid_edges_reached", [])),
                     "steps": doc["time"]["steps"], "wall_s": round(seconds, 1)})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def simulate_rows(serve, p_offset_ft):
    rows = []
    name, box, psi_nodes, horizon = FEEDBACK
    value_function = {"grid": grid(box, psi_nodes), "horizon_s": horizon}
    plays = [(p, "optimal", e) for p in (-5400.0, -6500.0) for e in E_STRATEGIES]
    plays += [(p, "pure_pursuit", e) for p in (-4000.0, -5400.0, -6000.0, -8000.0, -12000.0)
              for e in ("hard_left", "hard_right", "straight", "pure_pursuit")]
    for p, pursuer, evader in plays:
        request = {"kind": "simulate", "game": GAME, "start": {"x_ft": p - p_offset_ft, "y_ft": 0, "psi_rad": 0},
                   "strategies": {"pursuer": pursuer, "evader": evader}, "horizon_s": 600}
        if "optimal" in (pursuer, evader):
            request["capture_region"] = value_function
        doc, _ = serve.analyse(request)
        rows.append({"p_ft": p, "q_ft": 0, "psi_rad": 0, "pursuer": pursuer, "evader": evader,
                     "value_function": f"{name} box, {360.0 / psi_nodes:g} deg, tau {horizon} s"
                     if "optimal" in (pursuer, evader) else "",
                     "start_value_ft": doc.get("value_function", {}).get("start_value"),
                     "status": doc["status"], "outcome": doc.get("outcome"),
                     "capture_time_s": doc.get("capture_time_s"), "horizon_s": 600})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def write(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
    binary = os.path.join(build, "server", "pkbarrier")
    if not os.access(binary, os.X_OK):
        sys.exit(f"no {binary}: build first (bash tools/build.sh)")
    serve = Serve(binary)
    try:
        partition = partition_rows(serve)
        write(os.path.join(ROOT, "docs/data/design_study_2_5g_partition.csv"), partition)
        level_sets = level_set_rows(serve, partition[0]["x_ds_p_ft"])
        write(os.path.join(ROOT, "docs/data/design_study_2_5g_levelset.csv"), level_sets)
        # p = X + p_offset_ft (the P_K contour target's offset, the same on every grid)
        write(os.path.join(ROOT, "docs/data/design_study_2_5g_simulate.csv"),
              simulate_rows(serve, level_sets[0]["p_offset_ft"]))
    finally:
        serve.close()


if __name__ == "__main__":
    main()
