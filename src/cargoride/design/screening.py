"""Sobol sensitivity screening of a design space before optimising (SALib; docs/design.md).

Saltelli's sampling of the search box (Sobol' sequence, ``N (D + 2)`` designs for D
variables, first and total order only) is evaluated in ONE call of the evaluator (one batch
for the truck), and each output's first-order index S1 (the share of its variance a variable
explains alone) and total index ST (with all its interactions) are estimated (Saltelli et al.
2010, "Variance based sensitivity analysis of model output", Comput. Phys. Commun. 181).
A variable with ST near 0 can be fixed before the search.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from cargoride.design.engine import Evaluator, Objective
from cargoride.design.space import DesignSpace
from cargoride.errors import InputError


def sobol_screening(
    space: DesignSpace,
    evaluate: Evaluator,
    outputs: Sequence[Objective],
    samples: int = 64,
    seed: int = 1,
) -> pd.DataFrame:
    """First-order and total Sobol indices of each output against each variable.

    Parameters
    ----------
    space : the design space (its search box is sampled).
    evaluate : the evaluator, called once with every sampled design.
    outputs : the quantities screened (objectives or any named functions of an evaluation).
    samples : the base sample size N, a power of 2; ``N (D + 2)`` designs are evaluated.
    seed : the seed of the scrambled Sobol' sequence.

    Returns
    -------
    pandas.DataFrame
        One row per (output, variable): ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (95 %
        bootstrap half-widths).
    """
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample

    if samples < 2 or samples & (samples - 1):
        raise InputError("samples", samples, "a power of 2, at least 2")
    low, high = space.bounds()
    problem = {
        "num_vars": len(low),
        "names": list(space.names),
        "bounds": np.column_stack([low, high]).tolist(),
    }
    X = sample.sample(problem, samples, calc_second_order=False, seed=seed)
    values = list(evaluate(space.decode_all(X)))
    rows = []
    for output in outputs:
        Y = np.array([output.function(v) for v in values], dtype=float)
        if not np.all(np.isfinite(Y)):
            raise InputError(f"output {output.name!r}", "non-finite values", "finite values")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a constant output: 0/0
            indices = analyze.analyze(problem, Y, calc_second_order=False, seed=seed)
        for j, name in enumerate(space.names):
            rows.append(
                {
                    "output": output.name,
                    "variable": name,
                    "S1": float(indices["S1"][j]),
                    "S1_conf": float(indices["S1_conf"][j]),
                    "ST": float(indices["ST"][j]),
                    "ST_conf": float(indices["ST_conf"][j]),
                }
            )
    return pd.DataFrame(rows).set_index(["output", "variable"])


WIDE = 0.1
"""A Sobol index whose 95 % bootstrap half-width exceeds this cannot tell a variable that
matters from one that can be fixed (the indices lie in 0 .. 1). [-]"""


def wide_intervals(table: pd.DataFrame, width: float = WIDE) -> pd.DataFrame:
    """The indices of a :func:`sobol_screening` table too uncertain to screen with.

    Parameters
    ----------
    table : the screening table (``S1``, ``S1_conf``, ``ST``, ``ST_conf`` per output and
        variable).
    width : the largest 95 % half-width accepted. [-]

    Returns
    -------
    pandas.DataFrame
        One row per index whose half-width exceeds ``width`` (NaN counts as too wide):
        ``output``, ``variable``, ``index`` (``S1`` or ``ST``), ``value``, ``half_width``;
        the widest first.
    """
    rows = []
    for (output, variable), row in table.iterrows():
        for index in ("S1", "ST"):
            half = float(row[f"{index}_conf"])
            if not half <= width:
                rows.append({"output": output, "variable": variable, "index": index,
                             "value": float(row[index]), "half_width": half})  # fmt: skip
    columns = ["output", "variable", "index", "value", "half_width"]
    wide = pd.DataFrame(rows, columns=columns)
    return wide.sort_values("half_width", ascending=False, na_position="first", ignore_index=True)
