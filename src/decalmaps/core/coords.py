"""The data's own coordinates: what a picked world point is in the file it came from.

A surface is drawn in *world* coordinates, which need not be the file's: a reservoir grid's skin
is drawn z up with its depths exaggerated (``z = -depth * z_scale``), and a later step may scale
or move the world again (an automatic vertical exaggeration of flat data). Each such step is an
affine map, so instead of undoing them one by one where a point is reported, the surface carries
one recorded affine map *world -> data* (:class:`DataCoords`), composed as the world is
transformed (:meth:`DataCoords.after`). Picking, the viewer and the exported page apply it; they
never need to know which transforms were made.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import DecalmapsError

__all__ = ["DataCoords"]


def _identity():
    return np.eye(4)


@dataclass(frozen=True)
class DataCoords:
    """An affine map from world coordinates to the data's own, with the axes' names and unit.

    Parameters
    ----------
    matrix : (4, 4) array_like
        ``data = matrix @ (x, y, z, 1)`` for a world point (x, y, z); the last row is (0, 0, 0, 1).
    axes : three str
        What the data's coordinates are called (``("x", "y", "z")`` for a mesh, ``("East",
        "North", "depth")`` for a reservoir grid, depth positive down).
    units : str
        The length unit of the data's coordinates ("metres", "feet"), "" where the file says none.

    Examples
    --------
    >>> c = DataCoords.grid(z_scale=5.0, units="metres")
    >>> c.to_data([[100.0, 200.0, -50.0]]).tolist()
    [[100.0, 200.0, 10.0]]
    >>> c.after(np.diag([1.0, 1.0, 2.0, 1.0])).to_data([[100.0, 200.0, -100.0]]).tolist()
    [[100.0, 200.0, 10.0]]
    """

    matrix: np.ndarray = field(default_factory=_identity)
    axes: tuple = ("x", "y", "z")
    units: str = ""

    def __post_init__(self):
        m = np.array(self.matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.isfinite(m).all() or not np.allclose(m[3], [0, 0, 0, 1]):
            raise DecalmapsError(f"DataCoords.matrix must be a finite (4, 4) affine matrix, got {self.matrix!r}")
        if abs(np.linalg.det(m[:3, :3])) < 1e-300:
            raise DecalmapsError("DataCoords.matrix is singular: world points would not map back")
        m.flags.writeable = False
        object.__setattr__(self, "matrix", m)
        if len(tuple(self.axes)) != 3:
            raise DecalmapsError(f"DataCoords.axes must name three axes, got {self.axes!r}")
        object.__setattr__(self, "axes", tuple(str(a) for a in self.axes))
        object.__setattr__(self, "units", str(self.units))

    @classmethod
    def grid(cls, *, z_scale: float = 1.0, units: str = "") -> "DataCoords":
        """A reservoir grid's skin, drawn z up with depths times ``z_scale``: East, North, depth."""
        return cls(np.diag([1.0, 1.0, -1.0 / float(z_scale), 1.0]), ("East", "North", "depth"), units)

    @property
    def is_identity(self) -> bool:
        return bool(np.array_equal(self.matrix, np.eye(4)))

    def to_data(self, points) -> np.ndarray:
        """(n, 3) world points as (n, 3) data coordinates (a (3,) point as (3,))."""
        p = np.asarray(points, dtype=np.float64)
        return p @ self.matrix[:3, :3].T + self.matrix[:3, 3]

    def to_world(self, points) -> np.ndarray:
        """The inverse of :meth:`to_data`."""
        p = np.asarray(points, dtype=np.float64)
        return (p - self.matrix[:3, 3]) @ np.linalg.inv(self.matrix[:3, :3]).T

    def after(self, transform) -> "DataCoords":
        """The map of a world moved again by ``transform`` ((4, 4) affine, new world = transform @
        old world): the data coordinates of a new world point are those of the old one it came
        from."""
        t = np.asarray(transform, dtype=np.float64)
        if t.shape != (4, 4):
            raise DecalmapsError(f"transform must be a (4, 4) affine matrix, got shape {t.shape}")
        return DataCoords(self.matrix @ np.linalg.inv(t), self.axes, self.units)
