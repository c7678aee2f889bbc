"""Scene: one surface, an ordered list of layers, a camera, lighting and a background.

Layers are drawn in list order, each on top of the ones before; the surface's own colour
(``surface_color``) lies under the first layer. Lighting is applied once, after all layers, to
the composited colour, so decals are lit with the surface normal exactly like the colour map
under them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import options
from ..core.colors import to_rgba
from ..core.errors import DecalmapsError
from ..core.io import as_surface
from .camera import Camera
from .layers import check_layers
from .lens import Lens

__all__ = ["Lighting", "Scene", "Part", "Extent", "union_extent", "part_scene", "FRONTENDS"]

#: what ``Scene.render`` / ``save`` / ``show`` call: installed by the package's top level (the one
#: place that knows every layer), so this module names no GPU or application module
FRONTENDS: dict = {}


def _frontend(name):
    try:
        return FRONTENDS[name]
    except KeyError:
        raise DecalmapsError(f"Scene.{name}() needs the full package: import decalmaps") from None


@dataclass
class Lighting:
    """Blinn-Phong headlight (light at the eye): ``ambient + diffuse (n.l) + specular (n.h)^shininess``.

    Parameters
    ----------
    ambient, diffuse, specular : float
        Weights of the three terms.
    shininess : float
        The specular exponent.
    enabled : bool
        ``False`` shows the composited colours unshaded (their values reach the PNG as they are).
    """

    ambient: float = 0.3
    diffuse: float = 0.7
    specular: float = 0.25
    shininess: float = 32.0
    enabled: bool = True

    def __post_init__(self):
        for name in ("ambient", "diffuse", "specular", "shininess"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise DecalmapsError(f"Lighting.{name} must be >= 0, got {v}")


def _drawn_z_scale(surface) -> float:
    """The vertical exaggeration a surface is drawn with, read from its world -> data map (a
    grid's skin made with ``z_scale``, a stretched mesh): world units per data unit along its up
    axis over the same across it."""
    surface = as_surface(surface)
    per_axis = np.linalg.norm(surface.data_coords.matrix[:3, :3], axis=0)  # data units per world unit
    up = int(np.abs(surface.up).argmax())
    across = np.delete(per_axis, up).mean()
    return float(round(across / per_axis[up], 9))


class Part:
    """One more surface in a scene, with layers of its own (a well path as a tube beside a
    reservoir's skin, an artery's centreline inside its wall). Every part is drawn into one
    depth buffer, so parts hide each other correctly; each part's layers colour that part only.

    Parameters
    ----------
    surface : Surface, path, meshio or PyVista mesh
    layers : list of layers
        Drawn on this part only, in order.
    surface_color : colour
        Colour under the part's first layer.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> tube = Part(shapes.tube([[0, 0, 0], [0, 0, 1]], radius=0.05), surface_color="black")
    >>> tube.layers
    []
    """

    def __init__(self, surface, *, layers=(), surface_color="lightgray"):
        self.surface = as_surface(surface)
        self.layers = check_layers(layers, "Part.layers")
        self.surface_color = to_rgba(surface_color, name="Part.surface_color")

    def __repr__(self):
        return f"Part({self.surface!r}, {len(self.layers)} layers)"


def part_scene(scene, part):
    """The scene as one part sees it: the same camera, lighting and look, the part's surface,
    layers and colour (what the renderer hands a part's layer passes)."""
    new = Scene.__new__(Scene)
    new.__dict__.update(scene.__dict__)
    new.surface, new.layers, new.surface_color = part.surface, part.layers, part.surface_color
    new.parts, new.lenses = [], []
    return new


@dataclass(frozen=True)
class Extent:
    """A bounding sphere and an up direction: what cameras fit (a surface is one, so is a scene's
    union of parts)."""

    center: np.ndarray
    radius: float
    up: np.ndarray
    #: the vertices a camera fit frames (all the surfaces'), None to fit the sphere
    vertices: np.ndarray | None = None


def union_extent(surfaces) -> Extent:
    """The bounding sphere of several surfaces as :attr:`Surface.center` / :attr:`Surface.radius`
    define it for one (the box centre, the farthest vertex), with the first surface's up."""
    lo = np.min([s.bounds[0] for s in surfaces], axis=0)
    hi = np.max([s.bounds[1] for s in surfaces], axis=0)
    center = 0.5 * (lo + hi)
    radius = max(float(np.linalg.norm(s.vertices - center, axis=1).max()) for s in surfaces)
    return Extent(center, radius, surfaces[0].up, np.concatenate([s.vertices for s in surfaces]))


class Scene:
    """A surface with layers.

    Parameters
    ----------
    surface : Surface, path, meshio or PyVista mesh
    layers : list of ColormapLayer / DecalLayer / PointLayer
    camera : Camera, optional
        Defaults to :meth:`Camera.fit` of the surface.
    lighting : Lighting or bool
    background : colour
    surface_color : colour
        Colour under the first layer.
    parts : list of Part, optional
        More surfaces, each with its own layers, drawn depth-correct with the first; the default
        camera frames them all.
    lenses : list of Lens, optional
        Screen-space circles inside which other layers are shown (:class:`~decalmaps.Lens`).
    z_scale : float, optional
        The vertical exaggeration the surface was drawn with (its up coordinate is the data's
        times ``z_scale``; the builder sets it for flat data, see docs/first-figure.md): legends
        state it. By default read from the surface's world -> data map (a grid's skin made with
        ``z_scale``, a stretched mesh); 1 when the surface is drawn true to scale.

    Examples
    --------
    >>> from decalmaps import ColormapLayer, DecalLayer, shapes
    >>> surf = shapes.icosphere(subdivisions=2)
    >>> surf = surf.with_data(point_data={"t": surf.vertices[:, 0]})
    >>> scene = Scene(surf, layers=[ColormapLayer("t"), DecalLayer("arrow", n_decals=20, radius=0.2)])
    >>> scene.render(width=64, height=48).shape
    (48, 64, 4)
    """

    def __init__(
        self,
        surface,
        *,
        layers=(),
        camera: Camera | None = None,
        lighting=True,
        background="white",
        surface_color="lightgray",
        timeline=None,
        parts=(),
        lenses=(),
        z_scale: float | None = None,
    ):
        if z_scale is None:
            z_scale = _drawn_z_scale(surface)
        z_scale = options.check("surface", "z_scale", z_scale)
        self.z_scale = float(z_scale)
        self.timeline = timeline
        self.step = 0
        if timeline is not None:
            from .timeline import Timeline

            if not isinstance(timeline, Timeline):
                raise DecalmapsError(f"timeline must be a Timeline, got {type(timeline).__name__}")
            surface = timeline.surface_at(0)
        self.surface = as_surface(surface)
        self.layers = check_layers(layers, "layers")
        self.parts = list(parts)
        for i, part in enumerate(self.parts):
            if not isinstance(part, Part):
                raise DecalmapsError(f"parts[{i}] is a {type(part).__name__}, not a Part")
        self.lenses = list(lenses)
        for i, lens in enumerate(self.lenses):
            if not isinstance(lens, Lens):
                raise DecalmapsError(f"lenses[{i}] is a {type(lens).__name__}, not a Lens")
        self.camera = camera if camera is not None else Camera.fit(self.extent)
        if isinstance(lighting, bool):
            lighting = Lighting(enabled=lighting)
        self.lighting = lighting
        self.background = to_rgba(background, name="background")
        self.surface_color = to_rgba(surface_color, name="surface_color")

    @property
    def extent(self):
        """What the camera frames and the depth range encloses: the surface, or with parts the
        bounding sphere of them all."""
        if not self.parts:
            return self.surface
        return union_extent([self.surface] + [p.surface for p in self.parts])

    @property
    def n_steps(self) -> int:
        """Number of time steps of the scene's timeline (1 without one)."""
        return 1 if self.timeline is None else self.timeline.n_steps

    def at_step(self, step: int) -> "Scene":
        """The scene at step ``step`` of its timeline: the same layers, camera and look on that
        step's surface (the geometry is shared, so placed decals stay where they are)."""
        if self.timeline is None:
            if step != 0:
                raise DecalmapsError("this scene has no timeline: its only step is 0")
            return self
        new = Scene.__new__(Scene)
        new.__dict__.update(self.__dict__)
        new.surface, new.step = self.timeline.surface_at(step), int(step)
        return new

    def set_time(self, time) -> None:
        """Set the clock of every layer with events (``times=``); None shows all events."""
        for layer in self.layers:
            if getattr(layer, "times", None) is not None:
                layer.time = time

    def render(
        self,
        *,
        width: int = 1280,
        height: int = 1024,
        camera: Camera | None = None,
        view: str | None = None,
        renderer=None,
        ssaa: int = 1,
        edge_aa: bool = True,
    ) -> np.ndarray:
        """Render offscreen; returns an (height, width, 4) uint8 RGBA array (``ssaa=2``: drawn at
        twice the size and averaged down, for smooth silhouettes; ``edge_aa=False``: exact colours at
        silhouettes and creases). ``view`` (``front``, ``iso``, ... :data:`~decalmaps.scene.camera.VIEWS`)
        fits a camera from that side instead of the scene's. Without ``camera`` or ``view``, the
        scene's default camera is fitted to this image's aspect ratio. For repeated frames hold a
        :class:`~decalmaps.Renderer` (this makes a GPU device per call when none is given)."""
        if camera is None and view is not None:
            camera = Camera.fit(self.extent, view=view, aspect=width / height)
        return _frontend("render")(
            self, width=width, height=height, camera=camera, renderer=renderer, ssaa=ssaa, edge_aa=edge_aa
        )

    def save(self, path, *, legend=False, **kwargs) -> str:
        """Render and write an image, or an SVG / PDF figure (the legend as vector text), at
        exactly ``width`` x ``height``; ``legend=True`` or a place (``"upper left"``,
        ``"outside right"``) adds the legend without changing the size
        (:func:`decalmaps.save_figure`). Returns the path."""
        return _frontend("save")(self, path, legend=legend, **kwargs)

    def show(self, **kwargs):
        """Open the interactive viewer (a window, or a widget in Jupyter); see :func:`decalmaps.view`.
        ``backend="web"`` returns the exported page as a notebook output instead (drawn by the
        browser's WebGPU; docs/export.md)."""
        return _frontend("show")(self, **kwargs)

    def to_html(self, path, **kwargs) -> str:
        """Write the scene as a web page that draws it with WebGPU (orbit, zoom, picking, legends);
        returns the HTML file written. See :func:`decalmaps.app.export.export_html`."""
        return _frontend("to_html")(self, path, **kwargs)

    def __repr__(self):
        return f"Scene({self.surface!r}, {len(self.layers)} layers)"
