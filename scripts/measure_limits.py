"""Time and memory of the largest accepted inputs at each limit (docs/security.md).

Writes the inputs into a temporary folder, runs each command under
``/usr/bin/time -v`` and prints a Markdown table (wall time, maximum resident
set size). Usage: ``python scripts/measure_limits.py [--quick]`` (``--quick``
skips the calibration and workspace runs, which take minutes).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from robokin import limits as L


def table_text() -> str:
    """256 rows (MAX_MOVING_JOINTS moving), padded with a comment to MAX_TABLE_BYTES."""
    rows = [
        f"  - {{alpha: 0.1, a: 0.01, d: 0.01, theta: 0, "
        f"joint: {'revolute' if i < L.MAX_MOVING_JOINTS else 'fixed'}}}\n"
        for i in range(256)
    ]
    text = "name: big\nconvention: dh\nlinks:\n" + "".join(rows)
    return "#" + "x" * (L.MAX_TABLE_BYTES - len(text) - 12) + "\n" + text


def urdf_text(n_moving: int, n_fixed: int, pad_to: int = 0) -> str:
    """A chain of moving then fixed joints, optionally padded with a comment."""
    parts = ['<robot name="c"><link name="l0"/>']
    for i in range(1, n_moving + n_fixed + 1):
        kind = "revolute" if i <= n_moving else "fixed"
        parts.append(
            f'<link name="l{i}"/><joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 0.01" rpy="0.1 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        )
    text = "".join(parts) + "</robot>\n"
    if pad_to:
        text = "<!--" + "x" * (pad_to - len(text) - 10) + "-->\n" + text
    return text


def measure(argv: list[str], cwd: Path) -> tuple[int, str, int]:
    """(exit status, wall time, max RSS in MB) of one command."""
    proc = subprocess.run(
        ["/usr/bin/time", "-v", *argv], cwd=cwd, capture_output=True, text=True, check=False
    )
    wall = re.search(r"Elapsed \(wall clock\) time.*: (\S+)", proc.stderr).group(1)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr).group(1))
    return proc.returncode, wall, rss // 1024


def main() -> None:  # noqa: D103
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    d = Path(tempfile.mkdtemp(prefix="robokin-limits-"))
    (d / "table_max.yaml").write_text(table_text())
    (d / "urdf_128.urdf").write_text(urdf_text(L.MAX_MOVING_JOINTS, 0))
    (d / "urdf_max.urdf").write_text(
        urdf_text(L.MAX_MOVING_JOINTS, L.MAX_JOINTS - L.MAX_MOVING_JOINTS, L.MAX_URDF_BYTES)
    )
    (d / "urdf_1024.urdf").write_text(urdf_text(6, L.MAX_JOINTS - 6))
    (d / "chain5000.urdf").write_text(urdf_text(5000, 0))
    rng = np.random.default_rng(0)
    Q = rng.uniform(-1, 1, (L.MAX_CSV_ROWS, 2))
    np.savetxt(d / "traj.csv", Q, delimiter=",", header="q1,q2", comments="")
    for name in ("zero.yaml", "zero.urdf", "zero.csv"):
        os.symlink("/dev/zero", d / name)
    q128 = ",".join(["0"] * L.MAX_MOVING_JOINTS)
    runs = [
        ("baseline", ["robokin", "fk", "planar_2r", "--q", "0,0"]),
        ("table at MAX_TABLE_BYTES", ["robokin", "show", "table_max.yaml", "--json"]),
        ("table at MAX_TABLE_BYTES", ["robokin", "fk", "table_max.yaml", "--q", q128]),
        ("URDF, MAX_MOVING_JOINTS", ["robokin", "fk", "urdf_128.urdf", "--q", q128]),
        ("URDF at MAX_URDF_BYTES, MAX_JOINTS", ["robokin", "fk", "urdf_max.urdf", "--q", q128]),
        ("URDF, MAX_JOINTS", ["robokin", "dh-from-urdf", "urdf_1024.urdf", "-o", "t.yaml"]),
        (
            "simulate, MAX_POSES",
            [
                "robokin",
                "simulate",
                "stanford",
                "--poses",
                str(L.MAX_POSES),
                "--noise",
                "1e-5",
                "--pose",
                "-o",
                "meas.csv",
            ],
        ),
        (
            "view, MAX_CSV_ROWS",
            ["robokin", "view", "planar_2r", "--trajectory", "traj.csv", "--html", "traj.html"],
        ),
    ]
    if not args.quick:
        runs += [
            (
                "calibrate, MAX_CSV_ROWS",
                ["robokin", "calibrate", "stanford", "meas.csv", "-o", "cal.yaml"],
            ),
            (
                "workspace, MAX_SAMPLES",
                ["robokin", "workspace", "stanford", "--samples", str(L.MAX_SAMPLES), "--json"],
            ),
        ]
    runs += [
        ("/dev/zero table (refused)", ["robokin", "show", "zero.yaml"]),
        ("/dev/zero URDF (refused)", ["robokin", "fk", "zero.urdf", "--q", "0"]),
        ("/dev/zero CSV (refused)", ["robokin", "calibrate", "planar_2r", "zero.csv", "-o", "x"]),
        ("5000-joint URDF (refused)", ["robokin", "fk", "chain5000.urdf", "--q", "0"]),
    ]
    print("| input | command | exit | time | memory |\n| --- | --- | --- | --- | --- |")
    for label, argv in runs:
        code, wall, mb = measure(argv, d)
        shown = " ".join(a if len(a) < 40 else f"{a[:10]}...({len(a)} chars)" for a in argv)
        print(f"| {label} | `{shown}` | {code} | {wall} | {mb} MB |", flush=True)
    shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    main()
