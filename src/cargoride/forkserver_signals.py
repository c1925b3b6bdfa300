"""Imported first by a study's forkserver: ignore Ctrl-C while it imports cargoride.

multiprocessing's forkserver sets SIGINT to ``SIG_IGN`` only after it has imported its preload
(``cargoride.studies.runner``, seconds), so a Ctrl-C in the terminal during that import printed
a ``KeyboardInterrupt`` traceback from the server although the study itself stopped cleanly.
Imported before the preload, this module ignores SIGINT from the start (only the ~0.2 s import
of the ``cargoride`` package comes before it). The workers forked from the server ignore it too,
as :func:`cargoride.studies.executors._pool_worker` sets; the main process stops them.
"""

from __future__ import annotations

import signal

signal.signal(signal.SIGINT, signal.SIG_IGN)
