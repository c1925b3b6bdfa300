"""The design search: pymoo over a :class:`~cargoride.design.space.DesignSpace` (docs/design.md).

Objectives and constraints are named functions of an *evaluation*, whatever the evaluator
returns for one design (a dict of metrics, a Dataset row); the evaluator gets a whole
generation at once, so that a truck search runs each generation as one batch. Several
objectives run NSGA-II (Deb et al. 2002), one objective a genetic algorithm or differential
evolution. The run is seeded (pymoo's own ``numpy.random.Generator``), so that the designs of
every generation follow from the seed and the evaluations before it. After every generation
the evaluated designs and their values are written to a checkpoint (numbers only, a ``.npz``
file read without unpickling, written atomically by :func:`cargoride.files.atomic_output`); a
resumed run replays the algorithm from the seed with the stored values instead of evaluating
(checking that it asks for the very designs stored) and continues exactly as the uninterrupted
run would have.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pymoo.core.problem import Problem
from pymoo.core.termination import NoTermination
from pymoo.problems.static import StaticProblem

from cargoride.design.space import Design, DesignSpace
from cargoride.errors import InputError, UnknownNameError
from cargoride.files import atomic_output

Evaluation = Any
Evaluator = Callable[[list[Design]], Sequence[Evaluation]]
METHODS = ("auto", "nsga2", "ga", "de")
CHECKPOINT_FORMAT = "cargoride-design-checkpoint-2"
FAILED = 1e30  # what a non-finite objective or constraint value is replaced by [-]


@dataclass(frozen=True)
class Objective:
    """A quantity to minimise (or maximise): ``function(evaluation) -> float`` [``units``]."""

    name: str
    function: Callable[[Evaluation], float]
    sense: Literal["min", "max"] = "min"
    units: str = ""

    def __post_init__(self) -> None:
        if self.sense not in ("min", "max"):
            raise UnknownNameError(f"objective {self.name!r} sense", self.sense, ("min", "max"))


@dataclass(frozen=True)
class Constraint:
    """A limit a design must keep: ``function(evaluation) <= upper``."""

    name: str
    function: Callable[[Evaluation], float]
    upper: float = 0.0


@dataclass
class DesignResult:
    """What a design search found.

    Attributes
    ----------
    space : the design space searched.
    objectives, constraints : their names, in order.
    X, F, G : every evaluated design's search coordinates, objective values (in the sense
        asked: a maximised objective is reported as it is, not negated) and constraint margins
        ``function - upper`` (feasible where all are <= 0), one row per design.
    generation : the generation (1, 2, ...) that evaluated each row.
    front : the rows of the final non-dominated feasible set (for one objective, the best),
        sorted by the first objective.
    signs : per objective 1 (minimised) or -1 (maximised): ``F * signs`` is minimised.
    resumed : how many of the generations were read from the checkpoint, not evaluated.
    """

    space: DesignSpace
    objectives: tuple[str, ...]
    constraints: tuple[str, ...]
    X: np.ndarray
    F: np.ndarray
    G: np.ndarray
    generation: np.ndarray
    front: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    signs: np.ndarray = field(default_factory=lambda: np.ones(0))
    resumed: int = 0

    def designs(self, rows: Sequence[int] | np.ndarray | None = None) -> list[Design]:
        """The designs of ``rows`` (default the front).

        Parameters
        ----------
        rows : indices into ``X``; ``None`` for :attr:`front`.

        Returns
        -------
        list of dict
            Variable name to value, one per row.
        """
        rows = self.front if rows is None else np.asarray(rows, dtype=int)
        return self.space.decode_all(self.X[rows]) if len(rows) else []

    @property
    def feasible(self) -> np.ndarray:
        """One boolean per evaluated design: does it keep every constraint?"""
        if self.G.shape[1] == 0:
            return np.ones(len(self.X), bool)
        return np.asarray(np.all(self.G <= 0.0, axis=1))


class _Box(Problem):
    """The search box pymoo sees; evaluation happens outside (ask and tell)."""

    def __init__(self, space: DesignSpace, n_obj: int, n_constr: int):
        low, high = space.bounds()
        super().__init__(n_var=len(low), n_obj=n_obj, n_ieq_constr=n_constr, xl=low, xu=high)


def make_algorithm(method: str, n_obj: int, population: int):  # type: ignore[no-untyped-def]
    """The pymoo algorithm of ``method`` for ``n_obj`` objectives.

    Parameters
    ----------
    method : ``"auto"`` (NSGA-II for several objectives, GA for one), ``"nsga2"``, ``"ga"``
        or ``"de"``.
    n_obj : the number of objectives.
    population : designs per generation.

    Returns
    -------
    pymoo.core.algorithm.Algorithm
        Not yet set up.
    """
    if method not in METHODS:
        raise UnknownNameError("method", method, METHODS)
    if population < 2:
        raise InputError("population", population, "at least 2 designs per generation")
    if method == "auto":
        method = "nsga2" if n_obj > 1 else "ga"
    if n_obj > 1 and method != "nsga2":
        raise InputError("method", method, '"nsga2" or "auto" for several objectives')
    if method == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2

        return NSGA2(pop_size=population)
    if method == "de":
        from pymoo.algorithms.soo.nonconvex.de import DE

        return DE(pop_size=population)
    from pymoo.algorithms.soo.nonconvex.ga import GA

    return GA(pop_size=population)


def optimise(
    space: DesignSpace,
    evaluate: Evaluator,
    objectives: Sequence[Objective],
    constraints: Sequence[Constraint] = (),
    *,
    generations: int = 40,
    population: int = 48,
    seed: int = 1,
    method: str = "auto",
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: Callable[[int, int, dict[str, float]], None] | None = None,
) -> DesignResult:
    """Search ``space`` for the designs that minimise ``objectives`` within ``constraints``.

    Parameters
    ----------
    space : the variables and their bounds.
    evaluate : called once per generation with the generation's designs; returns one
        evaluation per design, which the objectives and constraints read.
    objectives : one (a single-objective method) or several (NSGA-II).
    constraints : limits every design must keep.
    generations : generations to run in all (a resumed run counts those already done).
    population : designs per generation.
    seed : the seed of the algorithm's random numbers: the same seed gives the same result.
    method : ``"auto"``, ``"nsga2"``, ``"ga"`` or ``"de"`` (:func:`make_algorithm`).
    checkpoint : a file the state is written to after every generation; ``None`` for none.
    resume : continue from ``checkpoint`` if it exists (it must be of the same search).
    progress : called after every generation with (generation, generations, best-so-far
        value of each objective among the feasible designs, NaN while there is none).

    Returns
    -------
    DesignResult
    """
    if not objectives:
        raise InputError("objectives", [], "at least one objective")
    if generations < 1:
        raise InputError("generations", generations, "at least 1")
    n_obj, n_con = len(objectives), len(constraints)
    signs = np.array([-1.0 if o.sense == "max" else 1.0 for o in objectives])
    key = _fingerprint(space, objectives, constraints, population, seed, method)
    stored = _load(checkpoint, key) if resume and checkpoint is not None else []
    algorithm = make_algorithm(method, n_obj, population)
    algorithm.setup(_Box(space, n_obj, n_con), termination=NoTermination(), seed=seed)
    rows: list[tuple[np.ndarray, np.ndarray, np.ndarray, int]] = []
    while len(rows) < generations:
        pop = algorithm.ask()
        X = np.asarray(pop.get("X"), dtype=float)
        done = len(rows)
        if done < len(stored):  # replay: the values this generation had
            X_stored, F, G = stored[done]
            if not np.array_equal(X_stored, X):
                raise InputError(
                    "checkpoint",
                    str(checkpoint),
                    f"a checkpoint this search reproduces (generation {done + 1} asks for "
                    "other designs: written by another version of cargoride or pymoo?)",
                )
        else:
            values = list(evaluate(space.decode_all(X)))
            if len(values) != len(X):
                raise InputError("evaluator", len(values), f"one evaluation per design ({len(X)})")
            F = _finite([[o.function(v) for o in objectives] for v in values], n_obj)
            G = _finite([[c.function(v) - c.upper for c in constraints] for v in values], n_con)
        known = {"F": F * signs, "G": G} if n_con else {"F": F * signs}
        _set_values(pop, StaticProblem(algorithm.problem, **known), X)
        algorithm.tell(infills=pop)
        rows.append((X, F, G, done + 1))
        if checkpoint is not None and done >= len(stored):
            _save(checkpoint, key, rows)
        if progress is not None:
            progress(len(rows), generations, _best(rows, objectives))
    result = _result(space, objectives, constraints, algorithm, rows, signs)
    result.resumed = min(len(stored), len(rows))
    return result


def _set_values(pop, problem: Problem, X: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    """Give the population its known values, as pymoo's ``Evaluator`` does (F, G, H and the
    constraint violation and feasibility derived from them)."""
    out = problem.evaluate(X, return_values_of=["F", "G", "H"], return_as_dictionary=True)
    for name, value in out.items():
        if value is not None:
            pop.set(name, value)
    pop.apply(lambda individual: individual.evaluated.update(out.keys()))


def _finite(values: list[list[float]], width: int) -> np.ndarray:
    """Values as an array (designs x width); a failed (non-finite) value counts as very bad."""
    array = np.asarray(values, dtype=float).reshape(len(values), width)
    return np.where(np.isfinite(array), array, FAILED)


def _best(rows: list, objectives: Sequence[Objective]) -> dict[str, float]:
    """The best value of each objective over the feasible designs evaluated so far."""
    F = np.concatenate([r[1] for r in rows])
    G = np.concatenate([r[2] for r in rows])
    ok = np.all(G <= 0.0, axis=1) & np.all(F < FAILED, axis=1)
    best = {}
    for j, o in enumerate(objectives):
        column = F[ok, j]
        best[o.name] = (
            float(np.nan)
            if column.size == 0
            else float(column.max() if o.sense == "max" else column.min())
        )
    return best


def _result(space, objectives, constraints, algorithm, rows, signs) -> DesignResult:  # type: ignore[no-untyped-def]
    X = np.concatenate([r[0] for r in rows])
    F = np.concatenate([r[1] for r in rows])
    G = np.concatenate([r[2] for r in rows])
    generation = np.concatenate([np.full(len(r[0]), r[3]) for r in rows])
    result = DesignResult(
        space,
        tuple(o.name for o in objectives),
        tuple(c.name for c in constraints),
        X,
        F,
        G,
        generation,
    )
    opt = algorithm.opt
    front: list[int] = []
    if opt is not None and len(opt):
        feasible = np.asarray(opt.get("FEAS")).ravel()
        for x in np.asarray(opt.get("X"), dtype=float)[feasible]:
            front.append(int(np.flatnonzero(np.all(X == x, axis=1))[0]))
    front_rows = np.unique(np.array(front, dtype=int))
    if front_rows.size:
        front_rows = front_rows[np.argsort(F[front_rows, 0] * signs[0], kind="stable")]
    result.front = front_rows
    result.signs = signs
    return result


def _fingerprint(space, objectives, constraints, population, seed, method) -> str:  # type: ignore[no-untyped-def]
    """A digest of what makes two searches the same search (a checkpoint must match it)."""
    low, high = space.bounds()
    text = json.dumps(
        {
            "variables": [repr(v) for v in space.variables],
            "bounds": [low.tolist(), high.tolist()],
            "objectives": [(o.name, o.sense) for o in objectives],
            "constraints": [(c.name, c.upper) for c in constraints],
            "population": population,
            "seed": seed,
            "method": method,
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _save(path: str | Path, key: str, rows: list) -> None:
    """Write the designs and values of every generation so far (arrays only)."""
    arrays: dict[str, np.ndarray] = {"format": np.array(CHECKPOINT_FORMAT), "key": np.array(key)}
    for i, (X, F, G, _) in enumerate(rows):
        arrays.update({f"X{i}": X, f"F{i}": F, f"G{i}": G})
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        np.savez(handle, **arrays)  # type: ignore[arg-type]


def _load(path: str | Path, key: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The stored generations of the checkpoint ``path``; none if it does not exist yet."""
    path = Path(path)
    if not path.exists():
        return []
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError) as error:
        reason = f"a readable design checkpoint ({error})"
        raise InputError("checkpoint", str(path), reason) from None
    if str(arrays.get("format", "")) != CHECKPOINT_FORMAT:
        raise InputError("checkpoint", str(path), f"a {CHECKPOINT_FORMAT} file")
    if str(arrays.get("key", "")) != key:
        raise InputError(
            "checkpoint",
            str(path),
            "a checkpoint of the same search (design space, objectives, constraints, "
            "population, seed and method); start a new output folder for a changed search",
        )
    stored: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    while f"X{len(stored)}" in arrays:
        i = len(stored)
        stored.append((arrays[f"X{i}"], arrays[f"F{i}"], arrays[f"G{i}"]))
    return stored
