"""Scales against their formulas on fresh random data, and readable ticks."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from decalmaps.core.scales import Norm, format_value


@pytest.mark.parametrize("spec", ["linear", "log", "symlog", "symlog:0.05", "power:0.5", "power:2"])
def test_normalize_matches_formula_and_inverts(spec):
    rng = np.random.default_rng()
    n = Norm.parse(spec)
    lo, hi = (10 ** rng.uniform(-3, 0), 10 ** rng.uniform(1, 5)) if n.kind == "log" else sorted(rng.uniform(-50, 50, 2))
    x = rng.uniform(lo, hi, 500)
    if n.kind == "log":
        want = (np.log10(x) - np.log10(lo)) / (np.log10(hi) - np.log10(lo))
    elif n.kind == "symlog":
        f = lambda v: np.sign(v) * np.log10(1 + np.abs(v) / n.linthresh)  # noqa: E731
        want = (f(x) - f(lo)) / (f(hi) - f(lo))
    else:
        want = ((x - lo) / (hi - lo)) ** n.gamma
    t = n.normalize(x, lo, hi)
    np.testing.assert_allclose(t, want, atol=1e-12)
    np.testing.assert_allclose(n.inverse(t, lo, hi), x, rtol=1e-9, atol=1e-9 * (hi - lo))
    assert np.all(np.diff(n.normalize(np.sort(x), lo, hi)) >= 0)  # monotone
    assert np.isnan(n.normalize([np.nan], lo, hi)).all()
    assert n.normalize([lo - 1, hi + 1], lo, hi).tolist() == [0.0, 1.0]  # clipped
    assert Norm.parse(n.spec()) == n


def test_log_refuses_non_positive_naming_attribute_and_count():
    with pytest.raises(DecalmapsError, match=r"'PERMX' has 2 of 5 values <= 0"):
        Norm.parse("log").data_range([1.0, -2.0, 0.0, 5.0, np.nan, 3.0], None, "PERMX")
    assert Norm.parse("log").data_range([1.0, -2.0], (0.1, 10.0), "PERMX") == (0.1, 10.0)
    with pytest.raises(DecalmapsError, match="positive range"):
        Norm.parse("log").data_range([1.0], (0.0, 10.0), "PERMX")


@pytest.mark.parametrize("bad", ["logg", "log:2", "power:x", "power:-1", "symlog:0", 3, True])
def test_parse_refuses_nonsense(bad):
    with pytest.raises(DecalmapsError, match="norm"):
        Norm.parse(bad)


def test_ticks_read_as_people_write_them():
    assert Norm.parse("log").ticks(0.15, 10000)[1] == ["1", "10", "100", "1k", "10k"]
    assert Norm.parse("log").ticks(2, 30)[1] == ["2", "5", "10", "20"]
    assert Norm().ticks(0, 3333)[1] == ["0", "1k", "2k", "3k"]
    assert Norm().ticks(0.15, 0.31)[1] == ["0.15", "0.2", "0.25", "0.3"]
    assert "0" in Norm.parse("symlog").ticks(-500, 2000)[1]
    vals, labels = Norm().ticks(1234567, 1234569)
    assert len(set(labels)) == len(labels) == len(vals)  # neighbours told apart
    assert format_value(1.5e-5) == "1.5e-5" and format_value(-3) == "-3" and format_value(2.5e6) == "2.5M"


def test_ticks_inside_range_on_random_ranges():
    rng = np.random.default_rng()
    for _ in range(200):
        kind = rng.choice(["linear", "log", "symlog", "power:0.5"])
        n = Norm.parse(str(kind))
        lo = 10 ** rng.uniform(-4, 2) if n.kind == "log" else rng.uniform(-1e3, 1e3)
        hi = lo * 10 ** rng.uniform(0.01, 6) if n.kind == "log" else lo + 10 ** rng.uniform(-3, 4)
        vals, labels = n.ticks(lo, hi)
        assert 2 <= len(vals) <= 12 and len(labels) == len(vals)
        assert np.all((vals >= lo - 1e-9 * abs(lo)) & (vals <= hi + 1e-9 * abs(hi)))
