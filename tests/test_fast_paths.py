"""The fast paths against the careful ones they replaced (issue 28).

Each compiled or vectorised pass of loading and placement is checked against a plain
numpy / scipy statement of the same rule, written here from the definition: the surface
(triangles, orientation, normals, attributes) on fresh random triangle soups and on the real
meshes; the binary / ASCII PLY and binary STL readers against meshio on files meshio wrote;
sample elimination and dart throwing against brute force; interpolation at samples against
einsum. No timing: the speed is measured in benchmarks/loading.py.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import io
from decalmaps.decals import placement, poisson
from decalmaps.decals.decalset import at_samples


# ---------------------------------------------------------------------- the careful surface
def careful_orient(tris, n_vertices):
    """Consistent winding by the definition: faces joined by edges that exactly two faces share,
    breadth-first from the lowest face of each patch (scipy), majority winding kept."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order

    m = len(tris)
    a, b = tris, np.roll(tris, -1, axis=1)
    lo, hi = np.minimum(a, b).ravel(), np.maximum(a, b).ravel()
    forward = (a < b).ravel()
    face = np.repeat(np.arange(m), 3)
    key = lo * n_vertices + hi
    order = np.argsort(key, kind="stable")
    key, forward, face = key[order], forward[order], face[order]
    uniq, start, count = np.unique(key, return_index=True, return_counts=True)
    i = start[count == 2]
    f1, f2, same = face[i], face[i + 1], forward[i] == forward[i + 1]
    graph = coo_matrix((np.ones(len(i)), (f1, f2)), shape=(m, m)).tocsr()
    graph = graph + graph.T
    same_of = {}
    for x, y, s in zip(f1.tolist(), f2.tolist(), same.tolist()):
        same_of[(x, y)] = same_of[(y, x)] = s
    flip, seen = np.zeros(m, bool), np.zeros(m, bool)
    for root in range(m):
        if seen[root]:
            continue
        nodes, pred = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        seen[nodes] = True
        for node in nodes[1:]:
            flip[node] = flip[pred[node]] ^ same_of[(pred[node], node)]
        if flip[nodes].sum() * 2 > len(nodes):
            flip[nodes] = ~flip[nodes]
    out = tris.copy()
    out[flip] = out[flip][:, ::-1]
    return out, flip


