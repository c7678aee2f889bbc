"""Synthetic corner-point grids with known faults, their Eclipse / GRDECL forms, and the
geometric checks of a closed skin (divergence theorem) shared by the grid tests."""

import numpy as np

from decalmaps.core.grid_skin import FACE_CORNERS


def faulted_corners(nx=6, ny=4, nz=3, *, dx=100.0, dy=80.0, dz=10.0, top=1000.0, fault_at=3, throw=(5.0, 5.0)):
    """Vertical pillars on a regular x-y lattice; the columns i >= fault_at slid down by a throw
    that varies linearly along the fault from throw[0] (y = 0) to throw[1] (y = ny dy)."""
    c = np.empty((nx, ny, nz, 8, 3))
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    for corner in range(8):
        a, b, t = corner & 1, (corner >> 1) & 1, corner >> 2
        y = (j + b) * dy
        h = np.where(i >= fault_at, throw[0] + (throw[1] - throw[0]) * y / (ny * dy), 0.0)
        c[..., corner, 0] = (i + a) * dx
        c[..., corner, 1] = y
        c[..., corner, 2] = top + (k + t) * dz + h
    return c


def random_columns(rng, nx=5, ny=4, nz=4, *, dx=50.0, dy=40.0):
    """Vertical pillars, every column with its own random layer depths at each of its four
    pillars: a fault on every pillar face."""
    c = np.empty((nx, ny, nz, 8, 3))
    levels = (
        1000 + np.cumsum(rng.uniform(1.0, 12.0, (nx, ny, 4, nz + 1)), axis=-1) + rng.uniform(-30, 30, (nx, ny, 4, 1))
    )
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    for corner in range(8):
        a, b, t = corner & 1, (corner >> 1) & 1, corner >> 2
        c[..., corner, 0] = (i + a) * dx
        c[..., corner, 1] = (j + b) * dy
        c[..., corner, 2] = levels[i, j, a + 2 * b, k + t]
    return c


def wall_area_analytic(length, throw, thickness, z_scale=1.0):
    """2 * integral of min(|h|, T) along a fault whose throw h is linear (exact: the integrand
    is piecewise linear, integrated at its kinks)."""
    h0, h1 = throw
    ys = [0.0, 1.0]
    for level in (0.0, thickness, -thickness):
        if (h0 - level) * (h1 - level) < 0:
            ys.append((level - h0) / (h1 - h0))
    ys = np.sort(ys)
    f = np.minimum(np.abs(h0 + (h1 - h0) * ys), thickness)
    return 2 * float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(ys))) * length * z_scale


def signed_volume(tris):
    """Volume enclosed by oriented triangles (divergence theorem; exact for a closed surface)."""
    t = np.asarray(tris, np.float64)
    t = t - t.reshape(-1, 3).mean(axis=0)
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6)


def area_vector(tris):
    """Sum of the area vectors: zero for a closed surface."""
    t = np.asarray(tris, np.float64)
    return 0.5 * np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]).sum(axis=0)


def total_area(tris):
    t = np.asarray(tris, np.float64)
    return float(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())


def cells_volume(corners, shown, z_scale=1.0):
    """The volume of the shown cells, each closed by its own six faces split as the skin splits
    them (so non-planar top and bottom faces count the same way)."""
    c = corners[shown].copy()
    c[..., 2] *= -z_scale
    tris = []
    for (axis, side), ids in FACE_CORNERS.items():
        q = c[:, list(ids)]
        out = c[:, list(FACE_CORNERS[(axis, 1)])].mean(axis=1) - c[:, list(FACE_CORNERS[(axis, 0)])].mean(axis=1)
        for t in (q[:, [0, 1, 2]], q[:, [0, 2, 3]]):
            n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
            inward = np.sum(n * out, axis=1) * (1 if side else -1) < 0
            t[inward] = t[inward][:, [0, 2, 1]]
            tris.append(t)
    return signed_volume(np.concatenate(tris))


def eclipse_arrays(corners):
    """COORD (pillar top and bottom points) and ZCORN of a grid with vertical pillars."""
    nx, ny, nz = corners.shape[:3]
    zcorn = np.empty((nz, 2, ny, 2, nx, 2))
    for corner in range(8):
        a, b, t = corner & 1, (corner >> 1) & 1, corner >> 2
        zcorn[:, t, :, b, :, a] = corners[..., corner, 2].transpose(2, 1, 0)
    z0, z1 = corners[..., 2].min(), corners[..., 2].max()
    coord = np.empty((ny + 1, nx + 1, 6))
    xs = np.append(corners[:, 0, 0, 0, 0], corners[-1, 0, 0, 1, 0])
    ys = np.append(corners[0, :, 0, 0, 1], corners[0, -1, 0, 2, 1])
    coord[..., 0], coord[..., 1] = xs[None, :], ys[:, None]
    coord[..., 3], coord[..., 4] = xs[None, :], ys[:, None]
    coord[..., 2], coord[..., 5] = z0, z1
    return coord.ravel(), zcorn.ravel()


