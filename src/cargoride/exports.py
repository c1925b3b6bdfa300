"""Lazy package exports: a package's public names, imported from their modules on first use.

A subpackage's ``__init__`` lists its public names and the module that defines each; importing
the package then imports none of them (PEP 562), so that importing one submodule, or listing a
package's names, stays cheap.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_exports(
    package: str, exports: dict[str, str]
) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``__all__``, ``__getattr__`` and ``__dir__`` of a package that exports ``exports``.

    Parameters
    ----------
    package : the package's ``__name__``.
    exports : public name -> the module that defines it.

    Returns
    -------
    tuple
        ``(__all__, __getattr__, __dir__)`` for the package's namespace.
    """
    names = sorted(exports)

    def getattr_(name: str) -> Any:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(exports[name]), name)

    def dir_() -> list[str]:
        return names

    return names, getattr_, dir_
