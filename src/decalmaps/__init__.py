"""decalmaps: layered decals and colour maps on 3D surfaces for multivariate visualization.

>>> import decalmaps as dm
>>> surf = dm.read_mesh("bunny.obj")  # doctest: +SKIP
>>> scene = dm.Scene(surf, layers=[dm.ColormapLayer("height"), dm.DecalLayer("arrow")])  # doctest: +SKIP
>>> dm.save_png(scene.render(width=800, height=600), "bunny.png")  # doctest: +SKIP

The CPU side (surface, parametrization, placement, decal maps, layers) imports no GPU code;
``decalmaps.render`` is imported on first use, so ``import decalmaps`` is fast and works
without a GPU.
"""

from .core import colors, shapes
from .decals import glyphs, param, placement
from .scene.camera import Camera
from .decals.decalmap import DecalMap
from .core.errors import DecalmapsError, NoGPUError
from .app.image import save_png
from .scene.interaction import OrbitController, ZoomLaw
from .core.io import as_surface, read_mesh
from .scene.layers import ColormapLayer, DecalLayer, Halo, PointLayer
from .decals.placement import DecalSet, Samples
from .scene.scene import Lighting, Scene
from .core.surface import Attribute, Surface

__version__ = "0.1.0"

__all__ = [
    "Attribute", "Camera", "ColormapLayer", "Halo", "DecalLayer", "DecalMap", "DecalSet", "DecalmapsError",
    "Lighting", "NoGPUError", "PointLayer", "Renderer", "RenderContext", "Samples", "Scene", "Surface",
    "Viewer", "ZoomLaw", "view", "as_surface", "colors", "glyphs", "param", "placement", "read_mesh", "render", "save_png", "shapes",
]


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
