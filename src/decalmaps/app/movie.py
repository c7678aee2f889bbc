"""Movie output: an .mp4 (ffmpeg from imageio-ffmpeg), an animated .gif, or a folder of numbered
PNG frames, written as atomically as images are: a movie is encoded into a temporary file beside
the target and renamed over it when complete; each PNG frame is written atomically, and a frame
folder is only filled once every frame has rendered without error in a temporary folder.

An .mp4 has its index (the 'moov' box) before the frames ('mdat', ffmpeg's ``+faststart``), so a
browser or a slide deck starts playing it before the whole file has arrived. A GIF counts its
frame delays in hundredths of a second, so most frame rates (30 fps: 3.33/100 s) have no exact
delay; the delays then alternate between the two nearest hundredths so that frame n starts at
round(100 n / fps) / 100 s: the movie keeps the asked rate on average, exactly over every period,
and its length is that of the asked rate (a constant 3/100 s would play 30 fps at 33.3 fps).
Browsers slow delays under 2/100 s to 10/100 s, so a GIF runs at 50 fps at most."""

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

__all__ = ["write_movie", "check_movie_path", "gif_delays"]

#: the fastest GIF frame rate browsers honour (delays below 2/100 s are shown at 10/100 s)
GIF_MAX_FPS = 50.0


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


def gif_delays(n: int, fps: float) -> tuple[list[int], str]:
    """The delays of ``n`` GIF frames in hundredths of a second for ``fps``, and a note (empty
    when the rate is exact): frame k starts at round(100 k / fps) / 100 s.

    >>> gif_delays(6, 30.0)[0]
    [3, 4, 3, 3, 4, 3]
    >>> gif_delays(4, 25.0)
    ([4, 4, 4, 4], '')
    """
    rate = min(float(fps), GIF_MAX_FPS)
    starts = np.round(100.0 * np.arange(n + 1) / rate).astype(np.int64)
    delays = np.diff(starts).tolist()
    if rate < fps:
        return delays, f"gif: {fps:g} fps is faster than browsers play a GIF; writing {rate:g} fps (2/100 s per frame)"
    if len(set(delays)) > 1 or abs(100.0 / rate - round(100.0 / rate)) > 1e-9:
        lo, hi = int(np.floor(100.0 / rate)), int(np.ceil(100.0 / rate))
        return delays, (
            f"gif: {fps:g} fps is not a whole number of 1/100 s per frame; delays alternate "
            f"{lo} and {hi}/100 s, {fps:g} fps on average"
        )
    return delays, ""


def write_movie(frames, out, *, fps: float = 24.0, note=None) -> str:
    """Write an iterable of (h, w, 3|4) uint8 frames to ``out``; returns the path. ``note``, a
    callable, hears what differs from the asked (a GIF's frame delays, see :func:`gif_delays`)."""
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
        return _write_into(frames, p, tmp, kind, fps, note)
    except (OSError, OutputError) as exc:  # a full disk while encoding or moving: one line, the old output intact
        raise write_error(p, exc) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _write_into(frames, p: Path, tmp: Path, kind: str, fps: float, note) -> str:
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
                    str(target),
                    (w, h),
                    fps=fps,
                    quality=8,
                    macro_block_size=2,
                    ffmpeg_log_level="error",
                    output_params=["-movflags", "+faststart"],  # the index first: players start at once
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
        delays, message = gif_delays(len(images), fps)
        if message and note is not None:
            note(message)
        # Pillow takes milliseconds and stores hundredths (it merges identical neighbours,
        # adding their delays, so the timing holds either way)
        images[0].save(target, save_all=True, append_images=images[1:], duration=[10 * d for d in delays], loop=0)
    with open(target, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(target, p)
    return str(p)
