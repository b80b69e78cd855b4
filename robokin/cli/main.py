"""The ``robokin`` command line: one module per subcommand.

Each module in :mod:`robokin.cli.commands` defines ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``. Errors a user can fix exit
with status 2 and one line ``robokin: error: <source>: <where>: <what>``.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import pkgutil
import signal
import sys
import warnings

import robokin.cli.commands as commands_package
from robokin import stops
from robokin.errors import RobokinError, Terminated

VALUE_OPTIONS = ("--q", "--q0", "--T", "--xyz", "--rpy")  # options whose value may start with "-"


PREFIX = "robokin: error: "


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line with the one ``robokin: error:`` prefix."""

    def error(self, message: str):  # one line, no usage dump
        self.exit(2, PREFIX + usage_error_line(self, message) + "\n")


def usage_error_line(parser: argparse.ArgumentParser, message: str) -> str:
    """The text after ``robokin: error:`` for an argparse error of ``parser``.

    A subcommand's errors name the subcommand (``fk: ...``); unknown options
    get a "did you mean" from the options of the command they were given to.
    """
    command = parser.prog.removeprefix("robokin").strip()
    message = " ".join(message.split())
    head = "unrecognized arguments: "
    if message.startswith(head):
        words = message[len(head) :].split()
        hints = [hint for word in words if (hint := option_hint(parser, word))]
        if hints:
            message += " (" + "; ".join(hints) + ")"
    return f"{command}: {message}" if command else message


def option_hint(parser: argparse.ArgumentParser, word: str) -> str | None:
    """``did you mean --frame?`` for a misspelt option ``word`` of ``parser``, else None."""
    if not word.startswith("-"):
        return None
    option = word.split("=", 1)[0]
    known = [s for action in parser._actions for s in action.option_strings]
    close = difflib.get_close_matches(option, known, n=2, cutoff=0.6)
    return f"{option}: did you mean {' or '.join(close)}?" if close else None


def command_hint(word: str, names: list[str]) -> str:
    """The error line for an unknown command ``word``, with the closest names."""
    close = difflib.get_close_matches(word, names, n=2, cutoff=0.5)
    hint = f"did you mean {' or '.join(close)}? " if close else ""
    return f"unknown command {word[:40]!r}; {hint}commands: {', '.join(names)} (robokin --help)"


