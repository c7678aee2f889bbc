"""Legends never change the size asked for: inside the frame (the corner over the least surface,
or the one named) or beside a narrower render; ticks from the layer's norm; the same model in
PNG, movie frames, SVG / PDF and the page."""

import base64
import io
import re
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest
from PIL import Image

import decalmaps as dm
from decalmaps.app.legend import (
    CategoryKey,
    ColorBar,
    ImageKey,
    Note,
    compose,
    corner_coverage,
    coverage_of,
    legend_frames,
    legend_items,
    legend_layout,
    legend_margin,
    render_size,
)
from decalmaps.core import shapes
from decalmaps.core.errors import DecalmapsError

SIZES = [(400, 300), (1280, 1024), (300, 900)]


def scene_with_keys(seed=0):
    """A colour map on a log range (0.15..10000), decals picked, sized and faded by data."""
    rng = np.random.default_rng(seed)
    s = shapes.icosphere(subdivisions=2)
    n = len(s.vertices)
    perm = np.geomspace(0.15, 10000.0, n)[rng.permutation(n)]
    s = s.with_data(point_data={"perm": perm, "speed": rng.uniform(0, 2, n), "depth": rng.uniform(1, 3, n)})
    cmap = dm.ColormapLayer("perm")
    cmap.norm = "log"  # the layers' norm option (read with getattr until it is everywhere)
    decals = dm.DecalLayer(
        dm.DecalMap(["arrow", "rings"]), n_decals=20, image_by="speed", scale="speed", opacity="depth"
    )
    return dm.Scene(s, layers=[cmap, decals])


def fake_render(seed, background=(255, 255, 255)):
    """A render stand-in: random blobs of 'surface' on the background, at any size asked."""

    def render(w, h):
        rng = np.random.default_rng([seed, w, h])
        img = np.empty((h, w, 4), np.uint8)
        img[:] = (*background, 255)
        yy, xx = np.ogrid[:h, :w]
        for _ in range(4):
            cx, cy, r = rng.uniform(0, w), rng.uniform(0, h), rng.uniform(0.1, 0.45) * min(w, h)
            img[(xx - cx) ** 2 + (yy - cy) ** 2 < r * r, :3] = rng.integers(0, 200, 3)
        return img

    return render


@pytest.mark.parametrize(
    "loc, sizes", [("best", SIZES), ("outside right", SIZES), ("lower right", SIZES[:1]), ("outside left", SIZES[2:])]
)
def test_the_figure_is_the_size_asked_for(loc, sizes):
    scene = scene_with_keys()
    for w, h in sizes:
        asked = []

        def render(rw, rh, asked=asked):
            asked.append((rw, rh))
            return fake_render(1)(rw, rh)

        comp = compose(scene, w, h, render, loc=loc)
        img = comp.raster()
        assert img.shape == (h, w, 4)
        if loc.startswith("outside"):  # the render gets the width the legend leaves
            assert asked == [render_size(legend_items(scene), w, h, loc)] and asked[0][0] < w
            x0 = comp.offset[0]
            assert np.array_equal(img[:, x0 : x0 + asked[0][0]], fake_render(1)(*asked[0]))
        else:
            assert asked == [(w, h)]


