"""Fuzzing the front doors with seeded random inputs: mesh files, scene specs, layer keywords
and output paths. Every case must end in a result or one DecalmapsError, within its time
bound, without damaging any existing file. 2,600 cases; the seed of a failing case is printed.
"""

import math
import signal
import warnings
from contextlib import contextmanager

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.core.options import LAYER_OPTIONS, OPTIONS

SECONDS_PER_CASE = 60  # generous: the first poisson case also compiles its numba kernels


class CaseTimeout(BaseException):
    """Not an Exception: the readers turn any Exception from meshio into one DecalmapsError, which
    would pass a hang off as a refusal (a PLY header cut before end_header did, for 60 s a case)."""


@contextmanager
def bounded(seconds=SECONDS_PER_CASE):
    def alarm(signum, frame):
        raise CaseTimeout(f"case took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def survive(fn, what):
    """Run one case: a value or a DecalmapsError; anything else (or a hang) fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # warnings are part of the contract elsewhere; here: no crash
        with bounded():
            try:
                return fn()
            except dm.DecalmapsError as exc:
                assert "case took more than" not in str(exc), f"{what}: a hang reported as a refusal"
                return None
            except Exception as exc:  # noqa: BLE001 - that is what is being looked for
                raise AssertionError(f"{what}: {type(exc).__name__}: {exc}") from exc


# ---------------------------------------------------------------------- mesh files
def _valid_files():
    s = shapes.icosphere(subdivisions=1)
    v, f = s.vertices, s.faces
    obj = "".join(f"v {a:.6f} {b:.6f} {c:.6f}\n" for a, b, c in v) + "".join(
        f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f
    )
    off = (
        f"OFF\n{len(v)} {len(f)} 0\n"
        + "".join(f"{a:.6f} {b:.6f} {c:.6f}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    ply = (
        f"ply\nformat ascii 1.0\nelement vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
        + "".join(f"{a:.6f} {b:.6f} {c:.6f}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    stl = (
        "solid s\n"
        + "".join(
            "facet normal 0 0 1\nouter loop\n"
            + "".join(f"vertex {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in v[t])
            + "endloop\nendfacet\n"
            for t in f
        )
        + "endsolid s\n"
    )
    conn = " ".join(str(i) for i in f.ravel())
    offs = " ".join(str(3 * (i + 1)) for i in range(len(f)))
    pts = " ".join(f"{x:.6f}" for x in v.ravel())
    vtp = (
        '<?xml version="1.0"?><VTKFile type="PolyData" version="0.1"><PolyData>'
        f'<Piece NumberOfPoints="{len(v)}" NumberOfPolys="{len(f)}"><Points><DataArray type="Float32" '
        f'NumberOfComponents="3" format="ascii">{pts}</DataArray></Points><Polys>'
        f'<DataArray type="Int32" Name="connectivity" format="ascii">{conn}</DataArray>'
        f'<DataArray type="Int32" Name="offsets" format="ascii">{offs}</DataArray></Polys>'
        '<PointData><DataArray type="Float32" Name="t" format="ascii">'
        + " ".join("1.5" for _ in v)
        + "</DataArray></PointData></Piece></PolyData></VTKFile>"
    )
    return {".obj": obj, ".off": off, ".ply": ply, ".stl": stl, ".vtp": vtp}


_JUNK = [
    "",
    "-1",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e400",
    "999999999999",
    "-999999999",
    "x",
    "#",
    "/",
    "//",
    "1/2/3",
    "\x00",
    "é",
    "3.5",
    "<",
    ">",
    '"',
    "f",
    "v",
    "vertex",
    "endsolid",
    "4294967296",
    "2147483648",
]


def _mutate(text: str, rng) -> bytes:
    lines = text.splitlines(keepends=True)
    for _ in range(int(rng.integers(1, 4))):
        op = rng.integers(0, 6)
        k = int(rng.integers(0, len(lines))) if lines else 0
        if op == 0 and lines:
            del lines[k]
        elif op == 1 and lines:
            lines.insert(k, lines[int(rng.integers(0, len(lines)))])
        elif op == 2 and lines:
            toks = lines[k].split(" ")
            toks[int(rng.integers(0, len(toks)))] = _JUNK[int(rng.integers(0, len(_JUNK)))]
            lines[k] = " ".join(toks)
        elif op == 3:
            cut = int(rng.integers(0, max(len("".join(lines)), 1)))
            lines = ["".join(lines)[:cut]]
        elif op == 4:
            lines.insert(k, rng.bytes(int(rng.integers(1, 40))).decode("latin-1"))
        elif lines:
            toks = lines[k].split(" ")
            lines[k] = " ".join(toks[: int(rng.integers(0, len(toks) + 1))]) + "\n"
    return "".join(lines).encode("latin-1", errors="replace")


@pytest.mark.parametrize("suffix", [".obj", ".off", ".ply", ".stl", ".vtp"])
def test_mesh_readers_survive_broken_files(tmp_path, seed, suffix):
    text = _valid_files()[suffix]
    rng = np.random.default_rng(seed)
    ok = 0
    # about 2% of mutated VTP files stay readable XML (0 of 200 for one seed in 30): more cases
    cases = 600 if suffix == ".vtp" else 200
    for case in range(cases):
        path = tmp_path / f"m{case}{suffix}"
        path.write_bytes(_mutate(text, rng))
        result = survive(lambda: dm.read_mesh(path), f"{path.name} (seed {seed})")
        if result is not None:
            ok += 1
            assert np.isfinite(result.vertices).all() and result.n_faces > 0
    assert 0 < ok < cases  # the mutations produce both readable and broken files


# ---------------------------------------------------------------------- scene specs
def _value(rng, depth=0):
    kind = int(rng.integers(0, 11 if depth < 2 else 8))
    return [
        lambda: float(rng.normal() * 10 ** int(rng.integers(-3, 12))),
        lambda: int(rng.integers(-5, 10**6)),
        lambda: [
            "uniform",
            "poisson",
            "faces",
            "importance",
            "x",
            "z",
            "arrow",
            "disc",
            "viridis",
            "red",
            "missing.npy",
            "a.csv:q",
            "",
            "direct",
            "sublayers",
            "cosine",
        ][int(rng.integers(0, 16))],
        lambda: bool(rng.integers(0, 2)),
        lambda: None,
        lambda: float("nan"),
        lambda: [float(x) for x in rng.normal(size=int(rng.integers(0, 4)))],
        lambda: [[float(x) for x in rng.normal(size=3)] for _ in range(int(rng.integers(0, 3)))],
        lambda: {"exponent": float(rng.uniform(-1, 3))},
        lambda: [_value(rng, depth + 1) for _ in range(int(rng.integers(0, 3)))],
        lambda: {str(_value(rng, 2)): _value(rng, depth + 1)},
    ][kind]()


#: the spec fields of each layer table: the declared kinds' from their declaration (core/options.py)
_LAYER_FIELDS = {
    "colormap": [n for n, o in LAYER_OPTIONS["ColormapLayer"].items() if "spec" in o.faces],
    "decals": [n for n, o in LAYER_OPTIONS["DecalLayer"].items() if "spec" in o.faces] + ["bogus"],
    "points": [n for n, o in LAYER_OPTIONS["PointLayer"].items() if "spec" in o.faces],
}
_GOOD = {
    "colormap": {"scalars": "h"},
    "decals": {"decals": ["disc"], "n_decals": 30},
    "points": {"lat": [0.0], "lon": [0.0]},
}


def _random_spec(rng):
    layers = []
    for _ in range(int(rng.integers(0, 3))):
        kind = ["colormap", "decals", "points"][int(rng.integers(0, 3))]
        layer = {"type": kind, **_GOOD[kind]}
        for _ in range(int(rng.integers(1, 4))):
            fields = _LAYER_FIELDS[kind]
            layer[fields[int(rng.integers(0, len(fields)))]] = _value(rng)
        layers.append(layer)
    spec = {"surface": {"shape": "icosphere", "point_data": {"h": "z"}}, "layers": layers}
    r = rng.integers(0, 4)
    if r == 0:
        spec["camera"] = {
            ["azimuth", "elevation", "fov", "zoom", "up", "position"][int(rng.integers(0, 6))]: _value(rng)
        }
    elif r == 1:
        spec["render"] = {["width", "height", "background", "lighting"][int(rng.integers(0, 4))]: _value(rng)}
    elif r == 2:
        spec["surface"][["up", "point_data", "file", "shape"][int(rng.integers(0, 4))]] = _value(rng)
    return spec


def test_specs_survive_random_fields(tmp_path, seed, monkeypatch):
    from decalmaps.scene.builder import build_scene
    from decalmaps.scene.spec import parse_spec

    monkeypatch.setattr(dm.core.shapes, "icosphere", _small_icosphere)
    rng = np.random.default_rng(seed)
    built = 0
    for case in range(700):
        spec = _random_spec(rng)
        scene = survive(lambda: build_scene(parse_spec(spec), tmp_path), f"spec {spec} (seed {seed})")
        if scene is not None:
            built += 1
            for layer in scene.layers:
                survive(lambda: layer.describe(scene.surface), f"describe {layer} of {spec} (seed {seed})")
    assert built > 50


_ICOSPHERE = dm.core.shapes.icosphere


def _small_icosphere(*, subdivisions=2, **kw):  # the spec's icosphere at a size that keeps cases fast
    return _ICOSPHERE(subdivisions=min(subdivisions, 2), **kw)


# ---------------------------------------------------------------------- layer keywords
def test_layer_constructors_survive_random_keywords(seed):
    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=2)
    surf = surf.with_data(
        point_data={
            "h": surf.vertices[:, 2],
            "v": np.cross(surf.vertices, [0, 0, 1.0]),
            "c": (surf.vertices[:, 0] > 0).astype(int),
        }
    )
    classes = {
        "colormap": (dm.ColormapLayer, "h"),
        "decals": (dm.DecalLayer, "disc"),
        "points": (dm.PointLayer, surf.vertices[:5]),
    }
    for case in range(700):
        kind = ["colormap", "decals", "points"][case % 3]
        cls, first = classes[kind]
        kw = {}
        for _ in range(int(rng.integers(1, 4))):
            fields = [
                f
                for f in _LAYER_FIELDS[kind]
                if f not in ("decals", "points", "lat", "lon", "scalars", "grid", "bogus")
            ]
            kw[fields[int(rng.integers(0, len(fields)))]] = _value(rng)
        if kind == "decals" and isinstance(kw.get("n_decals"), int) and kw["n_decals"] > 5000:
            kw["n_decals"] = 5000  # large counts are the limits test's; here, keep cases quick
        if isinstance(kw.get("zoom"), dict):  # ZoomLaw's keywords; unknown ones are Python's TypeError by design
            kw["zoom"] = survive(lambda: dm.ZoomLaw(exponent=kw["zoom"].get("exponent", 1.0)), "ZoomLaw")
        layer = survive(lambda: cls(first, **kw), f"{cls.__name__}({first!r}, **{kw}) (seed {seed})")
        if layer is not None:
            survive(lambda: layer.describe(surf), f"{cls.__name__}(**{kw}).describe (seed {seed})")


# ---------------------------------------------------------------------- output paths
def test_output_paths_never_damage_existing_files(tmp_path, seed):
    from decalmaps.app.image import save_image

    rng = np.random.default_rng(seed)
    (tmp_path / "dir").mkdir()
    keep = {tmp_path / "a.png": b"A", tmp_path / "b.jpg": b"B", tmp_path / "dir" / "c.txt": b"C"}
    for p, data in keep.items():
        p.write_bytes(data)
    (tmp_path / "link.png").symlink_to(tmp_path / "a.png")
    names = [
        "a.png",
        "b.jpg",
        "dir",
        "dir/c.txt",
        "dir/c.txt/x.png",
        "link.png",
        "new/x.png",
        "x",
        "x.eps",
        "x.PNG",
        "dir/",
        "x.png.",
        " ",
        "x.tif",
        "x.webp",
        "/proc/x.png",
        "a.png/b.png",
        "..",
        "x.jpeg",
    ]
    img = np.zeros((8, 8, 4), np.uint8)
    for case in range(200):
        name = names[int(rng.integers(0, len(names)))]
        path = name if name.startswith("/") else tmp_path / name
        written = survive(lambda: save_image(img, path), f"save_image({name!r}) (seed {seed})")
        if written is not None and str(path) in [str(k) for k in keep]:
            keep[path] = path.read_bytes()  # replaced whole, on purpose
    for p, data in keep.items():
        assert p.read_bytes() == data, f"{p} damaged"
    assert not [p for p in tmp_path.rglob("*.part")], "a temporary file was left behind"
    assert math.isfinite(len(names))


# ---------------------------------------------------------------------- declared options (issue 23)
def _declared_value(rng, opt):
    """A value for a declared option: inside its range half the time, else one of the ways to
    leave it (below, above, NaN, infinity, a bool, a string, a huge or tiny magnitude)."""
    lo, hi = opt.low, opt.high
    r = int(rng.integers(0, 14))
    if r == 0:
        return float("nan")
    if r == 1:
        return float(rng.choice([np.inf, -np.inf]))
    if r == 2:
        return bool(rng.integers(0, 2))
    if r == 3:
        return "7"
    if r == 4 and lo is not None:
        return float(lo - abs(rng.normal()) * max(1.0, abs(lo)))
    if r == 5 and hi is not None:
        return float(hi * (1 + rng.random()) + 1)
    if r == 6:
        return float(rng.choice([-1, 1]) * 10.0 ** rng.uniform(-300, 300))
    a = lo if lo is not None else -100.0
    b = min(hi if hi is not None else 100.0, a + 50.0)  # inside, and small enough to build quickly
    v = float(rng.uniform(a, b)) if b > a else float(a)
    if opt.lo_open and v <= a:
        v = a + (b - a) / 2
    return int(np.ceil(v)) if opt.type is int else v


def _declared_choice(rng, opt):
    """One of the option's choices, or nonsense: another word, a number, a flag."""
    r = int(rng.integers(0, 5))
    if r == 0:
        return ["nonsense", 1.0, True][int(rng.integers(0, 3))]
    return str(rng.choice(opt.choices))


def _checked(owner):
    """The options of ``owner`` the declaration checks: numbers and choices."""
    table = LAYER_OPTIONS.get(owner, OPTIONS[owner])
    return {n: o for n, o in table.items() if o.numeric or o.choices is not None}


def _fill(rng, table, owner, keys):
    declared = _checked(owner)
    for name in rng.permutation(keys)[: int(rng.integers(1, len(keys) + 1))]:
        opt = declared[str(name)]
        table[str(name)] = _declared_choice(rng, opt) if opt.choices else _declared_value(rng, opt)
    return table


def _spec_with_declared_options(rng, image):
    spec = {"surface": {"shape": "icosphere", "point_data": {"h": "z"}}, "layers": []}
    r = int(rng.integers(0, 8))
    if r == 7:  # a multiscale layer with its declared numbers and choices (the level counts apart:
        # a random finest up to MAX_DECALS is a long build, not a refusal)
        keys = [
            n
            for n, o in _checked("MultiscaleDecalLayer").items()
            if "spec" in o.faces and n not in ("coarsest", "finest")
        ]
        layer = {"type": "multiscale", "decals": ["disc"], "coarsest": 4, "finest": 40}
        spec["layers"].append(_fill(rng, layer, "MultiscaleDecalLayer", keys))
    elif r == 6:  # a decal layer with any of its declared numbers and choices (events apart: they need times)
        keys = [n for n, o in _checked("DecalLayer").items() if o.group != "events" and "spec" in o.faces]
        spec["layers"].append(_fill(rng, {"type": "decals", "decals": ["disc"], "n_decals": 20}, "DecalLayer", keys))
    elif r == 0:  # a lens on the scene's layer, or with a layer of its own
        spec["layers"].append({"type": "colormap", "scalars": "h"})
        lens = {"center": [_declared_value(rng, OPTIONS["Lens"]["center"]) for _ in range(2)], "radius": 20.0}
        lens["layers"] = [[0], [True], [{"type": "colormap", "scalars": "h"}], [1.0]][int(rng.integers(0, 4))]
        spec["lenses"] = [_fill(rng, lens, "Lens", ["radius", "border", "outline_width"])]
    elif r == 1:
        spec["layers"].append(
            _fill(rng, {"type": "labels", "texts": ["a", "b"], "points": [[0, 0, 1.0], [1.0, 0, 0]]}, "LabelLayer", ["size", "glyph_size", "opacity", "max_distance"])
        )  # fmt: skip
    elif r == 2:
        spec["layers"].append(_fill(rng, {"type": "image", "image": str(image)}, "ImageLayer", ["opacity"]))
    elif r == 3:
        tube = {"path": [[0, 0, 1.2], [0, 0, 2.0]], "radius": 0.05}
        spec["parts"] = [{"tube": _fill(rng, tube, "Part", ["radius", "sides"])}]
    elif r == 4:  # events: decal and point layers with times, a window and a clock
        kind = ["decals", "points"][int(rng.integers(0, 2))]
        layer = {"type": "decals", "decals": ["disc"], "n_decals": 20} if kind == "decals" else {"type": "points", "points": [[0, 0, 1.0]] * 3}  # fmt: skip
        layer["times"] = [float(x) for x in rng.uniform(0, 10, 20 if kind == "decals" else 3)]
        spec["layers"].append(_fill(rng, layer, "DecalLayer" if kind == "decals" else "PointLayer", ["window", "time"]))
    else:
        camera = _fill(rng, {}, "camera", ["azimuth", "elevation", "fov", "zoom"])
        if rng.random() < 0.5:
            camera["position"] = [_declared_value(rng, OPTIONS["camera"]["coordinate"]) for _ in range(3)]
        spec["camera"] = camera
    return spec


def _declared_in_range(spec):
    """Every declared option the spec holds is inside its declared range: nothing is accepted
    that the table refuses (the table's check raises otherwise)."""
    tables = [(layer, {"labels": "LabelLayer", "image": "ImageLayer", "decals": "DecalLayer", "points": "PointLayer", "colormap": "ColormapLayer", "multiscale": "MultiscaleDecalLayer"}[layer["type"]]) for layer in spec["layers"]]  # fmt: skip
    tables += [(lens, "Lens") for lens in spec.get("lenses", [])]
    tables += [(p["tube"], "Part") for p in spec.get("parts", [])]
    tables += [(spec["camera"], "camera")] if "camera" in spec else []
    for table, owner in tables:
        for name, opt in _checked(owner).items():
            if table.get(name) is not None and not isinstance(table[name], list):  # vectors below
                opt.check(table[name])
    for lens in spec.get("lenses", []):
        for x in lens["center"]:
            OPTIONS["Lens"]["center"].check(x)
        assert all(not isinstance(L, bool) for L in lens["layers"])
    for x in spec.get("camera", {}).get("position", []):
        OPTIONS["camera"]["coordinate"].check(x)


def test_specs_with_declared_options_refuse_nonsense_and_build_the_rest(tmp_path, seed, monkeypatch):
    from PIL import Image

    from decalmaps.scene.builder import build_scene
    from decalmaps.scene.spec import parse_spec

    monkeypatch.setattr(dm.core.shapes, "icosphere", _small_icosphere)
    image = tmp_path / "i.png"
    Image.new("RGBA", (8, 4), (200, 10, 10, 255)).save(image)
    rng = np.random.default_rng(seed)
    accepted = refused = 0
    for case in range(300):
        spec = _spec_with_declared_options(rng, image)
        parsed = survive(lambda: parse_spec(spec), f"spec {spec} (seed {seed})")
        if parsed is None:
            refused += 1
            continue
        _declared_in_range(spec)  # 0 nonsense accepted
        accepted += 1
        scene = survive(lambda: build_scene(parsed, tmp_path), f"build {spec} (seed {seed})")
        if scene is not None:
            for layer in scene.layers:
                survive(lambda: layer.describe(scene.surface), f"describe {layer} of {spec} (seed {seed})")
    assert accepted > 30 and refused > 30, (accepted, refused)


def test_animate_options_refuse_nonsense_and_never_damage_the_target(tmp_path, seed, monkeypatch, capsys):
    """Random values of every declared animate option on the command line; the frames are
    stand-ins (no GPU), so each case is the checks, the writer and the target file."""
    from PIL import Image

    from decalmaps.app import batch
    from decalmaps.app.cli import main

    def frames(ref, cams, *, size, workers=1, scheduler=None, progress=None, legend=None, **kw):
        for _ in cams[:3]:
            yield np.full((min(size[1], 8), min(size[0], 8), 4), 200, np.uint8)

    monkeypatch.setattr(batch, "render_frames", frames)
    monkeypatch.setattr(batch, "scene_from_ref", lambda ref: dm.Scene(_small_icosphere(subdivisions=1)))
    rng = np.random.default_rng(seed)
    target = tmp_path / "a.gif"
    Image.new("RGB", (4, 4)).save(target)
    names = list(OPTIONS["animate"])
    codes = {0: 0, 1: 0, 2: 0}
    for case in range(120):
        before = target.read_bytes()
        argv = ["animate", "demo", "-o", str(target)]
        values = {}
        for name in rng.permutation(names)[: int(rng.integers(1, 4))]:
            values[str(name)] = v = _declared_value(rng, OPTIONS["animate"][str(name)])
            argv += [f"--{name}", str(v)]

        def run():
            try:
                return main(argv)
            except SystemExit as exc:  # argparse: not a number at all
                return exc.code

        code = survive(run, f"{argv} (seed {seed})")
        capsys.readouterr()
        codes[code] += 1
        if code == 0:  # accepted: every value in range, the new GIF whole
            for name, v in values.items():
                OPTIONS["animate"][name].check(OPTIONS["animate"][name].type(float(v)))
            with Image.open(target) as im:
                assert im.n_frames >= 1
        else:
            assert target.read_bytes() == before, argv
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif"], argv  # no temporary left
    assert codes[0] > 5 and codes[1] > 5, codes
