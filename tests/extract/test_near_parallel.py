"""Nearly parallel axes (1e-10 .. 1e-6 rad) give Hayati rows of arm-sized numbers."""

import numpy as np
import pytest
from fk_compare import max_fk_error
from test_edge_cases import joint, robot

from robokin.extract import table_from_urdf_text

TILTS = [1e-10, 3e-10, 1e-9, 1e-8, 1e-7, 1e-6]


def near_parallel_arm(tilt, rng):
    """A 5-joint arm: joints 2, 3, 4 (y axes, as a PUMA's shoulder and elbow) tilted by ``tilt``."""
    rpy = [(rng.uniform(-1, 1) * tilt, 0, rng.uniform(-1, 1) * tilt) for _ in range(3)]
    fmt = [" ".join(repr(float(v)) for v in r) for r in rpy]
    return robot(
        joint("j1", "revolute", "l0", "l1", "0 0 0.3"),
        joint("j2", "revolute", "l1", "l2", "0 0.1 0.2", fmt[0], axis="0 1 0"),
        joint("j3", "revolute", "l2", "l3", "0.43 0 0", fmt[1], axis="0 1 0"),
        joint("j4", "revolute", "l3", "l4", "0.40 -0.05 0.02", fmt[2], axis="0 1 0"),
        joint("j5", "revolute", "l4", "l5", "0.1 0 0", axis="1 0 0"),
        joint("tip", "fixed", "l5", "l6", "0.05 0 0.01"),
    )


@pytest.mark.parametrize("convention", ["dh", "mdh"])
@pytest.mark.parametrize("tilt", TILTS)
def test_near_parallel_axes_reproduce_fk_with_arm_sized_numbers(tilt, convention):
    rng = np.random.default_rng(int(tilt * 1e12) % 1000 + (convention == "mdh"))
    urdf = near_parallel_arm(tilt, rng)
    table = table_from_urdf_text(urdf, convention=convention)
    reach = 0.3 + 0.2 + 0.1 + 0.43 + 0.40 + 0.1 + 0.05 + 0.1  # the sum of the offsets [m]
    for row in table.rows:
        assert abs(row.a) < 10 * reach and abs(row.d) < 10 * reach, row
    assert max(np.hypot(*table.base.xyz[:2]), abs(table.base.xyz[2])) < 10 * reach
    assert np.linalg.norm(table.tool.xyz) < 10 * reach
    if tilt >= 1e-9:  # below PARALLEL_TOL-sized tilts the rows may stay plain
        assert any(r.beta for r in table.rows)
    assert max_fk_error(urdf, table, "l0", "l6", rng, samples=30) < 1e-9


def test_hayati_rows_sit_between_the_nearly_parallel_axes():
    rng = np.random.default_rng(3)
    urdf = near_parallel_arm(1e-7, rng)
    dh = table_from_urdf_text(urdf, convention="dh")
    mdh = table_from_urdf_text(urdf, convention="mdh")
    # axes 2-3 and 3-4 nearly parallel: dh rows 2, 3 (z_1 -> z_2, z_2 -> z_3); mdh rows 3, 4
    assert {i for i, r in enumerate(dh.rows, 1) if r.beta} <= {2, 3}
    assert {i for i, r in enumerate(mdh.rows, 1) if r.beta} <= {3, 4}
    for row in [*dh.rows, *mdh.rows]:
        assert abs(row.beta) < 1e-5
