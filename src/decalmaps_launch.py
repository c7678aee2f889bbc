"""The ``decalmaps`` command's first code: signal handling installed before the package is
imported, so an interrupt even during start-up ends with one line and the conventional exit code
(130 for SIGINT, 143 for SIGTERM), never a traceback. Outside the package on purpose: importing
any part of ``decalmaps`` first imports numpy and the rest of it.

During the imports a signal is only noted (raising inside an extension's initialisation would
turn it into that extension's error) and acted on once they are done; from then on SIGINT raises
KeyboardInterrupt and SIGTERM the package's ``Terminated`` (``decalmaps.core.errors``), which the
command line catches after its files are cleaned up. The launcher imports the package; the
package never imports the launcher.
"""

import signal
import sys

_MESSAGES = {signal.SIGINT: ("interrupted", 130), signal.SIGTERM: ("terminated", 143)}


def _stop(signum) -> int:
    word, code = _MESSAGES[signum]
    print(f"decalmaps: {word}; no output was changed", file=sys.stderr)
    return code


def run(argv=None) -> int:
    pending = []
    for s in _MESSAGES:
        signal.signal(s, lambda signum, frame: pending.append(signum))
    from decalmaps.app.cli import main
    from decalmaps.core.errors import Terminated

    def on_sigterm(signum, frame):
        raise Terminated()

    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, on_sigterm)
        if pending:
            return _stop(pending[0])
        return main(argv)
    except KeyboardInterrupt:
        return _stop(signal.SIGINT)
    except Terminated:
        return _stop(signal.SIGTERM)


def console() -> None:
    code = run()
    if code in (130, 143):
        # an interrupt can stop a JIT compilation (numba's llvmlite) half way: its objects'
        # finalizers would then print "Exception ignored ... Traceback" at interpreter exit. The
        # command has cleaned up its files and said its one line; end without running them.
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
