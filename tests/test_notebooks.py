"""The example notebooks on a real kernel (nbclient): every one runs; its viewer cell (tagged
``widget``) shows the interactive widget, whose model the kernel created, with the viewer's first
frame as a PNG of the widget's size; and without the widget packages the quickstart runs
unchanged and shows a PNG of the size it asked for. Their outputs are stripped in the repository.

The widget itself, in a real JupyterLab and browser, is tests/test_notebook_browser.py.
"""

import base64
import io
import os
import re
from pathlib import Path

import numpy as np
import pytest

NOTEBOOK_DIR = Path(__file__).parent.parent / "examples" / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"

nbformat = pytest.importorskip("nbformat", reason="nbformat not installed (the test extra has it)")


def read(path):
    return nbformat.read(path, as_version=4)


def widget_cells(nb):
    return [c for c in nb.cells if "widget" in c.metadata.get("tags", [])]


def requested_size(cell) -> tuple[int, int]:
    m = re.search(r"show\(size=\((\d+),\s*(\d+)\)", cell.source)
    assert m, f"the widget cell asks for no size: {cell.source!r}"
    return int(m.group(1)), int(m.group(2))


def data_files(nb) -> list[str]:
    """The dataset files a notebook's first cell names on its 'Data:' line(s)."""
    m = re.search(r"^Data: (.*?)(?:\(|$)", nb.cells[0].source, flags=re.M | re.S)
    return re.findall(r"[\w.-]+/[\w./-]+", m.group(1)) if m else []


def png_array(data) -> np.ndarray:
    from PIL import Image

    img = Image.open(io.BytesIO(base64.b64decode(data)))
    assert img.format == "PNG"
    return np.asarray(img)


def looks_like_a_scene(img) -> float:
    """The fraction of pixels that differ from the corner (background) colour."""
    fg = np.abs(img[..., :3].astype(int) - img[0, 0, :3].astype(int)).max(axis=-1) > 10
    return float(fg.mean())


def execute(path, workdir, **env):
    """The notebook run on a fresh python3 kernel in ``workdir``; a failing cell raises."""
    from nbclient import NotebookClient

    nb = read(path)
    client = NotebookClient(nb, kernel_name="python3", timeout=300, resources={"metadata": {"path": str(workdir)}})
    # the kernel's own runtime folder keeps the Vulkan loader's Wayland probe quiet on headless machines
    runtime = workdir / "xdg"
    runtime.mkdir(mode=0o700, exist_ok=True)
    try:
        client.execute(env={**os.environ, "XDG_RUNTIME_DIR": str(runtime), **env})
    finally:
        # jupyter_core keeps the asyncio loop it ran the client on and made it this thread's
        # current loop; unset it, or the viewer tests' event loop (rendercanvas) finds it later
        import asyncio

        asyncio.set_event_loop(None)
    return nb


def execute_results(cell):
    return [o for o in cell.outputs if o.output_type == "execute_result"]


def assert_no_errors(nb):
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            assert out.output_type != "error", out
            assert not (out.output_type == "stream" and out.name == "stderr"), out.text


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path):
    nb = read(path)
    assert widget_cells(nb), f"{path.name}: no cell tagged 'widget' shows the viewer"
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{path.name}: outputs not stripped"
    assert "widgets" not in nb.metadata, f"{path.name}: widget state not stripped"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_and_shows_the_widget_with_its_first_frame(ctx, need, path, tmp_path):
    for name in data_files(read(path)):
        need(name)
    nb = execute(path, tmp_path)
    assert_no_errors(nb)
    models = nb.metadata["widgets"][WIDGET_STATE]["state"]
    for cell in widget_cells(nb):
        w, h = requested_size(cell)
        (result,) = execute_results(cell)
        model_id = result.data[WIDGET_VIEW]["model_id"]
        state = models[model_id]["state"]  # the kernel created the widget's model
        assert state["_anywidget_id"].endswith("NotebookCanvas")
        assert (float(state["_css_width"][:-2]), float(state["_css_height"][:-2])) == (w, h)
        frame = png_array(result.data["image/png"])
        assert frame.shape[:2] == (h, w)
        assert dict(result.metadata["image/png"]) == {"width": w, "height": h}
        assert 0.05 < looks_like_a_scene(frame) < 0.98


def test_quickstart_without_the_widget_packages_shows_a_png(ctx, tmp_path):
    # a package of that name earlier on the kernel's path, which fails to import: as if not installed
    hidden = tmp_path / "hidden" / "anywidget"
    hidden.mkdir(parents=True)
    (hidden / "__init__.py").write_text("raise ImportError('anywidget hidden by the test')\n")
    nb = execute(NOTEBOOK_DIR / "quickstart.ipynb", tmp_path, PYTHONPATH=str(hidden.parent))
    assert_no_errors(nb)
    assert "widgets" not in nb.metadata or not nb.metadata["widgets"][WIDGET_STATE]["state"]
    for cell in widget_cells(nb):
        w, h = requested_size(cell)
        (result,) = execute_results(cell)
        assert WIDGET_VIEW not in result.data and "static" in result.data["text/plain"]
        frame = png_array(result.data["image/png"])
        assert frame.shape[:2] == (h, w)
        assert 0.05 < looks_like_a_scene(frame) < 0.98
