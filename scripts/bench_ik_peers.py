"""robokin's inverse kinematics side by side with EAIK and robotics-toolbox-python.

    python scripts/bench_ik_peers.py [--setup] [--n 500] [--single 500] [--rounds 3]
        [--seed 0] [--peers /work/peers] [--out DIR]

The peers are never robokin dependencies: each lives in its own virtual
environment under --peers (``eaik``: ``pip install eaik numpy``; ``rtb``:
``pip install roboticstoolbox-python numpy``); ``--setup`` creates a missing one.
A peer runs in a subprocess of its venv's python (a worker script written by
this script into a temporary folder), which reads the targets (.npy) and the
arm's geometry, and writes its timings and solutions (.npz).

Arms: ur5 and puma560 from robokin's catalog, and ``puma560_cal``: puma560 with
every DH parameter (alpha, a, d, theta) moved by +-1e-3 (a calibrated arm: no
exact spherical wrist; EAIK is expected to refuse it), and ``ur5_cal``, ur5 moved
likewise (no exact parallel axes; drawn after the others, so their targets stay). Targets: q uniform
inside the limits (seeded), T = robot.fk(q) of tool0, saved as
``<out>/<arm>_targets.npy`` (and the q as ``<arm>_q.npy``).

Each peer model is built from the same geometry and checked against robokin's FK
on random q before anything is timed (a mismatch skips that peer for that arm):

- EAIK: ``HomogeneousRobot`` from robokin's frames link_0 ... link_5 and tool0
  at q = 0 (the joint axes H and offsets P of EAIK's ``HPRobot``, plus tool0's
  orientation in link_6); ``IK(T)`` single calls and ``IK_batched(Ts, 1)`` (one
  thread), least-squares solutions dropped; a second single-call row times
  ``IK(T)`` with its exact solutions taken as an array
  (``np.asarray(s.Q)[~is_LS]``), what a caller needs before using them
  (robokin's call returns them distinct, checked and inside the limits);
- rtb: ``DHRobot([RevoluteDH(d, a, alpha, offset=theta, qlim)], base, tool)`` from
  robokin's DH table; the C++ ``ETS.ik_LM`` with robokin's defaults (seed at
  mid-limits, 30 iterations, 100 searches, joint limits on) and tol = 5e-13 on
  its residual E = e.e / 2 (|e| <= 1e-6, robokin's 1e-6 m / 1e-6 rad).

The rounds interleave robokin, EAIK and rtb (A B C A B C ...) on the same
targets; every figure is the median over the rounds of each round's figure
(single calls: the median per call; batches: wall time / N). Success and the
solution counts are checked here with robokin's FK, not the solvers' word:
success = position error <= 1e-6 m, orientation error <= 1e-6 rad, q inside
the limits; a closed-form solution counts when its error is <= 1e-9, once
modulo 2 pi, when some 2 pi copy of it is inside the limits.
Ratios are robokin / peer (time: > 1 means robokin is slower): the ratio of the
medians, then the smallest and largest ratio of one round's figures (robokin and
the peer measured back to back, so a loaded machine moves both).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

import robokin
from robokin.catalog import load_table

TWO_PI = 2.0 * np.pi
TOL = 1e-6  # [m] and [rad]: success of a numerical solve
SOLUTION_TOL = 1e-9  # [m] and [rad]: a closed-form solution's largest error
DISTINCT_TOL = 1e-6  # [rad]: two solutions closer than this (modulo 2 pi) are one
CAL_DELTA = 1e-3  # [rad] or [m]: the calibrated variant's change of every DH parameter
PEERS = {
    "eaik": ["eaik", "numpy"],
    "rtb": ["roboticstoolbox-python", "numpy"],
}

WORKER = r'''
"""Peer worker: reads commands on stdin, one per line, answers "ok" or "error: ...".

    build <arm> <job.npz>     build the peer's model, check its FK, write <arm>_<peer>_build.npz
    run <arm> <round> <out>   time the IK on the arm's targets, write <out> (.npz)
    quit
