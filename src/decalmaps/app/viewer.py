"""The interactive viewer: a window (rendercanvas, glfw) or a Jupyter widget, drawn by the same
renderer as the offscreen export.

Each frame renders the scene offscreen and copies the RGBA8 result into the window's swapchain
texture (``blit.wgsl``), so what a user sees is exactly what ``Scene.render`` writes to a PNG.
Frames are drawn only on demand - after an input event or a resize - never in a busy loop.

Controls: left drag orbit, right or middle drag pan, wheel zoom, click pick; a left drag inside
a lens moves it, on its rim resizes it; keys R reset, F fit, 1-9 toggle layer, E cycle the radial
estimator, D cycle the debug views, G legend, L lighting, H help, S screenshot, Q or Esc quit.
The window title shows the frame time and the number of decals drawn.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..core.errors import DecalmapsError
from ..decals.param import ESTIMATORS
from ..scene.interaction import OrbitController
from ..scene.layers.registry import layers_of
from ..scene.lens import LensDrag

__all__ = ["Viewer", "view", "HELP"]

HELP = """decalmaps viewer
  left drag    orbit          right/middle drag  pan
  wheel        zoom           click              pick (point, face, decal)
  R reset view   F fit   1-9 toggle layer   E next radial estimator
  D debug view (mask, angle, radius, sub-layer)   L lighting   G legend
  drag inside a lens: move it; drag its rim: resize it
  Space play / pause time   Left / Right previous / next step
  S screenshot   H this help   Q / Esc quit"""


def _text_image(text: str, width: int) -> np.ndarray:
    """White text on a translucent dark panel, (h, w, 4) uint8."""
    from PIL import Image, ImageDraw

    lines = text.splitlines() or [""]
    h = 14 * len(lines) + 12
    img = Image.new("RGBA", (max(width, 1), h), (20, 20, 20, 190))
    d = ImageDraw.Draw(img)
    for i, line in enumerate(lines):
        d.text((8, 6 + 14 * i), line, fill=(255, 255, 255, 255))
    return np.asarray(img)


def _overlay(text: str, legend, width: int, height: int) -> np.ndarray:
    """What the blit lays over the frame: the text panel at the top left, the legend at the top
    right; (1, 1, 4) when there is neither."""
    if not text and legend is None:
        return np.zeros((1, 1, 4), np.uint8)
    panel = _text_image(text, min(width, 560)) if text else None
    h = max(0 if panel is None else panel.shape[0], 0 if legend is None else legend.shape[0])
    out = np.zeros((min(h, height), width, 4), np.uint8)
    if legend is not None:
        lh, lw = min(legend.shape[0], height), min(legend.shape[1], width)
        out[:lh, width - lw :] = legend[:lh, :lw]
    if panel is not None:
        ph, pw = min(panel.shape[0], height), min(panel.shape[1], width)
        out[:ph, :pw] = panel[:ph, :pw]
    return out


class Viewer:
    """An interactive view of a scene.

    Parameters
    ----------
    scene : Scene
    size : (width, height)
        Window size in logical pixels.
    canvas : rendercanvas canvas, optional
        Defaults to a glfw window (``rendercanvas.auto``), or with ``notebook=True`` to the
        notebook widget (``rendercanvas.anywidget``).
    notebook : bool
        Draw into a notebook widget: Q / Esc do not close it, and the viewer displays itself as
        the widget when it is a cell's value (with its current frame as a PNG for frontends
        that cannot show widgets).
    screenshot, exit_after : optional
        Scripted runs: draw ``exit_after`` frames, save the last as ``screenshot``, close.

    Examples
    --------
    Not run in the tests: it opens a window and waits for the user to close it.

    >>> Viewer(scene).run()  # doctest: +SKIP
    """

    def __init__(
        self,
        scene,
        *,
        size=(1280, 1024),
        title="decalmaps",
        canvas=None,
        context=None,
        screenshot=None,
        exit_after: int | None = None,
        notebook: bool = False,
    ):
        from ..render import RenderContext, Renderer

        self.ctx = context or RenderContext()
        self.error = None
        self.notebook = notebook
        self.scene = scene
        self.step = 0  # the timeline step, or the frame of the event clock
        self.renderer = None
        if canvas is None:
            widget = None
            if notebook:
                from .notebook import widget_canvas_class

                widget = widget_canvas_class()
                if widget is None:
                    raise DecalmapsError("the notebook widget needs anywidget: pip install 'decalmaps[notebook]'")
            # draw the first frame offscreen: a scene that cannot be drawn fails here, with its
            # message, before any window or widget exists (and a notebook shows this frame
            # before its widget has a view)
            self.renderer = Renderer(width=size[0], height=size[1], context=self.ctx)
            self.renderer.render(self.current_scene(), read=False)
            if widget is not None:
                canvas = widget(size=size, title=title, update_mode="ondemand", max_fps=30)
            else:
                check_display()
                from rendercanvas.auto import RenderCanvas

                canvas = RenderCanvas(size=size, title=title, update_mode="ondemand", max_fps=60)
        self.canvas = canvas
        self.title = title
        if self.renderer is None:
            w, h = self.canvas.get_physical_size()
            self.renderer = Renderer(width=max(int(w), 1), height=max(int(h), 1), context=self.ctx)
        r = self.renderer
        # the window's shape frames the surface; from here on the viewer moves this camera
        scene.camera = scene.camera.for_aspect(r.width / r.height)
        self.controller = OrbitController(scene.camera, surface=scene.surface, aspect=r.width / r.height)
        self.present = self.canvas.get_wgpu_context()
        self.format = self.present.get_preferred_format(self.ctx.adapter)
        self.present.configure(device=self.ctx.device, format=self.format)
        self.frames = 0
        self.frame_ms = 0.0
        self.screenshot, self.exit_after = screenshot, exit_after
        self.overlay_text = ""
        self.show_legend = False
        self.lens_drag = LensDrag(scene.lenses)
        self._legend = None  # (key, legend image)
        self.last_pick = None
        self.playing = False
        self._drag = None
        self._blit = None
        self._screenshots = 0
        self.canvas.add_event_handler(
            self._on_event, "pointer_down", "pointer_move", "pointer_up", "wheel", "key_down", "resize", "close"
        )
        self.canvas.request_draw(self._draw)

    # ------------------------------------------------------------------ drawing
    def _blit_resources(self):
        from ..render import gpu
        from ..render.layout import record

        key = ("blit", self.format)
        if key not in self.ctx.pipelines:
            self.ctx.pipelines[key] = gpu.build_pipeline(self.ctx.device, "blit", {"present": self.format})
        pipeline, layout = self.ctx.pipelines[key]
        r = self.renderer
        legend = self.legend() if self.show_legend else None
        sig = (r.width, r.height, self.overlay_text, id(legend))
        if self._blit is None or self._blit[0] != sig:
            overlay = _overlay(self.overlay_text, legend, r.width, r.height)
            tex = self.ctx.device.create_texture(
                size=(overlay.shape[1], overlay.shape[0], 1),
                format="rgba8unorm",
                usage=self.ctx.wgpu.TextureUsage.TEXTURE_BINDING | self.ctx.wgpu.TextureUsage.COPY_DST,
            )
            self.ctx.device.queue.write_texture(
                {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
                np.ascontiguousarray(overlay),
                {"offset": 0, "bytes_per_row": overlay.shape[1] * 4, "rows_per_image": overlay.shape[0]},
                (overlay.shape[1], overlay.shape[0], 1),
            )
            flags = record("BlitParams")
            flags["srgb"], flags["overlay"] = self.format.endswith("srgb"), overlay.shape[0] > 1
            uni = gpu.uniform(self.ctx.device, flags)
            bg = gpu.bind_group(
                self.ctx.device,
                layout,
                "blit",
                {"t_frame": r.targets.views["output"], "t_overlay": tex.create_view(), "u_blit": uni},
            )
            self._blit = (sig, bg, (tex, uni))
        return pipeline, self._blit[1]

    def _draw(self):
        try:
            self._draw_frame()
        except BaseException as exc:  # noqa: BLE001 - any error ends the session, never a hung window
            self.error = exc
            if self.notebook and isinstance(exc, Exception):
                # no run() to raise it from, and a closed widget would vanish without a word:
                # the widget stays, its title bar says what went wrong
                self.canvas.set_title(f"{self.title} - error: {exc}")
                return
            self.close()

    def _draw_frame(self):
        from ..render import gpu

        w, h = (int(x) for x in self.canvas.get_physical_size())
        if w < 1 or h < 1:
            return
        r = self.renderer
        if (w, h) != (r.width, r.height):
            r.resize(w, h)
            self.controller.aspect = w / h
        t0 = time.perf_counter()
        if self.playing:
            self.step = (self.step + 1) % self.n_steps
        r.render(self.current_scene(), read=False)
        pipeline, bg = self._blit_resources()
        target = self.present.get_current_texture()
        enc = self.ctx.device.create_command_encoder()
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(target.create_view())])
        rp.set_pipeline(pipeline)
        rp.set_bind_group(0, bg)
        rp.draw(3, 1)
        rp.end()
        self.ctx.device.queue.submit([enc.finish()])
        self.frames += 1
        self.frame_ms = (time.perf_counter() - t0) * 1e3
        n = sum(len(l.describe(self.scene.surface).decals) for l in layers_of(self.scene.layers, "decals") if l.visible)
        when = f", {self.step_label()}" if self.n_steps > 1 else ""
        self.canvas.set_title(f"{self.title} - {self.frame_ms:.0f} ms/frame, {n} decals{when}")
        if self.playing:
            self.canvas.request_draw()
        if self.exit_after is not None:
            if self.frames >= self.exit_after:
                if self.screenshot:
                    self.save_screenshot(self.screenshot)
                self.close()
            else:
                self.canvas.request_draw()

    def request(self):
        """Ask the canvas for a new frame."""
        self.canvas.request_draw()

    def legend(self) -> np.ndarray:
        """The legend of the scene as shown now, with its margin from the top right corner, where
        screenshots put it too (rebuilt when a layer is toggled or the window resized)."""
        from .legend import legend_box, legend_items, legend_layout, legend_margin

        w, h = self.renderer.width, self.renderer.height
        key = (w, h, tuple(getattr(layer, "visible", True) for layer in self.scene.layers))
        if self._legend is None or self._legend[0] != key:
            items = legend_items(self.scene)
            m = legend_margin(w, h)
            out = np.zeros((1, 1, 4), np.uint8)
            if items:
                box = legend_box(legend_layout(items, w, h), background=self.scene.background)
                out = np.zeros((box.shape[0] + m, box.shape[1] + m, 4), np.uint8)
                out[m:, : box.shape[1]] = box
            self._legend = (key, out)
        return self._legend[1]

    # ------------------------------------------------------------------ events
    def _on_event(self, event):
        kind = event["event_type"]
        ratio = self.canvas.get_pixel_ratio()
        if kind == "pointer_down":
            if event.get("button", 1) == 1 and self.lens_drag.press(event["x"] * ratio, event["y"] * ratio):
                return  # the lens takes the drag
            self._drag = (event["x"], event["y"], event.get("button", 1), event["x"], event["y"])
        elif kind == "pointer_move" and self.lens_drag.active is not None:
            if self.lens_drag.move(event["x"] * ratio, event["y"] * ratio):
                self.request()
        elif kind == "pointer_up" and self.lens_drag.active is not None:
            self.lens_drag.release()
        elif kind == "pointer_move" and self._drag is not None:
            x0, y0, button, sx, sy = self._drag
            dx, dy = event["x"] - x0, event["y"] - y0
            _, h = self.canvas.get_logical_size()
            if button == 1:
                self.controller.orbit(dx, dy, h)
            else:
                self.controller.pan(dx, dy, h)
            self._drag = (event["x"], event["y"], button, sx, sy)
            self.request()
        elif kind == "pointer_up" and self._drag is not None:
            _, _, button, sx, sy = self._drag
            self._drag = None
            if button == 1 and abs(event["x"] - sx) + abs(event["y"] - sy) < 3:
                self.pick_at(event["x"], event["y"])
        elif kind == "wheel":
            self.controller.zoom(event.get("dy", 0.0))
            self.request()
        elif kind == "key_down":
            self.key(event.get("key", ""))
        elif kind == "resize":
            self.request()
        elif kind == "close":
            self.renderer.release()

    # ------------------------------------------------------------------ time
    def _event_range(self):
        times = [np.asarray(layer.times) for layer in self.scene.layers if getattr(layer, "times", None) is not None]
        if not times:
            return None
        return float(min(t.min() for t in times)), float(max(t.max() for t in times))

    @property
    def n_steps(self) -> int:
        """Steps the viewer plays through: the timeline's, or 100 frames of the event clock."""
        if self.scene.timeline is not None:
            return self.scene.n_steps
        return 100 if self._event_range() is not None else 1

    def step_label(self) -> str:
        """The current time step or time, as shown in the window's title."""
        if self.scene.timeline is not None:
            return f"step {self.step + 1}/{self.n_steps}: {self.scene.timeline.labels[self.step]}"
        lo, hi = self._event_range()
        return f"time {lo + (hi - lo) * self.step / max(self.n_steps - 1, 1):.4g}"

    def current_scene(self):
        """The scene at the viewer's step: a timeline's step, or the event clock's time."""
        if self.scene.timeline is not None:
            return self.scene.at_step(self.step)
        rng = self._event_range()
        if rng is not None:
            self.scene.set_time(rng[0] + (rng[1] - rng[0]) * self.step / max(self.n_steps - 1, 1))
        return self.scene

    def key(self, key: str) -> None:
        """Act on a key as the window would (also for scripts and tests)."""
        k = key.lower() if len(key) == 1 else key
        layers = self.scene.layers
        if k == " " and self.n_steps > 1:
            self.playing = not self.playing
            self.overlay_text = f"{'playing' if self.playing else 'paused'}: {self.step_label()}"
            self.request()
            return
        if k in ("ArrowRight", "ArrowLeft") and self.n_steps > 1:
            self.playing = False
            self.step = (self.step + (1 if k == "ArrowRight" else -1)) % self.n_steps
            self.overlay_text = self.step_label()
            self.request()
            return
        if k in ("q", "Escape"):
            if not self.notebook:  # a widget is part of the notebook's page: nothing to quit
                self.close()
            return
        if k == "r":
            self.controller.reset()
        elif k == "f":
            self.controller.fit()
        elif k.isdigit() and k != "0" and int(k) <= len(layers):
            layer = layers[int(k) - 1]
            layer.visible = not layer.visible
        elif k == "e":
            decal_layers = layers_of(layers, "decals")
            if decal_layers:
                nxt = ESTIMATORS[(ESTIMATORS.index(decal_layers[0].estimator) + 1) % len(ESTIMATORS)]
                for l in decal_layers:
                    l.set_estimator(nxt)
                self.overlay_text = f"radial estimator: {nxt}"
        elif k == "d":
            decal_layers = layers_of(layers, "decals")
            if decal_layers:
                cycle = [None, "mask", "angle", "radius", "sublayer"]
                nxt = cycle[(cycle.index(decal_layers[0].debug) + 1) % len(cycle)]
                for l in decal_layers:
                    l.debug = nxt
                self.overlay_text = f"debug view: {nxt or 'off (the decals)'}"
        elif k == "l":
            self.scene.lighting.enabled = not self.scene.lighting.enabled
        elif k == "g":
            self.show_legend = not self.show_legend
        elif k == "h":
            self.overlay_text = "" if self.overlay_text == HELP else HELP
        elif k == "s":
            self._screenshots += 1
            path = self.save_screenshot(f"decalmaps-screenshot-{self._screenshots}.png")
            self.overlay_text = f"saved {path}"
            print(f"decalmaps: saved {path}", flush=True)
        self.request()

    def pick_at(self, x: float, y: float) -> dict | None:
        """Pick at logical window coordinates; reports in the overlay and on stdout."""
        ratio = self.canvas.get_pixel_ratio()
        info = self.renderer.pick(self.scene, x * ratio, y * ratio)
        self.last_pick = info
        self.overlay_text = format_pick(info, self.scene)
        print(self.overlay_text, flush=True)
        self.request()
        return info

    def save_screenshot(self, path) -> str:
        """Save the frame as shown, at the window's size, as a PNG (with the legend (key G) where it
        is shown); returns the path."""
        from .image import save_png

        img = self.renderer.read_output()
        if self.show_legend:
            from .legend import with_legend

            img = with_legend(img, self.scene, loc="upper right")
        return save_png(img, path)

    def _repr_mimebundle_(self, **kwargs):
        """In a notebook the viewer is shown as its widget (the cell's value)."""
        if not self.notebook:
            return None
        from .notebook import display_bundle

        return display_bundle(self, **kwargs)

    def close(self) -> None:
        """Close the window (or widget) if it is open."""
        if not self.canvas.get_closed():
            self.canvas.close()
            if self.notebook:  # the widget sends no close event to free the GPU memory on
                self.renderer.release()

    def run(self) -> None:
        """Run the event loop until the window closes (returns at once in Jupyter). An error
        while drawing closes the window and is raised here (a DecalmapsError as it is)."""
        from rendercanvas.auto import loop

        loop.run()
        if self.error is not None:
            exc, self.error = self.error, None
            if isinstance(exc, (DecalmapsError, KeyboardInterrupt)):
                raise exc
            raise DecalmapsError(f"the viewer stopped on an error while drawing: {type(exc).__name__}: {exc}") from exc


