"""The installed version of cargoride, recorded with every result and output folder."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cargoride")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = ["__version__"]
