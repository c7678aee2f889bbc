"""Scales (norms) from data values to [0, 1], and the ticks a reader can read.

Every data mapping (colour, decal size, opacity, image pick) goes through a :class:`Norm`: the
attribute's values and a value range ``(lo, hi)`` in, a position ``t`` in [0, 1] out, which the
mapping then turns into a colour, a size or an image index. Keeping the scale apart from the
mapping means one definition of log, symlog and power serves every channel and the legend, whose
ticks are placed with the same :meth:`Norm.normalize` (so a tick sits where its value is drawn).

The formulas (``x`` a value, ``lo, hi`` the range, clipped to it first):

- ``linear``: ``t = (x - lo) / (hi - lo)``
- ``log``: ``t = (log10 x - log10 lo) / (log10 hi - log10 lo)``; needs ``lo > 0``
- ``symlog``: ``f(x) = sign(x) log10(1 + |x| / linthresh)``, ``t = (f(x) - f(lo)) / (f(hi) - f(lo))``:
  linear within about ``linthresh`` of 0, logarithmic beyond, defined for every sign
- ``power``: ``t = ((x - lo) / (hi - lo)) ** gamma`` (matplotlib's PowerNorm): ``gamma < 1``
  spreads the low values, ``gamma > 1`` the high ones

NaN stays NaN (drawn as the mapping's NaN colour or left out). A log scale refuses an attribute
with values <= 0 unless the range is given (then they clip to its low end): a silent clip of
data the user did not know was there would be a silently wrong picture.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import DecalmapsError

__all__ = ["Norm", "NORM_KINDS", "format_value"]

NORM_KINDS = ("linear", "log", "symlog", "power")


class Norm:
    """A scale from data values to [0, 1].

    Parameters
    ----------
    kind : {"linear", "log", "symlog", "power"}
    linthresh : float
        Symlog only: the half-width of the linear region around 0 (> 0).
    gamma : float
        Power only: the exponent (> 0).

    Strings are accepted wherever a norm is: ``"log"``, ``"symlog:0.1"`` (linthresh 0.1),
    ``"power:0.5"`` (gamma 0.5); see :meth:`parse`.

    Examples
    --------
    >>> n = Norm.parse("log")
    >>> n.normalize([1.0, 10.0, 100.0], 1.0, 100.0).tolist()
    [0.0, 0.5, 1.0]
    >>> n.ticks(0.15, 10000.0)[1]
    ['1', '10', '100', '1k', '10k']
    """

    __slots__ = ("kind", "linthresh", "gamma")

    def __init__(self, kind: str = "linear", *, linthresh: float = 1.0, gamma: float = 1.0):
        if kind not in NORM_KINDS:
            raise DecalmapsError(f"norm must be one of {', '.join(NORM_KINDS)}, got {kind!r}")
        for name, v in (("linthresh", linthresh), ("gamma", gamma)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
                raise DecalmapsError(f"norm {name} must be a number, got {v!r}")
            if not (math.isfinite(v) and 1e-30 < v < 1e30):
                raise DecalmapsError(f"norm {name} must be a positive finite number, got {v!r}")
        self.kind, self.linthresh, self.gamma = kind, float(linthresh), float(gamma)

    @classmethod
    def parse(cls, value, field: str = "norm") -> "Norm":
        """A Norm from a Norm, None (linear) or a string ``KIND[:PARAM]``; errors name ``field``."""
        if isinstance(value, Norm):
            return value
        if value is None:
            return cls()
        if not isinstance(value, str):
            raise DecalmapsError(
                f"{field} must be one of {', '.join(NORM_KINDS)} (or 'symlog:T', 'power:G'), got {value!r}"
            )
        kind, _, param = value.strip().partition(":")
        if kind not in NORM_KINDS:
            raise DecalmapsError(
                f"{field} must be one of {', '.join(NORM_KINDS)} (or 'symlog:T', 'power:G'), got {value!r}"
            )
        if not param:
            return cls(kind)
        if kind not in ("symlog", "power"):
            raise DecalmapsError(f"{field}: {kind!r} takes no parameter, got {value!r}")
        try:
            p = float(param)
        except ValueError:
            raise DecalmapsError(f"{field}: the parameter of {kind!r} must be a number, got {param!r}") from None
        try:
            return cls(kind, **({"linthresh": p} if kind == "symlog" else {"gamma": p}))
        except DecalmapsError as e:
            raise DecalmapsError(f"{field}: {e}") from None

    def __repr__(self) -> str:
        return f"Norm({self.spec()!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Norm) and self.spec() == other.spec()

    def __hash__(self) -> int:
        return hash(self.spec())

    def spec(self) -> str:
        """The string form :meth:`parse` reads back (``"log"``, ``"symlog:0.1"``)."""
        if self.kind == "symlog" and self.linthresh != 1.0:
            return f"symlog:{self.linthresh:g}"
        if self.kind == "power" and self.gamma != 1.0:
            return f"power:{self.gamma:g}"
        return self.kind

    @property
    def is_linear(self) -> bool:
        """Whether the scale is linear: ``"linear"``, or ``"power"`` with gamma 1."""
        return self.kind == "linear" or (self.kind == "power" and self.gamma == 1.0)

    # -- ranges ------------------------------------------------------------------------------

    def data_range(self, values, clim, name: str) -> tuple[float, float]:
        """The value range of ``values`` under this scale: ``clim`` if given, else the finite
        extent (positive extent for log). Raises naming ``name`` when nothing can be drawn."""
        v = np.asarray(values, dtype=np.float64).ravel()
        finite = v[np.isfinite(v)]
        if clim is not None:
            lo, hi = float(clim[0]), float(clim[1])
            if self.kind == "log" and not lo > 0:
                raise DecalmapsError(f"{name}: a log scale needs a positive range, got clim ({lo:g}, {hi:g})")
            return lo, hi
        if finite.size == 0:
            raise DecalmapsError(f"attribute {name!r} has no finite values")
        if self.kind == "log":
            bad = int((finite <= 0).sum())
            if bad:
                raise DecalmapsError(
                    f"attribute {name!r} has {bad} of {finite.size} values <= 0, which a log scale "
                    f"cannot show: give a positive clim (values below it are drawn at its low end) "
                    f"or use norm='symlog'"
                )
        return float(finite.min()), float(finite.max())

    # -- the mapping -------------------------------------------------------------------------

    def _f(self, x: np.ndarray) -> np.ndarray:
        """The monotone warp whose linear interpolation is the scale (not for power)."""
        if self.kind == "log":
            return np.log10(x)
        if self.kind == "symlog":
            return np.sign(x) * np.log10(1.0 + np.abs(x) / self.linthresh)
        return x

    def _f_inv(self, y: np.ndarray) -> np.ndarray:
        if self.kind == "log":
            return 10.0**y
        if self.kind == "symlog":
            return np.sign(y) * self.linthresh * (10.0 ** np.abs(y) - 1.0)
        return y

    def normalize(self, values, lo: float, hi: float) -> np.ndarray:
        """Positions in [0, 1] of ``values`` (clipped to ``[lo, hi]``); NaN stays NaN.

        A degenerate range (``lo == hi``) maps every finite value to 0.5.
        """
        x = np.asarray(values, dtype=np.float64)
        lo, hi = float(lo), float(hi)
        if hi == lo:
            return np.where(np.isnan(x), np.nan, 0.5)
        with np.errstate(invalid="ignore", divide="ignore"):
            xc = np.clip(x, min(lo, hi), max(lo, hi))
            if self.kind == "power":
                t = np.clip((xc - lo) / (hi - lo), 0.0, 1.0) ** self.gamma
            else:
                flo, fhi = self._f(np.float64(lo)), self._f(np.float64(hi))
                t = (self._f(xc) - flo) / (fhi - flo)
        return np.where(np.isnan(x), np.nan, np.clip(t, 0.0, 1.0))

    def inverse(self, t, lo: float, hi: float) -> np.ndarray:
        """Values at positions ``t`` in [0, 1]: the inverse of :meth:`normalize` on the range."""
        t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
        lo, hi = float(lo), float(hi)
        if self.kind == "power":
            return lo + (hi - lo) * t ** (1.0 / self.gamma)
        flo, fhi = self._f(np.float64(lo)), self._f(np.float64(hi))
        return self._f_inv(flo + (fhi - flo) * t)

    # -- ticks -------------------------------------------------------------------------------

    def ticks(self, lo: float, hi: float, max_ticks: int = 6) -> tuple[np.ndarray, list[str]]:
        """Readable tick values inside ``[lo, hi]`` and their labels.

        Linear and power: steps of 1, 2 or 5 times a power of ten. Log: decades (1, 10, 100,
        1k), every other decade or sparser when there are many, with 2 and 5 in between when the
        range spans under two decades. Symlog: 0 and the decades of either sign beyond linthresh.
        """
        lo, hi = sorted((float(lo), float(hi)))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return np.array([]), []
        if hi == lo:
            return np.array([lo]), [format_value(lo)]
        if self.kind == "log" and lo > 0:
            vals = _log_ticks(lo, hi, max_ticks)
        elif self.kind == "symlog":
            vals = _symlog_ticks(lo, hi, self.linthresh, max_ticks)
        else:
            vals = _linear_ticks(lo, hi, max_ticks)
        if len(vals) < 2:  # a range inside one decade, say: fall back to even steps
            vals = _linear_ticks(lo, hi, max_ticks)
        return vals, _labels(vals)


def _nice_step(span: float, max_ticks: int) -> float:
    raw = span / max(max_ticks - 1, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * mag >= raw * (1 - 1e-9):
            return m * mag
    return 10.0 * mag  # pragma: no cover - the loop always returns


def _linear_ticks(lo: float, hi: float, max_ticks: int) -> np.ndarray:
    step = _nice_step(hi - lo, max_ticks)
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    vals = np.arange(k0, k1 + 1, dtype=np.float64) * step
    return np.where(np.abs(vals) < step * 1e-9, 0.0, vals)


def _log_ticks(lo: float, hi: float, max_ticks: int) -> np.ndarray:
    d0, d1 = math.ceil(math.log10(lo) - 1e-9), math.floor(math.log10(hi) + 1e-9)
    n = d1 - d0 + 1
    if n >= 2:
        every = max(1, math.ceil(n / max_ticks))
        return 10.0 ** np.arange(d0, d1 + 1, every, dtype=np.float64)
    vals = [m * 10.0**d for d in range(d0 - 1, d1 + 1) for m in (1, 2, 5)]
    return np.array([v for v in vals if lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9)])


def _symlog_ticks(lo: float, hi: float, linthresh: float, max_ticks: int) -> np.ndarray:
    d_min = math.ceil(math.log10(linthresh) - 1e-9)
    vals = [0.0] if lo <= 0 <= hi else []
    for sign, top in ((1.0, hi), (-1.0, -lo)):
        if top >= 10.0**d_min:
            vals += [sign * 10.0**d for d in range(d_min, math.floor(math.log10(top) + 1e-9) + 1)]
    vals = np.array(sorted(v for v in vals if lo <= v <= hi))
    if len(vals) > max_ticks:  # keep 0, thin the decades evenly
        keep = np.unique(np.round(np.linspace(0, len(vals) - 1, max_ticks)).astype(int))
        vals = vals[keep]
    return vals


_SUFFIXES = ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k"))


def _labels(vals: np.ndarray) -> list[str]:
    """Labels with as few digits as say each tick's value exactly (0.15 is never "0.2")."""
    for digits in range(1, 13):
        if all(v == 0 or abs(float(f"{v:.{digits}g}") - v) <= 1e-9 * abs(v) for v in vals):
            break
    return [format_value(v, digits) for v in vals]


def format_value(v: float, digits: int = 3) -> str:
    """A number as a reader writes it: ``1k``, ``2.5M``, ``0.15``, ``1e-05``, ``-3``.

    Thousands and above take k/M/G/T; magnitudes from 1e-3 up print as plain decimals with
    ``digits`` significant digits; smaller ones in exponent form.
    """
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    if v == 0:
        return "0"
    a = abs(v)
    for scale, suffix in _SUFFIXES:
        if a >= scale:
            return _positional(v / scale, digits) + suffix
    if a >= 1e-3:
        return _positional(v, digits)
    mantissa, exponent = f"{v:.{max(digits - 1, 0)}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def _positional(v: float, digits: int) -> str:
    """``v`` rounded to ``digits`` significant digits, never in exponent form."""
    return np.format_float_positional(v, precision=digits, unique=True, fractional=False, trim="-")