"""
import json, sys, time, traceback
import numpy as np

PEER = sys.argv[1]
models, jobs = {}, {}

def build_eaik(job):
    from eaik.IK_Homogeneous import HomogeneousRobot
    r = HomogeneousRobot(job["frames0"])
    info = {"decomposition": bool(r.hasKnownDecomposition()), "family": str(r.getKinematicFamily())}
    F = np.array([r.fwdKin(q) for q in job["check_q"]])
    return r, F, info

def build_rtb(job):
    import roboticstoolbox as rtb
    from spatialmath import SE3
    links = [rtb.RevoluteDH(d=d, a=a, alpha=al, offset=th, qlim=[lo, hi])
             for al, a, d, th, lo, hi in job["dh"]]
    base, tool = SE3(job["base"], check=False), SE3(job["tool"], check=False)
    robot = rtb.DHRobot(links, base=base, tool=tool)
    ets = robot.ets()
    F = np.array([ets.eval(q) for q in job["check_q"]])
    return ets, F, {"ets": str(ets)[:200]}

def run_eaik(r, job, out):
    Ts, n1 = job["Ts"], int(job["single"])
    times, used = np.empty(n1), np.empty(n1)
    for k in range(n1):
        t = time.perf_counter(); r.IK(Ts[k]); times[k] = time.perf_counter() - t
    for k in range(n1):  # the call and its exact solutions as an array, as a caller uses them
        t = time.perf_counter()
        s = r.IK(Ts[k]); np.asarray(s.Q).reshape(-1, 6)[~np.asarray(s.is_LS, bool)]
        used[k] = time.perf_counter() - t
    t = time.perf_counter(); sols = r.IK_batched(Ts, 1); batch = time.perf_counter() - t
    Q = np.full((len(Ts), 16, 6), np.nan)
    for k, s in enumerate(sols):
        q = np.asarray(s.Q).reshape(-1, 6)[~np.asarray(s.is_LS, bool)][:16]
        Q[k, :len(q)] = q
    np.savez(out, single=times, used=used, batch=batch / len(Ts), Q=Q)

def run_rtb(ets, job, out):
    Ts, mid, tol = job["Ts"], job["mid"], float(job["rtb_tol"])
    times, Q = np.empty(len(Ts)), np.empty((len(Ts), 6))
    ok = np.empty(len(Ts), bool)
    for k, T in enumerate(Ts):
        t = time.perf_counter()
        s = ets.ik_LM(T, q0=mid, ilimit=30, slimit=100, tol=tol, joint_limits=True)
        times[k] = time.perf_counter() - t
        Q[k], ok[k] = s.q, s.success
    np.savez(out, single=times, batch=times.mean(), Q=Q, success=ok)

for line in sys.stdin:
    cmd = line.split()
    try:
        if cmd[0] == "quit":
            break
        if cmd[0] == "build":
            job = dict(np.load(cmd[2]))
            model, F, info = (build_eaik if PEER == "eaik" else build_rtb)(job)
            err = float(np.abs(F - job["check_T"]).max())
            models[cmd[1]], jobs[cmd[1]] = model, job
            info["fk_error"] = err
            print("ok " + json.dumps(info), flush=True)
        elif cmd[0] == "run":
            (run_eaik if PEER == "eaik" else run_rtb)(models[cmd[1]], jobs[cmd[1]], cmd[3])
            print("ok", flush=True)
    except Exception as err:  # the parent reports it and carries on without this peer
        msg = traceback.format_exception_only(type(err), err)[-1].strip().replace("\n", " ")
        print("error: " + msg, flush=True)
'''


# ---------------------------------------------------------------- peers' venvs


def peer_python(peers: Path, name: str, setup: bool) -> tuple[Path | None, str]:
    """The venv python of peer ``name`` (created with --setup), or None and why not."""
    py = peers / name / "bin" / "python"
    module = "eaik" if name == "eaik" else "roboticstoolbox"
    if setup and not _imports(py, module):
        print(f"setting up {peers / name} (pip install {' '.join(PEERS[name])}) ...", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(peers / name)], check=False)
        r = subprocess.run(
            [str(py), "-m", "pip", "install", "-q", *PEERS[name]], capture_output=True, text=True
        )
        if r.returncode:
            return None, f"pip install failed: {r.stderr.strip().splitlines()[-1:]}"
    if not py.exists():
        return None, f"no venv at {peers / name} (run with --setup)"
    if not _imports(py, module):
        return None, f"'import {module}' fails in {py} (run with --setup)"
    return py, ""


def _imports(py: Path, module: str) -> bool:
    if not py.exists():
        return False
    r = subprocess.run([str(py), "-c", f"import {module}"], capture_output=True, timeout=600)
    return r.returncode == 0


class Peer:
    """A worker subprocess of one peer's venv, driven line by line."""

    def __init__(self, name: str, py: Path, folder: Path):
        script = folder / "peer_worker.py"
        script.write_text(WORKER)
        self.name = name
        self.proc = subprocess.Popen(
            [str(py), str(script), name], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )

    def ask(self, line: str) -> str:
        """Send one command; its answer ("ok ..." or "error: ...")."""
        try:
            self.proc.stdin.write(line + "\n")
            self.proc.stdin.flush()
            answer = self.proc.stdout.readline().strip()
        except (BrokenPipeError, OSError):
            answer = ""
        return answer or f"error: the worker exited (status {self.proc.poll()})"

    def close(self) -> None:
        """Stop the worker."""
        self.ask("quit")
        self.proc.wait(timeout=30)


