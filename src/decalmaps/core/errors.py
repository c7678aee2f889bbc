"""The one exception type users catch.

Every check on user input raises :class:`DecalmapsError`, a ``ValueError`` subclass, with a
message that names the argument, field, file or value at fault. Deep errors from numpy or wgpu
are never the first thing a user sees for bad input.
"""

from __future__ import annotations


class DecalmapsError(ValueError):
    """Invalid input to decalmaps; the message names what is wrong."""


class NoGPUError(RuntimeError):
    """No usable GPU adapter (not even a software one such as lavapipe) was found."""


class Terminated(BaseException):
    """SIGTERM, raised where the program is, so that files being written are cleaned up (the
    command line catches it and exits 143; a BaseException, like KeyboardInterrupt, so no
    ``except Exception`` swallows it)."""
