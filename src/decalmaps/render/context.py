"""The GPU device a renderer draws with.

There is no global device: each :class:`RenderContext` owns one adapter and device, and a
renderer takes a context explicitly (or makes its own). Share one context between renderers to
share GPU memory and compiled pipelines.
"""

from __future__ import annotations

import contextlib
import signal
import threading

from ..core.errors import NoGPUError

__all__ = ["RenderContext"]

#: bytes per pixel of the G-buffer's colour targets: position and normal (rgba32float), triangle
#: id and barycentrics (rgba32uint), albedo and shading normal (rgba16float)
GBUFFER_BYTES = 16 + 16 + 16 + 8 + 8

_HINT = (
    "No GPU adapter found. On Debian/Ubuntu without a GPU install the software Vulkan driver: "
    "`sudo apt-get install mesa-vulkan-drivers`; elsewhere install your GPU's Vulkan, Metal or "
    "DX12 driver."
)
#: backends whose adapters cannot hold the G-buffer (wgpu's OpenGL is "downlevel": no float
#: render targets); wgpu falls back to one when no Vulkan driver is installed
_DOWNLEVEL_BACKENDS = ("OpenGL", "OpenGLES", "GL", "GLES")


def no_vulkan_message(info) -> str:
    """What to say when the only adapter is an OpenGL one (``info``: the adapter's info)."""
    return (
        f"no Vulkan, Metal or DX12 GPU adapter was found, only {info.get('device', '?')} through "
        f"{info.get('backend_type', 'OpenGL')}, which cannot hold the decalmaps G-buffer: no Vulkan "
        "driver is installed. On Debian/Ubuntu without a GPU install the software one: "
        "`sudo apt-get install mesa-vulkan-drivers`; elsewhere install your GPU's Vulkan driver"
    )


def target_error(exc: Exception, width: int, height: int, info) -> Exception:
    """The error to raise when the frame's render targets cannot be made: no proper driver
    (an OpenGL fallback, "downlevel" restrictions), out of memory, or another refusal, in words
    (wgpu reports all three as a bare "Validation Error" on its first line)."""
    from ..core.errors import DecalmapsError

    text = str(exc)
    if info.get("backend_type") in _DOWNLEVEL_BACKENDS or "downlevel" in text.lower():
        return NoGPUError(no_vulkan_message(info))
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    cause = lines[-1] if lines else type(exc).__name__
    if "memory" in text.lower():
        return DecalmapsError(f"the GPU could not allocate a {width}x{height} frame ({cause}); render smaller")
    return DecalmapsError(f"the GPU device ({info.get('device', '?')}) refused a {width}x{height} frame: {cause}")


@contextlib.contextmanager
def _signals_held():
    """SIGINT and SIGTERM noted while wgpu asks for an adapter, and acted on after: wgpu answers
    through a C callback, where the exception a signal handler raises is swallowed ("Exception
    ignored from cffi callback") and the request then fails as if there were no GPU."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending, previous = [], {}
    for s in (signal.SIGINT, signal.SIGTERM):
        previous[s] = signal.signal(s, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        for s, handler in previous.items():
            if handler is not None:  # None: a handler not set from Python, left as it is
                signal.signal(s, handler)
        if pending:  # now, outside the callback, the signal does what it would have done
            signal.raise_signal(pending[0])


class RenderContext:
    """A wgpu adapter and device.

    Parameters
    ----------
    power_preference : {"high-performance", "low-power"}
    """

    def __init__(self, *, power_preference: str = "high-performance"):
        import wgpu

        try:
            with _signals_held():
                adapter = wgpu.gpu.request_adapter_sync(power_preference=power_preference)
        except Exception as exc:  # wgpu raises RuntimeError with backend details
            raise NoGPUError(f"{_HINT} ({exc})") from exc
        if adapter is None:
            raise NoGPUError(_HINT)
        if adapter.info.get("backend_type") in _DOWNLEVEL_BACKENDS:
            raise NoGPUError(no_vulkan_message(adapter.info))
        limits = adapter.limits
        wanted = {
            "max-storage-buffer-binding-size": limits["max-storage-buffer-binding-size"],
            "max-buffer-size": limits["max-buffer-size"],
            "max-texture-array-layers": limits["max-texture-array-layers"],
            "max-texture-dimension-2d": limits["max-texture-dimension-2d"],
            "max-color-attachment-bytes-per-sample": limits["max-color-attachment-bytes-per-sample"],
        }
        if limits["max-color-attachment-bytes-per-sample"] < GBUFFER_BYTES:
            raise NoGPUError(
                f"the GPU adapter ({adapter.info.get('device', '?')}) allows "
                f"{limits['max-color-attachment-bytes-per-sample']} bytes of render targets per pixel; "
                f"the decalmaps G-buffer needs {GBUFFER_BYTES}"
            )
        self.adapter = adapter
        self.device = adapter.request_device_sync(required_limits=wanted)
        self.wgpu = wgpu
        self.pipelines: dict = {}

    @property
    def device_name(self) -> str:
        """The adapter's device, backend and type, as one line."""
        info = self.adapter.info
        return f"{info.get('device', '?')} ({info.get('backend_type', '?')}, {info.get('adapter_type', '?')})"

    @property
    def limits(self) -> dict:
        """The device's limits (wgpu names, e.g. ``max-texture-dimension-2d``)."""
        return self.device.limits
