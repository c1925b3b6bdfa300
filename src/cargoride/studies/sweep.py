"""User-defined sweeps: a TOML file naming a base scenario and the grid's axes.

::

    name = "bump: current x seed"
    scenario = "../examples/bump.toml"     # optional base scenario file (relative to this file)
    history = ["z_p"]                      # optional: time histories to keep

    [base]                                 # optional: changes to the base scenario
    duration = 8.0

    [[axis]]
    name = "current"                       # the dimension's name
    field = "current"                      # dotted scenario field it sets
    values = [0.0, 0.5, 1.0, 1.6]
    units = "A"

    [[axis]]
    name = "seed"
    field = "road.seed"
    range = { start = 1, stop = 21 }       # or values = [...], linspace = {start, stop, num},
    monte_carlo = true                     # logspace = {start, stop, num}; averaged in the report

    [[axis]]
    name = "road"                          # named choices: each a patch of the scenario
    choices = { smooth = { road = { type = "iso8608", class = "B" } },
                rough = { road = { type = "iso8608", class = "E" } } }

Any scenario field can be an axis, including Monte Carlo over road seeds. Every value of every
axis is validated before the sweep starts (:func:`axis_variants`), so a misspelt field fails at
once with its name.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from cargoride.errors import InputError, with_source
from cargoride.studies.grid import HISTORY_UNITS, MAX_CASES, Axis, Study
from cargoride.toml_files import model_keys, read_toml, schema_error


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Span(_Strict):
    start: float = Field(allow_inf_nan=False, strict=True)
    stop: float = Field(allow_inf_nan=False, strict=True)
    num: int = Field(default=5, ge=1, le=100_000, strict=True)


class _Range(_Strict):  # strict: true is not 1
    start: int = Field(strict=True)
    stop: int = Field(strict=True)
    step: int = Field(default=1, strict=True)

    @model_validator(mode="after")
    def _nonzero_step(self) -> _Range:
        if self.step == 0:
            raise ValueError("range step must not be 0")
        return self


class AxisSpec(_Strict):
    """One ``[[axis]]`` table of a sweep file (exactly one of the value sources)."""

    name: str
    field: str | None = None
    values: list[Any] | None = None
    labels: list[Any] | None = None
    range: _Range | None = None
    linspace: _Span | None = None
    logspace: _Span | None = None
    choices: dict[str, dict[str, Any]] | None = None
    units: str | None = None
    long_name: str | None = None
    monte_carlo: bool = False

    @model_validator(mode="after")
    def _one_source(self) -> AxisSpec:
        sources = [
            s
            for s in ("values", "range", "linspace", "logspace", "choices")
            if getattr(self, s) is not None
        ]
        if len(sources) != 1:
            raise ValueError(
                f"axis {self.name!r}: give exactly one of values, range, linspace, logspace, "
                f"choices (got {', '.join(sources) or 'none'})"
            )
        if self.choices is None and self.field is None:
            raise ValueError(f"axis {self.name!r}: 'field' names the scenario field it sets")
        if self.logspace is not None and not min(self.logspace.start, self.logspace.stop) > 0:
            raise ValueError(f"axis {self.name!r}: logspace start and stop must be > 0")
        return self

    def axis(self) -> Axis:
        """The runner's :class:`Axis`."""
        if self.choices is not None:
            axis = Axis.choices(self.name, self.choices, self.units, self.long_name)
        else:
            axis = Axis.over(
                self.name, str(self.field), self._values(), self.units, self.long_name, self.labels
            )
        if self.monte_carlo:
            axis.attrs["monte_carlo"] = "true"
        return axis

    def count(self) -> int:
        """Number of values, computed without making them (a range of 1e9 seeds is one number)."""
        if self.values is not None:
            return len(self.values)
        if self.range is not None:
            return len(range(self.range.start, self.range.stop, self.range.step))
        if self.choices is not None:
            return len(self.choices)
        span = self.linspace or self.logspace
        assert span is not None
        return span.num

    def checked_indices(self) -> Sequence[int]:
        """The values whose scenarios validation must see: all of a ``values`` list or of
        ``choices``; the two ends of a range, linspace or logspace, whose values are numbers of
        one type between them (their ranges are checked when a case builds its model)."""
        count = self.count()
        if self.values is not None or self.choices is not None:
            return range(count)
        return sorted({0, count - 1})

    def _values(self) -> list[Any]:
        if self.values is not None:
            return list(self.values)
        if self.range is not None:
            return list(range(self.range.start, self.range.stop, self.range.step))
        span = self.linspace or self.logspace
        assert span is not None
        if self.linspace is not None:
            return [float(v) for v in np.linspace(span.start, span.stop, span.num)]
        return [float(v) for v in np.logspace(np.log10(span.start), np.log10(span.stop), span.num)]


