"""Readers for the geographic case study (paper Sec. 5.1): population, earthquakes, nuclear
plants and fires, from the files listed in docs/data.md (found through ``DECALMAPS_DATA``).

All positions are returned as latitude / longitude in degrees; :func:`globe` makes the Earth
surface (a fine icosphere of radius 1) with the population density on it.
"""

from __future__ import annotations

import csv

import numpy as np

from ..core.errors import DecalmapsError
from ..core.shapes import icosphere
from ..core.surface import Surface
from ..decals.placement import xyz_to_latlon

__all__ = ["read_ascii_grid", "globe", "earthquakes", "nuclear_plants", "fires"]


def _path(name):
    from .datasets import data_path

    return data_path(f"earth/{name}")


def read_ascii_grid(path) -> tuple[np.ndarray, dict]:
    """An ESRI ASCII grid: (values with NaN for NODATA, row 0 at the north), header."""
    header = {}
    with open(path) as fh:
        while True:
            pos = fh.tell()
            parts = fh.readline().split()
            if len(parts) != 2 or not parts[0][0].isalpha():
                fh.seek(pos)
                break
            header[parts[0].lower()] = float(parts[1])
        missing = {"ncols", "nrows", "xllcorner", "yllcorner", "cellsize"} - set(header)
        if missing:
            raise DecalmapsError(f"{path}: ESRI ASCII grid header lacks {sorted(missing)}")
        values = np.loadtxt(fh, dtype=np.float64, ndmin=2)  # a one-row grid stays 2-D
    shape = (int(header["nrows"]), int(header["ncols"]))
    if values.shape != shape:
        raise DecalmapsError(
            f"{path}: the header says {shape[0]} x {shape[1]} values, the file holds "
            f"{values.shape[0]} x {values.shape[1]}"
        )
    values[values == header.get("nodata_value", -9999)] = np.nan
    return values, header


def globe(*, subdivisions: int = 6) -> Surface:
    """The unit-radius Earth with ``population_density`` (people per km^2, NaN over sea) and
    ``log_density`` (log10 of 1 + density) per vertex, from GPWv4 2020 at 1 degree."""
    counts, h = read_ascii_grid(_path("gpw_v4_population_count_rev11_2020_1_deg.asc"))
    cell = h["cellsize"]
    lat_c = h["yllcorner"] + cell * (np.arange(counts.shape[0])[::-1] + 0.5)
    # km^2 of each cell: (111.32 km per degree)^2 cos(latitude)
    area = (111.32 * cell) ** 2 * np.cos(np.radians(lat_c))[:, None]
    density = counts / area
    g = icosphere(subdivisions=subdivisions)
    lat, lon = xyz_to_latlon(g.vertices)
    d = _bilinear(np.log10(1.0 + density), lat, lon, h)
    return g.with_data(point_data={"population_density": 10.0**d - 1.0, "log_density": d})


def _bilinear(grid, lat, lon, h):
    """Bilinear lookup in a north-up lat/lon grid at cell centres; NaN (sea) where the nearest
    cell is NaN, and NaN neighbours left out of the weights elsewhere (coasts stay sharp)."""
    cell, nrows, ncols = h["cellsize"], grid.shape[0], grid.shape[1]
    fy = (h["yllcorner"] + nrows * cell - lat) / cell - 0.5
    fx = (lon - h["xllcorner"]) / cell - 0.5
    y0, x0 = np.floor(fy).astype(int), np.floor(fx).astype(int)
    ty, tx = fy - y0, fx - x0
    total = np.zeros(lat.shape)
    weight = np.zeros(lat.shape)
    for dy, wy in ((0, 1 - ty), (1, ty)):
        for dx, wx in ((0, 1 - tx), (1, tx)):
            v = grid[np.clip(y0 + dy, 0, nrows - 1), (x0 + dx) % ncols]
            w = np.where(np.isnan(v), 0.0, wy * wx)
            total += w * np.nan_to_num(v)
            weight += w
    nearest = grid[np.clip(np.round(fy).astype(int), 0, nrows - 1), np.round(fx).astype(int) % ncols]
    return np.where(np.isnan(nearest) | (weight <= 0), np.nan, total / np.maximum(weight, 1e-12))


def _read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def earthquakes(*, min_magnitude: float = 5.5) -> dict:
    """USGS earthquakes M >= 5.5, 1965-2016: ``lat``, ``lon``, ``magnitude`` and ``year`` (a
    decimal year, e.g. 1965.5 for the start of July) arrays."""
    rows = _read_csv(_path("earthquakes-23k.csv"))
    lat = np.array([float(r["Latitude"]) for r in rows])
    lon = np.array([float(r["Longitude"]) for r in rows])
    mag = np.array([float(r["Magnitude"]) for r in rows])
    year = np.array([_decimal_year(r["Date"]) for r in rows])
    keep = mag >= min_magnitude
    return {"lat": lat[keep], "lon": lon[keep], "magnitude": mag[keep], "year": year[keep]}


def _decimal_year(date: str) -> float:
    """'MM/DD/YYYY' or an ISO time stamp ('YYYY-MM-DDT...') as a decimal year."""
    import datetime as dt

    if "T" in date:
        d = dt.date.fromisoformat(date[:10])
    else:
        m, day, y = (int(x) for x in date.split("/"))
        d = dt.date(y, m, day)
    start = dt.date(d.year, 1, 1)
    days = (dt.date(d.year + 1, 1, 1) - start).days
    return d.year + (d - start).days / days


def nuclear_plants(*, status=("Operational",)) -> dict:
    """Nuclear power plants (reactor units grouped by site, 0.05 degree), ``lat``, ``lon``,
    ``reactors`` and ``name``; only units whose status is in ``status``."""
    rows = [
        r
        for r in _read_csv(_path("nuclear_power_plants.csv"))
        if r["Status"] in status and r["Latitude"] and r["Longitude"]
    ]
    if not rows:
        raise DecalmapsError(f"no nuclear plants with status in {status}")
    lat = np.array([float(r["Latitude"]) for r in rows])
    lon = np.array([float(r["Longitude"]) for r in rows])
    key = np.round(lat / 0.05).astype(int) * 100000 + np.round(lon / 0.05).astype(int)
    sites, first, count = np.unique(key, return_index=True, return_counts=True)
    return {"lat": lat[first], "lon": lon[first], "reactors": count, "name": [rows[i]["Name"] for i in first]}


def fires(*, min_confidence: int = 0) -> dict:
    """MODIS active fires over 7 days: ``lat``, ``lon``, ``frp`` (fire radiative power, MW)."""
    rows = [r for r in _read_csv(_path("MODIS_C6_1_Global_7d.csv")) if int(r["confidence"]) >= min_confidence]
    return {
        "lat": np.array([float(r["latitude"]) for r in rows]),
        "lon": np.array([float(r["longitude"]) for r in rows]),
        "frp": np.array([float(r["frp"]) for r in rows]),
    }
