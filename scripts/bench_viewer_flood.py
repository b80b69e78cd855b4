"""The live viewer's page under a websocket flood, on a quiet machine and beside busy processes.

    python scripts/bench_viewer_flood.py [--runs 3] [--busy 2] [--arm planar_2r]

Each run starts ``robokin view ARM --port P`` as its own process, opens 50
teach websockets, sends 10 000 messages on one (every tenth a jog) and then
2 000 spread over the others, and times page fetches (until the response
begins) before the flood ("quiet"), during it and after. The runs are made
twice, alternately: alone, and with ``--busy`` processes spinning on the cores
beside them, so the two columns are measured side by side. The quiet fetches
of the loaded runs show what the machine itself adds: the server cannot
answer faster than the scheduler gives it a core.

Needs websocket-client (the test extra).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np


def _spin(stop):  # a busy process: pure Python arithmetic, one core
    x = 0
    while not stop.is_set():
        for _ in range(10000):
            x += 1


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _fetch(base: str) -> float:
    start = time.perf_counter()
    with urllib.request.urlopen(base + "/", timeout=30) as resp:
        answered = time.perf_counter() - start
        body = resp.read()
    if resp.status != 200 or b"MeshCat.Viewer" not in body:
        raise RuntimeError(f"page not served ({resp.status})")
    return answered


def one_run(arm: str) -> tuple[list[float], list[float], float]:
    """(quiet fetch times, fetch times under the flood, server growth [MB]) of one server."""
    import websocket

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    code = "import sys; from robokin.cli.main import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "view", arm, "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        if "viewer: http://127.0.0.1" not in proc.stdout.readline():
            raise RuntimeError(proc.stderr.read()[-2000:])
        sockets = [
            websocket.create_connection(f"ws://127.0.0.1:{port}/teach", origin=base, timeout=60)
            for _ in range(50)
        ]
        q = [0.3, 0.8]
        flood = json.dumps({"type": "q", "q": q})
        jog = json.dumps({"type": "jog", "id": 1, "q": q, "axis": "x", "step": 0.05})
        sockets[0].send(jog)  # the first jog loads the solver (once)
        sockets[0].recv()
        time.sleep(0.5)
        quiet = [_fetch(base) for _ in range(5)]
        rss0 = _rss_mb(proc.pid)
        for i in range(10_000):
            sockets[0].send(jog if i % 10 == 0 else flood)
        times = [_fetch(base) for _ in range(5)]
        for i in range(2_000):
            sockets[1 + i % 49].send(flood)
            if i % 400 == 0:
                times.append(_fetch(base))
        times += [_fetch(base) for _ in range(5)]
        grown = _rss_mb(proc.pid) - rss0
        for ws in sockets:
            ws.close()
        return quiet, times, grown
    finally:
        proc.terminate()
        proc.wait(15)


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--busy", type=int, default=2)
    parser.add_argument("--arm", default="planar_2r")
    args = parser.parse_args(argv)
    results: dict[str, list] = {"alone": [], f"beside {args.busy} busy": []}
    for _ in range(args.runs):
        for label in results:
            stop = mp.Event()
            busy = [] if label == "alone" else [mp.Process(target=_spin, args=(stop,))
                                                for _ in range(args.busy)]  # fmt: skip
            for p in busy:
                p.start()
            try:
                results[label].append(one_run(args.arm))
            finally:
                stop.set()
                for p in busy:
                    p.join()
    print(f"page fetch (ms, until the response begins), {args.runs} runs each, {args.arm}:")
    for label, runs in results.items():
        quiet = np.concatenate([r[0] for r in runs]) * 1e3
        flood = np.concatenate([r[1] for r in runs]) * 1e3
        worst = [max(r[1]) * 1e3 for r in runs]
        grown = max(r[2] for r in runs)
        print(
            f"  {label:>14}: quiet median {np.median(quiet):5.1f} max {quiet.max():6.1f} | "
            f"flood median {np.median(flood):5.1f} p90 {np.percentile(flood, 90):6.1f} "
            f"worst per run {', '.join(f'{w:.0f}' for w in worst)} | server +{grown:.0f} MB"
        )


if __name__ == "__main__":
    main()
