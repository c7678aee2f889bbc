"""Image layers, labels, parts and lenses through the spec and the command line: the same
pixels as the Python API."""

import subprocess
import sys

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from gpu_helpers import image_array

SPEC = """
[surface]
shape = "icosphere"
point_data = {{ t = "z" }}

[[layers]]
type = "image"
image = "img.png"

[[layers]]
type = "colormap"
scalars = "t"
opacity = 0.5

[[layers]]
type = "labels"
texts = "places.csv:name"
lat = "places.csv:lat"
lon = "places.csv:lon"
size = 0.08
color = "navy"

[[parts]]
tube = {{ path = [[-1.5, 0, 0], [1.5, 0, 0.4]], radius = 0.1 }}
surface_color = "orange"

[[lenses]]
center = [{cx}, 60]
radius = 30
layers = [0]

[render]
width = 160
height = 128
"""


@pytest.fixture
def files(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(3)
    Image.fromarray(rng.integers(0, 256, (16, 32, 3), dtype=np.uint8)).save(tmp_path / "img.png")
    (tmp_path / "places.csv").write_text("name,lat,lon\nAlpha,10,20\nBeta,-20,40\n")
    (tmp_path / "scene.toml").write_text(SPEC.format(cx=70))
    return tmp_path


def api_scene(root):
    s = shapes.icosphere(subdivisions=5)
    s = s.with_data(point_data={"t": s.vertices[:, 2].copy()})
    image = dm.ImageLayer(str(root / "img.png"))
    layers = [
        image,
        dm.ColormapLayer("t", opacity=0.5),
        dm.LabelLayer(["Alpha", "Beta"], at={"lat": [10.0, -20.0], "lon": [20.0, 40.0]}, size=0.08, color="navy"),
    ]
    tube = dm.Part(shapes.tube([[-1.5, 0, 0], [1.5, 0, 0.4]], radius=0.1), surface_color="orange")
    scene = dm.Scene(s, layers=layers, parts=[tube], lenses=[dm.Lens((70, 60), 30, layers=[image])])
    scene.camera = dm.Camera.fit(scene.extent, aspect=160 / 128)
    return scene


def test_spec_equals_api(ctx, files):
    from decalmaps.scene.builder import scene_from_spec

    scene, render = scene_from_spec(files / "scene.toml")
    r = dm.Renderer(width=render.width, height=render.height, context=ctx)
    got = r.render(scene)
    want = r.render(api_scene(files))
    assert np.array_equal(got, want)
    assert len(scene.parts) == 1 and len(scene.lenses) == 1 and scene.lenses[0].layers[0] is scene.layers[0]


def test_spec_errors_name_the_field(files):
    from decalmaps.scene.spec import load_spec

    (files / "bad.toml").write_text(SPEC.format(cx=70).replace("layers = [0]", "layers = [7]"))
    with pytest.raises(dm.DecalmapsError, match="lenses.0.layers.0: layer index 7"):
        load_spec(files / "bad.toml")
    (files / "bad2.toml").write_text(SPEC.format(cx=70).replace("radius = 30", "radius = -3"))
    with pytest.raises(dm.DecalmapsError, match="lenses.0.radius"):
        load_spec(files / "bad2.toml")


def test_cli_lens_and_image(ctx, tmp_path):
    from PIL import Image

    Image.fromarray(np.full((8, 16, 3), (200, 30, 30), np.uint8)).save(tmp_path / "red.png")
    out_plain, out_lens = tmp_path / "plain.png", tmp_path / "lens.png"
    base = [sys.executable, "-m", "decalmaps.app.cli", "render", str(tmp_path / "x.obj")]
    s = shapes.icosphere(subdivisions=3)
    with open(tmp_path / "x.obj", "w") as fh:
        fh.writelines(f"v {a} {b} {c}\n" for a, b, c in s.vertices)
        fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in s.faces)
    args = ["--image", str(tmp_path / "red.png"), "--scalars", "z", "--width", "160", "--height", "128"]
    res = subprocess.run([*base, *args, "-o", str(out_plain)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    res = subprocess.run(
        [*base, *args, "--lens", "80,64,30:image", "-o", str(out_lens)], capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    plain, lens = image_array(out_plain).astype(int), image_array(out_lens).astype(int)
    y, x = np.mgrid[0:128, 0:160]
    d = np.hypot(x + 0.5 - 80, y + 0.5 - 64)
    assert np.array_equal(plain[d > 30], lens[d > 30])
    inside = lens[d < 20][:, :3]
    assert (inside[:, 0] > inside[:, 2] + 60).mean() > 0.9  # the red image alone inside, the map outside
    bad = subprocess.run([*base, "--lens", "80,64", "-o", str(out_lens)], capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "--lens" in bad.stderr and "Traceback" not in bad.stderr
