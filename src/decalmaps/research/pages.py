"""The case studies as shareable pages (docs/case-studies.md links them).

``python -m decalmaps.research.pages [NAME ...] [--out docs/pages]`` exports each case study's
scene (research/case_studies.py, from the public data in ``DECALMAPS_DATA``) with
:func:`decalmaps.app.export.export_html`. The pages embed the meshes and data they
draw, which the project does not commit (docs/data.md); docs/pages/ holds only the embedded demo's
page, and this command writes the others next to it (1 to 9 MB each).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

__all__ = ["PAGES", "export_pages"]

#: name -> (scene builder in research/case_studies.py, (width, height))
PAGES = {
    "earth": ("earth_scene", (1024, 1024)),
    "bunny": ("bunny_flow_scene", (960, 768)),
    "reservoir": ("reservoir_scene", (1024, 640)),
    "aneurysm": ("aneurysm_scene", (800, 1000)),
}


def export_pages(names=None, *, out="docs/pages") -> list[str]:
    """Export the named case studies (all by default) as ``OUT/NAME.html``; returns the paths."""
    from ..app.export import export_html
    from . import case_studies

    written = []
    for name in names or list(PAGES):
        if name not in PAGES:
            raise SystemExit(f"unknown page {name!r}; choose from {', '.join(PAGES)}")
        builder, (w, h) = PAGES[name]
        t0 = time.perf_counter()
        scene = getattr(case_studies, builder)()
        path = export_html(
            scene,
            Path(out) / f"{name}.html",
            width=w,
            height=h,
            title=f"decalmaps: {name}",
            credits=case_studies.CREDITS[name],
        )
        size = (
            sum(p.stat().st_size for p in Path(path).parent.glob("*") if p.is_file())
            if path.endswith("index.html")
            else Path(path).stat().st_size
        )
        print(f"wrote {path} ({size / 2**20:.1f} MB, {time.perf_counter() - t0:.0f} s)", flush=True)
        written.append(path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m decalmaps.research.pages", description=__doc__.splitlines()[0], allow_abbrev=False
    )
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"pages to write: {', '.join(PAGES)} (default all)")
    parser.add_argument("--out", default="docs/pages", help="output folder (default docs/pages)")
    args = parser.parse_args(argv)
    export_pages(args.names, out=args.out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
