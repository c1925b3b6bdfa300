"""Results of one simulation: an xarray Dataset with labels and units, saved as netCDF; the
metrics and the per-item cargo table as CSV (:func:`write_summary`, :func:`write_cargo_table`,
the files of ``cargoride run`` and the dashboard's export).

Variables (all over ``time`` [s]):

- every generalised coordinate (docs/model.md: ``z_fl`` .. ``phi_p``), its rate (``*_rate``)
  and its acceleration (``*_acc``);
- over ``damper`` (fl, fr, rl, rr): ``damper_force`` [N] (tension positive), ``damper_stroke``
  [m] (extension from the static position), ``damper_velocity`` [m/s], ``damper_current``
  (the dampers' input: [A] for current-driven dampers, [V] for voltage-driven ones, after the
  coil's lag ``eta`` and the command's slew limit) and ``damper_command`` (the command of the
  damper's control law at the last controller sample before each output time, before the slew
  limit; the constant command without a law);
- ``coil_power`` [W] over (``time``, ``damper``), ``I^2 R`` of the actual current with each
  damper's ``coil_resistance`` [ohm] (in its attributes, a JSON list; NaN power when not
  known or for a voltage-driven damper);
- over ``cargo_item`` (cargo items): ``item_displacement`` [m] and ``item_acceleration``
  [m/s^2], vertical, at each item's plan position on the pallet;
- ``acc`` over (``cargo_item``, ``axis``, ``time``): each item's acceleration at its box centre
  along x (longitudinal), y (lateral) and z (vertical), ISO 8855 axes, small-angle rigid-body
  kinematics of the pallet (:mod:`cargoride.cargo.kinematics`, inertial, no tilt) [m/s^2];
  its z row is ``item_acceleration``;
- over ``wheel``: ``road_height`` [m] and ``road_rate`` [m/s];
- ``tyre_force`` [N] over ``wheel``: total compressive tyre force (static plus dynamic);
- ``status``: how the run ended (:class:`cargoride.solver.status.Status`, CF flags).

Every variable and coordinate has CF ``units`` and ``long_name`` attributes (``time`` its
``standard_name``). Attributes: the resolved scenario (JSON), the cargoride version, the
solver's statistics and message, and warnings (damper stroke exceeded, tyre lift-off).
The CF file attributes (``Conventions``, ``title``, ``history``, ``source``) are in the
Dataset; :func:`save_dataset` compresses every variable (zlib level 4, shuffle).
"""

from __future__ import annotations

import contextlib
import csv
import json
import sys
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from cargoride.cargo.kinematics import item_positions, point_acceleration
from cargoride.errors import InputError
from cargoride.files import atomic_output
from cargoride.metrics import CARGO_ITEM, DIMENSION_ATTRS, ITEM_AXES, ITEM_AXIS, flatten
from cargoride.solver.batch_loops import Histories
from cargoride.solver.kernel import N_RECORD, N_STATE
from cargoride.solver.status import Status
from cargoride.vehicle.assembly import COORDINATE_UNITS, COORDINATES, PALLET, VehicleModel
from cargoride.vehicle.parameters import CORNERS
from cargoride.version import __version__

if TYPE_CHECKING:
    from cargoride.item_metrics import CargoOptions, ItemSpectra

RATE_UNITS = {"m": "m/s", "rad": "rad/s"}
ACC_UNITS = {"m": "m/s^2", "rad": "rad/s^2"}
LONG_NAMES = {
    "z_fl": "front-left wheel heave",
    "z_fr": "front-right wheel heave",
    "z_rl": "rear-left wheel heave",
    "z_rr": "rear-right wheel heave",
    "z_c": "chassis heave",
    "theta_c": "chassis pitch",
    "phi_c": "chassis roll",
    "z_p": "pallet heave",
    "theta_p": "pallet pitch",
    "phi_p": "pallet roll",
}


