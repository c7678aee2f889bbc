"""The notebook widget in a real JupyterLab, in headless Chromium: the quickstart notebook is run
from the page; the frame the widget shows equals ``scene.render()`` at its size; a drag orbits
the view (the frame equals the render from the kernel's new camera); a click picks the decal
under the pointer and a key reaches the viewer.

One JupyterLab server and one page for the module (starting them is most of its time); the
server runs on a loopback port with a token, with its home, config, data and runtime folders in
a temporary folder, and is stopped at the end also when a test fails. The tests run in file
order on that one page: each starts from the state the one before left.
"""

import base64
import io
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm

NOTEBOOK = Path(__file__).parent.parent / "examples" / "notebooks" / "quickstart.ipynb"
FRAME_TIMEOUT = 60.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url, timeout=2.0):
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.status, r.read()


def _stop(proc, port, token):
    """Shut the kernels down through the server, then the server; kill whatever is left."""
    url = f"http://127.0.0.1:{port}/api/kernels?token={token}"
    try:
        for k in json.loads(_get(url)[1]):
            req = urllib.request.Request(url.replace("/api/kernels?", f"/api/kernels/{k['id']}?"), method="DELETE")
            urllib.request.urlopen(req, timeout=10).close()
    except OSError:
        pass  # the server is already gone: nothing to ask
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)
        proc.wait(timeout=10)


@pytest.fixture(scope="module")
def jupyterlab(tmp_path_factory):
    """(url, token, root): a JupyterLab server for this module, on 127.0.0.1 with a fresh token,
    every Jupyter folder and HOME inside a temporary folder; always stopped at the end."""
    pytest.importorskip("jupyterlab", reason="jupyterlab not installed (the test extra has it)")
    base = tmp_path_factory.mktemp("jupyterlab")
    root = base / "root"
    root.mkdir()
    shutil.copy(NOTEBOOK, root / NOTEBOOK.name)
    folders = {
        "HOME": "home",
        "JUPYTER_CONFIG_DIR": "config",
        "JUPYTER_DATA_DIR": "data",
        "JUPYTER_RUNTIME_DIR": "runtime",
        "IPYTHONDIR": "ipython",
        "JUPYTERLAB_WORKSPACES_DIR": "workspaces",
        "XDG_RUNTIME_DIR": "xdg",  # also keeps the Vulkan loader's Wayland probe quiet in the kernel
    }
    env = {**os.environ, **{k: str(base / v) for k, v in folders.items()}}
    for v in folders.values():
        (base / v).mkdir(mode=0o700)
    env.pop("JUPYTER_PATH", None)
    env.pop("JUPYTER_PREFER_ENV_PATH", None)
    # no news or update checks: nothing leaves the machine, and no toast over the page
    settings = base / "config" / "lab" / "user-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    (settings / "notification.jupyterlab-settings").write_text('{"fetchNews": "false", "checkForUpdates": false}')
    port, token = _free_port(), secrets.token_hex(16)
    log = open(base / "server.log", "wb")
    cmd = [
        sys.executable,
        "-m",
        "jupyterlab",
        "--no-browser",
        "--allow-root",  # CI runs as root
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0",
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={root}",
        "--LabApp.expose_app_in_browser=True",  # window.jupyterapp: run cells, talk to the kernel
        "--LabApp.extension_manager=readonly",
        "--LabApp.news_url=",
        "--LabApp.check_for_updates_class=jupyterlab.handlers.announcements.NeverCheckForUpdate",
    ]
    proc = subprocess.Popen(cmd, env=env, cwd=root, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 90
        while True:
            if proc.poll() is not None:
                raise RuntimeError(
                    f"JupyterLab exited ({proc.returncode}):\n{(base / 'server.log').read_text()[-3000:]}"
                )
            try:
                if _get(f"{url}/api/status?token={token}")[0] == 200:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"JupyterLab did not answer in 90 s:\n{(base / 'server.log').read_text()[-3000:]}")
            time.sleep(0.2)
        yield url, token, root
    finally:
        _stop(proc, port, token)
        log.close()
        assert proc.poll() is not None  # the server is stopped


