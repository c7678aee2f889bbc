"""Views, silhouette framing, automatic vertical exaggeration and readable default decals.

The gallery renders boxes whose six sides carry six categories (tab10 colours, unlit, no edge
anti-aliasing, so every surface pixel names its side) through the spec builder with the
defaults, at several aspect ratios, and checks by numbers that the box is centred, fills the
limiting side within the margin, and shows the side the convention says it should.
"""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core.colors import palette
from decalmaps.decals import placement
from decalmaps.scene.builder import build_scene
from decalmaps.scene.camera import VIEWS, auto_z_scale, view_angles
from decalmaps.scene.spec import parse_spec

#: sides of a box, in the order of their category codes
SIDES = ("+x", "-x", "+y", "-y", "+z", "-z")
OPPOSITE = {"+x": "-x", "-x": "+x", "+y": "-y", "-y": "+y", "+z": "-z", "-z": "+z"}


def box(size, center=(0.0, 0.0, 0.0)):
    """(vertices, triangles wound outwards, side code per triangle) of an axis-aligned box."""
    size, center = np.asarray(size, float), np.asarray(center, float)
    verts, tris, side = [], [], []
    for axis in range(3):
        for sign, code in ((1.0, 2 * axis), (-1.0, 2 * axis + 1)):
            a, b = [i for i in range(3) if i != axis]
            corners = []
            for u, v in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[a], p[b] = sign, u, v
                corners.append(center + 0.5 * size * p)
            k = len(verts)
            verts += corners
            quad = [[k, k + 1, k + 2], [k, k + 2, k + 3]]
            n = np.cross(corners[1] - corners[0], corners[2] - corners[0])
            if n[axis] * sign < 0:
                quad = [[t[0], t[2], t[1]] for t in quad]
            tris += quad
            side += [code, code]
    return np.array(verts), np.array(tris), np.array(side, np.int64)


def write_box(tmp_path, name, size, center=(0.0, 0.0, 0.0)):
    """The box as a mesh file (OBJ: y up; VTK: z up) and its side codes as a .npy file."""
    import meshio

    v, f, side = box(size, center)
    path = tmp_path / name
    if name.endswith(".obj"):
        lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
        path.write_text("\n".join(lines) + "\n")
    else:
        meshio.write(path, meshio.Mesh(v, [("triangle", f)]))
    np.save(tmp_path / "side.npy", side)
    return path


def spec(path, width, height, **camera):
    data = {
        "surface": {"file": str(path), "cell_data": {"side": str(path.parent / "side.npy")}},
        "layers": [{"type": "colormap", "scalars": "side", "categorical": True}],
        "camera": camera,
        "render": {"width": width, "height": height, "lighting": False, "background": "white"},
    }
    return build_scene(parse_spec(data), path.parent)


def sides_seen(img):
    """Per pixel, the side code its colour shows (-1: background)."""
    rgb = img[..., :3].astype(float)
    colours = np.round(palette("tab10", 6)[:, :3] * 255)
    d = np.linalg.norm(rgb[:, :, None, :] - colours[None, None], axis=-1)
    code = d.argmin(axis=-1)
    return np.where(d.min(axis=-1) < 3, code, -1)


def check_framed(img, margin=0.05):
    """The surface's pixel box is centred and fills the limiting side within the margin."""
    h, w = img.shape[:2]
    fg = np.abs(img[..., :3].astype(int) - 255).max(axis=-1) > 0
    rows, cols = np.nonzero(fg)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    assert abs((r0 + r1) / 2 - h / 2) <= 1.5 and abs((c0 + c1) / 2 - w / 2) <= 1.5, (r0, r1, c0, c1, w, h)
    fill = max((r1 - r0) / h, (c1 - c0) / w)
    assert abs(fill - (1 - 2 * margin)) <= 2.0 / min(w, h), (fill, w, h)
    assert (r1 - r0) <= (1 - 2 * margin) * h + 2 and (c1 - c0) <= (1 - 2 * margin) * w + 2


# ---------------------------------------------------------------------------------------- CPU


