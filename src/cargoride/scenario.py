"""Scenario files (TOML): what to simulate, validated by pydantic, unknown keys rejected.

A scenario names a vehicle preset (with overrides), a cargo layout, the dampers, a road, the
damper current, the duration, the output rate and the solver settings::

    name = "paper bump at 0.5 A"
    duration = 10.0          # [s]; default 10 s, or 42 s on an ISO 8608 road (item PSDs)
    sample_rate = 1000.0     # [Hz]
    current = 0.5            # [A], one value or four (fl, fr, rl, rr)

    [vehicle]
    preset = "paper"
    layout = "A"             # A, B, C; or give `cargo = [...]` items instead
    geometry = "paper-table3"
    truck = { primary_damping = 1500.0 }   # overrides of any Truck field

    [damper]
    preset = "paper-prototype"             # or file = "my_damper.toml"

    [road]
    type = "bump"            # harmonic | bump | iso8608 | measured | four-post
    height = 0.15

    [solver]
    rtol = 1e-6

    [control]                # optional: a semi-active law instead of the constant current
    law = "skyhook"          # constant | skyhook | skyhook_continuous | groundhook | hybrid
                             # | add | sh_add | clipped_optimal | force_tracking | schedule
                             # (docs/control.md); current is then the initial one
                             # schedule = [[0.0, 0.0], [2.0, 1.5]]: (t [s], I [A]) points,
                             # or schedule_file = "profile.csv" (columns t [s], I [A])
    rate = 1000.0            # [Hz] controller sample-and-hold
    slew_rate = 200.0        # [A/s] optional limit on the command's rate of change
    seed = 0                 # the sensors' noise seed
    [control.sensors.v_s]    # optional, per sensor (v_s, v_u, a_s, v_rel, stroke, force)
    noise = 0.01             # std in the sensor's unit; cutoff [Hz] low-pass; delay [s]
    [cargo]                  # the cargo metrics (cargoride.item_metrics.CargoOptions)
    profile = "mil_std_810h_common_carrier"   # a shipped profile, or a profile .toml file
    band = [1.0, 200.0]      # Grms band [Hz]
    segment_duration = 2.0   # Welch segment [s]: the PSD resolution is its inverse

Cargo items listed under ``[vehicle] cargo`` may give a ``fragility`` (critical acceleration
[g]) and a cushion (``cushion_frequency`` [Hz] and ``cushion_damping`` [-], both or neither).

Files are data only (``tomllib``); paths inside a scenario are relative to the scenario file.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import hashlib
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import tomli_w
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    model_validator,
)

from cargoride.control import ControlLaw, Sensor, read_schedule
from cargoride.damper.spencer import MAX_FORCE_SCALE, SpencerDamper
from cargoride.errors import InputError, UnknownKeyError, UnknownNameError, with_source, within
from cargoride.item_metrics import CargoOptions
from cargoride.presets.registry import (
    DEFAULT_DAMPER,
    DEFAULT_VEHICLE,
    damper_preset,
    vehicle_preset,
)
from cargoride.road import (
    BumpRoad,
    FourPostRig,
    HarmonicRoad,
    HaversineBumpRoad,
    ISO8608Road,
    MeasuredRoad,
    Road,
)
from cargoride.simulation import SolverOptions
from cargoride.toml_files import model_keys, read_toml, schema_error
from cargoride.vehicle.parameters import (
    CargoItem,
    Pallet,
    SecondarySuspension,
    Truck,
    TruckConfiguration,
)

if TYPE_CHECKING:
    from cargoride.vehicle.assembly import VehicleModel


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _not_a_boolean(value: Any) -> Any:
    if isinstance(value, bool):
        raise ValueError("a number, not true or false")
    return value


Number = Annotated[float, Strict()]
"""A float field: a TOML float or integer; ``true`` and ``"1.5"`` are refused (pydantic would
read ``true`` as 1.0)."""
Whole = Annotated[int, BeforeValidator(_not_a_boolean)]
"""An integer field: a TOML integer (or a whole float); ``true`` is refused."""


class CargoItemSpec(_Strict):
    name: str
    mass: Number
    x: Number = CargoItem.x
    y: Number = CargoItem.y
    length: Number = CargoItem.length
    width: Number = CargoItem.width
    height: Number = CargoItem.height
    fragility: Number | None = CargoItem.fragility
    cushion_frequency: Number | None = CargoItem.cushion_frequency
    cushion_damping: Number | None = CargoItem.cushion_damping


class VehicleSpec(_Strict):
    preset: str = DEFAULT_VEHICLE
    layout: str | None = "A"
    cargo: list[CargoItemSpec] | None = None
    geometry: Literal["layout", "paper-table3"] = "paper-table3"
    fixed_centre_of_mass: tuple[Number, Number] | None = None
    truck: dict[str, Number | None] = Field(default_factory=dict)
    pallet: dict[str, Number] = Field(default_factory=dict)
    secondary: dict[str, Number | list[Number]] = Field(default_factory=dict)
    pallet_pitch_inertia: Number | None = None
    pallet_roll_inertia: Number | None = None


class DamperSpec(_Strict):
    """A damper preset, a damper file, or the damper's parameters inline (file layout of
    :mod:`cargoride.damper.io`); a file or inline parameters replace the default preset."""

    preset: str | None = DEFAULT_DAMPER
    file: str | None = None
    parameters: dict[str, Any] | None = None
    overrides: dict[str, Number] = Field(default_factory=dict)
    force_scale: Number = Field(
        default=1.0,
        gt=0.0,
        le=MAX_FORCE_SCALE,
        description="factor on the damper's force for a given motion and current (alpha, c0, "
        "c1, k0 and k1 scaled together); 0.1 sizes the paper's damper for a pallet it would "
        "otherwise lock. [-]",
    )

    @model_validator(mode="after")
    def _one_source(self) -> DamperSpec:
        given = [self.file is not None, self.parameters is not None]
        if sum(given) > 1 or (any(given) and self.preset not in (None, DEFAULT_DAMPER)):
            raise ValueError("give one of damper.preset, damper.file or damper.parameters")
        return self


# The road and solver tables take their keys and defaults from the dataclasses they feed (a test
# checks that every field is a key with the same default, and the reverse).
class HarmonicSpec(_Strict):
    type: Literal["harmonic"]
    height: Number = HarmonicRoad.height
    wavelength: Number = HarmonicRoad.wavelength
    speed: Number = HarmonicRoad.speed


class BumpSpec(_Strict):
    type: Literal["bump"]
    height: Number = BumpRoad.height
    length: Number = BumpRoad.length
    speed: Number = BumpRoad.speed
    distance: Number = BumpRoad.distance


class HaversineSpec(_Strict):
    type: Literal["haversine"]
    height: Number = HaversineBumpRoad.height
    length: Number = HaversineBumpRoad.length
    speed: Number = HaversineBumpRoad.speed
    distance: Number = HaversineBumpRoad.distance


class ISOSpec(_Strict):
    type: Literal["iso8608"]
    speed: Number = ISO8608Road.speed
    k: Number | None = None  # with no class either, ISO8608Road's default k
    road_class: str | None = Field(default=None, alias="class")
    seed: Whole = ISO8608Road.seed
    spacing: Number = ISO8608Road.spacing
    fade_in: Number = ISO8608Road.fade_in
    coherence: Literal["independent", "identical"] = ISO8608Road.coherence
    band: tuple[float, float] = ISO8608Road.band

    @model_validator(mode="after")
    def _k_or_class(self) -> ISOSpec:
        if self.k is not None and self.road_class is not None:
            raise ValueError(
                f"give road.k or road.class, not both (k = {self.k:g}, class = "
                f"{self.road_class!r}: the class would set the roughness and k be ignored)"
            )
        return self


class MeasuredSpec(_Strict):
    type: Literal["measured"]
    file: str
    speed: Number = MeasuredRoad.speed
    sha256: str | None = None  # recorded with results: a changed file is refused on re-run


class FourPostSpec(_Strict):
    type: Literal["four-post"]
    amplitude: Number = FourPostRig.amplitude
    frequency: Number = FourPostRig.frequency


RoadSpec = Annotated[
    HarmonicSpec | BumpSpec | HaversineSpec | ISOSpec | MeasuredSpec | FourPostSpec,
    Field(discriminator="type"),
]


class SolverSpec(_Strict):
    method: str = SolverOptions.method
    rtol: Number = SolverOptions.rtol
    atol_scale: Number = SolverOptions.atol_scale
    max_step: Number | None = SolverOptions.max_step
    first_step: Number = SolverOptions.first_step
    fixed_step: bool = SolverOptions.fixed_step
    divergence_limit: Number = SolverOptions.divergence_limit
    max_steps: Whole | None = SolverOptions.max_steps
    rhs: str = SolverOptions.rhs


class SensorSpec(_Strict):
    """One sensor of ``[control.sensors]`` (:class:`cargoride.control.Sensor`)."""

    noise: Number = Sensor.noise
    cutoff: Number | None = Sensor.cutoff
    delay: Number = Sensor.delay


class ControlSpec(_Strict):
    law: str = ControlLaw.law
    i_max: Number | None = ControlLaw.i_max
    c_sky: Number = ControlLaw.c_sky
    f_ref: Number = ControlLaw.f_ref
    alpha: Number = ControlLaw.alpha
    crossover: Number = ControlLaw.crossover
    rate: Number = ControlLaw.rate
    lqr_displacement: Number = ControlLaw.lqr_displacement
    lqr_velocity: Number = ControlLaw.lqr_velocity
    slew_rate: Number | None = ControlLaw.slew_rate
    sensors: dict[str, SensorSpec] = Field(default_factory=dict)
    seed: Annotated[int, Strict()] = ControlLaw.seed
    schedule: tuple[tuple[Number, Number], ...] = ControlLaw.schedule
    schedule_file: str | None = Field(
        default=None,
        description="a CSV file of the schedule law's points, columns t [s] and I [A] (a header "
        "line optional), relative to the scenario file; instead of an inline schedule. [-]",
    )


class CargoSpec(_Strict):
    """The ``[cargo]`` table: how the cargo metrics are computed (:class:`CargoOptions`)."""

    profile: str | None = CargoOptions.profile
    band: tuple[Number, Number] = CargoOptions.band
    segment_duration: Number = CargoOptions.segment_duration
    window: str = CargoOptions.window
    overlap: Number = CargoOptions.overlap
    q: Number = CargoOptions.q


class Scenario(_Strict):
    """One simulation, as written in a scenario file (see the module docstring)."""

    name: str = "scenario"
    duration: Number = 10.0
    sample_rate: Number = 1000.0
    current: Number | list[Number] = 0.0
    vehicle: VehicleSpec = Field(default_factory=VehicleSpec)
    damper: DamperSpec = Field(default_factory=DamperSpec)
    road: RoadSpec = Field(default_factory=lambda: BumpSpec(type="bump"))
    solver: SolverSpec = Field(default_factory=SolverSpec)
    control: ControlSpec = Field(default_factory=ControlSpec)
    cargo: CargoSpec = Field(default_factory=CargoSpec)
    base_dir: str = Field(default=".", exclude=True)
    source: str = Field(default="<scenario>", exclude=True)

    @model_validator(mode="before")
    @classmethod
    def _random_road_duration(cls, data: Any) -> Any:
        """Without ``duration``, an ISO 8608 road runs long enough for its item PSDs:
        :func:`cargoride.cargo.spectra.random_road_duration` of the ``[cargo]`` table's
        segment (42 s for 2 s segments); every other road 10 s."""
        if not isinstance(data, dict) or "duration" in data:
            return data
        road, cargo = data.get("road"), data.get("cargo")
        if not isinstance(road, dict) or road.get("type") != "iso8608":
            return data
        from cargoride.cargo.spectra import random_road_duration

        segment = cargo.get("segment_duration") if isinstance(cargo, dict) else None
        if not (isinstance(segment, int | float) and not isinstance(segment, bool) and segment > 0):
            segment = CargoOptions.segment_duration  # an invalid one fails in its own field
        return {**data, "duration": random_road_duration(float(segment))}

    def configuration(self) -> TruckConfiguration:
        """The truck, pallet, cargo and dampers this scenario describes."""
        with self._named():
            return build_configuration(self.vehicle, self.damper_model())

    def model(self) -> VehicleModel:
        """The assembled 10-DOF model of :meth:`configuration` (docs/model.md)."""
        from cargoride.vehicle.assembly import build_model

        configuration = self.configuration()
        with self._named():
            return build_model(configuration)

    def damper_model(self) -> SpencerDamper:
        with self._named():
            return build_damper(self.damper, self.base_dir)

    def road_model(self) -> Road:
        with self._named():
            return build_road(self.road, self.base_dir)

    def solver_options(self) -> SolverOptions:
        with self._named():
            return SolverOptions(**self.solver.model_dump())

    def control_law(self) -> ControlLaw:
        """The ``[control]`` table's law; a ``schedule_file`` read relative to the scenario
        file (:func:`cargoride.control.read_schedule`), its currents checked against the
        law's (or the damper's) largest, naming the line."""
        with self._named():
            settings = self.control.model_dump()
            file = settings.pop("schedule_file")
            if file is None:
                return ControlLaw(**settings)
            if settings["law"] != "schedule" or settings["schedule"]:
                raise InputError(
                    "control.schedule_file", file, 'with law = "schedule" and no inline schedule'
                )
            path = _resolve(file, self.base_dir, "control.schedule_file")
            i_max = settings["i_max"] or self.damper_model().max_input
            return ControlLaw(**{**settings, "schedule": read_schedule(path, i_max)})

    def cargo_options(self) -> CargoOptions:
        """The ``[cargo]`` table's options; a profile file relative to the scenario file."""
        with self._named():
            options = self.cargo.model_dump()
            profile = options["profile"]
            if profile is not None and Path(profile).suffix == ".toml":
                options["profile"] = str(_resolve(profile, self.base_dir))
            return CargoOptions(**options)

    def resolved(self) -> dict[str, Any]:
        """The full scenario with every default filled in (stored with every result).

        A damper file is replaced by its parameters and a road or schedule file by its
        absolute path, so that the record re-runs the same simulation from anywhere.
        """
        data = self.model_dump(mode="json", by_alias=True)
        if self.damper.file is not None:
            from cargoride.damper.io import damper_to_dict

            # the file's own parameters; the overrides, then the force scale, apply to them
            # when the record is read, as they did here
            as_filed = self.damper.model_copy(update={"overrides": {}, "force_scale": 1.0})
            with self._named():
                parameters = damper_to_dict(build_damper(as_filed, self.base_dir))
            data["damper"] = {
                "preset": None,
                "file": None,
                "parameters": parameters,
                "overrides": dict(self.damper.overrides),
                "force_scale": self.damper.force_scale,
            }
        if self.control.schedule_file is not None:
            path = _resolve(self.control.schedule_file, self.base_dir, "control.schedule_file")
            data["control"]["schedule_file"] = str(path)
        if data["road"]["type"] == "measured":
            path = _resolve(self.road.file, self.base_dir)  # type: ignore[union-attr]
            data["road"]["file"] = str(path)
            data["road"]["sha256"] = file_sha256(path) if path.is_file() else None
        return data

    def run(self, throw: bool = True):  # type: ignore[no-untyped-def]
        """Simulate this scenario; returns a :class:`cargoride.results.Result`."""
        from cargoride.simulation import simulate

        configuration, road, solver = self.configuration(), self.road_model(), self.solver_options()
        control = self.control_law()
        with self._named():
            return simulate(
                configuration,
                road,
                self.current,
                duration=self.duration,
                sample_rate=self.sample_rate,
                solver=solver,
                scenario=self.resolved(),
                throw=throw,
                control=control,
            )

    @contextlib.contextmanager
    def _named(self) -> Iterator[None]:
        """Name this scenario's file in an error raised while building from it."""
        try:
            yield
        except InputError as error:
            raise with_source(error, self.source) from None


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _resolve(file: str, base_dir: str, field: str = "road.file") -> Path:
    """``file`` relative to ``base_dir``; a symbolic link loop is an :class:`InputError`."""
    path = Path(file)
    try:
        return path if path.is_absolute() else (Path(base_dir) / path).resolve()
    except (RuntimeError, OSError) as error:  # Python < 3.13: RuntimeError on a link loop
        raise InputError(field, file, f"a path that leads to a file ({error})") from None


