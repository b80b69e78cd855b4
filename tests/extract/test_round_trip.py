"""Table -> URDF -> table -> URDF: the extracted tables keep the FK and the q.

On every open-chain catalog arm and on seeded random tables (both conventions,
revolute, prismatic and fixed rows, special twists that make parallel,
anti-parallel and intersecting axes, base and tool poses).
"""

import math

import numpy as np
import pytest
from fk_compare import max_fk_error, robot_of, urdf_of

from robokin import catalog
from robokin.dh import DHRow, DHTable, Pose
from robokin.extract import table_from_urdf_text

TOL = 1e-9
SPECIAL = [0.0, math.pi / 2, -math.pi / 2, math.pi]


def _q_map(original, extracted):
    """Index into the original q of each extracted row (rows are named joint_i)."""
    active = list(original.active_rows)
    return [
        active.index(int(extracted.rows[i - 1].label.split("_")[1])) for i in extracted.active_rows
    ]


def _fk_gap(original, extracted, rng, samples=40):
    a, b = robot_of(original), robot_of(extracted)
    index = _q_map(original, extracted)
    worst = 0.0
    for _ in range(samples):
        q = rng.uniform(original.lower_limits(), original.upper_limits())
        worst = max(worst, float(np.abs(a.fk(q) - b.fk(q[index])).max()))
    return worst


def _round_trip(table, convention, rng):
    urdf = urdf_of(table)
    first = table_from_urdf_text(urdf, base="base_link", tip="tool0", convention=convention)
    assert max_fk_error(urdf, first, "base_link", "tool0", rng) < TOL
    assert _fk_gap(table, first, rng) < TOL
    # and once more, from the URDF of the extracted table
    urdf2 = urdf_of(first)
    second = table_from_urdf_text(urdf2, base="base_link", tip="tool0", convention=convention)
    assert _fk_gap(first, second, rng) < TOL
    return first


def _open_chain(name):
    table = catalog.load_table(name)
    if table.is_closed_chain:
        pytest.skip(
            f"{name} is a closed chain: its passive joints are not independent, "
            "so a serial DH table of its URDF would not have the same q"
        )
    return table


@pytest.mark.parametrize("convention", ["dh", "mdh"])
@pytest.mark.parametrize("name", catalog.names())
@pytest.mark.slow
def test_catalog_arm_round_trip(name, convention):
    table = _open_chain(name)
    first = _round_trip(table, convention, np.random.default_rng(11))
    assert first.nq == table.nq


def _random_value(rng, scale):
    return 0.0 if rng.random() < 0.3 else float(rng.uniform(-scale, scale))


def random_table(rng, k):
    convention = ("dh", "mdh")[k % 2]
    rows = []
    for _ in range(int(rng.integers(1, 8))):
        kind = rng.choice(["revolute", "revolute", "prismatic", "fixed"])
        alpha = float(rng.choice(SPECIAL)) if rng.random() < 0.6 else float(rng.uniform(-3, 3))
        limits = {"revolute": (-math.pi, math.pi), "prismatic": (-0.2, 0.4), "fixed": (None, None)}[
            kind
        ]
        rows.append(
            DHRow(
                alpha=alpha,
                a=_random_value(rng, 0.5),
                d=_random_value(rng, 0.5),
                theta=_random_value(rng, 3.0),
                joint=kind,
                lower=limits[0],
                upper=limits[1],
                parent=len(rows),
            )
        )
    if not any(r.is_moving for r in rows):
        rows[0] = DHRow(
            alpha=rows[0].alpha,
            a=rows[0].a,
            d=rows[0].d,
            theta=rows[0].theta,
            lower=-math.pi,
            upper=math.pi,
        )

    def pose():
        if rng.random() < 0.3:
            return Pose()
        return Pose(xyz=tuple(rng.uniform(-0.5, 0.5, 3)), rpy=tuple(rng.uniform(-3, 3, 3)))

    return DHTable(
        name=f"random_{k}", convention=convention, rows=tuple(rows), base=pose(), tool=pose()
    )


@pytest.mark.parametrize("k", range(40))
@pytest.mark.slow
def test_random_table_round_trip(k):
    rng = np.random.default_rng(1000 + k)
    table = random_table(rng, k)
    for convention in ("dh", "mdh"):
        first = _round_trip(table, convention, rng)
        assert first.nq == table.nq
        assert [r.joint for r in first.rows] == [table.rows[i - 1].joint for i in table.active_rows]


def test_random_tables_cover_the_hard_cases():
    """The random tables above do contain prismatic and fixed rows, parallel
    (alpha 0), anti-parallel (alpha pi) and intersecting (a 0) consecutive axes."""
    seen = set()
    for k in range(40):
        table = random_table(np.random.default_rng(1000 + k), k)
        for r in table.rows:
            seen.add(r.joint)
            if r.alpha == 0:
                seen.add("parallel")
            if r.alpha == math.pi:
                seen.add("anti-parallel")
            if r.a == 0:
                seen.add("a=0")
        if not table.base.is_identity:
            seen.add("base")
    assert seen >= {"revolute", "prismatic", "fixed", "parallel", "anti-parallel", "a=0", "base"}


def test_a_broken_extraction_would_be_seen():
    """The FK comparison is not vacuous: a table with one wrong number fails it."""
    table = catalog.load_table("ur5")
    rows = list(table.rows)
    rows[2] = DHRow(
        alpha=rows[2].alpha,
        a=rows[2].a + 1e-6,
        d=rows[2].d,
        theta=rows[2].theta,
        lower=rows[2].lower,
        upper=rows[2].upper,
        label="joint_3",
        parent=2,
    )
    wrong = table.with_rows(
        [DHRow(**{**r.__dict__, "label": f"joint_{i}"}) for i, r in enumerate(rows, 1)]
    )
    assert _fk_gap(table, wrong, np.random.default_rng(0)) > 1e-7
