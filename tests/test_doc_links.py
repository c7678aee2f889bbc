"""Every relative link of the README and docs/ names a file that exists and, with ``#anchor``, a
heading that the site gives that anchor.

The site is built with warnings as errors (``make docs`` in CI), so a heading renamed without its
links fails there, after the whole suite; this test finds it in a second. The anchors follow
MyST's rule (docs/conf.py: ``myst_heading_anchors = 3``): headings of level 1 to 3, lower case,
punctuation dropped, spaces as hyphens.
"""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
HEADING_LEVELS = 3
#: folders of docs/ that the build writes (the gallery, the exported pages): links into them resolve there
GENERATED = ("auto_examples/", "pages/")
LINK = re.compile(r"\]\(([^)\s]+)\)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~|:::)")


def pages():
    skip = {"_build", "auto_examples", "pages"}
    found = [ROOT / "README.md"]
    for path in sorted(DOCS.rglob("*.md")):
        if not skip.intersection(path.relative_to(DOCS).parts):
            found.append(path)
    return found


def slug(title):
    title = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", title)  # a link in a heading: its text
    title = title.strip().lower().replace(" ", "-")
    return re.sub(r"[^\w\- ]", "", title)


def body_lines(path):
    """The page's lines outside fenced blocks (a ``# comment`` in a shell block is no heading)."""
    fenced = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line


def anchors(path):
    found = set()
    for _, line in body_lines(path):
        match = HEADING.match(line)
        if match and len(match.group(1)) <= HEADING_LEVELS:
            found.add(slug(match.group(2)))
    return found


def links(path):
    for number, line in body_lines(path):
        line = re.sub(r"`[^`]*`", "", line)  # code spans hold example syntax, not links
        for target in LINK.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
                continue  # a URL, mailto: or a site-absolute path
            yield number, target


def test_the_anchor_rule_matches_myst():
    assert slug("Every layer's options, declared once") == "every-layers-options-declared-once"
    assert slug("Draped images: `dm.ImageLayer`") == "draped-images-dmimagelayer"
    assert slug("Scales: linear, log, symlog, power for every data mapping") == (
        "scales-linear-log-symlog-power-for-every-data-mapping"
    )


def test_a_renamed_heading_is_found(tmp_path):
    page = tmp_path / "a.md"
    page.write_text("# A page\n\n## Old name\n\n```sh\n# not a heading\n```\n", encoding="utf-8")
    assert anchors(page) == {"a-page", "old-name"}


@pytest.mark.parametrize("page", pages(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    broken = []
    for number, target in links(page):
        file_part, _, anchor = target.partition("#")
        if page.parent == DOCS and file_part.startswith(GENERATED):
            continue
        linked = (page.parent / file_part).resolve() if file_part else page
        if not linked.exists():
            broken.append(
                f"line {number}: {target} (no file {linked.relative_to(ROOT) if linked.is_relative_to(ROOT) else linked})"
            )
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked):
            broken.append(f"line {number}: {target} (no heading of {linked.name} has the anchor #{anchor})")
    assert not broken, f"{page.relative_to(ROOT)}: " + "; ".join(broken)
