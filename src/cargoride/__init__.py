"""cargoride: MR-damped secondary suspension for sensitive cargo on a light truck."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cargoride")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

from cargoride.compiled_cache import drop_stale

drop_stale()  # before any compiled function loads from the cache (see compiled_cache)

__all__ = ["__version__"]
