"""cargoride: MR-damped secondary suspension for sensitive cargo on a light truck."""

from cargoride.compiled_cache import drop_stale
from cargoride.version import __version__

drop_stale()  # before any compiled function loads from the cache (see compiled_cache)

__all__ = ["__version__"]
