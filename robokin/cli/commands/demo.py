"""``robokin demo``: the tour. Every catalog arm built, checked and shown."""

from __future__ import annotations

import inspect
import sys
import threading
import time
from pathlib import Path

import numpy as np

from robokin import catalog
from robokin.cli.common import write_output, write_outputs
from robokin.description import urdf_from_xacro_text, xacro_from_table
from robokin.description.urdf_cache import cached_urdf
from robokin.description.xacro_model import MACROS_FILE
from robokin.dh.transforms import frames_from_table
from robokin.errors import OptionalDependencyError, OutputError, RobokinError
from robokin.notes import CLOSED_FORMS

NAME = "demo"
HELP = "the tour: build every catalog arm, check it against the notes, calibrate, show"
EXAMPLES = [
    "robokin demo --no-view",
    "robokin demo --out /tmp/tour",
]
SAMPLES = 200  # random configurations per arm for the FK check


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument(
        "--out",
        default="robokin-demo",
        metavar="DIR",
        help="folder for the generated files (default: ./robokin-demo)",
    )
    parser.add_argument(
        "--no-view", action="store_true", help="do not serve the meshcat viewer at the end"
    )


def build_and_check(name: str, out: Path, rng: np.random.Generator) -> dict:
    """Write an arm's xacro and URDF into ``out`` and measure its FK deviation.

    The deviation is the largest entry of |T_robokin - T_reference| over random
    configurations within the limits: the reference is the notes' closed form
    where the notes give one (eqs 67-83, corrected), else the DH product.
    """
    import robokin

    table = catalog.load_table(name)
    xacro_text = xacro_from_table(table, include=MACROS_FILE.name)
    urdf = cached_urdf(xacro_from_table(table), lambda text: urdf_from_xacro_text(text, name))
    urdf_path = out / "urdf" / f"{name}.urdf"
    write_outputs(
        [(out / "xacro" / f"{name}.urdf.xacro", xacro_text), (urdf_path, urdf)], announce=False
    )
    robot = robokin.load(urdf_path) if not table.is_closed_chain else robokin.load(name)
    if name in CLOSED_FORMS:
        equation, closed_form = CLOSED_FORMS[name]
        reference = f"eq ({equation})"
    else:
        reference = "DH product"
    deviation = 0.0
    lower, upper = table.lower_limits(), table.upper_limits()
    for _ in range(SAMPLES):
        q = rng.uniform(lower, upper)
        if name in CLOSED_FORMS:
            frame, T = closed_form(table, q)
        else:
            frame, T = "tool0", frames_from_table(table, q)["tool0"]
        deviation = max(deviation, float(np.abs(robot.fk(q, frame) - T).max()))
    return {
        "arm": name,
        "convention": table.convention,
        "joints": table.nq,
        "urdf": str(urdf_path),
        "reference": reference,
        "deviation": deviation,
    }


def _print_table(rows: list[dict]) -> None:
    headers = ("arm", "conv", "joints", "URDF", "checked against", "max FK dev")
    cells = [
        (
            r["arm"],
            r["convention"],
            str(r["joints"]),
            r["urdf"],
            r["reference"],
            "-" if r["deviation"] != r["deviation"] else f"{r['deviation']:.1e}",
        )
        for r in rows
    ]
    widths = [max(len(h), *(len(c[k]) for c in cells)) for k, h in enumerate(headers)]
    line = "  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True))
    print(line)
    print("-" * len(line))
    for c in cells:
        print("  ".join(v.ljust(w) for v, w in zip(c, widths, strict=True)))


def run(args) -> int:  # noqa: D103
    out = Path(args.out)
    try:
        (out / "xacro").mkdir(parents=True, exist_ok=True)
        (out / "urdf").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(
            f"cannot make the folder ({err.strerror or err})", source=str(out)
        ) from err
    write_output(out / "xacro" / MACROS_FILE.name, MACROS_FILE.read_text(), announce=False)
    rng = np.random.default_rng(0)
    names = catalog.names()
    print(
        f"robokin demo: building {len(names)} catalog arms into {out}/ "
        f"and checking FK at {SAMPLES} random configurations each",
        flush=True,
    )
    progress = Progress()
    try:
        return _tour(names, out, rng, progress, serve=not args.no_view)
    finally:
        progress.close()


