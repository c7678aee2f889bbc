"""LAS well logs: the reader against the numbers it was written from, its errors, and logs joined
to a trajectory along measured depth."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from decalmaps.core.las_io import read_las
from decalmaps.core.well_io import log_at, read_well


def write_las(path, curves, *, units=None, null=-999.25, well="W-1", wrap=False, version="2.0"):
    """A LAS file of ``curves`` (name -> values; the first is the index), NaN written as null."""
    names = list(curves)
    table = np.column_stack([curves[n] for n in names])
    units = units or {}
    lines = ["~VERSION INFORMATION", f"VERS. {version} : CWLS LAS", f"WRAP. {'YES' if wrap else 'NO'} : wrapped"]
    lines += ["~WELL INFORMATION", f"NULL. {null} : null value", f"WELL. {well} : name", "STEP.M 0 : step"]
    lines += ["~CURVE INFORMATION"] + [f"{n}.{units.get(n, '')}  : curve {n}" for n in names]
    lines += ["~PARAMETER", "BHT.DEGC 35.5 : bottom hole temperature", "~A"]
    for row in np.where(np.isnan(table), null, table):
        text = [f"{v:.10g}" for v in row]
        if wrap:  # the index alone on its line, then the rest two to a line
            lines.append(text[0])
            lines += [" ".join(text[k : k + 2]) for k in range(1, len(text), 2)]
        else:
            lines.append(" ".join(text))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("wrap", [False, True], ids=["unwrapped", "wrapped"])
def test_read_las_gives_back_what_was_written(tmp_path, seed, wrap):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 300))
    md = np.cumsum(rng.uniform(0.1, 2.0, n)) + 1000.0
    curves = {"DEPT": md[::-1] if rng.random() < 0.5 else md}  # logged downwards or upwards
    for name in ("GR", "RHOB", "NPHI"):
        v = rng.normal(size=n) * 50
        v[rng.random(n) < 0.1] = np.nan
        curves[name] = v
    order = np.argsort(curves["DEPT"])
    las = read_las(write_las(tmp_path / "a.las", curves, units={"DEPT": "M", "GR": "GAPI"}, wrap=wrap))
    assert las.index_name == "DEPT" and las.well == "W-1"
    assert np.allclose(las.index, curves["DEPT"][order], rtol=1e-9)
    for name in ("GR", "RHOB", "NPHI"):
        want = curves[name][order]
        assert np.array_equal(np.isnan(las.curves[name]), np.isnan(want)), name
        ok = ~np.isnan(want)
        assert np.allclose(las.curves[name][ok], want[ok], rtol=1e-9), (name, seed)
    assert las.units["GR"] == "GAPI" and las.units["RHOB"] == ""


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda t: t.split("~A")[0], "no ~A .data. section"),
        (lambda t: t[: t.rindex("\n", 0, len(t) - 1)] + " 7\n", "not a whole number of rows of 3 curves"),
        (lambda t: t.replace("~A\n1000", "~A\nabc"), "line 15: the ~A block holds something that is not a number"),
        (lambda t: t.replace("VERS. 2.0", "VERS. 3.0"), "LAS 3.0 is not read"),
        (lambda t: t.replace("GR. ", "DEPT. "), "curve 'DEPT' is listed twice"),
        (lambda t: t.replace("NULL. -999.25", "NULL. none"), "NULL value 'none' is not a number"),
        (lambda t: t.replace("~CURVE INFORMATION", "~CURVE INFORMATION\nthis is no header line"), "not a 'MNEM.UNIT"),
        (lambda t: t.replace("1001 ", "1000 ", 1), "repeats a depth"),
    ],
    ids=["no data", "truncated", "text", "LAS 3", "twice", "null", "bad line", "repeated depth"],
)
def test_bad_las_files_are_one_line_naming_the_file(tmp_path, mutate, message):
    good = write_las(tmp_path / "good.las", {"DEPT": [1000.0, 1001.0, 1002.0], "GR": [1, 2, 3], "SP": [4, 5, 6]})
    text = good.read_text()
    bad = tmp_path / "bad.las"
    bad.write_text(mutate(text))
    with pytest.raises(DecalmapsError, match=message) as err:
        read_las(bad)
    assert str(bad) in str(err.value) and "\n" not in str(err.value)


def test_missing_las_file(tmp_path):
    with pytest.raises(DecalmapsError, match="LAS file not found"):
        read_las(tmp_path / "nope.las")


def _trajectory(rng, n=60):
    md = np.linspace(0.0, 1500.0, n)
    tvd = 1500.0 * np.sin(np.linspace(0, np.pi / 2 * rng.uniform(0.5, 1.0), n)) + 10.0
    tvd = np.maximum.accumulate(tvd + np.arange(n) * 1e-3)
    x = 456000.0 + np.cumsum(rng.uniform(0, 5, n))
    y = 6780000.0 + np.cumsum(rng.uniform(0, 5, n))
    return md, x, y, tvd


def test_a_las_with_x_y_tvd_is_a_well(tmp_path, seed):
    rng = np.random.default_rng(seed)
    md, x, y, tvd = _trajectory(rng)
    gr = rng.uniform(0, 150, len(md))
    path = write_las(tmp_path / "w.las", {"MD": md, "X": x, "Y": y, "TVD": tvd, "GR": gr}, units={"GR": "GAPI"})
    w = read_well(path)
    assert w.name == "W-1" and list(w.logs) == ["GR"] and w.units == {"GR": "GAPI"}
    assert np.allclose(w.points(), np.column_stack([x, y, tvd])) and np.allclose(w.md, md)


def test_a_las_without_a_trajectory_says_how_to_join_it(tmp_path):
    path = write_las(tmp_path / "logs.las", {"DEPT": [1.0, 2.0], "GR": [1.0, 2.0]})
    with pytest.raises(DecalmapsError, match=r"needs its trajectory as curves .*logs='logs.las'.*\+logs.las"):
        read_well(path)


def test_las_logs_join_a_trajectory_along_measured_depth(tmp_path, seed):
    """The joined log is the LAS curve at every measured depth (linear in MD, so exact between
    samples); the trajectory and its own logs are unchanged at their depths; outside the LAS
    interval the joined log is undefined."""
    rng = np.random.default_rng(seed)
    md, x, y, tvd = _trajectory(rng)
    own = rng.uniform(0.05, 0.35, len(md))
    traj = write_las(tmp_path / "traj.las", {"MD": md, "X": x, "Y": y, "TVD": tvd, "PHIT": own})
    lo, hi = sorted(rng.uniform(100, 1400, 2))
    dept = np.arange(lo, hi, rng.uniform(0.1, 0.5))
    a, b = rng.normal(size=2)
    logs = write_las(tmp_path / "logs.las", {"DEPT": dept, "GR": a * dept + b, "PHIT": 0 * dept + 0.5})
    w = read_well(traj, logs=[logs])
    assert set(w.logs) == {"PHIT", "GR", "PHIT.las"}  # a name the well has comes in renamed
    probe = rng.uniform(dept[0], dept[-1], 200)
    assert np.allclose(log_at(w, "GR", probe), a * probe + b, rtol=1e-9, atol=1e-9)
    assert np.allclose(log_at(w, "PHIT", md), own)  # the well's own log at its own depths
    assert np.allclose(np.column_stack([np.interp(w.md, md, c) for c in (x, y, tvd)]), w.points())
    outside = rng.uniform(0, dept[0] - 1e-6, 20)
    assert np.isnan(log_at(w, "GR", outside)).all()


def test_las_depths_that_miss_the_well(tmp_path, seed):
    rng = np.random.default_rng(seed)
    md, x, y, tvd = _trajectory(rng)
    traj = write_las(tmp_path / "traj.las", {"MD": md, "X": x, "Y": y, "TVD": tvd})
    feet = write_las(tmp_path / "feet.las", {"DEPT": [6000.0, 6001.0], "GR": [1.0, 2.0]})
    with pytest.raises(DecalmapsError, match="miss well W-1's measured depths 0..1500"):
        read_well(traj, logs=feet)


def test_drogon_well_with_a_las_log_colours_its_tube(need, tmp_path, seed):
    """An RMS well from Drogon with a LAS file of a synthetic log: the tube's log is the LAS
    curve along measured depth, over the LAS file's interval."""
    pytest.importorskip("xtgeo")
    from decalmaps.scene.subsurface import well_parts

    rms = need("reservoir/drogon/55_33-A-1.rmswell")
    base = read_well(rms)
    rng = np.random.default_rng(seed)
    dept = np.arange(base.md[0] + 5.0, base.md[-1] - 5.0, 0.5)
    k = rng.uniform(0.5, 2.0)
    las = write_las(tmp_path / "a1.las", {"DEPT": dept, "GRX": k * dept})
    w = read_well(rms, logs=las)
    parts = well_parts(w, log="GRX", z_scale=5.0, radius=10.0)
    tube = parts[-1].surface
    md, values = tube["md"].values, tube["GRX"].values
    ok = np.isfinite(values)
    assert ok.mean() > 0.9
    assert np.allclose(values[ok], k * md[ok], rtol=1e-6)
    assert md[ok].min() == pytest.approx(dept[0]) and md[ok].max() == pytest.approx(dept[-1])


