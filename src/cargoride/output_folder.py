"""Output folders: which folder a command may write or replace, a lock while it writes, and a
swap that keeps the previous result until the new one is complete.

Every folder cargoride writes holds a marker file (:data:`MARKER`); ``--overwrite`` replaces only
a folder that has one. The working folder, a home folder, the root, and any folder that holds an
input file are refused whatever the options. A replacement is written into a staging folder
beside the old one (``<name>.incomplete-<time>-<pid>-<random>``) and renamed into place only
when the command finished; if it fails or is interrupted, the previous result is untouched and
the staging folder keeps what the failed run wrote (or is removed if that is nothing). While a
command writes, a lock file beside the folder (``.<name>.cargoride-lock``, ``flock``) keeps a
second writer out; the lock goes with its process, however that ends.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import fcntl
import json
import os
import shutil
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path

from cargoride.errors import InputError
from cargoride.files import atomic_output

MARKER = ".cargoride-output.json"
FORMAT = "cargoride-output"
LOCK_SUFFIX = ".cargoride-lock"


@dataclasses.dataclass
class OutputFolder:
    """Where a command writes.

    Attributes
    ----------
    target : the folder the user named (absolute), where the result ends up.
    path : the folder to write into now: ``target``, or a staging folder beside it while a
        previous result is being replaced.
    replacing : whether a previous result is being replaced (``path`` is a staging folder).
    kept : after a failure, the folder that keeps what the failed run wrote (None if nothing).
    """

    target: Path
    path: Path
    replacing: bool
    kept: Path | None = None


def is_output(folder: Path) -> bool:
    """Whether ``folder`` is a cargoride output: it holds a readable :data:`MARKER`."""
    try:
        marker = json.loads((folder / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(marker, dict) and marker.get("format") == FORMAT


def protected_folders(inputs: Sequence[str | Path] = ()) -> dict[Path, str]:
    """Folders no output may be or contain, with what they are: the working folder, the home
    folder, and the folder of each input file."""
    folders = {_folder_of(path): f"the folder of the input {path}" for path in inputs}
    with contextlib.suppress(RuntimeError):  # no HOME and no password entry: no home folder
        folders[Path.home().resolve()] = "the home folder"
    folders[Path.cwd().resolve()] = "the working folder"
    return folders


def _folder_of(path: str | Path) -> Path:
    """The real folder of an input file; for a path through a symlink loop (which the input's
    own reader refuses with its file named) the folder as written."""
    try:
        return Path(path).resolve().parent
    except RuntimeError:
        return Path(os.path.abspath(path)).parent


def check_target(
    output: str | Path,
    *,
    overwrite: bool = False,
    resume: bool = False,
    inputs: Sequence[str | Path] = (),
) -> Path:
    """The absolute folder for ``--output``, if a command may write it; else InputError.

    Parameters
    ----------
    output : the folder as the user gave it.
    overwrite : replace a previous cargoride output (``--overwrite``).
    resume : add to a previous cargoride output in place (``--resume``).
    inputs : the input files of the command; no folder holding one of them may be written.
    """
    text = str(output)
    if not text.strip():
        raise InputError("--output", text, "a folder name (an empty name is the working folder)")
    target = Path(output).resolve()
    if target == target.parent:
        raise InputError("--output", text, "a folder below the root folder")
    for folder, what in protected_folders(inputs).items():
        if folder.is_relative_to(target):
            raise InputError(
                "--output",
                text,
                f"a folder that is not and does not hold {what} ({folder}): a command may "
                "replace what it wrote, never what the user keeps there",
            )
    if target.exists() and not target.is_dir():
        raise InputError("--output", text, "a folder (a file of that name exists)")
    if _has_content(target):
        if not is_output(target):
            raise InputError(
                "--output",
                text,
                f"an empty or new folder, or one cargoride wrote (it holds {MARKER}); this one "
                "has other files, which --overwrite and --resume never touch: delete it "
                "yourself or choose another folder",
            )
        if not (overwrite or resume):
            raise InputError(
                "--output",
                text,
                "an empty or new folder; pass --overwrite to replace a previous cargoride output",
            )
    return target


@contextlib.contextmanager
def output_folder(
    output: str | Path,
    command: str,
    *,
    overwrite: bool = False,
    resume: bool = False,
    inputs: Sequence[str | Path] = (),
) -> Iterator[OutputFolder]:
    """Lock, check and prepare the folder a command writes; swap a replacement in at the end.

    Parameters
    ----------
    output, overwrite, resume, inputs : as :func:`check_target`.
    command : the command that writes (recorded in the marker and the lock), e.g. ``"run"``.

    Yields
    ------
    OutputFolder
        Write into its ``path``. With ``resume`` (or a new or empty folder) that is the target
        itself; when a previous result is replaced, a staging folder that replaces the target
        only if the block ends without an exception.
    """
    target = check_target(output, overwrite=overwrite, resume=resume, inputs=inputs)
    with _locked(target, output, command):
        target = check_target(output, overwrite=overwrite, resume=resume, inputs=inputs)
        replacing = _has_content(target) and not resume
        existed = target.exists()
        path = _staging(target) if replacing else target
        folder = OutputFolder(target, path, replacing)
        try:
            path.mkdir(parents=True, exist_ok=not replacing)
        except OSError as error:
            raise _unwritable(output, error) from None
        try:
            _write_marker(path, command)
        except OSError as error:
            _discard(path, replacing, existed)
            raise _unwritable(output, error) from None
        try:
            yield folder
        except BaseException:
            if _has_content(path, ignore_marker=True):
                folder.kept = path
            else:
                _discard(path, replacing, existed)
            raise
        if replacing:
            _swap(path, target)


def _unwritable(output: str | Path, error: OSError) -> InputError:
    reason = error.strerror or str(error)
    return InputError("--output", str(output), f"a folder that can be written ({reason})")


def _staging(target: Path) -> Path:
    """A new name beside ``target`` for the replacement being written."""
    stamp = datetime.datetime.now().strftime("%Y%m%dT%H%M%S")
    return target.parent / f"{target.name}.incomplete-{stamp}-{os.getpid()}-{uuid.uuid4().hex[:6]}"


def _has_content(folder: Path, ignore_marker: bool = False) -> bool:
    if not folder.is_dir():
        return False
    return any(not (ignore_marker and entry.name == MARKER) for entry in folder.iterdir())


def _write_marker(folder: Path, command: str) -> None:
    from cargoride.version import __version__

    marker = {
        "format": FORMAT,
        "command": command,
        "cargoride_version": __version__,
        "written": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
    with atomic_output(folder / MARKER) as tmp:
        tmp.write_text(json.dumps(marker, indent=1) + "\n", encoding="utf-8")


def _discard(path: Path, replacing: bool, existed: bool) -> None:
    """Remove what :func:`output_folder` made of ``path`` when nothing else was written there."""
    if replacing or not existed:
        shutil.rmtree(path, ignore_errors=True)
    else:
        (path / MARKER).unlink(missing_ok=True)


def _swap(staging: Path, target: Path) -> None:
    """Put ``staging`` where ``target`` is; the old ``target`` is deleted only afterwards."""
    old = target.parent / f".{target.name}.replaced-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    os.rename(target, old)
    try:
        os.rename(staging, target)
    except OSError:
        os.rename(old, target)
        raise
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def _locked(target: Path, output: str | Path, command: str) -> Iterator[None]:
    """Hold the lock of ``target`` (a file beside it) or raise InputError naming its holder."""
    lock = target.parent / f".{target.name}{LOCK_SUFFIX}"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        handle = _acquire(lock)
    except OSError as error:
        raise _unwritable(output, error) from None
    if handle is None:
        try:
            holder = lock.read_text(encoding="utf-8").strip() or "another process"
        except OSError:
            holder = "another process"
        raise InputError(
            "--output",
            str(output),
            f"a folder no other cargoride command is writing; {holder} is writing it (lock "
            f"{lock}); wait for it to finish or choose another folder",
        )
    try:
        handle.truncate(0)
        handle.write(f"process {os.getpid()} (cargoride {command})\n")
        handle.flush()
        yield
    finally:
        lock.unlink(missing_ok=True)
        handle.close()


def _acquire(lock: Path):  # type: ignore[no-untyped-def]
    """The open, flock-ed lock file, or None if another process holds it."""
    while True:
        handle = lock.open("a+", encoding="utf-8")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            handle.close()
            return None
        try:
            same = os.fstat(handle.fileno()).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a file its last holder unlinked after we opened it
            return handle
        handle.close()


__all__ = ["MARKER", "OutputFolder", "check_target", "is_output", "output_folder"]
