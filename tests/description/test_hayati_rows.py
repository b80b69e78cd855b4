"""Hayati rows: tables with beta give URDFs whose frames equal an independent product."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import pin_frames, random_q, random_table_dict, reference_frames

import robokin
from robokin.description import urdf_from_table, xacro_from_table
from robokin.dh import table_from_dict
from robokin.dh.parse import dict_from_table, table_from_yaml, yaml_from_table
from robokin.errors import TableError
from robokin.robot import Robot


def hayati_tables(count=24, seed=13):
    """Random tables (both conventions, units, frames) with beta on about half the rows."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        data = random_table_dict(rng, name=f"hay{k}", n=int(rng.integers(2, 8)))
        deg = data["units"]["angle"] == "deg"
        for j, row in enumerate(data["links"]):
            if j == 0 or rng.random() < 0.5:
                beta = float(rng.choice([rng.uniform(-0.05, 0.05), rng.uniform(-3, 3)]))
                row["beta"] = math.degrees(beta) if deg else beta
        out.append(table_from_dict(data))
    return out


TABLES = hayati_tables()


@pytest.mark.parametrize("table", TABLES, ids=[t.name for t in TABLES])
def test_hayati_urdf_frames_equal_independent_product(table, rng):
    assert any(r.beta for r in table.rows)
    urdf = urdf_from_table(table)
    for _ in range(4):
        q = random_q(rng, table)
        expected = reference_frames(table, q)
        got = pin_frames(urdf, table, q)
        for name, T in expected.items():
            assert np.abs(got[name] - T).max() < 1e-12, name


def test_hayati_xacro_processes_to_the_same_frames(rng):
    import xacro

    table = TABLES[0]
    doc = xacro.parse(xacro_from_table(table))
    xacro.process_doc(doc)
    urdf = doc.toprettyxml(indent="  ")
    q = random_q(rng, table)
    got = pin_frames(urdf, table, q)
    for name, T in reference_frames(table, q).items():
        assert np.abs(got[name] - T).max() < 1e-12, name


def test_beta_round_trips_and_is_written_only_when_nonzero():
    for table in TABLES:
        again = table_from_yaml(yaml_from_table(table))
        assert again == table
        for row, entry in zip(table.rows, dict_from_table(table)["links"], strict=True):
            assert ("beta" in entry) == bool(row.beta)
    plain = robokin.catalog.load_table("puma560")
    assert all("beta" not in e for e in dict_from_table(plain)["links"])


def test_beta_in_degrees_and_bad_beta():
    text = (
        "name: h\nconvention: dh\nunits: {length: mm, angle: deg}\n"
        "links:\n  - {alpha: 0, a: 400, d: 0, theta: 0, beta: 0.5}\n"
    )
    table = table_from_yaml(text)
    assert table.rows[0].beta == pytest.approx(math.radians(0.5), rel=1e-15)
    with pytest.raises(TableError, match="beta"):
        table_from_yaml(text.replace("beta: 0.5", "beta: lots"))


@pytest.mark.slow
def test_robot_fk_and_jacobian_with_beta(rng):
    """FK, batch FK and the Jacobian of a Hayati table: reference product, finite differences."""
    for table in TABLES[:8]:
        robot = Robot.from_table(table)
        if table.nq == 0:
            continue
        Q = np.array([random_q(rng, table) for _ in range(5)])
        for engine in ("numpy", "numba", "pinocchio"):
            Tb = robot.fk_batch(Q, engine=engine)
            for q, T in zip(Q, Tb, strict=True):
                ref = reference_frames(table, q)["tool0"]
                assert np.abs(robot.fk(q) - ref).max() < 1e-12
                assert np.abs(T - ref).max() < 1e-12, engine
        q, h = Q[0], 1e-6
        J = robot.jacobian(q, "tool0", "local_world_aligned")
        for k in range(table.nq):
            e = np.zeros(table.nq)
            e[k] = h
            dp = (
                reference_frames(table, q + e)["tool0"][:3, 3]
                - reference_frames(table, q - e)["tool0"][:3, 3]
            ) / (2 * h)
            assert np.abs(J[:3, k] - dp).max() < 1e-6


def test_cli_fk_show_and_convert_of_a_hayati_table(tmp_path, capsys, rng):
    import json

    from robokin.cli.main import main

    table = next(t for t in TABLES if t.nq >= 2)
    path = tmp_path / "hayati.yaml"
    path.write_text(yaml_from_table(table))
    q = random_q(rng, table)
    text = ",".join(repr(float(v)) for v in q)
    assert main(["fk", str(path), "--q", text, "--json"]) == 0
    T = np.array(json.loads(capsys.readouterr().out)["T"])
    assert np.abs(T - reference_frames(table, q)["tool0"]).max() < 1e-12
    assert main(["show", str(path), "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert [row.get("beta", 0.0) for row in shown["links"]] == [r.beta for r in table.rows]
    urdf = tmp_path / "h.urdf"
    assert main(["convert", str(path), "-o", str(urdf)]) == 0
    got = pin_frames(urdf.read_text(), table, q)
    assert np.abs(got["tool0"] - reference_frames(table, q)["tool0"]).max() < 1e-12
