"""The one registry helper and the engine registries built on it."""

from __future__ import annotations

import numpy as np
import pytest

import robokin
from robokin.errors import ChoiceError, EngineNotFound
from robokin.registry import Registry


def _double(x):
    return 2 * x


def _square(x):
    return x * x


def test_register_get_names_and_available():
    reg = Registry("transform", auto=lambda size=0: "square" if size > 10 else "double")
    reg.register("double", _double)
    reg.register("square", _square, usable=lambda: False)
    assert reg.names() == ("auto", "double", "square")
    assert reg.registered() == ("double", "square")
    assert reg.available() == ("double",)
    assert reg.get("double")(3) == 6
    assert reg.get("auto", size=20)(3) == 9
    assert reg.get("auto")(3) == 6
    assert reg.resolve("auto", size=11) == "square"
    with pytest.raises(ValueError):
        reg.register("double", _square)
    with pytest.raises(ValueError):
        reg.register("auto", _square)


def test_an_unknown_name_suggests_the_nearest_and_carries_the_choices():
    reg = Registry("transform", EngineNotFound)
    reg.register("double", _double)
    reg.register("square", _square)
    with pytest.raises(EngineNotFound) as info:
        reg.get("sqare", source="robot.yaml", where="engine")
    err = info.value
    assert isinstance(err, ChoiceError)
    assert err.choice == "sqare" and err.choices == ("double", "square")
    assert str(err) == (
        "robot.yaml: engine: unknown transform 'sqare'; did you mean 'square'? "
        "valid: double, square"
    )
    with pytest.raises(EngineNotFound, match="unknown transform 'zzz'; valid: double, square"):
        reg.check("zzz")
    with pytest.raises(EngineNotFound, match="valid: double, square"):
        reg.get("auto")  # no auto in this registry


def test_the_engine_registries_share_the_helper():
    from robokin.analysis.ik_oracle import ORACLE_ENGINES, IKOracle
    from robokin.ik.engines import IK_ENGINES
    from robokin.kinematics.engines import ENGINES
    from robokin.parallel.executor import EXECUTORS, executor_for

    assert ENGINES.names() == ("auto", "numba", "numpy", "pinocchio")
    assert IK_ENGINES.names() == ("auto", "numba", "numpy")
    assert ORACLE_ENGINES.names() == ("auto", "analytic", "numerical")
    assert EXECUTORS.names() == ("auto", "local", "dask")
    robot = robokin.load("planar_2r")
    with pytest.raises(EngineNotFound, match="did you mean 'numpy'"):
        robot.fk_batch(np.zeros((2, 2)), engine="nupmy")
    with pytest.raises(ChoiceError, match="unknown IK engine 'numbaa'; did you mean 'numba'"):
        robot.ik(robot.fk([0.1, 0.2]), engine="numbaa")
    with pytest.raises(ChoiceError, match="did you mean 'analytic'"):
        IKOracle(robot, "planar", "analytical")
    assert EXECUTORS.resolve("auto", address="tcp://127.0.0.1:1") == "dask"
    with executor_for(workers=1) as ex:
        assert ex.name == "local"
