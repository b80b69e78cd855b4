"""A read-only install with an unwritable HOME: numba and matplotlib get private temp folders."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from robokin import cachedirs, jit

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def read_only_install(tmp_path):
    """(env, tmp): robokin copied where no cache folder can be made, HOME unusable.

    Every ``__pycache__`` and HOME's ``.cache`` / ``.config`` are regular files,
    so no folder can be made there even by root (chmod does not stop root).
    """
    site = tmp_path / "site"
    shutil.copytree(
        ROOT / "robokin", site / "robokin", ignore=shutil.ignore_patterns("__pycache__")
    )
    for folder in [site / "robokin", *(p for p in (site / "robokin").rglob("*") if p.is_dir())]:
        (folder / "__pycache__").write_text("")
    home = tmp_path / "home"
    home.mkdir()
    (home / ".cache").write_text("")
    (home / ".config").write_text("")
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "MPLCONFIGDIR", "XDG_CACHE_HOME", "XDG_CONFIG_HOME")
    }
    env.update(HOME=str(home), TMPDIR=str(temp), PYTHONPATH=str(site), PYTHONDONTWRITEBYTECODE="1")
    return env, temp


def run(env, code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        cwd=env["TMPDIR"],
    )


@pytest.mark.skipif(not jit.installed(), reason="numba is not installed")
@pytest.mark.slow
def test_numba_kernels_load_with_no_writable_cache_folder(read_only_install):
    env, temp = read_only_install
    done = run(
        env,
        """
        import os
        from robokin.kinematics import engines
        assert engines.numba_available()
        import robokin.kinematics._numba_kernels  # cache=True: a locator is needed here
        import robokin.ik._lm_numba
        print(os.environ["NUMBA_CACHE_DIR"])
        """,
    )
    assert done.returncode == 0, done.stderr
    folder = Path(done.stdout.strip())
    assert folder.parent == temp and folder.name.startswith("robokin-numba-cache")
    assert folder.stat().st_mode & 0o077 == 0  # private


@pytest.mark.slow
def test_matplotlib_gets_a_config_folder_without_a_warning(read_only_install):
    pytest.importorskip("matplotlib")
    env, temp = read_only_install
    done = run(
        env,
        """
        import os
        from robokin.analysis.plots import require_matplotlib
        plt = require_matplotlib()
        import matplotlib
        print(matplotlib.get_cachedir())
        """,
    )
    assert done.returncode == 0, done.stderr
    # matplotlib warns when it has to make a temporary folder itself; a first run may still
    # say it builds its font cache (when that takes over 5 s, on a busy machine)
    lines = [ln for ln in done.stderr.splitlines() if "building the font cache" not in ln]
    assert lines == [], done.stderr
    assert Path(done.stdout.strip()).parent == temp


def test_a_folder_of_another_user_or_open_to_others_is_not_reused(tmp_path, monkeypatch):
    monkeypatch.setattr(cachedirs.tempfile, "tempdir", str(tmp_path))
    uid = os.getuid()
    planted = tmp_path / f"robokin-test-{uid}"
    planted.mkdir(mode=0o777)
    planted.chmod(0o777)  # anyone may write: cache files could be planted
    got = cachedirs.private_temp_folder("robokin-test")
    assert got is not None and got != planted and got.parent == tmp_path
    assert got.stat().st_mode & 0o077 == 0
    fresh = cachedirs.private_temp_folder("robokin-fresh")
    assert fresh == tmp_path / f"robokin-fresh-{uid}"
    assert cachedirs.private_temp_folder("robokin-fresh") == fresh  # reused: ours, private


def test_a_working_numba_cache_dir_is_kept(tmp_path, monkeypatch):
    monkeypatch.setitem(cachedirs._READY, "numba", None)
    cachedirs._READY.pop("numba")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert cachedirs.numba_cache_ready([tmp_path])
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
