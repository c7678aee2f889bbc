"""Files written safely: every output is checked before any work and written atomically.

:func:`check_output` is called before rendering: the folder must exist or be creatable and
writable, the path must not be a folder or a symbolic link (a link is never followed silently:
it could overwrite the file it points to), and the extension must be one the writer knows.
:func:`atomic_write` writes into a temporary file beside the target, flushes and fsyncs it, and
renames it over the target in one step, so an existing file is never truncated or replaced by a
failed or interrupted run (SIGINT, SIGTERM, a full disk): either the old file or the complete new
one is there, never a part.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import DecalmapsError

__all__ = ["check_output", "atomic_write", "write_text"]


def _first_existing(p: Path) -> Path:
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_output(path, *, suffixes=None, folder: bool = False, what: str = "output", probe: bool = True) -> Path:
    """Check that ``path`` can be written (``folder=True``: created and filled) before any work.

    Parameters
    ----------
    suffixes : iterable of str, optional
        The extensions the writer knows (lower case, with the dot); any when None.
    probe : bool
        Create and remove a file in the folder to prove it writable; a writer that is about to
        create its temporary file there anyway passes False.

    Examples
    --------
    >>> check_output("out/picture.png", suffixes=(".png",)).name
    'picture.png'
    """
    p = Path(os.fspath(path))
    if p.is_symlink():
        raise DecalmapsError(
            f"{what} {p} is a symbolic link; give the path it points to ({os.path.realpath(p)}) "
            "if that file is to be replaced"
        )
    if folder:
        if p.exists() and not p.is_dir():
            raise DecalmapsError(f"{what} {p} exists and is not a folder")
        base = p if p.exists() else _first_existing(p.parent)
    else:
        if p.is_dir():
            raise DecalmapsError(f"{what} {p} is a folder; give a file name such as {p / 'image.png'}")
        suffix = p.suffix.lower()
        if suffixes is not None and suffix not in suffixes:
            known = ", ".join(sorted(suffixes))
            raise DecalmapsError(
                f"{what} {p}: {'no extension' if not suffix else f'unknown extension {suffix!r}'}; use one of {known}"
            )
        if p.exists() and not p.is_file():
            raise DecalmapsError(f"{what} {p} exists and is not a regular file")
        base = _first_existing(p.parent)
    if not base.is_dir():
        raise DecalmapsError(f"{what} {p}: {base} is a file, not a folder")
    if not probe:
        return p
    try:  # a probe is the only test every file system answers truthfully (/proc, read-only mounts)
        fd, probe = tempfile.mkstemp(prefix=".decalmaps-probe-", dir=base)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise DecalmapsError(f"{what} {p}: cannot write in {base} ({exc.strerror})") from None
    return p


@contextlib.contextmanager
def atomic_write(path, mode: str = "wb"):
    """A file object whose content replaces ``path`` only when the ``with`` block completes.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_write(target, "w") as fh:
    ...     _ = fh.write("hello")
    >>> target.read_text()
    'hello'
    """
    p = check_output(path, probe=False)  # the temporary file below proves the folder writable
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name[:40]}.", suffix=".part", dir=p.parent)
    except OSError as exc:
        raise DecalmapsError(f"cannot write {p} ({exc.strerror})") from None
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if p.exists():
            os.chmod(tmp, p.stat().st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        try:
            os.replace(tmp, p)
        except OSError as exc:
            raise DecalmapsError(f"cannot write {p} ({exc.strerror})") from None
        tmp = None
        with contextlib.suppress(OSError):  # make the rename itself durable where the OS allows
            dfd = os.open(p.parent, os.O_RDONLY)
            try:
                os.fsync(dfd)
            finally:
                os.close(dfd)
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
