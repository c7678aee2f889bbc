"""Every public name has a docstring with a summary line (the site's API reference is built from
them), and a doctest skipped with ``+SKIP`` says why, in the sentence before it."""

import inspect
import re
from pathlib import Path

import pytest

import decalmaps as dm

SRC = Path(dm.__file__).parent
#: the sentence that must precede a skipped doctest (the reason follows the colon)
REASON = "Not run in the tests:"


def _summary(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    return doc.strip().split("\n", 1)[0].strip()


def public_members(cls):
    """(name, function or property) of the public methods and properties a class defines itself."""
    for name, v in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(v, (staticmethod, classmethod)):
            v = v.__func__
        if isinstance(v, property) or inspect.isfunction(v):
            yield name, v


def undocumented() -> list[str]:
    missing = []
    for name in dm.__all__:
        obj = getattr(dm, name)
        if not _summary(obj):
            missing.append(name)
        if inspect.isclass(obj):
            missing += [f"{name}.{m}" for m, v in public_members(obj) if not _summary(v)]
        elif inspect.ismodule(obj):
            for m in getattr(obj, "__all__", []):
                v = getattr(obj, m)
                if (inspect.isfunction(v) or inspect.isclass(v)) and not _summary(v):
                    missing.append(f"{name}.{m}")
    return missing


def test_every_public_name_has_a_summary():
    assert undocumented() == [], "public names without a docstring summary line"


def without_parameters() -> list[str]:
    """Public functions and classes of ``decalmaps`` that take arguments but whose docstring has no
    numpydoc Parameters (or, for data classes, Attributes) section."""
    missing = []
    for name in dm.__all__:
        obj = getattr(dm, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)) or issubclass_exception(obj):
            continue
        params = [p for p in inspect.signature(obj).parameters if p != "self"]
        doc = inspect.getdoc(obj) or ""
        if params and not re.search(r"^(Parameters|Attributes)\n-{3,}$", doc, flags=re.M):
            missing.append(name)
    return missing


def issubclass_exception(obj) -> bool:
    return inspect.isclass(obj) and issubclass(obj, BaseException)


def test_every_public_function_and_class_has_parameters():
    assert without_parameters() == []


def test_the_check_sees_a_missing_docstring(monkeypatch):
    def no_doc():
        pass

    class Documented:
        """A class."""

        def method(self):
            pass

    monkeypatch.setattr(dm, "no_doc", no_doc, raising=False)
    monkeypatch.setattr(dm, "Documented", Documented, raising=False)
    monkeypatch.setattr(dm, "__all__", [*dm.__all__, "no_doc", "Documented"])
    assert undocumented() == ["no_doc", "Documented.method"]
    assert without_parameters() == []  # neither takes an argument

    def takes(x):
        """Summary only."""

    monkeypatch.setattr(dm, "takes", takes, raising=False)
    monkeypatch.setattr(dm, "__all__", [*dm.__all__, "takes"])
    assert without_parameters() == ["takes"]


def _skips_without_reason(text: str) -> list[int]:
    """Line numbers of ``+SKIP`` doctest lines whose example block is not preceded by a paragraph
    containing REASON."""
    lines = text.splitlines()
    bad = []
    for i, line in enumerate(lines):
        if "doctest: +SKIP" not in line:
            continue
        j = i
        while j > 0 and lines[j - 1].strip().startswith((">>>", "...")):
            j -= 1
        while j > 0 and not lines[j - 1].strip():
            j -= 1
        para = []
        while j > 0 and lines[j - 1].strip() and not lines[j - 1].strip().startswith(">>>"):
            para.insert(0, lines[j - 1].strip())
            j -= 1
        if not re.search(re.escape(REASON) + r"\s*\S", " ".join(para)):
            bad.append(i + 1)
    return bad


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_every_skipped_doctest_says_why(path):
    assert _skips_without_reason(path.read_text()) == []


def test_the_reason_check_sees_a_bare_skip():
    ok = f"    {REASON} it opens a window.\n\n    >>> show()  # doctest: +SKIP\n"
    bare = "    Examples\n    --------\n    >>> x = 1\n    >>> show()  # doctest: +SKIP\n"
    assert _skips_without_reason(ok) == []
    assert _skips_without_reason(bare) == [4]


def test_every_public_name_is_in_the_api_reference():
    """docs/api.rst lists every name of decalmaps.__all__ (the site's build fails otherwise; this
    says so in make test, before the site is built)."""
    api = (Path(__file__).parents[1] / "docs" / "api.rst").read_text()
    listed = set(re.findall(r"^\.\. auto\w+:: (?:decalmaps\.)?(\w+)", api, flags=re.M))
    assert sorted(set(dm.__all__) - listed) == []
