"""Joint space vs operational space: workspace, dexterity, redundancy, accuracy.

Notes section 2.10: the reachable and dexterous workspace fixed by geometry and
joint ranges, kinematic redundancy (m < N), manipulability, and accuracy vs
repeatability.
"""

from robokin.analysis.dexterous import DexterousResult, dexterous, planar_3r_dexterous_radii
from robokin.analysis.workspace import WorkspaceResult, workspace

__all__ = [
    "DexterousResult",
    "WorkspaceResult",
    "dexterous",
    "planar_3r_dexterous_radii",
    "workspace",
]


def demo_section(out_dir, progress=None) -> str:
    """Write the planar_2r / planar_3r workspace plots and a self-motion plot.

    Returns:
        A short multi-line summary (measures vs exact values, self-motion drift).
    """
    from pathlib import Path

    import numpy as np

    from robokin.analysis.plots import plot_self_motion, plot_workspace
    from robokin.analysis.redundancy import redundancy, self_motion
    from robokin.kinematics.factory import load

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = []
    progress = progress or (lambda message: None)
    # planar_2r's dexterous set is empty and its reachable area refined exactly: 2**16
    # samples suffice; planar_3r's dexterous disk needs 2**18 (2**16: ~6% off its exact area)
    for name, samples in (("planar_2r", 2**16), ("planar_3r", 2**18)):
        progress(f"workspace of {name} ...")
        robot = load(name)
        a = [row.a for row in robot.table.rows]
        # full range: 2R an annulus 4 pi a1 a2; 3R (a3 < a1 - a2) a disk of radius sum(a)
        exact = 4 * np.pi * a[0] * a[1] if len(a) == 2 else np.pi * sum(a) ** 2
        ws = workspace(robot, samples=samples)
        dx = dexterous(robot, ws)
        path = out / f"workspace_{name}.png"
        plot_workspace(ws, path, dex=dx, title=name)
        lines.append(
            f"{name}: reachable {ws.measure:.4f} m^2 (exact {exact:.4f}), "
            f"dexterous {dx.measure:.4f} m^2 -> {path}"
        )
    progress("self-motion of planar_3r ...")
    robot = load("planar_3r")
    res = redundancy(robot, "planar")
    sm = self_motion(robot, res.q, "planar")
    path = out / "self_motion_planar_3r.png"
    plot_self_motion(robot, sm, path)
    lines.append(
        f"planar_3r self-motion: {len(sm.Q) - 1} steps, tool drift {sm.drift.max():.1e} m -> {path}"
    )
    return "\n".join(lines)


__all__ += ["demo_section"]