def test_a_spec_well_names_its_las_files():
    from decalmaps.scene.subsurface import _well_spec

    assert _well_spec("a.rmswell+b.las+c.las:GR:log") == {
        "file": "a.rmswell",
        "logs": ["b.las", "c.las"],
        "log": "GR",
        "norm": "log",
    }
    assert _well_spec("a.rmswell")["logs"] == []


def test_units_reach_the_legend_and_the_pick(tmp_path, seed):
    """A LAS curve's unit is the tube's attribute's: the legend's title and the pick say it."""
    import decalmaps as dm
    from decalmaps.app.legend import ColorBar, legend_items
    from decalmaps.scene.interaction import format_pick
    from decalmaps.scene.subsurface import well_parts

    rng = np.random.default_rng(seed)
    md, x, y, tvd = _trajectory(rng)
    gr = rng.uniform(10, 150, len(md))
    path = write_las(tmp_path / "w.las", {"MD": md, "X": x, "Y": y, "TVD": tvd, "GR": gr}, units={"GR": "GAPI"})
    part = well_parts(read_well(path), log="GR", radius=5.0)[-1]
    assert part.surface["GR"].unit == "GAPI"
    scene = dm.Scene(part.surface, layers=part.layers)
    assert [i.title for i in legend_items(scene) if isinstance(i, ColorBar)] == ["GR (GAPI)"]
    info = {"point": np.zeros(3), "face": 0, "values": {"GR": 42.5}, "decals": []}
    assert "GR = 42.5 GAPI" in format_pick(info, part.surface)
    with pytest.raises(DecalmapsError, match="units for 'nope': no such attribute"):
        part.surface.with_units({"nope": "m"})


