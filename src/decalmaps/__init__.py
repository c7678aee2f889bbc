"""decalmaps: layered decals and colour maps on 3D surfaces for multivariate visualization.

>>> import decalmaps as dm
>>> surf = dm.shapes.icosphere(subdivisions=2)  # or dm.read_mesh("bunny.obj")
>>> surf = surf.with_data(point_data={"height": surf.vertices[:, 2]})
>>> scene = dm.Scene(surf, layers=[dm.ColormapLayer("height"), dm.DecalLayer("arrow", n_decals=20)])
>>> img = scene.render(width=64, height=48)
>>> img.shape, img.dtype
((48, 64, 4), dtype('uint8'))
>>> path = dm.save_png(img, getfixture("tmp_path") / "sphere.png")  # getfixture: pytest's, for a temporary folder

The package is layered (docs/architecture.md): ``core`` (surfaces, readers, colours) <-
``decals`` (the parametrization, placement, sub-layers, decal maps) <- ``scene`` (layers, scene,
camera, spec) <- ``render`` (wgpu) <- ``app`` (CLI, viewer, legends, images); ``research``
(studies, benchmarks, datasets, case-study readers) may use all. ``decalmaps.render`` and the
viewer are imported on first use, so ``import decalmaps`` is fast and works without a GPU.
"""

from . import _frontends
from .app.image import save_figure, save_png
from .core import colors, shapes
from .core.errors import DecalmapsError, NoGPUError
from .core.io import as_surface, read_mesh
from .core.scales import Norm
from .core.surface import Attribute, Categorical, Surface
from .core.well_io import WellLog, log_at, read_well, well_cells
from .decals import glyphs, param, placement
from .decals.decalmap import DecalMap
from .decals.decalset import DecalSet, Samples
from .scene.builder import build_scene
from .scene.camera import Camera
from .scene.interaction import OrbitController, ZoomLaw
from .scene.layers import ColormapLayer, DecalLayer, Halo, ImageLayer, LabelLayer, MultiscaleDecalLayer, PointLayer
from .scene.lens import Lens
from .scene.scene import FRONTENDS as _FRONTENDS
from .scene.scene import Lighting, Part, Scene
from .scene.spec import SceneSpec, load_spec
from .scene.subsurface import fault_part, horizon_part, polygon_parts, well_label_layer, well_parts
from .scene.timeline import Timeline

_frontends.install(_FRONTENDS)

__version__ = "0.2.0.dev0"

__all__ = [
    "Attribute",
    "Camera",
    "Categorical",
    "ColormapLayer",
    "DecalLayer",
    "DecalMap",
    "DecalSet",
    "DecalmapsError",
    "Halo",
    "ImageLayer",
    "LabelLayer",
    "Lens",
    "Lighting",
    "MultiscaleDecalLayer",
    "NoGPUError",
    "Norm",
    "OrbitController",
    "Part",
    "PointLayer",
    "RenderContext",
    "Renderer",
    "Samples",
    "Scene",
    "SceneSpec",
    "Surface",
    "Timeline",
    "Viewer",
    "ZoomLaw",
    "as_surface",
    "build_scene",
    "colors",
    "glyphs",
    "load_spec",
    "param",
    "placement",
    "read_mesh",
    "render",
    "save_png",
    "save_figure",
    "shapes",
    "view",
]
# reservoir objects drawn with a grid (docs/reservoir.md)
__all__ += ["WellLog", "log_at", "read_well", "well_cells", "well_parts", "well_label_layer"]
__all__ += ["horizon_part", "fault_part", "polygon_parts"]


def __getattr__(name):
    if name in ("Renderer", "RenderContext"):
        from . import render as _render

        return getattr(_render, name)
    if name in ("view", "Viewer"):
        from .app import viewer as _viewer

        return getattr(_viewer, name)
    if name == "render":
        import importlib

        return importlib.import_module(".render", __name__)
    raise AttributeError(f"module 'decalmaps' has no attribute {name!r}")
