"""The layering holds (imports point down only), bindings are declared once, and the front
doors agree: a command line, its spec file and the same scene built in Python give one image."""

import ast
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from gpu_helpers import image_array as _image_array

PKG = Path(dm.__file__).parent
ORDER = ["core", "decals", "scene", "render", "app"]


def _imports(path: Path):
    """Absolute module names a file imports (relative imports resolved)."""
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            yield mod
            if node.module is None:  # from . import x: x may be a module
                yield from (f"{mod}.{a.name}" for a in node.names)


@pytest.mark.parametrize("layer", ORDER[:3] + ["render"])
def test_imports_point_down_only(layer):
    allowed = set(ORDER[: ORDER.index(layer) + 1])
    bad = []
    for f in (PKG / layer).rglob("*.py"):
        for mod in _imports(f):
            parts = mod.split(".")
            if parts[0] == "decalmaps" and len(parts) > 1 and parts[1] in ORDER + ["research"]:
                if parts[1] not in allowed:
                    bad.append(f"{f.relative_to(PKG)} imports {mod}")
    assert not bad, "\n".join(bad)


#: the folders in order: each imports only from itself and those before it; the command line
#: (app/cli.py) sits above them all, as it dispatches to research's studies and benchmarks
FOLDERS = ORDER + ["research"]
TOP = {"app/cli.py"}


def _module_graph() -> dict:
    """Module -> the package's modules it imports (function-local imports included: a circle
    hidden inside a function is still a circle). An import of a package means its __init__,
    except the importer's own ancestors, which are always loaded first."""
    mods = {}
    for f in PKG.rglob("*.py"):
        rel = f.relative_to(PKG.parent).with_suffix("")
        mods[".".join(rel.parts[:-1] if rel.parts[-1] == "__init__" else rel.parts)] = f
    mods["decalmaps_launch"] = PKG.parent / "decalmaps_launch.py"
    graph = {}
    for name, f in mods.items():
        graph[name] = set()
        for mod in _imports(f):
            while mod and mod not in mods:
                mod = mod.rpartition(".")[0]
            if mod and mod != name and not name.startswith(mod + "."):
                graph[name].add(mod)
    return graph


def _circles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_circles_anywhere():
    assert _circles(_module_graph()) == []


def _reaches(graph: dict, a: str, b: str) -> bool:
    seen, todo = set(), [a]
    while todo:
        v = todo.pop()
        if v == b:
            return True
        if v not in seen:
            seen.add(v)
            todo += graph.get(v, ())
    return False


#: the circles function-local imports once hid (issue 24): each pair must stay one-way
ONCE_HIDDEN = [
    ("decalmaps.app.cli", "decalmaps_launch"),
    ("decalmaps.app.cli", "decalmaps._frontends"),
    ("decalmaps.render.passes", "decalmaps.render.image_pass"),
    ("decalmaps.render.passes", "decalmaps.render.label_pass"),
    ("decalmaps.scene.spec", "decalmaps.scene.builder"),
    ("decalmaps.scene.scene", "decalmaps.scene.lens"),
    ("decalmaps.scene.spec", "decalmaps.scene.layers.registry"),
]


@pytest.mark.parametrize("a, b", ONCE_HIDDEN)
def test_the_once_hidden_circles_stay_open(a, b):
    graph = _module_graph()
    assert a in graph and b in graph, (a, b)
    assert not (_reaches(graph, a, b) and _reaches(graph, b, a)), f"{a} and {b} import each other"


