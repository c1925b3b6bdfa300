"""Colours shared by every figure of the report, so that one current has one colour everywhere."""

from __future__ import annotations

import matplotlib as mpl

from cargoride.errors import check_non_negative, check_positive

CURRENT_COLORMAP = "plasma"
# The top of plasma is a pale yellow that hardly shows on white paper; stop at its orange.
_COLORMAP_END = 0.8


def current_colour(current: float, max_current: float = 2.0) -> tuple[float, float, float, float]:
    """The colour of a coil current on a sequential colormap (plasma, dark blue to orange).

    Parameters
    ----------
    current : coil current, >= 0; values above ``max_current`` get its colour. [A]
    max_current : the current at the light end of the scale. [A]

    Returns
    -------
    An RGBA tuple, each component in 0..1.

    Examples
    --------
    >>> current_colour(0.0) == current_colour(0.0, max_current=5.0)
    True
    """
    i = check_non_negative("current", current)
    top = check_positive("max_current", max_current)
    share = min(i / top, 1.0)
    r, g, b, a = mpl.colormaps[CURRENT_COLORMAP](share * _COLORMAP_END)
    return (float(r), float(g), float(b), float(a))
