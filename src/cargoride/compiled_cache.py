"""Keep numba's on-disk cache consistent with the package's compiled sources.

numba keys a cached function on its own source file only, so a cached function that calls a
compiled function of another module keeps the old callee after that module is edited (say
``solver/dopri5.py``'s integrator after a change of ``solver/kernel.py``): it would silently run
the old kernel against the new data layout. :func:`drop_stale` fixes that by keying the whole
cache on one digest of every module that compiles with ``cache=True`` or shapes compiled code
(imports numba: the FMA intrinsic, the vectorising pipeline), and of every module of the
package those import from (constants read by compiled code are frozen into it): when the
digest changes, every cached function of the package is dropped and recompiles on its next
call.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
STAMP = "cargoride-compiled-sources.sha256"


def sources_digest(package: Path = PACKAGE) -> str:
    """SHA-256 over the paths and contents of the package's modules that use ``cache=True`` or
    import numba, and of the package's modules that the ``cache=True`` ones import from (their
    constants, such as ``control.py``'s parameter counts in ``solver/kernel.py``, are frozen
    into the compiled code)."""
    compiled, cached = set(), set()
    for path in package.rglob("*.py"):
        text = path.read_bytes()
        if b"cache=True" in text:
            cached.add(path)
        if b"cache=True" in text or re.search(rb"^(from|import) numba", text, re.MULTILINE):
            compiled.add(path)
    imported = set()
    pattern = rb"^from " + re.escape(package.name.encode()) + rb"\.([\w.]+) import"
    for path in cached:
        for name in re.findall(pattern, path.read_bytes(), re.MULTILINE):
            module = package.joinpath(*name.decode().split("."))
            for candidate in (module.with_suffix(".py"), module / "__init__.py"):
                if candidate.is_file():
                    imported.add(candidate)
    digest = hashlib.sha256()
    for path in sorted(compiled | imported):
        text = path.read_bytes()
        digest.update(str(path.relative_to(package)).encode() + b"\0" + text + b"\0")
    return digest.hexdigest()


def cache_roots(package: Path = PACKAGE) -> list[tuple[Path, list[Path]]]:
    """Where numba keeps this package's cache, as ``(stamp file, cache folders)`` pairs.

    Without ``NUMBA_CACHE_DIR`` numba writes ``__pycache__`` next to each source folder, or, if
    the package cannot be written, ``<folder name>_<sha1 of its path>`` under the user cache
    (``numba.core.caching._CacheLocator.get_suitable_cache_subpath``); with it, that subfolder
    of ``NUMBA_CACHE_DIR``. The stamp recording which sources the cache belongs to sits in the
    root itself, so that it exists before numba writes the first cached function.
    """
    sources = sorted(
        {path.parent for path in package.rglob("*.py") if b"cache=True" in path.read_bytes()}
    )

    def mirrored(root: Path) -> tuple[Path, list[Path]]:
        key = hashlib.sha1(str(package).encode()).hexdigest()[:16]
        folders = [
            root / f"{source.name}_{hashlib.sha1(str(source).encode()).hexdigest()}"
            for source in sources
        ]
        return root / f"cargoride-{key}-{STAMP}", folders

    if os.environ.get("NUMBA_CACHE_DIR"):
        return [mirrored(Path(os.environ["NUMBA_CACHE_DIR"]))]
    roots = [(package / "__pycache__" / STAMP, [source / "__pycache__" for source in sources])]
    if not os.access(package, os.W_OK):
        user = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "numba"
        roots.append(mirrored(user))
    return roots


def drop_stale(package: Path = PACKAGE) -> bool:
    """Delete the package's cached compiled functions if its compiled sources changed since
    they were cached; returns whether anything was dropped. A cache that cannot be written is
    left as it is."""
    digest = sources_digest(package)
    dropped = False
    for stamp, folders in cache_roots(package):
        try:
            if stamp.is_file() and stamp.read_text().strip() == digest:
                continue
            for folder in folders:
                for pattern in ("*.nbi", "*.nbc"):
                    for cached in folder.glob(pattern):
                        cached.unlink(missing_ok=True)
                        dropped = True
            stamp.parent.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest + "\n")
        except OSError:
            continue
    return dropped


def cache_is_cold(package: Path = PACKAGE) -> bool:
    """Whether the next simulation compiles the solver (~10 s): no cache root holds numba's
    index file (``*.nbi``) of a function of the integrator, ``solver/dopri5.py``."""
    return not any(
        any(folder.glob("dopri5.*.nbi"))
        for _, folders in cache_roots(package)
        for folder in folders
    )


__all__ = ["cache_is_cold", "drop_stale", "sources_digest"]
