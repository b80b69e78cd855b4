"""The calibration report: a JSON-ready dict and a short text summary."""

from __future__ import annotations

import math

import numpy as np


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def report_from_result(result) -> dict:
    """JSON-ready report of a :class:`~robokin.calibration.api.CalibrationResult`.

    Keys: ``robot``, ``convention``, ``identify``, ``measurements``,
    ``measurement_kind`` (``position`` | ``pose``), ``parameters`` (one entry
    per candidate: name, unit, nominal, estimated, delta, identifiable, std),
    ``identifiable`` (count), ``candidates`` (count), ``unidentifiable``
    (names), ``rank``, ``indices`` (condition_number, min_singular_value,
    max_singular_value, noise_amplification, observability), ``residuals``
    (``fit`` and ``validate``: ``before``/``after`` RMS), ``iterations``,
    ``converged``, ``message``, ``noise_sigma`` (estimated), ``weights``
    (sigmas used), ``warnings``.
    """
    model, sol = result.model, result.solution
    ident = sol.identifiability
    std = dict(
        zip(ident.kept.tolist(), np.sqrt(np.maximum(np.diag(sol.covariance), 0.0)), strict=True)
    )
    params = []
    for j in np.flatnonzero(result.candidates):
        p = model.parameters[j]
        nominal, estimated = float(model.gamma0[j]), float(sol.gamma[j])
        params.append(
            {
                "name": p.name,
                "group": p.group,
                "row": p.row or None,
                "unit": p.unit,
                "nominal": nominal,
                "estimated": estimated,
                "delta": estimated - nominal,
                "identifiable": int(j) in std,
                "std": _finite(std[int(j)]) if int(j) in std else None,
            }
        )
    s = ident.singular_values
    residuals = {"fit": {"before": result.fit_before, "after": result.fit_after}}
    if result.validate_before is not None:
        residuals["validate"] = {"before": result.validate_before, "after": result.validate_after}
    weights = {"position": result.weights.position}
    if "orientation_rms" in result.fit_before:
        weights["orientation"] = result.weights.orientation
    return {
        "robot": result.nominal.name,
        "convention": result.nominal.convention,
        "identify": list(result.identify),
        "measurements": result.measurements,
        "measurement_kind": "pose" if "orientation_rms" in result.fit_before else "position",
        "parameters": params,
        "candidates": len(params),
        "identifiable": int(ident.kept.size),
        "unidentifiable": result.unidentifiable,
        "rank": ident.rank,
        "indices": {
            "condition_number": _finite(ident.condition_number),
            "min_singular_value": ident.min_singular_value,
            "max_singular_value": float(s[0]) if s.size else 0.0,
            "noise_amplification": ident.noise_amplification,
            "observability": ident.observability,
        },
        "residuals": residuals,
        "iterations": sol.iterations,
        "converged": sol.converged,
        "message": sol.message,
        "noise_sigma": {k: _finite(v) for k, v in result.noise_sigma.items()},
        "weights": weights,
        "warnings": list(result.warnings),
    }


def summary_from_result(result) -> str:
    """A few lines for the terminal."""
    rep = report_from_result(result)
    lines = [
        f"{rep['robot']}: {rep['measurements']} {rep['measurement_kind']} measurements, "
        f"{rep['identifiable']}/{rep['candidates']} parameters identifiable "
        f"(condition number {rep['indices']['condition_number'] or float('inf'):.3g})",
        f"{'converged' if rep['converged'] else 'NOT converged'} after {rep['iterations']} "
        f"iterations ({rep['message']})",
    ]
    for part, data in rep["residuals"].items():
        b, a = data["before"], data["after"]
        line = f"{part}: position RMS {b['position_rms']:.3e} m -> {a['position_rms']:.3e} m"
        if "orientation_rms" in b:
            line += (
                f", orientation RMS {b['orientation_rms']:.3e} -> {a['orientation_rms']:.3e} rad"
            )
        lines.append(line)
    noise = ", ".join(f"{k} {v:.3e}" for k, v in rep["noise_sigma"].items() if v is not None)
    lines.append(f"estimated noise sigma: {noise}")
    lines += [f"warning: {w}" for w in rep["warnings"]]
    return "\n".join(lines)
