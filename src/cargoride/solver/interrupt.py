"""Ctrl-C during a compiled integration: an abort flag that the compiled loops poll.

Compiled code cannot see Python signals: CPython's C-level handler only notes a SIGINT, and
the Python handler (which raises ``KeyboardInterrupt``) runs when the main thread is back in
the interpreter, after the compiled call has returned. So inside :func:`interruptible` a
SIGINT sets :data:`ABORT` instead, which the integrator
(:func:`cargoride.solver.dopri5.integrate`) reads at every step: it stops with
:attr:`~cargoride.solver.status.Status.INTERRUPTED` and keeps the samples up to there. For the
main thread to run that handler while a compiled call is in flight, :func:`run_compiled` runs
the call (which releases the GIL) on a helper thread and waits for it.

>>> with interruptible() as abort:
...     run_compiled(lambda flag: int(flag[0]), abort)
0
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from types import FrameType
from typing import Any, TypeVar

import numpy as np

ABORT = np.zeros(1, dtype=np.int64)
"""This process's abort flag: non-zero stops every compiled integration at its next step."""

_T = TypeVar("_T")
_lock = threading.Lock()
_state: dict[str, Any] = {
    "depth": 0, "previous": None, "in_flight": 0, "helper": None, "received": 0
}  # fmt: skip


def _forget_in_child() -> None:
    """A forked child has none of the parent's threads: no helper, no call in flight."""
    _state.update(depth=0, previous=None, in_flight=0, helper=None)


os.register_at_fork(after_in_child=_forget_in_child)


def on_sigint(signum: int, frame: FrameType | None) -> None:
    """The one SIGINT handler: count the signal (:func:`received`); inside
    :func:`interruptible` also set :data:`ABORT`, which stops the compiled calls in flight;
    with none in flight (Python code, or outside :func:`interruptible`) raise
    ``KeyboardInterrupt`` as Python's own handler does.

    The count lets a caller tell an interrupt that Python swallowed: one raised inside a
    weak-reference callback or a ``__del__`` is only printed ("Exception ignored in ..."), and
    the program would go on. The CLI installs it for a whole command; :func:`interruptible`
    installs it where Python's own handler is in place.

    Parameters
    ----------
    signum : the signal's number.
    frame : the interrupted frame.
    """
    _state["received"] += 1
    if _state["depth"]:
        ABORT[0] = 1
        if _state["in_flight"]:
            return
    signal.default_int_handler(signum, frame)


def received() -> int:
    """How many SIGINTs :func:`on_sigint` has seen in this process."""
    return int(_state["received"])


def requested() -> bool:
    """Whether a SIGINT set :data:`ABORT` since the outermost :func:`interruptible` began."""
    return bool(ABORT[0])


@contextlib.contextmanager
def interruptible(deferred: bool = False) -> Iterator[np.ndarray]:
    """Within, SIGINT sets :data:`ABORT` (yielded) for the compiled loops to poll.

    The handler is installed only in the main thread and only over Python's own
    (``signal.default_int_handler``): a process that ignores SIGINT (a study's worker) or has
    its own handler keeps it. Nested uses share the outermost one; it clears the flag on entry
    and restores the previous handler on exit.

    Parameters
    ----------
    deferred : never raise ``KeyboardInterrupt`` within, not even between compiled calls: the
        caller checks :func:`requested` (a batch, which then keeps its finished cases).

    Returns
    -------
    numpy.ndarray
        :data:`ABORT`, to pass to the compiled calls.
    """
    install = threading.current_thread() is threading.main_thread() and (
        signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    with _lock:
        outermost = _state["depth"] == 0
        _state["depth"] += 1
        _state["in_flight"] += int(deferred)
    if outermost:
        ABORT[0] = 0
        if install:
            _state["previous"] = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield ABORT
    finally:
        with _lock:
            _state["depth"] -= 1
            _state["in_flight"] -= int(deferred)
            last = _state["depth"] == 0
        if last and _state["previous"] is not None:
            signal.signal(signal.SIGINT, _state["previous"])
            _state["previous"] = None


def _block_sigint() -> None:
    """The helper thread takes no SIGINT: the kernel hands it to the waiting main thread."""
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})


def run_compiled(function: Callable[..., _T], *args: Any) -> _T:
    """``function(*args)``, a compiled call that releases the GIL and polls :data:`ABORT`.

    In the main thread under :func:`interruptible`'s handler it runs on a helper thread (one,
    kept for the process, so that numba's thread pool is made once) while the main thread
    waits and can take a SIGINT; elsewhere it runs in the calling thread.

    Parameters
    ----------
    function : the compiled function.
    *args : its arguments.

    Returns
    -------
    object
        What ``function`` returns; what it raises is raised here.
    """
    with _lock:
        _state["in_flight"] += 1
    try:
        if (
            signal.getsignal(signal.SIGINT) is not on_sigint
            or not _state["depth"]
            or threading.current_thread() is not threading.main_thread()
        ):
            return function(*args)
        if _state["helper"] is None:
            _state["helper"] = ThreadPoolExecutor(
                1, thread_name_prefix="cargoride-compiled", initializer=_block_sigint
            )
        future = _state["helper"].submit(function, *args)
        while True:  # a timeout, so that the main thread runs the handler between waits
            with contextlib.suppress(TimeoutError):
                return future.result(timeout=0.1)  # type: ignore[no-any-return]
    finally:
        with _lock:
            _state["in_flight"] -= 1


__all__ = [
    "ABORT",
    "interruptible",
    "on_sigint",
    "received",
    "requested",
    "run_compiled",
]