def build_damper(spec: DamperSpec, base_dir: str = ".") -> SpencerDamper:
    """The damper a ``[damper]`` table describes: a preset, a file or inline parameters.

    Parameters
    ----------
    spec : the validated table.
    base_dir : the folder a relative damper file is read from.

    Returns
    -------
    SpencerDamper
        With ``overrides`` applied, then ``force_scale``.
    """
    if spec.file is not None:
        from cargoride.damper.io import load_damper

        damper = load_damper(_resolve(spec.file, base_dir, "damper.file"))
    elif spec.parameters is not None:
        from cargoride.damper.io import damper_from_dict

        try:
            damper = damper_from_dict(spec.parameters, source="")
        except InputError as error:  # the scenario's file is named by the caller
            raise within(error, "damper.parameters") from None
    else:
        damper = damper_preset(spec.preset or DEFAULT_DAMPER)
    damper = damper.with_(**spec.overrides) if spec.overrides else damper
    try:
        return damper.force_scaled(spec.force_scale)
    except InputError as error:
        raise within(error, "damper") from None


def build_configuration(spec: VehicleSpec, damper: SpencerDamper) -> TruckConfiguration:
    """The truck a ``[vehicle]`` table describes: its preset with the layout and overrides.

    Parameters
    ----------
    spec : the validated table.
    damper : the damper at each of the four pallet corners.

    Returns
    -------
    TruckConfiguration
    """
    configure = vehicle_preset(spec.preset)
    from cargoride.presets.paper import LAYOUTS

    if spec.cargo is not None:
        cargo = tuple(CargoItem(**item.model_dump()) for item in spec.cargo)
    elif spec.layout is not None:
        if spec.layout not in LAYOUTS:
            raise UnknownNameError("vehicle.layout", spec.layout, LAYOUTS)
        cargo = LAYOUTS[spec.layout]
    else:
        cargo = ()
    base = configure("A", spec.geometry, damper)
    secondary_changes: dict[str, Any] = dict(spec.secondary)
    if "spring_stiffness" in secondary_changes:
        k = secondary_changes["spring_stiffness"]
        secondary_changes["spring_stiffness"] = tuple(k) if isinstance(k, list) else (k,) * 4
    truck = _override(Truck, base.truck, spec.truck, "vehicle.truck")
    pallet = _override(Pallet, base.pallet, spec.pallet, "vehicle.pallet")
    secondary = _override(
        SecondarySuspension, base.secondary, secondary_changes, "vehicle.secondary"
    )
    changes: dict[str, Any] = {
        "truck": truck,
        "pallet": pallet,
        "secondary": secondary,
        "cargo": cargo,
        "name": f"{spec.preset}-{spec.layout if spec.cargo is None else 'custom'}",
        "pallet_pitch_inertia": spec.pallet_pitch_inertia,
        "pallet_roll_inertia": spec.pallet_roll_inertia,
    }
    if spec.fixed_centre_of_mass is not None:
        changes["fixed_centre_of_mass"] = tuple(spec.fixed_centre_of_mass)
    return base.with_(**changes)


