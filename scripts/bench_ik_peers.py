"""robokin's IK against EAIK and rtb's C++ ik_LM, same targets, interleaved, ratios printed.

    python scripts/bench_ik_peers.py [--targets 1000] [--block 100] [--seed 0]
        [--eaik /work/peers/eaik/bin/python] [--rtb /work/peers/rtb/bin/python]

The peers live in their own virtual environments (never robokin dependencies):

    python3.11 -m venv /work/peers/eaik && /work/peers/eaik/bin/pip install eaik
    python3.11 -m venv /work/peers/rtb && /work/peers/rtb/bin/pip install roboticstoolbox-python

Each peer runs as a child process that keeps its robot built and answers
blocks of targets on stdin; blocks of robokin and of each peer alternate, so
that a load change on the machine hits all of them alike. Per arm (ur5,
puma560 and a calibrated puma560, every DH parameter moved by up to 1e-3;
targets = FK of seeded random q inside the limits):

- closed form, one call: ``robokin.ik.ik_all`` and ``solver.solve_batch(T[None])``
  against EAIK's ``IK`` (median per call), and the mean number of solutions
  (EAIK's exact ones; robokin's distinct configurations inside the limits);
- closed form, batched: ``solve_batch`` against EAIK's ``IK_batched`` on one thread;
- numerical, one call: ``robot.ik`` against rtb's ``ETS.ik_LM`` from the same
  seed (mid-limits), success rates, and ``robot.ik_batch`` per target.

A peer that is missing, or that refuses an arm (EAIK: "no known decomposition"),
prints ``-``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import robokin
from robokin.catalog import load_table
from robokin.ik import ik_all
from robokin.ik.all_solutions import solver_of
from robokin.ik.analytic.detect import lines_of_robot

PEER = r"""
import json, sys, time
import numpy as np
cfg = json.load(open(sys.argv[1]))
data = np.load(sys.argv[2])
Ts, Te = data["Ts"], data["Te"]
if cfg["peer"] == "eaik":
    from eaik.IK_HP import HPRobot
    bot = HPRobot(np.array(cfg["H"]), np.array(cfg["P"]))
    ok = bot.hasKnownDecomposition()
    def one(i):
        s = bot.IK(Te[i])
        return int(np.sum(~np.asarray(s.is_LS, dtype=bool))) if len(s.Q) else 0
    def batch(a, b):
        t = time.perf_counter(); bot.IK_batched(list(Te[a:b]), 1); return time.perf_counter() - t
else:
    from roboticstoolbox import DHRobot, RevoluteDH, RevoluteMDH
    from spatialmath import SE3
    Link = RevoluteDH if cfg["convention"] == "dh" else RevoluteMDH
    links = [Link(d=r["d"], a=r["a"], alpha=r["alpha"], offset=r["theta"], qlim=r["qlim"])
             for r in cfg["rows"]]
    bot = DHRobot(links, base=SE3(np.array(cfg["base"]), check=False),
                  tool=SE3(np.array(cfg["tool"]), check=False))
    ets, q0 = bot.ets(), np.array(cfg["q0"])
    ok = True
    err = float(np.abs(ets.eval(q0) - np.array(cfg["T0"])).max())  # the ETS ik_LM solves on
    print(json.dumps({"fk_check": err}), flush=True)
    def one(i):
        return int(bool(ets.ik_LM(Ts[i], q0=q0).success))
    batch = None
print(json.dumps({"ok": bool(ok)}), flush=True)
for line in sys.stdin:
    a, b = map(int, line.split())
    times, found = [], []
    for i in range(a, b):
        t = time.perf_counter(); found.append(one(i)); times.append(time.perf_counter() - t)
    out = {"times": times, "found": found}
    if batch is not None:
        out["batch"] = batch(a, b)
    print(json.dumps(out), flush=True)
