"""``cargoride damper``: design model, virtual test rig, identification and loop plots.

A thin layer over :mod:`cargoride.damper` that computes nothing itself; errors and exit codes
as every command (:mod:`cargoride.cli.common`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from cargoride.cli.common import command, console, err_console
from cargoride.errors import InputError
from cargoride.presets.registry import DAMPER_PRESETS, DEFAULT_DAMPER

if TYPE_CHECKING:
    from cargoride.damper.spencer import SpencerDamper

damper_app = typer.Typer(
    help="MR damper: design model, virtual test rig, parameter fitting, loop plots.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
PRESETS = tuple(DAMPER_PRESETS)


def _numbers(option: str, text: str) -> list[float]:
    try:
        values = [float(part) for part in text.replace(";", ",").split(",") if part.strip()]
    except ValueError:
        raise InputError(option, text, "comma-separated numbers, e.g. 0,0.5,1") from None
    if not values:
        raise InputError(option, text, "at least one number")
    return values


def _pairs(option: str, entries: list[str] | None) -> dict[str, str]:
    out = {}
    for entry in entries or []:
        key, sep, value = entry.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(option, entry, "CHANNEL=NAME, e.g. force=Load")
        out[key.strip()] = value.strip()
    return out


def _read(records: list[Path], column: list[str] | None, unit: list[str] | None) -> list[Any]:
    from cargoride.damper.record_files import read_records

    options: dict[str, object] = {}
    if column:
        options["columns"] = _pairs("--column", column)
    if unit:
        options["units"] = _pairs("--unit", unit)
    return read_records(records, **options)


Columns = Annotated[
    list[str] | None,
    typer.Option("--column", help="Channel=column name in the files, e.g. force=Load (repeat)."),
]
Units = Annotated[
    list[str] | None, typer.Option("--unit", help="Channel=unit, e.g. force=kN (repeat).")
]


def _damper(file: Path | None, preset: str | None) -> SpencerDamper:
    from cargoride.damper.io import load_damper

    if file is not None:
        return load_damper(file)
    from cargoride.presets.registry import damper_preset

    return damper_preset(str(preset), "--preset")


def _design_model() -> Callable[..., Any]:
    from cargoride.damper.design import damper_force
    from cargoride.presets.paper_damper import paper_geometry

    geometry = paper_geometry()

    def design_model(time: Any, displacement: Any, velocity: Any, current: float) -> Any:
        """Design model of the paper's damper, seed paper eqs. (1)-(13)."""
        return damper_force(velocity, current, geometry)

    return design_model


def _check_new(path: Path, overwrite: bool, option: str) -> None:
    if path.exists() and not overwrite:
        raise InputError(option, str(path), "a new file; pass --overwrite to replace it")


def _save_figure(figure: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        figure.savefig(path, dpi=120)
    except ValueError as exc:
        raise InputError("figure file", str(path), f"a .png, .pdf or .svg name ({exc})") from None


DamperFile = Annotated[
    Path | None, typer.Option("--damper", "-d", help="Damper TOML file (default: --preset).")
]
Preset = Annotated[
    str,
    typer.Option(
        "--preset",
        help=f"Damper preset: {', '.join(PRESETS)} ({DEFAULT_DAMPER}, the default, is the "
        "damper every vehicle preset and scenario uses unless it names another).",
    ),
]
Overwrite = Annotated[bool, typer.Option("--overwrite", help="Replace existing output.")]


@command(damper_app, "design")
def design(
    frequency: Annotated[float, typer.Option(help="Test frequency [Hz].")] = 1.0,
    amplitude_mm: Annotated[float, typer.Option(help="Displacement amplitude [mm].")] = 15.0,
    currents: Annotated[str, typer.Option(help="Coil currents [A], comma-separated.")] = (
        "0,0.5,1,1.5,2"
    ),
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Save the loops figure (.png/.pdf).")
    ] = None,
    overwrite: Overwrite = False,
) -> None:
    """Design model of the paper's damper (eqs. 1-13): peak forces and the Fig. 2 loops."""
    from cargoride.damper.sizing import design_test, peak_forces
    from cargoride.presets.paper_damper import paper_geometry

    levels = _numbers("--currents", currents)
    geometry = paper_geometry()
    peaks = peak_forces(geometry, levels, frequency=frequency, amplitude=amplitude_mm * 1e-3)
    table = Table(title=f"Design model, {frequency:g} Hz, +-{amplitude_mm:g} mm")
    table.add_column("current [A]", justify="right")
    table.add_column("peak force [N]", justify="right")
    table.add_column("dynamic range [-]", justify="right")
    base = float(peaks[0]) if levels[0] == 0.0 else None
    for level, peak in zip(levels, peaks, strict=True):
        ratio = f"{float(peak) / base:.3f}" if base else "-"
        table.add_row(f"{level:g}", f"{float(peak):.0f}", ratio)
    console.print(table)
    if output is not None:
        from cargoride.report.design_figure import plot_design_loops

        _check_new(output, overwrite, "--output")
        dataset = design_test(
            geometry, frequency=frequency, amplitude=amplitude_mm * 1e-3, currents=levels
        )
        _save_figure(plot_design_loops(dataset), output)
        console.print(f"loops written to {output}")


