"""Command line: ``decalmaps demo | render | view | bench | study | info``.

Option names are the Python API's (``--scalars --cmap --clim --opacity``), so what works on the
command line reads the same in a script.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ..core.errors import DecalmapsError, NoGPUError
from ..decals.param import ESTIMATORS

__all__ = ["main"]


def _size_args(p, width=1280, height=1024):
    p.add_argument("--width", type=int, default=width, help=f"image width in pixels (default {width})")
    p.add_argument("--height", type=int, default=height, help=f"image height in pixels (default {height})")


def _scene_args(p, demo=False):
    p.add_argument("mesh", help="mesh file (OBJ, PLY, STL, OFF, VTK, VTU, VTP, ...) or a scene spec (.toml, "
                                "see docs/spec.md; then the layer and size options come from the spec)"
                   + (" or 'demo' for the embedded demo (then the layer options are ignored)" if demo else ""))
    p.add_argument("--scalars", help="attribute to colour by; 'x', 'y' or 'z' colour by a coordinate "
                                     "when the mesh has no attribute of that name")
    p.add_argument("--cmap", default=None, help="matplotlib colour map or palette (default viridis / tab10)")
    p.add_argument("--clim", nargs=2, type=float, metavar=("LO", "HI"), help="colour range (default: data range)")
    p.add_argument("--opacity", type=float, default=1.0, help="colour-map layer opacity in [0, 1]")
    p.add_argument("--n-colors", type=int, default=None, help="quantise the colour map into N bands")
    p.add_argument("--decals", default=None, help="add a decal layer of this glyph (arrow, disc, rings, "
                                                   "checkerboard, brush) or PNG image")
    p.add_argument("--n-decals", type=int, default=300, help="number of uniformly placed decals (default 300)")
    p.add_argument("--radius", type=float, default=None,
                   help="decal sphere radius in mesh units (default 4%% of the bounding radius)")
    p.add_argument("--decal-opacity", type=float, default=1.0, help="decal opacity in [0, 1]")
    p.add_argument("--tint", default="white", help="decal colour multiplier (name or #rrggbb)")
    p.add_argument("--orient", default=None,
                   help="decal orientation: 'random', a vector attribute name, or x,y,z")
    p.add_argument("--deform", action="store_true", help="deform decals by the --orient vector field")
    p.add_argument("--estimator", default="euclidean", choices=list(ESTIMATORS),
                   help="radial coordinate estimator (paper Sec. 3.2; 'parabolic' is ours)")
    p.add_argument("--seed", type=int, default=0, help="placement seed")
    p.add_argument("--azimuth", type=float, default=30.0, help="camera azimuth in degrees about +z")
    p.add_argument("--elevation", type=float, default=20.0, help="camera elevation in degrees")
    p.add_argument("--up", default="0,0,1", help="camera up vector x,y,z (default 0,0,1)")
    p.add_argument("--no-lighting", action="store_true", help="show colours unshaded")
    p.add_argument("--background", default="white", help="background colour")


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="decalmaps",
        description="Layered decals and colour maps on 3D surfaces (multivariate visualization).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("demo", help="render the embedded demo (no download) to a PNG",
                       description="Render the embedded demo: a bumpy sphere with a colour map, flow "
                                   "arrows oriented and deformed by a vortex field, and ring glyphs picked "
                                   "by a second scalar.")
    p.add_argument("-o", "--output", default="out/demo.png", help="PNG to write (default out/demo.png)")
    p.add_argument("--legend", action="store_true", help="add the layers' legend to the right of the image")
    _size_args(p)

    p = sub.add_parser("render", help="render a mesh file with a colour map and optional decals",
                       description="Render MESH coloured by an attribute, with an optional decal layer.")
    _scene_args(p)
    p.add_argument("-o", "--output", default="out/render.png", help="PNG to write (default out/render.png)")
    p.add_argument("--legend", action="store_true", help="add the layers' legend to the right of the image")
    _size_args(p)

    p = sub.add_parser("view", help="open an interactive window on a mesh file or the demo",
                       description="Open MESH (or 'demo') in an interactive window. Mouse: left drag orbit, "
                                   "right/middle drag pan, wheel zoom, click pick. Keys: R reset, F fit, 1-9 "
                                   "toggle layer, E estimator, L lighting, H help, S screenshot, Q/Esc quit.")
    _scene_args(p, demo=True)  # (with 'demo', the scene options are the demo's own)
    p.add_argument("--screenshot", default=None, help="save the last frame drawn to this PNG")
    p.add_argument("--exit-after", type=int, default=None, metavar="N",
                   help="draw N frames, then exit with status 0 (scripted runs)")
    p.add_argument("--zoom-decals", type=float, default=None, metavar="EXPONENT",
                   help="tie decal radii to zoom: scale = (distance / fit distance) ** EXPONENT")
    _size_args(p)

    p = sub.add_parser("bench", help="run a benchmark (writes JSON and Markdown results)",
                       description="Benchmarks measured side by side in one run.")
    p.add_argument("name", choices=["table1", "placement"],
                   help="table1: the paper's Table 1 (sub-layers vs direct); placement: sampling strategies")
    p.add_argument("--quick", action="store_true", help="the smallest case at 320x256 (for CI)")
    p.add_argument("--frames", type=int, default=5, help="frames timed per case (median reported)")
    p.add_argument("--out", default="benchmarks/results", help="output folder (default benchmarks/results)")

    p = sub.add_parser("study", help="run a study (tables and figures)",
                       description="Reproducible studies of the paper.")
    p.add_argument("name", choices=["paraboloid"],
                   help="paraboloid: radial-coordinate error on osculating paraboloids (Sec. 3.3, Figs. 3-4)")
    p.add_argument("--out", default="out/paraboloid", help="output folder (default out/paraboloid)")
    p.add_argument("--quick", action="store_true", help="a coarse grid, one radius (for CI)")
    p.add_argument("--no-gpu", action="store_true", help="analytic part only (no GPU rows, no figures)")

    sub.add_parser("info", help="print the version and the GPU adapter that would be used")
    return parser


def _vec(text, name):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise DecalmapsError(f"{name}: expected x,y,z, got {text!r}") from None
    if len(v) != 3:
        raise DecalmapsError(f"{name}: expected three comma-separated numbers, got {text!r}")
    return v


def _cmd_demo(args):
    from .demo import demo_scene
    from .image import save_png
    from ..render import Renderer

    t0 = time.perf_counter()
    scene = demo_scene()
    r = Renderer(width=args.width, height=args.height)
    img = r.render(scene)
    if args.legend:
        from .legend import with_legend

        img = with_legend(img, scene)
    path = save_png(img, args.output, metadata={"Device": r.ctx.device_name})
    print(f"wrote {path} ({args.width}x{args.height}, {time.perf_counter() - t0:.1f} s on {r.ctx.device_name})")


def _scene_from_args(args):
    from ..scene.camera import Camera
    from ..core.io import read_mesh
    from ..scene.layers import DecalLayer, ColormapLayer
    from ..scene.scene import Scene

    if args.mesh == "demo" and not __import__("os").path.exists("demo"):
        from .demo import demo_scene

        return demo_scene()
    if args.mesh.endswith(".toml"):
        from ..scene.spec import scene_from_spec

        scene, settings = scene_from_spec(args.mesh)
        args.width, args.height = settings.width, settings.height
        args.legend = getattr(args, "legend", False) or settings.legend
        return scene
    surf = read_mesh(args.mesh, progress=True)
    layers = []
    if args.scalars:
        if args.scalars not in surf and args.scalars in ("x", "y", "z"):
            axis = "xyz".index(args.scalars)
            surf = surf.with_data(point_data={args.scalars: surf.vertices[:, axis]})
        layers.append(ColormapLayer(args.scalars, cmap=args.cmap, clim=args.clim, opacity=args.opacity,
                                    n_colors=args.n_colors))
    if args.decals:
        orient = args.orient
        if orient and "," in orient:
            orient = _vec(orient, "--orient")
        layers.append(DecalLayer(args.decals, n_decals=args.n_decals,
                                 radius=args.radius or 0.04 * surf.radius, opacity=args.decal_opacity,
                                 tint=args.tint, orient=orient, deform=args.deform,
                                 estimator=args.estimator, seed=args.seed))
    aspect = args.width / args.height
    cam = Camera.fit(surf, azimuth=args.azimuth, elevation=args.elevation, up=_vec(args.up, "--up"), aspect=aspect)
    return Scene(surf, layers=layers, camera=cam, lighting=not args.no_lighting, background=args.background)


def _cmd_render(args):
    from .image import save_png
    from ..render import Renderer

    scene = _scene_from_args(args)
    r = Renderer(width=args.width, height=args.height)
    img = r.render(scene)
    if args.legend:
        from .legend import with_legend

        img = with_legend(img, scene)
    path = save_png(img, args.output, metadata={"Source": args.mesh})
    print(f"wrote {path}")


def _cmd_view(args):
    from ..scene.interaction import ZoomLaw
    from ..scene.layers import DecalLayer
    from .viewer import Viewer

    scene = _scene_from_args(args)
    if args.zoom_decals is not None:
        for layer in scene.layers:
            if isinstance(layer, DecalLayer):
                layer.zoom = ZoomLaw(exponent=args.zoom_decals)
    v = Viewer(scene, size=(args.width, args.height), screenshot=args.screenshot, exit_after=args.exit_after)
    v.run()
    if args.screenshot:
        print(f"wrote {args.screenshot} after {v.frames} frames ({v.frame_ms:.0f} ms/frame)")


def _cmd_bench(args):
    from ..research import bench

    if args.name == "table1":
        bench.table1(out_dir=args.out, quick=args.quick, frames=args.frames)
    else:
        bench.placement_bench(out_dir=args.out, quick=args.quick)


def _cmd_study(args):
    from ..research.study import paraboloid_study

    paraboloid_study(out_dir=args.out, quick=args.quick, gpu=not args.no_gpu)


def _cmd_info(args):
    from .. import __version__
    from ..render import RenderContext

    print(f"decalmaps {__version__}")
    print(f"GPU: {RenderContext().device_name}")


def _quiet_wayland_probe() -> None:
    """Vulkan drivers probe for a Wayland display when the adapter is created, and without
    XDG_RUNTIME_DIR libwayland prints an alarming but harmless "error" line (headless machines,
    CI). The command-line tool - an application, so its own environment is its to set - gives
    itself a private runtime folder when none is set; the library never touches the environment."""
    import os
    import tempfile

    if sys.platform.startswith("linux") and not os.environ.get("XDG_RUNTIME_DIR"):
        path = os.path.join(tempfile.gettempdir(), f"decalmaps-runtime-{os.getuid()}")
        try:
            os.makedirs(path, mode=0o700, exist_ok=True)
            os.chmod(path, 0o700)
            os.environ["XDG_RUNTIME_DIR"] = path
        except OSError:
            pass


def main(argv=None) -> int:
    parser = _build_parser()
    args = parser.parse_args(argv)
    for name in ("width", "height"):
        value = getattr(args, name, None)
        if value is not None and value < 1:
            parser.error(f"--{name} must be a positive number of pixels, got {value}")
    if args.command is None:
        parser.print_help()
        return 2
    _quiet_wayland_probe()
    try:
        commands = {"demo": _cmd_demo, "render": _cmd_render, "view": _cmd_view, "bench": _cmd_bench,
                    "study": _cmd_study, "info": _cmd_info}
        commands[args.command](args)
    except (DecalmapsError, NoGPUError) as exc:
        print(f"decalmaps: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