def test_the_legend_scales_with_the_image_and_stays_readable():
    items = legend_items(scene_with_keys())
    small, big, huge = (legend_layout(items, w, h) for w, h in ((400, 300), (1280, 1024), (4000, 4000)))
    assert small.font_px >= 9.5  # the floor (10 px) or near it where the frame is full
    assert big.font_px == pytest.approx(1024 / 46, rel=1e-6)
    assert huge.font_px == pytest.approx(4000 / 46, rel=1e-6)
    # the box grows with its text: the same proportions at any size
    assert huge.width / big.width == pytest.approx(huge.font_px / big.font_px, rel=0.02)
    for lay, (w, h) in zip((small, big, huge), ((400, 300), (1280, 1024), (4000, 4000))):
        assert lay.width <= 0.45 * w + 1 and lay.height <= h


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_the_automatic_corner_covers_the_fewest_surface_pixels(seed):
    scene = scene_with_keys()
    w, h = 400, 300
    plain = fake_render(seed)(w, h)
    comp = compose(scene, w, h, fake_render(seed))
    bw, bh = comp.layout.width, comp.layout.height
    m = legend_margin(w, h)
    # every corner's count by hand, from the render without a legend
    cov = np.abs(plain[..., :3].astype(int) - 255).max(-1) > 3
    by_hand = {
        "upper right": cov[m : m + bh, w - m - bw : w - m].sum(),
        "upper left": cov[m : m + bh, m : m + bw].sum(),
        "lower left": cov[h - m - bh : h - m, m : m + bw].sum(),
        "lower right": cov[h - m - bh : h - m, w - m - bw : w - m].sum(),
    }
    assert corner_coverage(coverage_of(plain, scene.background), (bw, bh)) == by_hand
    assert by_hand[comp.loc] == min(by_hand.values())
    # the legend is drawn there and nowhere else
    changed = np.abs(comp.raster().astype(int) - plain.astype(int)).max(-1) > 0
    ys, xs = np.nonzero(changed)
    x, y = comp.legend_xy
    assert changed.sum() > 0.05 * bw * bh  # its text and keys (white on white shows no box)
    assert x <= xs.min() and xs.max() < x + bw and y <= ys.min() and ys.max() < y + bh


def test_a_named_corner_is_used_and_a_bad_one_refused():
    scene = scene_with_keys()
    comp = compose(scene, 400, 300, fake_render(1), loc="lower-left")
    m = legend_margin(400, 300)
    assert comp.loc == "lower left" and comp.legend_xy == (m, 300 - m - comp.layout.height)
    with pytest.raises(DecalmapsError, match="outside right"):
        compose(scene, 400, 300, fake_render(1), loc="middle")


def test_log_colour_bar_ticks_come_from_the_norm_and_sit_where_their_values_are_drawn(tmp_path):
    scene = scene_with_keys()
    bar = legend_items(scene)[0]
    assert isinstance(bar, ColorBar) and (bar.lo, bar.hi) == pytest.approx((0.15, 10000.0))
    assert bar.labels == ("1", "10", "100", "1k", "10k")
    expect = (np.log10([1, 10, 100, 1e3, 1e4]) - np.log10(0.15)) / (4 - np.log10(0.15))
    assert np.allclose(bar.positions, expect)
    # drawn: in the SVG the tick labels' x follow the same positions along the bar
    path = tmp_path / "f.svg"
    dm.save_figure(scene, path, width=400, height=300, legend="upper left", renderer=_FakeRenderer())
    texts = list(ET.parse(path).iter("{http://www.w3.org/2000/svg}text"))
    first = [t.text for t in texts].index("perm") + 1  # the bar's tick labels follow its title
    assert [t.text for t in texts[first : first + 5]] == list(bar.labels)
    x = np.array([float(t.get("x")) for t in texts[first : first + 5]])
    assert np.allclose((x - x[0]) / (x[-1] - x[0]), (expect - expect[0]) / (expect[-1] - expect[0]), atol=1e-4)