@dataclass
class Result:
    """One simulation's result. ``data`` is the Dataset described in the module docstring.

    The items' spectra are kept once computed (:class:`cargoride.item_metrics.ItemSpectra`):
    :meth:`psd`, :meth:`grms`, :meth:`srs`, :meth:`cargo_metrics` and the ``grms_*`` of
    :meth:`metrics` compute each PSD (per segment, window, overlap) and SRS (per frequency
    grid and Q) once. Replacing ``data``, or its ``acc`` or ``time``, drops them; after writing
    into those arrays in place, make a new ``Result(data)``.
    """

    data: xr.Dataset
    _spectra: ItemSpectra | None = field(default=None, init=False, repr=False, compare=False)

    def spectra(self) -> ItemSpectra:
        """The items' spectra computed so far, those of the current ``data``."""
        from cargoride.item_metrics import ItemSpectra

        if self._spectra is None or not self._spectra.fits(self.data):
            self._spectra = ItemSpectra(self.data)
        return self._spectra

    @property
    def status(self) -> Status:
        """How the run ended."""
        return Status(int(self.data["status"]))

    @property
    def ok(self) -> bool:
        """Did the run reach its end time?"""
        return self.status.ok

    @property
    def message(self) -> str:
        return str(self.data.attrs.get("message", ""))

    @property
    def warnings(self) -> list[str]:
        return list(json.loads(self.data.attrs.get("warnings", "[]")))

    @property
    def scenario(self) -> dict:
        return dict(json.loads(self.data.attrs.get("scenario", "{}")))

    def to_xarray(self) -> xr.Dataset:
        return self.data

    def save(self, path: str | Path) -> Path:
        """Write the Dataset to netCDF atomically (temporary file, then rename)."""
        return save_dataset(self.data, path)

    def metrics(self) -> xr.Dataset:
        """Every metric of :data:`cargoride.metrics.RUN_METRICS` (peak and RMS of pallet heave,
        pitch and roll, of the accelerations at the cargo items, damper strokes and forces,
        ...), with their units."""
        from cargoride.cargo.spectra import DEFAULT_BAND, grms
        from cargoride.item_metrics import CargoOptions
        from cargoride.metrics import summary

        item_grms = None  # the registry's grms_x..z: the default PSD's (grms_of's)
        if "acc" in self.data and self.data.sizes["time"] >= 2:
            psd = self.spectra().psd(CargoOptions(segment_duration=2.0))
            item_grms = np.asarray(grms(psd, DEFAULT_BAND))
        return summary(self.data, item_grms=item_grms)

    def psd(self, options: CargoOptions | None = None) -> xr.Dataset:
        """Each item's acceleration PSD per axis [g^2/Hz] (:mod:`cargoride.item_metrics`)."""
        from cargoride.item_metrics import item_psd

        return item_psd(self.data, options, self.spectra())

    def grms(self, band: tuple[float, float] = (1.0, 200.0)) -> xr.DataArray:
        """Each item's Grms per axis over ``band`` [Hz] (:mod:`cargoride.item_metrics`)."""
        from cargoride.item_metrics import CargoOptions, item_grms

        return item_grms(self.data, CargoOptions(band=band), self.spectra())

    def srs(self, frequency: np.ndarray | None = None, q: float = 10.0) -> xr.Dataset:
        """Each item's shock response spectra per axis [g], Q = ``q``
        (:mod:`cargoride.item_metrics`)."""
        from cargoride.item_metrics import item_srs

        return item_srs(self.data, frequency, q, self.spectra())

    def fds(
        self, frequency: np.ndarray | None = None, b: float = 8.0, q: float = 10.0
    ) -> xr.Dataset:
        """Each item's fatigue damage and extreme response spectra per axis, S-N exponent ``b``
        (:mod:`cargoride.item_metrics`)."""
        from cargoride.item_metrics import item_fds

        return item_fds(self.data, frequency, b, q)

    def cargo_metrics(self, options: CargoOptions | None = None) -> xr.Dataset:
        """Per item and axis: peak g, Grms, SRS peak, fragility verdict and margin, worst
        profile margin (:func:`cargoride.item_metrics.cargo_metrics`)."""
        from cargoride.item_metrics import cargo_metrics

        return cargo_metrics(self.data, options, self.spectra())


