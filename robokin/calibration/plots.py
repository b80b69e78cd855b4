"""Pictures of a calibration: residuals per pose, parameters with std, correlations.

One figure (PNG bytes, matplotlib imported lazily): per data set the error of
every pose before and after calibration [mm]; the estimated parameters with
their std (in mm or mrad); the correlation matrix of the estimates as an
image with a colour bar. :func:`html_report` wraps it with the text summary
and a parameter table in one self-contained page.
"""

from __future__ import annotations

import base64
import html
import io

import numpy as np


def png_from_parts(per_pose: dict, params: list, corr_names: list, corr) -> bytes:
    """The figure as PNG bytes.

    Args:
        per_pose: Data set name -> (before (l,), after (l,)) pose errors [m].
        params: (name, estimate, std, unit) of the estimated parameters (SI).
        corr_names: Names of the correlation matrix rows.
        corr: Correlation matrix (p, p).
    """
    from robokin.plotting import require_matplotlib

    plt = require_matplotlib()
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.2), gridspec_kw={"width_ratios": [1.3, 1, 1]})
    ax = axes[0]
    for k, (name, (before, after)) in enumerate(per_pose.items()):
        x = np.arange(1, len(before) + 1)
        ax.plot(x, np.asarray(before) * 1e3, "o", ms=3, color=f"C{2 * k}", label=f"{name}: nominal")
        ax.plot(
            x,
            np.asarray(after) * 1e3,
            "s",
            ms=3,
            color=f"C{2 * k + 1}",
            label=f"{name}: calibrated",
        )
    ax.set_xlabel("pose")
    ax.set_ylabel("position error [mm]")
    ax.set_yscale("log")
    ax.set_title("error per pose, before and after")
    ax.legend(loc="upper left", bbox_to_anchor=(0, -0.12), ncol=2, fontsize=8)
    ax = axes[1]
    scale = [1e3] * len(params)
    est = [p[1] * s for p, s in zip(params, scale, strict=True)]
    std = [(p[2] or 0.0) * s for p, s in zip(params, scale, strict=True)]
    y = np.arange(len(params))
    ax.errorbar(est, y, xerr=std, fmt="o", ms=3, capsize=2)
    ax.set_yticks(y, [f"{p[0]} [{'mm' if p[3] == 'm' else 'mrad'}]" for p in params], fontsize=6)
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.invert_yaxis()
    ax.set_title("estimates with their std (correction from nominal)")
    ax = axes[2]
    if len(corr_names):
        im = ax.imshow(np.asarray(corr), cmap="RdBu_r", vmin=-1, vmax=1)
        fig.colorbar(im, ax=ax, fraction=0.046, label="correlation")
        ticks = np.arange(len(corr_names))
        ax.set_xticks(ticks, corr_names, rotation=90, fontsize=5)
        ax.set_yticks(ticks, corr_names, fontsize=5)
    ax.set_title("correlation of the estimates")
    fig.tight_layout()
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, dpi=110, format="png")
    finally:
        plt.close(fig)
    return buffer.getvalue()


def html_report(title: str, summary: str, png: bytes, params: list) -> str:
    """A self-contained HTML page: summary, the figure, the parameter table."""
    rows = "".join(
        f"<tr><td>{html.escape(p[0])}</td><td>{p[1]:.6g}</td>"
        f"<td>{'' if p[2] is None else f'{p[2]:.3g}'}</td><td>{p[3]}</td></tr>"
        for p in params
    )
    img = base64.b64encode(png).decode("ascii")
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title></head><body>"
        f"<h1>{html.escape(title)}</h1><pre>{html.escape(summary)}</pre>"
        f"<img alt='calibration figure' src='data:image/png;base64,{img}' style='max-width:100%'>"
        "<table border='1'><tr><th>parameter</th><th>estimate (SI)</th><th>std</th>"
        f"<th>unit</th></tr>{rows}</table></body></html>\n"
    )


def parts_from_report(rep: dict) -> tuple[list, list, np.ndarray]:
    """(params, correlation names, correlation matrix) of a report with ``parameters``."""
    params = [
        (p["name"], p.get("delta", p.get("estimated")), p["std"], p["unit"])
        for p in rep["parameters"]
        if p["identifiable"]
    ]
    corr = rep.get("correlations", {})
    return params, corr.get("names", []), np.asarray(corr.get("matrix", np.zeros((0, 0))))