def project(cam, pts, aspect):
    m = cam.projection_matrix(aspect, 0.01, 100.0) @ cam.view_matrix()
    h = np.c_[pts, np.ones(len(pts))] @ m.T
    return h[:, :2] / h[:, 3:], h[:, 3]


@pytest.mark.parametrize("aspect", [2.0, 0.5, 1.0, 1.6])
def test_fit_centres_the_projected_box_and_fills_the_limiting_side(seed, aspect):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(399, 3)) * rng.uniform(0.2, 3.0, 3) + rng.uniform(-50, 50, 3)
    surf = dm.Surface(pts, np.arange(len(pts)).reshape(-1, 3))
    margin = float(rng.uniform(0.0, 0.3))
    view = str(rng.choice(list(VIEWS)))
    cam = dm.Camera.fit(surf, view=view, aspect=aspect, margin=margin, fov=float(rng.uniform(15, 60)))
    ndc, depth = project(cam, surf.vertices, aspect)
    lo, hi = ndc.min(axis=0), ndc.max(axis=0)
    np.testing.assert_allclose((lo + hi) / 2, 0.0, atol=1e-6)
    assert max(hi - lo) / 2 == pytest.approx(1 - 2 * margin, abs=1e-6)
    # the direction is the view's, whatever the shift
    az, el = cam.angles()
    want_az, want_el = view_angles(view)
    assert el == pytest.approx(want_el, abs=1e-6)
    if abs(want_el) < 89:
        assert (az - want_az + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-6)
    near, far = cam.near_far(surf.center, surf.radius)
    assert near <= depth.min() and depth.max() <= far


def test_fit_of_a_big_mesh_uses_a_subsample_and_still_frames_it(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, size=(120_000, 3)) * [3.0, 1.0, 0.5]
    surf = dm.Surface(pts, np.arange(30).reshape(-1, 3))
    cam = dm.Camera.fit(surf, aspect=1.25)
    ndc, _ = project(cam, surf.vertices, 1.25)
    assert np.abs(ndc).max() <= 0.9 + 1e-3  # the extreme vertices are in the sample
    assert np.abs(ndc).max(axis=0).max() == pytest.approx(0.9, abs=2e-3)


@pytest.mark.parametrize(
    "up, sides",
    [
        ((0, 1, 0), {"front": (0, 0, 1), "back": (0, 0, -1), "right": (1, 0, 0), "left": (-1, 0, 0)}),
        ((0, 0, 1), {"front": (0, -1, 0), "back": (0, 1, 0), "right": (1, 0, 0), "left": (-1, 0, 0)}),
    ],
)
def test_named_views_look_from_the_conventional_sides(up, sides):
    v, f, _ = box((1.0, 2.0, 3.0), (5.0, -2.0, 1.0))
    surf = dm.Surface(v, f, up=up)
    for view, side in {**sides, "top": up, "bottom": tuple(-np.array(up))}.items():
        cam = dm.Camera.fit(surf, view=view)
        d = (cam.position - cam.target) / cam.distance
        assert d @ np.asarray(side, float) > 0.9999, (view, d)
    # offsets from a view; absolute angles without one (the older meaning)
    right = dm.Camera.fit(surf, view="front", azimuth=90.0)
    assert np.allclose((right.position - right.target) / right.distance, sides["right"], atol=1e-9)
    assert dm.Camera.fit(surf, azimuth=10.0, elevation=40.0).angles() == pytest.approx((10.0, 40.0))
    iso = dm.Camera.fit(surf)
    d = (iso.position - iso.target) / iso.distance
    assert d @ np.asarray(sides["front"], float) > 0.8 and d @ np.asarray(sides["right"], float) > 0.4
    assert d @ np.asarray(up, float) == pytest.approx(np.sin(np.radians(20)))
    with pytest.raises(dm.DecalmapsError, match="view must be one of"):
        dm.Camera.fit(surf, view="side")
    with pytest.raises(dm.DecalmapsError, match="margin"):
        dm.Camera.fit(surf, margin=0.6)


