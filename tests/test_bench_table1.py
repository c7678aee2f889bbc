"""Table 1's table states how it was measured (cores, lavapipe's threads, the load, the runs'
spread), leaves the cells of methods it did not time empty, and refuses a method it does not
know, without rendering anything."""

import pytest

from decalmaps import DecalmapsError
from decalmaps.research import bench


def _result(**row):
    base = {
        "decals": 50_000,
        "radius": 0.003,
        "resolution": [1280, 1024],
        "sublayers_overlap": 79,
        "sublayers_paper": 28,
        "split_s": 0.15,
        "ms_sublayers": None,
        "ms_direct": 812.0,
        "ms_raster": None,
        "floor_ms": 700.0,
        "speedup": bench._rounded(float("nan")),
        "speedup_raster": None,
        "direct_over_floor": 1.16,
        "direct_over_floor_runs": {"median": 1.16, "min": 1.05, "max": 1.31},
        "runs_ms": {"floor": {"median": 700.0, "min": 650.0, "max": 790.0}, "tiled": bench.spread([800, 812, 900])},
        "mem_sublayers_mb": None,
        "mem_direct_mb": 8.8,
        "mem_raster_mb": None,
    }
    base.update(row)
    machine = {"cpu": "Some CPU (2 cores)", "cores": 2, "lp_num_threads": "2", "load_average": [7.5, 8.0, 8.25]}
    machine["load_average_after"] = [6.0, 7.0, 8.0]
    return {
        "device": "llvmpipe",
        "resolution": [1280, 1024],
        "frame": "f",
        "radius": 0.003,
        "machine": machine,
        "rows": [base],
    }


def test_the_table_states_machine_spread_and_leaves_untimed_cells_empty():
    md = bench._table1_markdown(_result())
    assert "(2 cores)" in md and "LP_NUM_THREADS 2" in md
    assert "[7.5, 8.0, 8.25] before, [6.0, 7.0, 8.0] after" in md
    row = next(line for line in md.splitlines() if line.startswith("| 50,000 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[7:12] == ["-", "-", "700.0 (650-790)", "812.0 (800-900)", "1.16 (1.05-1.31)"]
    assert cells[12:15] == ["-", "-", "-"] and cells[15] == "8.8"
    timed = bench._table1_markdown(_result(ms_sublayers=2000.0, speedup=2.46, mem_sublayers_mb=423.1))
    assert "| 2000.0 |" in timed and "| 2.5x |" in timed and "| 423.1 |" in timed


def test_an_unknown_method_is_refused_by_name():
    with pytest.raises(DecalmapsError, match="'direkt'"):
        bench.table1(methods=("floor", "direkt"))
