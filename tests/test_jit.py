"""numba on demand: the cache-warm check, the auto choices, the compile notice."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from robokin import jit

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.skipif(not jit.installed(), reason="numba is not installed")


def run_python(code: str, env_extra: dict | None = None, cwd=None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env.update(env_extra or {})
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.slow
def test_cache_warm_follows_numbas_own_cache(tmp_path, monkeypatch):
    """False before numba has cached the function, True after, False once the source changes."""
    pkg = tmp_path / "src"
    pkg.mkdir()
    source = pkg / "tiny_kernel.py"
    source.write_text(
        "import numba\n\n\n@numba.njit(cache=True)\n"
        "def twice(x):\n    return 2 * x\n\n\n@numba.njit(cache=True)\ndef other(x):\n"
        "    return x\n"
    )
    cache = tmp_path / "cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(cache))
    monkeypatch.syspath_prepend(str(pkg))
    assert not jit.cache_warm("tiny_kernel", "twice")
    done = run_python(
        "import tiny_kernel; assert tiny_kernel.twice(2.0) == 4.0",
        {"NUMBA_CACHE_DIR": str(cache)},
        cwd=pkg,
    )
    assert done.returncode == 0, done.stderr
    jit._STATE.clear()  # the remembered answers
    jit._STATE["announced"] = set()
    assert jit.cache_warm("tiny_kernel", "twice")
    assert not jit.cache_warm("tiny_kernel", "other")  # never called: not compiled
    assert not jit.cache_warm("tiny_kernel", "missing")
    source.write_text(source.read_text() + "\n# edited\n")  # numba's stamp: the source's hash
    jit._STATE.clear()
    jit._STATE["announced"] = set()
    assert not jit.cache_warm("tiny_kernel", "twice")


def test_use_numba_thresholds(monkeypatch):
    monkeypatch.setattr(jit, "available", lambda: True)
    warm = {"value": False}
    monkeypatch.setattr(jit, "cache_warm", lambda module, function: warm["value"])
    assert not jit.use_numba(10, 64, 2048, "m", "f")
    assert not jit.use_numba(100, 64, 2048, "m", "f")  # cold: not worth compiling
    assert jit.use_numba(5000, 64, 2048, "m", "f")  # big: worth it
    warm["value"] = True
    assert jit.use_numba(100, 64, 2048, "m", "f")
    assert not jit.use_numba(10, 64, 2048, "m", "f")
    monkeypatch.setattr(jit, "available", lambda: False)
    assert not jit.use_numba(5000, 64, 2048, "m", "f")


def test_announce_prints_once_and_only_when_cold(monkeypatch, capsys):
    monkeypatch.setitem(jit._STATE, "announced", set())
    monkeypatch.setattr(jit, "cache_warm", lambda module, function: function == "warm")
    jit.announce(jit.FK_KERNELS, "fk_chain", "batch FK kernel")
    jit.announce(jit.FK_KERNELS, "fk_chain", "batch FK kernel")
    jit.announce(jit.FK_KERNELS, "warm", "batch FK kernel")
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert "compiling the batch FK kernel once (about 10 s" in err[0]
    assert "later runs load it from the cache" in err[0]


@pytest.mark.slow
def test_small_jobs_never_import_numba(tmp_path):
    """A single IK target, every closed-form solution, a small FK batch and the viewer's
    Cartesian jog (robot.ik per step) need no compilation: numba is not even imported."""
    done = run_python(
        """
        import sys
        import numpy as np
        import robokin
        r = robokin.load("ur5")
        T = r.fk(np.full(6, 0.3))
        assert r.ik(T).success
        assert len(r.ik_all(T)) > 0
        r.fk_batch(np.zeros((100, 6)))
        r.ik_batch(np.repeat(T[None], 8, axis=0))
        from robokin.viewer.jog import jog
        q, message = jog(r, np.full(6, 0.3), "z", 0.01)
        assert message is None, message
        print("numba" in sys.modules)
        """,
        {"NUMBA_CACHE_DIR": str(tmp_path / "empty-cache")},
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"
    assert done.stderr == ""  # nothing to announce


def test_auto_ik_takes_numba_for_a_big_batch_only_when_warm(monkeypatch):
    """The choice of ``auto``: numba when warm (one target too), or cold from IK_COLD_MIN."""
    import robokin
    from robokin.ik import solve

    robot = robokin.load("ur5")
    rows = (jit.IK_WARM_MIN + jit.IK_COLD_MIN) // 2
    monkeypatch.setattr(jit, "cache_warm", lambda module, function: False)
    assert solve._engine(robot, "tool0", "auto", rows)[0] == "numpy"
    assert solve._engine(robot, "tool0", "auto", jit.IK_COLD_MIN)[0] == "numba"
    assert solve._engine(robot, "tool0", "auto", 1)[0] == "numpy"
    monkeypatch.setattr(jit, "cache_warm", lambda module, function: True)
    assert solve._engine(robot, "tool0", "auto", rows)[0] == "numba"
    # warm, one target too: a program that solves one target usually solves many
    assert solve._engine(robot, "tool0", "auto", 1)[0] == "numba"


@pytest.mark.slow
def test_a_cold_big_batch_says_it_compiles(tmp_path):
    """From an empty cache the compiled FK prints the notice, once; the next run loads it."""
    code = """
        import numpy as np, robokin
        r = robokin.load("ur5")
        r.fk_batch(np.zeros((5000, 6)), engine="numba")
        r.fk_batch(np.zeros((5000, 6)), engine="numba")
        r.fk_batch(np.zeros((5000, 6)))  # auto: warm now, so numba without a word
        """
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    first = run_python(code, env)
    assert first.returncode == 0, first.stderr
    assert first.stderr.count("compiling the batch FK kernel once") == 1
    second = run_python(code, env)
    assert second.returncode == 0 and "compiling" not in second.stderr


def test_a_kernels_stamp_covers_the_modules_it_imports(tmp_path, monkeypatch):
    """An edit of an imported module alone changes the kernel's stamp (numba's would not)."""
    from robokin import kernel_sources as ks

    pkg = tmp_path / "robokin"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from robokin.sub import heavy\n")
    (pkg / "sub" / "consts.py").write_text("TOL = 1e-9\n")
    (pkg / "sub" / "heavy.py").write_text("X = 1\n")
    (pkg / "other.py").write_text("Y = 2\n")
    kernel = pkg / "sub" / "_kernels.py"
    kernel.write_text(
        "import numba\nfrom robokin.sub import consts\n\n\ndef f():\n"
        "    from robokin import other  # inside a function: no kernel code\n"
    )
    monkeypatch.setattr(ks, "_PACKAGE", pkg)
    monkeypatch.setattr(ks, "KERNEL_MODULES", ("robokin.sub._kernels",))
    assert ks.is_kernel_file(kernel) and not ks.is_kernel_file(pkg / "other.py")
    assert ks.kernel_sources(kernel) == (pkg / "sub" / "_kernels.py", pkg / "sub" / "consts.py")
    before = ks.kernel_stamp(kernel)
    (pkg / "other.py").write_text("Y = 3\n")  # not compiled in: same stamp
    assert ks.kernel_stamp(kernel) == before
    (pkg / "sub" / "consts.py").write_text("TOL = 1e-10\n")  # a constant the kernel reads
    assert ks.kernel_stamp(kernel) != before
    plain = tmp_path / "plain.py"
    plain.write_text("Z = 1\n")
    import hashlib

    assert ks.kernel_stamp(plain) == hashlib.sha256(plain.read_bytes()).digest()  # numba's


def test_robokins_kernels_are_stamped_with_their_sources():
    """Every kernel module's cache goes through robokin's locators, with kernel_stamp."""
    pytest.importorskip("numba")
    import importlib

    from robokin import kernel_sources as ks

    imports = {
        "robokin.ik.analytic._compiled_kernels": ("kinematics/_numba_chain.py", "subproblems.py"),
        "robokin.ik.analytic._nearby_kernels": (
            "ik/analytic/_general6r_kernels.py",
            "ik/analytic/_compiled_kernels.py",  # nearby_one calls the closed forms' kernel
        ),
    }
    for name in ks.KERNEL_MODULES:
        module = importlib.import_module(name)
        kernels = [
            v for v in vars(module).values() if hasattr(v, "_cache") and hasattr(v, "py_func")
        ]
        own = [k for k in kernels if k.py_func.__module__ == name and hasattr(k._cache, "_impl")]
        assert own, name
        for k in own:
            locator = k._cache._impl._locator
            assert getattr(locator, "robokin", False), (name, type(locator))
            assert locator.get_source_stamp() == ks.kernel_stamp(ks.module_file(name))
        files = [str(f) for f in ks.kernel_sources(ks.module_file(name))]
        for want in imports.get(name, ()):
            assert any(f.endswith(want) for f in files), (name, want)


def test_every_named_kernel_module_is_stamped():
    from robokin import kernel_sources as ks

    named = {v for k, v in vars(jit).items() if k.endswith("_KERNELS") and isinstance(v, str)}
    assert named and named <= set(ks.KERNEL_MODULES)
    assert all(jit._origin(m) == ks.module_file(m) is not None for m in ks.KERNEL_MODULES)


def test_direct_entry_is_the_overloads_machine_code_or_the_callable_itself():
    numba = pytest.importorskip("numba")
    import numpy as np

    @numba.njit
    def add(a, k):
        return a.sum() + k

    x = np.arange(3.0)
    entry = jit.direct_entry(add, x, 1)
    assert entry is not add and not isinstance(entry, numba.core.registry.CPUDispatcher)
    assert entry(x, 1) == add(x, 1) == 4.0
    assert entry(np.ones(5), 2) == 7.0  # the same types, another size
    plain = lambda a, k: 0  # noqa: E731 (not a numba dispatcher)
    assert jit.direct_entry(plain, x, 1) is plain
