"""Grid skins on the GPU: closed in renders from several views (no background enclosed by the
surface, no back face seen through a crack), on a synthetic faulted grid and on Brugge; and each
rendered face shows its own cell's value as the reader read it."""

import numpy as np
import pytest
from scipy import ndimage

import decalmaps as dm
from decalmaps.core.grid import ReservoirGrid
from gpu_helpers import as_u8, poisoned_scene
from grid_helpers import faulted_corners

VIEWS = [(az, el) for az in (0, 70, 160, 250, 320) for el in (35, -30)] + [(0, 85), (90, -85)]


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-cell colours: no edge anti-aliasing (it blends across creases by design)
    return dm.Renderer(width=200, height=160, context=ctx, edge_aa=False)


def leaks(renderer, surface, camera):
    """(background pixels enclosed by the surface, surface pixels showing a back face)."""
    renderer.render(poisoned_scene(surface, [], camera))
    g = renderer.read_gbuffer()
    background = g["face"] < 0
    labels, n = ndimage.label(background)
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    enclosed = int(np.isin(labels, np.setdiff1d(np.arange(1, n + 1), edge)).sum())
    on = ~background
    v = surface.vertices[surface.faces[g["face"][on]]]
    normal = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    view = g["position"][on] - np.asarray(camera.position)
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    return enclosed, int((np.sum(normal * view, axis=1) > 1e-3).sum()), int(on.sum())


def without_walls(skin):
    s = skin.surface
    keep = ~skin.fault
    return dm.Surface(s.vertices, s.faces[keep])


def check_closed(renderer, skin, views, *, min_pixels, zoom=1.0):
    broken = []
    for az, el in views:
        # the framing its pixel tolerances were set at (the bounding sphere, not the silhouette)
        cam = dm.Camera.fit(
            skin.surface, azimuth=az, elevation=el, aspect=renderer.width / renderer.height, sphere=1.05
        )
        cam.zoom(zoom)
        enclosed, back, on = leaks(renderer, skin.surface, cam)
        assert on > min_pixels, (az, el)
        # a pixel or two is geometry, not a crack: a back face may win the depth test right on a
        # silhouette edge it shares with a front face, and the tip of a notch between two fault
        # blocks can leave one background pixel cut off; a crack shows a band
        allowed = 2 + on // 5000
        assert enclosed <= allowed and back <= allowed, (
            f"view ({az}, {el}): {enclosed} enclosed background, {back} back-face pixels"
        )
        e2, b2, _ = leaks(renderer, without_walls(skin), cam)
        broken.append(e2 + b2)
    assert max(broken) > 100, "the check cannot fail: the skin without its fault walls looked closed too"


@pytest.mark.parametrize(
    "throw", [(12.0, 12.0), (45.0, 45.0), (-40.0, 35.0)], ids=["small", "past the thickness", "scissor"]
)
def test_synthetic_faulted_skin_is_closed_in_every_view(renderer, throw):
    corners = faulted_corners(8, 6, 3, dx=100.0, dy=100.0, dz=10.0, fault_at=4, throw=throw)
    active = np.random.default_rng(7).random((8, 6, 3)) > 0.12  # holes: the fast path's faces too
    skin = ReservoirGrid(corners, active).skin(z_scale=8.0)
    check_closed(renderer, skin, VIEWS, min_pixels=4000)


def test_each_face_shows_its_cells_code(renderer, seed):
    rng = np.random.default_rng(seed)
    corners = faulted_corners(8, 6, 3, dx=100.0, dy=100.0, dz=10.0, fault_at=4, throw=(20.0, 50.0))
    rock = rng.integers(0, 10, (8, 6, 3))
    grid = ReservoirGrid(corners, rng.random((8, 6, 3)) > 0.15, properties={"ROCK": rock}, discrete={"ROCK"})
    skin = grid.skin(z_scale=8.0)
    layer = dm.ColormapLayer("ROCK", cmap="tab10")
    pal = dm.colors.palette("tab10")
    hits = 0
    for az, el in VIEWS[:4]:
        cam = dm.Camera.fit(skin.surface, azimuth=az, elevation=el, aspect=200 / 160)
        img = renderer.render(poisoned_scene(skin.surface, [layer], cam))
        face = renderer.read_gbuffer()["face"]
        on = face >= 0
        expected = as_u8(pal[skin.cell_values(rock)[face[on]]])  # the code of the face's own cell
        assert np.abs(img[on][:, :3].astype(int) - expected).max() <= 1
        hits += int(skin.fault[face[on]].sum())
    assert hits > 200  # fault walls were seen, and carry their cells' codes too


@pytest.fixture(scope="module")
def brugge(need):
    from decalmaps.core.grid_io import read_grid

    egrid = need("reservoir/brugge/BRUGGE_0000.EGRID")
    need("reservoir/brugge/BRUGGE_0000.INIT")
    return egrid, read_grid(egrid, restart=False)


def test_brugge_skin_is_closed(ctx, brugge):
    _, grid = brugge
    skin = grid.skin(z_scale=5.0)
    assert skin.fault.sum() > 1000
    renderer = dm.Renderer(width=480, height=320, context=ctx, edge_aa=False)
    # not from straight above: along 61 pillar ends of its faults the throw exceeds the whole
    # thickness, so the two blocks do not touch, and a view down the fault plane sees the sky
    # between them (a real window, one pixel wide at this size, not a crack)
    views = [(-75, 50), (0, 20), (105, 30), (200, -40), (-20, 35)]
    check_closed(renderer, skin, views, min_pixels=12000, zoom=1.6)


def test_brugge_face_shows_the_init_porosity(renderer, brugge):
    """PORO read straight from the INIT (active cells in Eclipse order), against the colour
    each rendered pixel has."""
    import resfo

    egrid, grid = brugge
    raw = {kw.strip(): a for kw, a in resfo.read(str(egrid.parent / "BRUGGE_0000.INIT"))}
    flat_active = grid.active.transpose(2, 1, 0).ravel()
    position = np.cumsum(flat_active) - 1  # cell index -> its place among the active cells
    skin = grid.skin(z_scale=5.0)
    poro_per_face = np.asarray(raw["PORO"], np.float64)[position[skin.cells]]
    layer = dm.ColormapLayer("PORO", cmap="viridis", clim=(0.0, 0.35))
    reference = skin.surface.with_data(cell_data={"raw": poro_per_face})
    ref_layer = dm.ColormapLayer("raw", cmap="viridis", clim=(0.0, 0.35))
    cam = dm.Camera.fit(skin.surface, azimuth=-75, elevation=50, aspect=200 / 160)
    img = renderer.render(poisoned_scene(skin.surface, [layer], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    ref = ref_layer.describe(reference).colors_at(reference.faces, g["face"][on], g["bary"][on])
    assert on.sum() > 4000
    assert np.abs(img[on][:, :3].astype(int) - as_u8(ref)).max() <= 2
