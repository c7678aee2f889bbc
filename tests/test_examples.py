"""Every example runs and writes its image."""

import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(ctx, script, tmp_path):
    import os

    if "Needs: DECALMAPS_DATA" in script.read_text() and not os.environ.get("DECALMAPS_DATA"):
        pytest.skip("this example reads real data from DECALMAPS_DATA")
    out = tmp_path / f"{script.stem}.png"
    res = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert Image.open(out).size[0] > 100