def write_grdecl(path, corners, active, properties=()):
    """An ASCII GRDECL deck: SPECGRID, COORD, ZCORN, ACTNUM and properties in Eclipse order."""
    nx, ny, nz = corners.shape[:3]
    coord, zcorn = eclipse_arrays(corners)

    def block(name, values, fmt):
        rows = [" ".join(fmt % v for v in values[i : i + 6]) for i in range(0, len(values), 6)]
        return f"{name}\n" + "\n".join(rows) + "\n/\n\n"

    text = f"-- written by the decalmaps tests\nSPECGRID\n{nx} {ny} {nz} 1 F /\n\n"
    text += block("COORD", coord, "%.6f") + block("ZCORN", zcorn, "%.6f")
    text += block("ACTNUM", active.transpose(2, 1, 0).ravel().astype(int), "%d")
    for name, values in dict(properties).items():
        flat = np.asarray(values).transpose(2, 1, 0).ravel()
        text += block(name, flat, "%d" if flat.dtype.kind in "iu" else "%.6g")
    with open(path, "w") as fh:
        fh.write(text)
    return path


def ray_crossings(points, direction, tris):
    """How many triangles the ray from each point along ``direction`` crosses (Moller-Trumbore);
    odd means inside a closed surface."""
    T = np.asarray(tris, np.float64)
    e1, e2 = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    d = np.asarray(direction, np.float64)
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12 * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = np.asarray(points, np.float64)[:, None, :] - T[None, :, 0]  # (n, m, 3)
    u = np.einsum("nmj,mj->nm", s, p) * inv
    q = np.cross(s, e1[None])
    v = (q @ d) * inv
    t = np.einsum("nmj,mj->nm", q, e2) * inv
    return np.sum(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0), axis=1)


def inside_cells(points, corners, shown, dx, dy):
    """Whether each point (x, y, z = -depth) lies in a shown cell of a grid with vertical pillars
    on a dx x dy lattice, the top and bottom faces split as the skin splits them."""
    nx, ny, nz = shown.shape
    x, y, depth = points[:, 0], points[:, 1], -points[:, 2]
    i, j = np.floor(x / dx).astype(int), np.floor(y / dy).astype(int)
    ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
    i, j = np.clip(i, 0, nx - 1), np.clip(j, 0, ny - 1)
    u, v = x / dx - i, y / dy - j

    def level(z):  # z: (n, 4) at corners (0, 0), (1, 0), (0, 1), (1, 1); faces split along 0-3
        lower = z[:, 0] + u * (z[:, 1] - z[:, 0]) + v * (z[:, 3] - z[:, 1])
        upper = z[:, 0] + u * (z[:, 3] - z[:, 2]) + v * (z[:, 2] - z[:, 0])
        return np.where(u >= v, lower, upper)

    inside = np.zeros(len(points), bool)
    for k in range(nz):
        c = corners[i, j, k, :, 2]
        top, bot = level(c[:, :4]), level(c[:, 4:])
        inside |= ok & shown[i, j, k] & (depth > top) & (depth < bot)
    return inside


def ecl_write(path, items):
    """resfo wants keywords of exactly eight characters."""
    import resfo

    resfo.write(str(path), [(kw.ljust(8), arr) for kw, arr in items])


def write_init(path, dims, active, props, unit=2, date=(1, 1, 2000)):
    head = np.zeros(95, np.int32)
    head[2] = unit
    head[8:12] = (*dims, int(active.sum()))
    head[64:67] = date
    flat = active.transpose(2, 1, 0).ravel()
    items = [("INTEHEAD", head)]
    items += [(name, np.asarray(v).transpose(2, 1, 0).ravel()[flat]) for name, v in props.items()]
    ecl_write(path, items)


def restart_block(dims, active, swat, date, seqnum=None):
    head = np.zeros(95, np.int32)
    head[2] = 1
    head[8:12] = (*dims, int(active.sum()))
    head[64:67] = date
    flat = active.transpose(2, 1, 0).ravel()
    block = [] if seqnum is None else [("SEQNUM", np.array([seqnum], np.int32))]
    import resfo

    block += [("INTEHEAD", head), ("STARTSOL", resfo.MESS)]
    block += [("PRESSURE", np.full(flat.sum(), 200.0 + seqnum if seqnum else 200.0, np.float32))]
    block += [("SWAT", swat.transpose(2, 1, 0).ravel()[flat].astype(np.float32)), ("ENDSOL", resfo.MESS)]
    return block
