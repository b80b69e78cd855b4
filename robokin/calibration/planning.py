"""Measurement pose planning: observability indices and an optimal-design search.

The indices are those of Sun and Hollerbach (2008) on the identification
Jacobian of the structurally identifiable parameters, whitened by the noise
sigmas and scaled by each parameter's plausible error (so metres and radians,
positions and orientations are comparable): with s_1 >= ... >= s_p its
singular values over L poses,

* ``O1`` = (s_1 s_2 ... s_p)^(1/p) / sqrt(L)   (Borm and Menq's index),
* ``O3`` = s_p / s_1                           (inverse condition number),
* ``D``  = det(J^T J / L)^(1/p)                (D-optimality, per pose).

O1 and D order designs of a given size alike. :func:`plan_poses` draws M
candidate configurations uniformly inside the joint limits, picks L of them
greedily (the pose that raises log det J^T J most, a rank-k update), then
improves the set by exchanges (Fedorov): each chosen pose is swapped for the
candidate that raises the criterion most, while that helps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.calibration.identifiability import Plausible, r_factor, structural_set
from robokin.calibration.identify import Weights
from robokin.calibration.jacobian import phi_analytic
from robokin.calibration.model import ParamModel
from robokin.errors import RobokinError

CRITERIA = ("O1", "O3", "D")
RANDOM_DRAWS = 5  # random pose sets whose median index is reported as index_random
EXCHANGE_PASSES = 2


def check_criterion(criterion: str) -> str:
    """Return ``criterion`` or raise RobokinError listing the valid names."""
    if criterion not in CRITERIA:
        raise RobokinError(
            f"unknown criterion {criterion!r}; valid: {', '.join(CRITERIA)}", source="--criterion"
        )
    return criterion


def index_from_jacobian(J: np.ndarray, criterion: str) -> float:
    """Observability index of a scaled Jacobian J (L, k, p) (module docstring)."""
    n_poses, p = J.shape[0], J.shape[2]
    flat = J.reshape(-1, p)
    if flat.shape[0] < p:
        return 0.0
    s = np.linalg.svd(r_factor(flat), compute_uv=False)
    if s.size < p or s[-1] <= 0:
        return 0.0
    if criterion == "O3":
        return float(s[-1] / s[0])
    log_mean = float(np.mean(np.log(s)))
    if criterion == "O1":
        return float(np.exp(log_mean) / np.sqrt(n_poses))
    return float(np.exp(2 * log_mean) / n_poses)


@dataclass
class Design:
    """A scaled identification Jacobian factory for one model and parameter set."""

    model: ParamModel
    columns: np.ndarray  # parameter indices (structurally identifiable)
    scale: np.ndarray  # per row (k,) whitening times per column plausible error
    colscale: np.ndarray
    orientation: bool

    @classmethod
    def build(cls, model, candidates, orientation, weights, plausible, Q_probe) -> Design:
        """The structurally identifiable set from configurations ``Q_probe``."""
        w = np.array(
            [1 / weights.position] * 3 + ([1 / weights.orientation] * 3 if orientation else [])
        )
        Phi, _ = phi_analytic(model, model.gamma0, Q_probe, orientation)
        Phi_w = (Phi * w[None, :, None]).reshape(-1, model.size)
        kept = structural_set(Phi_w, candidates)
        return cls(model, kept, w, plausible.vector(model)[kept], orientation)

    def jacobian(self, Q: np.ndarray) -> np.ndarray:
        """(L, k, p) whitened, plausible-error-scaled Jacobian at configurations Q."""
        Phi, _ = phi_analytic(self.model, self.model.gamma0, Q, self.orientation)
        return Phi[:, :, self.columns] * self.scale[None, :, None] * self.colscale


def _gains(J: np.ndarray, Ainv: np.ndarray) -> np.ndarray:
    """Log det(I + J_j A^-1 J_j^T) for every candidate j (D-optimal gain)."""
    K = np.einsum("jkp,pq,jlq->jkl", J, Ainv, J)
    K += np.eye(J.shape[1])
    return np.linalg.slogdet(K)[1]


def _o3_values(J: np.ndarray, A: np.ndarray) -> np.ndarray:
    """s_min / s_max of A + J_j^T J_j for every candidate j."""
    ev = np.linalg.eigvalsh(A[None] + np.einsum("jkp,jkq->jpq", J, J))
    return np.sqrt(np.maximum(ev[:, 0], 0.0) / ev[:, -1])


def select_poses(J: np.ndarray, n: int, criterion: str) -> np.ndarray:
    """Indices of ``n`` of the candidate poses J (M, k, p) maximising ``criterion``."""
    m, _, p = J.shape
    ridge = 1e-9 * float(np.einsum("jkp,jkp->", J, J)) / max(m, 1) + 1e-300
    A = ridge * np.eye(p)
    chosen: list[int] = []
    free = np.ones(m, bool)
    for _ in range(n):  # greedy D-optimal start
        g = _gains(J, np.linalg.inv(A))
        g[~free] = -np.inf
        j = int(np.argmax(g))
        chosen.append(j)
        free[j] = False
        A += J[j].T @ J[j]
    for _ in range(EXCHANGE_PASSES):
        improved = False
        for pos in range(n):
            i = chosen[pos]
            A_minus = A - J[i].T @ J[i] + ridge * np.eye(p) * 0
            if criterion == "O3":
                v = _o3_values(J, A_minus)
            else:
                v = _gains(J, np.linalg.pinv(A_minus))
            own = v[i]
            v[~free] = -np.inf
            j = int(np.argmax(v))
            if v[j] > own + 1e-9 * max(abs(own), 1.0):
                chosen[pos] = j
                free[i], free[j] = True, False
                A = A_minus + J[j].T @ J[j]
                improved = True
        if not improved:
            break
    return np.array(chosen, dtype=int)


def random_index(design: Design, n: int, criterion: str, rng, draws: int = RANDOM_DRAWS) -> float:
    """Median index of ``draws`` sets of ``n`` configurations uniform in the limits."""
    t = design.model.table
    values = [
        index_from_jacobian(
            design.jacobian(rng.uniform(t.lower_limits(), t.upper_limits(), (n, t.nq))), criterion
        )
        for _ in range(draws)
    ]
    return float(np.median(values))


def plan_poses(
    table,
    poses: int,
    candidates: int = 2000,
    criterion: str = "O1",
    seed: int = 0,
    identify="dh",
    parameterization: str = "auto",
    orientation: bool = False,
    weights: Weights | None = None,
    plausible: Plausible | None = None,
) -> dict:
    """Plan ``poses`` measurement configurations inside the limits (module docstring).

    Args:
        table: Nominal table.
        poses: L, the number of configurations to plan.
        candidates: M, the candidate configurations drawn (uniform in the limits).
        criterion: ``O1``, ``O3`` or ``D``.
        seed: Seed of ``numpy.random.default_rng``.
        identify: Parameter groups the calibration will estimate.
        parameterization: As for :func:`~robokin.calibration.calibrate`.
        orientation: Plan for full-pose measurements (default position only).
        weights: Noise sigmas (their ratio matters for full-pose data).
        plausible: Plausible parameter errors (column scaling).

    Returns:
        {"Q": (L, nq) configurations, "poses", "criterion", "index",
        "index_random" (median over random sets of L), "parameters": count}.

    Raises:
        RobokinError: Bad counts or criterion.
    """
    from robokin.calibration.model import hayati_rows, parse_identify

    check_criterion(criterion)
    if poses < 1:
        raise RobokinError(f"must be at least 1, got {poses}", source="--poses")
    if candidates < poses:
        raise RobokinError(
            f"must be at least --poses ({poses}), got {candidates}", source="--candidates"
        )
    model = ParamModel(table)
    mask = model.candidates(parse_identify(identify), hayati_rows(table, parameterization))
    rng = np.random.default_rng(seed)
    lo, hi = table.lower_limits(), table.upper_limits()
    Qc = rng.uniform(lo, hi, (candidates, table.nq))
    design = Design.build(
        model, mask, orientation, weights or Weights(), plausible or Plausible(), Qc[:200]
    )
    J = design.jacobian(Qc)
    chosen = select_poses(J, poses, criterion)
    return {
        "Q": Qc[chosen],
        "poses": poses,
        "criterion": criterion,
        "index": index_from_jacobian(J[chosen], criterion),
        "index_random": random_index(design, poses, criterion, rng),
        "parameters": int(design.columns.size),
    }


def pose_quality(model, meas, columns, weights, plausible, criterion="O1") -> dict:
    """The index of the measured configurations against random ones of the same count.

    Args:
        model: The parameterised model.
        meas: The measurements (their configurations and kind are used).
        columns: The structurally identifiable parameters (indices).
        weights: Noise sigmas.
        plausible: Plausible parameter errors.
        criterion: ``O1``, ``O3`` or ``D``.

    The random baseline is the median over RANDOM_DRAWS sets of the same count
    (one set above 200 poses, where the index varies little between sets).
    """
    check_criterion(criterion)
    w = np.array(
        [1 / weights.position] * 3 + ([1 / weights.orientation] * 3 if meas.has_orientation else [])
    )
    cols = np.asarray(columns, dtype=int)
    design = Design(model, cols, w, plausible.vector(model)[cols], meas.has_orientation)
    index = index_from_jacobian(design.jacobian(meas.Q), criterion)
    draws = RANDOM_DRAWS if meas.n <= 200 else 1
    rand = random_index(design, meas.n, criterion, np.random.default_rng(0), draws)
    return {
        "criterion": criterion,
        "index": index,
        "index_random": rand,
        "gain": index / rand if rand > 0 else None,
    }


def text_from_poses(Q: np.ndarray) -> str:
    """CSV text of configurations: header q1..qn, 17 significant digits."""
    lines = [",".join(f"q{k}" for k in range(1, Q.shape[1] + 1))]
    lines += [",".join(repr(float(v)) for v in row) for row in Q]
    return "\n".join(lines) + "\n"


def read_poses(path, nq: int) -> np.ndarray:
    """Configurations (L, nq) from a CSV file with the header q1..qn (``plan-poses`` output).

    Raises:
        MeasurementError: Missing file, wrong header, a value that is not a
            finite number, or no configurations.
    """
    import math

    from robokin.calibration.measurements import MAX_FILE_BYTES
    from robokin.errors import MeasurementError
    from robokin.textfile import read_text

    text = read_text(path, MeasurementError, MAX_FILE_BYTES)
    lines = [
        (k, ln) for k, ln in enumerate(text.splitlines(), 1) if ln.strip() and ln.strip()[0] != "#"
    ]
    expected = [f"q{k}" for k in range(1, nq + 1)]
    if not lines or [c.strip() for c in lines[0][1].split(",")] != expected:
        raise MeasurementError(
            f"expected the header {','.join(expected)}", source=str(path), where="line 1"
        )
    rows = []
    for k, line in lines[1:]:
        cells = line.split(",")
        if len(cells) != nq:
            raise MeasurementError(
                f"{len(cells)} values, expected {nq}", source=str(path), where=f"line {k}"
            )
        try:
            row = [float(c) for c in cells]
        except ValueError as err:
            raise MeasurementError("not a number", source=str(path), where=f"line {k}") from err
        if not all(math.isfinite(v) for v in row):
            raise MeasurementError("values must be finite", source=str(path), where=f"line {k}")
        rows.append(row)
    if not rows:
        raise MeasurementError("no configurations after the header", source=str(path))
    return np.array(rows)