def _override(cls: type, base: Any, changes: dict[str, Any], where: str) -> Any:
    names = {f.name for f in dataclasses.fields(cls)} - {"dampers"}
    for key in changes:
        if key not in names:
            raise UnknownKeyError(where, key, names)
    return base.with_(**changes) if changes else base


def build_road(spec: Any, base_dir: str = ".") -> Road:
    """The road a ``[road]`` table describes.

    Parameters
    ----------
    spec : the validated table (one of the road specs).
    base_dir : the folder a relative profile file is read from.

    Returns
    -------
    Road
    """
    data = spec.model_dump(by_alias=False)
    kind = data.pop("type")
    if kind == "harmonic":
        return HarmonicRoad(**data)
    if kind == "bump":
        return BumpRoad(**data)
    if kind == "haversine":
        return HaversineBumpRoad(**data)
    if kind == "iso8608":
        if data["k"] is None and data["road_class"] is None:
            del data["k"]  # ISO8608Road's default roughness
        return ISO8608Road(**data)
    if kind == "measured":
        path = _resolve(data["file"], base_dir)
        expected = data["sha256"]
        if expected is not None and path.is_file() and file_sha256(path) != expected:
            raise InputError(
                "road.file", str(path), f"the file recorded with sha256 {expected} (it changed)"
            )
        return MeasuredRoad.from_csv(path, data["speed"])
    return FourPostRig(**data)