# ---------------------------------------------------------------- arms and targets


def calibrated(table, rng):
    """The table with every DH parameter (alpha, a, d, theta) moved by +-CAL_DELTA."""
    rows = []
    for row in table.rows:
        s = rng.choice([-1.0, 1.0], 4) * CAL_DELTA
        rows.append(
            dataclasses.replace(
                row, alpha=row.alpha + s[0], a=row.a + s[1], d=row.d + s[2], theta=row.theta + s[3]
            )
        )
    return dataclasses.replace(table.with_rows(rows), name=table.name + "_cal")


def job_for(robot, table, Ts, args, rng) -> dict:
    """What a worker needs: the targets, robokin's frames at q = 0, the DH table, FK checks."""
    q0 = np.zeros(robot.nq)
    frames0 = [robot.fk(q0, f"link_{i}") for i in range(robot.nq)] + [robot.fk(q0, "tool0")]
    check_q = rng.uniform(robot.lower, robot.upper, (8, robot.nq))
    dh = [(r.alpha, r.a, r.d, r.theta, r.lower, r.upper) for r in table.rows]
    return {
        "Ts": Ts,
        "single": min(args.single, len(Ts)),
        "frames0": np.array(frames0),
        "dh": np.array(dh),
        "base": robot.fk(q0, "link_0"),
        "tool": np.linalg.inv(robot.fk(q0, f"link_{robot.nq}")) @ robot.fk(q0, "tool0"),
        "check_q": check_q,
        "check_T": robot.fk_batch(check_q),
        "mid": 0.5 * (robot.lower + robot.upper),
        "rtb_tol": 0.5 * TOL**2,
    }


# ---------------------------------------------------------------- robokin's side


def q_list(result) -> list[np.ndarray]:
    """ik_all's solutions as arrays, whether it returns arrays, labelled pairs or objects."""
    if hasattr(result, "solutions"):
        result = result.solutions
    out = []
    for item in result:
        if hasattr(item, "q"):
            item = item.q
        elif isinstance(item, tuple | list) and len(item) == 2 and np.ndim(item[1]) == 1:
            item = item[1] if isinstance(item[0], str) else item[0]
        out.append(np.asarray(item, dtype=float))
    return out


def closed_form(table):
    """robokin's batched closed-form solver of the table, or None (none, or its API moved)."""
    try:
        from robokin.ik.analytic import solver_for

        return solver_for(table)
    except (ImportError, TypeError, robokin.RobokinError) as err:
        print(f"{table.name}: no batched closed form ({type(err).__name__}: {err})")
        return None


def run_robokin(robot, solver, Ts, n1) -> dict:
    """One round of robokin's solvers on the targets."""
    out = {}
    try:
        times, found = [], []
        for T in Ts[:n1]:  # nothing else between the calls, as the peers' loops
            t = time.perf_counter()
            r = robot.ik_all(T)
            times.append(time.perf_counter() - t)
            found.append(r)
        sols = [q_list(r) for r in found]
        out["ik_all"], out["ik_all_sols"] = float(np.median(times)), sols
    except robokin.RobokinError as err:
        out["ik_all_error"] = f"{type(err).__name__}: {str(err)[:90]}"
    if solver is not None:
        t = time.perf_counter()
        Q, ok = solver.solve_batch(Ts)
        out["solve_batch"] = (time.perf_counter() - t) / len(Ts)
        out["solve_batch_Q"] = np.where(ok[..., None], Q, np.nan)
    times, Q = [], []
    for T in Ts:
        t = time.perf_counter()
        r = robot.ik(T)
        times.append(time.perf_counter() - t)
        Q.append(r.q)
    out["ik"], out["ik_Q"] = float(np.median(times)), np.array(Q)
    t = time.perf_counter()
    res = robot.ik_batch(Ts)
    out["ik_batch"], out["ik_batch_Q"] = (time.perf_counter() - t) / len(Ts), np.asarray(res.q)
    return out