class SweepSpec(_Strict):
    """A sweep file (see the module docstring)."""

    name: str = "sweep"
    description: str = ""
    scenario: str | None = None
    base: dict[str, Any] = Field(default_factory=dict)
    history: list[str] = Field(default_factory=list)
    axis: list[AxisSpec]


def sweep_from_dict(data: dict[str, Any], source: str = "<sweep>", base_dir: str = ".") -> Study:
    """Validate a sweep given as a dict and return its :class:`Study` (every case checked)."""
    from cargoride.scenario import load_scenario, scenario_from_dict
    from cargoride.studies.grid import merge

    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as error:
        raise schema_error(error, source, "sweep", model_keys(SweepSpec)) from None
    if not spec.axis:
        raise InputError("axis", [], "at least one [[axis]] table", source)
    unknown = [c for c in spec.history if c not in HISTORY_UNITS]
    if unknown:
        raise InputError("history", unknown, f"channels among {', '.join(HISTORY_UNITS)}", source)
    base: dict[str, Any] = {}
    if spec.scenario is not None:
        path = Path(spec.scenario)
        path = path if path.is_absolute() else Path(base_dir) / path
        base = load_scenario(path).resolved()
    base = merge(base, spec.base)
    cases = math.prod(a.count() for a in spec.axis)
    if cases > MAX_CASES:
        counts = " x ".join(f"{a.count()} {a.name}" for a in spec.axis)
        raise InputError(
            "axis", f"{counts} = {cases:.3g} cases", f"at most {MAX_CASES:.0e} cases", source
        )
    try:
        study = Study(
            spec.name,
            base,
            tuple(a.axis() for a in spec.axis),
            tuple(spec.history),
            spec.description,
            base_dir,
        )
    except InputError as error:
        raise with_source(error, source) from None
    checked = [a.checked_indices() for a in spec.axis]
    for coords, scenario in axis_variants(study, checked):
        where = ", ".join(f"{k} = {v!r}" for k, v in coords.items())
        scenario_from_dict(scenario, source=f"{source} (case {where})", base_dir=base_dir)
    return study


def axis_variants(
    study: Study, checked: Sequence[Sequence[int]]
) -> Iterator[tuple[dict[str, Any], dict[str, Any]]]:
    """The first case, then each value ``checked[i]`` of each axis ``i`` with the other axes at
    their first value, as ``(coords, scenario)``: ``1 + sum(len - 1)`` scenarios, not
    ``prod(len)``.

    Validating these checks every kind of value of every axis (a misspelt field, a value of the
    wrong type) in seconds for a grid of 1e6 cases, where validating every case took minutes.
    A value that is only invalid together with a particular value of another axis fails in its
    own case, which is recorded as failed with the message.
    """
    from cargoride.studies.grid import merge

    for i, indices in enumerate(checked):
        for k in indices:
            if k == 0 and i > 0:
                continue  # the first case, already given
            scenario, coords = study.base, {}
            for j, other in enumerate(study.axes):
                pick = k if j == i else 0
                scenario = merge(scenario, other.patches[pick])
                coords[other.name] = other.values[pick]
            yield coords, scenario


def load_sweep(path: str | Path) -> Study:
    """Read a sweep TOML file (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise InputError("sweep file", str(path), "an existing TOML file")
    data = read_toml(path, "sweep file")
    return sweep_from_dict(data, str(path), str(path.parent.resolve()))


__all__ = ["AxisSpec", "SweepSpec", "load_sweep", "sweep_from_dict"]