def test_size_and_opacity_keys_follow_their_norms():
    scene = scene_with_keys()
    layer = scene.layers[1]
    layer.scale = "perm"
    layer.scale_norm = "log"
    keys = {it.title: it for it in legend_items(scene) if isinstance(it, ImageKey)}
    size = keys["perm (decal size)"]
    assert size.labels == ("1", "100", "10k")  # decades, every other one to keep four at most
    values = np.array([float(v.replace("k", "e3")) for v in size.labels])
    t = (np.log10(values) - np.log10(0.15)) / (4 - np.log10(0.15))
    f = layer.factor[0] + (layer.factor[1] - layer.factor[0]) * t
    assert np.allclose(size.sizes, f / f.max())
    opacity = keys["depth (decal opacity)"]
    v = np.array([float(x) for x in opacity.labels])
    lo, hi = scene.surface["depth"].values.min(), scene.surface["depth"].values.max()
    of = layer.opacity_factor
    assert np.allclose(opacity.alphas, of[0] + (of[1] - of[0]) * (v - lo) / (hi - lo), atol=1e-6)
    # the decal-map bins: equal steps of the image norm, named by their value ranges
    bins = keys["speed (decal image)"]
    sp = scene.surface["speed"].values
    assert bins.labels[0].startswith(dm.core.scales.format_value(sp.min())) and len(bins.images) == 2


def test_categories_show_names_integers_and_undefined():
    s = shapes.icosphere(subdivisions=1)
    n = len(s.vertices)
    codes = np.arange(n) % 3
    named = s.with_data(point_data={"facies": np.array(["SHALE", "FINESAND", "COARSESAND"])[codes]})
    key = legend_items(dm.Scene(named, layers=[dm.ColormapLayer("facies")]))[0]
    assert isinstance(key, CategoryKey) and sorted(key.names) == ["COARSESAND", "FINESAND", "SHALE"]
    plain = s.with_data(point_data={"zone": codes.astype(np.int32) + 4})
    key = legend_items(dm.Scene(plain, layers=[dm.ColormapLayer("zone")]))[0]
    assert key.names == ("4", "5", "6")  # integers, not 4.0
    undefined = s.with_data(point_data={"zone": np.where(codes == 0, np.nan, codes)})
    key = legend_items(dm.Scene(undefined, layers=[dm.ColormapLayer("zone", categorical=True)]))[0]
    assert key.names == ("1", "2", "undefined")
    if hasattr(dm, "Categorical"):  # codes with names, some undefined (grid files give them so)
        cat = dm.Categorical(np.array([0, 2, 5, -9])[codes], {0: "SHALE", 5: "SAND"}, undefined=-9)
        key = legend_items(dm.Scene(s.with_data(point_data={"f": cat}), layers=[dm.ColormapLayer("f")]))[0]
        assert key.names == ("SHALE", "2", "SAND") and key.colors[0] != key.colors[1]
        cat = dm.Categorical(np.array([0, 2, -9])[codes], {0: "SHALE"}, undefined=-9)
        key = legend_items(dm.Scene(s.with_data(point_data={"f": cat}), layers=[dm.ColormapLayer("f")]))[0]
        assert key.names == ("SHALE", "2", "undefined")


def test_a_vertical_exaggeration_is_stated():
    scene = scene_with_keys()
    scene.z_scale = 5.0  # Scene.z_scale: the exaggeration the surface is drawn with
    assert legend_items(scene)[-1] == Note("vertical exaggeration \u00d75")
    scene.z_scale = 1.0
    assert not any(isinstance(it, Note) for it in legend_items(scene))


class _FakeRenderer:
    """A Renderer stand-in for the figure writers (no GPU): fake_render's image, no surface."""

    def __init__(self):
        self.width, self.height = 8, 8

    def resize(self, w, h):
        self.width, self.height = w, h

    def render(self, scene, camera=None):
        return fake_render(7)(self.width, self.height)

    def read_gbuffer(self):
        return {"face": np.where(coverage_of(self.render(None), (1, 1, 1, 1)), 1, -1)}


def _svg_images(text):
    """The embedded images as shown ((h, w, 4) arrays): matplotlib stores them upside down
    under a ``scale(1 -1)`` transform."""
    out = []
    for m in re.finditer(r'<image xlink:href="data:image/png;base64,\s*([A-Za-z0-9+/=\s]+)"([^>]*)>', text):
        with Image.open(io.BytesIO(base64.b64decode(m.group(1)))) as im:
            arr = np.asarray(im.convert("RGBA")).copy()
        out.append(arr[::-1] if "scale(1 -1)" in m.group(2) else arr)
    return out


