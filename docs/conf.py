"""Sphinx configuration of the decalmaps site (``make docs``; docs/getting-started.md).

The Markdown pages of docs/ are the user guide (MyST), the API reference comes from the
docstrings of ``decalmaps.__all__`` (autodoc + numpydoc, docs/api.rst) and the gallery from
examples/*.py (sphinx-gallery): every example runs at build time and its PNG (the script's first
argument) is the picture. Examples whose data are absent (their ``Data:`` line; see
tests/test_examples.py, which skips them the same way) are shown with their code and the
committed picture of docs/images/, and a note, instead of failing the build.
``DECALMAPS_DOCS_QUICK=1`` runs only the examples that need no downloaded data (what CI builds).
"""

import importlib.util
import os
import re
import shutil
import time
from pathlib import Path

import decalmaps
from decalmaps.research.datasets import data_path

HERE = Path(__file__).parent
ROOT = HERE.parent
EXAMPLES = ROOT / "examples"
GALLERY = HERE / "auto_examples"
#: where the examples write their PNG (their first argument) and exported pages
OUT = GALLERY / "_out"
SCENES = GALLERY / "_scenes"
#: examples whose scene is also embedded as its exported WebGPU page (small enough to inline)
EMBED = {"quickstart"}
QUICK = os.environ.get("DECALMAPS_DOCS_QUICK", "") not in ("", "0")

project = "decalmaps"
author = "the decalmaps authors"
copyright = "the decalmaps authors"
release = version = decalmaps.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "auto_examples/_out", "auto_examples/_scenes", "pages", "**.ipynb", "**/*.py.md5"]
html_theme = "furo"
html_title = f"decalmaps {release}"
html_static_path = []
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]
# the pages' code blocks are shell sessions, TOML and Python; an unknown lexer is not worth a failed build
highlight_language = "text"
# the gallery's configuration holds functions (its scraper, argv, reset), which Sphinx cannot
# pickle into its environment cache; the cost is a full re-read on every build
suppress_warnings = ["config.cache"]

autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters sections say the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

_DATA_LINE = re.compile(r"^Data: (.*?)(?:\(|$)", flags=re.M | re.S)


def _not_run(script: Path) -> str:
    """Why an example is not run in this build ("" if it is): its data files or the reservoir
    extra are absent, or the build is quick and the example needs data."""
    text = script.read_text()
    m = _DATA_LINE.search(text)
    names = re.findall(r"[\w.-]+/[\w./-]+", m.group(1)) if m else []
    if QUICK and names:
        return "this quick build (``DECALMAPS_DOCS_QUICK``) runs only the examples that need no downloaded data"
    missing = []
    for name in names:
        try:
            data_path(name, download=False)
        except decalmaps.DecalmapsError:
            missing.append(f"``{name}``")
    if "reservoir extra" in text:
        missing += [f"the ``{mod}`` module" for mod in ("xtgeo", "resfo") if importlib.util.find_spec(mod) is None]
    if missing:
        return f"this machine lacks {', '.join(missing)} (``decalmaps data fetch``; docs/data.md)"
    return ""


SKIPPED = {p.stem: _not_run(p) for p in sorted(EXAMPLES.glob("*.py"))}
SKIPPED = {k: v for k, v in SKIPPED.items() if v}
RUN = [p.stem for p in sorted(EXAMPLES.glob("*.py")) if p.stem not in SKIPPED]


def _argv(gallery_conf, script_vars):
    """The example's command line: its PNG into the gallery's output folder."""
    return [str(OUT / (Path(script_vars["src_file"]).stem + ".png"))]


_seen: dict = {}


def _png_scraper(block, block_vars, gallery_conf):
    """The PNG an example wrote (its first argument), once, after the code block that wrote it;
    for the examples in EMBED also its scene's exported page, shown in an iframe below it."""
    from sphinx_gallery.scrapers import figure_rst

    stem = Path(block_vars["src_file"]).stem
    png = OUT / f"{stem}.png"
    if not png.exists() or _seen.get(stem) == png.stat().st_mtime:
        return ""
    _seen[stem] = png.stat().st_mtime
    target = Path(next(block_vars["image_path_iterator"]))
    shutil.copyfile(png, target)
    rst = figure_rst([str(target)], gallery_conf["src_dir"])
    scene = block_vars["example_globals"].get("scene")
    if stem in EMBED and scene is not None:
        from PIL import Image

        w, h = Image.open(png).size
        SCENES.mkdir(parents=True, exist_ok=True)
        scene.to_html(SCENES / f"{stem}.html", width=w, height=h, title=stem)
        rst += _iframe(f"../scenes/{stem}.html", w, h)
    return rst


def _iframe(src: str, w: int, h: int) -> str:
    return (
        "\n\nThe same scene as a web page drawn by the browser's WebGPU (drag to orbit, wheel to zoom, click to"
        " pick; where the browser has no WebGPU the page shows the picture above):\n\n"
        ".. raw:: html\n\n"
        f'   <iframe src="{src}" width="100%" style="aspect-ratio: {w} / {h + 200}; border: 0" loading="lazy"'
        f' title="interactive scene"></iframe>\n\n'
    )