def build_dataset(
    time: np.ndarray,
    histories: Histories,
    model: VehicleModel,
    attrs: Mapping[str, Any],
    names: Collection[str] | None = None,
) -> xr.Dataset:
    """Assemble the result Dataset of ``model`` from the integrator's arrays over ``time`` [s].

    ``histories`` holds the states and the outputs of
    :func:`cargoride.solver.kernel.outputs` over ``time``. ``names``: only these variables
    (every one if None); xarray's constructor costs about a millisecond per ten variables,
    more than the arrays.
    """
    states, acceleration, damper_force, damper_stroke, damper_velocity = histories[:5]
    road_height, road_rate = histories[5:]
    data: dict[str, tuple] = {}
    for i, (name, unit) in enumerate(zip(COORDINATES, COORDINATE_UNITS, strict=True)):
        long = LONG_NAMES[name]
        data[name] = ("time", states[:, i], {"units": unit, "long_name": long})
        data[f"{name}_rate"] = (
            "time",
            states[:, 10 + i],
            {"units": RATE_UNITS[unit], "long_name": f"{long} rate"},
        )
        data[f"{name}_acc"] = (
            "time",
            acceleration[:, i],
            {"units": ACC_UNITS[unit], "long_name": f"{long} acceleration"},
        )
    data["damper_force"] = (
        ("time", "damper"),
        damper_force,
        {"units": "N", "long_name": "damper force (tension positive)"},
    )
    data["damper_stroke"] = (
        ("time", "damper"),
        damper_stroke,
        {"units": "m", "long_name": "damper extension from static"},
    )
    data["damper_velocity"] = (
        ("time", "damper"),
        damper_velocity,
        {"units": "m/s", "long_name": "damper extension rate"},
    )
    units = sorted({damper.input_unit for damper in model.dampers})
    data["damper_current"] = (
        ("time", "damper"),
        states[:, 28:32],
        {
            "units": units[0] if len(units) == 1 else " or ".join(units),
            "long_name": "coil current" if units == ["A"] else "damper input (current or voltage)",
            "description": "the input after the command's slew limit and the coil's lag (eta)",
        },
    )
    data["damper_command"] = (
        ("time", "damper"),
        states[:, N_STATE:N_RECORD],
        {
            "units": data["damper_current"][2]["units"],
            "long_name": "commanded damper input (the control law's, held)",
        },
    )
    resistance = np.array(
        [np.nan if d.coil_resistance is None else d.coil_resistance for d in model.dampers]
    )
    data["coil_power"] = (
        ("time", "damper"),
        states[:, 28:32] ** 2 * resistance,
        {"units": "W", "long_name": "coil power I^2 R",
         "description": "I^2 R of the actual current (damper_current) and each damper's "
         "coil_resistance [ohm]; NaN without one (not known, or a voltage-driven damper)",
         "coil_resistance": json.dumps([None if r != r else float(r) for r in resistance])},
    )  # fmt: skip
    data["damper_z"] = (
        ("time", "damper"),
        states[:, 24:28],
        {"units": "m", "long_name": "Bouc-Wen variable z"},
    )
    data["road_height"] = (
        ("time", "wheel"),
        road_height,
        {"units": "m", "long_name": "road height under the tyre"},
    )
    data["road_rate"] = (
        ("time", "wheel"),
        road_rate,
        {"units": "m/s", "long_name": "road height rate"},
    )
    tyre_stiffness = model.config.truck.tyre_stiffness
    tyre_force = model.static_tyre_load() - tyre_stiffness * (states[:, :4] - road_height)
    data["tyre_force"] = (
        ("time", "wheel"),
        tyre_force,
        {"units": "N", "long_name": "tyre force, compression positive"},
    )
    rows = model.item_rows().reshape(-1, 10)
    data["item_displacement"] = (
        ("time", CARGO_ITEM),
        states[:, :10] @ rows.T,
        {"units": "m", "long_name": "vertical displacement at item"},
    )
    data["item_acceleration"] = (
        ("time", CARGO_ITEM),
        acceleration @ rows.T,
        {"units": "m/s^2", "long_name": "vertical acceleration at item"},
    )
    data["acc"] = (
        (CARGO_ITEM, ITEM_AXIS, "time"),
        item_axes_acceleration(model, acceleration, data["item_acceleration"][1]),
        {"units": "m/s^2", "long_name": "acceleration at the item's centre (x, y, z)"},
    )
    coords = {
        "time": ("time", time, TIME_ATTRS),
        **corner_coords(),
        CARGO_ITEM: (CARGO_ITEM, list(model.items), CARGO_ITEM_ATTRS),
        ITEM_AXIS: (ITEM_AXIS, list(ITEM_AXES), DIMENSION_ATTRS[ITEM_AXIS]),
    }
    if names is not None:
        data = {name: value for name, value in data.items() if name in names}
    return xr.Dataset(data, coords=coords, attrs={k: v for k, v in attrs.items()})


