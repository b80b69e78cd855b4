"""Wall time of robokin's single-query commands against importing pinocchio and numpy.

One run measures, side by side:

- the reference: ``python -c "import pinocchio, numpy"``;
- each single query (``fk``, ``jacobian``, ``ik``, ``ik --all``, ``show``,
  ``convert``) of each arm, warm (numba's on-disk cache primed once by this
  script, robokin's URDF cache filled by one untimed run) and cold
  (``NUMBA_CACHE_DIR`` and ``ROBOKIN_CACHE_DIR`` empty folders made fresh for
  every run, as on the first call after an install);
- ``robokin demo --no-view`` warm and cold (``--demo``; it takes minutes).

Python's bytecode is kept in a private ``PYTHONPYCACHEPREFIX`` for every run
(an install compiles it; with ``PYTHONDONTWRITEBYTECODE`` set, every process
would compile robokin's sources again, ~0.15 s).

It prints each time, its ratio to the reference, and the longest silence (the
longest stretch with nothing on stdout or stderr, start and exit included).
Targets: single queries within 2x of the reference warm and 4x cold; the demo
under 20 s warm and 60 s cold; no silence over 2 s.

Usage:
    python scripts/bench_cli.py [--arms ur5,stanford] [--repeat 3] [--demo]
"""

from __future__ import annotations

import argparse
import os
import selectors
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = [sys.executable, "-c", "import pinocchio, numpy"]
WARM_LIMIT, COLD_LIMIT, SILENCE_LIMIT = 2.0, 4.0, 2.0
DEMO_WARM_LIMIT, DEMO_COLD_LIMIT = 20.0, 60.0


def robokin(*args: str) -> list[str]:
    """The command line of ``robokin ARGS`` with this interpreter."""
    return [sys.executable, "-m", "robokin.cli", *args]


