"""Multiscale decals: the nested hierarchy, the per-level aggregates against numpy on fresh
random data, the level weights (numpy) against the GPU's vertex stage, and the layer's checks."""

import numpy as np
import pytest
from scipy.spatial.distance import cdist

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import multiscale as ms
from decalmaps.decals.decalset import DecalSet


@pytest.fixture(scope="module")
def sphere():
    return shapes.icosphere(subdivisions=3)


def _sphere_points(rng, m):
    p = rng.normal(size=(m, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def test_levels_nest_and_each_is_poisson(sphere, seed):
    h = ms.hierarchy(sphere, coarsest=10, finest=2000, seed=seed % 1000, progress=False)
    assert h.n_levels == 1 + int(np.ceil(np.log(2000 / 10) / np.log(4)))
    assert np.all(np.diff(h.sizes) > 0) and h.sizes[-1] == len(h.samples)
    for size, r in zip(h.sizes, h.radius):
        d = cdist(h.samples.points[:size], h.samples.points[:size])
        np.fill_diagonal(d, np.inf)
        assert d.min() >= r * (1 - 1e-9), "a level is not a Poisson-disk set of its radius"
    grow = h.sizes[1:] / h.sizes[:-1]
    assert np.all((grow > 2.5) & (grow < 6.5)), grow  # about 4x centres per level
    step = h.spacing[:-1] / h.spacing[1:]
    assert np.all((step > 1.6) & (step < 2.5)), step  # about 2x spacing per level
    assert np.array_equal(h.level_of()[h.sizes - 1], np.arange(h.n_levels))


def test_assignment_is_the_nearest_centre(sphere, seed):
    rng = np.random.default_rng(seed)
    h = ms.hierarchy(sphere, coarsest=8, finest=300, seed=seed % 1000, progress=False)
    pts = _sphere_points(rng, 3000)
    for level, idx in enumerate(ms.assign(h, pts, progress=False)):
        d = cdist(pts, h.samples.points[: h.sizes[level]])
        assert np.array_equal(d[np.arange(len(pts)), idx], d.min(axis=1))


def test_aggregates_equal_numpy(seed):
    rng = np.random.default_rng(seed)
    n, m = 40, 5000
    members = rng.integers(0, n - 3, m)  # the last centres have no member
    v = rng.normal(size=m)
    v[rng.random(m) < 0.05] = np.nan  # undefined values are left out
    codes = rng.choice([0, 2, 7, -1], size=m, p=[0.5, 0.2, 0.2, 0.1])
    mean, lo, hi = (ms.aggregate(members, n, v, how) for how in ("mean", "min", "max"))
    count = ms.aggregate(members, n, v, "count")
    mode = ms.aggregate(members, n, codes, "mode", categorical=True)
    for j in range(n):
        mine = v[members == j]
        ok = mine[~np.isnan(mine)]
        assert count[j] == len(mine)
        if len(ok) == 0:
            assert np.isnan(mean[j]) and np.isnan(lo[j]) and np.isnan(hi[j])
            continue
        assert mean[j] == pytest.approx(np.mean(ok), rel=1e-12, abs=1e-15)
        assert lo[j] == np.min(ok) and hi[j] == np.max(ok)
        c = codes[members == j]
        c = c[c != -1]
        if len(c) == 0:
            assert mode[j] == -1
        else:
            vals, k = np.unique(c, return_counts=True)
            assert mode[j] == vals[np.argmax(k)]


def test_layer_records_carry_the_aggregate_of_their_members(sphere, seed):
    rng = np.random.default_rng(seed)
    pts = _sphere_points(rng, 4000)
    t = rng.normal(size=len(pts))
    kind = rng.integers(0, 4, len(pts))
    layer = dm.MultiscaleDecalLayer(
        "disc",
        points=pts,
        data={"t": t, "kind": kind},
        aggregate={"t": "max", "kind": "mode"},
        tint="t",
        coarsest=6,
        finest=400,
        seed=seed % 1000,
    )
    desc = layer.describe(sphere)
    ds = desc.decals
    h = layer.levels(sphere)[0]
    assert np.array_equal(np.bincount(desc.level), h.sizes)
    assert np.all(np.diff(desc.level) >= 0), "records are drawn coarse first"
    for level in range(h.n_levels):
        rows = np.flatnonzero(desc.level == level)
        nearest = cdist(pts, ds.center[rows]).argmin(axis=1)  # brute-force membership
        for k in rng.choice(len(rows), size=min(8, len(rows)), replace=False):
            mine = nearest == k
            assert ds.data["count"][rows[k]] == mine.sum()
            if mine.any():
                assert ds.data["t"][rows[k]] == t[mine].max()
                vals, c = np.unique(kind[mine], return_counts=True)
                assert ds.data["kind"][rows[k]] == vals[np.argmax(c)]
            else:
                assert ds.opacity[rows[k]] == 0  # a decal of no data point shows nothing
    # radius: size times the level's spacing; the tint follows the maximum
    assert np.allclose(ds.radius, 0.5 * desc.spacing[desc.level])
    hot = np.nanargmax(ds.data["t"])
    assert np.allclose(ds.tint[hot, :3], dm.colors.colormap_lut("viridis")[-1][:3], atol=0.02)
    assert pts.flags.writeable and np.array_equal(pts, pts.copy())


def test_level_weights_cross_fade(seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-3, 3, 500)  # log2 of level 1's projected spacing over the target
    target = 20.0
    spacing = target * 2.0 ** (x[:, None] + np.array([1.0, 0.0, -1.0]))  # levels 0, 1, 2
    w = np.stack([ms.level_weights(np.full(len(x), k), spacing[:, k], 3, target) for k in range(3)], axis=1)
    assert np.allclose(w.sum(axis=1), 1.0), "neighbouring levels' weights sum to one"
    assert np.all((w >= 0) & (w <= 1))
    shown = np.argmax(w, axis=1)
    ratio = spacing[np.arange(len(x)), shown] / target
    # the dominant level is within a factor sqrt(2) of the target, but where even the coarsest
    # is denser (shown 0) or even the finest sparser (shown 2)
    assert np.all((ratio >= 2**-0.5 - 1e-9) | (shown == 0)) and np.all((ratio <= 2**0.5 + 1e-9) | (shown == 2))
    assert np.any(ratio < 0.5) and np.any(ratio > 2)  # the test reaches both ends


def test_layer_checks():
    with pytest.raises(dm.DecalmapsError, match="centers.*set by the levels"):
        dm.MultiscaleDecalLayer("disc", centers="uniform")
    with pytest.raises(dm.DecalmapsError, match="target"):
        dm.MultiscaleDecalLayer("disc", target=0.5)
    with pytest.raises(dm.DecalmapsError, match="data needs points"):
        dm.MultiscaleDecalLayer("disc", data={"a": np.zeros(3)})
    with pytest.raises(dm.DecalmapsError, match=r"data\['a'\] has 3 values for 2 points"):
        dm.MultiscaleDecalLayer("disc", points=np.zeros((2, 3)), data={"a": np.zeros(3)})
    with pytest.raises(dm.DecalmapsError, match="aggregate"):
        dm.MultiscaleDecalLayer("disc", aggregate="median")
    with pytest.raises(dm.DecalmapsError, match="mode is for categorical"):
        ms.aggregate(np.zeros(3, int), 1, np.zeros(3), "mode")


def test_legend_says_what_a_decal_stands_for(sphere, seed):
    rng = np.random.default_rng(seed)
    pts = _sphere_points(rng, 3000)
    layer = dm.MultiscaleDecalLayer("disc", points=pts, data={"mag": rng.random(3000)}, tint="mag",
                                    aggregate="max", coarsest=6, finest=300, members="events")  # fmt: skip
    scene = dm.Scene(sphere, layers=[layer])
    from decalmaps.app.legend import legend_items

    notes = [i.text for i in legend_items(scene) if type(i).__name__ == "Note"]
    level = int(round(layer.level_at(sphere, scene.camera)))
    members = layer.describe(sphere).members[level]
    assert any(n.startswith(f"each decal: max mag of ~{members:,.0f} events (level {level + 1} of") for n in notes)
    titles = [getattr(i, "title", "") for i in legend_items(scene)]
    assert "mag (decal colour)" in titles  # the data's attribute has its colour bar


def test_level_view_composites_to_the_weights(seed):
    """A record under its finer twin, drawn at alpha, then the twin at w_next over it: the same
    centre shows w of the coarse colour and w_next of the fine one, with no dip in coverage."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-2.5, 2.5, 400)
    target = 24.0
    px = target * 2.0 ** (x[:, None] + np.array([1.0, 0.0, -1.0]))  # levels 0, 1, 2 of one centre
    w = np.stack([ms.level_weights(np.full(len(x), k), px[:, k], 3, target) for k in range(3)], axis=1)
    alpha = np.stack(
        [ms.level_view(np.full(len(x), k), px[:, k], px[:, k + 1] if k < 2 else 0 * x, 3, target)[0] for k in range(3)],
        axis=1,
    )
    colour = np.zeros(len(x))  # level k's colour is k; composite "over", coarse first
    cover = np.zeros(len(x))
    for k in range(3):
        colour = k * alpha[:, k] + colour * (1 - alpha[:, k])
        cover = alpha[:, k] + cover * (1 - alpha[:, k])
    assert np.allclose(cover, 1.0)
    assert np.allclose(colour, w @ np.arange(3.0))


def test_gpu_matches_the_numpy_twin(ctx, seed, monkeypatch):
    """The vertex stage's alphas and radii against the numpy twin: the multiscale pass and a
    plain decal layer of the same records (opacity x alpha, radius of the frame) give the same
    pixels; with small culling chunks, so the CPU's culling drops chunks and must keep every
    one the frame shows."""
    from decalmaps.render import multiscale_pass

    monkeypatch.setattr(multiscale_pass, "CHUNK", 16)
    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=4)
    pts = _sphere_points(rng, 3000)
    layer = dm.MultiscaleDecalLayer("disc", points=pts, data={"t": pts[:, 2]}, tint="t", target=18,
                                    coarsest=8, finest=600, seed=seed % 1000)  # fmt: skip
    cam = dm.Camera(position=(0.0, -2.6, 1.0), target=(0.0, 0.0, 0.1), up=(0, 0, 1))
    scene = dm.Scene(surf, layers=[layer], camera=cam)
    # the target half-way between levels 2 and 3 where the view looks: most records shown fade
    focal = 96 / np.tan(np.radians(cam.fov) / 2)
    layer.target = float(np.sqrt(layer.describe(surf).spacing[2:4].prod()) * focal / 2.0)
    r = dm.Renderer(width=192, height=192, context=ctx, edge_aa=False)
    got = r.render(scene).astype(int)
    _, res = r.layer_resources(layer, surf)
    assert 0 < res.drawn < 0.8 * res.n, "culling drops chunks the view does not show"
    alpha, radius, _ = layer.frame(scene, height=192)
    assert np.sum((alpha > 0.2) & (alpha < 0.8)) > 40, "the view shows a cross-fade"
    d = layer.describe(surf).decals
    keep = np.flatnonzero(alpha > 0)
    ds = d.take(keep)
    ds = DecalSet(**{**ds.__dict__, "order": np.arange(len(keep), dtype=float)})
    plain = dm.DecalLayer("disc", centers=ds, radius=radius[keep], tint=ds.tint, opacity=ds.opacity * alpha[keep],
                          method="raster")  # fmt: skip
    want = r.render(dm.Scene(surf, layers=[plain], camera=cam)).astype(int)
    diff = np.abs(got - want).max(axis=2)
    assert np.mean(diff > 3) < 0.002 and diff.max() <= 40, (np.mean(diff > 3), diff.max())
    assert np.abs(got - r.render(dm.Scene(surf, camera=cam)).astype(int)).max() > 50  # decals are drawn


def test_culling_keeps_every_record_the_view_shows(sphere, seed, monkeypatch):
    """The CPU's chunk culling is conservative: a record of alpha > 0 whose centre lies in the
    frame is in a drawn run, from random cameras near and far (small chunks: tight ranges)."""
    from decalmaps.render import multiscale_pass as mp

    monkeypatch.setattr(mp, "CHUNK", 8)

    rng = np.random.default_rng(seed)
    pts = _sphere_points(rng, 5000)
    layer = dm.MultiscaleDecalLayer("disc", points=pts, data={"t": pts[:, 0]}, tint="t", target=20,
                                    coarsest=8, finest=3000, seed=seed % 1000)  # fmt: skip
    desc = layer.describe(sphere)
    chunks = mp._chunks(desc.level, desc.decals.center, desc.decals.radius * desc.step)
    scene = dm.Scene(sphere, layers=[layer])
    culled = 0
    for _ in range(12):
        d = _sphere_points(rng, 1)[0]
        cam = dm.Camera(position=d * rng.uniform(1.05, 4.0), target=_sphere_points(rng, 1)[0] * 0.3, up=(0, 0, 1))
        near, far = cam.near_far(sphere.center, sphere.radius)
        runs = mp.visible_runs(chunks, desc.spacing, cam.view_matrix(), 1 / np.tan(np.radians(cam.fov) / 2), 200,
                               near, 20.0, desc.step, len(desc.spacing), 1.0)  # fmt: skip
        drawn = np.zeros(len(desc.level), bool)
        for first, n in runs:
            drawn[first : first + n] = True
        alpha, _, _ = layer.frame(scene, cam, height=200)
        clip = (
            np.c_[desc.decals.center, np.ones(len(alpha))]
            @ (cam.projection_matrix(1.0, near, far) @ cam.view_matrix()).T
        )
        ndc = clip[:, :2] / clip[:, 3:]
        shown = (alpha > 0) & (clip[:, 3] > 0) & (np.abs(ndc) <= 1).all(axis=1)
        assert drawn[shown].all(), f"{int((shown & ~drawn).sum())} shown records culled"
        culled += int((~drawn).sum())
    assert culled > 0, "the culling drops something"


def test_a_colour_tint_with_points_is_a_colour():
    """With its own points, a multiscale layer takes "white" (the default) or "red" as the decal
    layer does: a colour, not a missing attribute."""
    import decalmaps as dm

    surf = dm.shapes.icosphere()
    rng = np.random.default_rng(3)
    pts = surf.vertices[rng.integers(0, surf.n_vertices, 300)]
    for tint in ("white", "red"):
        layer = dm.MultiscaleDecalLayer("disc", points=pts, target=16.0, tint=tint)
        img = dm.Scene(surf, layers=[layer]).render(width=32, height=32)
        assert img[..., 3].any()
    with pytest.raises(dm.DecalmapsError, match="'nope' is neither in data nor an attribute"):
        dm.Scene(surf, layers=[dm.MultiscaleDecalLayer("disc", points=pts, tint="nope")]).render(width=32, height=32)


def test_picking_reports_the_records_the_frame_shows(ctx, seed):
    """A pick names a record the frame drew (alpha > 0 at the frame's camera) that covers the
    point at its drawn radius; where the frame shows a decal clearly, one is picked, and none is
    only where no drawn record covers the point well inside its disc. Unweighted, the coarse levels' records (hidden in a close view)
    would be picked under most pixels."""
    from decalmaps.render import picking

    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=4)
    pts = _sphere_points(rng, 3000)
    layer = dm.MultiscaleDecalLayer("disc", points=pts, tint="black", target=24, coarsest=8, finest=600,
                                    seed=seed % 1000)  # fmt: skip
    cam = dm.Camera(position=(0.0, -2.2, 0.8), target=(0.0, 0.0, 0.1), up=(0, 0, 1))
    scene = dm.Scene(surf, layers=[layer], camera=cam, background="white")
    r = dm.Renderer(width=160, height=128, context=ctx, edge_aa=False)
    bare = r.render(dm.Scene(surf, camera=cam, background="white")).astype(int)
    img = r.render(scene).astype(int)
    alpha, radius, _ = layer.frame(scene, r.last_camera, height=128)
    assert np.sum(alpha == 0) > 0.2 * len(alpha), "the view hides some records"
    desc = layer.describe(surf)
    centres = desc.decals.center
    darker = (bare - img)[..., :3].max(-1)
    hits = misses = hidden = 0
    for y, x in rng.integers((0, 0), (128, 160), size=(150, 2)):
        got = r.pick(scene, x, y)
        if got is None:
            continue
        picked = [d for d in got["decals"] if d["layer"] == 0]
        dist = np.linalg.norm(centres - got["point"], axis=1)
        if picked:
            k = picked[0]["decal"]
            assert alpha[k] > 0, f"record {k} of alpha 0 picked at ({x}, {y})"
            assert np.linalg.norm(got["point"] - centres[k]) <= radius[k] * (1 + 1e-9)
            hits += 1
        else:  # no drawn record covers the point well inside its disc (its rim may blur out)
            inside = (dist < 0.8 * radius) & (alpha * desc.decals.opacity > 0.05)  # (no member: hidden)
            if desc.max_angle is not None:  # the sphere mask's normal test (param.sphere_mask)
                n_p = got["point"] / np.linalg.norm(got["point"])
                inside &= desc.decals.normal @ n_p > np.cos(np.radians(desc.max_angle)) + 0.02
            assert not inside.any(), f"nothing picked at ({x}, {y}), inside record {np.flatnonzero(inside)}"
            misses += 1
        rim = ((dist > 0.8 * radius) & (dist < 1.15 * radius) & (alpha > 0)).any()  # filtered in the frame
        if darker[y, x] > 60 and not rim:
            assert picked, f"the frame shows a decal at ({x}, {y}), none picked"
        # the test's power: unweighted, a hidden record would be named here
        tri, bary = got["triangle"], got["bary"]
        blind = picking._covering(layer, desc, desc.decals.radius, None, surf, got["point"], tri, bary)
        hidden += blind is not None and alpha[blind[0]] == 0
    assert hits > 10 and misses > 10 and hidden > 10, (hits, misses, hidden)


def test_picking_uses_the_camera_the_frame_was_drawn_from(ctx):
    """The picker's camera is the frame's: a default camera as refitted to the frame's aspect,
    and unchanged when the scene's camera moves after the frame (a wheel's zoom before a click)."""
    surf = shapes.icosphere(subdivisions=2)
    scene = dm.Scene(surf, layers=[dm.MultiscaleDecalLayer("disc", coarsest=4, finest=40, seed=1)])
    r = dm.Renderer(width=96, height=48, context=ctx, edge_aa=False)
    r.render(scene)
    fitted = scene.camera.for_aspect(2.0)
    assert np.allclose(r.last_camera.position, fitted.position) and r.last_camera.fov == fitted.fov
    drawn = r.last_camera.position.copy()
    scene.camera.zoom(4.0)
    assert np.allclose(r.last_camera.position, drawn)


def test_the_command_line_draws_a_multiscale_layer(ctx, tmp_path, capsys):
    """``--decals IMAGES --multiscale`` makes the decal layer a multiscale one over the surface's
    own attributes, with the decal layer's mappings and its own options; the decal layer's
    placement and size options, its own options without ``--multiscale`` and ``--multiscale``
    with a spec file are refused, each naming the option."""
    import meshio

    from decalmaps.app import cli
    from decalmaps.scene.builder import build_scene

    s = shapes.icosphere(subdivisions=3)
    mesh = tmp_path / "ball.obj"
    meshio.write(str(mesh), meshio.Mesh(s.vertices, [("triangle", s.faces)]))
    argv = ["render", str(mesh), "--point-data", "h=z", "--decals", "disc", "--tint", "h", "--multiscale",
            "--level-target", "20", "--coarsest", "8", "--finest", "200", "--members", "cells"]  # fmt: skip
    args = cli.parse_args([*argv, "-o", str(tmp_path / "ms.png")])
    spec, root, _ = cli.resolve_spec(args)
    scene = build_scene(spec, root)
    (layer,) = scene.layers
    assert isinstance(layer, dm.MultiscaleDecalLayer) and layer.tint == "h"
    assert (layer.target, layer.coarsest, layer.finest, layer.members) == (20.0, 8, 200, "cells")
    out = tmp_path / "ms.png"
    assert cli.main([*argv, "--width", "160", "--height", "128", "-o", str(out)]) == 0
    bare = tmp_path / "bare.png"
    assert cli.main(["render", str(mesh), "--width", "160", "--height", "128", "-o", str(bare)]) == 0
    from gpu_helpers import image_array

    assert (np.abs(image_array(out).astype(int) - image_array(bare)).max(-1) > 40).sum() > 100  # decals drawn
    capsys.readouterr()
    spec_file = tmp_path / "s.toml"
    spec_file.write_text(f'[surface]\nfile = "{mesh.name}"\n', encoding="utf-8")
    for extra, message in (
        (["--n-decals", "50"], "--n-decals does not apply with --multiscale"),
        (["--radius", "0.1"], "--radius does not apply with --multiscale"),
    ):
        assert cli.main([*argv, *extra, "-o", str(out)]) == 1
        assert message in capsys.readouterr().err
    assert cli.main(["render", str(mesh), "--decals", "disc", "--coarsest", "8", "-o", str(out)]) == 1
    assert "--coarsest needs --multiscale" in capsys.readouterr().err
    assert cli.main(["render", str(mesh), "--multiscale", "-o", str(out)]) == 1
    assert "--multiscale needs --decals" in capsys.readouterr().err
    assert cli.main(["render", str(spec_file), "--decals", "disc", "--multiscale", "-o", str(out)]) == 1
    assert "--multiscale cannot be combined with a spec file" in capsys.readouterr().err
