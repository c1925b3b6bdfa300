"""Meaning and unit of the file keys that no numpydoc ``Parameters`` entry documents.

Keys are dotted paths as :mod:`file_reference` names them: ``road(bump).height`` is ``height``
of a ``[road]`` table with ``type = "bump"``. A note's fields replace what the code gives
(``units`` also where the code's unit is not at the end of its sentence). The test
``tests/test_docs_reference.py`` fails on a note whose key the schema does not have.
"""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class Note:
    """What the reference says about one key where the code does not say it."""

    description: str = ""
    units: str = ""
    allowed: str = ""
    type: str = ""
    default: str = ""


_SPEED = Note("Forward speed of the truck.", "m/s", "0 .. 100")
_NAMES = "-"

KEY_NOTES: dict[str, Note] = {
    # scenario, top level
    "name": Note("A label, stored with the result.", _NAMES),
    "duration": Note("Simulated time.", "s", "> 0; duration x sample_rate <= 1e7"),
    "sample_rate": Note("Output rate of the time histories.", "Hz", "> 0"),
    "current": Note(
        "Constant coil current of all four dampers, or four values in corner order fl, fr, rl, rr.",
        "A",
        "0 .. the damper's max_input",
    ),
    # [vehicle]
    "vehicle.preset": Note("The vehicle preset the overrides apply to.", _NAMES),
    "vehicle.layout": Note(
        "A named cargo layout of the preset; ignored when `cargo` is given.", _NAMES
    ),
    "vehicle.cargo": Note("Cargo items on the pallet, replacing the layout.", _NAMES),
    "vehicle.geometry": Note(units=_NAMES),
    "vehicle.truck": Note("Overrides of the truck's parameters (keys below).", _NAMES),
    "vehicle.pallet": Note("Overrides of the pallet frame's parameters (keys below).", _NAMES),
    "vehicle.secondary": Note(
        "Overrides of the secondary suspension (keys below); `spring_stiffness` may be one "
        "number for all corners.",
        _NAMES,
    ),
    "vehicle.cargo.name": Note(units=_NAMES),
    "vehicle.cargo.mass": Note("Mass of the item.", "kg", "> 0"),
    "vehicle.cargo.x": Note(allowed="the box inside the pallet"),
    "vehicle.cargo.y": Note(allowed="the box inside the pallet"),
    "vehicle.pallet.mass": Note(allowed="0 .. 1e6"),
    # [damper]
    "damper.preset": Note("A damper preset (`cargoride presets` lists them).", _NAMES),
    "damper.file": Note(
        "A damper TOML file (see Damper files), relative to the scenario file.", _NAMES
    ),
    "damper.parameters": Note("The damper file's keys inline, as a table.", _NAMES),
    "damper.overrides": Note(
        "Scalar damper fields to change, e.g. `{ stroke = 0.2 }`.", "SI (as the field)"
    ),
    # [road], per type
    "road(harmonic).type": Note("A sinusoidal road on both tracks (paper eq. 27).", _NAMES),
    "road(harmonic).height": Note("Amplitude of the sine.", "m", "(0, 1]"),
    "road(harmonic).wavelength": Note("Wavelength of the sine.", "m", "> 0"),
    "road(harmonic).speed": _SPEED,
    "road(bump).type": Note("A half-sine speed bump on both tracks (paper eq. 28).", _NAMES),
    "road(bump).height": Note("Height of the bump.", "m", "(0, 1]"),
    "road(bump).length": Note("Length of the bump along the road.", "m", "> 0"),
    "road(bump).speed": _SPEED,
    "road(bump).distance": Note(
        "Distance the front axle travels from t = 0 to the bump's leading edge.", "m", ">= 0"
    ),
    "road(haversine).type": Note(
        "A haversine bump `H/2 (1 - cos(2 pi (s - s_b) / L))` on both tracks (the quarter-car "
        "benchmarks' discrete obstacle).",
        _NAMES,
    ),
    "road(haversine).height": Note("Height of the bump.", "m", "(0, 1]"),
    "road(haversine).length": Note("Length of the bump along the road.", "m", "> 0"),
    "road(haversine).speed": _SPEED,
    "road(haversine).distance": Note(
        "Distance the front axle travels from t = 0 to the bump's leading edge.", "m", ">= 0"
    ),
    "road(iso8608).type": Note("A random road of ISO 8608 (paper eq. 29).", _NAMES),
    "road(iso8608).speed": _SPEED,
    "road(iso8608).k": Note(
        "Roughness index: displacement PSD Gd(n0) = 2^(2k-1) 1e-6 m^3 at n0 = 0.1 cycles/m "
        "(3 .. 9 are the class limits A/B .. G/H). Give `k` or `class`, not both; with neither, "
        "k = 7.",
        "-",
        "0 .. 12",
    ),
    "road(iso8608).class": Note(
        "ISO 8608 road class; Gd(n0) is the class's geometric mean (A 16e-6 .. H 262144e-6 m^3).",
        _NAMES,
        "A .. H",
    ),
    "road(iso8608).seed": Note("Seed of the random phases: one seed, one road.", "-"),
    "road(iso8608).spacing": Note("Spacing of the generated profile's grid.", "m", "> 0"),
    "road(iso8608).fade_in": Note(
        "Length over which the profile rises from level with a half cosine.", "m", ">= 0"
    ),
    "road(iso8608).coherence": Note(
        "Left and right tracks independent realisations, or the same profile.", _NAMES
    ),
    "road(iso8608).band": Note(
        "Spatial-frequency band of the harmonics (ISO 8608: 0.011 .. 2.83).", "cycles/m"
    ),
    "road(measured).type": Note("A measured profile from a CSV file (layout below).", _NAMES),
    "road(measured).file": Note(
        "The profile CSV, relative to the scenario file.", _NAMES, "an existing file"
    ),
    "road(measured).speed": _SPEED,
    "road(measured).sha256": Note(
        "SHA-256 of the file, recorded with every result; a file that no longer matches is "
        "refused.",
        _NAMES,
    ),
    "road(four-post).type": Note(
        "A four-post rig: the same sine under all four tyres, no delay.", _NAMES
    ),
    "road(four-post).amplitude": Note("Displacement amplitude of the posts.", "m", "> 0"),
    "road(four-post).frequency": Note("Frequency of the posts.", "Hz", "> 0"),
    # [solver]
    "solver.method": Note(units=_NAMES),
    "solver.rtol": Note(units="-", allowed="> 0"),
    "solver.atol_scale": Note(units="-", allowed="> 0"),
    "solver.max_step": Note(units="s", allowed="> 0"),
    "solver.first_step": Note(allowed="> 0"),
    "solver.fixed_step": Note(units="-"),
    "solver.divergence_limit": Note(allowed="> 0"),
    "solver.max_steps": Note(units="steps"),
    "solver.rhs": Note(units=_NAMES),
    # sweep files
    "sweep:name": Note("The study's name (its Dataset attribute and file name).", _NAMES),
    "sweep:description": Note("One line for the report.", _NAMES),
    "sweep:scenario": Note(
        "A base scenario file, relative to the sweep file; default: every scenario default.",
        _NAMES,
    ),
    "sweep:base": Note(
        "Changes to the base scenario, as scenario keys (e.g. `duration = 8.0`).", _NAMES
    ),
    "sweep:history": Note(
        "Channels whose time histories every case keeps.",
        _NAMES,
        "`z_p`, `theta_p`, `phi_p`, `z_c`, `theta_c`, `phi_c`",
    ),
    "sweep:axis.name": Note("The dimension's name in the result Dataset.", _NAMES),
    "sweep:axis.field": Note(
        "The dotted scenario key the axis sets (e.g. `road.seed`); not with `choices`.", _NAMES
    ),
    "sweep:axis.values": Note("The values, listed.", "as the field"),
    "sweep:axis.labels": Note("A label for each value (the coordinate shown).", _NAMES),
    "sweep:axis.range": Note("Integers `range(start, stop, step)`.", "as the field"),
    "sweep:axis.linspace": Note("`num` values evenly spaced from start to stop.", "as the field"),
    "sweep:axis.logspace": Note(
        "`num` values evenly spaced in log from start to stop (both > 0).", "as the field"
    ),
    "sweep:axis.choices": Note(
        "Named patches of the scenario: `{ label = { scenario keys } }`.", _NAMES
    ),
    "sweep:axis.units": Note("Unit of the axis's values (the coordinate's attribute).", _NAMES),
    "sweep:axis.long_name": Note("Long name of the axis (the coordinate's attribute).", _NAMES),
    "sweep:axis.monte_carlo": Note(
        "The axis draws samples (e.g. road seeds): the report averages over it.", "-"
    ),
    "sweep:axis.range.start": Note("First integer.", "as the field"),
    "sweep:axis.range.stop": Note("End (excluded).", "as the field"),
    "sweep:axis.range.step": Note("Increment.", "as the field", "!= 0"),
    "sweep:axis.linspace.start": Note("First value.", "as the field"),
    "sweep:axis.linspace.stop": Note("Last value.", "as the field"),
    "sweep:axis.linspace.num": Note("Number of values.", "-"),
    # damper files
    "damper:format": Note(
        "Marks the file as a damper file.",
        _NAMES,
        '`"cargoride-damper"`',
        "string",
        '"cargoride-damper"',
    ),  # fmt: skip
    "damper:version": Note("Version of the file layout.", "-", "`1`", "integer", "1"),
    "damper:kind": Note(units=_NAMES),
    "damper:input_name": Note(units=_NAMES),
    "damper:provenance": Note(units=_NAMES),
    "damper:max_input": Note(units="A (or V)"),
    "damper:law.kind": Note(
        "Law family: `polynomial` sum c_k I^k, or `exponential` c0 + c1 (1 - exp(-c2 I)).",
        _NAMES,
        "`polynomial`, `exponential`",
        "string",
        '"polynomial"',
    ),
    "damper:law.coefficients": Note(
        "The law's coefficients, lowest order first (three for `exponential`).",
        "SI, per A^k",
        "finite over 0 .. max_input",
        "list of number",
        "required",
    ),
}
