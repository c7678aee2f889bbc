"""The one scene builder: :class:`~decalmaps.scene.spec.SceneSpec` -> :class:`~decalmaps.Scene`.

The TOML loader, the command line and ``dm.build_scene`` all end here, so a scene means the same
whichever door it came through. Array sources are resolved against the spec's folder; every
error names the field (``layers.1.centers``) and the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core import shapes
from ..core.errors import DecalmapsError
from ..core.grid_io import is_grid_file, read_grid
from ..core.io import read_mesh
from ..decals.decalmap import DecalMap
from ..decals.placement import STRATEGIES
from .camera import Camera, auto_z_scale
from .interaction import ZoomLaw
from .layers import ColormapLayer, DecalLayer, Halo, ImageLayer, LabelLayer, MultiscaleDecalLayer, PointLayer
from .lens import Lens
from .scene import Lighting, Part, Scene, union_extent
from .spec import (
    ColormapSpec,
    DecalSpec,
    GridSpec,
    ImageSpec,
    LabelSpec,
    LatLonSpec,
    MultiscaleSpec,
    SceneSpec,
    ZoomSpec,
    load_spec,
)
from .subsurface import grid_code_names, grid_extras

__all__ = ["build", "build_scene", "scene_from_spec", "read_array"]


def read_array(source, root: Path, *, surface=None, field: str = "array") -> np.ndarray:
    """An array from a spec value: inline numbers, a vertex coordinate ``x|y|z`` (needs the
    surface), ``FILE.npy`` or ``FILE.csv[:COLUMN]`` relative to ``root``."""
    if not isinstance(source, str):
        return np.asarray(source, dtype=np.float64)
    if source in ("x", "y", "z") and surface is not None:
        return surface.vertices[:, "xyz".index(source)].copy()
    name, _, column = source.partition(":") if source.lower().split(":")[0].endswith(".csv") else (source, "", "")
    path = Path(name) if Path(name).is_absolute() else root / name
    suffix = path.suffix.lower()
    if suffix not in (".npy", ".csv"):
        raise DecalmapsError(f"{field}: {source!r} is not a coordinate (x, y, z), a .npy or a .csv file")
    if not path.is_file():
        raise DecalmapsError(f"{field}: array file not found: {path}")
    if suffix == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except (OSError, EOFError, ValueError) as exc:
            raise DecalmapsError(f"{field}: {path} is not a numeric .npy file ({exc})") from None
        if arr.dtype.kind not in "biuf":
            raise DecalmapsError(f"{field}: {path} holds {arr.dtype} values, not numbers")
        return arr
    return _read_csv(path, column, field)


def _read_csv(path: Path, column: str, field: str) -> np.ndarray:
    import csv

    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DecalmapsError(f"{field}: cannot read {path} as UTF-8 CSV ({exc})") from None
    if not rows:
        raise DecalmapsError(f"{field}: {path} is empty")
    header = rows[0]
    numeric_header = all(_is_number(x) for x in header)
    body = rows if numeric_header else rows[1:]
    if column:
        if numeric_header or column not in header:
            raise DecalmapsError(f"{field}: {path} has no column {column!r} (columns: {', '.join(header)})")
        cols = [header.index(column)]
    else:
        cols = list(range(len(header)))
    try:
        arr = np.array([[float(r[c]) for c in cols] for r in body if r], dtype=np.float64)
    except (ValueError, IndexError) as exc:
        raise DecalmapsError(f"{field}: {path}: a row is not numeric ({exc})") from None
    return arr[:, 0] if arr.ndim == 2 and arr.shape[1] == 1 else arr


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _grid_surface(path: Path, g: GridSpec, root: Path, z_scale: float | None):
    """A reservoir grid's skin, its per-step properties ({name: (T, n)}, labels) if any, and its
    vertical exaggeration (``z_scale``, or automatic from the shown cells' box)."""
    files, dated = (
        [Path(f) if Path(f).is_absolute() else root / f for f in names] for names in (g.properties, g.step_files)
    )
    grid = read_grid(path, properties=files, restart=g.restart, steps=dated)
    kw = g.model_dump(include={"i_range", "j_range", "k_range", "box", "cut", "where", "zones", "regions"})
    if g.zones is not None or g.regions is not None:
        kw["code_names"] = grid_code_names(grid, path)
    try:
        if z_scale is None:
            corners = grid.corners[grid.select(**kw)].reshape(-1, 3)
            z_scale = auto_z_scale((corners.min(axis=0), corners.max(axis=0)), (0.0, 0.0, 1.0))
        skin = grid.skin(z_scale=z_scale, step=g.step, **kw)
    except DecalmapsError as exc:
        raise DecalmapsError(f"surface.grid: {exc}") from None
    return skin.surface, (skin.step_data(), grid.step_labels) if grid.n_steps else None, z_scale


def exaggerate(surface, z_scale: float, axis: int = 2):
    """The surface with coordinate ``axis`` times ``z_scale`` (vertical exaggeration): the same
    faces, attributes and up, normals transformed as normals are (by the inverse transpose)."""
    if z_scale == 1:
        return surface
    k = np.ones(3)
    k[axis] = z_scale
    new = type(surface).__new__(type(surface))
    new.__dict__.update(surface.__dict__)
    new._vertices = surface.vertices * k
    # (Ma) x (Mb) = det(M) M^-T (a x b): twice the areas stay the triangles' cross products
    new._face_normals_raw = surface._face_normals_raw * (k.prod() / k)
    n = surface.normals / k
    new._normals = n / np.linalg.norm(n, axis=1, keepdims=True)
    # picks report the data's coordinates: the recorded world -> data map undoes the stretch too
    new = new.with_data_coords(surface.data_coords.after(np.diag([*k, 1.0])))
    new._stretch = getattr(surface, "_stretch", np.ones(3)) * k  # what a spec's points are scaled by
    return new


def _in_world(points, surf, field: str):
    """Points a spec gives in the file's coordinates, where its exaggerated surface draws them
    (lat / lon places are the globe's and are left as they are)."""
    k = getattr(surf, "_stretch", None)
    if k is None or isinstance(points, dict):
        return points
    p = np.asarray(points, np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise DecalmapsError(f"{field}: points must be (n, 3), got shape {p.shape}")
    return p * k


def read_strings(source, root: Path, *, field: str = "texts") -> list[str]:
    """Strings from a spec value: an inline list, or ``FILE.csv:COLUMN`` relative to ``root``."""
    if not isinstance(source, str):
        return list(source)
    import csv

    name, _, column = source.partition(":")
    path = Path(name) if Path(name).is_absolute() else root / name
    if path.suffix.lower() != ".csv" or not column:
        raise DecalmapsError(f"{field}: give a list of strings or FILE.csv:COLUMN, got {source!r}")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DecalmapsError(f"{field}: cannot read {path} as UTF-8 CSV ({exc})") from None
    if not rows or column not in rows[0]:
        raise DecalmapsError(f"{field}: {path} has no column {column!r}")
    return [r[column] for r in rows]


def _surface(spec: SceneSpec, root: Path):
    """The surface, for a grid with per-step properties its timeline, and the vertical
    exaggeration it is drawn with."""
    return _surface_of(spec.surface, root, "surface")


def _surface_of(s, root: Path, where: str, z_scale: float | None = None, axis: int | None = None):
    """``z_scale``: the exaggeration to apply (a part follows its scene's); None: the spec's,
    else automatic for flat z-up data. ``axis``: the one stretched (a part: its scene's up axis,
    whatever its own file's up is); None: the surface's own up."""
    steps, applied = None, None
    given = z_scale if z_scale is not None else s.z_scale
    if s.file is not None:
        f = Path(s.file)
        path = f if f.is_absolute() else root / f
        if s.grid is not None or is_grid_file(path):
            g = s.grid or GridSpec()
            surf, steps, applied = _grid_surface(path, g, root, g.z_scale if g.z_scale is not None else given)
        else:
            surf = read_mesh(path, progress=True)
    elif s.shape == "bumpy_sphere":
        surf = shapes.bumpy_sphere()[0]
    elif s.shape == "icosphere":
        surf = shapes.icosphere(subdivisions=5)
    else:
        surf = shapes.plane()
    pd = {k: read_array(v, root, surface=surf, field=f"{where}.point_data.{k}") for k, v in s.point_data.items()}
    cd = {k: read_array(v, root, surface=surf, field=f"{where}.cell_data.{k}") for k, v in s.cell_data.items()}
    if pd or cd:
        try:
            surf = surf.with_data(point_data=pd or None, cell_data=cd or None)
        except DecalmapsError as exc:
            raise DecalmapsError(f"{where}: {exc}") from None
    if s.up is not None:
        surf = surf.with_up(s.up)
    if applied is None:  # a mesh or shape: exaggerated along its up axis, coordinates read above
        applied = given if given is not None else auto_z_scale(surf.bounds, surf.up)
        surf = exaggerate(surf, applied, int(np.abs(surf.up).argmax()) if axis is None else axis)
    if steps is None:
        return surf, None, applied
    from .timeline import Timeline

    return surf, Timeline(surf, cell_data=steps[0], labels=steps[1]), applied


def _zoom(z):
    if z is None:
        return None
    if isinstance(z, ZoomSpec):
        return ZoomLaw(exponent=z.exponent, min_scale=z.min_scale, max_scale=z.max_scale)
    if isinstance(z, dict):  # a declared default given as the law's fields
        return ZoomLaw(**z)
    return ZoomLaw(exponent=float(z))


def _latlon(ll: LatLonSpec, root, field):
    return {
        "lat": read_array(ll.lat, root, field=f"{field}.lat"),
        "lon": read_array(ll.lon, root, field=f"{field}.lon"),
    }


def _decal_map(L, root: Path) -> DecalMap:
    images = [
        d if not d.lower().endswith((".png", ".jpg", ".jpeg")) or Path(d).is_absolute() else str(root / d)
        for d in L.decals
    ]
    return DecalMap(images, shape=L.grid)


def _decal_layer(L: DecalSpec, root: Path, surf, field: str) -> DecalLayer:
    decal_map = _decal_map(L, root)
    if isinstance(L.centers, LatLonSpec):
        centers = _latlon(L.centers, root, f"{field}.centers")
    elif isinstance(L.centers, str) and L.centers not in STRATEGIES:
        centers = _in_world(read_array(L.centers, root, field=f"{field}.centers"), surf, f"{field}.centers")
    elif isinstance(L.centers, list):
        centers = _in_world(np.asarray(L.centers, np.float64), surf, f"{field}.centers")
    else:
        centers = L.centers
    halo = (Halo() if L.halo else None) if isinstance(L.halo, bool) else Halo(**L.halo.model_dump())
    kw = L.model_dump(exclude={"type", "decals", "grid", "centers", "halo", "zoom", "orient", "times"})
    times = None if L.times is None else read_array(L.times, root, field=f"{field}.times")
    return DecalLayer(
        decal_map,
        centers=centers,
        halo=halo,
        times=times,
        zoom=_zoom(L.zoom),
        orient=list(L.orient) if isinstance(L.orient, tuple) else L.orient,
        **kw,
    )


def _multiscale_layer(L: MultiscaleSpec, root: Path, surf, field: str) -> MultiscaleDecalLayer:
    points = None
    if L.points is not None:
        points = _in_world(read_array(L.points, root, surface=surf, field=f"{field}.points"), surf, f"{field}.points")
    data = None
    if L.data is not None:  # a .npy of integers keeps them: category codes
        data = {k: read_array(v, root, field=f"{field}.data.{k}") for k, v in L.data.items()}
    kw = L.model_dump(exclude={"type", "decals", "grid", "points", "data", "orient"})
    return MultiscaleDecalLayer(
        _decal_map(L, root),
        points=points,
        data=data,
        orient=list(L.orient) if isinstance(L.orient, tuple) else L.orient,
        **kw,
    )


def _where(L, root: Path, field: str):
    """A point or label layer's places: its ``points`` array, or ``lat`` and ``lon``."""
    if L.points is not None:
        return read_array(L.points, root, field=f"{field}.points")
    if L.lat is not None and L.lon is not None:
        return {
            "lat": read_array(L.lat, root, field=f"{field}.lat"),
            "lon": read_array(L.lon, root, field=f"{field}.lon"),
        }
    raise DecalmapsError("give points, or lat and lon")


def _point_layer(L, root: Path, surf, field: str) -> PointLayer:
    where = _in_world(_where(L, root, field), surf, f"{field}.points")
    kw = L.model_dump(exclude={"type", "points", "lat", "lon", "zoom", "times"})
    times = None if L.times is None else read_array(L.times, root, field=f"{field}.times")
    return PointLayer(where, zoom=_zoom(L.zoom), times=times, **kw)


def _image_layer(L: ImageSpec, root: Path, surf, field: str) -> ImageLayer:
    image = L.image if Path(L.image).is_absolute() else str(root / L.image)
    uv = L.uv if L.uv == "latlon" else read_array(L.uv, root, field=f"{field}.uv")
    return ImageLayer(image, uv=uv, **L.model_dump(exclude={"type", "image", "uv"}))


def _label_layer(L: LabelSpec, root: Path, surf, field: str) -> LabelLayer:
    at = _in_world(_where(L, root, field), surf, f"{field}.points")
    halo = (True if L.halo else None) if isinstance(L.halo, bool) else Halo(**L.halo.model_dump())
    priority = None if L.priority is None else read_array(L.priority, root, field=f"{field}.priority")
    kw = L.model_dump(exclude={"type", "texts", "points", "lat", "lon", "halo", "zoom", "priority"})
    return LabelLayer(
        read_strings(L.texts, root, field=f"{field}.texts"),
        at=at,
        halo=halo,
        zoom=_zoom(L.zoom),
        priority=priority,
        **kw,
    )


def _colormap_layer(L: ColormapSpec, root: Path, surf, field: str) -> ColormapLayer:
    return ColormapLayer(**L.model_dump(exclude={"type"}))


#: the builder of each layer kind, by its spec ``type`` (the registry's names; a test holds them equal)
BUILDERS = {
    "colormap": _colormap_layer,
    "decals": _decal_layer,
    "points": _point_layer,
    "image": _image_layer,
    "labels": _label_layer,
    "multiscale": _multiscale_layer,
}


def _layer(L, root: Path, surf, field: str):
    return BUILDERS[L.type](L, root, surf, field)


def _layers(specs, root: Path, surf, where: str, source: str) -> list:
    layers = []
    for i, L in enumerate(specs):
        field = f"{where}.{i}"
        try:
            layers.append(_layer(L, root, surf, field))
        except DecalmapsError as exc:
            raise DecalmapsError(f"{source}: {field}: {exc}") from None
    return layers


def _parts(spec: SceneSpec, root: Path, source: str, z_scale: float = 1.0, axis: int = 2) -> list:
    """The parts, drawn with the scene's vertical exaggeration (``z_scale`` along ``axis``)."""
    from ..core.shapes import tube

    parts = []
    for i, P in enumerate(spec.parts):
        where = f"parts.{i}"
        try:
            if P.tube is not None:
                path = read_array(P.tube.path, root, field=f"{where}.tube.path")
                surf = exaggerate(tube(path, radius=P.tube.radius, sides=P.tube.sides), z_scale, axis)
            else:  # a part's steps are not followed
                surf = _surface_of(P.surface, root, f"{where}.surface", z_scale, axis)[0]
        except DecalmapsError as exc:
            raise DecalmapsError(f"{source}: {exc}") from None
        layers = _layers(P.layers, root, surf, f"{where}.layers", source)
        parts.append(Part(surf, layers=layers, surface_color=P.surface_color))
    return parts


def _lenses(spec: SceneSpec, root: Path, surf, layers: list, source: str) -> list:
    lenses = []
    for i, S in enumerate(spec.lenses):
        shown = []
        for j, L in enumerate(S.layers):
            if isinstance(L, int):
                shown.append(layers[L])
            else:
                shown += _layers([L], root, surf, f"lenses.{i}.layers.{j}", source)
        try:
            lenses.append(
                Lens(
                    S.center, S.radius, layers=shown, border=S.border, outline=S.outline, outline_width=S.outline_width
                )
            )
        except DecalmapsError as exc:
            raise DecalmapsError(f"{source}: lenses.{i}: {exc}") from None
    return lenses


def build(spec: SceneSpec, root: Path, *, source: str = "spec") -> Scene:
    """The scene of ``spec``, arrays and files relative to ``root``."""
    surf, timeline, z_scale = _surface(spec, root)
    layers = _layers(spec.layers, root, surf, "layers", source)
    parts = _parts(spec, root, source, z_scale, int(np.abs(surf.up).argmax()))
    if spec.surface.grid is not None:  # wells, horizons, faults, outlines drawn with the grid
        try:
            extra_parts, extra_layers = grid_extras(spec.surface.grid, root, surf, z_scale=z_scale)
        except DecalmapsError as exc:
            raise DecalmapsError(f"{source}: {exc}") from None
        parts, layers = parts + extra_parts, layers + extra_layers
    lenses = _lenses(spec, root, surf, layers, source)
    r, c = spec.render, spec.camera
    extent = union_extent([surf] + [p.surface for p in parts]) if parts else surf
    try:
        cam = Camera.fit(
            extent,
            view=c.view,
            azimuth=c.azimuth,
            elevation=c.elevation,
            fov=c.fov,
            up=c.up,
            aspect=r.width / r.height,
            margin=c.margin,
        )
        if c.position is not None or c.target is not None:
            cam = Camera(
                position=cam.position if c.position is None else _in_world([c.position], surf, "camera")[0],
                target=cam.target if c.target is None else _in_world([c.target], surf, "camera")[0],
                up=cam.up,
                fov=c.fov,
            )
        cam.zoom(c.zoom)
    except DecalmapsError as exc:
        raise DecalmapsError(f"{source}: camera: {exc}") from None
    lighting = r.lighting if isinstance(r.lighting, bool) else Lighting(**r.lighting.model_dump())
    scene = Scene(
        surf,
        layers=layers,
        parts=parts,
        lenses=lenses,
        camera=cam,
        lighting=lighting,
        background=r.background,
        surface_color=r.surface_color,
        timeline=timeline,
        z_scale=z_scale,
    )
    step = spec.surface.grid.step if spec.surface.grid is not None else None
    return scene.at_step(step) if timeline is not None and step else scene


def build_scene(spec: SceneSpec, root=".", *, source: str = "spec"):
    """The :class:`~decalmaps.Scene` a spec describes; see :func:`decalmaps.scene.builder.build`.

    Parameters
    ----------
    spec : SceneSpec
    root : str or Path
        The folder the spec's paths are relative to.
    source : str
        What errors name as the spec's origin (a file name).
    """
    return build(spec, Path(root), source=source)


def scene_from_spec(path):
    """A :class:`Scene` and its render settings from a TOML spec file.

    Examples
    --------
    >>> spec = getfixture("tmp_path") / "sphere.toml"
    >>> _ = spec.write_text('''
    ... [surface]
    ... shape = "icosphere"
    ... point_data = { height = "z" }
    ... [[layers]]
    ... type = "colormap"
    ... scalars = "height"
    ... [render]
    ... width = 64
    ... height = 48
    ... ''')
    >>> scene, render = scene_from_spec(spec)
    >>> scene.render(width=render.width, height=render.height).shape
    (48, 64, 4)
    """
    spec, root = load_spec(path)
    return build_scene(spec, root, source=str(path)), spec.render