def timed(cmd: list[str], env: dict) -> tuple[float, float, int]:
    """(wall time [s], longest silence [s], exit status) of one run of ``cmd``."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    sel = selectors.DefaultSelector()
    for pipe in (proc.stdout, proc.stderr):
        sel.register(pipe, selectors.EVENT_READ)
    last, silence, open_pipes = start, 0.0, 2
    while open_pipes:
        for key, _ in sel.select():
            now = time.perf_counter()
            silence, last = max(silence, now - last), now
            if not os.read(key.fileobj.fileno(), 65536):
                sel.unregister(key.fileobj)
                open_pipes -= 1
    status = proc.wait()
    end = time.perf_counter()
    return end - start, max(silence, end - last), status


def env_with(cache_dir: str, pycache: str) -> dict:
    """The environment with robokin from this checkout and its caches in ``cache_dir``.

    ``cache_dir`` holds numba's cache and robokin's own (generated URDF); Python's
    bytecode goes to ``pycache`` (kept between runs, as an install compiles it:
    ``PYTHONDONTWRITEBYTECODE`` would make every run compile robokin's sources).
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["NUMBA_CACHE_DIR"] = str(Path(cache_dir) / "numba")
    env["ROBOKIN_CACHE_DIR"] = str(Path(cache_dir) / "robokin")
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = pycache
    return env


def query_args(arm: str) -> tuple[list[str], list[str]]:
    """(``--q`` Q, ``--T`` T): mid-limits + 0.3 and the arm's tool pose there."""
    import numpy as np

    import robokin

    robot = robokin.load(arm)
    mid = np.where(np.isfinite(robot.lower + robot.upper), (robot.lower + robot.upper) / 2, 0)
    q = np.clip(mid + 0.3, robot.lower, robot.upper)
    T = robot.fk(q)
    return ["--q", ",".join(f"{v:.12g}" for v in q)], [
        "--T",
        ",".join(f"{v:.12g}" for v in T.ravel()),
    ]


def queries(arm: str, tmp: Path) -> list[tuple[str, list[str]]]:
    """(label, command) of every single query of one arm."""
    q, T = query_args(arm)
    return [
        (f"fk {arm}", robokin("fk", arm, *q)),
        (f"jacobian {arm}", robokin("jacobian", arm, *q)),
        (f"ik {arm}", robokin("ik", arm, *T)),
        (f"ik --all {arm}", robokin("ik", arm, *T, "--all")),
        (f"show {arm}", robokin("show", arm)),
        (f"convert {arm}", robokin("convert", arm, "-o", str(tmp / f"{arm}.urdf"))),
    ]


def prime(env: dict) -> None:
    """Fill the caches of ``env`` with every compiled kernel robokin has (a warm install)."""
    code = "import robokin.precompile as p; p.compile_all()"
    subprocess.run([sys.executable, "-c", code], env=env, check=True)


def measure(cmd: list[str], env_of, repeat: int) -> tuple[float, float, int]:
    """The fastest of ``repeat`` runs (each with the environment ``env_of()``), its silence."""
    runs = [timed(cmd, env_of()) for _ in range(repeat)]
    return min(runs)


def warm_up(cmd: list[str], env: dict) -> None:
    """One untimed run: bytecode compiled and robokin's caches filled, as after a first use."""
    subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _verdict(fast: bool, talks: bool, succeeded: bool) -> str:
    """``ok``, or what is wrong: ``slow`` (time), ``silent`` (a silence over 2 s), ``failed``."""
    checks = (("slow", fast), ("silent", talks), ("failed", succeeded))
    wrong = [what for what, good in checks if not good]
    return ",".join(wrong) or "ok"


def _load() -> str:
    """The machine's load averages (a loaded machine makes every ratio noisy)."""
    try:
        return ", ".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def main() -> int:  # noqa: D103
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", default="ur5,stanford")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--demo", action="store_true", help="also robokin demo, warm and cold")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="robokin-bench-cli-"))
    warm_dir, pycache = str(work / "warm-cache"), str(work / "pycache")
    cold_dirs: list[Path] = []

    def warm_env() -> dict:
        return env_with(warm_dir, pycache)

    def cold_env() -> dict:  # numba's and robokin's caches empty: the first call after install
        fresh = work / f"cold-cache-{len(cold_dirs)}"
        cold_dirs.append(fresh)
        return env_with(str(fresh), pycache)

    try:
        print(f"load average (1, 5, 15 min): {_load()} on {os.cpu_count()} cores", flush=True)
        print(f"priming the warm caches in {warm_dir} ...", flush=True)
        t = time.perf_counter()
        prime(warm_env())
        warm_up(REFERENCE, warm_env())
        print(f"  primed in {time.perf_counter() - t:.1f} s", flush=True)
        ref_first, _, _ = measure(REFERENCE, warm_env, args.repeat)
        print(
            f"reference {' '.join(REFERENCE[1:])!r}: {ref_first:.3f} s (best of {args.repeat}; "
            "measured again beside each command, ratios to the smaller)"
        )
        print(
            f"{'command':<22} {'warm s':>7} {'x ref':>6} {'cold s':>7} {'x ref':>6} "
            f"{'silence s':>9}  status"
        )
        bad = []
        for arm in args.arms.split(","):
            for label, cmd in queries(arm, work):
                warm_up(cmd, warm_env())
                warm, s_warm, st_w = measure(cmd, warm_env, args.repeat)
                cold, s_cold, st_c = measure(cmd, cold_env, args.repeat)
                # the reference again, beside the command (the machine's load drifts)
                ref = min(ref_first, measure(REFERENCE, warm_env, args.repeat)[0])
                verdict = _verdict(
                    warm <= WARM_LIMIT * ref and cold <= COLD_LIMIT * ref,
                    max(s_warm, s_cold) <= SILENCE_LIMIT,
                    st_w == st_c == 0,
                )
                bad += [] if verdict == "ok" else [label]
                print(
                    f"{label:<22} {warm:7.3f} {warm / ref:6.2f} {cold:7.3f} {cold / ref:6.2f} "
                    f"{max(s_warm, s_cold):9.2f}  {st_w},{st_c} {verdict}",
                    flush=True,
                )
        if args.demo:
            demo = robokin("demo", "--no-view", "--out", str(work / "demo"))
            warm, s_warm, st_w = timed(demo, warm_env())
            cold, s_cold, st_c = timed(demo, cold_env())
            verdict = _verdict(
                warm <= DEMO_WARM_LIMIT and cold <= DEMO_COLD_LIMIT,
                max(s_warm, s_cold) <= SILENCE_LIMIT,
                st_w == st_c == 0,
            )
            bad += [] if verdict == "ok" else ["demo"]
            print(
                f"{'demo --no-view':<22} {warm:7.1f} {'':>6} {cold:7.1f} {'':>6} "
                f"{max(s_warm, s_cold):9.2f}  {st_w},{st_c} {verdict} "
                f"(targets {DEMO_WARM_LIMIT:.0f} s warm, {DEMO_COLD_LIMIT:.0f} s cold)"
            )
        print(f"load average (1, 5, 15 min) at the end: {_load()} on {os.cpu_count()} cores")
        print(
            f"targets: warm <= {WARM_LIMIT}x, cold <= {COLD_LIMIT}x the reference, "
            f"silence <= {SILENCE_LIMIT} s; over: {', '.join(bad) or 'none'}"
        )
        return 1 if bad else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
