"""WGSL sources: loaded from ``wgsl/*.wgsl`` with ``// #include NAME.wgsl`` composition, each
pipeline's shader headed by the constants, structs and bindings that
:mod:`decalmaps.render.layout` generates.

Set ``DECALMAPS_PRINT_WGSL=1`` to print the composed source of a shader that fails to compile.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from importlib import resources

__all__ = ["load_wgsl", "compose", "compile_shader"]

_INCLUDE = re.compile(r"^//\s*#include\s+(\S+)\s*$", re.MULTILINE)


@lru_cache(maxsize=None)
def _read(name: str) -> str:
    return resources.files("decalmaps.render").joinpath("wgsl", name).read_text()


def load_wgsl(name: str) -> str:
    """The source of ``name`` with its includes expanded once each, in order."""
    seen: set[str] = set()

    def expand(n: str) -> str:
        if n in seen:
            return ""
        seen.add(n)
        return _INCLUDE.sub(lambda m: expand(m.group(1)), _read(n))

    return expand(name)


def compose(pipeline: str) -> str:
    """The full WGSL of ``pipeline``: the generated prelude, then its file with includes."""
    from .layout import PIPELINES, prelude

    return prelude(pipeline) + load_wgsl(PIPELINES[pipeline].shader or f"{pipeline}.wgsl")


def compile_shader(device, pipeline: str, code: str | None = None):
    """The shader module of ``pipeline`` (or of ``code``, its composed source from a plan)."""
    name = pipeline
    code = compose(pipeline) if code is None else code
    try:
        return device.create_shader_module(label=name, code=code)
    except Exception:
        if os.environ.get("DECALMAPS_PRINT_WGSL"):
            for i, line in enumerate(code.splitlines(), 1):
                print(f"{i:4d} {line}")
        raise
