"""matplotlib on demand (Agg backend, a writable config folder) and atomic PNG files.

A leaf of the bottom layer, so that every package that plots (analysis,
calibration, the commands) shares it without importing another algorithm package.
"""

from __future__ import annotations

from robokin.errors import OptionalDependencyError


def require_matplotlib():
    """Import matplotlib with the Agg backend, or raise OptionalDependencyError."""
    from robokin.cachedirs import matplotlib_config_ready

    matplotlib_config_ready()  # a writable MPLCONFIGDIR (read-only HOME: a private temp one)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise OptionalDependencyError("matplotlib", "plots", "plotting") from err
    return plt


def save_atomic(fig, path) -> None:
    """Save a figure as PNG, atomically and keeping an overwritten file's mode."""
    import io

    from robokin.outputs import write_atomic

    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, dpi=110, format="png")
        write_atomic(path, buffer.getvalue())
    finally:
        fig.clf()
        import matplotlib.pyplot as plt

        plt.close(fig)


__all__ = ["require_matplotlib", "save_atomic"]
