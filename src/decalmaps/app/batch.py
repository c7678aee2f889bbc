"""Frames rendered in batches, serially or on a Dask cluster, always returned in order.

The scene travels as a *reference* - ``"demo"`` or the path of a spec file - never as pickled GPU
objects: each worker builds the scene and one Renderer the first time it sees the reference and
keeps them for every frame it is given, so a frame costs only its camera. ``workers=N`` starts a
local cluster (processes, one thread each: a GPU device per process) and stops it afterwards;
``scheduler="tcp://host:port"`` uses an existing cluster (dask-jobqueue on SLURM, dask-kubernetes)
whose workers have decalmaps installed and can read the spec's files. A movie over a timeline's
steps gives each frame its step too; a scene made from command-line options travels as that
command line (:func:`command_ref`), which each worker parses and builds as the command did.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..core import options
from ..core.errors import DecalmapsError
from ..core.limits import check_memory

__all__ = ["command_ref", "scene_from_ref", "render_frames", "camera_state", "check_batch_args", "check_movie_memory"]

_WORKER = {}  # per process: (ref, size) -> (scene, renderer)


def command_ref(build, argv, cwd=None) -> tuple:
    """The reference of the scene a command line builds (options over a grid, a mesh or a
    spec), for workers that build it again in the folder ``cwd``: ``build(argv, cwd)`` returns
    the scene; a module-level function, so it travels to a worker by name (the command line
    hands its own in, and this module needs to know nothing of it)."""
    import os

    return (build, tuple(str(a) for a in argv), str(cwd or os.getcwd()))


def scene_from_ref(ref):
    """The scene a reference names: ``"demo"``, a spec file (.toml) or a :func:`command_ref`."""
    if isinstance(ref, tuple):
        build, argv, cwd = ref
        return build(list(argv), cwd)
    if ref == "demo":
        from .demo import demo_scene

        return demo_scene()
    if not str(ref).lower().endswith(".toml"):
        raise DecalmapsError(f"a batch scene is 'demo' or a spec file (.toml), got {ref!r}")
    from ..scene.builder import scene_from_spec

    return scene_from_spec(ref)[0]


def camera_state(cam) -> tuple:
    return (tuple(cam.position), tuple(cam.target), tuple(cam.up), float(cam.fov))


def _render_frame(ref, size: tuple, state: tuple, step=None) -> np.ndarray:
    from ..render import Renderer

    key = (ref, size)
    if key not in _WORKER:
        _WORKER.clear()  # one scene per worker at a time: free the previous one's GPU memory
        _WORKER[key] = (scene_from_ref(ref), Renderer(width=size[0], height=size[1]))
    scene, renderer = _WORKER[key]
    return renderer.render(_at(scene, step), camera=_camera(state))


def _at(scene, step):
    return scene if step is None else scene.at_step(step)


def _camera(state):
    from ..scene.camera import Camera

    pos, target, up, fov = state
    return Camera(position=pos, target=target, up=up, fov=fov)


def render_frames(
    ref,
    cameras,
    *,
    size=(1280, 1024),
    workers: int = 1,
    scheduler: str | None = None,
    progress=None,
    legend=None,
    steps=None,
    scene=None,
):
    """Yield the frames (uint8 RGBA) of ``cameras`` in order; ``progress(done, total)`` after each.
    ``legend`` (True or a place, app/legend.py): the scene's legend in every frame, the frames
    still ``size``. ``steps``: the timeline step of each frame (as many as cameras). ``scene``: the
    scene ``ref`` names, when the caller has already built it (not rebuilt for serial frames)."""
    ref = ref if isinstance(ref, tuple) else str(ref)
    cameras = list(cameras)
    steps = [None] * len(cameras) if steps is None else [None if k is None else int(k) for k in steps]
    if len(steps) != len(cameras):
        raise DecalmapsError(f"{len(steps)} steps for {len(cameras)} cameras")
    check_batch_args(workers, scheduler)
    if legend not in (None, False):
        from .legend import legend_frames

        def frames_at(w, h):
            return render_frames(
                ref,
                cameras,
                size=(w, h),
                workers=workers,
                scheduler=scheduler,
                progress=progress,
                steps=steps,
                scene=scene,
            )

        yield from legend_frames(scene if scene is not None else scene_from_ref(ref), frames_at, *size, loc=legend)
        return
    states = [camera_state(c) for c in cameras]
    total = len(states)
    size = (int(size[0]), int(size[1]))
    if workers <= 1 and scheduler is None:
        from ..render import Renderer

        scene = scene if scene is not None else scene_from_ref(ref)
        renderer = Renderer(width=size[0], height=size[1])
        try:
            for k, state in enumerate(states):
                yield renderer.render(_at(scene, steps[k]), camera=_camera(state))
                if progress:
                    progress(k + 1, total)
        finally:
            renderer.release()
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise DecalmapsError("--workers / --scheduler need Dask: pip install 'decalmaps[movie]'") from None

    cluster = None
    if scheduler is None:
        from ..core.limits import check_workers
        from ..render.resources import BYTES_PER_PIXEL

        check_workers(int(workers), size[0] * size[1] * (BYTES_PER_PIXEL + 8))
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        client = Client(cluster if cluster is not None else scheduler, timeout=30)
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        raise DecalmapsError(f"cannot reach the Dask scheduler {scheduler or 'of the local cluster'} ({exc})") from None
    try:
        if cluster is None:  # an existing cluster's workers must import the package and read the files
            try:
                client.run(lambda: __import__("decalmaps"))
            except Exception as exc:
                raise DecalmapsError(
                    f"the workers of {scheduler} cannot import decalmaps ({exc}); install it there"
                ) from None
        futures = client.map(_render_frame, [ref] * total, [size] * total, states, steps, pure=False)
        for k, f in enumerate(futures):  # gathered in order; later frames render meanwhile
            yield f.result()
            f.release()
            if progress:
                progress(k + 1, total)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


#: the address schemes of Dask's comms (distributed.comm.registry)
_SCHEMES = ("tcp", "tls", "ucx", "ws", "wss", "inproc")


def check_batch_args(workers, scheduler) -> None:
    """``workers`` a whole number the machine can run (cores, memory: core/limits.py) and
    ``scheduler`` a Dask address, before any scene is built or worker started."""
    from ..core.limits import check_workers

    n = options.check("animate", "workers", workers, "workers")
    if scheduler is not None:
        scheme, sep, rest = str(scheduler).partition("://")
        host, _, port = rest.rpartition(":")
        if not sep or scheme not in _SCHEMES or not (host or scheme == "inproc") or not port:
            raise DecalmapsError(
                f"--scheduler {scheduler!r} is not a Dask scheduler address; give SCHEME://HOST:PORT "
                f"(SCHEME one of {', '.join(_SCHEMES)}), e.g. tcp://10.0.0.5:8786"
            )
    elif n > 1:
        check_workers(n)


def check_movie_memory(kind: str, frames: int, width: int, height: int) -> None:
    """A GIF is encoded from every frame at once (Pillow): refuse one that cannot fit before
    rendering, naming the bytes (an .mp4 or a folder of PNGs holds one frame at a time)."""
    if kind == "gif":
        check_memory(frames * width * height * 4, f"a GIF of {frames:,} frames of {width}x{height}")


class Progress:
    """A one-line progress bar on a terminal, a line every 10% elsewhere."""

    def __init__(self, label: str, stream=None):
        import sys

        self.label, self.stream, self.t0, self.last = label, stream or sys.stderr, time.perf_counter(), -1

    def __call__(self, done: int, total: int):
        frac = done / max(total, 1)
        el = time.perf_counter() - self.t0
        rate = done / el if el > 0 else 0.0
        if getattr(self.stream, "isatty", lambda: False)():
            bar = "#" * int(30 * frac)
            self.stream.write(f"\r{self.label} [{bar:<30}] {done}/{total} {rate:.1f} frames/s")
            if done == total:
                self.stream.write("\n")
        elif int(frac * 10) > self.last or done == total:
            self.last = int(frac * 10)
            self.stream.write(f"{self.label}: {done}/{total} frames ({rate:.1f} frames/s)\n")
        self.stream.flush()


def movie_kind(out) -> str:
    """``mp4``, ``gif`` or ``frames`` (a folder of numbered PNGs) from the output path."""
    p = Path(out)
    suffix = p.suffix.lower()
    if suffix in (".mp4", ".gif"):
        return suffix[1:]
    if suffix == "" or str(out).endswith(("/", "\\")) or p.is_dir():
        return "frames"
    raise DecalmapsError(f"-o {out}: a movie is .mp4, .gif or a folder for PNG frames, not {suffix!r}")
