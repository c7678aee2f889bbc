"""Legends list every data-driven channel: colours, images, sizes, opacities, tints, points."""

import numpy as np

import decalmaps as dm
from decalmaps.app.legend import legend_entries, legend_image
from decalmaps.core import shapes


def scene_with_every_channel():
    s = shapes.icosphere(subdivisions=3)
    v = s.vertices
    s = s.with_data(point_data={"t": v[:, 0], "speed": v[:, 1] + 1.0, "depth": v[:, 2] + 2.0, "heat": v[:, 0] ** 2})
    layers = [
        dm.ColormapLayer("t"),
        dm.DecalLayer(
            dm.DecalMap(["arrow", "rings"]), n_decals=50, image_by="t", scale="speed", opacity="depth", tint="heat"
        ),
        dm.DecalLayer("disc", n_decals=20, scale="speed"),  # size only: it used to get no key
        dm.PointLayer(dm.placement.uniform(s, 10), color="heat", cmap="magma"),
        dm.PointLayer(dm.placement.uniform(s, 10), color="red"),
    ]
    return dm.Scene(s, layers=layers)


def test_legend_lists_every_data_driven_channel():
    scene = scene_with_every_channel()
    entries = [(kind, scene.layers.index(layer), attr) for kind, layer, attr in legend_entries(scene)]
    assert entries == [
        ("cmap", 0, "t"),
        ("decals", 1, "t"),
        ("size", 1, "speed"),
        ("opacity", 1, "depth"),
        ("tint", 1, "heat"),
        ("size", 2, "speed"),
        ("points", 3, "heat"),
        ("points", 4, None),
    ]
    scene.layers[2].visible = False
    assert ("size", 2, "speed") not in [(k, scene.layers.index(l), a) for k, l, a in legend_entries(scene)]


def test_legend_image_draws_a_panel_per_channel(out_dir):
    from decalmaps.app.legend import legend_items, legend_layout

    scene = scene_with_every_channel()
    img = legend_image(scene, height=900, width=300)
    assert img.shape == (900, 300, 4)
    from PIL import Image

    Image.fromarray(img).save(out_dir / "legend_channels.png")
    items = legend_items(scene)
    assert len(items) == 8  # a colour bar, three decal keys, a tint bar, a size key, two point keys
    lay = legend_layout(items, 300, 900, font_px=900 / 46, max_width=300)
    ink = (np.abs(img[..., :3].astype(int) - 255).max(axis=2) > 60) & (img[..., 3] > 0)
    rows = ink.any(axis=1)
    # something is drawn in each item's rows of the box
    for _item, top, height, _cell in lay.rows:
        a, b = int(top * lay.font_px), int((top + height) * lay.font_px)
        assert rows[a:b].any()
