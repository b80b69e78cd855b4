"""The IK section of ``robokin demo``: its configuration count and its progress."""

from __future__ import annotations

import io
import re
import time

import numpy as np
import pytest

import robokin
from robokin.cli.commands.demo import Progress
from robokin.ik import demo


def distinct_by_pairs(robot, sols) -> int:
    """Reference: the greedy count over every pair, one solution at a time."""
    revolute = [
        k
        for k, i in enumerate(robot.table.active_rows)
        if robot.table.rows[i - 1].joint == "revolute"
    ]
    kept = []
    for s in sols:
        d = [np.asarray(s) - k for k in kept]
        d = [
            np.where(np.isin(np.arange(robot.nq), revolute), (x + np.pi) % (2 * np.pi) - np.pi, x)
            for x in d
        ]
        if not any(np.abs(x).max() < demo.SAME for x in d):
            kept.append(np.asarray(s))
    return len(kept)


def test_ik_all_gives_one_solution_per_configuration_as_the_pairwise_definition(rng):
    """What the demo counts: ik_all's configurations equal the greedy pairwise count of
    every 2 pi copy (``copies=True``), and each configuration's copies are all listed."""
    robot = robokin.load("ur5")  # +-2 pi limits: many 2 pi copies inside them
    for _ in range(3):
        q = rng.uniform(robot.lower, robot.upper)
        T = robot.fk(q)
        every = robot.ik_all(T, copies=True)
        assert len(every) > 8  # copies present: the count has something to merge
        assert len(robot.ik_all(T)) == distinct_by_pairs(robot, every)


@pytest.mark.slow
def test_ik_section_reports_progress_per_arm(monkeypatch):
    from robokin import catalog

    monkeypatch.setattr(catalog, "names", lambda: ["planar_2r", "spherical"])
    seen = []
    text = demo.demo_section(None, progress=seen.append)
    assert seen == [
        "inverse kinematics: planar_2r (1/2)",
        "inverse kinematics: spherical (2/2)",
    ]
    assert "planar_2r" in text and "spherical" in text and "own q found 100%" in text


def test_progress_off_a_terminal_is_one_line_each():
    stream = io.StringIO()
    progress = Progress(stream, every=0)
    progress("building ur5 (1/2)")
    progress("building stanford (2/2)")
    progress.done()
    assert stream.getvalue() == (
        "robokin demo: building ur5 (1/2)\nrobokin demo: building stanford (2/2)\n"
    )


def test_progress_repeats_a_long_step_with_its_time():
    stream = io.StringIO()
    progress = Progress(stream, every=0.05)
    progress("workspace of planar_2r ...")
    time.sleep(0.5)
    progress.done()
    time.sleep(0.2)  # nothing after done
    progress.close()
    lines = stream.getvalue().splitlines()
    assert lines[0] == "robokin demo: workspace of planar_2r ..."
    assert len(lines) >= 3
    assert all(
        re.fullmatch(r"robokin demo: workspace of planar_2r \.\.\. \(\d+ s\)", x) for x in lines[1:]
    )
    assert len(stream.getvalue().splitlines()) == len(lines)
