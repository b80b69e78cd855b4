"""The report of a URDF chain calibration: JSON-ready dict and plain-words summary."""

from __future__ import annotations

import math

import numpy as np

from robokin.calibration.chain_fit import FAR_ABOVE, ChainFit, register, rms
from robokin.calibration.chain_use import text_digest
from robokin.calibration.measurements import outside_ranges


def _finite(x):
    return float(x) if x is not None and math.isfinite(x) else None


def validation(fit: ChainFit, data) -> dict:
    """Held-out RMS [m]: with the training frame, and with the frame re-registered.

    ``outside``: the held-out postures with a joint outside the fitting data's
    range (the model extrapolates there), their count, joints and RMS, and the
    RMS of the others (``inside``).
    """
    model = fit.model
    out = {"rms": rms(model, fit.theta, fit.T_meas_base, data)}
    Q_fit = data.Q[:0] if fit.Q is None else fit.Q
    mask, joints = (
        outside_ranges(Q_fit, data.Q, model.joint_names)
        if Q_fit.size
        else (
            np.zeros(data.n, bool),
            [],
        )
    )
    out["outside"] = {"postures": int(mask.sum()), "of": int(data.n), "joints": joints}
    if mask.any() and not mask.all():
        for key, rows in (("rms", np.flatnonzero(mask)), ("rms_inside", np.flatnonzero(~mask))):
            out["outside"][key] = rms(model, fit.theta, fit.T_meas_base, data.subset(rows))
    F, _ = register(model, fit.theta, data, True, False)
    out["rms_frame_refitted"] = rms(model, fit.theta, F, data)
    # the nominal robot with the frame and markers registered on the fitting data
    out["rms_before"] = rms(model, fit.theta_registered, fit.T_registered, data)
    return out


def chain_report(fit: ChainFit, source: str, measurements: int, held_out=None) -> dict:
    """JSON-ready report (contract 5.1: ``frame``, ``markers``, per data set ``rms``)."""
    model = fit.model
    sd = np.sqrt(np.maximum(np.diag(fit.covariance), 0.0))
    std = dict(zip(fit.kept.tolist(), sd, strict=True))
    params = []
    start = np.zeros(model.size) if fit.theta_registered is None else fit.theta_registered
    for j in np.flatnonzero(fit.candidates):
        p = model.parameters[j]
        entry = {
            "name": p.name,
            "group": p.group,
            "unit": p.unit,
            # where the fit started: 0 for a correction to the URDF, the
            # registered value for the frame and the markers
            "nominal": float(start[j]),
            "estimated": float(fit.theta[j]),
            "identifiable": int(j) in std,
            "std": _finite(std.get(int(j))),
        }
        if int(j) not in std:
            entry["held_because"] = fit.held.get(int(j), "dependent")
        params.append(entry)
    markers = model.marker_points(fit.theta)
    names = [model.names[j] for j in fit.kept]
    corr = fit.covariance / np.outer(sd, sd) if sd.size and np.all(sd > 0) else fit.covariance
    rep = {
        "robot": model.tree.name,
        "source": source,
        "source_sha256": None if model.urdf_text is None else text_digest(model.urdf_text),
        "base": model.base,
        "tip": model.tip,
        "joints": model.joint_names,
        "identify": list(fit.groups),
        "measurements": measurements,
        "equations": fit.equations,
        "parameters": params,
        "candidates": len(params),
        "identifiable": int(fit.kept.size),
        "unidentifiable": [model.names[j] for j in sorted(fit.held)],
        "frame": {"T_meas_base": fit.T_meas_base.tolist()},
        "markers": {name: markers[k].tolist() for k, name in enumerate(model.markers)},
        "rms": {"fit": fit.rms_after},
        "residuals": {
            "fit": {
                "nominal_unregistered": fit.rms_before,
                "nominal_registered": fit.rms_registered,
                "after": fit.rms_after,
            }
        },
        "iterations": fit.iterations,
        "converged": fit.converged and not fit.failed,
        "failed": fit.failed,
        "message": fit.message,
        "noise_sigma": {"position": _finite(fit.noise_sigma)},
        "weights": {"position": fit.sigma},
        "warnings": list(fit.warnings),
        "correlations": {"names": names, "matrix": corr.tolist()},
    }
    if held_out is not None:
        rep["rms"]["validate"] = held_out["rms"]
        rep["validate_outside_ranges"] = o = held_out["outside"]
        if o["postures"]:
            where = (
                f" ({o['rms']['overall'] * 1e3:.2f} mm RMS there, "
                f"{o['rms_inside']['overall'] * 1e3:.2f} mm on the others)"
                if "rms" in o
                else ""
            )
            rep["warnings"].append(
                f"{o['postures']} of {o['of']} validation postures lie outside the joint "
                f"ranges of the fitting data ({', '.join(o['joints'])}): the model "
                f"extrapolates there{where}"
            )
        rep["rms"]["validate_frame_refitted"] = held_out["rms_frame_refitted"]
        rep["residuals"]["validate"] = {"before": held_out["rms_before"], "after": held_out["rms"]}
    return rep


