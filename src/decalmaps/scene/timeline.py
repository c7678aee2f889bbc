"""Time in a scene: attributes given per step, and events shown in a sliding window.

* :class:`Timeline` holds attributes with a leading step axis (``(T, n)`` or ``(T, n, 3)``, per
  vertex or per face) over one surface; ``Scene.at_step(k)`` is the scene on step k's surface
  (the same geometry, so decals placed by strategy land in the same places every step).
* Events: a decal or point layer given ``times=`` (one per decal or point, in any unit) and
  ``window=`` shows each event from its time until ``window`` later, fading linearly to zero, at
  the layer's per-frame ``time``. Decals keep their places and sizes; only their opacity moves,
  so nothing pops from frame to frame.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError

__all__ = ["Timeline", "event_fade"]


def event_fade(times, time: float | None, window: float) -> np.ndarray:
    """Opacity factor of each event at ``time``: 1 at its time, falling linearly to 0 at
    ``time + window``; 0 before the event. All ones when ``time`` is None (no clock set).

    Examples
    --------
    >>> event_fade([0.0, 1.0, 2.0, 5.0], 2.0, 4.0).tolist()
    [0.5, 0.75, 1.0, 0.0]
    """
    t = np.asarray(times, dtype=np.float64)
    if time is None:
        return np.ones(len(t))
    age = float(time) - t
    return np.where((age >= 0) & (age <= window), 1.0 - age / window, 0.0)


class Timeline:
    """Per-step attributes of one surface.

    Parameters
    ----------
    surface : Surface
    point_data, cell_data : mapping of name to (T, n) or (T, n, 3) arrays
    labels : sequence of str, optional
        A label per step (a date, a report step), shown by the viewer and movies.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> s = shapes.icosphere(subdivisions=1)
    >>> tl = Timeline(s, point_data={"t": np.arange(3)[:, None] * np.ones(s.n_vertices)})
    >>> tl.n_steps, float(tl.surface_at(2)["t"].values[0])
    (3, 2.0)
    """

    def __init__(self, surface, *, point_data=None, cell_data=None, labels=None):
        self.surface = surface
        self._point = {k: np.asarray(v) for k, v in (point_data or {}).items()}
        self._cell = {k: np.asarray(v) for k, v in (cell_data or {}).items()}
        steps = {a.shape[0] for a in (*self._point.values(), *self._cell.values()) if a.ndim >= 2}
        if not steps or any(a.ndim < 2 for a in (*self._point.values(), *self._cell.values())):
            raise DecalmapsError("a Timeline needs arrays with a leading step axis, (T, n) or (T, n, 3)")
        if len(steps) != 1:
            raise DecalmapsError(f"every per-step array must have the same number of steps, got {sorted(steps)}")
        self.n_steps = steps.pop()
        self.labels = [str(x) for x in labels] if labels is not None else [str(k) for k in range(self.n_steps)]
        if len(self.labels) != self.n_steps:
            raise DecalmapsError(f"{len(self.labels)} labels for {self.n_steps} steps")
        self._surfaces = {}
        self.surface_at(0)  # checks the shapes against the surface now

    def surface_at(self, step: int):
        """The surface with every per-step attribute at ``step`` (cached)."""
        k = int(step)
        if not 0 <= k < self.n_steps:
            raise DecalmapsError(f"step {step} outside 0..{self.n_steps - 1}")
        if k not in self._surfaces:
            surf = self.surface.with_data(
                point_data={n: a[k] for n, a in self._point.items()} or None,
                cell_data={n: a[k] for n, a in self._cell.items()} or None,
            )
            # a step's values keep the unit the surface gives the attribute (a restart's PRESSURE)
            base = self.surface.attributes
            units = {n: base[n].unit for n in (*self._point, *self._cell) if n in base and base[n].unit}
            self._surfaces[k] = surf.with_units(units) if units else surf
        return self._surfaces[k]