ORDER = [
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


def command_names() -> list[str]:
    """Every command's name, from the module files of :mod:`robokin.cli.commands` (no import).

    A command module ``plan_poses.py`` is the command ``plan-poses`` (its ``NAME``).
    """
    found = pkgutil.iter_modules(commands_package.__path__)
    names = [info.name.replace("_", "-") for info in found]
    order = {name: k for k, name in enumerate(ORDER)}
    return sorted(names, key=lambda name: (order.get(name, 99), name))


def command_module(name: str):
    """The module of the command ``name`` (imported now)."""
    return importlib.import_module(f"{commands_package.__name__}.{name.replace('-', '_')}")


def _commands():
    return [command_module(name) for name in command_names()]


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every subcommand.

    Args:
        only: Import and set up this command alone; the others are listed by
            name with no options (a single query then imports only what its
            command needs). None: every command, with its help line.
    """
    parser = _Parser(
        prog="robokin",
        description="DH tables to URDF, kinematics, workspace, "
        "redundancy, calibration and a meshcat viewer.",
    )
    from robokin import __version__

    parser.add_argument("--version", action="version", version=f"robokin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in command_names():
        if only is not None and name != only:
            sub.add_parser(name)
            continue
        mod = command_module(name)
        p = sub.add_parser(
            mod.NAME,
            help=mod.HELP,
            description=mod.HELP,
            epilog=examples_epilog(mod),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        p.prog = f"robokin {mod.NAME}"
        mod.add_arguments(p)
        p.set_defaults(run=mod.run)
    return parser


# Examples of commands whose modules do not (yet) carry an EXAMPLES list.
_EXAMPLES = {
    "calibrate": [
        "robokin simulate stanford --poses 40 --noise 1e-4 -o meas.csv --truth truth.yaml",
        "robokin calibrate stanford meas.csv -o calibrated.yaml --report report.json",
        "robokin calibrate stanford meas.csv --identify dh,base,tool -o cal.yaml "
        "--validate held.csv",
    ],
    "accuracy": [
        "robokin accuracy --plan --center 0.5,0,0.4 --side 0.2 -o positions.csv",
        "robokin accuracy meas.csv --json",
        "robokin accuracy --predict puma560 --q 0,0.5,-0.5,0,0.5,0 --sigma-q 1e-4",
    ],
    "export": [
        "robokin export parallelogram --format mjcf --actuators -o parallelogram.xml",
        "robokin export stanford --format ros2 -o stanford_description",
    ],
    "plan-poses": [
        "robokin plan-poses stanford --poses 30 -o poses.csv",
        "robokin plan-poses puma560 --poses 40 --criterion D --json -o poses.csv",
    ],
}


def examples_epilog(mod) -> str | None:
    """The ``examples:`` block that ends a command's ``--help`` (from ``mod.EXAMPLES``)."""
    lines = getattr(mod, "EXAMPLES", None) or _EXAMPLES.get(mod.NAME)
    if not lines:
        return None
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def _unknown_command(argv: list[str], names: list[str]) -> str | None:
    """The error line when the first word of argv is not a command, else None."""
    if not argv or argv[0].startswith("-"):
        return None
    return None if argv[0] in names else command_hint(argv[0], names)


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


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings of robokin as one ``robokin: warning:`` line; others as Python shows them."""
    if category.__module__.startswith("robokin"):
        print(f"robokin: warning: {message}", file=sys.stderr)
    else:
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _announce_source(args) -> None:
    """Say which file a robot name of example-robot-data stands for (catalog names are quiet)."""
    source = getattr(args, "source", None)
    if not isinstance(source, str):
        return
    from robokin import robots_by_name

    path = robots_by_name.resolve(source)
    if path is not source:
        print(f"robokin: note: {source}: {robots_by_name.SOURCE} {path}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Exit status: 0 success, 1 a checked result that is not good enough (an IK
    target not solved, a fit far above the noise), 2 bad input, 130 after
    SIGINT (Ctrl-C), 143 after SIGTERM.

    As the program (``argv`` None), a process whose worker pool was killed
    (a stop or an error mid-job) leaves with ``os._exit`` once its outputs are
    rolled back and its line printed: CPython 3.11's exit handler for process
    pools can otherwise hang joining the pool's manager thread (CPython issue
    94777) or print a traceback racing its close.
    """
    status = _main(argv)
    if argv is None and stops.pool_killed():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status


def _main(argv: list[str] | None) -> int:
    previous = stops.install()  # SIGTERM unwinds like Ctrl-C: outputs rolled back, workers stopped
    argv = _join_values(list(sys.argv[1:] if argv is None else argv))
    try:
        status = _run(argv)
        stops.check_stop()  # a stop that landed in a finaliser was swallowed there
        return status
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM as Terminated: nothing left behind
        signum = stop.signum if isinstance(stop, Terminated) else signal.SIGINT
        command = next((a for a in argv if not a.startswith("-")), "robokin")[:40]
        print(f"robokin: {command} stopped by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)
    finally:
        stops.restore(previous)


def _run(argv: list[str]) -> int:
    """Parse and run one command (stops by a signal are :func:`main`'s business)."""
    names = command_names()
    unknown = _unknown_command(argv, names)
    if unknown:
        print(PREFIX + unknown, file=sys.stderr)
        return 2
    # a command given: only its module is imported (`robokin --help` imports them all)
    parser = build_parser(only=argv[0] if argv and argv[0] in names else None)
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:  # reported by the command's parser, which knows its options
            sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
            owner = sub.choices.get(args.command, parser)
            owner.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exit_:  # --help, --version and usage errors
        return int(exit_.code or 0)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    _announce_source(args)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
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
