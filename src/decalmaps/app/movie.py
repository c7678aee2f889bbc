"""Movie output: an .mp4 (ffmpeg from imageio-ffmpeg), an animated .gif, or a folder of numbered
PNG frames, written as atomically as images are: a movie is encoded into a temporary file beside
the target and renamed over it when complete; each PNG frame is written atomically, and a frame
folder is only filled once every frame has rendered without error in a temporary folder."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..core import options
from ..core.errors import DecalmapsError
from ..core.limits import available_memory
from ..core.output import OutputError, check_output, part_prefix, remove_stale_parts, write_error
from .batch import movie_kind

__all__ = ["write_movie", "check_movie_path"]


@contextlib.contextmanager
def _signals_deferred():
    """SIGINT and SIGTERM noted, not acted on, inside the block; the first one noted is raised at
    its end by the handler that was installed (Python runs signal handlers in the main thread, so
    swapping the handlers holds them whichever thread the signal reached)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted = []
    old = {s: signal.signal(s, lambda signum, frame: noted.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        if noted:
            handler = old[noted[0]]
            if callable(handler):
                handler(noted[0], None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(noted[0])


def check_movie_path(out):
    kind = movie_kind(out)
    check_output(out, folder=kind == "frames", suffixes=None if kind == "frames" else (f".{kind}",), what="-o")
    return kind


def write_movie(frames, out, *, fps: float = 24.0) -> str:
    """Write an iterable of (h, w, 3|4) uint8 frames to ``out``; returns the path."""
    fps = options.check("animate", "fps", fps, "fps")
    kind = check_movie_path(out)
    p = Path(out)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_parts(p)  # a run killed with SIGKILL left its temporary folder
        tmp = Path(tempfile.mkdtemp(prefix=part_prefix(p), suffix=".part", dir=p.parent))
    except OSError as exc:
        raise DecalmapsError(f"-o {p}: cannot write there ({exc.strerror})") from None
    try:
        return _write_into(frames, p, tmp, kind, fps)
    except (OSError, OutputError) as exc:  # a full disk while encoding or moving: one line, the old output intact
        raise write_error(p, exc) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _write_into(frames, p: Path, tmp: Path, kind: str, fps: float) -> str:
    if kind == "frames":
        from .image import save_image

        n = 0
        for n, frame in enumerate(frames, 1):
            save_image(frame, tmp / f"frame_{n - 1:05d}.png")
        if n == 0:
            raise DecalmapsError("no frames to write")
        p.mkdir(parents=True, exist_ok=True)
        with _signals_deferred():  # the renames are quick; an interrupt must not leave two runs mixed
            for f in sorted(tmp.iterdir()):
                os.replace(f, p / f.name)
            for stale in p.glob("frame_*.png"):  # a longer earlier run's frames would play on after ours
                if stale.stem[6:].isdigit() and int(stale.stem[6:]) >= n:
                    stale.unlink()
        return str(p)
    target = tmp / f"movie.{kind}"
    if kind == "mp4":
        try:
            import imageio_ffmpeg
        except ImportError:
            raise DecalmapsError(
                "an .mp4 needs imageio-ffmpeg: pip install 'decalmaps[movie]' (or write a .gif or a folder of PNGs)"
            ) from None

        writer = None
        for frame in frames:
            rgb = np.ascontiguousarray(np.asarray(frame)[..., :3])
            if writer is None:
                h, w = rgb.shape[:2]
                if w % 2 or h % 2:
                    raise DecalmapsError(f"an .mp4 needs an even width and height, got {w}x{h}")
                writer = imageio_ffmpeg.write_frames(
                    str(target), (w, h), fps=fps, quality=8, macro_block_size=2, ffmpeg_log_level="error"
                )
                writer.send(None)
            writer.send(rgb)
        if writer is None:
            raise DecalmapsError("no frames to write")
        writer.close()
    else:
        from PIL import Image

        images, held, budget = [], 0, available_memory() * 0.5
        for f in frames:  # Pillow encodes a GIF from every frame at once: stop before memory runs out
            images.append(Image.fromarray(np.ascontiguousarray(np.asarray(f)[..., :3])))
            held += images[-1].width * images[-1].height * 4
            if held > budget:
                raise DecalmapsError(
                    f"-o {p}: a GIF holds every frame in memory, and {len(images)} frames already take "
                    f"{held / 2**30:.1f} GiB of the {budget / 2**30:.1f} GiB to spare; write an .mp4 or a folder"
                )
        if not images:
            raise DecalmapsError("no frames to write")
        images[0].save(target, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
    with open(target, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(target, p)
    return str(p)