def careful_surface(v, f):
    """(triangles, raw face normals, unit vertex normals, flipped) of a triangle soup, numpy only."""
    v = np.asarray(v, np.float64)
    f = np.asarray(f, np.int64)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    edge2 = np.max([np.sum((v[f[:, i]] - v[f[:, (i + 1) % 3]]) ** 2, axis=1) for i in range(3)], axis=0)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    keep = ~(repeated | ~(np.linalg.norm(fn, axis=1) > 1e-12 * edge2))
    f, fn = f[keep], fn[keep]
    f, flip = careful_orient(f, len(v))
    fn[flip] = -fn[flip]  # a flipped face's normal turns over (the surface keeps the computed one)
    flipped = int(flip.sum())
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    length = np.linalg.norm(vn, axis=1, keepdims=True)
    vn = np.where(length > 0, vn / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
    return f, fn, vn, flipped


def random_soup(rng):
    """Several components (bumpy grids of random size, a closed octahedron), a share of faces
    flipped, a fin on a shared edge (non-manifold), a duplicated face, a degenerate one and an
    unused vertex."""
    verts, faces = [], []

    def add(v, f):
        faces.append(np.asarray(f) + sum(len(x) for x in verts))
        verts.append(np.asarray(v, float))

    for _ in range(int(rng.integers(1, 4))):
        nx, ny = rng.integers(3, 12, size=2)
        x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
        v = np.column_stack([x.ravel(), y.ravel(), rng.normal(0, 0.3, x.size)]) + rng.normal(0, 20, 3)
        idx = np.arange(nx * ny).reshape(nx, ny)
        a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
        add(v, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])]))
    octa = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    add(
        octa * 3 + rng.normal(0, 20, 3),
        [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
    )
    v, f = np.concatenate(verts), np.concatenate(faces)
    flip = rng.random(len(f)) < rng.uniform(0.05, 0.5)
    f[flip] = f[flip][:, ::-1]
    apex = len(v)
    v = np.vstack([v, v[f[0, 0]] + [0.0, 0.0, 5.0], [1e3, 1e3, 1e3]])  # the fin's apex; an unused vertex
    f = np.vstack([f, [f[0, 0], f[0, 1], apex], f[1], [f[2, 0], f[2, 0], f[2, 1]]])
    return v, f[rng.permutation(len(f))]


def assert_same_surface(s, v, f):
    tris, fn, vn, _ = careful_surface(v, f)
    np.testing.assert_array_equal(s.faces, tris)
    np.testing.assert_array_equal(s._face_normals_raw, fn)
    np.testing.assert_allclose(s.normals, vn, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(s.vertices, np.asarray(v, np.float64))


def test_surface_equals_the_careful_pipeline_on_random_soups(seed):
    rng = np.random.default_rng(seed)
    for _ in range(5):
        v, f = random_soup(rng)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            s = dm.Surface(v, f, point_data={"t": rng.random(len(v))}, cell_data={"c": rng.random(len(f))})
        assert_same_surface(s, v, f)
        _, _, _, flipped = careful_surface(v, f)
        said = [str(w.message) for w in caught if "flipped" in str(w.message)]
        assert said == (
            [
                f"made the face orientation consistent: flipped {flipped} of {s.n_faces} triangles whose "
                "winding disagreed with their neighbours' (their normals pointed the other way)"
            ]
            if flipped
            else []
        )
        # cell data follow their (kept) faces
        keep = np.ones(len(f), bool)
        keep[np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))] = False
        np.testing.assert_array_equal(s.triangle_values("c"), np.float32(s["c"].values)[np.flatnonzero(keep)])


