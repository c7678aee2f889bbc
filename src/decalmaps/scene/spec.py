"""Scene spec files: a TOML description of a scene, validated by pydantic.

A spec names a surface (a mesh file, relative to the spec, or a built-in shape), an ordered
list of layers with the same keywords as the Python classes, a camera and the image size::

    [surface]
    file = "bunny.obj"              # or: shape = "bumpy_sphere" | "icosphere" | "plane"
    point_data = { height = "z" }   # derived attributes: a vertex coordinate "x", "y" or "z"

    [[layers]]
    type = "colormap"
    scalars = "height"
    cmap = "YlGnBu"

    [[layers]]
    type = "decals"
    decals = ["arrow"]
    n_decals = 400
    radius = 0.01
    orient = "random"

    [camera]
    azimuth = 30
    elevation = 20

    [render]
    width = 1280
    height = 1024

Unknown keys are errors, and every error names the field at fault (``layers.1.radius``), in the
words of the file, before anything is loaded or drawn.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..core.errors import DecalmapsError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["load_spec", "scene_from_spec"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class SurfaceSpec(_Strict):
    file: Optional[str] = None
    shape: Optional[Literal["bumpy_sphere", "icosphere", "plane"]] = None
    point_data: dict[str, Literal["x", "y", "z"]] = Field(default_factory=dict)


class ColormapSpec(_Strict):
    type: Literal["colormap"]
    scalars: str
    cmap: Optional[str] = None
    clim: Optional[tuple[float, float]] = None
    opacity: float = Field(1.0, ge=0, le=1)
    nan_color: str = "gray"
    n_colors: Optional[int] = Field(None, ge=1)
    categorical: Optional[bool] = None


class DecalSpec(_Strict):
    type: Literal["decals"]
    decals: list[str] = Field(min_length=1)
    centers: Union[Literal["uniform", "poisson", "importance", "faces"], list[tuple[float, float, float]]] = "uniform"
    n_decals: Optional[int] = Field(None, ge=1)
    spacing: Optional[Union[float, tuple[float, float]]] = None
    importance: Optional[str] = None
    radius: float = Field(0.05, gt=0)
    scale: Optional[str] = None
    opacity: Union[float, str] = 1.0
    tint: str = "white"
    image_by: Optional[str] = None
    clim: Optional[tuple[float, float]] = None
    orient: Optional[Union[str, tuple[float, float, float]]] = None
    deform: bool = False
    estimator: Literal["euclidean", "cosine", "isophotic", "parabolic"] = "euclidean"
    method: Literal["direct", "sublayers", "quads"] = "direct"
    halo: bool = False
    normal_map: bool = False
    seed: int = 0


class PointSpec(_Strict):
    type: Literal["points"]
    points: Optional[list[tuple[float, float, float]]] = None
    lat: Optional[list[float]] = None
    lon: Optional[list[float]] = None
    size: float = Field(4.0, gt=0)
    color: str = "red"
    opacity: float = Field(1.0, ge=0, le=1)


class CameraSpec(_Strict):
    azimuth: float = 30.0
    elevation: float = Field(20.0, ge=-89, le=89)
    fov: float = Field(30.0, ge=1, le=170)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    zoom: float = Field(1.0, gt=0)


class RenderSpec(_Strict):
    width: int = Field(1280, ge=1, le=16384)
    height: int = Field(1024, ge=1, le=16384)
    background: str = "white"
    lighting: bool = True
    legend: bool = False


class SceneSpec(_Strict):
    surface: SurfaceSpec
    layers: list[Annotated[Union[ColormapSpec, DecalSpec, PointSpec], Field(discriminator="type")]] = \
        Field(default_factory=list)
    camera: CameraSpec = Field(default_factory=CameraSpec)
    render: RenderSpec = Field(default_factory=RenderSpec)


def _explain(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        where = ".".join(str(x) for x in err["loc"] if not (isinstance(x, str) and x in ("colormap", "decals", "points")))
        lines.append(f"{where}: {err['msg']}")
    return f"{source}: invalid scene spec\n  " + "\n  ".join(lines)


def load_spec(path) -> tuple[SceneSpec, Path]:
    """Parse and validate a TOML scene spec; returns the spec and the folder it is relative to."""
    p = Path(path)
    if not p.exists():
        raise DecalmapsError(f"spec file not found: {p}")
    try:
        raw: Any = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise DecalmapsError(f"{p}: not valid TOML ({exc})") from None
    try:
        spec = SceneSpec.model_validate(raw)
    except ValidationError as exc:
        raise DecalmapsError(_explain(exc, str(p))) from None
    if (spec.surface.file is None) == (spec.surface.shape is None):
        raise DecalmapsError(f"{p}: surface: give exactly one of file or shape")
    return spec, p.parent


def scene_from_spec(path):
    """A :class:`Scene` (and its render settings) from a TOML spec file.

    Examples
    --------
    >>> scene, render = scene_from_spec("bunny.toml")  # doctest: +SKIP
    >>> img = scene.render(width=render.width, height=render.height)  # doctest: +SKIP
    """
    from ..core import shapes
    from .camera import Camera
    from ..decals.decalmap import DecalMap
    from ..core.io import read_mesh
    from .layers import ColormapLayer, DecalLayer, PointLayer
    from .scene import Scene

    spec, root = load_spec(path)
    s = spec.surface
    if s.file is not None:
        f = Path(s.file)
        surf = read_mesh(f if f.is_absolute() else root / f)
    elif s.shape == "bumpy_sphere":
        surf = shapes.bumpy_sphere()[0]
    elif s.shape == "icosphere":
        surf = shapes.icosphere(subdivisions=5)
    else:
        surf = shapes.plane()
    if s.point_data:
        surf = surf.with_data(point_data={name: surf.vertices[:, "xyz".index(axis)]
                                          for name, axis in s.point_data.items()})
    layers = []
    for i, L in enumerate(spec.layers):
        try:
            if isinstance(L, ColormapSpec):
                layers.append(ColormapLayer(L.scalars, cmap=L.cmap, clim=L.clim, opacity=L.opacity,
                                            nan_color=L.nan_color, n_colors=L.n_colors, categorical=L.categorical))
            elif isinstance(L, DecalSpec):
                kw = L.model_dump(exclude={"type", "decals", "centers", "halo"})
                centers = L.centers if isinstance(L.centers, str) else [list(c) for c in L.centers]
                layers.append(DecalLayer(DecalMap(L.decals), centers=centers, halo=L.halo or None,
                                         **{k: v for k, v in kw.items() if v is not None or k in ("orient",)}))
            else:
                if L.points is not None:
                    where = [list(p) for p in L.points]
                elif L.lat is not None and L.lon is not None:
                    where = {"lat": L.lat, "lon": L.lon}
                else:
                    raise DecalmapsError("give points or lat and lon")
                layers.append(PointLayer(where, size=L.size, color=L.color, opacity=L.opacity))
        except DecalmapsError as exc:
            raise DecalmapsError(f"{path}: layers.{i}: {exc}") from None
    c = spec.camera
    cam = Camera.fit(surf, azimuth=c.azimuth, elevation=c.elevation, fov=c.fov, up=c.up,
                     aspect=spec.render.width / spec.render.height)
    cam.zoom(c.zoom)
    scene = Scene(surf, layers=layers, camera=cam, lighting=spec.render.lighting, background=spec.render.background)
    return scene, spec.render
