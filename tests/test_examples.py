"""Every example runs, and its image matches reference statistics of the image it made when
it was last looked at: the background fraction, the mean colour of the rest, and an 8 x 6 grid
of mean colours (so a layer that vanishes or moves fails the test, not only a crash).

Regenerate the references after a deliberate change (and look at the images first):
``DECALMAPS_UPDATE_REFERENCE=1 pytest tests/test_examples.py``.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpu_helpers import image_array

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.py"))
REFERENCE = Path(__file__).parent / "reference" / "examples.json"
#: llvmpipe differs slightly with the host CPU; a missing or moved layer changes cells far more
TOL_FRACTION, TOL_MEAN, TOL_CELL = 0.01, 3.0, 12.0


def statistics(img: np.ndarray) -> dict:
    rgb = img[..., :3].astype(np.float64)
    bg = rgb[0, 0]
    fg = np.abs(rgb - bg).max(axis=-1) > 2
    h, w = fg.shape
    cells = rgb[: h - h % 6, : w - w % 8].reshape(6, h // 6, 8, w // 8, 3).mean(axis=(1, 3))
    return {
        "size": [w, h],
        "foreground": float(fg.mean()),
        "mean": rgb[fg].mean(axis=0).round(2).tolist(),
        "cells": cells.round(1).tolist(),
    }


def _data(script: Path) -> list[str]:
    m = re.search(r"^Data: (.*?)(?:\(|$)", script.read_text(), flags=re.M | re.S)
    return re.findall(r"[\w.-]+/[\w./-]+", m.group(1)) if m else []


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_matches_its_reference(ctx, need, script, tmp_path):
    for name in _data(script):
        need(name)
    out = tmp_path / f"{script.stem}.png"
    res = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    got = statistics(image_array(out))
    refs = json.loads(REFERENCE.read_text()) if REFERENCE.exists() else {}
    if os.environ.get("DECALMAPS_UPDATE_REFERENCE"):
        refs[script.stem] = got
        REFERENCE.write_text(json.dumps(refs, indent=1) + "\n")
        return
    ref = refs.get(script.stem)
    assert ref is not None, f"no reference for {script.stem}; run with DECALMAPS_UPDATE_REFERENCE=1 after a look"
    assert got["size"] == ref["size"]
    assert abs(got["foreground"] - ref["foreground"]) < TOL_FRACTION
    assert np.abs(np.subtract(got["mean"], ref["mean"])).max() < TOL_MEAN
    assert np.abs(np.subtract(got["cells"], ref["cells"])).max() < TOL_CELL


def test_statistics_see_a_missing_layer():
    img = np.full((60, 80, 4), 255, np.uint8)
    img[10:50, 10:70, :3] = (40, 90, 200)
    with_glyphs = img.copy()
    with_glyphs[20:30, 20:30, :3] = (200, 30, 30)
    a, b = statistics(img), statistics(with_glyphs)
    assert np.abs(np.subtract(a["cells"], b["cells"])).max() > TOL_CELL
