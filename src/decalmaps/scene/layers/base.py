"""What every layer shares: checked attributes and a description cached per surface.

A layer is a description of intent (``scalars``, ``radius``, ``orient``, ...). Every public
attribute is validated by one checker, ``_check_<name>``, whether it is set by the constructor
or later (``layer.radius = 0.1``), so a value is checked in one place only. Setting an attribute
that feeds the description drops the cached description, so the change shows on the next frame;
the attributes in ``_PER_FRAME`` are read by the renderer every frame and keep the cache.
"""

from __future__ import annotations

import inspect

import numpy as np

from ...core import options
from ...core.errors import DecalmapsError
from ..interaction import ZoomLaw

__all__ = ["Layer", "declared", "number", "float_array", "attribute_name", "cmap_value", "clim_value"]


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
        """``value`` checked against the declaration of this kind's option ``name`` (or of the
        nearest parent kind that declares it: a multiscale layer's fixed decal options)."""
        for cls in type(self).__mro__:
            owner = cls.__dict__.get("_OPTIONS")
            if owner and name in options.LAYER_OPTIONS.get(owner, options.OPTIONS.get(owner, {})):
                return options.check(owner, name, value)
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
        # the spec's forms too: an exponent, or the law's fields as a table
        if isinstance(value, dict):
            bad = sorted(set(value) - {"exponent", "min_scale", "max_scale"})
            if bad:
                raise DecalmapsError(f"zoom: unknown field {bad[0]!r} (exponent, min_scale, max_scale)")
            return ZoomLaw(**{k: number(f"zoom.{k}", v) for k, v in value.items()})
        if value is not None and not isinstance(value, ZoomLaw):
            return ZoomLaw(exponent=number("zoom", value))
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


def _doc_line(o: options.Option) -> str:
    from ...core.options import _value_text  # the docs table's words for the value

    default = "required" if o.required else f"default {o.default!r}"
    return f"{o.name} : {_value_text(o).replace(chr(92), '')} ({default})\n    {o.help}" + (
        f", in {o.unit}" if o.unit else ""
    )


def declared(cls):
    """Class decorator: ``cls.__init__`` made from the declaration of its kind's options
    (``LAYER_OPTIONS[cls._OPTIONS]``, those the API reaches), so the keywords, their defaults
    and their order are the declaration's and nothing else: the first required option
    positional, every other keyword-only; each value set through its checker (``_check_<name>``
    or the declaration); its docstring lists every keyword with its help line. Options of the
    parent kind that ``cls._FIXED`` names are set to the parent's defaults (a multiscale layer
    places its decals itself), and giving one is an error in the words of ``cls._FIXED_WHY``."""
    table = options.LAYER_OPTIONS[cls._OPTIONS]
    api = [o for o in table.values() if "api" in o.faces]
    P = inspect.Parameter
    params = [P("self", P.POSITIONAL_OR_KEYWORD)]
    for i, o in enumerate(api):
        positional = i == 0 and o.required
        params.append(
            P(
                o.name,
                P.POSITIONAL_OR_KEYWORD if positional else P.KEYWORD_ONLY,
                default=P.empty if o.required else o.default,
            )
        )
    signature = inspect.Signature(params)
    parent = next((b for b in cls.__mro__[1:] if getattr(b, "_OPTIONS", "") and b._OPTIONS != cls._OPTIONS), None)
    fixed = [
        o
        for o in options.LAYER_OPTIONS.get(getattr(parent, "_OPTIONS", ""), {}).values()
        if o.name in getattr(cls, "_FIXED", ()) and "api" in o.faces
    ]

    def __init__(self, *args, **kwargs):
        refused = sorted(set(kwargs) & {o.name for o in fixed})
        if refused:
            raise DecalmapsError(
                f"{cls.__name__}: {', '.join(refused)} {'is' if len(refused) == 1 else 'are'} {cls._FIXED_WHY}"
            )
        try:
            bound = signature.bind(self, *args, **kwargs)
        except TypeError as exc:
            raise TypeError(f"{cls.__name__}(): {exc}") from None
        bound.apply_defaults()
        for o in fixed:
            setattr(self, o.attr or o.name, o.default)
        for o in api:
            setattr(self, o.attr or o.name, bound.arguments[o.name])
        self._finish_init()

    __init__.__signature__ = signature
    __init__.__qualname__ = f"{cls.__name__}.__init__"
    __init__.__module__ = cls.__module__
    __init__.__doc__ = (
        f"A {cls.__name__}: its options as declared in decalmaps.core.options.LAYER_OPTIONS"
        f"[{cls._OPTIONS!r}] (the class docstring says more).\n\nParameters\n----------\n"
        + "\n".join(_doc_line(o) for o in api)
    )
    cls.__init__ = __init__
    return cls