_FRAME_JS = """async () => {
    const img = document.querySelector('.jp-OutputArea .renderview-wrapper img');
    if (!img || !img.src.startsWith('blob:')) return null;
    const blob = await (await fetch(img.src)).blob();
    const bytes = new Uint8Array(await blob.arrayBuffer());
    let s = '';
    for (let i = 0; i < bytes.length; i += 8192) s += String.fromCharCode(...bytes.subarray(i, i + 8192));
    return [blob.type, btoa(s)];
}"""

_KERNEL_JS = """async (code) => {
    const kernel = window.__notebook.sessionContext.session.kernel;
    const future = kernel.requestExecute({code, store_history: false});
    let out = '';
    future.onIOPub = (msg) => {
        const c = msg.content;
        if (msg.header.msg_type === 'stream') out += c.text;
        if (msg.header.msg_type === 'error') out += 'ERROR ' + c.ename + ': ' + c.evalue;
    };
    await future.done;
    return out;
}"""


def lossless_frame(page, *, unlike: bytes | None = None) -> tuple[np.ndarray, bytes]:
    """The widget's frame once it is the lossless PNG the widget sends after each change (the
    frames in between are JPEG), and, with ``unlike``, once it differs from that one."""
    from PIL import Image

    deadline = time.monotonic() + FRAME_TIMEOUT
    while time.monotonic() < deadline:
        got = page.evaluate(_FRAME_JS)
        if got is not None and got[0] == "image/png":
            data = base64.b64decode(got[1])
            if data != unlike:
                # settled: no newer frame is on its way (a JPEG would replace it within 0.3 s)
                page.wait_for_timeout(700)
                again = page.evaluate(_FRAME_JS)
                if again == got:
                    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")), data
                continue
        page.wait_for_timeout(200)
    raise AssertionError("the widget showed no new lossless frame")


def in_kernel(page, code: str) -> str:
    out = page.evaluate(_KERNEL_JS, code)
    assert not out.startswith("ERROR"), out
    return out


def kernel_camera(page) -> dm.Camera:
    cam = json.loads(
        in_kernel(
            page,
            "import json; c = view.scene.camera; "
            "print(json.dumps(dict(position=c.position.tolist(), target=c.target.tolist(), up=c.up.tolist(), fov=c.fov)))",
        )
    )
    return dm.Camera(**cam)


def agreement(frame, render) -> float:
    """The fraction of pixels whose RGB channels are all within 2/255."""
    assert frame.shape[:2] == render.shape[:2]
    return float((np.abs(frame.astype(int) - render[..., :3].astype(int)).max(axis=-1) <= 2).mean())


@pytest.fixture(scope="module")
def notebook_scene(tmp_path_factory):
    """The quickstart's scene, built here from the notebook's own cells up to its viewer cell."""
    import nbformat

    nb = nbformat.read(NOTEBOOK, as_version=4)
    ns = {}
    cwd = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("notebook-cells"))
    try:
        for cell in nb.cells:
            if "widget" in cell.metadata.get("tags", []):
                break
            if cell.cell_type == "code":
                exec(compile(cell.source, NOTEBOOK.name, "exec"), ns)
    finally:
        os.chdir(cwd)
    return ns["scene"]


@pytest.fixture(scope="module")
def lab_page(browser, jupyterlab):
    """The quickstart open in JupyterLab, all its cells run, its widget showing a frame."""
    url, token, _ = jupyterlab
    page = browser.new_page(viewport={"width": 1280, "height": 1000}, device_scale_factor=1)
    try:
        page.goto(f"{url}/lab/tree/{NOTEBOOK.name}?token={token}")
        page.wait_for_function(
            "() => { const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;"
            " if (w && w.sessionContext) window.__notebook = w; return !!window.__notebook; }",
            timeout=90_000,
        )
        page.wait_for_function(
            "() => { const s = window.__notebook.sessionContext.session;"
            " return s && s.kernel && s.kernel.status === 'idle'; }",
            timeout=90_000,
        )
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        page.wait_for_selector(".jp-OutputArea .renderview-wrapper img", timeout=120_000)
        yield page
    finally:
        page.close()