def test_a_default_camera_is_refitted_for_the_image_aspect():
    v, f, _ = box((1.0, 1.0, 4.0))
    surf = dm.Surface(v, f)
    cam = dm.Camera.fit(surf, aspect=1.25)
    wide = cam.for_aspect(3.0)
    ndc, _ = project(wide, surf.vertices, 3.0)
    assert np.abs(ndc).max(axis=0).max() == pytest.approx(0.9, abs=1e-6)
    assert cam.for_aspect(1.25) is cam
    cam.orbit(10, 0)  # a moved camera is the user's: kept as it is
    assert cam.for_aspect(3.0) is cam


def test_automatic_vertical_exaggeration_of_flat_data():
    lo = np.array([0.0, 0.0, -2050.0])
    for thick, want in ((100.0, 10.0), (40.0, 20.0), (300.0, 5.0), (900.0, 1.0)):
        z = auto_z_scale((lo, lo + [8000, 6000, thick]), (0, 0, 1))
        assert z == want
        if z != 1:
            ratio = thick * z / 8000
            assert 1 / 13 <= ratio <= 1 / 5
    assert auto_z_scale((lo, lo + [8000, 6000, 0.0]), (0, 0, 1)) == 1.0  # a plane: nothing to stretch
    assert auto_z_scale((lo, lo + [8000, 60, 6000]), (0, 1, 0)) == 20.0  # along y for a y-up file
    assert auto_z_scale((lo, lo + [8000, 6000, 10]), (0.6, 0, 0.8)) == 1.0  # an oblique up: left alone


def test_builder_exaggerates_flat_meshes_and_records_the_factor(tmp_path):
    path = write_box(tmp_path, "slab.vtk", (10.0, 8.0, 0.2), (100.0, 200.0, -5.0))
    scene = spec(path, 200, 200)
    assert scene.z_scale == 5.0
    lo, hi = scene.surface.bounds
    np.testing.assert_allclose(hi - lo, [10.0, 8.0, 1.0])
    np.testing.assert_allclose((lo + hi)[2] / 2 / scene.z_scale, -5.0)  # data z = drawn z / z_scale
    # picks report the file's coordinates: the recorded map undoes the exaggeration
    data_lo, data_hi = scene.surface.data_coords.to_data(np.array([lo, hi]))
    np.testing.assert_allclose(data_hi - data_lo, [10.0, 8.0, 0.2], atol=1e-9)
    np.testing.assert_allclose((data_lo + data_hi) / 2, [100.0, 200.0, -5.0], atol=1e-9)
    top = scene.surface.face_normals[np.load(tmp_path / "side.npy")[scene.surface.face_origin] == 4]
    np.testing.assert_allclose(top, [[0, 0, 1]] * len(top), atol=1e-12)
    data = parse_spec({"surface": {"file": str(path), "z_scale": 1}})
    assert build_scene(data, tmp_path).z_scale == 1.0
    from decalmaps.app.legend import legend_notes

    assert legend_notes(scene) == ["vertical exaggeration \u00d75"]


def test_command_line_views_margin_and_z_scale(tmp_path):
    from decalmaps.app.cli import _build_parser, spec_from_args

    argv = ["render", "m.obj", "--view", "top", "--elevation", "-5", "--margin", "0.1", "--z-scale", "3", "-o", "a.png"]
    data = spec_from_args(_build_parser().parse_args(argv))
    assert data["camera"]["view"] == "top" and data["camera"]["margin"] == 0.1
    assert data["camera"]["elevation"] == -5 and data["camera"]["azimuth"] is None
    assert data["surface"]["z_scale"] == 3
    assert parse_spec(data).camera.view == "top"


