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
    (sigmas used), ``warnings``; issue 13: ``parameterization`` (``mode``,
    ``hayati_rows``, ``parallel_pairs``), ``plausible`` (the identifiability
    scale), ``loss``, ``outliers`` (1-based pose numbers of the fitting data),
    ``correlations`` (``names``, ``matrix`` of the estimated parameters;
    ``strong``: pairs with |rho| > 0.9), ``pose_quality`` (``criterion``,
    ``index``, ``index_random``, ``gain``). A held parameter carries
    ``held_because`` (``no effect``, ``dependent`` or ``noise``: it could not
    be determined better than its plausible error) and ``predicted_std``, the
    std it would have had if estimated next to the others (None: not at all).
    ``fixed_by_construction``: candidates that no data can separate from the
    others (redundant by the model's structure, e.g. ``base.z`` next to ``d_1``).
    """
    from robokin.calibration.model import parallel_axes

    model, sol = result.model, result.solution
    ident = sol.identifiability
    sd = np.sqrt(np.maximum(np.diag(sol.covariance), 0.0))
    std = dict(zip(ident.kept.tolist(), sd, strict=True))
    prior = result.plausible.vector(model)
    params = []
    for j in np.flatnonzero(result.candidates):
        p = model.parameters[j]
        nominal, estimated = float(model.gamma0[j]), float(sol.gamma[j])
        entry = {
            "name": p.name,
            "group": p.group,
            "row": p.row or None,
            "unit": p.unit,
            "nominal": nominal,
            "estimated": estimated,
            "delta": estimated - nominal,
            "identifiable": int(j) in std,
            "std": _finite(std[int(j)]) if int(j) in std else None,
            "plausible_error": float(prior[j]),
        }
        if int(j) not in std:
            entry["held_because"] = ident.reasons.get(int(j), "dependent")
            entry["predicted_std"] = _finite(ident.predicted_std.get(int(j), math.inf))
        params.append(entry)
    names = [model.names[j] for j in ident.kept]
    corr = sol.covariance / np.outer(sd, sd) if sd.size and np.all(sd > 0) else sol.covariance
    strong = [
        [names[a], names[b], float(corr[a, b])]
        for a in range(len(names))
        for b in range(a + 1, len(names))
        if abs(corr[a, b]) > 0.9
    ]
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
        "parameterization": {
            "mode": result.parameterization,
            "hayati_rows": list(result.hayati),
            "parallel_pairs": [
                [i, j, angle] for i, j, angle in parallel_axes(result.nominal, 0.05)
            ],
        },
        "plausible": {
            "length": result.plausible.length,
            "angle": result.plausible.angle,
            "frame_length": result.plausible.frame_length,
            "frame_angle": result.plausible.frame_angle,
        },
        "loss": sol.loss,
        "outliers": [int(j) + 1 for j in sol.outliers],
        "correlations": {"names": names, "matrix": corr.tolist(), "strong": strong},
        "pose_quality": result.pose_quality,
        "fixed_by_construction": list(getattr(result, "by_construction", ())),
    }


def summary_from_result(result) -> str:
    """A few lines for the terminal."""
    rep = report_from_result(result)
    lines = [
        f"{rep['robot']}: {rep['measurements']} {rep['measurement_kind']} measurements; "
        f"estimated {rep['identifiable']} of {rep['candidates']} parameters",
        f"{'converged' if rep['converged'] else 'NOT converged'} after {rep['iterations']} "
        f"iterations ({rep['message']})",
    ]
    label = {"fit": "error on the fitting data", "validate": "error on the held-out data"}
    for part, data in rep["residuals"].items():
        b, a = data["before"], data["after"]
        line = (
            f"{label.get(part, part)}: position RMS {b['position_rms'] * 1e3:.4g} mm nominal "
            f"-> {a['position_rms'] * 1e3:.4g} mm calibrated"
        )
        if "orientation_rms" in b:
            line += (
                f", orientation {b['orientation_rms'] * 1e3:.4g} -> "
                f"{a['orientation_rms'] * 1e3:.4g} mrad"
            )
        lines.append(line)
    noise = ", ".join(
        f"{k} {v * 1e3:.3g} {'mm' if k == 'position' else 'mrad'}"
        for k, v in rep["noise_sigma"].items()
        if v is not None
    )
    lines.append(f"measurement noise estimated from the residuals: {noise}")
    if rep.get("fixed_by_construction"):
        lines.append(
            "not estimated, since no measurement can tell them apart from the others: "
            + ", ".join(rep["fixed_by_construction"])
        )
    hay = rep["parameterization"]["hayati_rows"]
    if hay:
        lines.append(
            f"Hayati rows (beta instead of d): {', '.join(str(i) for i in hay)} "
            f"(parameterization {rep['parameterization']['mode']})"
        )
    pq = rep["pose_quality"]
    if pq and pq.get("gain") is not None:
        lines.append(
            f"choice of poses: {pq['gain']:.3g} times as informative as random poses of the "
            f"same count (observability index {pq['criterion']}: {pq['index']:.4g} against "
            f"{pq['index_random']:.4g})"
        )
    lines += [f"warning: {w}" for w in rep["warnings"]]
    return "\n".join(lines)
