"""Supersampling (``ssaa``) and the default edge anti-aliasing: smoother silhouettes measured
against a 4x4-supersampled frame, nothing changed away from geometric edges, point sizes and
picking in output pixels, and the option reachable from API, spec and CLI."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps import shapes
from decalmaps.render import Renderer


def _scene(seed, points=False):
    rng = np.random.default_rng(seed)
    surf, _ = shapes.bumpy_sphere(subdivisions=4, seed=seed % 1000)
    surf = surf.with_data(point_data={"h": surf.vertices[:, 2]})
    layers = [dm.ColormapLayer("h"), dm.DecalLayer("arrow", n_decals=60, seed=seed)]
    if points:
        layers.append(dm.PointLayer(surf.vertices[rng.choice(surf.n_vertices, 30)] * 1.02, size=9, color="black"))
    cam = dm.Camera.fit(surf, azimuth=rng.uniform(0, 360), elevation=rng.uniform(-40, 40), aspect=1.25)
    return dm.Scene(surf, layers=layers, camera=cam, background="white")


def _silhouette(ctx, scene, w, h):
    r = Renderer(width=w, height=h, ssaa=4, edge_aa=False, context=ctx)
    ref = r.render(scene).astype(float)
    coverage = (r.read_gbuffer()["face"] >= 0).reshape(h, 4, w, 4).mean(axis=(1, 3))
    return ref, (coverage > 0) & (coverage < 1), coverage == 1


def test_edge_aa_and_ssaa_bring_silhouettes_closer_to_the_supersampled_frame(ctx, seed):
    w, h = 160, 128
    scene = _scene(seed)
    ref, edge, inside = _silhouette(ctx, scene, w, h)
    err = {}
    for name, kw in (("off", dict(edge_aa=False)), ("edge_aa", {}), ("ssaa", dict(ssaa=2, edge_aa=False))):
        img = Renderer(width=w, height=h, context=ctx, **kw).render(scene).astype(float)
        assert img.shape == (h, w, 4)
        err[name] = np.abs(img - ref)[edge][:, :3].mean()
    assert edge.sum() > 100
    assert err["edge_aa"] < 0.7 * err["off"], err
    assert err["ssaa"] < 0.6 * err["off"], err


def test_edge_aa_leaves_pixels_away_from_geometric_edges_alone(ctx, seed):
    """No pixel changes unless it lies on a geometric edge with contrast (the numpy reference's:
    the silhouette, and inside it the depth jumps and creases where the bumpy sphere hides
    itself; the old form of this test took every pixel two away from the background for
    interior, and failed on views where the sphere hides part of itself)."""
    r = Renderer(width=160, height=128, context=ctx)
    scene = _scene(seed)
    on = r.render(scene)
    r.edge_aa = False
    off = r.render(scene)
    t = r.targets.textures
    face = r._read(t["face"], 16, np.uint32, 4)[..., 0]
    position = r._read(t["position"], 16, np.float32, 4)[..., :3].astype(np.float64)
    normal = r._read(t["normal"], 16, np.float32, 4)[..., :3].astype(np.float64)
    _, edge, close = _edge_mask_reference(off, face, position, normal, np.array(r.camera_value["eye"]))
    changed = (on != off).any(-1)
    assert changed.sum() > 20
    stray = changed & ~edge & ~close
    assert not stray.any(), f"{stray.sum()} pixels off every geometric edge changed"


def test_ssaa_keeps_point_sizes_and_picking_in_output_pixels(ctx, seed):
    scene = _scene(seed, points=True)
    bare = _scene(seed)
    area, picks = {}, {}
    rng = np.random.default_rng(seed)
    xy = None
    for s in (1, 2):
        r = Renderer(width=160, height=128, ssaa=s, edge_aa=False, context=ctx)
        dots = np.abs(r.render(scene).astype(int) - r.render(bare).astype(int)).max(-1) > 40
        area[s] = dots.sum()
        r.render(scene)
        if xy is None:  # pixels whose 3x3 neighbourhood is all surface: away from silhouettes
            on = r.read_gbuffer()["face"] >= 0
            inner = on[1:-1, 1:-1].copy()
            for dy in (0, 1, 2):
                for dx in (0, 1, 2):
                    inner &= on[dy : dy + on.shape[0] - 2, dx : dx + on.shape[1] - 2]
            ys, xs = np.nonzero(inner)
            pick = rng.choice(len(ys), size=40, replace=False)
            xy = np.column_stack([xs[pick] + 1, ys[pick] + 1])
        picks[s] = [r.pick(scene, x + 0.5, y + 0.5) for x, y in xy]
    assert area[1] > 50 and abs(area[2] / area[1] - 1) < 0.25, area
    # the same surface point, up to the quarter pixel between the centre and its nearest
    # subsample (longer where the surface is seen obliquely); a pick at the wrong scale would be
    # tens of pixels off
    pixel = 2 * np.linalg.norm(scene.camera.position) * np.tan(np.radians(scene.camera.fov) / 2) / 128
    gap = np.array([np.linalg.norm(a["point"] - b["point"]) for a, b in zip(picks[1], picks[2])])
    assert np.median(gap) < 0.5 * pixel and np.mean(gap < 3 * pixel) >= 0.95, gap / pixel


def test_ssaa_from_api_spec_and_cli(ctx, tmp_path):
    with pytest.raises(dm.DecalmapsError, match="ssaa"):
        Renderer(width=8, height=8, ssaa=8, context=ctx)
    with pytest.raises(dm.DecalmapsError, match="ssaa"):
        Renderer(width=8, height=8, ssaa=True, context=ctx)
    from decalmaps.scene.spec import parse_spec

    assert parse_spec({"surface": {"shape": "icosphere"}, "render": {"ssaa": 3}}).render.ssaa == 3
    with pytest.raises(dm.DecalmapsError, match="ssaa"):
        parse_spec({"surface": {"shape": "icosphere"}, "render": {"ssaa": 9}}, source="test")
    from decalmaps.app.cli import main

    out = tmp_path / "demo.png"
    assert main(["demo", "-o", str(out), "--width", "96", "--height", "80", "--ssaa", "2"]) in (0, None)
    from decalmaps.app.demo import demo_scene

    want = Renderer(width=96, height=80, ssaa=2, context=ctx).render(demo_scene())
    from gpu_helpers import image_array

    assert np.abs(image_array(out).astype(int) - want.astype(int)).max() <= 1


def _edge_mask_reference(lit, face, position, normal, eye):
    """The pixels the edge AA's first pass marks (contrast of at least 1/32 in luma to one of the
    4 neighbours) and those it smooths (wgsl/edge_common.wgsl: with that, a geometric edge to one
    of them: surface against background, or two triangles with a depth jump over 2% or normals
    over 45 degrees apart); and the pixels whose decision lies too close to a threshold to hold
    in float32."""
    luma = lit[..., :3].astype(np.float64) / 255 @ np.array([0.299, 0.587, 0.114])
    h, w = luma.shape

    def shifted(a, dy, dx):  # the neighbour at (dy, dx), clamped at the border as the shader does
        ys = np.clip(np.arange(h) + dy, 0, h - 1)
        xs = np.clip(np.arange(w) + dx, 0, w - 1)
        return a[ys][:, xs]

    offsets = ((0, 1), (0, -1), (1, 0), (-1, 0))
    cross = np.stack([luma] + [shifted(luma, dy, dx) for dy, dx in offsets])
    spread = cross.max(0) - cross.min(0)
    dist = np.linalg.norm(position - eye, axis=-1)
    edge = np.zeros((h, w), bool)
    close = np.abs(spread - 1 / 32) < 1e-4
    for dy, dx in offsets:
        fq, dq, nq = shifted(face, dy, dx), shifted(dist, dy, dx), shifted(normal, dy, dx)
        both = (face != 0) & (fq != 0) & (fq != face)
        jump = np.abs(dq - dist) / np.maximum(dist, 1e-30)
        turn = (normal * nq).sum(-1)
        edge |= ((face == 0) != (fq == 0)) | (both & ((jump > 0.02) | (turn < 0.7)))
        close |= both & ((np.abs(jump - 0.02) < 1e-5) | (np.abs(turn - 0.7) < 1e-5))
    return spread >= 1 / 32, (spread >= 1 / 32) & edge, close


def _folded(seed):
    """Flat panels folded like a fan at random angles (15 to 60 degrees: on both sides of the
    crease threshold), each with its own vertices so that its normal is flat, seen from above."""
    rng = np.random.default_rng(seed)
    folds = np.radians(rng.uniform(15, 60, 8)) * (-1) ** np.arange(8)  # panel k+1 turns by folds[k]
    angles = np.concatenate([[0.0], np.cumsum(folds)]) - folds.mean()
    pts = np.concatenate([[[0.0, 0.0]], np.cumsum(np.c_[np.cos(angles), np.sin(angles)], axis=0)])
    verts, faces = [], []
    for k in range(9):
        (x0, z0), (x1, z1) = pts[k], pts[k + 1]
        b = len(verts)
        verts += [[x0, -2, z0], [x1, -2, z1], [x1, 2, z1], [x0, 2, z0]]
        faces += [[b, b + 1, b + 2], [b, b + 2, b + 3]]
    surf = dm.Surface(np.array(verts), np.array(faces))
    cam = dm.Camera.fit(surf, azimuth=rng.uniform(-30, 30), elevation=rng.uniform(40, 70), aspect=1.2)
    return dm.Scene(surf, layers=[dm.DecalLayer("disc", n_decals=20, seed=seed)], camera=cam, background="white")


@pytest.mark.parametrize("kind", ["bumpy sphere", "folded panels"])
def test_the_edge_mask_is_the_reference_at_every_pixel(ctx, seed, kind):
    """The two mask passes leave the depth mask (aa_mask) at 0.5 exactly where the numpy
    reference puts an edge pixel, 0 where only the contrast holds and 1 elsewhere; the last pass
    changes no pixel outside the mask."""
    from decalmaps.render import gpu

    w, h = 192, 160
    r = Renderer(width=w, height=h, context=ctx)
    scene = _scene(seed, points=True) if kind == "bumpy sphere" else _folded(seed)
    on = r.render(scene)
    t = r.targets.textures
    face = r._read(t["face"], 16, np.uint32, 4)[..., 0]
    position = r._read(t["position"], 16, np.float32, 4)[..., :3].astype(np.float64)
    normal = r._read(t["normal"], 16, np.float32, 4)[..., :3].astype(np.float64)
    raw = gpu.read_texture(r.device, t["aa_mask"], w, h, 2)
    depth = np.frombuffer(raw, np.uint16).reshape(h, w) / 65535.0
    mask = np.round(depth * 2) / 2  # depth16unorm holds 0.5 as 32768 / 65535
    assert np.abs(depth - mask).max() < 1e-4
    r.edge_aa = False
    off = r.render(scene)  # the output before the blend
    contrast, expected, close = _edge_mask_reference(off, face, position, normal, np.array(r.camera_value["eye"]))
    assert expected.sum() > 50 and (~expected & (mask == 0)).sum() > 50  # both stages tested
    wrong = ((mask == 0.5) != expected) & ~close
    wrong |= ((mask < 1) != contrast) & ~close  # the first pass: contrast alone
    assert wrong.sum() == 0, f"{wrong.sum()} pixels, e.g. {np.argwhere(wrong)[:5].tolist()}"
    assert close.sum() < 0.01 * expected.size
    changed = (on != off).any(-1)
    assert changed.sum() > 0 and not (changed & (mask != 0.5)).any()


def test_edge_aa_reads_this_frame_only(ctx):
    """The blend reads up to 13 pixels beyond the surface's screen rectangle (its search along an
    edge): a square turned slightly off the pixel grid and seen face-on, whose box hugs its
    silhouette, is smoothed the same after a different frame as on a fresh renderer and as over
    the whole frame (the page's rectangle)."""
    a = np.radians(1.5)
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    v = v @ np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]).T + [0.013, 0.021, 0]
    surf = dm.Surface(v, np.array([[0, 1, 2], [0, 2, 3]]))
    far = dm.Camera(position=(0.0, 0.0, 6.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0))
    near = dm.Camera(position=(0.2, 0.1, 1.2), target=(0.2, 0.1, 0.0), up=(0.0, 1.0, 0.0))
    scene = dm.Scene(surf, camera=far, background="white", surface_color="black", lighting=False)
    fresh = Renderer(width=160, height=128, context=ctx).render(scene)
    used = Renderer(width=160, height=128, context=ctx)
    used.render(dm.Scene(surf, camera=near, background="white", surface_color="red", lighting=False))
    whole = Renderer(width=160, height=128, context=ctx)
    whole.portable = True  # the exported page's plan: edge AA over the whole frame
    assert np.array_equal(used.render(scene), fresh)
    assert np.array_equal(whole.render(scene), fresh)
    off = Renderer(width=160, height=128, context=ctx, edge_aa=False).render(scene)
    assert (fresh != off).any(-1).sum() > 50  # the silhouette is smoothed