@command(damper_app, "test")
def test(
    output: Annotated[Path, typer.Option("--output", "-o", help="Folder for the CSV records.")],
    damper_file: DamperFile = None,
    preset: Preset = DEFAULT_DAMPER,
    design_model: Annotated[
        bool, typer.Option("--design-model", help="Test the design model (eqs. 1-13) instead.")
    ] = False,
    frequencies: Annotated[str, typer.Option(help="Frequencies [Hz], comma-separated.")] = (
        "0.25,0.5"
    ),
    currents: Annotated[str, typer.Option(help="Coil currents [A], comma-separated.")] = (
        "0,0.5,1,1.5,2"
    ),
    amplitude_mm: Annotated[float, typer.Option(help="Displacement amplitude [mm].")] = 15.0,
    cycles: Annotated[float, typer.Option(help="Periods per test [-].")] = 3.0,
    sample_rate: Annotated[float, typer.Option(help="Sample rate [Hz].")] = 200.0,
    noise: Annotated[
        float, typer.Option(help="Load-cell noise, fraction of the peak force [-].")
    ] = 0.0,
    noise_std: Annotated[float, typer.Option(help="Load-cell noise, absolute [N].")] = 0.0,
    offset: Annotated[float, typer.Option(help="Load-cell offset [N].")] = 0.0,
    delay: Annotated[float, typer.Option(help="Force-channel delay [s].")] = 0.0,
    seed: Annotated[int, typer.Option(help="Noise seed [-].")] = 0,
    prefix: Annotated[str, typer.Option(help="File name prefix.")] = "record",
    overwrite: Overwrite = False,
) -> None:
    """Virtual UTM: sinusoidal tests of a damper, written as CSV files with a metadata header."""
    from cargoride.damper.rig import run_programme, write_records

    model: Any = _design_model() if design_model else _damper(damper_file, preset)
    records = run_programme(
        model,
        frequencies=_numbers("--frequencies", frequencies),
        currents=_numbers("--currents", currents),
        seed=seed,
        amplitude=amplitude_mm * 1e-3,
        cycles=cycles,
        sample_rate=sample_rate,
        relative_noise=noise,
        noise_std=noise_std,
        force_offset=offset,
        force_delay=delay,
    )
    paths = write_records(records, output, prefix=prefix, overwrite=overwrite)
    console.print(f"{len(paths)} records written to {output}")