def scenario_from_dict(
    data: dict[str, Any], source: str = "<scenario>", base_dir: str = "."
) -> Scenario:
    """Validate a scenario given as a dict; errors name the source, the key and the value."""
    for internal in ("base_dir", "source"):
        if internal in data:
            raise UnknownNameError("scenario key", internal, _SCENARIO_KEYS([]), source)
    try:
        return Scenario.model_validate({**data, "base_dir": base_dir, "source": source})
    except ValidationError as error:
        raise _input_error(error, source) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a TOML scenario file.

    Parameters
    ----------
    path : the TOML scenario file; relative paths inside it are taken from its folder.

    Returns
    -------
    Scenario
        The validated scenario.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("scenario file", str(path), "an existing TOML file")
    data = read_toml(path, "scenario file")
    return scenario_from_dict(data, str(path), str(path.parent.resolve()))


ROAD_SPECS: dict[str, type[BaseModel]] = {
    "harmonic": HarmonicSpec,
    "bump": BumpSpec,
    "haversine": HaversineSpec,
    "iso8608": ISOSpec,
    "measured": MeasuredSpec,
    "four-post": FourPostSpec,
}


_SCENARIO_KEYS = model_keys(Scenario)
"""The keys of a scenario table at a pydantic error location (``("road", "bump")``)."""