def item_axes_acceleration(
    model: VehicleModel, acceleration: np.ndarray, vertical: np.ndarray
) -> np.ndarray:
    """Each item's acceleration along x, y, z at its box centre (docs/cargo_metrics.md).

    Parameters
    ----------
    model : the assembled model (item positions and box heights).
    acceleration : (n_time, 10) generalised accelerations. [m/s^2, rad/s^2]
    vertical : (n_time, n_items) the vertical acceleration at the items' plan positions, the
        model's own rows (``item_acceleration``), used as the z axis. [m/s^2]

    Returns
    -------
    (n_items, 3, n_time): x = h theta_p'', y = -h phi_p'', z = ``vertical``. [m/s^2]
    """
    positions = item_positions(model)
    out = point_acceleration(positions, *acceleration[:, PALLET : PALLET + 3].T)
    out[:, 2, :] = vertical.T
    return out


def corner_coords() -> dict[str, tuple[str, list[str], dict[str, str]]]:
    """The ``damper`` and ``wheel`` coordinates (corner order), with their CF attributes."""
    return {dim: (dim, list(CORNERS), DIMENSION_ATTRS[dim]) for dim in ("damper", "wheel")}


TIME_ATTRS = {"units": "s", "long_name": "time", "standard_name": "time"}
CARGO_ITEM_ATTRS = DIMENSION_ATTRS[CARGO_ITEM]
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}
"""netCDF encoding of every numeric variable :func:`save_dataset` writes (lossless)."""


def file_attrs(title: str) -> dict[str, str]:
    """The CF file attributes of a Dataset cargoride writes (CF 1.10 §2.6.2). ``history``
    names no time, so that a study resumed after an interruption writes the same file."""
    return {
        "Conventions": "CF-1.10",
        "title": title,
        "source": f"cargoride {__version__}",
        "history": f"created by cargoride {__version__}",
    }


def _local_write_lock() -> contextlib.AbstractContextManager[object]:
    """While a Dask distributed ``Client`` exists (a study or design search on Dask), xarray
    takes a cluster-wide lock named after the write's target, which fails for the in-memory
    image :func:`save_dataset` makes; the image is written here by one thread, so Dask's
    synchronous scheduler (and with it a local lock) is the right one."""
    if "distributed" not in sys.modules:
        return contextlib.nullcontext()
    import dask

    return dask.config.set(scheduler="synchronous")  # type: ignore[no-any-return]


