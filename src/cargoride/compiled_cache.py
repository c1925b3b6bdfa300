"""Keep numba's on-disk cache consistent with the package's compiled sources.

numba keys a cached function on its own source file only, so a cached function that calls a
compiled function of another module keeps the old callee after that module is edited (say
``solver/dopri5.py``'s integrator after a change of ``solver/kernel.py``): it would silently run
the old kernel against the new data layout. :func:`drop_stale` fixes that by keying the whole
cache on one digest of every module that compiles with ``cache=True``: when the digest changes,
every cached function of the package is dropped and recompiles on its next call.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
STAMP = "cargoride-compiled-sources.sha256"


def sources_digest(package: Path = PACKAGE) -> str:
    """SHA-256 over the paths and contents of the package's modules that use ``cache=True``."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if b"cache=True" in text:
            digest.update(str(path.relative_to(package)).encode() + b"\0" + text + b"\0")
    return digest.hexdigest()


def cache_folders(package: Path = PACKAGE) -> list[Path]:
    """Every folder numba may keep this package's cache in: ``__pycache__`` next to each source
    folder, and for a read-only install or a set ``NUMBA_CACHE_DIR`` the folder numba names
    ``<folder name>_<sha1 of its path>`` under that directory or the user cache
    (``numba.core.caching._CacheLocator.get_suitable_cache_subpath``)."""
    roots = [Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "numba"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        roots.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    folders = []
    sources = {path.parent for path in package.rglob("*.py") if b"cache=True" in path.read_bytes()}
    for source in sorted(sources):
        folders.append(source / "__pycache__")
        subpath = f"{source.name}_{hashlib.sha1(str(source).encode()).hexdigest()}"
        folders += [root / subpath for root in roots]
    return folders


def drop_stale(package: Path = PACKAGE) -> bool:
    """Delete the package's cached compiled functions if its compiled sources changed since
    they were cached; returns whether anything was dropped. A folder that cannot be written is
    left as it is."""
    digest = sources_digest(package)
    dropped = False
    for folder in cache_folders(package):
        stamp = folder / STAMP
        try:
            if not folder.is_dir():
                if folder.name != "__pycache__":
                    continue
                folder.mkdir()  # stamp it now: numba may cache into it later in this process
            elif stamp.is_file() and stamp.read_text().strip() == digest:
                continue
            for pattern in ("*.nbi", "*.nbc"):
                for cached in folder.glob(pattern):
                    cached.unlink(missing_ok=True)
                    dropped = True
            stamp.write_text(digest + "\n")
        except OSError:
            continue
    return dropped


__all__ = ["drop_stale", "sources_digest"]