def _reset(gallery_conf, fname):
    """Each example starts from a clean output file, so a stale PNG is never shown as its picture."""
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / (Path(fname).stem + ".png")).unlink(missing_ok=True)


sphinx_gallery_conf = {
    "examples_dirs": str(EXAMPLES),
    "gallery_dirs": str(GALLERY),
    "filename_pattern": "/(" + "|".join(map(re.escape, RUN)) + r")\.py$" if RUN else r"^$",
    "ignore_pattern": r"__init__\.py",
    "reset_argv": _argv,
    "reset_modules": (_reset,),
    "image_scrapers": (_png_scraper,),
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "show_memory": False,
    "min_reported_time": 0,
    "copyfile_regex": "",
    "abort_on_example_error": False,
    "only_warn_on_example_error": False,
}


def _ensure_title(app, docname, source):
    """An example whose docstring starts without an rst title (``Title`` over ``=====``) gets
    one from its first line, up to a colon: a page needs a title in the site's contents."""
    stem = docname.rsplit("/", 1)[-1]
    label = f".. _sphx_glr_auto_examples_{stem}.py:\n\n"
    text = source[0]
    at = text.find(label)
    if not docname.startswith("auto_examples/") or at < 0:
        return
    at += len(label)
    first, _, rest = text[at:].partition("\n")
    if re.match(r"[=\-~^\"']{3,}\s*$", rest.split("\n", 1)[0]):
        return
    title = first.split(": ", 1)[0].strip().rstrip(".") or stem
    source[0] = text[:at] + f"{title}\n{'=' * len(title)}\n\n" + text[at:]


def _note_skipped(app, docname, source):
    """A note on the page of an example that was not run, with the picture it makes."""
    stem = docname.rsplit("/", 1)[-1]
    if not docname.startswith("auto_examples/") or stem not in SKIPPED:
        return
    committed = (HERE / "images" / f"{stem}.png").exists()
    note = f"\n.. note::\n\n   Not run in this build of the site: {SKIPPED[stem]}." + (
        f" The picture is the one committed in docs/images/.\n\n.. image:: /images/{stem}.png\n   :alt: {stem}\n\n"
        if committed
        else "\n\n"
    )
    text = source[0]
    title = re.search(r"^(.+)\n(=+)\n", text, flags=re.M)
    at = title.end() if title else 0
    source[0] = text[:at] + note + text[at:]


_PAGE_LINK = re.compile(r"\[([^\]]+)\]\((pages/[\w.-]+\.html)\)")


def _page_links(app, docname, source):
    """Links to exported pages (docs/pages/*.html, copied beside the site by _copy_pages) as plain
    HTML links: they are neither documents nor downloads, and the case studies' pages exist only
    where they were generated (docs/case-studies.md)."""
    source[0] = _PAGE_LINK.sub(lambda m: f'<a href="{m.group(2)}">{m.group(1)}</a>', source[0])


def _thumbnails(app):
    """The committed pictures as the gallery thumbnails of the examples not run (runs after
    sphinx-gallery's own builder-inited handler, which wrote its placeholder)."""
    from sphinx_gallery.utils import scale_image

    size = app.config.sphinx_gallery_conf.get("thumbnail_size", (400, 280))
    for stem in SKIPPED:
        picture = HERE / "images" / f"{stem}.png"
        if picture.exists():
            scale_image(picture, GALLERY / "images" / "thumb" / f"sphx_glr_{stem}_thumb.png", *size)


def _check_api(app):
    """Every public name is in the API reference (a new one fails the build until it is added)."""
    text = (HERE / "api.rst").read_text()
    listed = set(re.findall(r"^\.\. auto(?:class|function|module|data|exception):: (?:decalmaps\.)?(\w+)", text, flags=re.M))
    for name in sorted(set(decalmaps.__all__) - listed):
        from sphinx.util import logging

        logging.getLogger(__name__).warning(f"decalmaps.{name} is public but not in docs/api.rst")


def _copy_pages(app, exc):
    """The committed and generated exported pages (docs/pages/) and the gallery's scenes, beside the site."""
    if exc is not None or app.builder.format != "html":
        return
    for src, dst in ((HERE / "pages", "pages"), (SCENES, "scenes")):
        if src.is_dir():
            shutil.copytree(src, Path(app.outdir) / dst, dirs_exist_ok=True)


def setup(app):
    app.connect("source-read", _ensure_title)
    app.connect("source-read", _note_skipped)
    app.connect("source-read", _page_links)
    app.connect("builder-inited", _check_api)
    app.connect("builder-inited", _thumbnails)
    app.connect("build-finished", _copy_pages)
    app.connect("build-finished", lambda app, exc: print(f"site built in {time.perf_counter() - _T0:.0f} s"))


_T0 = time.perf_counter()