def test_automatic_radius_stays_readable_and_default_placement_is_blue_noise(monkeypatch):
    surf = dm.Surface(*box((4.0, 2.0, 1.0))[:2])
    floor = placement.readable_radius(surf)
    layer = dm.DecalLayer("disc")
    assert layer.centers == "auto"
    assert layer.base_radius(surf, 10**6) == pytest.approx(floor)
    assert layer.base_radius(surf, 1000) == pytest.approx(placement.auto_radius(surf.area, 1000))
    # a dozen pixels across at the fitted default view of the default 1280 x 1024 image
    cam = dm.Camera.fit(surf, aspect=1280 / 1024)
    view = cam.view_matrix()
    ends = np.array([cam.target - floor * view[0, :3], cam.target + floor * view[0, :3]])
    ndc, _ = project(cam, ends, 1280 / 1024)
    assert (ndc[1, 0] - ndc[0, 0]) / 2 * 1280 >= 12.0
    # auto: Poisson by count (exactly poisson's samples), uniform above the threshold
    auto = placement.place(surf, "auto", count=300, seed=3)
    np.testing.assert_array_equal(auto.points, placement.poisson(surf, count=300, seed=3).points)
    uni = placement.place(surf, "uniform", count=300, seed=3)
    gap = lambda s: np.sort(np.linalg.norm(s.points[:, None] - s.points[None], axis=-1), axis=1)[:, 1].min()  # noqa: E731
    assert gap(auto) > 5 * gap(uni)
    monkeypatch.setattr(placement, "POISSON_AUTO_MAX", 100)
    np.testing.assert_array_equal(placement.place(surf, "auto", count=300, seed=3).points, uni.points)


# ---------------------------------------------------------------------------------------- GPU

ASPECTS = [(256, 128), (128, 256), (200, 200)]


@pytest.fixture(scope="module")
def renderers(ctx):
    return {wh: dm.Renderer(width=wh[0], height=wh[1], context=ctx, edge_aa=False) for wh in ASPECTS}


@pytest.mark.parametrize(
    "name, size, front, flat",
    [
        ("figure.obj", (1.0, 2.0, 0.6), "+z", False),  # y up, faces +z
        ("tower.vtk", (1.0, 0.8, 2.0), "-y", False),  # z up, seen from the south
        ("slab.vtk", (10.0, 8.0, 0.2), "-y", True),  # flat: exaggerated, seen from the south
    ],
)
def test_gallery_defaults_are_centred_filled_and_show_the_front(tmp_path, renderers, name, size, front, flat):
    path = write_box(tmp_path, name, size, (3.0, -7.0, 11.0))
    for (w, h), r in renderers.items():
        scene = spec(path, w, h)
        assert (scene.z_scale > 1) == flat
        img = r.render(scene)
        check_framed(img)
        seen = sides_seen(img)
        counts = np.bincount(seen[seen >= 0], minlength=6)
        side = SIDES.index(front)
        assert counts[SIDES.index(OPPOSITE[front])] <= 1e-3 * counts.sum(), counts  # never from behind
        if flat:  # the top shows most of a slab; of the sides, the south one
            assert counts[4] == counts.max() and counts[side] == counts[:4].max(), counts
        else:
            assert counts[side] > 0.5 * counts.sum(), counts


@pytest.mark.parametrize("name, up", [("figure.obj", "+y"), ("tower.vtk", "+z")])
def test_named_views_show_the_expected_side(tmp_path, renderers, name, up):
    path = write_box(tmp_path, name, (1.0, 1.3, 1.6))
    front = {"+y": "+z", "+z": "-y"}[up]
    want = {"front": front, "back": OPPOSITE[front], "right": "+x", "left": "-x", "top": up, "bottom": OPPOSITE[up]}
    r = renderers[(200, 200)]
    for view, side in want.items():
        img = r.render(spec(path, 200, 200, view=view, margin=0.1))
        check_framed(img, margin=0.1)
        seen = sides_seen(img)
        counts = np.bincount(seen[seen >= 0], minlength=6)
        assert counts[SIDES.index(side)] > 0.98 * counts.sum(), (view, counts)


def test_api_scene_default_camera_refits_to_the_image_and_render_takes_a_view(renderers):
    v, f, side = box((1.0, 1.3, 1.6), (0.5, 0.0, -2.0))
    surf = dm.Surface(v, f, up=(0, 1, 0), cell_data={"side": side})
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("side", categorical=True)], lighting=False)
    r = renderers[(256, 128)]
    check_framed(scene.render(width=256, height=128, renderer=r))  # fitted for 1.25, drawn at 2:1
    seen = sides_seen(scene.render(width=256, height=128, renderer=r, view="top"))
    counts = np.bincount(seen[seen >= 0], minlength=6)
    assert counts[SIDES.index("+y")] > 0.98 * counts.sum(), counts