def warm_kernels() -> list[str]:
    """Fill numba's cache first (robokin never compiles for one call: it would answer in numpy)."""
    from robokin import jit
    from robokin.ik.analytic import compiled

    if not jit.available():
        return ["numba unavailable: robokin's single calls ran the numpy paths"]
    kernels = ((jit.IK_KERNELS, "solve_serial"), (compiled.KERNELS, compiled.ENTRY))
    if all(jit.cache_warm(m, f) for m, f in kernels):
        return []
    from robokin.precompile import compile_all

    compile_all()
    return ["numba's cache was cold: python -m robokin.precompile ran first (not timed)"]


def paths_taken(arms) -> list[str]:
    """Which path robokin's single calls took (the compiled one is the one to time)."""
    from robokin.ik import all_solutions, solve

    out = []
    for arm, a in arms.items():
        robot, T = a["robot"], a["Ts"][0]
        fast_all = all_solutions._compiled_ik_all(robot, T, "pose", None) is not None
        fast_ik = solve._fast_ik(robot, T, None, None, "pose", {}) is not None
        out.append(
            f"{arm}: robot.ik_all(T) {'compiled kernel' if fast_all else 'numpy path'}, "
            f"robot.ik(T) {'serial kernel, cached arguments' if fast_ik else 'ik_batch path'}"
        )
    return out


# ---------------------------------------------------------------- checks with robokin's FK


def errors(robot, Q, Ts) -> np.ndarray:
    """Largest of position [m] and orientation [rad] error of fk(Q) against Ts (inf: NaN q)."""
    err = np.full(len(Q), np.inf)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, (q, T) in enumerate(zip(Q, Ts, strict=True)):
            if np.all(np.isfinite(q)):
                A = robot.fk(q, "tool0", strict=False)
                dp = np.linalg.norm(A[:3, 3] - T[:3, 3])
                err[k] = max(dp, np.linalg.norm(pin.log3(A[:3, :3] @ T[:3, :3].T)))
    return err


def inside(robot, Q) -> np.ndarray:
    return np.all((Q >= robot.lower - 1e-12) & (Q <= robot.upper + 1e-12), axis=-1)


def success(robot, Q, Ts) -> float:
    return float(np.mean((errors(robot, Q, Ts) <= TOL) & inside(robot, Q)))


def distinct(robot, sols, T) -> list[np.ndarray]:
    """The solutions that reach T, once modulo 2 pi, with a 2 pi copy inside the limits."""
    sols = [q for q in sols if np.all(np.isfinite(q))]
    if not sols:
        return []
    Q = np.array(sols)
    lo, hi = robot.lower, robot.upper
    # the copy inside the limits, where one exists
    k = np.ceil((lo - 1e-12 - Q) / TWO_PI)
    Qin = Q + TWO_PI * k
    good = np.all(Qin <= hi + 1e-12, axis=1)
    good &= errors(robot, np.clip(Qin, lo, hi), np.repeat(T[None], len(Q), 0)) <= SOLUTION_TOL
    out = []
    for q in Qin[good]:
        if all(np.abs(np.angle(np.exp(1j * (q - p)))).max() > DISTINCT_TOL for p in out):
            out.append(q)
    return out


def found(sets, q_true) -> float:
    """Fraction of targets whose generating q is in their solution set (modulo 2 pi)."""
    hits = [
        any(np.abs(np.angle(np.exp(1j * (s - q)))).max() < DISTINCT_TOL for s in S)
        for S, q in zip(sets, q_true, strict=False)
    ]
    return float(np.mean(hits)) if hits else float("nan")


# ---------------------------------------------------------------- main


