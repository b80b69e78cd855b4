"""Hand-written URDFs for the cases that break extractors, and bad input."""

import math

import numpy as np
import pytest
from fk_compare import max_fk_error

from robokin.errors import DescriptionError, FrameNotFound, RobokinError
from robokin.extract import table_from_urdf, table_from_urdf_text


def joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis="0 0 1", limit=True, extra=""):
    lim = '<limit lower="-0.5" upper="0.7" effort="1" velocity="1"/>' if limit else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
        f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
        f"{lim}{extra}</joint>"
    )


def robot(*joints, links=None):
    names = links or sorted({part.split('"')[1] for j in joints for part in j.split("link=")[1:]})
    return (
        '<robot name="edge">'
        + "".join(f'<link name="{n}"/>' for n in names)
        + "".join(joints)
        + "</robot>"
    )


AXES = {
    "negative_axes": robot(
        joint("j1", "revolute", "l0", "l1", "0.1 0 0.2", axis="0 0 -1"),
        joint("j2", "revolute", "l1", "l2", "0 0.3 0", "0.3 0.2 0.1", axis="0 -1 0"),
        joint("j3", "prismatic", "l2", "l3", "0.2 0 0", axis="-1 0 0"),
        joint("j4", "fixed", "l3", "l4", "0.1 0.1 0.1", "1 2 3"),
    ),
    "arbitrary_unit_axes": robot(
        joint("j1", "revolute", "l0", "l1", "0 0 0.1", axis="0.6 0 0.8"),
        joint("j2", "revolute", "l1", "l2", "0.2 0.1 0", "0.5 -0.4 1.2", axis="0.48 0.6 0.64"),
        joint("j3", "revolute", "l2", "l3", "0 0.3 0.1", axis="0 0.28 -0.96"),
    ),
    "parallel_and_antiparallel": robot(
        joint("j1", "revolute", "l0", "l1", "0 0 0.3"),
        joint("j2", "revolute", "l1", "l2", "0.5 0 0.2"),
        joint("j3", "revolute", "l2", "l3", "0.4 0.1 -0.1", axis="0 0 -1"),
        joint("j4", "revolute", "l3", "l4", "0.3 0 0.05", "3.141592653589793 0 0"),
    ),
    "nearly_parallel": robot(  # ~1e-4 rad off parallel: a far common normal, still exact
        joint("j1", "revolute", "l0", "l1", "0 0 0.3"),
        joint("j2", "revolute", "l1", "l2", "0.5 0 0.2", "3.1415 0 0"),
        joint("j3", "revolute", "l2", "l3", "0.4 0.1 0.1", "0 1e-4 0"),
    ),
    "intersecting_and_coincident": robot(
        joint("j1", "revolute", "l0", "l1", "0 0 0.3"),
        joint("j2", "revolute", "l1", "l2", "0 0 0.2", "1.5707963267948966 0 0"),
        joint("j3", "revolute", "l2", "l3", "0 0 0.0", "0 1.5707963267948966 0"),
        joint("j4", "revolute", "l3", "l4", "0 0 0.4", axis="0 0 1"),
        joint("j5", "revolute", "l4", "l5", "0 0 0.1", axis="0 0 -1"),
    ),
    "fixed_joints_between_and_continuous": robot(
        joint("f0", "fixed", "w", "l0", "0 0 1", "0 0 1"),
        joint("j1", "continuous", "l0", "l1", "0 0 0.3", limit=False),
        joint("f1", "fixed", "l1", "m1", "0.2 0 0", "0.3 0.4 0.5"),
        joint("f2", "fixed", "m1", "m2", "0 0.1 0", "0 0 -0.5"),
        joint("j2", "prismatic", "m2", "l2", "0 0 0.1", axis="0 1 0"),
        joint("j3", "revolute", "l2", "l3", "0.1 0 0", axis="1 0 0"),
        joint("f3", "fixed", "l3", "tip", "0 0 0.2", "0.1 0.2 0.3"),
    ),
}
TIPS = {
    "negative_axes": "l4",
    "nearly_parallel": "l3",
    "arbitrary_unit_axes": "l3",
    "parallel_and_antiparallel": "l4",
    "intersecting_and_coincident": "l5",
    "fixed_joints_between_and_continuous": "tip",
}


@pytest.mark.parametrize("convention", ["dh", "mdh"])
@pytest.mark.parametrize("case", sorted(AXES))
@pytest.mark.slow
def test_exact_fk_with_same_q(case, convention):
    urdf = AXES[case]
    table = table_from_urdf_text(urdf, convention=convention)
    assert table.rows[-1].label is not None
    base = "w" if case.startswith("fixed") else "l0"
    err = max_fk_error(urdf, table, base, TIPS[case], np.random.default_rng(7), samples=100)
    assert err < 1e-9