def test_every_player_refits_an_unmoved_default_camera_to_its_frame(renderers):
    """The Renderer itself (save_figure, a legend beside a narrower render, movie frames; the
    exported page asks the same) frames the surface for its own shape; a moved camera is kept."""
    v, f, side = box((1.0, 1.3, 1.6), (0.5, 0.0, -2.0))
    scene = dm.Scene(dm.Surface(v, f, up=(0, 1, 0), cell_data={"side": side}), lighting=False)
    for r in renderers.values():
        check_framed(r.render(scene))
    moved = dm.Scene(scene.surface, camera=dm.Camera.fit(scene.surface, aspect=1.0), lighting=False)
    moved.camera.orbit(20, 0)
    assert moved.camera.for_aspect(2.0) is moved.camera


@pytest.mark.parametrize(
    "kw", [{"azimuth": 1e300}, {"azimuth": float("inf")}, {"elevation": float("nan")}, {"azimuth": True}]
)
def test_fit_refuses_nonsense_angles_by_name(kw):
    v, f, _ = box((1.0, 1.0, 1.0))
    with pytest.raises(dm.DecalmapsError, match=next(iter(kw))):
        dm.Camera.fit(dm.Surface(v, f), **kw)


def test_a_part_is_exaggerated_along_its_scene_up_whatever_its_own_file_says(tmp_path):
    slab = write_box(tmp_path, "slab.vtk", (10.0, 8.0, 0.2))  # z up, flat: x5
    block = write_box(tmp_path, "block.obj", (1.0, 1.0, 1.0))  # an OBJ: its own up is +y
    data = {"surface": {"file": str(slab)}, "parts": [{"surface": {"file": str(block)}}]}
    scene = build_scene(parse_spec(data), tmp_path)
    assert scene.z_scale == 5.0
    lo, hi = scene.parts[0].surface.bounds
    np.testing.assert_allclose(hi - lo, [1.0, 1.0, 5.0])


def test_a_specs_points_are_in_the_files_coordinates_on_an_exaggerated_surface(tmp_path):
    """Decal centres, point and label places and the camera, given in the file's coordinates,
    land where the exaggerated surface draws those points (x5: a top at z 0.1 is drawn at 0.5)."""
    slab = write_box(tmp_path, "slab.vtk", (10.0, 8.0, 0.2))
    at = [[1.0, 2.0, 0.1], [-3.0, -1.0, 0.1]]
    data = {
        "surface": {"file": str(slab)},
        "layers": [
            {"type": "decals", "decals": ["disc"], "centers": at, "radius": 0.3},
            {"type": "points", "points": at},
        ],
        "camera": {"target": [0.0, 0.0, 0.1], "position": [0.0, -30.0, 20.0]},
    }
    scene = build_scene(parse_spec(data), tmp_path)
    assert scene.z_scale == 5.0
    centers = scene.layers[0].describe(scene.surface).decals.center
    np.testing.assert_allclose(centers, [[1.0, 2.0, 0.5], [-3.0, -1.0, 0.5]], atol=1e-6)
    np.testing.assert_allclose(scene.camera.target, [0.0, 0.0, 0.5])
    np.testing.assert_allclose(scene.camera.position, [0.0, -30.0, 100.0])


def test_a_python_scene_reads_its_exaggeration_from_the_surface(tmp_path):
    """A scene built in Python of an exaggerated surface states the factor in its legend, as a
    built one does: read from the surface's world -> data map."""
    from decalmaps.app.legend import legend_notes
    from decalmaps.scene.builder import exaggerate

    v, f, _ = box((10.0, 8.0, 0.2))
    assert dm.Scene(dm.Surface(v, f)).z_scale == 1.0
    scene = dm.Scene(exaggerate(dm.Surface(v, f), 10.0))
    assert scene.z_scale == 10.0 and legend_notes(scene) == ["vertical exaggeration \u00d710"]
