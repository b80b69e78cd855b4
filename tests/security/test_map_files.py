"""Hostile reachability map files: ReachabilityMap.load raises ReachabilityError, nothing else.

The headers of the arrays in the zip are checked before any array is
loaded, so a 3 MB file declaring a 3.2 GB array is refused without allocating
it (checked in a child process whose address space is limited to 1 GB).
"""

from __future__ import annotations

import io
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

from robokin import limits
from robokin.analysis.reachability import ReachabilityMap
from robokin.errors import ReachabilityError


def small_map() -> ReachabilityMap:
    rng = np.random.default_rng(0)
    return ReachabilityMap(
        index=rng.random((3, 4, 5)),
        origin=np.array([-0.1, 0.2, 0.0]),
        voxel=0.1,
        orientations=np.tile([0.0, 0.0, 0.0, 1.0], (2, 1)),
        robot="arm",
    )


def bomb_bytes(values: int = 400_000_000) -> bytes:
    """A zip holding index.npy whose header declares ``values`` float64 (3.2 GB), 3 MB of data."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (values,)}
    )
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as archive:
        with archive.open("index.npy", "w", force_zip64=True) as member:
            member.write(header.getvalue())
            for _ in range(3):
                member.write(b"\0" * (1 << 20))
    return buf.getvalue()


def test_a_saved_map_loads_back(tmp_path):
    m = small_map()
    m.save(tmp_path / "m.npz")
    back = ReachabilityMap.load(tmp_path / "m.npz")
    assert np.array_equal(back.index, m.index) and np.array_equal(back.origin, m.origin)
    assert back.voxel == m.voxel and back.robot == "arm"


@pytest.mark.slow
def test_a_declared_3_gb_array_is_refused_without_allocating_it(tmp_path):
    path = tmp_path / "bomb.npz"
    path.write_bytes(bomb_bytes())
    assert path.stat().st_size < 4_000_000
    code = textwrap.dedent(
        f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        from robokin.analysis.reachability import ReachabilityMap
        from robokin.errors import ReachabilityError
        try:
            ReachabilityMap.load({str(path)!r})
        except ReachabilityError as err:
            print("refused:", err)
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"more than {limits.MAX_MAP_ARRAY_BYTES} bytes" in done.stdout


def _variants(tmp_path) -> dict[str, bytes]:
    good = small_map().to_bytes()
    plain = io.BytesIO()
    np.save(plain, np.zeros(3))
    objects = io.BytesIO()
    np.savez(objects, index=np.array([{"a": 1}], dtype=object), origin=np.zeros(3))
    bad_voxel = io.BytesIO()
    np.savez(
        bad_voxel,
        index=np.zeros((1, 1, 1)),
        origin=np.zeros(3),
        voxel=np.zeros(4),
        orientations=np.zeros((1, 4)),
    )
    flat = io.BytesIO()
    np.savez(flat, index=np.zeros(5), origin=np.zeros(3), voxel=0.1, orientations=np.zeros((1, 4)))
    return {
        "truncated": good[: len(good) // 2],
        "npy named npz": plain.getvalue(),
        "empty": b"",
        "text": b"hello",
        "object arrays": objects.getvalue(),
        "voxel not a scalar": bad_voxel.getvalue(),
        "index not 3-D": flat.getvalue(),
        "missing keys": bomb_bytes(10),
    }


@pytest.mark.parametrize(
    "kind",
    [
        "truncated",
        "npy named npz",
        "empty",
        "text",
        "object arrays",
        "voxel not a scalar",
        "index not 3-D",
        "missing keys",
    ],
)
def test_broken_map_files_are_reachability_errors(tmp_path, kind):
    path = tmp_path / "m.npz"
    path.write_bytes(_variants(tmp_path)[kind])
    with pytest.raises(ReachabilityError, match="not a map file"):
        ReachabilityMap.load(path)


def test_a_map_file_larger_than_the_limit_is_refused_while_reading(tmp_path, monkeypatch):
    import robokin.analysis.reachability as reachability

    monkeypatch.setattr(reachability, "MAX_MAP_BYTES", 1000)
    path = tmp_path / "m.npz"
    path.write_bytes(b"\0" * 1001)
    with pytest.raises(ReachabilityError, match="larger than the limit"):
        ReachabilityMap.load(path)
