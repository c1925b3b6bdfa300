"""What every ``cargoride`` command shares: the ``--debug`` state, the consoles, and the one
mapping from an exception to a message on stderr and an exit code.

Exit codes: 0 success; 2 bad input (a value, file or folder the user gave); 1 a run that failed
or an unexpected error; 130 interrupted (Ctrl-C). ``--debug`` re-raises the exception instead, so
that its traceback is shown. This module imports no numerics, so that ``cargoride --help``
answers at once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import functools
import inspect
import json
import os
import sys
import time
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import click
import typer
from rich.console import Console
from rich.text import Text

from cargoride.errors import CargorideError, InputError

if TYPE_CHECKING:
    from cargoride.output_folder import OutputFolder

BAD_INPUT = 2
RUN_FAILED = 1
INTERRUPTED = 130

# A write that failed for lack of room (disk or quota full, file-size limit) or a device error is
# a run that failed; any other OSError names a path the user gave that cannot be used.
WRITE_FAILURES = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO})


@dataclasses.dataclass
class State:
    """Options of the top-level ``cargoride`` command that every subcommand reads."""

    debug: bool = False


STATE = State()
PIPED_WIDTH = 160
"""Columns of output that goes to a file or pipe (rich would take 80 and cut table cells)."""


def _output_width() -> int | None:
    """The console width: the terminal's (``None``: rich measures it), ``COLUMNS`` if set, else
    :data:`PIPED_WIDTH` for a file or pipe, so that no table cell of a captured run is cut."""
    if "COLUMNS" in os.environ or sys.stdout.isatty():
        return None
    return PIPED_WIDTH


# Markup and emoji codes off: user text (scenario names, paths, messages) is printed as written,
# ``[/bold]`` or ``:smile:`` included; styles are given as Text styles, never as markup.
console = Console(markup=False, emoji=False, width=_output_width())
err_console = Console(stderr=True, soft_wrap=True, markup=False, emoji=False)


def classify(error: BaseException) -> tuple[str, int]:
    """The label and exit code of an exception that ended a command (see the module docstring).

    >>> classify(InputError("duration", -1.0, "a finite number > 0"))
    ('error', 2)
    >>> classify(FileNotFoundError(2, "No such file or directory", "s.toml"))
    ('error', 2)
    >>> classify(OSError(28, "No space left on device", "results.nc"))
    ('run failed', 1)
    >>> classify(ZeroDivisionError("division by zero"))
    ('unexpected error', 1)
    """
    if isinstance(error, InputError):
        return "error", BAD_INPUT
    if isinstance(error, CargorideError):
        return "run failed", RUN_FAILED
    if isinstance(error, OSError):
        return ("run failed", RUN_FAILED) if error.errno in WRITE_FAILURES else ("error", BAD_INPUT)
    if isinstance(error, RecursionError | UnicodeDecodeError | tomllib.TOMLDecodeError):
        return "error", BAD_INPUT
    if isinstance(error, json.JSONDecodeError):
        return "error", BAD_INPUT
    if isinstance(error, MemoryError):
        return "run failed", RUN_FAILED
    return "unexpected error", RUN_FAILED


def message(error: BaseException) -> str:
    """One line that says what went wrong: for a path (OSError) the path and the reason."""
    if isinstance(error, OSError) and not isinstance(error, CargorideError):
        where = f"{error.filename}: " if error.filename else ""
        return f"{where}{error.strerror or error}"
    if isinstance(error, RecursionError):
        return "an input nested too deeply to read (maximum recursion depth exceeded)"
    if isinstance(error, MemoryError):
        return f"out of memory {error}".rstrip()
    if isinstance(error, CargorideError):
        return str(error)
    text = str(error)
    name = type(error).__name__
    return f"{name}: {text}" if text else name


def report_error(error: BaseException) -> int:
    """Print ``error`` as one message on stderr (user text escaped for rich); its exit code."""
    label, code = classify(error)
    hint = " (run again with --debug for the traceback)" if label == "unexpected error" else ""
    err_console.print(Text.assemble((f"{label}:", "bold red"), f" {message(error)}{hint}"))
    _print_notes(error)
    return code


def _print_notes(error: BaseException) -> None:
    """The notes added to ``error`` on its way up (e.g. where a failed run left its output)."""
    for note in getattr(error, "__notes__", ()):
        err_console.print(note)


def handle_errors(function: Callable[..., Any]) -> Callable[..., Any]:
    """Run a command: every exception becomes one message and an exit code; ``--debug``
    re-raises it instead."""

    resumable = "resume" in inspect.signature(function).parameters

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with _counting_sigint() as received:
            try:
                result = function(*args, **kwargs)
            except (click.exceptions.Exit, click.ClickException, click.Abort, SystemExit):
                raise
            except KeyboardInterrupt as interrupt:
                if STATE.debug:
                    raise
                _interrupted(interrupt, resumable)
            except Exception as error:
                if STATE.debug:
                    raise
                raise typer.Exit(report_error(error)) from None
            if received():  # a Ctrl-C that Python swallowed on the way (in a callback)
                _interrupted(None, resumable)
            return result

    return wrapper


@contextlib.contextmanager
def _counting_sigint() -> Iterator[Callable[[], int]]:
    """Within, SIGINT is taken by :func:`cargoride.solver.interrupt.on_sigint` (counted, and
    raising ``KeyboardInterrupt`` outside a compiled call); yields the number received since
    entry (0 where the handler is not Python's own: a worker, a test)."""
    import signal
    import threading

    from cargoride.solver import interrupt

    start = interrupt.received()
    install = threading.current_thread() is threading.main_thread() and (
        signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    previous = signal.signal(signal.SIGINT, interrupt.on_sigint) if install else None
    try:
        yield lambda: interrupt.received() - start
    finally:
        if install:
            signal.signal(signal.SIGINT, previous)


def _interrupted(interrupt: KeyboardInterrupt | None, resumable: bool) -> NoReturn:
    """The message of an interrupted command, then exit 130; ``resumable``: the command has a
    ``--resume`` option."""
    err_console.print(
        Text.assemble(
            ("interrupted (Ctrl-C):", "bold red"),
            " files already finished are kept",
            "; run it again with --resume to continue" if resumable else "",
        )
    )
    if interrupt is not None:
        _print_notes(interrupt)
    raise typer.Exit(INTERRUPTED) from None


def short_help(function: Callable[..., Any]) -> str | None:
    """The first paragraph of ``function``'s docstring, whole: click's own short help stops at
    the first ". " ("Tables 2, 4, 5 and Figs.") and at 45 characters."""
    text = inspect.getdoc(function)
    return " ".join(text.split("\n\n")[0].split()) if text else None


def command(app: typer.Typer, name: str | None = None) -> Callable[..., Any]:
    """Register ``function`` as a command of ``app`` behind :func:`handle_errors`, so that no
    command can miss the mapping."""

    def register(function: Callable[..., Any]) -> Callable[..., Any]:
        app.command(name, short_help=short_help(function))(handle_errors(function))
        return function

    return register


COMPILING = "compiling the solver once (~10 s; cached afterwards)"


def announce_compiling() -> None:
    """Say that the solver compiles first when numba's cache holds no compiled kernel."""
    from cargoride.compiled_cache import cache_is_cold

    if cache_is_cold():
        console.print(COMPILING)


class Phases:
    """The phases of a long command on the console: a line as each starts, its time as it ends.

    Call it with a phase's name to end the previous phase and start that one; :meth:`end` ends
    the last. ``times`` keeps each phase's wall time [s] by name. No live display is held, so a
    phase may show its own progress bar.
    """

    def __init__(self, show: bool = True) -> None:
        self.show = show
        self.times: dict[str, float] = {}
        self._current: str | None = None
        self._started = 0.0

    def __call__(self, name: str) -> None:
        self.end()
        self._current, self._started = name, time.perf_counter()
        if self.show:
            console.print(Text(f"{name} ..."))

    def end(self) -> None:
        """End the running phase (if any) and print its time."""
        if self._current is None:
            return
        elapsed = time.perf_counter() - self._started
        self.times[self._current] = elapsed
        if self.show:
            console.print(Text(f"  {self._current}: {elapsed:.1f} s"))
        self._current = None


def warn(text: str) -> None:
    """Print a warning to stderr."""
    err_console.print(Text.assemble(("warning:", "yellow"), f" {text}"))


@contextlib.contextmanager
def open_output(output: Path, command: str, **options: Any) -> Iterator[OutputFolder]:
    """:func:`cargoride.output_folder.output_folder`; after a failure while replacing a previous
    result, the exception carries a note on where the old and the new output are."""
    from cargoride.output_folder import output_folder

    folder = None
    try:
        with output_folder(output, command, **options) as folder:
            yield folder
    except BaseException as error:
        if folder is not None and folder.replacing:
            kept = f"; what this run wrote is in {folder.kept}" if folder.kept else ""
            error.add_note(f"the previous result in {output} is unchanged{kept}")
        raise
