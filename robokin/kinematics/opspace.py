"""Operational space: minimal orientation representations and their rate maps.

The notes (eqs 84-86) write the operational-space vector as x = [Omega; p],
Omega a minimal (three-angle) representation of the orientation. Two are
offered:

- ``zyz``: Omega = (phi, theta, psi), R = Rz(phi) Ry(theta) Rz(psi),
  theta in [0, pi], phi and psi in (-pi, pi].
- ``rpy``: Omega = (roll, pitch, yaw) as in URDF, R = Rz(yaw) Ry(pitch) Rx(roll),
  pitch in [-pi/2, pi/2].

The angular velocity omega (world axes) and the rate of Omega are related by
omega = T(Omega) dOmega/dt; the analytical Jacobian is
J_A = diag(I, T(Omega)^-1) J with J the LOCAL_WORLD_ALIGNED frame Jacobian.

Representation singularities (det T = 0): ``zyz`` at theta = 0 or pi
(det T = -sin theta), ``rpy`` at pitch = +-pi/2 (det T = cos pitch). There the
angles still describe R, with the convention phi = 0 (``zyz``) or yaw = 0
(``rpy``), but T has no inverse: :func:`T_inverse` raises
:class:`~robokin.errors.SingularityError`.
"""

from __future__ import annotations

import math

import numpy as np

from robokin.errors import (  # noqa: F401 - re-exported for robokin.kinematics
    ChoiceError,
    ReferenceNotFound,
    RepresentationNotFound,
    SingularityError,
)
from robokin.spatial import R_from_rpy, R_from_zyz, rpy_from_R, zyz_from_R

REPRESENTATIONS: tuple[str, ...] = ("zyz", "rpy")

#: |det T(Omega)| below which the analytical Jacobian is refused.
SINGULAR_TOL = 1e-9
#: cos(pitch) below which rpy is taken as locked (yaw = 0).
RPY_LOCK_TOL = 1e-12


def check_representation(representation: str, source: str | None = None) -> str:
    """Return ``representation`` if valid, else raise RepresentationNotFound."""
    if representation not in REPRESENTATIONS:
        raise RepresentationNotFound(
            f"unknown orientation representation {representation!r}; "
            f"valid: {', '.join(REPRESENTATIONS)}",
            source=source,
        )
    return representation


def angles_from_R(R: np.ndarray, representation: str) -> np.ndarray:
    """Omega (3,) [rad] of a rotation matrix in ``zyz`` or ``rpy``."""
    check_representation(representation)
    if representation == "zyz":
        return zyz_from_R(R)
    return np.array(rpy_from_R(R, lock_tol=RPY_LOCK_TOL))


def R_from_angles(omega: np.ndarray, representation: str) -> np.ndarray:
    """(3, 3) rotation of Omega in ``zyz`` or ``rpy``."""
    check_representation(representation)
    return R_from_zyz(*omega) if representation == "zyz" else R_from_rpy(*omega)


def T_rate(omega: np.ndarray, representation: str) -> np.ndarray:
    """(3, 3) T(Omega) with angular velocity (world axes) = T(Omega) dOmega/dt."""
    check_representation(representation)
    if representation == "zyz":
        phi, theta, _ = omega
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        return np.array([[0.0, -sf, cf * st], [0.0, cf, sf * st], [1.0, 0.0, ct]])
    _, pitch, yaw = omega
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def T_inverse(
    omega: np.ndarray, representation: str, tol: float = SINGULAR_TOL, source: str | None = None
) -> np.ndarray:
    """(3, 3) T(Omega)^-1 (dOmega/dt = T^-1 omega), closed form.

    Raises:
        SingularityError: |det T| < ``tol`` (zyz: theta = 0 or pi; rpy:
            pitch = +-pi/2).

    """
    check_representation(representation, source)
    if representation == "zyz":
        phi, theta, _ = omega
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        if abs(st) < tol:
            raise SingularityError(
                f"ZYZ representation singularity: theta = {theta:.6g} rad (sin theta = "
                f"{st:.3g}); the analytical Jacobian is undefined (use the geometric one "
                "or rpy)",
                source=source,
            )
        return np.array(
            [[-cf * ct / st, -sf * ct / st, 1.0], [-sf, cf, 0.0], [cf / st, sf / st, 0.0]]
        )
    _, pitch, yaw = omega
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    if abs(cp) < tol:
        raise SingularityError(
            f"RPY representation singularity: pitch = {pitch:.6g} rad (cos pitch = "
            f"{cp:.3g}); the analytical Jacobian is undefined (use the geometric one or zyz)",
            source=source,
        )
    return np.array([[cy / cp, sy / cp, 0.0], [-sy, cy, 0.0], [cy * sp / cp, sy * sp / cp, 1.0]])