def test_las_files_as_written_by_other_tools(tmp_path):
    """A byte-order mark, a free-text ~Other section and LAS 1.2's well name after the colon."""
    text = write_las(tmp_path / "a.las", {"DEPT": [1.0, 2.0], "GR": [3.0, 4.0]}).read_text()
    bom = tmp_path / "bom.las"
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert read_las(bom).curves["GR"].tolist() == [3.0, 4.0]
    other = tmp_path / "other.las"
    other.write_text(text.replace("~A", "~Other\nLogged by hand. No dots here\njust words\n~A"))
    assert read_las(other).curves["GR"].tolist() == [3.0, 4.0]
    v12 = tmp_path / "v12.las"
    v12.write_text(text.replace("VERS. 2.0", "VERS. 1.2").replace("WELL. W-1 : name", "WELL.  WELL: ANY ET AL A-1"))
    assert read_las(v12).well == "ANY ET AL A-1"


def test_two_las_runs_of_one_curve_both_join(tmp_path, seed):
    """Two logging runs with the same curve name over different depths: neither replaces the other."""
    rng = np.random.default_rng(seed)
    md, x, y, tvd = _trajectory(rng)
    traj = write_las(tmp_path / "t.las", {"MD": md, "X": x, "Y": y, "TVD": tvd, "GR": md * 0 + 1.0})
    run1 = write_las(tmp_path / "r1.las", {"DEPT": [100.0, 200.0], "GR": [5.0, 6.0]})
    run2 = write_las(tmp_path / "r2.las", {"DEPT": [700.0, 800.0], "GR": [7.0, 8.0]})
    w = read_well(traj, logs=[run1, run2])
    assert set(w.logs) == {"GR", "GR.las", "GR.las2"}
    assert log_at(w, "GR.las", [150.0])[0] == pytest.approx(5.5)
    assert log_at(w, "GR.las2", [750.0])[0] == pytest.approx(7.5)