def _pdf_text(data: bytes) -> str:
    """The text a PDF's content streams show (Type 42 fonts: UTF-16 strings in TJ arrays)."""
    out = []
    for raw in re.findall(rb"stream\r?\n(.*?)endstream", data, re.S):
        try:
            content = zlib.decompressobj().decompress(raw)
        except zlib.error:
            continue
        for arr in re.findall(rb"\[(.*?)\]\s*TJ", content, re.S):
            frags = re.findall(rb"\(((?:\\.|[^\\)])*)\)", arr)
            unesc = [re.sub(rb"\\([0-7]{1,3}|.)", _unescape, f) for f in frags]
            out.append(b"".join(unesc).decode("utf-16-be", "replace"))
    return "\n".join(out)


def _unescape(m):
    c = m.group(1)
    if c[:1].isdigit():
        return bytes([int(c, 8)])
    return {b"n": b"\n", b"r": b"\r", b"t": b"\t", b"b": b"\b", b"f": b"\f"}.get(c, c)


@pytest.mark.parametrize("size", SIZES)
def test_svg_and_pdf_keep_the_render_at_its_pixel_size_and_the_legend_as_text(tmp_path, size):
    scene = scene_with_keys()
    w, h = size
    labels = ["perm", "1k", "10k", "speed (decal size)", "depth (decal opacity)"]
    svg = tmp_path / "f.svg"
    dm.save_figure(scene, svg, width=w, height=h, renderer=_FakeRenderer())
    text = svg.read_text()
    root = ET.fromstring(text)
    assert root.get("width") == f"{w * 0.72:g}pt" and root.get("height") == f"{h * 0.72:g}pt"
    shown = {t.text for t in root.iter("{http://www.w3.org/2000/svg}text")}
    assert set(labels) <= shown
    render = _svg_images(text)[0]  # the first image is the render, pixel for pixel
    assert np.array_equal(render, fake_render(7)(w, h))
    pdf = tmp_path / "f.pdf"
    dm.save_figure(scene, pdf, width=w, height=h, legend="outside right", renderer=_FakeRenderer())
    data = pdf.read_bytes()
    box = re.search(rb"/MediaBox \[ 0 0 ([\d.]+) ([\d.]+) \]", data)
    assert (float(box.group(1)), float(box.group(2))) == pytest.approx((w * 0.72, h * 0.72))
    found = _pdf_text(data)
    assert all(label in found for label in labels), found
    sizes = [tuple(map(int, m)) for m in re.findall(rb"/Width (\d+) /Height (\d+)", data)]
    assert render_size(legend_items(scene), w, h, "outside right") in sizes


def test_movie_frames_keep_their_size_and_one_legend_place():
    scene = scene_with_keys()
    moved = False
    for loc, (w, h) in [("best", (400, 300)), ("best", (300, 900)), ("outside left", (1280, 1024))]:
        seen = []

        def frames_at(rw, rh, seen=seen):
            seen.append((rw, rh))
            for k in range(3):
                yield fake_render(k)(rw, rh)

        frames = list(legend_frames(scene, frames_at, w, h, loc=loc))
        assert [f.shape for f in frames] == [(h, w, 4)] * 3
        assert seen == [render_size(legend_items(scene), w, h, loc)]
        if loc == "best":  # the corner chosen on the first frame holds for all
            first = compose(scene, w, h, fake_render(0))
            assert np.array_equal(frames[0], first.raster())
            for k, f in enumerate(frames[1:], 1):
                own = compose(scene, w, h, fake_render(k))  # what the frame alone would choose
                fixed = compose(scene, w, h, fake_render(k), corner=first.loc)
                assert np.array_equal(f, fixed.raster())
                moved = own.loc != first.loc or moved
    assert moved  # some frame alone would have put it elsewhere: the test can tell


