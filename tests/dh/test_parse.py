import math

import numpy as np
import pytest

from robokin import catalog
from robokin.dh import dict_from_table, table_from_dict, table_from_file, table_from_yaml
from robokin.dh.parse import yaml_from_table
from robokin.errors import TableError

STANFORD_CONTRACT = """
name: stanford
convention: dh
units: {length: m, angle: rad}
links:
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, joint: revolute, limits: [-pi, pi]}
  - {alpha: pi/2, a: 0, d: 0.154, theta: 0}
  - {alpha: 0, a: 0, d: 0, theta: 0, joint: prismatic, limits: [0.3, 1.0]}
  - {alpha: 0, a: 0.1, d: 0, theta: 0, joint: fixed}
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
tool: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}
"""


def test_contract_example_parses():
    t = table_from_yaml(STANFORD_CONTRACT, source="ex.yaml")
    assert t.name == "stanford" and t.convention == "dh"
    assert [r.joint for r in t.rows] == ["revolute", "revolute", "prismatic", "fixed"]
    assert t.rows[0].alpha == -math.pi / 2
    assert t.rows[1].lower == -math.pi and t.rows[1].upper == math.pi  # default limits
    assert (t.rows[2].lower, t.rows[2].upper) == (0.3, 1.0)
    assert t.rows[3].lower is None
    assert t.nq == 3 and t.active_rows == (1, 2, 3)
    assert t.tool.xyz == (0, 0, 0.1)


def test_units_convert_to_si():
    t = table_from_dict(
        {
            "name": "u",
            "convention": "mdh",
            "units": {"length": "mm", "angle": "deg"},
            "links": [
                {"alpha": 90, "a": 250, "d": 100, "theta": 45, "limits": [-90, 90]},
                {"alpha": 0, "a": 0, "d": 0, "theta": 30, "sigma": 1, "limits": [0, 500]},
            ],
            "base": {"xyz": [10, 0, 0], "rpy": [0, 0, 180]},
            "tool": {"xyz": [0, 0, 50]},
        }
    )
    r1, r2 = t.rows
    assert r1.alpha == pytest.approx(math.pi / 2) and r1.a == pytest.approx(0.25)
    assert r1.d == pytest.approx(0.1) and r1.theta == pytest.approx(math.pi / 4)
    assert (r1.lower, r1.upper) == pytest.approx((-math.pi / 2, math.pi / 2))
    assert r2.joint == "prismatic" and (r2.lower, r2.upper) == pytest.approx((0.0, 0.5))
    assert r2.theta == pytest.approx(math.pi / 6)
    assert t.base.xyz == pytest.approx((0.01, 0, 0)) and t.base.rpy[2] == pytest.approx(math.pi)
    assert t.tool.xyz == pytest.approx((0, 0, 0.05))


def test_sigma_column():
    t = table_from_dict(
        {
            "name": "s",
            "convention": "dh",
            "links": [
                {"alpha": 0, "a": 1, "d": 0, "theta": 0, "sigma": 0},
                {"alpha": 0, "a": 0, "d": 0, "theta": 0, "sigma": 1, "limits": [0, 1]},
            ],
        }
    )
    assert [r.joint for r in t.rows] == ["revolute", "prismatic"]


@pytest.mark.parametrize("name", catalog.names())
def test_catalog_round_trips_through_yaml(name):
    table = catalog.load_table(name)
    again = table_from_yaml(yaml_from_table(table))
    assert again == table
    assert table_from_dict(dict_from_table(table)) == table


def test_random_tables_round_trip(rng):
    from conftest import random_table_dict

    for k in range(30):
        table = table_from_dict(random_table_dict(rng, name=f"t{k}"))
        assert table_from_yaml(yaml_from_table(table)) == table


def test_tree_fields():
    t = table_from_dict(
        {
            "name": "tree",
            "convention": "dh",
            "links": [
                {"alpha": 0, "a": 1, "d": 0, "theta": 0, "name": "1'"},
                {"alpha": 0, "a": 1, "d": 0, "theta": 0, "name": "2'", "passive": True},
                {"alpha": 0, "a": 1, "d": 0, "theta": 0, "name": "1''", "parent": "base"},
                {"alpha": 0, "a": 1, "d": 0, "theta": 0, "joint": "fixed", "parent": "1'"},
            ],
            "loops": [{"frames": ["2'", "1''"]}],
        }
    )
    assert [r.parent for r in t.rows] == [0, 1, 0, 1]
    assert t.loops[0].frames == (2, 3)
    assert t.active_rows == (1, 3) and t.passive_rows == (2,)
    assert table_from_dict(dict_from_table(t)) == t


def _row(**extra):
    row = {"alpha": 0, "a": 0.5, "d": 0, "theta": 0}
    row.update(extra)
    return row


def _table(links=None, **top):
    data = {"name": "bad", "convention": "dh", "links": [_row()] if links is None else links}
    data.update(top)
    return data


