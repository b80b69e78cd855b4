"""Coloured voxels of a reachability map in a meshcat scene."""

import numpy as np
import pytest

from robokin.analysis.reachability import ReachabilityMap

pytest.importorskip("meshcat")

from robokin.viewer.voxels import colours, shown_voxels, voxel_mesh  # noqa: E402


def _map():
    index = np.zeros((4, 3, 2))
    index[1, 1, 0] = 0.5
    index[2, 0, 1] = 1.0
    return ReachabilityMap(index, np.array([-0.2, -0.15, 0.0]), 0.1, np.zeros((2, 4)))


def test_one_cube_per_reachable_voxel_at_its_centre():
    m = _map()
    mask = shown_voxels(m)
    V, F, C = voxel_mesh(m, mask, scale=1.0)
    assert mask.sum() == 2 and V.shape == (48, 3) and F.shape == (24, 3)
    assert F.max() == 47
    cubes = V.reshape(2, 24, 3)
    assert np.allclose(cubes.mean(axis=1), m.centres(mask), atol=1e-7)
    assert np.allclose(np.ptp(cubes, axis=1), 0.1, atol=1e-7)
    # colour follows the index: yellow for 1 is brighter than the 0.5 one
    assert C.reshape(2, 24, 3)[1].sum() > C.reshape(2, 24, 3)[0].sum()


def test_colour_scale_end_points_and_surface_only_for_big_maps():
    assert np.allclose(
        colours(np.array([0.0, 1.0])), [[0.267, 0.005, 0.329], [0.993, 0.906, 0.144]]
    )
    full = ReachabilityMap(np.ones((5, 5, 5)), np.zeros(3), 0.1, np.zeros((1, 4)))
    assert shown_voxels(full, max_voxels=1000).sum() == 125
    assert shown_voxels(full, max_voxels=10).sum() == 125 - 27  # the 3x3x3 core hidden
