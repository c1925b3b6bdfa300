"""Results of one simulation: an xarray Dataset with labels and units, saved as netCDF.

Variables (all over ``time`` [s]):

- every generalised coordinate of MODEL.md §1 (``z_fl`` .. ``phi_p``), its rate (``*_rate``)
  and its acceleration (``*_acc``);
- over ``damper`` (fl, fr, rl, rr): ``damper_force`` [N] (tension positive), ``damper_stroke``
  [m] (extension from the static position), ``damper_velocity`` [m/s], ``damper_current`` [A];
- over ``item`` (cargo items): ``item_displacement`` [m] and ``item_acceleration`` [m/s^2],
  vertical, at each item's plan position on the pallet;
- over ``wheel``: ``road_height`` [m] and ``road_rate`` [m/s];
- ``tyre_force`` [N] over ``wheel``: total compressive tyre force (static plus dynamic).

Attributes: the resolved scenario (JSON), the cargoride version, the solver's statistics,
status and message, and warnings (damper stroke exceeded, tyre lift-off).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cargoride.errors import InputError
from cargoride.files import atomic_output
from cargoride.vehicle.assembly import COORDINATE_UNITS, COORDINATES

CORNERS = ["fl", "fr", "rl", "rr"]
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
    """One simulation's result. ``data`` is the Dataset described in the module docstring."""

    data: xr.Dataset

    @property
    def ok(self) -> bool:
        return self.data.attrs.get("status", "success") == "success"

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

    def metrics(self) -> dict[str, float]:
        """Peak and RMS of pallet heave, pitch and roll and of the item accelerations."""
        from cargoride.metrics import summary

        return summary(self.data)


def build_dataset(
    time: np.ndarray,
    states: np.ndarray,
    acceleration: np.ndarray,
    damper_force: np.ndarray,
    damper_stroke: np.ndarray,
    damper_velocity: np.ndarray,
    road_height: np.ndarray,
    road_rate: np.ndarray,
    item_rows: np.ndarray,
    item_names: list[str],
    static_tyre_load: np.ndarray,
    attrs: Mapping[str, Any],
) -> xr.Dataset:
    """Assemble the result Dataset from the integrator's arrays."""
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
    data["damper_current"] = (
        ("time", "damper"),
        states[:, 28:32],
        {"units": "A", "long_name": "coil current"},
    )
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
    tyre_stiffness = float(attrs.get("tyre_stiffness", 0.0))
    tyre_force = static_tyre_load - tyre_stiffness * (states[:, :4] - road_height)
    data["tyre_force"] = (
        ("time", "wheel"),
        tyre_force,
        {"units": "N", "long_name": "tyre force, compression positive"},
    )
    rows = item_rows.reshape(-1, 10)
    data["item_displacement"] = (
        ("time", "item"),
        states[:, :10] @ rows.T,
        {"units": "m", "long_name": "vertical displacement at item"},
    )
    data["item_acceleration"] = (
        ("time", "item"),
        acceleration @ rows.T,
        {"units": "m/s^2", "long_name": "vertical acceleration at item"},
    )
    coords = {
        "time": ("time", time, {"units": "s", "long_name": "time"}),
        "damper": ("damper", CORNERS),
        "wheel": ("wheel", CORNERS),
        "item": ("item", list(item_names)),
    }
    return xr.Dataset(data, coords=coords, attrs={k: v for k, v in attrs.items()})


def save_dataset(data: xr.Dataset, path: str | Path) -> Path:
    """Write ``data`` to netCDF (h5netcdf) via a temporary file and an atomic rename.

    The file's image is made in memory (as large as the Dataset) and written with plain file
    I/O, so that a full disk is one :class:`~cargoride.errors.OutputError` naming ``path`` with
    any previous file kept: h5py writing to a full disk raises in its destructors, one traceback
    per object, and then crashes the interpreter.
    """
    path = Path(path)
    image = data.to_netcdf(engine="h5netcdf")
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        handle.write(image)
    return path


def load_result(path: str | Path) -> Result:
    """Read a result written by :meth:`Result.save`."""
    path = Path(path)
    if not path.is_file():
        raise InputError("result file", str(path), "an existing netCDF file written by cargoride")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return Result(ds.load())