def test_trusted_winding_skips_only_the_repair(seed):
    rng = np.random.default_rng(seed)
    v, f = random_soup(rng)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = dm.Surface(v, f, trusted_winding=True)
        fixed = dm.Surface(v, f)
    keep = ~((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))
    np.testing.assert_array_equal(s.faces, f[keep])  # every winding as given
    # on a consistent mesh, trusting it changes nothing
    again = dm.Surface(fixed.vertices, fixed.faces, trusted_winding=True)
    np.testing.assert_array_equal(again.faces, fixed.faces)
    np.testing.assert_allclose(again.normals, fixed.normals, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "name", ["meshes/stanford-bunny.obj", "meshes/bunny-3k.obj", "meshes/bumpy.off", "meshes/aneurysm-artery.vtp"]
)
def test_surface_equals_the_careful_pipeline_on_real_meshes(need, name, seed):
    s = dm.read_mesh(need(name))
    rng = np.random.default_rng(seed)
    f = s.faces.copy()
    flip = rng.random(len(f)) < 0.2
    f[flip] = f[flip][:, ::-1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = dm.Surface(s.vertices, f)
    assert_same_surface(t, s.vertices, f)
    # the file's own surface is already consistent: rebuilding it flips nothing
    np.testing.assert_array_equal(dm.Surface(s.vertices, s.faces).faces, s.faces)


# ---------------------------------------------------------------------- readers
def _random_mesh(rng, quads=False):
    v, f = random_soup(rng)
    f = f[~((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))]
    if quads:
        f = np.column_stack([f, (f[:, 2] + 1) % len(v)])
    return v.astype(np.float32), f.astype(np.int32)


def _both(p, monkeypatch):
    """(surface by the fast path, surface by meshio alone): the fast one must take the file."""
    import meshio

    real = meshio.read
    monkeypatch.setattr(meshio, "read", lambda *a, **k: pytest.fail("the fast path left the file to meshio"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = dm.read_mesh(p)
        monkeypatch.setattr(meshio, "read", real)
        monkeypatch.setattr(io, "_read_fast", lambda p, suffix: None)
        slow = dm.read_mesh(p)
    monkeypatch.undo()
    return fast, slow


@pytest.mark.parametrize("binary", [True, False])
@pytest.mark.parametrize("quads", [False, True])
def test_ply_reader_equals_meshio(tmp_path, monkeypatch, seed, binary, quads):
    import meshio

    rng = np.random.default_rng(seed)
    v, f = _random_mesh(rng, quads)
    point_data = {"h": rng.random(len(v)), "w": rng.random(len(v)).astype(np.float32)}
    p = tmp_path / "m.ply"
    meshio.write(p, meshio.Mesh(v, [("quad" if quads else "triangle", f)], point_data=point_data), binary=binary)
    fast, slow = _both(p, monkeypatch)
    np.testing.assert_array_equal(fast.vertices, slow.vertices)
    np.testing.assert_array_equal(fast.faces, slow.faces)
    np.testing.assert_array_equal(fast.face_origin, slow.face_origin)
    np.testing.assert_array_equal(fast.normals, slow.normals)
    assert sorted(fast.attributes) == sorted(slow.attributes) == ["h", "w"]
    for k in ("h", "w"):
        np.testing.assert_array_equal(fast[k].values, slow[k].values)
    np.testing.assert_array_equal(fast.up, slow.up)


def test_stl_reader_equals_meshio(tmp_path, monkeypatch, seed):
    import meshio

    rng = np.random.default_rng(seed)
    v, f = _random_mesh(rng)
    v[rng.integers(0, len(v), 3)] *= -0.0  # a signed zero: merged with +0 as meshio merges it
    p = tmp_path / "m.stl"
    with np.errstate(invalid="ignore", divide="ignore"):  # meshio's normals of degenerate triangles
        meshio.write(p, meshio.Mesh(v, [("triangle", f)]), binary=True)
    fast, slow = _both(p, monkeypatch)
    np.testing.assert_array_equal(fast.vertices, slow.vertices)
    np.testing.assert_array_equal(fast.faces, slow.faces)
    np.testing.assert_array_equal(fast.normals, slow.normals)


def test_broken_files_get_meshio_s_message(tmp_path, monkeypatch, seed):
    """Whatever the fast path does not fully understand goes to meshio: a truncated binary PLY,
    a ragged face list, an unknown element, a short STL: the same one line as before."""
    import meshio

    rng = np.random.default_rng(seed)
    v, f = _random_mesh(rng)
    good = tmp_path / "good.ply"
    meshio.write(good, meshio.Mesh(v, [("triangle", f)]), binary=True)
    raw = good.read_bytes()
    cases = {
        "cut.ply": raw[: len(raw) - 7],
        "header.ply": raw.replace(b"element face", b"element edge"),
        "short.stl": b"\0" * 80 + np.uint32(5).tobytes() + b"\0" * 60,
        "nan.stl": b"\0" * 80 + np.uint32(1).tobytes() + np.full(12, np.nan, "<f4").tobytes() + b"\0\0",
    }
    for name, data in cases.items():
        p = tmp_path / name
        p.write_bytes(data)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with pytest.raises(dm.DecalmapsError) as fast:
                dm.read_mesh(p)
            with monkeypatch.context() as m:
                m.setattr(io, "_read_fast", lambda p, suffix: None)
                with pytest.raises(dm.DecalmapsError) as slow:
                    dm.read_mesh(p)
        assert str(fast.value) == str(slow.value), name


@pytest.mark.parametrize("binary", [True, False])
def test_a_ply_header_cut_before_end_header_is_one_error(tmp_path, seed, binary):
    """meshio's PLY reader waits for end_header forever at the end of such a file (the fuzz
    found it: 60 s a case, reported as a refusal); the header reader refuses it itself."""
    import meshio

    v, f = _random_mesh(np.random.default_rng(seed))
    good = tmp_path / "good.ply"
    meshio.write(good, meshio.Mesh(v, [("triangle", f)]), binary=binary)
    raw = good.read_bytes()
    end = raw.index(b"end_header")
    for cut in sorted({4, end // 2, end - 1, end, len(raw)}):
        p = tmp_path / f"cut{cut}.ply"
        p.write_bytes(raw[:cut] if cut < len(raw) else raw.replace(b"end_header", b"end_headr"))
        with pytest.raises(dm.DecalmapsError, match=r"cut\d+\.ply: the PLY header ends without 'end_header'"):
            dm.read_mesh(p)


# ---------------------------------------------------------------------- placement
def test_interpolation_at_samples_equals_einsum(seed):
    rng = np.random.default_rng(seed)
    values = rng.normal(size=(500, 3))
    faces = rng.integers(0, 500, (900, 3))
    tri = rng.integers(0, 900, 4000)
    bary = rng.dirichlet(np.ones(3), 4000)
    ref = np.einsum("nk,nkd->nd", bary, values[faces[tri]])
    np.testing.assert_array_equal(at_samples(values, faces, tri, bary), ref)
    np.testing.assert_array_equal(
        at_samples(values[:, 0].astype(np.float32), faces, tri, bary),
        np.einsum("nk,nk->n", bary, values[:, 0].astype(np.float32)[faces[tri]].astype(np.float64)),
    )


def test_uniform_and_decal_set_equal_the_direct_statement(seed):
    s = dm.core.shapes.icosphere(subdivisions=3)
    s = s.with_data(point_data={"V": s.vertices * 2, "t": s.vertices[:, 2]})
    n = 30_000  # above the size where the faces are searched in sorted order
    u = placement.uniform(s, n, seed=seed)
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(s.face_areas)
    faces = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), s.n_faces - 1)
    np.testing.assert_array_equal(u.faces, faces)
    np.testing.assert_array_equal(u.points, np.einsum("nk,nkd->nd", u.bary, s.vertices[s.faces[u.faces]]))
    ds = placement.decal_set(s, u)
    normal = np.einsum("nk,nkd->nd", u.bary, s.normals[s.faces[u.faces]])
    np.testing.assert_array_equal(ds.normal, normal / np.linalg.norm(normal, axis=1, keepdims=True))
    np.testing.assert_array_equal(
        ds.data["V"], np.einsum("nk,nkd->nd", u.bary, s["V"].values[s.faces[u.faces]].astype(float))
    )
    same = ds.sorted()
    np.testing.assert_array_equal(same.center, ds.center)
    shuffled = ds.take(np.arange(n))
    shuffled.order = rng.permutation(n).astype(float)
    np.testing.assert_array_equal(shuffled.sorted().center, ds.center[np.argsort(shuffled.order, kind="stable")])


def careful_elimination(points, n_keep, r_max, prefer=()):
    """Sample elimination by its definition: remove the candidate of largest weight until n_keep.
    Exact ties (two candidates whose only neighbour is each other) may go either way: among tied
    candidates one outside ``prefer`` goes first."""
    d = np.linalg.norm(points[:, None] - points[None], axis=-1)
    d_max = 2 * r_max
    term = np.where((d <= d_max) & (d > 0), (1 - d / d_max) ** 8, 0.0)
    alive = np.ones(len(points), bool)
    w = term.sum(axis=1)
    kept = np.isin(np.arange(len(points)), prefer)
    for _ in range(len(points) - n_keep):
        live = np.where(alive, w, -np.inf)
        tied = np.flatnonzero(live >= live.max() - 1e-12 * max(1.0, abs(live.max())))
        top = int(next((t for t in tied if not kept[t]), tied[0]))
        alive[top] = False
        w -= term[top]
    return np.flatnonzero(alive)


def test_elimination_and_dart_throwing_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    pts = rng.random((1200, 3)) * [1.0, 1.0, 0.05]
    r = poisson.r_max_2d(1.0, 300)
    fast = poisson.eliminate(pts, 300, r)
    np.testing.assert_array_equal(fast, careful_elimination(pts, 300, r, prefer=fast))
    radii = rng.uniform(0.02, 0.06, len(pts))
    for conflict in ("min", "mean"):
        kept = []
        for i in range(len(pts)):
            d = np.linalg.norm(pts[kept] - pts[i], axis=1) if kept else np.zeros(0)
            lim = np.minimum(radii[kept], radii[i]) if conflict == "min" else 0.5 * (radii[kept] + radii[i])
            if not np.any(d < lim):
                kept.append(i)
        np.testing.assert_array_equal(poisson.dart_throw(pts, radii, conflict=conflict), kept)


def test_poisson_spacing_and_count_on_a_real_mesh(need, seed):
    from scipy.spatial import cKDTree

    s = dm.read_mesh(need("meshes/stanford-bunny.obj"))
    p = placement.poisson(s, count=20_000, seed=seed, progress=False)
    assert len(p) == 20_000 and len(np.unique(p.points, axis=0)) == 20_000
    d, _ = cKDTree(p.points).query(p.points, k=2)
    # blue noise: the minimum spacing near the densest packing's, which uniform misses by far
    r = poisson.r_max_2d(s.area, 20_000)
    assert d[:, 1].min() > 0.5 * 2 * r
    u = placement.uniform(s, 20_000, seed=seed)
    assert cKDTree(u.points).query(u.points, k=2)[0][:, 1].min() < 0.1 * 2 * r


def _obj_text(rng, v, f):
    """An OBJ file of v, f in the ways files come: comments, normals and texture coordinates,
    i/j/k and i//k corners, negative (relative) indices, polygons, CRLF endings, extra tokens."""
    lines = ["# made by a test", "mtllib none.mtl", "o thing"]
    faces_at = {}
    for face in f:
        faces_at.setdefault(int(max(face)), []).append(face)
    for i, p in enumerate(v):
        extra = " 1.0" if rng.random() < 0.1 else ""
        lines.append(f"v {float(p[0])!r} {p[1]:.6g}\t{float(p[2])!r}{extra}")
        if rng.random() < 0.2:
            lines.append("vn 0 0 1")
        for face in faces_at.get(i, []):
            n_v = i + 1
            toks = []
            for c in face:
                idx = str(c + 1) if rng.random() < 0.7 else str(c - n_v)
                toks.append(idx + rng.choice(["", "/1", "//1", "/1/1"]))
            lines.append("f " + " ".join(toks))
    return ("\r\n" if rng.random() < 0.5 else "\n").join(lines) + "\n"


def test_obj_reader_equals_the_careful_one(tmp_path, seed):
    rng = np.random.default_rng(seed)
    v, f = random_soup(rng)
    f = f[~((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))]
    polys = [list(t) for t in f]
    for _ in range(5):  # a few pentagons and quads among the triangles: fanned as the careful reader fans
        a = int(rng.integers(len(polys)))
        polys[a] = polys[a] + [int(rng.integers(len(v)))] * int(rng.integers(1, 3))
    for case, faces in (("triangles", [list(t) for t in f]), ("polygons", polys)):
        p = tmp_path / f"{case}.obj"
        p.write_text(_obj_text(rng, v, faces), newline="")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fast = io._read_obj_fast(p)
            careful = io._read_obj_careful(p)
        assert fast is not None, case
        np.testing.assert_array_equal(fast.vertices, careful.vertices)
        np.testing.assert_array_equal(fast.faces, careful.faces)
        np.testing.assert_array_equal(fast.face_origin, careful.face_origin)
        np.testing.assert_array_equal(fast.normals, careful.normals)


@pytest.mark.parametrize(
    "text",
    [
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 2 3\n",
        "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2a 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        "v 0 0 0\nv 1_0 0 0\nv 0 1 0\nf 1 2 3\n",
        "# nothing\n",
    ],
)
def test_obj_lines_the_fast_reader_leaves_to_the_careful_one(tmp_path, monkeypatch, text):
    """A line the scan cannot judge goes to the careful reader: the same surface or the same one
    line naming the line, as before."""
    p = tmp_path / "a.obj"
    p.write_text(text)
    results = []
    for fast in (True, False):
        with monkeypatch.context() as m:
            if not fast:
                m.setattr(io, "_read_obj_fast", lambda p: None)
            try:
                results.append(dm.read_mesh(p).faces.tolist())
            except dm.DecalmapsError as exc:
                results.append(str(exc))
    assert results[0] == results[1]
