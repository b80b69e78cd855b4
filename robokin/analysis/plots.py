"""Plots (matplotlib, imported lazily) written atomically as PNG files."""

from __future__ import annotations

import numpy as np

from robokin.plotting import require_matplotlib, save_atomic  # noqa: F401 (re-exported)

REACH = "#9ecae1"
DEX = "#08519c"


def _image(ax, occ, mask, color, label, mirror=False):
    """Fill the cells of ``mask`` (chart coordinates) in ``color``."""
    from matplotlib.colors import ListedColormap

    m = np.ma.masked_where(~mask.T, np.ones(mask.T.shape))
    x0, y0 = occ.origin
    x1, y1 = x0 + mask.shape[0] * occ.h, y0 + mask.shape[1] * occ.h
    cmap = ListedColormap([color])
    ax.imshow(
        m,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap=cmap,
        interpolation="nearest",
        vmin=0,
        vmax=1,
    )
    if mirror:
        ax.imshow(
            m[:, ::-1],
            origin="lower",
            extent=(-x1, -x0, y0, y1),
            cmap=cmap,
            interpolation="nearest",
            vmin=0,
            vmax=1,
        )
    ax.plot([], [], "s", color=color, label=label)


def _legend_outside(ax) -> None:
    """The axes' legend below the axes, outside the data."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=8, frameon=False)


def plot_workspace(ws, path, dex=None, title: str = "") -> None:
    """Reachable workspace filled, the dexterous one over it, measures in the legend.

    Planar arm: the plane of motion (two panels: reachable with dexterous over
    it, dexterous alone). Spatial arm: a vertical section through joint 1's axis
    (solid of revolution) or the z = centre section, plus the three projections
    of the sampled tool points.
    """
    plt = require_matplotlib()
    unit = ws.unit
    occ = ws.occupancy
    dmask = dex.mask if dex is not None and dex.mask is not None else None
    dlabel = (
        "dexterous: n/a"
        if dex is None or dex.measure is None
        else f"dexterous {dex.measure:.4g} {unit}"
    )
    rlabel = f"reachable {ws.measure:.4g} {unit}"
    if ws.chart.kind == "plane":
        fig, axes = plt.subplots(1, 2, figsize=(11, 5.2))
        _image(axes[0], occ, occ.occupied, REACH, rlabel)
        if dmask is not None:
            _image(axes[0], occ, dmask, DEX, dlabel)
            _image(axes[1], occ, dmask, DEX, dlabel)
        axes[0].set_title("reachable workspace (dexterous over it)")
        axes[1].set_title("dexterous workspace (every in-plane orientation)")
        if dmask is None or not dmask.any():
            axes[1].text(
                0.5,
                0.5,
                "empty" if dex is not None and dex.measure is not None else "not defined",
                transform=axes[1].transAxes,
                ha="center",
            )
        lim = [
            occ.origin[0],
            occ.origin[0] + occ.occupied.shape[0] * occ.h,
            occ.origin[1],
            occ.origin[1] + occ.occupied.shape[1] * occ.h,
        ]
        for ax in axes:
            ax.plot([0], [0], "k+", ms=12, label="joint 1")
            ax.set_xlim(lim[0], lim[1])
            ax.set_ylim(lim[2], lim[3])
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
            ax.set_xlabel(f"{ws.chart.labels[0]} [m]")
            ax.set_ylabel(f"{ws.chart.labels[1]} [m]")
            _legend_outside(ax)
    else:
        fig, axes = plt.subplots(2, 2, figsize=(11, 10))
        ax = axes[0, 0]
        if ws.chart.kind == "axis":
            _image(ax, occ, occ.occupied, REACH, rlabel, mirror=True)
            if dmask is not None:
                _image(ax, occ, dmask, DEX, dlabel, mirror=True)
            ax.axvline(0, color="k", lw=0.8, ls="--")
            ax.set_title("vertical section through the joint-1 axis")
            ax.set_xlabel("signed distance from the joint-1 axis [m]")
            ax.set_ylabel("along the joint-1 axis [m]")
        else:
            k = occ.occupied.shape[2] // 2
            sec = occ.occupied[:, :, k]
            from robokin.analysis.grid import Occupancy

            o2 = Occupancy(occ.origin[:2], occ.h, sec)
            _image(ax, o2, sec, REACH, rlabel)
            if dmask is not None:
                _image(ax, o2, dmask[:, :, k], DEX, dlabel)
            ax.set_title(f"section z = {occ.origin[2] + (k + 0.5) * occ.h:.3f} m")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        _legend_outside(ax)
        P = ws.world
        for ax, (i, j) in zip(
            (axes[0, 1], axes[1, 0], axes[1, 1]), ((0, 1), (0, 2), (1, 2)), strict=True
        ):
            n = "xyz"
            cells = ax.hexbin(P[:, i], P[:, j], gridsize=70, bins="log", cmap="Blues", mincnt=1)
            fig.colorbar(cells, ax=ax, shrink=0.8, label="tool points per cell (log scale)")
            ax.set_title(f"projection on the {n[i]}{n[j]} plane (tool points, log density)")
            ax.set_xlabel(f"{n[i]} [m]")
            ax.set_ylabel(f"{n[j]} [m]")
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
    fig.suptitle(
        f"{title}: {rlabel}, {dlabel}  ({ws.samples} samples, h = {ws.resolution * 1000:.1f} mm)"
    )
    fig.tight_layout()
    save_atomic(fig, path)


def _arm_points(robot, q) -> np.ndarray:
    names = sorted(
        (f for f in robot.frame_names if f.startswith("link_")), key=lambda f: int(f.split("_")[1])
    )
    return np.array([robot.fk(q, f)[:3, 3] for f in [*names, robot.default_frame]])


def plot_self_motion(robot, sm, path, every: int | None = None) -> None:
    """Arm drawings along a self-motion (tool point fixed) and the joint paths."""
    plt = require_matplotlib()
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(11, 5))
    k = len(sm.Q)
    every = every or max(1, k // 12)
    cmap = plt.get_cmap("viridis")
    for i in range(0, k, every):
        pts = _arm_points(robot, sm.Q[i])
        a0.plot(pts[:, 0], pts[:, 1], "-o", color=cmap(i / max(1, k - 1)), ms=3, lw=1.5)
    tip = robot.fk(sm.Q[0])[:3, 3]
    a0.plot(tip[0], tip[1], "r*", ms=14, label="tool point (held)")
    a0.plot(0, 0, "k+", ms=12)
    a0.set_aspect("equal")
    a0.grid(alpha=0.3)
    _legend_outside(a0)
    progress = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, max(1, k - 1)))
    fig.colorbar(progress, ax=a0, shrink=0.8, label="step along the self-motion")
    a0.set_xlabel("x [m]")
    a0.set_ylabel("y [m]")
    a0.set_title(f"{robot.name}: self-motion on task '{sm.task}'")
    s = np.arange(k)
    for j in range(sm.Q.shape[1]):
        a1.plot(s, sm.Q[:, j], label=f"q{j + 1}")
    a1.set_xlabel("step")
    a1.set_ylabel("joint value [rad]")
    a1.set_title(f"joint paths; max tool drift {sm.drift.max():.1e}")
    a1.grid(alpha=0.3)
    _legend_outside(a1)
    fig.tight_layout()
    save_atomic(fig, path)


__all__ = ["plot_self_motion", "plot_workspace", "require_matplotlib", "save_atomic"]
