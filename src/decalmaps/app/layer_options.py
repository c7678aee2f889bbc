"""A layer kind's command-line options, generated from its declaration (core/options.py).

Each option of ``LAYER_OPTIONS[owner]`` reachable from the command line becomes one argparse
option, ``--NAME`` (or ``--FLAG`` where the declaration names one: ``--decal-opacity``), read
according to its form; :func:`layer_from_args` turns the parsed values back into the layer's
spec table, so the command line, the spec and the API take the same options with the same
defaults. Every option defaults to None ("not given": the spec's default applies), switches
to False.
"""

from __future__ import annotations

from ..core.errors import DecalmapsError
from ..core.options import LAYER_OPTIONS, Option
from ..decals.placement import STRATEGIES

__all__ = ["add_layer_options", "layer_from_args", "cli_options", "NORMS"]

#: the scales a norm option takes
NORMS = "linear|log|symlog[:T]|power[:G]"

#: argparse keywords of each form (what is typed); the values are read back by _READ
_ARGUMENTS = {
    "images": {"metavar": "IMAGE,..."},
    "grid": {"nargs": 2, "type": int, "metavar": ("ROWS", "COLS")},
    "attribute": {"metavar": "NAME"},
    "attributes": {"metavar": "NAME[,NAME]"},
    "norm": {"metavar": NORMS},
    "norms": {"metavar": NORMS + "[,...]"},
    "range": {"nargs": 2, "type": float, "metavar": ("LO", "HI")},
    "ranges": {"nargs": 2, "type": float, "metavar": ("LO", "HI")},
    "colour": {},
    "cmap": {},
    "alpha": {"metavar": "ALPHA|NAME"},
    "spacing": {"metavar": "R|LO,HI"},
    "centers": {"metavar": "|".join(STRATEGIES) + "|FILE"},
    "orient": {"metavar": "random|NAME|X,Y,Z"},
    "zoom": {"type": float, "metavar": "EXPONENT"},
    "image": {"metavar": "FILE"},
    "uv": {"metavar": "latlon|FILE.npy"},
    "word": {"metavar": "WORD"},
}


def _split(text):  # one name (or scale), or two comma-separated
    parts = text.split(",")
    return parts[0] if len(parts) == 1 else parts


def _numbers(text, flag):
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise DecalmapsError(f"{flag}: expected numbers separated by commas, got {text!r}") from None
    return values[0] if len(values) == 1 else values


def _alpha(text, flag):
    try:
        return float(text)
    except ValueError:
        return text  # an attribute's name


def _orient(text, flag):
    if "," not in text:
        return text
    v = _numbers(text, flag)
    if not isinstance(v, list) or len(v) != 3:
        raise DecalmapsError(f"{flag}: expected three comma-separated numbers, got {text!r}")
    return v


#: a parsed value -> the spec's value, for the forms typed as text
_READ = {
    "images": lambda text, flag: text.split(","),
    "attributes": lambda text, flag: _split(text),
    "norms": lambda text, flag: _split(text),
    "alpha": _alpha,
    "spacing": _numbers,
    "orient": _orient,
}


def cli_options(owner: str) -> dict[str, Option]:
    """The options of ``owner`` the command line reaches, by argparse destination."""
    return {o.dest: o for o in LAYER_OPTIONS[owner].values() if "cli" in o.faces}


def _default_text(opt: Option) -> str:
    d = opt.default
    if d is None or opt.form in ("flag", "images"):
        return ""
    if isinstance(d, tuple):
        d = " ".join(f"{x:g}" for x in d)
    return f" (default {d:g})" if isinstance(d, float) else f" (default {d})"


def add_layer_options(group, owner: str, *, skip=()) -> None:
    """Add ``owner``'s command-line options to an argparse group, in their declaration's order
    (but those in ``skip``: another kind's group holds them, as the decal layer's does for the
    multiscale layer's mappings)."""
    for dest, opt in cli_options(owner).items():
        if dest in skip:
            continue
        flag = "--" + dest.replace("_", "-")
        help_ = opt.help + (f" ({opt.unit})" if opt.unit else "") + _default_text(opt)
        if opt.form in ("flag", "halo"):
            # a switch; one whose default is None (automatic) stays None when not given
            group.add_argument(
                flag, dest=dest, action="store_true", default=None if opt.default is None else False, help=opt.help
            )
        elif opt.form == "number":
            group.add_argument(flag, dest=dest, type=opt.type, default=None, help=help_)
        elif opt.form == "choice" and any(isinstance(c, bool) for c in opt.choices):
            group.add_argument(flag, dest=dest, type=_on_off, choices=list(opt.choices), default=None, help=help_)
        elif opt.form == "choice":
            group.add_argument(flag, dest=dest, choices=list(opt.choices), default=None, help=help_)
        else:
            group.add_argument(flag, dest=dest, default=None, help=help_, **_ARGUMENTS[opt.form])


def _on_off(text: str):
    """A choice of True, False and words on the command line: on / off (or true / false)."""
    return {"on": True, "true": True, "off": False, "false": False}.get(text.lower(), text)


def layer_from_args(args, owner: str, tag: str) -> dict:
    """``owner``'s spec table (``type = tag``) from the parsed command line; options not given
    are left out (the spec's defaults apply)."""
    table = {"type": tag}
    for dest, opt in cli_options(owner).items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        if isinstance(value, str) and opt.form in _READ:
            value = _READ[opt.form](value, "--" + dest.replace("_", "-"))
        elif isinstance(value, tuple):
            value = list(value)
        table[opt.name] = value
    return table


if __name__ == "__main__":  # python -m decalmaps.app.layer_options docs/layers.md docs/architecture.md
    import sys
    from pathlib import Path

    from ..core.options import update_docs

    for name in sys.argv[1:]:  # the option tables of these pages regenerated from the declarations
        page = Path(name)
        page.write_text(update_docs(page.read_text(encoding="utf-8")), encoding="utf-8")
