"""What every layer shares: checked attributes and a description cached per surface.

A layer is a description of intent (``scalars``, ``radius``, ``orient``, ...). Every public
attribute is validated by one checker, ``_check_<name>``, whether it is set by the constructor
or later (``layer.radius = 0.1``), so a value is checked in one place only. Setting an attribute
that feeds the description drops the cached description, so the change shows on the next frame;
the attributes in ``_PER_FRAME`` are read by the renderer every frame and keep the cache.
"""

from __future__ import annotations

import numpy as np

from ...core import options
from ...core.errors import DecalmapsError
from ..interaction import ZoomLaw

__all__ = ["Layer", "number", "float_array", "attribute_name", "cmap_value", "clim_value"]


def number(name: str, value, *, integer: bool = False) -> float:
    """``value`` as a float (or int), or a DecalmapsError that names the attribute."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        if not (isinstance(value, np.ndarray) and value.ndim == 0):
            raise DecalmapsError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    v = float(value)
    if integer:
        if not v.is_integer():
            raise DecalmapsError(f"{name} must be a whole number, got {value!r}")
        return int(v)
    return v


def float_array(name: str, value, what: str = "numbers") -> np.ndarray:
    """``value`` as a float64 array, or a DecalmapsError (ragged lists, dicts, strings...)."""
    if isinstance(value, (dict, str, bytes)):
        raise DecalmapsError(f"{name} must be {what}, got {type(value).__name__} {value!r:.80}")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise DecalmapsError(f"{name} must be {what}, got {value!r:.80}") from None


def attribute_name(name: str, value):
    """None or the name of an attribute (checked against the surface when described)."""
    if value is not None and not isinstance(value, str):
        raise DecalmapsError(f"{name} must be an attribute name or None, got {type(value).__name__} {value!r}")
    return value


def cmap_value(name: str, value):
    if value is not None and not isinstance(value, (str, list, tuple)) and not hasattr(value, "N"):
        raise DecalmapsError(f"{name} must be a colour map name, a Colormap or a list of colours, got {value!r}")
    return value


def clim_value(name: str, value):
    if value is None:
        return None
    from .mapping import check_clim

    return check_clim(value, name)


class Layer:
    """Base of :class:`ColormapLayer`, :class:`DecalLayer` and :class:`PointLayer`."""

    _PER_FRAME: frozenset = frozenset({"visible"})
    #: the owner of this kind's numeric options in :data:`decalmaps.core.options.OPTIONS`
    _OPTIONS: str = ""

    def __setattr__(self, name, value):
        if not name.startswith("_"):
            check = getattr(type(self), f"_check_{name}", None)
            if check is not None:
                value = check(self, value)
            elif (declared := options.LAYER_OPTIONS.get(self._OPTIONS, {}).get(name)) is not None:
                if declared.numeric or declared.choices is not None:  # a new option: its declaration checks it
                    value = declared.check(value)
            if name not in self._PER_FRAME:
                object.__setattr__(self, "_stale", True)
        object.__setattr__(self, name, value)
        if not name.startswith("_") and getattr(self, "_ready", False):
            self._check_combination()

    def _finish_init(self) -> None:
        """Called at the end of a constructor: from here on, assignments re-check the layer."""
        object.__setattr__(self, "_ready", True)
        self._check_combination()

    def _check_combination(self) -> None:
        """Checks that involve several attributes (a subclass's rules)."""

    def _check_visible(self, value):
        return bool(value)

    def _option(self, name: str, value):
        """``value`` checked against the declaration of this kind's option ``name``."""
        return options.check(self._OPTIONS, name, value)

    # checks of attributes several kinds share (a kind without the attribute never calls them)
    def _check_opacity(self, value):
        return self._option("opacity", value)

    def _check_cmap(self, value):
        return cmap_value("cmap", value)

    def _check_clim(self, value):
        return clim_value("clim", value)

    def _check_max_distance(self, value):
        return self._option("max_distance", value)

    def _check_times(self, value):  # events (decal and point layers)
        if value is None:
            return None
        arr = float_array("times", value, "one number per decal or point")
        if arr.ndim != 1 or not np.isfinite(arr).all():
            raise DecalmapsError(f"times must be a finite (n,) array, got shape {arr.shape}")
        return arr.copy()

    def _check_window(self, value):
        return self._option("window", value)

    def _check_time(self, value):
        return self._option("time", value)

    def _check_zoom(self, value):
        if value is not None and not isinstance(value, ZoomLaw):
            raise DecalmapsError(f"zoom must be a ZoomLaw or None, got {type(value).__name__}")
        return value

    def describe(self, surface):
        """What the renderer draws for this layer on ``surface`` (cached until an attribute changes)."""
        cache = self.__dict__.get("_desc")
        if cache is not None and cache[0] is surface and not self.__dict__.get("_stale", True):
            return cache[1]
        desc = self._describe(surface)
        object.__setattr__(self, "_desc", (surface, desc))
        object.__setattr__(self, "_stale", False)
        return desc

    def _describe(self, surface):  # pragma: no cover - abstract
        raise NotImplementedError
