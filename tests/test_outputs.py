"""Atomic outputs under concurrency and signals: always one complete file, no temporaries."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from robokin import stops
from robokin.cli.main import main

WRITER = """
import sys
from robokin.outputs import write_files
path, mark, rounds = sys.argv[1], sys.argv[2].encode(), int(sys.argv[3])
body = mark * 2_000_000
for k in range(rounds):
    write_files([(path, body + b"%d" % k)])
"""


def _complete(data: bytes) -> bool:
    head = data[:1]
    return (
        head in (b"A", b"B") and data[:2_000_000] == head * 2_000_000 and data[2_000_000:].isdigit()
    )


@pytest.mark.slow
def test_two_processes_writing_one_output_leave_one_complete_file(tmp_path):
    target = tmp_path / "out.bin"
    writers = [
        subprocess.Popen([sys.executable, "-c", WRITER, str(target), mark, "40"])
        for mark in ("A", "B")
    ]
    seen = 0
    while any(w.poll() is None for w in writers):
        if target.exists():
            assert _complete(target.read_bytes())  # a reader never sees a torn file
            seen += 1
        time.sleep(0.005)
    assert [w.returncode for w in writers] == [0, 0]
    assert _complete(target.read_bytes())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bin"]  # no .tmp, no .bak
    assert seen > 0


def test_sigterm_while_an_output_is_written_leaves_nothing(tmp_path, monkeypatch, capsys):
    """The command line turns SIGTERM into Terminated, and the writer rolls its files back."""
    import robokin.outputs as outputs

    real_write = outputs.os.fdopen

    def slow_open(fd, mode):  # the signal arrives while the temporary file is being written
        handle = real_write(fd, mode)
        os.kill(os.getpid(), signal.SIGTERM)
        return handle

    before = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(outputs.os, "fdopen", slow_open)
    try:
        code = main(["convert", "stanford", "-o", str(tmp_path / "arm.urdf")])
    finally:
        signal.signal(signal.SIGTERM, before)
    err = capsys.readouterr().err
    assert code == 143
    assert err.strip() == "robokin: convert stopped by SIGTERM"
    assert list(tmp_path.iterdir()) == []


def _default_handlers() -> None:
    """SIGINT and SIGTERM at Python's defaults (a background job starts with SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def test_an_ignored_sigint_stays_ignored(capsys):
    """A background job (a shell's ``&``) ignores SIGINT: so does the command it runs."""
    from robokin.cli import main as cli

    before = signal.getsignal(signal.SIGINT)
    seen = []
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        with pytest.MonkeyPatch.context() as m:
            from robokin.cli.commands import list as list_command

            def run(args):
                seen.append(signal.getsignal(signal.SIGINT))
                os.kill(os.getpid(), signal.SIGINT)  # ignored: the command goes on
                return 0

            m.setattr(list_command, "run", run)
            code = cli.main(["list"])
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)
    assert code == 0 and seen == [signal.SIG_IGN]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["INT", "TERM"])
def test_a_stopped_command_says_so_in_one_line_and_exits_128_plus_the_signal(
    signum, capsys, monkeypatch
):
    from robokin.cli import main as cli
    from robokin.cli.commands import list as list_command

    def stop(args):
        os.kill(os.getpid(), signum)  # the handler main installed raises at the next bytecode
        time.sleep(5)
        raise AssertionError("the signal did not stop the command")

    monkeypatch.setattr(list_command, "run", stop)  # build_parser binds each module's run
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        _default_handlers()  # as in a terminal's foreground, whatever started pytest
        code = cli.main(["list"])
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
    assert code == 128 + signum
    assert capsys.readouterr().err.strip() == f"robokin: list stopped by {signum.name}"


class _SignalInFinaliser:
    """Sends a signal from its ``__del__``: the stop raised there is dropped by Python."""

    def __init__(self, signum):
        self.signum = signum

    def __del__(self):
        os.kill(os.getpid(), self.signum)
        for _ in range(10_000):  # the handler runs here, inside __del__
            pass


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["INT", "TERM"])
def test_a_stop_swallowed_by_a_finaliser_still_stops_the_command_before_it_writes(
    signum, tmp_path, capsys, monkeypatch
):
    from robokin.cli import main as cli
    from robokin.cli.commands import convert

    run = convert.run

    def run_with_a_finaliser(args):
        holder = _SignalInFinaliser(signum)
        del holder  # "Exception ignored in ... __del__": the job runs on
        return run(args)

    monkeypatch.setattr(convert, "run", run_with_a_finaliser)
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        _default_handlers()  # as in a terminal's foreground, whatever started pytest
        defaults = {s: signal.getsignal(s) for s in before}
        code = cli.main(["convert", "stanford", "-o", str(tmp_path / "arm.urdf")])
        # nothing of the stop is left for the rest of the process
        assert stops.pending() is None
        assert {s: signal.getsignal(s) for s in before} == defaults
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
    assert code == 128 + signum
    assert capsys.readouterr().err.strip() == f"robokin: convert stopped by {signum.name}"
    assert list(tmp_path.iterdir()) == []
