"""The same reachability map in-process, on a local process pool and on a Dask cluster."""

import numpy as np
import pytest

import robokin
from robokin.analysis.reachability import reachability
from robokin.parallel import DaskExecutor, LocalExecutor


def _have_ik() -> bool:
    try:
        import robokin.ik.analytic  # noqa: F401
    except ImportError:
        return False
    return True


pytestmark = pytest.mark.skipif(not _have_ik(), reason="needs the IK solvers (robokin.ik)")


@pytest.mark.parametrize("engine", ["analytic", "numerical"])
def test_map_is_identical_on_every_engine(dask_address, engine):
    robot = robokin.load("planar_3r")
    if engine == "numerical" and not hasattr(robot, "ik_batch"):
        pytest.skip("numerical IK (robot.ik_batch) not merged")
    if engine == "numerical":  # ~1-5 ms per query: a coarse map, one start
        kw = dict(voxel=0.3, orientations=4, restarts=1)
    else:
        kw = dict(voxel=0.05, orientations=24)
    kw.update(seed=5, engine=engine)
    with LocalExecutor(1) as ex:
        here = reachability(robot, executor=ex, **kw)
    with LocalExecutor(2) as ex:
        pool = reachability(robot, executor=ex, **kw)
    with DaskExecutor(dask_address) as ex:
        dask = reachability(robot, executor=ex, **kw)
    assert here.meta["chunks"] > 1  # really split, so order and placement matter
    assert dask.meta["engine"] == "dask" and here.meta["engine"] == "local"
    assert np.array_equal(here.index, pool.index) and np.array_equal(here.index, dask.index)
    assert np.array_equal(here.origin, dask.origin)
    assert np.array_equal(here.orientations, dask.orientations)
    assert 0 < here.index.mean() < 1
