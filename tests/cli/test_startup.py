"""Start-up of a single query: only the command's own modules, a cached generated URDF."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import robokin
from robokin import catalog
from robokin.cli import main as cli_main
from robokin.description import urdf_cache
from robokin.description.urdf import urdf_from_xacro_text
from robokin.description.xacro_model import xacro_from_table

ROOT = Path(__file__).resolve().parents[2]
# what a single fk / show / convert / ik query has no use for
NOT_FOR_A_QUERY = ("robokin.analysis", "robokin.calibration", "robokin.viewer", "robokin.parallel")
HEAVY = ("matplotlib", "scipy", "numba", "meshcat", "jinja2")

PROBE = """
import json, sys
from robokin.cli.main import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(sys.modules)}), file=sys.stderr)
"""


def modules_of(tmp_path, *argv) -> tuple[int, set]:
    """(exit status, imported modules) of one command in a fresh interpreter."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROBOKIN_CACHE_DIR=str(tmp_path / "cache"))
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, *argv], env=env, capture_output=True, text=True, timeout=120
    )
    report = json.loads(proc.stderr.strip().splitlines()[-1])
    return report["code"], set(report["modules"])


@pytest.mark.slow
def test_a_single_query_imports_only_its_command(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBOKIN_CACHE_DIR", str(tmp_path / "cache"))
    for name in ("ur5", "puma560"):
        robokin.load(name)  # fills the URDF cache the queries below use
    Q = "0.1,0.2,0.3,0.4,0.5,0.6"
    queries = [
        ["fk", "ur5", "--q", Q],
        ["show", "ur5"],
        ["convert", "ur5", "-o", str(tmp_path / "ur5.urdf")],
        ["ik", "puma560", "--xyz", "0.4,0.1,0.3", "--rpy", "3.14159,0,0"],
    ]
    for argv in queries:
        code, modules = modules_of(tmp_path, *argv)
        assert code == 0, argv
        commands = {m for m in modules if m.startswith("robokin.cli.commands.")}
        assert commands == {f"robokin.cli.commands.{argv[0]}"}, argv
        unused = [m for m in modules if m.split(".")[0] in HEAVY or m.startswith(NOT_FOR_A_QUERY)]
        assert unused == [], argv
        if argv[0] in ("fk", "show"):  # the URDF came from the cache: xacro not even imported
            assert "xacro" not in modules, argv


def test_every_command_module_is_named_as_its_command():
    names = cli_main.command_names()
    for name in names:
        assert cli_main.command_module(name).NAME == name
    assert {"fk", "ik", "dh-from-urdf", "plan-poses"} <= set(names)


def test_top_level_help_lists_every_command_with_its_help(capsys):
    assert cli_main.main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in cli_main.command_names():
        help_words = cli_main.command_module(name).HELP.split()[:2]
        assert name in out and " ".join(help_words) in " ".join(out.split()), name


def test_unknown_command_still_names_the_closest(capsys):
    assert cli_main.main(["jacobain", "ur5"]) == 2
    assert "did you mean jacobian?" in capsys.readouterr().err


# ----------------------------------------------------------------- the URDF cache


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBOKIN_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "urdf"


def counting_make():
    calls = []

    def make(text):
        calls.append(text)
        return urdf_from_xacro_text(text)

    return make, calls


def test_cached_urdf_is_the_generated_text_and_is_made_once(cache_dir):
    xacro = xacro_from_table(catalog.load_table("stanford"))
    make, calls = counting_make()
    first = urdf_cache.cached_urdf(xacro, make)
    second = urdf_cache.cached_urdf(xacro, make)
    assert first == second == urdf_from_xacro_text(xacro)
    assert len(calls) == 1 and len(list(cache_dir.glob("*.urdf"))) == 1
    other = xacro_from_table(catalog.load_table("ur5"))
    assert urdf_cache.cached_urdf(other, make) == urdf_from_xacro_text(other)
    assert len(calls) == 2 and urdf_cache.key_of(other) != urdf_cache.key_of(xacro)


def test_a_damaged_cache_file_is_regenerated(cache_dir):
    xacro = xacro_from_table(catalog.load_table("puma560"))
    make, calls = counting_make()
    good = urdf_cache.cached_urdf(xacro, make)
    (path,) = cache_dir.glob("*.urdf")
    data = path.read_bytes()
    for damaged in (data[: len(data) // 2], data.replace(b'name="joint_2"', b'name="joint_9"')):
        path.write_bytes(damaged)
        assert urdf_cache.cached_urdf(xacro, make) == good
    assert len(calls) == 3 and path.read_bytes() == data


def test_an_unsafe_or_disabled_cache_folder_is_not_used(cache_dir, monkeypatch):
    xacro = xacro_from_table(catalog.load_table("planar_2r"))
    make, calls = counting_make()
    urdf_cache.cached_urdf(xacro, make)
    os.chmod(cache_dir, 0o777)  # writable by others: someone could plant a robot
    assert urdf_cache.folder() is None
    urdf_cache.cached_urdf(xacro, make)
    os.chmod(cache_dir, 0o700)
    monkeypatch.setenv("ROBOKIN_CACHE_DIR", "off")
    urdf_cache.cached_urdf(xacro, make)
    assert len(calls) == 3


def test_the_cache_keeps_at_most_max_files(cache_dir, monkeypatch):
    monkeypatch.setattr(urdf_cache, "MAX_FILES", 3)
    texts = [f"<robot name='r{k}'/>" for k in range(5)]
    for text in texts:
        assert urdf_cache.cached_urdf(text, str.upper) == text.upper()
    kept = {p.name for p in cache_dir.glob("*.urdf")}
    assert len(kept) == 3 and f"{urdf_cache.key_of(texts[-1])}.urdf" in kept  # the newest


def test_a_robot_from_the_cache_is_the_robot_without_it(cache_dir, monkeypatch, rng):
    robokin.load("stanford")  # fills the cache
    assert len(list(cache_dir.glob("*.urdf"))) == 1
    cached = robokin.load("stanford")
    monkeypatch.setenv("ROBOKIN_CACHE_DIR", "off")
    fresh = robokin.load("stanford")
    assert cached.urdf == fresh.urdf
    Q = rng.uniform(fresh.lower, fresh.upper, (20, fresh.nq))
    assert np.array_equal(cached.fk_batch(Q), fresh.fk_batch(Q))
