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
import shutil
import socket
import tempfile
import time
from pathlib import Path

from .errors import DecalmapsError

__all__ = [
    "check_output",
    "atomic_write",
    "write_text",
    "write_error",
    "OutputError",
    "remove_stale_parts",
    "part_prefix",
]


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
        remove_stale_parts(p)
        fd, tmp = tempfile.mkstemp(prefix=part_prefix(p), suffix=".part", dir=p.parent)
    except OSError as exc:
        raise write_error(p, exc) from None
    try:
        try:
            with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())
            if p.exists():
                os.chmod(tmp, p.stat().st_mode & 0o7777)
            else:
                os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, p)
        except OSError as exc:  # a full disk, a quota, a vanished folder: one line, the target intact
            raise write_error(p, exc) from None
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


class OutputError(DecalmapsError):
    """A write failed; ``path`` and ``reason`` say where and why (the target is unchanged)."""

    def __init__(self, path, reason: str):
        super().__init__(f"cannot write {path} ({reason}); nothing there was changed")
        self.path, self.reason = path, reason


def write_error(path, exc: OSError) -> OutputError:
    """The one-line error of a failed write: the path and the operating system's reason."""
    if isinstance(exc, OutputError):
        return OutputError(path, exc.reason)
    lines = (exc.strerror or str(exc) or type(exc).__name__).strip().splitlines()
    return OutputError(path, lines[0] if lines else type(exc).__name__)


# A temporary file or folder beside a target is named ".NAME.PID@HOST.RANDOM.part", so a later
# run can tell its own leftovers (a run killed with SIGKILL, a power cut) from a live writer's.
_HOST = socket.gethostname().split(".")[0].replace("@", "")[:24] or "host"
#: a leftover without an owner we can ask (another machine's, on a shared folder) is stale
#: after this many seconds
STALE_AFTER = 7 * 24 * 3600.0


def part_prefix(target: Path) -> str:
    """The name prefix of this process's temporary files and folders beside ``target``."""
    return f".{target.name[:40]}.{os.getpid()}@{_HOST}."


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):  # alive, someone else's
        return True
    return True


def remove_stale_parts(target) -> list:
    """Remove the temporary files and folders a killed run left beside ``target``: only names of
    our own pattern for this target, and only when their process is gone (same machine) or they
    are older than :data:`STALE_AFTER` (another machine). A concurrent writer's are kept: its
    process is alive. Returns the paths removed; a leftover that cannot be removed is left."""
    target = Path(target)
    head = f".{target.name[:40]}."
    removed = []
    if target.parent.name.endswith(".part"):  # inside one of our temporary folders: nothing to do
        return removed
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return removed
    now = time.time()
    for entry in entries:
        name = entry.name
        if not (name.startswith(head) and name.endswith(".part")):
            continue
        owner = name[len(head) :].split(".", 1)[0]
        pid_text, at, host = owner.partition("@")
        try:
            age = now - entry.stat(follow_symlinks=False).st_mtime
        except OSError:
            continue
        if at and pid_text.isdigit() and host == _HOST:
            stale = not _pid_alive(int(pid_text)) and int(pid_text) != os.getpid()
        else:  # another machine's, or an older version's name without an owner
            stale = age > STALE_AFTER
        if not stale:
            continue
        try:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:
            pass
    return removed


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