"""


class Peer:
    """A peer's child process (None when its interpreter is missing or it refuses the arm)."""

    def __init__(self, python: str, cfg: dict, targets: Path, work: Path):
        self.proc, self.fk_check = None, None
        if not Path(python).exists():
            return
        (work / f"{cfg['peer']}.json").write_text(json.dumps(cfg))
        (work / "peer.py").write_text(PEER)
        self.proc = subprocess.Popen(
            [python, str(work / "peer.py"), str(work / f"{cfg['peer']}.json"), str(targets)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        first = json.loads(self.proc.stdout.readline())
        if "fk_check" in first:
            self.fk_check = first["fk_check"]
            first = json.loads(self.proc.stdout.readline())
        if not first["ok"]:
            self.close()

    def block(self, a: int, b: int) -> dict | None:
        if self.proc is None:
            return None
        self.proc.stdin.write(f"{a} {b}\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self) -> None:
        if self.proc is not None:
            self.proc.stdin.close()
            self.proc.wait()
            self.proc = None


def arms(seed: int):
    """(label, robot) for ur5, puma560 and a calibrated puma560."""
    rng = np.random.default_rng(seed)
    yield "ur5", robokin.load("ur5")
    yield "puma560", robokin.load("puma560")
    table = load_table("puma560")
    moved = lambda v: float(v + rng.uniform(-1e-3, 1e-3))  # noqa: E731
    rows = tuple(
        replace(r, alpha=moved(r.alpha), a=moved(r.a), d=moved(r.d), theta=moved(r.theta))
        for r in table.rows
    )
    yield "puma560 calibrated", robokin.load(replace(table, rows=rows))


def configs(robot, q0: np.ndarray) -> tuple[dict, dict, np.ndarray]:
    """(EAIK config, rtb config, R_M) from the arm's axis lines and table."""
    lines = lines_of_robot(robot)
    P = np.vstack([lines.p[:1], np.diff(lines.p, axis=0), lines.M[None, :3, 3] - lines.p[-1:]])
    table = robot.table
    rows = [
        {"d": r.d, "a": r.a, "alpha": r.alpha, "theta": r.theta, "qlim": [r.lower, r.upper]}
        for r in table.rows
    ]
    rtb = {
        "peer": "rtb",
        "convention": table.convention,
        "rows": rows,
        "base": table.base.matrix().tolist(),
        "tool": table.tool.matrix().tolist(),
        "q0": q0.tolist(),
        "T0": robot.fk(q0).tolist(),
    }
    return {"peer": "eaik", "H": lines.w.tolist(), "P": P.tolist()}, rtb, lines.M[:3, :3]


def mean(values) -> str:
    return f"{np.mean(values):.2f}" if values else "-"


def rate(flags) -> str:
    return f"{100 * np.mean(flags):.1f}%" if flags else "-"


def median_ms(times) -> str:
    return f"{1e3 * float(np.median(times)):.4f}" if len(times) else "-"


def main() -> None:
    """Run the comparison and print one block per arm."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=1000)
    parser.add_argument("--block", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eaik", default="/work/peers/eaik/bin/python")
    parser.add_argument("--rtb", default="/work/peers/rtb/bin/python")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_ik_peers_"))
    for label, robot in arms(args.seed):
        rng = np.random.default_rng(args.seed)
        Q = robot.lower + rng.random((args.targets, robot.nq)) * (robot.upper - robot.lower)
        Ts = robot.fk_batch(Q)
        q0 = 0.5 * (robot.lower + robot.upper)
        eaik_cfg, rtb_cfg, R_M = configs(robot, q0)
        Te = Ts.copy()
        Te[:, :3, :3] = Ts[:, :3, :3] @ R_M.T  # EAIK's tool is the last frame at q = 0, R = I
        np.savez(work / "targets.npz", Ts=Ts, Te=Te)
        peers = {
            "eaik": Peer(args.eaik, eaik_cfg, work / "targets.npz", work),
            "rtb": Peer(args.rtb, rtb_cfg, work / "targets.npz", work),
        }
        solver = solver_of(robot)
        solver.solve_batch(Ts[:8])
        robot.ik(Ts[0])
        robot.ik_batch(Ts[:8])
        t = {k: [] for k in ("all", "batch1", "ik", "eaik", "rtb")}
        found = {k: [] for k in ("all", "ik", "eaik", "rtb")}
        batch = {"robokin": 0.0, "eaik": 0.0, "ik_batch": 0.0}
        for a in range(0, args.targets, args.block):
            b = min(a + args.block, args.targets)
            for i in range(a, b):
                s = time.perf_counter()
                found["all"].append(len(ik_all(robot, Ts[i])))
                t["all"].append(time.perf_counter() - s)
                s = time.perf_counter()
                solver.solve_batch(Ts[i : i + 1])
                t["batch1"].append(time.perf_counter() - s)
                s = time.perf_counter()
                found["ik"].append(bool(robot.ik(Ts[i], q0=q0).success))
                t["ik"].append(time.perf_counter() - s)
            s = time.perf_counter()
            solver.solve_batch(Ts[a:b])
            batch["robokin"] += time.perf_counter() - s
            s = time.perf_counter()
            robot.ik_batch(Ts[a:b], q0=np.broadcast_to(q0, (b - a, robot.nq)))
            batch["ik_batch"] += time.perf_counter() - s
            for name, peer in peers.items():
                out = peer.block(a, b)
                if out is not None:
                    t[name] += out["times"]
                    found[name] += out["found"]
                    batch[name] = batch.get(name, 0.0) + out.get("batch", 0.0)
        for peer in peers.values():
            peer.close()
        n = args.targets
        ratio = lambda x, y: f"{np.median(x) / np.median(y):.2f}x" if x and y else "-"  # noqa: E731
        print(f"{label} ({solver.structure}; {n} targets, blocks of {args.block})")
        print(
            f"  closed form one call [ms]: ik_all {median_ms(t['all'])}, solve_batch(N=1) "
            f"{median_ms(t['batch1'])}, EAIK {median_ms(t['eaik'])}; "
            f"ratio solve_batch/EAIK {ratio(t['batch1'], t['eaik'])}"
        )
        print(f"  solutions per target: robokin {mean(found['all'])}, EAIK {mean(found['eaik'])}")
        eaik_b = f"{1e3 * batch['eaik'] / n:.4f}" if t["eaik"] else "-"
        print(
            f"  closed form batched [ms/target]: solve_batch {1e3 * batch['robokin'] / n:.4f},"
            f" EAIK IK_batched (1 thread) {eaik_b}"
        )
        fk = peers["rtb"].fk_check
        fk = "-" if fk is None else f"{fk:.1e}"
        print(
            f"  numerical one call [ms]: robot.ik {median_ms(t['ik'])} ({rate(found['ik'])}),"
            f" rtb ik_LM {median_ms(t['rtb'])} ({rate(found['rtb'])}; its FK vs robokin {fk});"
            f" ratio {ratio(t['ik'], t['rtb'])}; robot.ik_batch {1e3 * batch['ik_batch'] / n:.4f}"
            " ms/target"
        )
        sys.stdout.flush()


if __name__ == "__main__":
    main()
