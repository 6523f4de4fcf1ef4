"""The ``wheelsim`` script's entry point, outside the package on purpose.

``import wheelsim`` loads numpy and pydantic (about 0.2 s). A Ctrl-C, SIGTERM or SIGHUP in
that time would print a Python traceback from inside an import, so the signal handlers are
installed here first, before the package is imported; :func:`wheelsim.cli.main` then installs
its own. This module imports nothing of wheelsim's at load time.
"""

from __future__ import annotations

import os
import signal
import sys

_STOPPING: list[int] = []
"""The signal being reported (empty until one comes)."""


def _stop(signum: int, frame: object) -> None:
    if _STOPPING:  # a second signal while the first is reported: one message, the first's exit code
        return
    _STOPPING.append(signum)
    raise KeyboardInterrupt(signum)


def main() -> None:
    """Run the command line; an interruption while it loads ends quietly (exit 128 + signal)."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _stop)
    # pydantic looks for plugins (observability hooks) by scanning every installed package's
    # entry points when the first model is built: 5-9 ms with the test venv's 74 packages,
    # more in a big environment, for hooks the command line never uses. Set
    # PYDANTIC_DISABLE_PLUGINS= (empty) to have them loaded.
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    try:
        from wheelsim.cli import main as cli_main

        cli_main()  # installs its own handlers first thing; a KeyboardInterrupt here is from ours, before that
    except KeyboardInterrupt as exc:
        signum = exc.args[0] if exc.args and isinstance(exc.args[0], int) else int(signal.SIGINT)
        # the interpreter's shutdown restores the default actions: a signal then would kill us
        signal.pthread_sigmask(signal.SIG_BLOCK, (signal.SIGINT, signal.SIGTERM, signal.SIGHUP))
        try:
            sys.stderr.write(f"wheelsim: interrupted ({signal.Signals(signum).name}) while starting; "
                             "nothing was written\n")
        except OSError:
            pass
        sys.exit(128 + signum)
