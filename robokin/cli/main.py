"""The ``robokin`` command line: one module per subcommand.

Each module in :mod:`robokin.cli.commands` defines ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``. Errors a user can fix exit
with status 2 and one line ``robokin: error: <source>: <where>: <what>``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import signal
import sys

import robokin.cli.commands as commands_package
from robokin.errors import RobokinError, Terminated

VALUE_OPTIONS = ("--q", "--q0", "--T", "--xyz", "--rpy")  # options whose value may start with "-"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        self.exit(2, f"robokin: error: {self.prog}: {message}\n")


def _commands():
    mods = []
    for info in pkgutil.iter_modules(commands_package.__path__):
        mods.append(importlib.import_module(f"{commands_package.__name__}.{info.name}"))
    order = {
        name: k
        for k, name in enumerate(
            [
                "list",
                "show",
                "convert",
                "fk",
                "jacobian",
                "workspace",
                "redundancy",
                "calibrate",
                "simulate",
                "view",
                "dh-from-urdf",
                "demo",
            ]
        )
    }
    return sorted(mods, key=lambda m: (order.get(m.NAME, 99), m.NAME))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = _Parser(
        prog="robokin",
        description="DH tables to URDF, kinematics, workspace, "
        "redundancy, calibration and a meshcat viewer.",
    )
    from robokin import __version__

    parser.add_argument("--version", action="version", version=f"robokin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _commands():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        p.prog = f"robokin {mod.NAME}"
        mod.add_arguments(p)
        p.set_defaults(run=mod.run)
    return parser


def _join_values(argv: list[str]) -> list[str]:
    out, k = [], 0
    while k < len(argv):
        if argv[k] in VALUE_OPTIONS and k + 1 < len(argv):
            out.append(f"{argv[k]}={argv[k + 1]}")
            k += 2
        else:
            out.append(argv[k])
            k += 1
    return out


def _raise_terminated(signum, frame):
    raise Terminated(signum)


def _on_sigterm() -> None:
    """SIGTERM (``kill PID``) unwinds like Ctrl-C: outputs rolled back, workers stopped.

    Only in the main thread (signal handlers cannot be set elsewhere), and only
    while the default action is in place (an embedding program's own handler wins).
    """
    try:
        if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Exit status: 0 success, 1 a checked result that is not good enough (an IK
    target not solved, a fit far above the noise), 2 bad input, 130 after
    SIGINT (Ctrl-C), 143 after SIGTERM.
    """
    _on_sigterm()
    argv = _join_values(list(sys.argv[1:] if argv is None else argv))
    try:
        return _run(argv)
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM as Terminated: nothing left behind
        signum = stop.signum if isinstance(stop, Terminated) else signal.SIGINT
        command = next((a for a in argv if not a.startswith("-")), "robokin")[:40]
        print(f"robokin: {command} stopped by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)


def _run(argv: list[str]) -> int:
    """Parse and run one command (stops by a signal are :func:`main`'s business)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version and usage errors
        return int(exit_.code or 0)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except RobokinError as err:
        source = err.source or getattr(args, "source", None) or args.command
        parts = [str(source), err.where, err.what] if err.where else [str(source), err.what]
        line = ": ".join(str(p) for p in parts)
        line = " ".join(part.strip() for part in line.splitlines() if part.strip())  # one line
        print("robokin: error: " + line, file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except Exception as err:  # issue 16: a bug on some input is still one line, exit 2
        if os.environ.get("ROBOKIN_TRACEBACK"):
            raise
        source = getattr(args, "source", None) or args.command
        what = " ".join(str(err).split())[:200]
        print(
            f"robokin: error: {source}: internal error ({type(err).__name__}: {what}); "
            "set ROBOKIN_TRACEBACK=1 for the traceback and please report it",
            file=sys.stderr,
        )
        return 2


if __name__ == "__main__":
    sys.exit(main())