def _input_error(error: ValidationError, source: str) -> InputError:
    """The scenario's error: an unknown road kind lists the kinds; elsewhere
    :func:`~cargoride.toml_files.schema_error`, with the road kind left out of the location
    (``road.height``, as the file has it, not pydantic's ``road.bump.height``)."""
    first = error.errors()[0]
    if first["type"] in ("union_tag_invalid", "union_tag_not_found"):
        value = first.get("input")
        tag = value.get("type") if isinstance(value, dict) else value
        return UnknownNameError("road.type", str(tag), ROAD_SPECS, source)
    return schema_error(error, source, "scenario", _SCENARIO_KEYS, shown=_road_location)


def _road_location(location: list[object]) -> list[object]:
    if len(location) > 1 and location[0] == "road" and location[1] in ROAD_SPECS:
        return ["road", *location[2:]]
    return location


def without_none(value: Any) -> Any:
    """``value`` with every None entry of its tables dropped (TOML has no null).

    >>> without_none({"a": None, "b": [{"c": None, "d": 1}]})
    {'b': [{'d': 1}]}
    """
    if isinstance(value, dict):
        return {k: without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [without_none(v) for v in value]
    return value


def scenario_toml(data: Mapping[str, Any], base_dir: str) -> str:
    """The scenario dict as TOML text that :func:`cargoride.scenario.load_scenario` reads back;
    a damper or road file is given by its absolute path, so the file loads from anywhere."""
    data = copy.deepcopy(dict(data))
    for table in ("damper", "road"):
        file = data.get(table, {}).get("file")
        if file is not None and not Path(file).is_absolute():
            data[table]["file"] = str((Path(base_dir) / file).resolve())
    return tomli_w.dumps(without_none(data))
