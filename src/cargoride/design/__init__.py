"""Design search: size the secondary suspension for a given cargo (docs/design.md)."""

from cargoride.design.engine import Constraint, DesignResult, Objective, optimise
from cargoride.design.space import Choice, Continuous, DesignSpace, Integer

__all__ = [
    "Choice",
    "Constraint",
    "Continuous",
    "DesignResult",
    "DesignSpace",
    "Integer",
    "Objective",
    "optimise",
]
