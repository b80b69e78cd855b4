"""Plots: a colour bar on every density or index panel, legends outside the data."""

from __future__ import annotations

import pytest

import robokin
from robokin.analysis import plots

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")


@pytest.fixture
def figures(monkeypatch):
    caught = []
    monkeypatch.setattr(plots, "save_atomic", lambda fig, path: caught.append(fig))
    return caught


def _colorbar_axes(fig):
    return [ax for ax in fig.axes if getattr(ax, "_colorbar", None) is not None]


def _legends_outside(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box, area = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
        assert not box.overlaps(area), f"legend over the data of {ax.get_title()!r}"


@pytest.mark.slow
def test_workspace_projections_have_colour_bars_and_legends_outside(figures):
    from robokin.analysis.workspace import workspace

    ws = workspace(robokin.load("stanford"), samples=2000, seed=0)
    plots.plot_workspace(ws, "unused.png", title="stanford")
    (fig,) = figures
    hexbins = [ax for ax in fig.axes if ax.collections and "projection" in ax.get_title()]
    assert len(hexbins) == 3
    assert len(_colorbar_axes(fig)) == 3
    _legends_outside(fig)


@pytest.mark.slow
def test_self_motion_colour_bar_and_legends_outside(figures):
    from robokin.analysis.redundancy import redundancy, self_motion

    robot = robokin.load("planar_3r")
    res = redundancy(robot, "planar", None)
    plots.plot_self_motion(robot, self_motion(robot, res.q, "planar"), "unused.png")
    (fig,) = figures
    assert len(_colorbar_axes(fig)) == 1
    _legends_outside(fig)
