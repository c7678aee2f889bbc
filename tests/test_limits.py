"""Cases generated from the option declarations (core/options.py): every declared option of
layers, lenses, tubes, cameras, render and animate, at each of its faces (the Python API, the
spec, the command line), given a value below its minimum, above its maximum, NaN, infinity, the
wrong type and a bool where a number is meant, is refused with one DecalmapsError that names it;
a value inside its range is accepted. The faces are checked against the table, never against a
copy of its numbers, so a range changed in the table is tested where it is used.
"""

import math

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.cli import main
from decalmaps.core import limits, options, shapes
from decalmaps.core.options import OPTIONS
from decalmaps.scene.spec import parse_spec


def bad_values(opt):
    """(what, value) pairs the option must refuse, from its declaration."""
    out = [("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("text", "1"), ("bool", True)]
    lo, hi = opt.low, opt.high
    if lo is not None:
        out.append(("below min", lo if opt.lo_open else lo - max(1.0, abs(lo))))
    if hi is not None:
        out.append(("above max", hi if opt.hi_open else hi + max(1.0, abs(hi))))
    if opt.type is int:
        inside = good_value(opt)
        out.append(("fraction", inside + 0.5))
    return out


def good_value(opt):
    """A value well inside the range (the default where there is one)."""
    if opt.default is not None:
        return opt.default
    lo, hi = opt.low, opt.high
    v = 1.0 if lo is None else (lo + 1.0 if hi is None or hi > lo + 1.0 else (lo + hi) / 2)
    return int(math.ceil(v)) if opt.type is int else v


ALL = [(owner, name) for owner, table in OPTIONS.items() for name in table]
CASES = [(owner, name, what, value) for owner, name in ALL for what, value in bad_values(OPTIONS[owner][name])]


def test_the_table_is_sane():
    for owner, name in ALL:
        opt = OPTIONS[owner][name]
        assert opt.type in (int, float), (owner, name)
        if opt.low is not None and opt.high is not None:
            assert opt.low < opt.high, (owner, name)
        assert opt.check(good_value(opt)) is not None or opt.optional
        if opt.optional:
            assert opt.check(None) is None


@pytest.mark.parametrize("owner, name, what, value", CASES, ids=[f"{c[0]}.{c[1]}-{c[2]}" for c in CASES])
def test_every_declared_option_refuses_nonsense(owner, name, what, value):
    opt = OPTIONS[owner][name]
    with pytest.raises(dm.DecalmapsError, match=name):
        opt.check(value)


# ---------------------------------------------------------------------- the Python API
_SURF = shapes.icosphere(subdivisions=1)


def _api(owner, name, value):
    """Build the object ``owner`` with option ``name`` set to ``value`` (None: no such face)."""
    pts = _SURF.vertices[:3]
    if owner == "DecalLayer":
        return dm.DecalLayer("disc", **{name: value})
    if owner == "PointLayer":
        return dm.PointLayer(pts, **{name: value})
    if owner == "LabelLayer":
        return dm.LabelLayer(["a", "b", "c"], at=pts, **{name: value})
    if owner == "ColormapLayer":
        return dm.ColormapLayer("h", **{name: value})
    if owner == "ImageLayer":
        return dm.ImageLayer(np.zeros((4, 4, 4), np.uint8), **{name: value})
    if owner == "Lens":
        kw = {"center": (10.0, 10.0), "radius": 20.0}
        kw[name] = (value, 10.0) if name == "center" else value
        return dm.Lens(kw.pop("center"), kw.pop("radius"), **kw)
    if owner == "Part":
        kw = {"radius": 0.1, "sides": 8, name: value}
        return shapes.tube([[0, 0, 0], [0, 0, 1.0]], **kw)
    return None


API_CASES = [
    c
    for c in CASES
    if c[0] in ("DecalLayer", "PointLayer", "LabelLayer", "ColormapLayer", "ImageLayer", "Lens", "Part")
]


@pytest.mark.parametrize("owner, name, what, value", API_CASES, ids=[f"{c[0]}.{c[1]}-{c[2]}" for c in API_CASES])
def test_the_api_refuses_what_the_table_refuses(owner, name, what, value):
    with pytest.raises(dm.DecalmapsError, match=name):
        _api(owner, name, value)


@pytest.mark.parametrize(
    "owner", ["DecalLayer", "PointLayer", "LabelLayer", "ColormapLayer", "ImageLayer", "Lens", "Part"]
)
def test_the_api_accepts_values_inside_the_range(owner):
    for name, opt in OPTIONS[owner].items():
        v = good_value(opt)
        obj = _api(owner, name, v)
        got = getattr(obj, name, None) if owner != "Part" else None
        if got is not None and name != "center":
            assert np.all(np.asarray(got) == v), (owner, name, got, v)


def test_an_assignment_is_checked_like_the_constructor():
    layer = dm.DecalLayer("disc")
    with pytest.raises(dm.DecalmapsError, match="quad_offset"):
        layer.quad_offset = 1e30
    lens = dm.Lens((10, 10), 5)
    with pytest.raises(dm.DecalmapsError, match="Lens radius"):
        lens.radius = math.nan
    assert lens.radius == 5


# ---------------------------------------------------------------------- the spec
_SPEC_FIELD = {  # owner -> (how to put a field into a spec, the spec model's field names)
    "ColormapLayer": lambda f: {"layers": [{"type": "colormap", "scalars": "h", **f}]},
    "DecalLayer": lambda f: {"layers": [{"type": "decals", "decals": ["disc"], **f}]},
    "PointLayer": lambda f: {"layers": [{"type": "points", "points": [[0, 0, 1.0]], **f}]},
    "LabelLayer": lambda f: {"layers": [{"type": "labels", "texts": ["a"], "points": [[0, 0, 1.0]], **f}]},
    "ImageLayer": lambda f: {"layers": [{"type": "image", "image": "x.png", **f}]},
    "Lens": lambda f: {"lenses": [{"center": [10.0, 10.0], "radius": 5.0, **f}]},
    "Part": lambda f: {"parts": [{"tube": {"path": [[0, 0, 0], [0, 0, 1.0]], "radius": 0.1, **f}}]},
    "camera": lambda f: {"camera": f},
    "render": lambda f: {"render": f},
}
_SPEC_MODEL = {
    "ColormapLayer": "ColormapSpec",
    "DecalLayer": "DecalSpec",
    "PointLayer": "PointSpec",
    "LabelLayer": "LabelSpec",
    "ImageLayer": "ImageSpec",
    "Lens": "LensSpec",
    "Part": "TubeSpec",
    "camera": "CameraSpec",
    "render": "RenderSpec",
}


def _spec_field(owner, name, value):
    from decalmaps.scene import spec as spec_module

    model = getattr(spec_module, _SPEC_MODEL[owner])
    if name == "coordinate":
        return {"position": [value, 0.0, 0.0]}
    if name == "center" and owner == "Lens":
        return {"center": [value, 10.0]}
    if name not in model.model_fields:
        return None
    return {name: value}


SPEC_CASES = [c for c in CASES if c[0] in _SPEC_FIELD and _spec_field(c[0], c[1], 0) is not None]


@pytest.mark.parametrize("owner, name, what, value", SPEC_CASES, ids=[f"{c[0]}.{c[1]}-{c[2]}" for c in SPEC_CASES])
def test_the_spec_refuses_what_the_table_refuses(owner, name, what, value):
    field = _spec_field(owner, name, value)
    data = {"surface": {"shape": "icosphere"}, **_SPEC_FIELD[owner](field)}
    with pytest.raises(dm.DecalmapsError) as err:
        parse_spec(data)
    assert name in str(err.value) or "position" in str(err.value), str(err.value)


def test_the_spec_accepts_values_inside_the_range():
    for owner, name, *_ in {c[:2]: c for c in SPEC_CASES}.values():
        opt = OPTIONS[owner][name]
        data = {"surface": {"shape": "icosphere"}, **_SPEC_FIELD[owner](_spec_field(owner, name, good_value(opt)))}
        parse_spec(data)


def test_the_spec_models_bounds_agree_with_the_table():
    """Where a spec field still carries its own bound (pydantic's ge/gt/le/lt), it is never
    stricter than the table's: the table is the one source, the model may only repeat it."""
    from decalmaps.scene import spec as spec_module

    for owner, model_name in _SPEC_MODEL.items():
        model = getattr(spec_module, model_name)
        for name, opt in OPTIONS[owner].items():
            field = model.model_fields.get(name)
            if field is None:
                continue
            for m in field.metadata:
                for attr, bound in (("ge", opt.low), ("gt", opt.low), ("le", opt.high), ("lt", opt.high)):
                    if getattr(m, attr, None) is not None:
                        # never stricter than the table (it may be looser: the table checks too)
                        assert getattr(m, attr) <= bound if attr in ("ge", "gt") else getattr(m, attr) >= bound, (
                            owner,
                            name,
                            attr,
                        )


# ---------------------------------------------------------------------- the command line
CLI_CASES = [
    (cmd, dest, owner, name, what, "abc" if what == "text" else value)
    for (cmd, dest), (owner, name) in options.CLI.items()
    if cmd in ("render", "animate")
    for what, value in bad_values(OPTIONS[owner][name])
    if what != "bool"  # the command line has no bools, only words
]


@pytest.mark.parametrize(
    "cmd, dest, owner, name, what, value", CLI_CASES, ids=[f"{c[0]}--{c[1]}-{c[4]}" for c in CLI_CASES]
)
def test_the_command_line_refuses_what_the_table_refuses(capsys, tmp_path, cmd, dest, owner, name, what, value):
    target = tmp_path / ("out.gif" if cmd == "animate" else "out.png")
    argv = [cmd, "demo", "-o", str(target), f"--{dest.replace('_', '-')}", str(value)]
    try:
        code = main(argv)  # a number out of its range: one error line, exit 1
    except SystemExit as exit_:  # not a number at all: argparse's usage line, exit 2
        code = exit_.code
    assert code in (1, 2)
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert f"--{dest.replace('_', '-')}" in err and "Traceback" not in err, err
    assert not target.exists()


def test_the_command_line_accepts_values_inside_the_range():
    import argparse

    for (cmd, dest), (owner, name) in options.CLI.items():
        args = argparse.Namespace(**{dest: good_value(OPTIONS[owner][name])})
        assert options.cli_errors(cmd, args) == [], (cmd, dest)


# ---------------------------------------------------------------------- the limits themselves
def test_a_limit_is_read_when_checked_so_a_program_may_raise_it(monkeypatch):
    with pytest.raises(dm.DecalmapsError, match="DECALMAPS_MAX_PIXELS raises it"):
        dm.Lens((0, 0), 1e5)
    monkeypatch.setattr(limits, "MAX_PIXELS", 1e6)
    assert dm.Lens((0, 0), 1e5).radius == 1e5


def test_a_limit_from_the_environment_is_checked(monkeypatch):
    monkeypatch.setenv("DECALMAPS_MAX_TUBE_SIDES", "4096")
    assert limits._limit("MAX_TUBE_SIDES", 1024) == 4096
    for bad in ("lots", "nan", "-1", "inf"):
        monkeypatch.setenv("DECALMAPS_MAX_TUBE_SIDES", bad)
        with pytest.raises(dm.DecalmapsError, match="DECALMAPS_MAX_TUBE_SIDES"):
            limits._limit("MAX_TUBE_SIDES", 1024)