BROKEN = [
    (_table(links=[_row(alpah=0)]), "row 1", "unknown key 'alpah'"),
    (_table(extra=1), None, "unknown key 'extra'"),
    ({"convention": "dh", "links": [_row()]}, None, "missing required key 'name'"),
    (_table(links=[{"alpha": 0, "a": 0, "d": 0}]), "row 1", "missing required key 'theta'"),
    (_table(convention="craig"), "key 'convention'", "valid: dh, mdh"),
    (_table(name="1robot"), "key 'name'", "must match"),
    (_table(name="x${xacro.load_yaml('/etc/passwd')}"), "key 'name'", "must match"),
    (_table(name='a"/><evil/>'), "key 'name'", "must match"),
    (_table(links=[_row(a=float("nan"))]), "row 1, key 'a'", "finite"),
    (_table(links=[_row(d=float("inf"))]), "row 1, key 'd'", "finite"),
    (_table(links=[_row(theta="__import__('os')")]), "row 1, key 'theta'", "not allowed"),
    (_table(links=[_row(theta="$(env HOME)")]), "row 1, key 'theta'", "not a numeric"),
    (_table(links=[_row(alpha=True)]), "row 1, key 'alpha'", "expected a number"),
    (_table(links=[_row(alpha=[1])]), "row 1, key 'alpha'", "expected a number"),
    (_table(links=[_row(joint="spherical")]), "row 1, key 'joint'", "valid: revolute"),
    (_table(links=[_row(joint="prismatic")]), "row 1, key 'limits'", "must give limits"),
    (_table(links=[_row(limits=[1, -1])]), "row 1, key 'limits'", "below upper"),
    (_table(links=[_row(limits=[1])]), "row 1, key 'limits'", "expected [lower, upper]"),
    (_table(links=[_row(joint="fixed", limits=[0, 1])]), "row 1, key 'limits'", "no limits"),
    (_table(links=[_row(sigma=2)]), "row 1, key 'sigma'", "0 (revolute) or 1"),
    (_table(links=[_row(sigma=0, joint="revolute")]), "row 1", "not both"),
    (_table(links=[]), "key 'links'", "non-empty"),
    (_table(links="abc"), "key 'links'", "non-empty"),
    (_table(units={"length": "inch"}), "key 'units.length'", "valid: m, mm"),
    (_table(units={"angle": "grad"}), "key 'units.angle'", "valid: rad, deg"),
    (_table(base={"xyz": [0, 0]}), "key 'base.xyz'", "3 values"),
    (_table(tool={"rpy": [0, 0, "x"]}), "key 'tool.rpy[2]'", "unknown name"),
    (_table(tool={"xyzz": [0, 0, 0]}), "key 'tool'", "unknown key"),
    (_table(links=[_row(parent="nowhere")]), "row 1, key 'parent'", "unknown frame"),
    (_table(links=[_row(passive=True)]), "key 'loops'", "need at least one loop"),
    (_table(links=[_row(), _row(name="b", parent="b")]), "row 2, key 'parent'", "row above"),
    (["not", "a", "mapping"], None, "expected a mapping"),
]


@pytest.mark.parametrize("data, where, what", BROKEN)
def test_broken_tables_are_rejected_with_place(data, where, what):
    with pytest.raises(TableError) as info:
        table_from_dict(data, source="bad.yaml")
    err = info.value
    assert err.source == "bad.yaml"
    assert err.where == where
    assert what in err.what


@pytest.mark.parametrize(
    "text, what",
    [
        ("name: a\nname: b\nconvention: dh\nlinks: []\n", "duplicate key 'name'"),
        ("x: &a [1]\ny: *a\n", "aliases"),
        ("name: [unclosed\n", "invalid YAML"),
        ("!!python/object/apply:os.system ['true']\n", "invalid YAML"),
    ],
)
def test_hostile_yaml(text, what):
    with pytest.raises(TableError) as info:
        table_from_yaml(text, source="h.yaml")
    assert what in str(info.value)
    assert str(info.value).startswith("h.yaml")


def test_file_errors(tmp_path):
    with pytest.raises(TableError, match="no such file"):
        table_from_file(tmp_path / "missing.yaml")
    binary = tmp_path / "b.yaml"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(TableError, match="UTF-8"):
        table_from_file(binary)
    big = tmp_path / "big.yaml"
    big.write_text("#" * 2_000_000)
    with pytest.raises(TableError, match="larger than"):
        table_from_file(big)


def test_limits_arrays():
    t = catalog.load_table("stanford")
    assert np.allclose(t.lower_limits(), [-math.pi, -math.pi, 0.3, -math.pi, -math.pi, -math.pi])


def test_deeply_nested_yaml_is_a_table_error():
    with pytest.raises(TableError, match="YAML"):
        table_from_yaml("[" * 5_000 + "]" * 5_000, source="deep.yaml")
