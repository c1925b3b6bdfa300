"""Writing files so that nothing finished is ever lost: a temporary file, then a rename."""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Iterator
from pathlib import Path

from cargoride.errors import OutputError


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it is renamed to ``path``.

    A run killed while writing leaves the old file (or none), never a truncated one: the
    temporary file is flushed to the disk (fsync) before the rename. A write that fails (a full
    disk, a file size limit) raises :class:`~cargoride.errors.OutputError` naming ``path``; the
    temporary file is removed and an older ``path`` is kept. The temporary file is created with
    mode 0666 less the umask, so the result has the usual permissions (``tempfile.mkstemp``
    would leave it owner-only).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:12]}.tmp"
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        yield tmp
        descriptor = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
        os.replace(tmp, path)
    except OSError as error:
        raise OutputError(str(path), error.strerror or str(error)) from None
    finally:
        if tmp.exists():
            tmp.unlink()