def save_dataset(data: xr.Dataset, path: str | Path) -> Path:
    """Write ``data`` to netCDF (h5netcdf) via a temporary file and an atomic rename, every
    numeric variable compressed (:data:`COMPRESSION`), with the CF file attributes of
    :func:`file_attrs` where ``data`` has none of its own (title: the file name).

    The file's image is made in memory (as large as the compressed file) and written with plain
    file I/O, so that a full disk is one :class:`~cargoride.errors.OutputError` naming ``path``
    with any previous file kept: h5py writing to a full disk raises in its destructors, one
    traceback per object, and then crashes the interpreter."""
    path = Path(path)
    encoding = {
        name: dict(COMPRESSION)
        for name, variable in data.variables.items()
        if variable.dtype.kind in "fiub" and variable.ndim > 0
    }
    attrs = file_attrs(path.stem) | data.attrs
    with _local_write_lock():
        image = data.assign_attrs(attrs).to_netcdf(engine="h5netcdf", encoding=encoding)
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        handle.write(image)
    return path


def write_summary(path: Path, metrics: xr.Dataset) -> None:
    """The metrics as CSV rows ``metric, value, unit`` (flat names: ``peak_acc_m5``), written
    atomically."""
    with atomic_output(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["metric", "value", "unit"])
        for name, value in flatten(metrics).data_vars.items():
            writer.writerow([name, f"{float(value):.6g}", value.attrs["units"]])


CARGO_COLUMNS = (
    ("peak_g", "peak", "g", "{:.4g}"),
    ("grms", "Grms", "g", "{:.4g}"),
    ("srs_peak", "SRS peak", "g", "{:.4g}"),
    ("product_peak_g", "product peak", "g", "{:.4g}"),
    ("fragility_verdict", "fragility", "", "{}"),
    ("fragility_margin", "fragility margin", "g", "{:+.4g}"),
    ("profile_margin", "worst profile margin", "dB", "{:+.3g}"),
)
"""The per-item cargo table: variable of :func:`cargoride.item_metrics.cargo_metrics`, heading,
unit and printed format. The product peak appears when an item has a cushion; the fragility
and profile columns always ("-": no fragility given, no profile chosen or the profile does not
cover the axis)."""
ALWAYS_SHOWN = ("peak_g", "grms", "srs_peak", "fragility_verdict", "profile_margin")


def cargo_rows(
    cargo: xr.Dataset, printed: bool
) -> tuple[list[tuple[str, str, str]], list[list[str]]]:
    """(variable, heading, unit) of each column and the rows, one per item and axis: printed
    (formatted, "-" where missing) or for CSV (full precision, empty where missing)."""
    columns = [c for c in CARGO_COLUMNS if c[0] in cargo or c[0] in ALWAYS_SHOWN]
    rows = []
    for item in cargo["cargo_item"].values:
        for axis in cargo["axis"].values:
            row = [str(item), str(axis)]
            for name, _, _, fmt in columns:
                value = cargo[name].sel(cargo_item=item, axis=axis).item() if name in cargo else ""
                missing = value == "" or (isinstance(value, float) and value != value)
                if missing:
                    row.append("-" if printed else "")
                else:
                    row.append(
                        fmt.format(value) if printed or isinstance(value, str) else f"{value:.6g}"
                    )
            rows.append(row)
    return [(n, h, u) for n, h, u, _ in columns], rows


def write_cargo_table(path: Path, cargo: xr.Dataset) -> None:
    """The per-item cargo table as CSV (``item, axis, peak_g [g], ...``), written atomically."""
    heads, rows = cargo_rows(cargo, printed=False)
    with atomic_output(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["item", "axis", *(f"{n} [{u}]" if u else n for n, _, u in heads)])
        writer.writerows(rows)


def load_result(path: str | Path) -> Result:
    """Read a result written by :meth:`Result.save`.

    Parameters
    ----------
    path : the netCDF file.

    Returns
    -------
    Result
        The result, loaded into memory (the file is closed).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("result file", str(path), "an existing netCDF file written by cargoride")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return Result(ds.load())
