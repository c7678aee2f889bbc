"""WGSL sources: loaded from ``wgsl/*.wgsl`` with ``// #include NAME.wgsl`` composition.

Set ``DECALMAPS_PRINT_WGSL=1`` to print the composed source of a shader that fails to compile.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from importlib import resources

__all__ = ["load_wgsl", "compile_shader"]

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


def compile_shader(device, name: str):
    code = load_wgsl(name)
    try:
        return device.create_shader_module(label=name, code=code)
    except Exception:
        if os.environ.get("DECALMAPS_PRINT_WGSL"):
            for i, line in enumerate(code.splitlines(), 1):
                print(f"{i:4d} {line}")
        raise