def _widget_box(page):
    return page.locator(".jp-OutputArea .renderview-wrapper img").bounding_box()


def test_widget_frame_equals_the_render(lab_page, notebook_scene, ctx, out_dir):
    frame, _ = lossless_frame(lab_page)
    dm.save_png(frame, out_dir / "widget-first-frame.png")
    h, w = frame.shape[:2]
    assert (w, h) == (480, 384)  # the size the notebook asks for, at device pixel ratio 1
    render = dm.Renderer(width=w, height=h, context=ctx).render(notebook_scene)
    assert agreement(frame, render) >= 0.99


def test_drag_orbits_the_view(lab_page, notebook_scene, ctx, out_dir):
    before, raw = lossless_frame(lab_page)
    box = _widget_box(lab_page)
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    lab_page.mouse.move(x - 80, y)
    lab_page.mouse.down()
    lab_page.mouse.move(x + 40, y + 30, steps=6)
    lab_page.mouse.up()
    after, _ = lossless_frame(lab_page, unlike=raw)
    dm.save_png(after, out_dir / "widget-after-drag.png")
    assert np.abs(after.astype(int) - before.astype(int)).mean() > 5  # the view turned
    camera = kernel_camera(lab_page)
    assert not np.allclose(camera.position, notebook_scene.camera.position)
    h, w = after.shape[:2]
    render = dm.Renderer(width=w, height=h, context=ctx).render(notebook_scene, camera=camera)
    assert agreement(after, render) >= 0.99  # and the widget shows exactly that view


def test_click_picks_the_decal_and_keys_reach_the_viewer(lab_page, notebook_scene, ctx, out_dir):
    before, raw = lossless_frame(lab_page)
    h, w = before.shape[:2]
    camera = kernel_camera(lab_page)
    # where the arrows' layer (layer 3) covers the surface in this view, found here by picking
    r = dm.Renderer(width=w, height=h, context=ctx)
    r.render(notebook_scene, camera=camera)
    target = None
    for py in range(h // 4, 3 * h // 4, 9):
        for px in range(w // 4, 3 * w // 4, 9):
            info = r.pick(notebook_scene, px + 0.5, py + 0.5)
            if info is not None and info["decals"] and info["decals"][0]["layer"] == 2:
                target, expected = (px, py), info["decals"][0]
                break
        if target:
            break
    assert target is not None, "no arrow under the sampled pixels"
    box = _widget_box(lab_page)
    lab_page.mouse.click(box["x"] + target[0] + 0.5, box["y"] + target[1] + 0.5)
    picked, raw = lossless_frame(lab_page, unlike=raw)
    dm.save_png(picked, out_dir / "widget-picked.png")
    got = json.loads(
        in_kernel(
            lab_page,
            "import json; d = view.last_pick['decals'][0]; "
            "print(json.dumps(dict(layer=d['layer'], decal=d['decal'], data=sorted(d['data']))))",
        )
    )
    assert (got["layer"], got["decal"]) == (2, expected["decal"])
    assert got["data"] == sorted(expected["data"])  # the decal's data: the attributes at its centre
    # the overlay reports it, over the top of the frame; the rest of the frame is unchanged
    changed = np.abs(picked.astype(int) - before.astype(int)).max(axis=-1) > 2
    assert changed[:40].mean() > 0.2 and changed[h // 2 :].mean() < 0.01
    lab_page.keyboard.press("l")  # the widget has the focus since the click: lighting off
    unlit, _ = lossless_frame(lab_page, unlike=raw)
    dm.save_png(unlit, out_dir / "widget-unlit.png")
    assert in_kernel(lab_page, "print(view.scene.lighting.enabled)").strip() == "False"
    assert np.abs(unlit.astype(int) - picked.astype(int))[h // 2 :].mean() > 2
