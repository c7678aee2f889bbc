"""Headless Chromium for the browser tests (the exported page, the notebook widget).

Debian's ``chromium`` driven by Playwright; no browser download. The flags are the ones that
give a WebGPU adapter headless on a machine without a GPU (lavapipe); see docs/browser.md.
Tests that need it take the ``browser`` fixture and are skipped with the reason where chromium
or Playwright is absent.
"""

import functools
import http.server
import shutil
import threading

import pytest

FLAGS = (
    "--no-sandbox",
    "--headless=new",
    "--enable-unsafe-webgpu",
    "--enable-features=Vulkan",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


def chromium_path():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium per test module, closed at its end: Playwright's sync API keeps an
    asyncio loop running in this thread while it is open, and a window test after it would find
    that loop (rendercanvas then never runs its own, and the window's loop returns at once)."""
    exe = chromium_path()
    if exe is None:
        pytest.skip("chromium not installed (tools/ensure-chromium.sh installs it as root on Debian)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright not installed (the test extra has it)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, headless=True, args=list(FLAGS))
        try:
            yield b
        finally:
            b.close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Static files, no request log (the test output stays readable)."""

    def log_message(self, *args):
        pass


@pytest.fixture
def serve():
    """``url = serve(folder)``: the folder on a loopback HTTP server (WebGPU needs a secure
    origin; http://127.0.0.1 is one); every server is stopped at the end of the test."""
    servers = []

    def start(directory):
        handler = functools.partial(_QuietHandler, directory=str(directory))
        srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=srv.serve_forever, daemon=True).start()
        servers.append(srv)
        return f"http://127.0.0.1:{srv.server_port}"

    yield start
    for srv in servers:
        srv.shutdown()
        srv.server_close()