def add_urdf_section(rep: dict, geometry: ChainFit, held_out=None) -> None:
    """``rep["urdf"]``: the rigid fit the URDF is written from, when it is not the main fit."""
    model = geometry.model
    markers = model.marker_points(geometry.theta)
    rep["urdf"] = {
        "identify": list(geometry.groups),
        "identifiable": int(geometry.kept.size),
        "frame": {"T_meas_base": geometry.T_meas_base.tolist()},
        "markers": {name: markers[k].tolist() for k, name in enumerate(model.markers)},
        "rms": {"fit": geometry.rms_after},
    }
    if held_out is not None:
        rep["urdf"]["rms"]["validate"] = held_out["rms"]


def chain_summary(rep: dict) -> str:
    """A few lines in plain words for the terminal."""
    mm = 1e3
    fit = rep["residuals"]["fit"]
    lines = [
        f"{rep['robot']} {rep['base']} -> {rep['tip']}: {rep['measurements']} poses, "
        f"{rep['equations']} measured coordinates; estimated {rep['identifiable']} of "
        f"{rep['candidates']} parameters ({', '.join(rep['identify'])})",
        f"error of the nominal model: {fit['nominal_unregistered']['overall'] * mm:.2f} mm "
        f"before registering the measurement frame, "
        f"{fit['nominal_registered']['overall'] * mm:.2f} mm after",
        f"error after calibration (training data): {fit['after']['overall'] * mm:.2f} mm RMS",
    ]
    if "validate" in rep["rms"]:
        v = rep["rms"]
        lines.append(
            f"held-out data: {rep['residuals']['validate']['before']['overall'] * mm:.2f} mm "
            f"with the nominal model (frame and markers registered) -> "
            f"{v['validate']['overall'] * mm:.2f} mm calibrated "
            f"({v['validate_frame_refitted']['overall'] * mm:.2f} mm with the measurement "
            "frame fitted again)"
        )
    if "urdf" in rep:
        u = rep["urdf"]["rms"]
        held = f", held out {u['validate']['overall'] * mm:.2f} mm" if "validate" in u else ""
        why = (
            "; full_params: these markers do not give the tip's orientation"
            if "full_params" in rep["urdf"]["identify"] and "full_params" not in rep["identify"]
            else ""
        )
        lines.append(
            "the joint compliances (gravity deflection) are in the report (robokin fk "
            "--calibration applies them); a URDF cannot hold them: it is written from the rigid "
            f"fit ({', '.join(rep['urdf']['identify'])}{why}): {u['fit']['overall'] * mm:.2f} mm "
            f"on the fitting data{held}"
        )
    if rep["unidentifiable"]:
        shown = ", ".join(rep["unidentifiable"][:12])
        more = len(rep["unidentifiable"]) - 12
        lines.append(
            f"held at nominal, because these data cannot separate them from the others: "
            f"{shown}{f' and {more} more (see the report)' if more > 0 else ''}"
        )
    lines += [f"warning: {w}" for w in rep["warnings"]]
    return "\n".join(lines)


def failure_line(rep: dict) -> str:
    """The one line of a failed fit (residual far above the noise)."""
    a = rep["residuals"]["fit"]["after"]["overall"]
    s = rep["weights"]["position"]
    return (
        f"calibration failed: the residual stays at {a * 1e3:.3g} mm RMS "
        f"({a / 3**0.5 * 1e3:.3g} mm per coordinate), more than {FAR_ABOVE:g} x the noise "
        f"sigma {s * 1e3:.3g} mm (wrong joint columns, chain or markers? if the noise is "
        "really larger, say so with --sigma-position)"
    )
