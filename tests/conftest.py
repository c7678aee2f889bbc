"""Shared fixtures: one GPU context for the session, a fresh seed per run (printed on failure),
and the real-data folder."""

import os

import numpy as np
import pytest

from browser import browser, serve  # noqa: F401  (fixtures of the browser tests)


@pytest.fixture(scope="session")
def ctx():
    from decalmaps.app.cli import _quiet_wayland_probe

    _quiet_wayland_probe()  # keep the logs free of libwayland's harmless probe message
    if os.environ.get("DECALMAPS_SKIP_GPU"):
        pytest.skip("DECALMAPS_SKIP_GPU is set")
    from decalmaps.render import RenderContext

    return RenderContext()


@pytest.fixture
def mesh(tmp_path):
    """A small icosphere written as an OBJ file (the path)."""
    from decalmaps.core import shapes

    surf = shapes.icosphere(subdivisions=2)
    p = tmp_path / "s.obj"
    p.write_text(
        "".join(f"v {a} {b} {c}\n" for a, b, c in surf.vertices)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in surf.faces)
    )
    return p


@pytest.fixture
def seed(request):
    """A fresh seed each run unless DECALMAPS_TEST_SEED fixes it; shown in the failure report."""
    s = int(os.environ.get("DECALMAPS_TEST_SEED", np.random.SeedSequence().entropy % (2**32)))
    request.node.user_properties.append(("seed", s))
    return s


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    if rep.failed:
        for k, v in item.user_properties:
            if k == "seed":
                rep.sections.append(("seed", f"rerun with DECALMAPS_TEST_SEED={v}"))


def _need(*names):
    """Paths of dataset files, or a skip that names the first one neither present nor downloadable."""
    from decalmaps.research.datasets import available

    paths = []
    for name in names:
        path = available(name)
        if path is None:
            pytest.skip(f"{name}: not in $DECALMAPS_DATA and not downloadable")
        paths.append(path)
    return paths[0] if len(paths) == 1 else paths


@pytest.fixture(scope="session")
def need():
    """``need("meshes/bumpy.off")``: the file's path, or skip the test with the reason."""
    return _need


@pytest.fixture
def out_dir(tmp_path_factory):
    """Where tests write images worth looking at (kept under pytest's temp root)."""
    return tmp_path_factory.mktemp("images")