def test_every_folder_is_in_the_stated_order():
    """Every folder of the package that holds Python is one of FOLDERS (web/ is package data), and
    FOLDERS is the order docs/architecture.md states."""
    folders = {p.parent.relative_to(PKG).parts[0] for p in PKG.rglob("*.py") if p.parent != PKG}
    assert folders == set(FOLDERS), folders ^ set(FOLDERS)
    assert not list((PKG / "web").rglob("*.py"))
    doc = (PKG.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    stated = next(line for line in doc.splitlines() if line.startswith("core  <-"))
    assert stated.split("app/cli.py")[0].split() == " <- ".join(FOLDERS).split()


def test_the_circle_check_sees_a_hidden_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _circles(graph) == [["a", "b", "c"]]


def test_every_folder_imports_only_down_the_stated_order():
    bad = []
    for mod, deps in _module_graph().items():
        parts = mod.split(".")
        if len(parts) < 3 or parts[1] not in FOLDERS:
            continue
        where = "/".join(parts[1:]) + ".py"
        allowed = set(FOLDERS[: FOLDERS.index(parts[1]) + 1])
        for dep in deps:
            d = dep.split(".")
            if d[0] == "decalmaps" and len(d) > 1 and d[1] in FOLDERS and d[1] not in allowed and where not in TOP:
                bad.append(f"{where} imports {dep}")
    assert not bad, "\n".join(sorted(bad))


def test_import_decalmaps_imports_no_gpu_code():
    code = (
        "import sys, decalmaps; print(any(m.startswith(('wgpu', 'decalmaps.render', 'decalmaps.app.viewer')) "
        "for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False", out.stderr


def test_wgsl_declares_no_binding_by_hand():
    for f in (PKG / "render" / "wgsl").glob("*.wgsl"):
        text = f.read_text()
        assert "@binding" not in text, f"{f.name} declares a binding; declare it in render/layout.py"


def test_every_pipeline_compiles_from_its_table(ctx):
    from decalmaps.render import gpu, layout, resources

    for name in layout.PIPELINES:
        formats = dict(resources.FORMATS, present="bgra8unorm")
        gpu.build_pipeline(ctx.device, name, formats)  # raises on a WGSL / layout mismatch


def test_bind_group_refuses_wrong_names(ctx):
    r = dm.Renderer(width=8, height=8, context=ctx)
    with pytest.raises(KeyError, match="missing"):
        r.bind_group("composite")


def _cli_png(tmp_path, *args):
    out = tmp_path / f"{abs(hash(args))}.png"
    res = subprocess.run(
        [sys.executable, "-m", "decalmaps", "render", *args, "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr[-2000:]

    return _image_array(out)


@pytest.fixture
def mesh_file(tmp_path):
    """A mesh of size 10 away from the origin, written as OBJ (so up is +y), with a .npy attribute."""
    surf, _ = shapes.bumpy_sphere(subdivisions=4)
    v = surf.vertices * 10.0 + [100.0, -40.0, 7.0]
    path = tmp_path / "blob.obj"
    path.write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in surf.faces)
    )
    np.save(tmp_path / "wave.npy", np.sin(surf.vertices[:, 0] * 3))
    return path


def test_cli_spec_and_api_give_the_same_image(ctx, mesh_file, tmp_path):
    cli = _cli_png(
        tmp_path,
        str(mesh_file),
        "--point-data",
        f"wave={tmp_path / 'wave.npy'}",
        "--scalars",
        "wave",
        "--cmap",
        "magma",
        "--decals",
        "arrow,disc",
        "--image-by",
        "wave",
        "--n-decals",
        "150",
        "--orient",
        "random",
        "--halo",
        "--estimator",
        "cosine",
        "--azimuth",
        "60",
        "--zoom",
        "1.3",
        "--width",
        "160",
        "--height",
        "128",
    )
    spec = tmp_path / "scene.toml"
    spec.write_text("""
[surface]
file = "blob.obj"
point_data = { wave = "wave.npy" }
[[layers]]
type = "colormap"
scalars = "wave"
cmap = "magma"
[[layers]]
type = "decals"
decals = ["arrow", "disc"]
image_by = "wave"
n_decals = 150
orient = "random"
halo = true
estimator = "cosine"
[camera]
azimuth = 60
zoom = 1.3
[render]
width = 160
height = 128
""")
    from_spec = _cli_png(tmp_path, str(spec))
    surf = dm.read_mesh(mesh_file)
    surf = surf.with_data(point_data={"wave": np.load(tmp_path / "wave.npy")})
    cam = dm.Camera.fit(surf, azimuth=60, aspect=160 / 128).zoom(1.3)
    scene = dm.Scene(
        surf,
        camera=cam,
        layers=[
            dm.ColormapLayer("wave", cmap="magma"),
            dm.DecalLayer(
                dm.DecalMap(["arrow", "disc"]),
                image_by="wave",
                n_decals=150,
                orient="random",
                halo=True,
                estimator="cosine",
            ),
        ],
    )
    api = dm.Renderer(width=160, height=128, context=ctx).render(scene)[..., :3]
    np.testing.assert_array_equal(cli[..., :3], from_spec[..., :3])
    np.testing.assert_array_equal(cli[..., :3], api)
    assert len(np.unique(api.reshape(-1, 3), axis=0)) > 200  # a real picture, not a flat one


def test_api_and_cli_defaults_agree_on_a_mesh(ctx, mesh_file, tmp_path):
    cli = _cli_png(tmp_path, str(mesh_file), "--decals", "disc", "--width", "128", "--height", "96")
    surf = dm.read_mesh(mesh_file)
    api = dm.Scene(surf, layers=[dm.DecalLayer("disc")]).render(width=128, height=96)[..., :3]
    np.testing.assert_array_equal(cli[..., :3], api)
    # the automatic radius scales with the mesh: on this size-10 mesh decals are visible, not specks
    desc = dm.DecalLayer("disc").describe(surf)
    assert desc.decals.radius[0] == pytest.approx(np.sqrt(surf.area / (np.pi * 1000)), rel=1e-12)
    assert np.allclose(surf.up, [0, 1, 0])  # OBJ: +y up


def test_spec_arrays_and_paths_are_relative_to_the_spec(tmp_path):
    sub = tmp_path / "case"
    sub.mkdir()
    n = shapes.icosphere(subdivisions=5).n_vertices  # the spec's icosphere
    np.save(sub / "t.npy", np.arange(n, dtype=float))
    (sub / "pts.csv").write_text("x,y,z\n0,0,1\n1,0,0\n")
    spec = sub / "s.toml"
    spec.write_text(
        '[surface]\nshape = "icosphere"\npoint_data = { t = "t.npy", h = "z" }\n'
        '[[layers]]\ntype = "decals"\ndecals = ["disc"]\ncenters = "pts.csv"\nradius = 0.2\n'
    )
    scene, _ = dm.scene.builder.scene_from_spec(spec)
    assert scene.surface["t"].values[5] == 5.0
    assert len(scene.layers[0].describe(scene.surface).decals) == 2
    spec.write_text('[surface]\nshape = "icosphere"\npoint_data = { t = "missing.npy" }\n')
    with pytest.raises(dm.DecalmapsError, match="surface.point_data.t: array file not found"):
        dm.scene.builder.scene_from_spec(spec)


def test_two_threads_sharing_a_renderer_get_their_own_frames(ctx):
    surf, _ = shapes.bumpy_sphere(subdivisions=3)
    scene = dm.Scene(surf, layers=[dm.DecalLayer("arrow", n_decals=100, orient="random")])
    r = dm.Renderer(width=96, height=96, context=ctx)
    cams = [dm.Camera.fit(surf, azimuth=a, aspect=1.0) for a in (0.0, 120.0)]
    expected = [r.render(scene, camera=c) for c in cams]
    assert not np.array_equal(expected[0], expected[1])
    wrong = []

    def work(k):
        for _ in range(15):
            if not np.array_equal(r.render(scene, camera=cams[k]), expected[k]):
                wrong.append(k)

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not wrong, f"{len(wrong)} of 30 frames showed the other thread's camera"