def _tour(names, out: Path, rng, progress, serve: bool) -> int:
    """Build and check every arm, run the sections, write (and serve) the viewer page."""
    rows, failed = [], []
    start = time.perf_counter()
    for k, name in enumerate(names, 1):
        progress(f"building {name} ({k}/{len(names)})")
        try:
            rows.append(build_and_check(name, out, rng))
        except RobokinError as err:
            failed.append(name)
            rows.append(
                {
                    "arm": name,
                    "convention": "?",
                    "joints": "?",
                    "urdf": "-",
                    "reference": f"FAILED: {err.what}"[:70],
                    "deviation": float("nan"),
                }
            )
    progress.done()
    print()
    _print_table(rows)
    worst = max((r["deviation"] for r in rows if r["arm"] not in failed), default=0.0)
    print(
        f"\n{len(rows) - len(failed)} of {len(rows)} arms built and checked in "
        f"{time.perf_counter() - start:.1f} s; worst FK deviation {worst:.1e} (tolerance 1e-12)"
    )
    status = 0 if worst < 1e-12 and not failed else 1
    for label, section in _sections():
        print(flush=True)
        progress(f"{label} ...")
        if "progress" in inspect.signature(section).parameters:
            summary = section(out, progress=progress)
        else:
            summary = section(out)
        progress.done()
        if isinstance(summary, str):
            print(summary, flush=True)
    _view(names, out, serve=serve, progress=progress)
    return status


class Progress:
    """Progress on stderr: one line rewritten in place on a terminal, else one line each.

    A step still running after ``every`` seconds is repeated with its elapsed
    time (from a daemon thread), so the demo is never silent for longer.
    """

    def __init__(self, stream=None, every: float = 1.5):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every = every
        self._lock = threading.Lock()
        self._step: tuple[str, float] | None = None
        self._shown = 0.0
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None

    def __call__(self, message: str) -> None:
        """Show ``message`` (the step about to run)."""
        with self._lock:
            self._step = (message, time.perf_counter())
            self._show(message)
        if self._thread is None and self.every > 0:
            self._thread = threading.Thread(target=self._repeat, daemon=True)
            self._thread.start()

    def _show(self, text: str) -> None:
        if self.tty:
            print(f"\r  {text[:70]:<72}", end="", file=self.stream, flush=True)
        else:
            print(f"robokin demo: {text}", file=self.stream, flush=True)
        self._shown = time.perf_counter()

    def _repeat(self) -> None:
        while not self._wake.wait(min(0.25, self.every / 2)):
            with self._lock:
                now = time.perf_counter()
                if self._step is not None and now - self._shown >= self.every:
                    message, start = self._step
                    self._show(f"{message} ({now - start:.0f} s)")

    def done(self) -> None:
        """The step finished: clear the line on a terminal."""
        with self._lock:
            self._step = None
            if self.tty:
                print("\r" + " " * 76 + "\r", end="", file=self.stream, flush=True)

    def close(self) -> None:
        """Stop repeating."""
        self.done()
        self._wake.set()


def _sections():
    """Later parts of the tour (inverse kinematics, workspace, calibration)."""
    import importlib

    found = []
    for module, label in (
        ("robokin.ik", "inverse kinematics"),
        ("robokin.analysis", "workspace and redundancy"),
        ("robokin.calibration", "calibration"),
    ):
        try:
            mod = importlib.import_module(module)
        except ImportError:
            continue
        if hasattr(mod, "demo_section"):
            found.append((label, mod.demo_section))
    return found


def _view(names, out: Path, serve: bool, progress=None) -> None:
    """Write every arm into one standalone page; then serve it live unless told not to."""
    import robokin

    progress = progress or Progress()
    progress("writing the viewer page of every arm ...")
    from robokin import viewer

    robots = [robokin.load(name) for name in names]
    page = out / "catalog.html"
    try:
        viewer.write_catalog_html(robots, page)
    except OptionalDependencyError as err:
        progress.done()
        print(f"\nviewer skipped: {err.what}")
        return
    progress.done()
    print()
    print(f"viewer: every arm in one standalone page: {page} (open it from file://)")
    if serve:
        print("viewer: serving live on 127.0.0.1; Ctrl-C stops (robokin demo --no-view skips this)")
        viewer.serve_catalog(robots)
