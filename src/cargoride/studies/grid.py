"""Study grids: a base scenario and its axes; every combination of one value per axis is a
*case* (see :mod:`cargoride.studies.runner`), and :meth:`Study.assemble` builds the study's
Dataset from the cases' outputs.

The study's result is an xarray Dataset with one dimension per axis: every metric of
:data:`cargoride.metrics.METRICS` under its name, units and dimensions (peak and RMS of pallet
heave, pitch, roll; ``peak_acc`` and ``rms_acc`` over ``cargo_item``; damper stroke and force,
...; the steady-state heave amplitude and transmissibility of four-post cases), ``status``
(:class:`cargoride.solver.status.Status`, ``not_run`` for a case not run yet), ``message`` and
``warnings`` of each case, and the time histories the study asks for over an extra ``time``
dimension.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from cargoride.errors import InputError
from cargoride.metrics import CARGO_ITEM, METRICS, from_records
from cargoride.results import file_attrs
from cargoride.solver.status import Status, status_attrs
from cargoride.vehicle.assembly import COORDINATE_UNITS, COORDINATES
from cargoride.version import __version__

HISTORY_UNITS = {
    name: units
    for name, units in zip(COORDINATES, COORDINATE_UNITS, strict=True)
    if name in ("z_p", "theta_p", "phi_p", "z_c", "theta_c", "phi_c")
}
"""The channels a study can keep the time histories of, and their units."""


@dataclass(frozen=True)
class Axis:
    """One dimension of a study grid.

    Parameters
    ----------
    name : dimension name in the result Dataset.
    values : coordinate values (numbers or strings), one per grid point.
    patches : for each value, the change it makes to the base scenario (a nested dict merged
        into it; a road dict of another ``type`` replaces the road).
    attrs : coordinate attributes (``units``, ``long_name``).
    """

    name: str
    values: tuple[Any, ...]
    patches: tuple[dict[str, Any], ...]
    attrs: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.values) != len(self.patches) or not self.values:
            raise InputError(f"axis {self.name!r}", len(self.values), "one patch per value, >= 1")
        if len(set(self.values)) != len(self.values):
            raise InputError(f"axis {self.name!r} values", list(self.values), "distinct values")

    @classmethod
    def over(
        cls,
        name: str,
        path: str,
        values: Iterable[Any],
        units: str | None = None,
        long_name: str | None = None,
        labels: Iterable[Any] | None = None,
    ) -> Axis:
        """An axis setting the scenario field ``path`` (dotted: ``"road.seed"``) to each value.

        ``labels`` are the coordinate values (default: the values themselves; needed when the
        values are dicts).
        """
        values = list(values)
        coords = list(labels) if labels is not None else values
        if any(isinstance(v, dict | list) for v in coords):
            raise InputError(f"axis {name!r}", coords, "scalar labels for dict or list values")
        attrs = {"field": path}
        if units:
            attrs["units"] = units
        if long_name:
            attrs["long_name"] = long_name
        patches = tuple(nested(path, value) for value in values)
        return cls(name, tuple(_plain(c) for c in coords), patches, attrs)

    @classmethod
    def choices(
        cls,
        name: str,
        patches: dict[Any, dict[str, Any]],
        units: str | None = None,
        long_name: str | None = None,
    ) -> Axis:
        """An axis of named patches: ``{"bump": {"road": {...}, "duration": 8.0}, ...}``."""
        attrs = {}
        if units:
            attrs["units"] = units
        if long_name:
            attrs["long_name"] = long_name
        return cls(name, tuple(patches), tuple(patches.values()), attrs)


def nested(path: str, value: Any) -> dict[str, Any]:
    """``nested("road.seed", 3) == {"road": {"seed": 3}}``."""
    keys = [k for k in path.split(".") if k]
    if not keys:
        raise InputError("axis field", path, "a dotted scenario field such as 'road.seed'")
    out: Any = value
    for key in reversed(keys):
        out = {key: out}
    return dict(out)


def merge(base: dict[str, Any], patch: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge ``patch`` into a copy of ``base``; a dict with another ``type`` replaces."""
    out = copy.deepcopy(base)
    for key, value in patch.items():
        old = out.get(key)
        if isinstance(value, dict) and isinstance(old, dict):
            replaces = "type" in value and value.get("type") != old.get("type")
            out[key] = copy.deepcopy(value) if replaces else merge(old, value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


RESERVED_NAMES = frozenset(
    {
        "status",
        "message",
        "warnings",
        "time",
        "transmissibility",
        "heave_amplitude",
        "heave_phase",
        "steady_change",
        "elapsed",
        "cpu_time",
    }
)
RESERVED_NAMES = RESERVED_NAMES | frozenset(HISTORY_UNITS) | frozenset(METRICS)
RESERVED_NAMES = RESERVED_NAMES | {CARGO_ITEM, "damper", "wheel"}
MAX_CASES = 1_000_000


@dataclass(frozen=True)
class Study:
    """A grid of scenarios (see the module docstring).

    Parameters
    ----------
    name : study name (the Dataset's ``study`` attribute and its file name).
    base : the base scenario (the schema of :mod:`cargoride.scenario`).
    axes : the grid's dimensions, outermost first.
    history : channels whose time histories the study keeps (``z_p``, ``theta_p``, ...).
    description : one line for reports.
    base_dir : folder that relative paths inside the scenario (damper or road files) are
        relative to.
    """

    name: str
    base: dict[str, Any]
    axes: tuple[Axis, ...]
    history: tuple[str, ...] = ()
    description: str = ""
    base_dir: str = "."

    def __post_init__(self) -> None:
        names = [a.name for a in self.axes]
        cases = math.prod(len(a.values) for a in self.axes)
        if cases > MAX_CASES:
            raise InputError(
                f"study {self.name!r} cases", cases, f"at most {MAX_CASES:.0e} cases in one study"
            )
        if len(set(names)) != len(names):
            raise InputError(f"study {self.name!r} axes", names, "distinct axis names")
        for name in names:
            if name in RESERVED_NAMES or name.startswith(("peak_", "rms_")):
                raise InputError(
                    "axis name",
                    name,
                    "a name that is not a result variable (status, message, warnings, time, "
                    "channels, peak_* and rms_* metrics)",
                )
        unknown = [c for c in self.history if c not in HISTORY_UNITS]
        if unknown:
            raise InputError("history", unknown, f"channels among {', '.join(HISTORY_UNITS)}")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    def cases(self) -> list[dict[str, Any]]:
        """Every case of the grid in C order: ``{"id", "study", "coords", "scenario", ...}``."""
        out = []
        for combination in itertools.product(*(range(len(a.values)) for a in self.axes)):
            scenario = copy.deepcopy(self.base)
            coords = {}
            for axis, k in zip(self.axes, combination, strict=True):
                scenario = merge(scenario, axis.patches[k])
                coords[axis.name] = axis.values[k]
            out.append(make_case(scenario, self.history, self.name, coords, base_dir=self.base_dir))
        return out

    def assemble(self, outputs: dict[str, dict[str, Any]]) -> xr.Dataset:
        """The study Dataset from the outputs of its cases (by case id; missing cases NaN)."""
        cases = self.cases()
        shape = self.shape
        results = [outputs.get(case["id"]) for case in cases]
        metrics = from_records(
            [None if r is None else r["metrics"] for r in results], self.dims, shape
        )
        data: dict[str, Any] = {str(name): v for name, v in metrics.data_vars.items()}
        status = [Status.NOT_RUN if r is None else r["status"] for r in results]
        data["status"] = (
            self.dims,
            np.array(status, dtype=np.int64).reshape(shape),
            status_attrs(),
        )
        message = np.array(["not run" if r is None else r["message"] for r in results])
        data["message"] = (
            self.dims,
            message.astype(object).reshape(shape),
            {"long_name": "case message"},
        )
        warnings = ["" if r is None else "; ".join(r["warnings"]) for r in results]
        data["warnings"] = (
            self.dims,
            np.array(warnings, dtype=object).reshape(shape),
            {"long_name": "simulation warnings (damper stroke, tyre lift-off)"},
        )
        coords: dict[str, Any] = {
            a.name: (a.name, list(a.values), {"long_name": a.name} | dict(a.attrs))
            for a in self.axes
        } | {str(name): c for name, c in metrics.coords.items()}
        histories = [r["history"] for r in results if r is not None and r.get("history")]
        if self.history and histories:
            longest = max(histories, key=lambda h: h["time"].size)
            t = longest["time"]
            coords["time"] = (
                "time",
                t,
                {"units": "s", "long_name": "time", "standard_name": "time"},
            )
            for channel in self.history:
                values = np.full((len(results), t.size), np.nan)
                for i, r in enumerate(results):
                    if r is not None and r.get("history"):
                        series = r["history"][channel]
                        values[i, : series.size] = series
                data[channel] = (
                    (*self.dims, "time"),
                    values.reshape((*shape, t.size)),
                    {"units": HISTORY_UNITS[channel], "long_name": f"{channel} time history"},
                )
        attrs = {
            **file_attrs(f"cargoride study {self.name}"),
            "study": self.name,
            "description": self.description,
            "base_scenario": json.dumps(self.resolved_base(), sort_keys=True),
            "axes": json.dumps(
                {a.name: dict(zip(map(str, a.values), a.patches, strict=True)) for a in self.axes}
            ),
            "cargoride_version": __version__,
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def resolved_base(self) -> dict[str, Any]:
        """The base scenario with every default (solver settings included) filled in.

        A base that is only valid once the axes complete it is recorded as given.
        """
        from cargoride.scenario import scenario_from_dict

        try:
            return scenario_from_dict(self.base, f"study {self.name}", self.base_dir).resolved()
        except InputError:
            return self.base


RECORD_FORMAT = 2
"""The format of a finished case's record: 2 = ``status`` a :class:`Status` value, metrics as
:func:`cargoride.metrics.record` gives them (1: status text, flat metric names)."""


def make_case(
    scenario: dict[str, Any],
    history: Sequence[str] = (),
    study: str = "",
    coords: dict[str, Any] | None = None,
    base_dir: str = ".",
) -> dict[str, Any]:
    """A case dict; its ``id`` hashes what determines its outputs.

    That is the scenario, the histories kept, the folder relative paths start from, the
    cargoride version and :data:`RECORD_FORMAT` (so that ``resume`` never mixes results of two
    versions or two record formats).
    """
    what = {
        "scenario": scenario,
        "history": list(history),
        "version": __version__,
        "record": RECORD_FORMAT,
    }
    if base_dir != ".":
        what["base_dir"] = str(base_dir)
    key = json.dumps(what, sort_keys=True)
    return {
        "id": hashlib.sha256(key.encode()).hexdigest()[:20],
        "study": study,
        "coords": dict(coords or {}),
        "scenario": scenario,
        "history": list(history),
        "base_dir": str(base_dir),
    }


__all__ = ["HISTORY_UNITS", "MAX_CASES", "Axis", "Study", "make_case", "merge", "nested"]