def test_page_legend_has_the_size_and_opacity_keys():
    from decalmaps.app.page import legend_html

    scene = scene_with_keys()
    doc = legend_html(scene)
    items = legend_items(scene, visible_only=False)
    for title in ("perm", "speed (decal image)", "speed (decal size)", "depth (decal opacity)"):
        assert f'<div class="dm-key-title">{title}</div>' in doc
    size = next(it for it in items if it.title == "speed (decal size)")
    opacity = next(it for it in items if it.title == "depth (decal opacity)")
    widths = [float(x) for x in re.findall(r'alt="speed \(decal size\): [^"]*" style="width:([\d.]+)%', doc)]
    alphas = [float(x) for x in re.findall(r'alt="depth \(decal opacity\): [^"]*" style="[^"]*opacity:([\d.]+)', doc)]
    assert np.allclose(widths, 100 * np.array(size.sizes), atol=0.05)
    assert np.allclose(alphas, opacity.alphas, atol=5e-4)
    # the colour bar's ticks at the norm's positions, not spread evenly
    lefts = [float(x) for x in re.findall(r'<span style="left:([\d.]+)%">', doc)]
    assert np.allclose(lefts, 100 * legend_items(scene)[0].positions, atol=1e-3)


def test_a_scene_without_data_mappings_has_no_legend_and_the_image_is_untouched():
    s = shapes.icosphere(subdivisions=1)
    scene = dm.Scene(s, layers=[dm.DecalLayer("arrow", n_decals=5)])
    assert legend_items(scene) == []
    comp = compose(scene, 200, 100, fake_render(3))
    assert np.array_equal(comp.raster(), fake_render(3)(200, 100))


@pytest.mark.parametrize("shift", [(-0.6, -0.35)])
def test_a_real_render_takes_the_corner_over_the_least_surface(ctx, tmp_path, out_dir, shift):
    from decalmaps.render import Renderer
    from decalmaps.scene.camera import Camera

    scene = scene_with_keys()
    # look past the sphere so that it sits off centre and the corners differ
    scene.camera = Camera(position=(shift[0], -4.0, shift[1]), target=(shift[0], 0.0, shift[1]), up=(0, 0, 1))
    w, h = 256, 192
    r = Renderer(width=w, height=h, context=ctx)
    plain = r.render(scene)
    covered = r.read_gbuffer()["face"] >= 0
    path = dm.save_figure(scene, tmp_path / "f.png", width=w, height=h, renderer=r)
    Image.open(path).save(out_dir / f"legend_corner_{shift[0]:+.2f}.png")
    with Image.open(path) as im:
        out = np.asarray(im).copy()
    assert out.shape == (h, w, 4)
    lay = legend_layout(legend_items(scene), w, h)
    counts = corner_coverage(covered, (lay.width, lay.height))
    best = min(counts, key=counts.get)
    assert sorted(counts.values())[1] > counts[best]  # a clear winner, so the test can tell
    changed = np.abs(out.astype(int) - plain.astype(int)).max(-1) > 0
    ys, xs = np.nonzero(changed)
    m = legend_margin(w, h)
    x = m if best.endswith("left") else w - m - lay.width
    y = m if best.startswith("upper") else h - m - lay.height
    assert x <= xs.min() and xs.max() < x + lay.width and y <= ys.min() and ys.max() < y + lay.height


@pytest.mark.parametrize("lo, hi, norm", [(0.001, 5000.0, "log"), (-1.2, 1.43, "linear"), (0.0, 3300.0, "linear")])
def test_colour_bar_tick_labels_never_overlap(lo, hi, norm):
    from matplotlib.textpath import TextPath

    from decalmaps.app.legend import _BAR_W, _bar
    from decalmaps.core.scales import Norm

    bar = _bar("x", np.zeros((2, 4)), lo, hi, Norm(norm))
    assert len(bar.labels) >= 3
    widths = np.array([TextPath((0, 0), s, size=0.85).get_extents().width for s in bar.labels])  # in ems
    centres = bar.positions * _BAR_W
    assert np.all(np.diff(centres) - 0.5 * (widths[:-1] + widths[1:]) > 0.1)


