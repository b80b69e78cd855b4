"""``robot.show(q)``: the teach page inline in a Jupyter notebook.

Jupyter displays any object with a ``_repr_html_`` method; :class:`NotebookView`
returns the standalone page (:meth:`robokin.viewer.scene.Scene.html`, teach
panel included) in an ``<iframe srcdoc=...>``, so it needs no server and no
IPython import.
"""

from __future__ import annotations

import html


class NotebookView:
    """The standalone viewer page, shown inline by Jupyter.

    Attributes:
        page: The page's HTML.
        height: Height of the inline frame [px].
    """

    def __init__(self, page: str, height: int = 560):
        self.page = page
        self.height = int(height)

    def _repr_html_(self) -> str:
        return (
            f'<iframe srcdoc="{html.escape(self.page, quote=True)}" '
            f'style="width: 100%; height: {self.height}px; border: 0;" '
            'sandbox="allow-scripts"></iframe>'
        )

    def save(self, path) -> None:
        """Write the page as a standalone file (as ``robokin view --html``)."""
        from robokin.description.urdf import write_atomic

        write_atomic(path, self.page)


def show(robot, q=None, height: int = 560, **kwargs) -> NotebookView:
    """The arm at q (default: home) with its teach panel, for a notebook cell.

    Args:
        robot: A Robot (or anything :func:`robokin.load` accepts).
        q: Joint values (nq,), SI.
        height: Height of the inline frame [px].
        **kwargs: For :func:`robokin.viewer.scene_for` (``frames``, ``labels``, ...).
    """
    from robokin.viewer import scene_for

    scene, _ = scene_for(robot, q=q, **kwargs)
    return NotebookView(scene.html(), height=height)
