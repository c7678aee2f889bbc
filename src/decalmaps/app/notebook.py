"""The viewer in a notebook: the interactive widget, or a static image where no widget can run.

The widget is rendercanvas's notebook canvas (``rendercanvas.anywidget``, an ipywidgets widget
that shows each frame as an image the kernel sends, and sends pointer, wheel and key events
back); the :class:`~decalmaps.app.viewer.Viewer` draws into it exactly as into a desktop window.
Without it (the ``notebook`` extra not installed) ``scene.show()`` gives the scene as a PNG
(:class:`StaticView`).

Whether the frontend can show widgets is unknown to the kernel: JupyterLab can; nbconvert, a
notebook rendered on a website or one reopened without its kernel cannot. So the widget's
display bundle carries the current frame as ``image/png`` beside the widget view: a frontend that
renders widgets shows the live view, any other shows the image, and a saved notebook keeps it.
"""

from __future__ import annotations

import functools
import sys

__all__ = ["in_notebook", "widget_canvas_class", "StaticView", "display_bundle"]


def in_notebook() -> bool:
    """True inside a Jupyter kernel (a notebook or JupyterLab; not the terminal IPython)."""
    ip = sys.modules.get("IPython")
    shell = ip.get_ipython() if ip is not None and hasattr(ip, "get_ipython") else None
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


def widget_canvas_class():
    """The notebook canvas class, or None where its packages (anywidget, ipywidgets) are absent."""
    try:
        from rendercanvas.anywidget import RenderCanvas
    except ImportError:
        return None
    return _closed_once(RenderCanvas)


@functools.lru_cache(maxsize=None)
def _closed_once(base):
    class NotebookCanvas(base):
        """rendercanvas's widget, closed once: its close() reports the close to itself, which
        closes it again, without end (rendercanvas 2.7), whether the kernel or the page closes it."""

        _closing = False

        def close(self):
            if self._closing or self.get_closed():
                return
            self._closing = True
            try:
                super().close()
            finally:
                self._closing = False

    return NotebookCanvas


def _png_entry(frame, logical_size):
    from .image import png_bytes

    w, h = logical_size
    return png_bytes(frame), {"width": int(round(w)), "height": int(round(h))}


class StaticView:
    """What ``scene.show()`` gives in a notebook without widgets: the scene rendered once, shown
    as a PNG when it is the cell's value. It answers ``last_pick`` (None: nothing to click) like
    the viewer, so a notebook written for the widget runs unchanged."""

    last_pick = None

    def __init__(self, scene, size):
        self.size = (int(size[0]), int(size[1]))
        self.image = scene.render(width=self.size[0], height=self.size[1])

    def _repr_mimebundle_(self, **kwargs):
        png, meta = _png_entry(self.image, self.size)
        text = f"decalmaps scene ({self.size[0]}x{self.size[1]}, static: the notebook extra gives the widget)"
        return {"image/png": png, "text/plain": text}, {"image/png": meta}


def display_bundle(viewer, **kwargs):
    """The widget's display bundle with the viewer's current frame as ``image/png``."""
    got = viewer.canvas._repr_mimebundle_(**kwargs)
    data, meta = got if isinstance(got, tuple) else (got, {})
    data, meta = dict(data), dict(meta or {})
    ratio = viewer.canvas.get_pixel_ratio() or 1.0
    r = viewer.renderer
    data["image/png"], meta["image/png"] = _png_entry(r.read_output(), (r.width / ratio, r.height / ratio))
    data["text/plain"] = f"decalmaps viewer ({r.width}x{r.height})"
    return data, meta
