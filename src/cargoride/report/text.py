"""Text in figures: a user's string (a scenario, sweep or axis name, a value, a unit) is shown
as typed, never read as matplotlib mathtext."""

from __future__ import annotations


def plain(text: object) -> str:
    r"""``text`` as a string with every ``$`` escaped, so that a figure shows it as typed.

    matplotlib reads what stands between two ``$`` as mathtext and raises ``ValueError`` on
    what mathtext cannot parse (a scenario named ``"$x^$"`` stopped the plot step); an escaped
    ``\$`` is drawn as ``$``.

    >>> plain("from $5 to $6")
    'from \\$5 to \\$6'
    """
    return str(text).replace("$", r"\$")