def test_default_base_and_tip_are_root_and_deepest_leaf():
    table = table_from_urdf_text(AXES["fixed_joints_between_and_continuous"])
    assert "base w, tip tip" in table.description
    assert [r.joint for r in table.rows] == ["revolute", "prismatic", "revolute"]


def test_continuous_joint_limits_are_a_full_turn():
    table = table_from_urdf_text(AXES["fixed_joints_between_and_continuous"])
    assert (table.rows[0].lower, table.rows[0].upper) == (-math.pi, math.pi)
    assert (table.rows[1].lower, table.rows[1].upper) == (-0.5, 0.7)


def test_parallel_axes_get_d_zero_and_antiparallel_alpha_pi():
    table = table_from_urdf_text(AXES["parallel_and_antiparallel"], convention="dh")
    r1, r2 = table.rows[0], table.rows[1]
    assert r1.d == 0.0 and r1.alpha == 0.0 and abs(r1.a) == pytest.approx(0.5)
    assert abs(abs(r2.alpha) - math.pi) < 1e-12 and r2.d == 0.0
    mdh = table_from_urdf_text(AXES["parallel_and_antiparallel"], convention="mdh")
    assert mdh.rows[1].d == 0.0 and mdh.rows[2].d == 0.0


def test_intersecting_axes_get_a_zero():
    table = table_from_urdf_text(AXES["intersecting_and_coincident"], convention="dh")
    assert table.rows[1].a == 0.0 and table.rows[2].a == 0.0


def test_mimic_joint_on_the_chain_is_rejected():
    urdf = robot(
        joint("j1", "revolute", "l0", "l1"),
        joint("j2", "revolute", "l1", "l2", extra='<mimic joint="j1"/>'),
    )
    with pytest.raises(DescriptionError, match="mimics joint 'j1'"):
        table_from_urdf_text(urdf)


def test_mimic_joint_off_the_chain_is_ignored():
    urdf = robot(
        joint("j1", "revolute", "l0", "l1"),
        joint("j2", "revolute", "l1", "l2"),
        joint("m", "revolute", "l1", "finger", extra='<mimic joint="j1"/>'),
    )
    assert table_from_urdf_text(urdf, tip="l2").nq == 2


@pytest.mark.parametrize(
    ("urdf", "kwargs", "error", "match"),
    [
        ("<robot name='x'><link name='a'/></robot>", {}, DescriptionError, "no links below"),
        ("<robt/>", {}, DescriptionError, "not a URDF"),
        ("not xml at all", {}, DescriptionError, "not XML"),
        (AXES["negative_axes"], {"tip": "nope"}, FrameNotFound, "no link 'nope'"),
        (AXES["negative_axes"], {"base": "nope"}, FrameNotFound, "valid: "),
        (AXES["negative_axes"], {"base": "l3", "tip": "l1"}, DescriptionError, "no chain"),
        (AXES["negative_axes"], {"base": "l3", "tip": "l4"}, DescriptionError, "no moving joint"),
        (AXES["negative_axes"], {"convention": "zdh"}, DescriptionError, "unknown convention"),
        (
            robot(joint("j1", "revolute", "l0", "l1"), joint("j2", "revolute", "l0", "l2")),
            {},
            DescriptionError,
            r"several deepest leaves \(l1, l2\)",
        ),
        (robot(joint("j1", "floating", "l0", "l1")), {}, DescriptionError, "floating"),
        (
            robot(joint("j1", "prismatic", "l0", "l1", limit=False)),
            {},
            DescriptionError,
            "prismatic joint needs",
        ),
        (robot(joint("j1", "revolute", "l0", "l1", axis="0 0 0")), {}, DescriptionError, "zero"),
        (
            robot(joint("j1", "revolute", "l0", "l1"), joint("j2", "revolute", "l1", "l0")),
            {},
            DescriptionError,
            "one root link",
        ),
    ],
)
def test_bad_input_raises_a_robokin_error(urdf, kwargs, error, match):
    with pytest.raises(error, match=match) as info:
        table_from_urdf_text(urdf, **kwargs)
    assert isinstance(info.value, RobokinError)


def test_missing_file(tmp_path):
    with pytest.raises(DescriptionError, match="no such file"):
        table_from_urdf(tmp_path / "none.urdf")
