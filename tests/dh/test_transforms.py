import numpy as np
import pytest

from robokin.dh.transforms import T_from_xyz_rpy, rot_x, rot_z, rpy_from_R


def _random_R(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.mark.parametrize("offset", [0.0, 1e-17, 1e-13, 1e-10, 2.7e-8, 1e-5, 0.3])
def test_rpy_reproduces_rotation_near_gimbal_lock(rng, offset):
    for sign in (1, -1):
        for _ in range(20):
            # Rx(alpha) Rz(theta) with alpha, theta near +-pi/2: pitch near +-pi/2
            alpha = sign * (np.pi / 2 - offset * rng.uniform(-1, 1))
            theta = np.pi / 2 - offset * rng.uniform(-1, 1)
            R = (rot_x(alpha) @ rot_z(theta))[:3, :3]
            back = T_from_xyz_rpy((0, 0, 0), rpy_from_R(R))[:3, :3]
            assert np.abs(back - R).max() < 1e-15


def test_rpy_reproduces_random_rotations(rng):
    for _ in range(200):
        R = _random_R(rng)
        roll, pitch, yaw = rpy_from_R(R)
        assert -np.pi / 2 <= pitch <= np.pi / 2
        assert np.abs(T_from_xyz_rpy((0, 0, 0), (roll, pitch, yaw))[:3, :3] - R).max() < 1e-15