def check_display() -> None:
    """Refuse, in one line, to open a window where there is no display to open it on (glfw
    would abort the process on Linux)."""
    import os

    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise DecalmapsError(
            "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); "
            "use `decalmaps render` for an image, or run the viewer under xvfb-run"
        )


def format_pick(info, scene) -> str:
    """The viewer's report of a pick (:func:`decalmaps.scene.interaction.format_pick`)."""
    from ..scene.interaction import format_pick as words

    return words(info, scene.surface)


def view(scene, *, size=(1280, 1024), **kwargs):
    """Show a scene interactively: a window on a desktop, a widget in a notebook, and a static
    PNG in a notebook where no widget can run (the ``notebook`` extra not installed).

    On a desktop this returns the :class:`Viewer` after its window closes. In a notebook it
    returns at once: the Viewer, which shows itself as the widget when it is the cell's value
    (or pass it to ``display``; its ``last_pick`` holds the data of the last click), or a
    :class:`~decalmaps.app.notebook.StaticView` (a PNG) where there is no widget.

    Parameters
    ----------
    scene : Scene
    size : (width, height)
        In logical pixels.
    **kwargs
        Passed to :class:`Viewer`.
    """
    from .notebook import StaticView, in_notebook, widget_canvas_class

    if not (isinstance(size, (tuple, list)) and len(size) == 2):
        raise DecalmapsError(f"size must be (width, height) in pixels, got {size!r}")
    if in_notebook():
        if widget_canvas_class() is None:
            return StaticView(scene, size)
        return Viewer(scene, size=size, notebook=True, **kwargs)
    try:
        v = Viewer(scene, size=size, **kwargs)
    except DecalmapsError:
        raise
    except Exception as exc:  # no display / no windowing backend
        raise DecalmapsError(
            f"cannot open a window ({exc}); use Scene.render() / save() instead, or run under a desktop session"
        ) from exc
    v.run()
    return v