def main() -> None:
    """Run the rounds and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500, help="targets per arm")
    parser.add_argument("--single", type=int, default=500, help="targets timed by single calls")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--arms", default="ur5,puma560,puma560_cal,ur5_cal")
    parser.add_argument("--peers", type=Path, default=Path("/work/peers"), help="venvs' folder")
    parser.add_argument("--setup", action="store_true", help="create missing peer venvs")
    parser.add_argument("--out", type=Path, default=None, help="folder for targets and results")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_ik_peers_"))
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()

    peers = {}
    for name in PEERS:
        py, why = peer_python(args.peers, name, args.setup)
        if py is None:
            print(f"{name}: not run: {why}")
        else:
            peers[name] = Peer(name, py, out)

    rng = np.random.default_rng(args.seed)
    arms, notes = {}, []
    for arm in args.arms.split(","):
        table = load_table(arm.removesuffix("_cal"))
        if arm.endswith("_cal"):
            table = calibrated(table, rng)
        robot = robokin.load(table)
        q = rng.uniform(robot.lower, robot.upper, (args.n, robot.nq))
        Ts = robot.fk_batch(q)
        np.save(out / f"{arm}_targets.npy", Ts)
        np.save(out / f"{arm}_q.npy", q)
        job = job_for(robot, table, Ts, args, rng)
        np.savez(out / f"{arm}_job.npz", **job)
        arms[arm] = {"robot": robot, "solver": closed_form(table), "Ts": Ts, "q": q, "peers": []}
        for name, peer in peers.items():
            answer = peer.ask(f"build {arm} {out / f'{arm}_job.npz'}")
            if not answer.startswith("ok"):
                notes.append(f"{arm} {name}: {answer}")
                continue
            info = json.loads(answer[3:])
            if info["fk_error"] > 1e-9:
                notes.append(f"{arm} {name}: FK differs from robokin's by {info['fk_error']:.1e}")
                continue
            notes.append(f"{arm} {name}: FK equals robokin's (max {info['fk_error']:.1e})")
            if name == "eaik" and not info["decomposition"]:
                notes.append(f"{arm} eaik: REFUSES (no known decomposition: {info['family']!r})")
                continue
            arms[arm]["peers"].append(name)

    notes.extend(warm_kernels())
    for a in arms.values():  # warm-up: numba's cache load is not timed
        run_robokin(a["robot"], a["solver"], a["Ts"][:2], 2)
    notes.extend(paths_taken(arms))
    results = {arm: {"robokin": [], **{p: [] for p in a["peers"]}} for arm, a in arms.items()}
    for rnd in range(args.rounds):
        for arm, a in arms.items():
            n1 = min(args.single, len(a["Ts"]))
            results[arm]["robokin"].append(run_robokin(a["robot"], a["solver"], a["Ts"], n1))
            for name in a["peers"]:
                path = out / f"{arm}_{name}_{rnd}.npz"
                answer = peers[name].ask(f"run {arm} {rnd} {path}")
                if answer == "ok":
                    d = np.load(path)
                    results[arm][name].append({k: d[k] for k in d.files})
                else:
                    notes.append(f"{arm} {name} round {rnd}: {answer}")
        print(f"round {rnd + 1}/{args.rounds} done ({time.perf_counter() - t_start:.0f} s)")
    for peer in peers.values():
        peer.close()

    summary = report(arms, results, notes)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"\ntargets, results and summary.json in {out}; {time.perf_counter() - t_start:.0f} s")


def med(rounds, key, f=float) -> float:
    """Median over the rounds of f(round[key]) (nan: never measured)."""
    vals = [f(r[key]) for r in rounds if key in r]
    return float(np.median(vals)) if vals else float("nan")


def spread(mine, key, theirs, their_key, f=float) -> str:
    """Smallest and largest ratio robokin / peer of the rounds, each against its own round."""
    r = [float(m[key]) / f(t[their_key]) for m, t in zip(mine, theirs, strict=False) if key in m]
    return f"{min(r):.3g}-{max(r):.3g}" if r else ""


def report(arms, results, notes) -> dict:
    """Print the table of figures and ratios; return them as a dict."""
    ms = 1e3
    lines, summary = [], {}
    head = (
        f"{'arm':<12} {'figure (peer)':<52} {'robokin':>10} {'peer':>10} {'robokin/peer':>13}"
        "  per round"
    )
    for arm, a in arms.items():
        robot, Ts, q, R = a["robot"], a["Ts"], a["q"], results[arm]["robokin"]
        n1 = min(len(Ts), len(R[0].get("ik_all_sols", Ts)))
        E, B = results[arm].get("eaik", []), results[arm].get("rtb", [])
        rows = []

        def row(fig, who, mine, peer, ratio=True, rounds="", rows=rows):
            r = mine / peer if ratio and peer == peer and peer else float("nan")
            rows.append((f"{fig} ({who})", mine, peer, r, rounds))

        if "ik_all" in R[0]:
            rk_sets = [
                distinct(robot, s, T) for s, T in zip(R[-1]["ik_all_sols"], Ts, strict=False)
            ]
        else:
            rk_sets = None
            notes.append(f"{arm} robokin ik_all: {R[0]['ik_all_error']}")
        sb_sets = None
        if "solve_batch" in R[0]:
            sbQ = R[-1]["solve_batch_Q"]
            sb_sets = [distinct(robot, list(Q), T) for Q, T in zip(sbQ, Ts, strict=True)]
        if E:
            e_sets = [distinct(robot, list(Q), T) for Q, T in zip(E[-1]["Q"], Ts, strict=True)]
        nan = float("nan")
        e_single = med(E, "single", lambda x: np.median(x)) if E else nan
        e_batch = med(E, "batch") if E else nan
        one = spread(R, "ik_all", E, "single", np.median)
        row(
            "ik_all single call, median [ms]",
            "EAIK",
            med(R, "ik_all") * ms,
            e_single * ms,
            rounds=one,
        )
        e_used = med(E, "used", lambda x: np.median(x)) if E else nan
        row(
            "ik_all single call, median [ms]",
            "EAIK + exact Q array",
            med(R, "ik_all") * ms,
            e_used * ms,
            rounds=spread(R, "ik_all", E, "used", np.median),
        )
        row(
            "closed form batch / target [ms]",
            "EAIK 1 thread",
            med(R, "solve_batch") * ms,
            e_batch * ms,
            rounds=spread(R, "solve_batch", E, "batch"),
        )
        ref_sets = rk_sets if rk_sets is not None else sb_sets
        if ref_sets is not None or E:
            k = n1 if rk_sets is not None else len(Ts)
            mine = np.mean([len(s) for s in ref_sets]) if ref_sets is not None else nan
            theirs = np.mean([len(s) for s in e_sets[:k]]) if E else nan
            row(f"distinct solutions / target (first {k})", "EAIK", mine, theirs, ratio=False)
            if ref_sets is not None and E:
                differ = sum(len(x) != len(y) for x, y in zip(ref_sets, e_sets[:k], strict=False))
                notes.append(
                    f"{arm}: solution count differs robokin vs EAIK on {differ}/{k} targets"
                )
            row(
                f"generating q found (first {k}) [%]",
                "EAIK",
                100 * found(ref_sets, q[:k]) if ref_sets is not None else nan,
                100 * found(e_sets[:k], q[:k]) if E else nan,
                ratio=False,
            )
        if sb_sets is not None and rk_sets is not None:
            same = sum(len(x) == len(y) for x, y in zip(rk_sets, sb_sets, strict=False))
            notes.append(f"{arm}: ik_all and solve_batch give the same count on {same}/{n1}")
        b_single = med(B, "single", lambda x: np.median(x)) if B else nan
        b_batch = med(B, "batch") if B else nan
        one = spread(R, "ik", B, "single", np.median)
        row(
            "ik single call, median [ms]", "rtb ik_LM", med(R, "ik") * ms, b_single * ms, rounds=one
        )
        many = spread(R, "ik_batch", B, "batch")
        row(
            "ik_batch / target [ms]",
            "rtb ik_LM loop",
            med(R, "ik_batch") * ms,
            b_batch * ms,
            rounds=many,
        )
        row(
            "ik success [%]",
            "rtb ik_LM",
            100 * success(robot, R[-1]["ik_Q"], Ts),
            100 * success(robot, B[-1]["Q"], Ts) if B else nan,
            ratio=False,
        )
        row(
            "ik_batch success [%]",
            "-",
            100 * success(robot, R[-1]["ik_batch_Q"], Ts),
            nan,
            ratio=False,
        )
        summary[arm] = {}
        for fig, mine, peer, r, rounds in rows:
            lines.append(f"{arm:<12} {fig:<52} {mine:>10.4g} {peer:>10.4g} {r:>13.3g}  {rounds}")
            summary[arm][fig] = {"robokin": mine, "peer": peer, "ratio": r, "per_round": rounds}
    print()
    print(head)
    print("\n".join(lines))
    print("\nnan: not measured (the solver does not exist or refused the arm; see below)")
    print("\n".join(notes))
    summary["notes"] = notes
    return summary


if __name__ == "__main__":
    main()
