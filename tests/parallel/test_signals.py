"""Long jobs stopped by a signal: the command and its workers end, nothing is left behind.

Each command runs as a real process (``python -m robokin``) with a tag in its
environment; every process that carries the tag (the command, its forkserver,
its pool workers, whatever their parent is by then) is found through /proc.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")

TAG = "ROBOKIN_SIGNAL_TEST"


@pytest.fixture(scope="module", autouse=True)
def compiled_kernels():
    """Every numba kernel compiled before the jobs run: a first run's compilation is one
    long C call, during which Python's signal handler (and so the stop) waits for it to
    end (docs/security.md, known gaps)."""
    subprocess.run(
        [sys.executable, "-m", "robokin.precompile"], check=True, capture_output=True, timeout=900
    )


def _tagged(tag: str) -> list[int]:
    """Pids of the live processes whose environment holds TAG=tag."""
    needle = f"{TAG}={tag}".encode()
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as handle:
                env = handle.read()
            with open(f"/proc/{entry}/stat", "rb") as handle:
                state = handle.read().rsplit(b")", 1)[1].split()[0]
        except OSError:
            continue
        if needle in env.split(b"\0") and state not in (b"Z", b"X"):
            pids.append(int(entry))
    return pids


def _default_sigint() -> None:
    """In the child before exec: SIGINT at its default (inherited ignored in a background job)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(tmp_path: Path, *argv: str, env: dict | None = None):
    tag = uuid.uuid4().hex
    env = {**os.environ, **(env or {}), TAG: tag}
    proc = subprocess.Popen(
        [sys.executable, "-m", "robokin.cli", *argv],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=_default_sigint,  # a job started from a background pytest ignores it
    )
    return proc, tag


def _wait_for_workers(proc, tag: str, count: int, timeout: float = 240.0) -> None:
    """Until ``count`` tagged processes besides the command run (its pool is up and busy)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        if len([p for p in _tagged(tag) if p != proc.pid]) >= count:
            time.sleep(1.0)  # the workers are inside their first tasks
            return
        time.sleep(0.2)
    proc.kill()
    pytest.fail(f"no worker processes after {timeout} s")


def _assert_nothing_left(tag: str, within: float = 10.0) -> None:
    end = time.monotonic() + within
    while _tagged(tag) and time.monotonic() < end:
        time.sleep(0.1)
    left = _tagged(tag)
    for pid in left:  # do not leak them into the rest of the run
        os.kill(pid, signal.SIGKILL)
    assert not left, f"processes left running: {left}"


REACH = ["reachability", "puma560", "--voxel", "0.05", "--orientations", "20", "--workers", "2"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "signum"),
    [
        (REACH + ["-o", "map.npz", "--plot", "map.png"], signal.SIGTERM),
        (REACH + ["-o", "map.npz"], signal.SIGINT),
    ],
    ids=["reachability-TERM", "reachability-INT"],
)
def test_a_signal_stops_the_job_and_its_workers(tmp_path, argv, signum):
    proc, tag = _start(tmp_path, *argv)
    _wait_for_workers(proc, tag, count=2)
    sent = time.monotonic()
    proc.send_signal(signum)
    try:
        out, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the command did not stop within 15 s of the signal")
    assert time.monotonic() - sent < 15
    assert proc.returncode == 128 + signum, err
    lines = err.decode().strip().splitlines()
    assert lines == [f"robokin: {argv[0]} stopped by {signal.Signals(signum).name}"], lines
    assert list(tmp_path.iterdir()) == []  # no output, no temporary file
    _assert_nothing_left(tag)


@pytest.mark.slow
def test_sigterm_while_the_kernels_compile_stops_the_job(tmp_path):
    """A cold numba cache (as on a first run): the stop can land in one of numba's
    finalisers, where Python drops the exception; it is recorded and raised again."""
    work = tmp_path / "work"
    work.mkdir()
    argv = ["workspace", "puma560", "--samples", "2000000", "--workers", "2"]
    proc, tag = _start(work, *argv, env={"NUMBA_CACHE_DIR": str(tmp_path / "cold-cache")})
    _wait_for_workers(proc, tag, count=2)
    proc.send_signal(signal.SIGTERM)
    try:
        out, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the command did not stop within 15 s of the signal")
    assert proc.returncode == 143, err
    assert err.decode().strip().splitlines() == ["robokin: workspace stopped by SIGTERM"]
    assert list(work.iterdir()) == []
    _assert_nothing_left(tag)


@pytest.mark.slow
def test_sigkill_of_the_command_leaves_no_worker_running(tmp_path):
    proc, tag = _start(tmp_path, *REACH, "-o", "map.npz")
    _wait_for_workers(proc, tag, count=2)
    proc.kill()
    proc.wait(timeout=10)
    _assert_nothing_left(tag)  # workers watch their owner; the forkserver then exits too
    assert not (tmp_path / "map.npz").exists()


@pytest.mark.slow
def test_terminated_is_a_keyboard_interrupt_with_its_signal():
    from robokin.errors import Terminated

    stop = Terminated(signal.SIGTERM)
    assert isinstance(stop, KeyboardInterrupt) and stop.signum == signal.SIGTERM


@pytest.mark.slow
def test_an_owner_that_exited_is_gone_even_before_it_is_reaped():
    from robokin.parallel.worker import _gone

    child = subprocess.Popen([sys.executable, "-c", "pass"])
    end = time.monotonic() + 10
    while not _gone(child.pid) and time.monotonic() < end:  # a zombie until waited for
        time.sleep(0.05)
    assert _gone(child.pid)
    child.wait()
    assert _gone(child.pid)
    assert not _gone(os.getpid())


def _handles_sigterm(pid: int) -> bool:
    """Whether process ``pid`` catches SIGTERM (the command line's handler is installed)."""
    try:
        with open(f"/proc/{pid}/status") as handle:
            caught = next(line for line in handle if line.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return False
    return bool(int(caught.split()[1], 16) & (1 << (signal.SIGTERM - 1)))


@pytest.mark.slow
def test_sigterm_mid_calibration_writes_nothing(tmp_path):
    meas = tmp_path / "meas.csv"
    subprocess.run(
        [sys.executable, "-m", "robokin.cli", "simulate", "stanford", "--poses", "20000",
         "--noise", "1e-4", "--perturb", "1e-3", "--seed", "1", "-o", str(meas)],
        check=True, capture_output=True,
    )  # fmt: skip
    out = tmp_path / "out"
    out.mkdir()
    proc, tag = _start(out, "calibrate", "stanford", str(meas), "-o", "cal.yaml",
                       "--report", "report.json")  # fmt: skip
    end = time.monotonic() + 120
    while not _handles_sigterm(proc.pid) and time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    time.sleep(1.0)  # inside the fit (which takes several seconds)
    assert proc.poll() is None, "the calibration ended before the signal: make it longer"
    proc.send_signal(signal.SIGTERM)
    out_text, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    assert err.decode().strip().splitlines()[-1] == "robokin: calibrate stopped by SIGTERM"
    assert list(out.iterdir()) == []
    _assert_nothing_left(tag)