@pytest.mark.parametrize("size", [(320, 256), (200, 300)])
def test_viewer_screenshots_keep_the_window_size_with_the_legend_where_it_shows(ctx, tmp_path, size):
    from rendercanvas.offscreen import RenderCanvas

    from decalmaps.app.viewer import Viewer

    scene = scene_with_keys()
    canvas = RenderCanvas(size=size)
    v = Viewer(scene, canvas=canvas, context=ctx)
    canvas.force_draw()
    v.key("g")  # the legend on
    canvas.force_draw()
    with Image.open(v.save_screenshot(tmp_path / "shot.png")) as im:
        shot = np.asarray(im).copy()
    w, h = size
    assert shot.shape == (h, w, 4)
    shown = v.legend()  # the overlay's legend: the box and its margin, at the top right
    changed = np.abs(shot.astype(int) - v.renderer.read_output().astype(int)).max(-1) > 0
    ys, xs = np.nonzero(changed)
    m = legend_margin(w, h)
    assert changed.sum() > 100
    assert xs.min() >= w - shown.shape[1] and xs.max() < w - m and ys.min() >= m and ys.max() < shown.shape[0]
    v.close()


def test_rendered_movie_frames_have_the_legend_at_the_size_asked_for(ctx):
    from decalmaps.app.batch import render_frames, scene_from_ref
    from decalmaps.scene.camera_path import orbit

    scene = scene_from_ref("demo")
    cams = orbit(scene.camera, 1, degrees=90)
    for loc in ("best", "outside right"):
        frames = list(render_frames("demo", cams, size=(200, 160), legend=loc))
        assert [f.shape for f in frames] == [(160, 200, 4)]
        # the legend's ink in the frame: dark text on the light box
        ink = (frames[0][..., :3].astype(int).sum(-1) < 100).mean()
        assert ink > 0.002


def test_images_picked_by_categories_are_keyed_by_name():
    s = shapes.icosphere(subdivisions=1)
    n = len(s.vertices)
    names = np.array(["SHALE", "FINESAND", "COARSESAND", "MUD"])
    s = s.with_data(point_data={"facies": names[np.arange(n) % 4]})
    layer = dm.DecalLayer(dm.DecalMap(["disc", "rings", "arrow"]), n_decals=10, image_by="facies")
    key = legend_items(dm.Scene(s, layers=[layer]))[0]
    att = s["facies"]
    codes = np.array(att.codes)
    # the layer's binning of codes 0..3 into three images, by hand
    k = np.clip(np.floor((codes - codes.min()) / (codes.max() - codes.min()) * 3), 0, 2).astype(int)
    expect = [", ".join(att.label(c) for c in codes[k == j]) for j in range(3)]
    assert isinstance(key, ImageKey) and key.labels == tuple(expect)
    assert sorted(", ".join(key.labels).split(", ")) == sorted(names)


def test_the_legend_place_from_options_and_spec():
    from decalmaps.app.cli import _build_parser, _legend_of
    from decalmaps.scene.spec import parse_spec

    def place(argv, spec=False):
        return _legend_of(_build_parser().parse_args(["render", "x.obj", *argv]), spec)

    assert place([]) is None and place(["--legend"]) == "best"
    assert place(["--legend-loc", "Outside-Right"]) == "outside right"  # implies --legend
    spec = parse_spec({"surface": {"shape": "icosphere"}, "render": {"legend": "lower left"}})
    assert place([], spec.render.legend) == "lower left" == place(["--legend"], spec.render.legend)
    assert place(["--legend-loc", "upper left"], spec.render.legend) == "upper left"
    with pytest.raises(DecalmapsError, match=r"\[render\] legend: .*'outside right'"):
        place([], "middle")
