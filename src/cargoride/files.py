"""Writing files so that nothing finished is ever lost: a temporary file, fsync, then a rename."""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TextIO

from cargoride.errors import OutputError


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it is renamed to ``path``.

    A run killed while writing leaves the old file (or none), never a truncated one; the file
    reaches the disk (``fsync``) before the rename, and the rename before this returns, so a
    power cut cannot leave the new name on an empty file either. A write that fails (a full
    disk, a file size limit) raises :class:`~cargoride.errors.OutputError` naming ``path``;
    the temporary file is removed and an older ``path`` is kept. The temporary file is
    created with mode 0666 less the umask, so the result has the usual permissions
    (``tempfile.mkstemp`` would leave it owner-only).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:12]}.tmp"
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, path)
        _fsync(path.parent)
    except OSError as error:
        raise OutputError(str(path), error.strerror or str(error)) from None
    finally:
        if tmp.exists():
            tmp.unlink()


def _fsync(path: Path) -> None:
    """Flush ``path`` (a file or a folder) to the disk."""
    descriptor = os.open(path, os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


def atomic_write(path: str | Path, write: Callable[[TextIO], object]) -> Path:
    """Write a text file through ``write(handle)`` into a temporary file, then rename it.

    A run killed while writing leaves the old file (or none), never a truncated one (which
    could still pass as a shorter record or table). The file gets the usual permissions (the
    umask); the text is UTF-8 with the line endings ``write`` gives.

    Parameters
    ----------
    path : the file to write.
    write : writes the contents to the open text handle it is given.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    with atomic_output(path) as tmp, tmp.open("w", encoding="utf-8", newline="") as handle:
        write(handle)
    return path
