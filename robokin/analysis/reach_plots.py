"""Slices of a reachability map (matplotlib, lazy), written atomically as PNG."""

from __future__ import annotations

import numpy as np

from robokin.analysis.plots import require_matplotlib, save_atomic


def _slice_index(m, axis: int) -> int:
    """The slice through the base origin along ``axis``, clipped to the grid."""
    k = int(np.floor((0.0 - m.origin[axis]) / m.voxel))
    return int(np.clip(k, 0, m.index.shape[axis] - 1))


def plot_reachability(m, path, title: str = "") -> None:
    """The index as colour: the plane of a planar arm, else xy, xz, yz slices through the base.

    Unreachable voxels (index 0) are left white; the colour bar runs 0..1.
    """
    plt = require_matplotlib()
    names = "xyz"
    if m.planar:
        panels = [(2, 0)]
    else:
        panels = [(2, _slice_index(m, 2)), (1, _slice_index(m, 1)), (0, _slice_index(m, 0))]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 5.2), squeeze=False)
    image = None
    for ax, (axis, k) in zip(axes[0], panels, strict=True):
        sec = np.take(m.index, k, axis=axis)
        i, j = [a for a in range(3) if a != axis]
        lo = m.origin[[i, j]]
        hi = lo + np.array(sec.shape) * m.voxel
        data = np.ma.masked_where(sec.T <= 0, sec.T)
        image = ax.imshow(
            data,
            origin="lower",
            extent=(lo[0], hi[0], lo[1], hi[1]),
            cmap="viridis",
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        ax.plot([0], [0], "k+", ms=12)
        c = m.origin[axis] + (k + 0.5) * m.voxel
        ax.set_title(
            "plane of motion" if m.planar else f"slice {names[axis]} = {c:.3f} m", fontsize=10
        )
        ax.set_xlabel(f"{names[i]} [m]")
        ax.set_ylabel(f"{names[j]} [m]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    fig.colorbar(image, ax=list(axes[0]), shrink=0.85, label="reachability index")
    d = m.to_dict()
    fig.suptitle(
        f"{title or m.robot}: voxel {m.voxel * 1000:.0f} mm, {d['orientations']} orientations\n"
        f"{d['reachable_voxels']} reachable voxels, mean index {d['mean_index']:.2f}",
        fontsize=10,
    )
    save_atomic(fig, path)


__all__ = ["plot_reachability"]