@command(damper_app, "fit")
def fit(
    records: Annotated[list[Path], typer.Argument(help="Record files (.csv/.mat) or folders.")],
    output: Annotated[Path, typer.Option("--output", "-o", help="Damper TOML file to write.")],
    current_dependent: Annotated[
        str, typer.Option(help="Parameters with a current law: alpha, c0, c1, k0.")
    ] = "alpha,c0,c1",
    workers: Annotated[
        int | None, typer.Option(help="Parallel workers (default: every core).", min=1)
    ] = None,
    parallel: Annotated[str, typer.Option(help="threads or processes.")] = "threads",
    fit_offset: Annotated[
        bool, typer.Option(help="Remove each record's load-cell offset before scoring.")
    ] = False,
    warmup_cycles: Annotated[float, typer.Option(help="Periods left out at the start [-].")] = 1.0,
    seed: Annotated[int, typer.Option(help="Seed of the global search [-].")] = 0,
    maxiter: Annotated[int, typer.Option(help="Generations of the global search [-].")] = 30,
    popsize: Annotated[int, typer.Option(help="Population of the global search, x 6 [-].")] = 8,
    plot: Annotated[
        Path | None, typer.Option(help="Also save measured-vs-model loops (.png/.pdf).")
    ] = None,
    column: Columns = None,
    unit: Units = None,
    overwrite: Overwrite = False,
) -> None:
    """Identify Spencer parameters and current laws from test records; write a damper file."""
    from cargoride.damper.identify import FitOptions, fit_records
    from cargoride.damper.io import save_damper

    _check_new(output, overwrite, "--output")
    if plot is not None:
        _check_new(plot, overwrite, "--plot")
    options = FitOptions(
        current_dependent=tuple(p.strip() for p in current_dependent.split(",") if p.strip()),
        workers=workers or os.cpu_count() or 1,
        parallel=parallel,  # type: ignore[arg-type]
        fit_offset=fit_offset,
        warmup_cycles=warmup_cycles,
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
    )
    loaded = _read(records, column, unit)
    with Progress(
        TextColumn("{task.description:28s}", markup=False),
        BarColumn(),
        TextColumn("{task.percentage:>3.0f} %"),
        TimeElapsedColumn(),
        console=err_console,
    ) as bar:
        task = bar.add_task("fitting", total=1.0)

        def progress(fraction: float, message: str) -> None:
            bar.update(task, completed=fraction, description=message)

        result = fit_records(loaded, options, progress=progress)
    save_damper(result.damper, output)
    console.print(result.summary(), highlight=False)
    console.print(f"damper written to {output}")
    if plot is not None:
        _plot(loaded, result.damper, plot, options.warmup_cycles, show_nrmse=False)


@command(damper_app, "plot")
def plot(
    records: Annotated[list[Path], typer.Argument(help="Record files (.csv/.mat) or folders.")],
    output: Annotated[Path, typer.Option("--output", "-o", help="Figure file (.png/.pdf).")],
    damper_file: Annotated[
        Path | None, typer.Option("--damper", "-d", help="Damper TOML file for the model lines.")
    ] = None,
    preset: Annotated[
        str | None, typer.Option("--preset", help=f"Or a damper preset: {', '.join(PRESETS)}.")
    ] = None,
    column: Columns = None,
    unit: Units = None,
    overwrite: Overwrite = False,
) -> None:
    """Hysteresis loops of records, measured against a damper model, one column per current."""
    _check_new(output, overwrite, "--output")
    loaded = _read(records, column, unit)
    model = _damper(damper_file, preset) if (damper_file or preset) else None
    _plot(loaded, model, output, 1.0)


def _plot(
    records: list[Any], damper: Any, output: Path, warmup_cycles: float, show_nrmse: bool = True
) -> None:
    """Save the loops figure; with a damper, its lines and (``show_nrmse``) each record's NRMSE."""
    from cargoride.damper.identify import record_nrmse, simulate_record
    from cargoride.report.hysteresis_figure import plot_hysteresis

    forces = None
    if damper is not None:
        forces = [simulate_record(damper, r) for r in records]
    if damper is not None and show_nrmse:
        errors = [record_nrmse(damper, r, warmup_cycles) for r in records]
        for r, e in zip(records, errors, strict=True):
            console.print(f"{r.label}: NRMSE {100 * e:.2f} %", highlight=False)
    _save_figure(plot_hysteresis(records, forces), output)
    console.print(f"loops written to {output}")
