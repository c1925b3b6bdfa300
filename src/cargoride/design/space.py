"""A design space: named continuous, integer and choice variables with bounds (docs/design.md).

The optimiser (:mod:`cargoride.design.engine`) searches the unit box of real numbers pymoo
works in; :meth:`DesignSpace.decode` turns one row of it into a design, a dict of variable name
to value: a continuous variable takes the number, an integer variable the nearest integer in its
bounds, a choice variable the option whose slot of equal width the number falls in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cargoride.errors import InputError, check_finite

Design = dict[str, Any]


@dataclass(frozen=True)
class Continuous:
    """A real variable in ``[low, high]``."""

    name: str
    low: float
    high: float

    def __post_init__(self) -> None:
        _check_bounds(self.name, self.low, self.high)

    def bounds(self) -> tuple[float, float]:
        """The interval the optimiser searches."""
        return float(self.low), float(self.high)

    def decode(self, x: float) -> float:
        """The value of the search coordinate ``x``."""
        return float(min(max(x, self.low), self.high))


@dataclass(frozen=True)
class Integer:
    """An integer variable from ``low`` to ``high`` inclusive."""

    name: str
    low: int
    high: int

    def __post_init__(self) -> None:
        for value in (self.low, self.high):
            if isinstance(value, bool) or not isinstance(value, int):
                allowed = "whole numbers (an integer variable)"
                raise InputError(f"{self.name} bounds", value, allowed)
        _check_bounds(self.name, self.low, self.high)

    def bounds(self) -> tuple[float, float]:
        """The interval the optimiser searches: each integer owns a slot of width 1."""
        return self.low - 0.5, self.high + 0.5

    def decode(self, x: float) -> int:
        """The integer of the search coordinate ``x`` (the nearest, clipped to the bounds)."""
        return int(min(max(math.floor(x + 0.5), self.low), self.high))


@dataclass(frozen=True)
class Choice:
    """A variable that takes one of ``options`` (numbers, names or tables)."""

    name: str
    options: tuple[Any, ...]

    def __post_init__(self) -> None:
        if len(self.options) < 1:
            raise InputError(f"{self.name} options", list(self.options), "at least one option")

    def bounds(self) -> tuple[float, float]:
        """The interval the optimiser searches: each option owns a slot of width 1."""
        return 0.0, float(len(self.options))

    def decode(self, x: float) -> Any:
        """The option whose slot holds the search coordinate ``x``."""
        return self.options[min(max(int(math.floor(x)), 0), len(self.options) - 1)]


Variable = Continuous | Integer | Choice


def _check_bounds(name: str, low: float, high: float) -> None:
    check_finite(f"{name} low", low)
    check_finite(f"{name} high", high)
    if not low < high:
        raise InputError(f"{name} bounds", [low, high], "low < high")


@dataclass(frozen=True)
class DesignSpace:
    """The variables of a design search, in order.

    Parameters
    ----------
    variables : the variables; their names are unique.
    """

    variables: tuple[Variable, ...]

    def __post_init__(self) -> None:
        if not self.variables:
            raise InputError("design space", [], "at least one variable")
        names = [v.name for v in self.variables]
        for name in names:
            if names.count(name) > 1:
                raise InputError("variable name", name, "unique names within a design space")

    @property
    def names(self) -> tuple[str, ...]:
        """The variables' names, in order."""
        return tuple(v.name for v in self.variables)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the search box, one entry per variable.

        Returns
        -------
        tuple of numpy.ndarray
            ``(low, high)``.
        """
        pairs = np.array([v.bounds() for v in self.variables], dtype=float)
        return pairs[:, 0].copy(), pairs[:, 1].copy()

    def decode(self, x: Sequence[float] | np.ndarray) -> Design:
        """The design of one row of the search box.

        Parameters
        ----------
        x : one search coordinate per variable.

        Returns
        -------
        dict
            Variable name to value.
        """
        return {v.name: v.decode(float(xi)) for v, xi in zip(self.variables, x, strict=True)}

    def decode_all(self, X: np.ndarray) -> list[Design]:
        """The designs of the rows of ``X`` (designs x variables).

        Parameters
        ----------
        X : search coordinates, one row per design.

        Returns
        -------
        list of dict
            One design per row.
        """
        return [self.decode(row) for row in np.atleast_2d(X)]
