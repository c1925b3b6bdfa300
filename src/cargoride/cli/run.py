"""``cargoride run``, ``modes`` and ``presets``: one scenario, its linear modes, the named sets."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table
from rich.text import Text

from cargoride.cli.common import command, console, err_console, open_output, warn
from cargoride.errors import SimulationError
from cargoride.files import atomic_output

if TYPE_CHECKING:
    import xarray as xr

    from cargoride.output_folder import OutputFolder
    from cargoride.scenario import Scenario

run_app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)


@command(run_app)
def run(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")] = Path(
        "out/run"
    ),
    overwrite: Annotated[
        bool, typer.Option(help="Replace a previous cargoride output in that folder.")
    ] = False,
    plots: Annotated[bool, typer.Option(help="Write PNG plots.")] = True,
) -> None:
    """Simulate one scenario: writes results.nc, summary.csv and PNG plots."""
    from cargoride.scenario import load_scenario

    spec = load_scenario(scenario)
    inputs = input_files(scenario, spec)
    with open_output(output, "run", overwrite=overwrite, inputs=inputs) as folder:
        result = _simulate(spec, folder)
        out = folder.path
        result.save(out / "results.nc")
        metrics = result.metrics()
        write_summary(out / "summary.csv", metrics)
        if plots:
            from cargoride.report.result_figures import plot_spectra, plot_time_histories

            title = f"{spec.name}: {result.data.attrs['road']}"
            save_png(plot_time_histories([result.data], title), out / "time_history.png")
            save_png(plot_spectra([result.data], title), out / "spectrum.png")
    show_summary(spec.name, metrics, result.data.attrs)
    console.print(f"damper control: {spec.control_law().describe()}", highlight=False)
    for warning in result.warnings:
        warn(warning)
    console.print(f"results written to {output}/", highlight=False)


def _simulate(spec: Scenario, folder: OutputFolder) -> Any:
    """Run ``spec``; a failed run's partial result is written into the folder first."""
    with console.status(Text(f"simulating {spec.name} ...")):
        try:
            return spec.run()
        except SimulationError as error:
            if error.partial is not None:
                path = folder.path / "results.partial.nc"
                error.partial.save(path)  # type: ignore[attr-defined]
                err_console.print(f"partial result kept in {path}", highlight=False)
            raise


def input_files(path: Path, spec: Scenario) -> list[Path]:
    """The scenario file and the files it names (a measured road, a damper file)."""
    names = [getattr(spec.road, "file", None), spec.damper.file]
    return [path, *(Path(spec.base_dir) / name for name in names if name)]


def save_png(figure: Any, path: Path) -> None:
    """Write a matplotlib figure as a PNG file, atomically."""
    with atomic_output(path) as tmp:
        figure.savefig(tmp, dpi=120, format="png")


def write_summary(path: Path, metrics: xr.Dataset) -> None:
    """The metrics as CSV rows ``metric, value, unit`` (flat names: ``peak_acc_m5``), written
    atomically."""
    from cargoride.metrics import flatten

    with atomic_output(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["metric", "value", "unit"])
        for name, value in flatten(metrics).data_vars.items():
            writer.writerow([name, f"{float(value):.6g}", value.attrs["units"]])


def show_summary(name: str, metrics: xr.Dataset, attrs: dict[str, Any]) -> None:
    from cargoride.metrics import flatten

    table = Table(title=f"{name}  ({attrs.get('steps')} steps, {attrs.get('rhs_calls')} RHS calls)")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in flatten(metrics).data_vars.items():
        table.add_row(str(key), f"{float(value):.4g}", value.attrs["units"])
    console.print(table)


@command(run_app)
def presets() -> None:
    """List the named parameter sets: vehicles, layouts, dampers, roads."""
    from cargoride.presets.paper import LAYOUTS
    from cargoride.presets.registry import DAMPER_PRESETS, VEHICLE_PRESETS, damper_preset
    from cargoride.scenario import ROAD_SPECS

    table = Table(title="cargoride presets")
    table.add_column("kind")
    table.add_column("name")
    table.add_column("what it is")
    for name in VEHICLE_PRESETS:
        table.add_row("vehicle", name, "light truck of the seed paper (Table 3)")
    for name, items in LAYOUTS.items():
        mass = sum(i.mass for i in items)
        table.add_row("layout", name, f"{', '.join(i.name for i in items)}: {mass:g} kg cargo")
    for name in DAMPER_PRESETS:
        table.add_row("damper", name, damper_preset(name).provenance.split(". ")[0][:90])
    for name in ROAD_SPECS:
        table.add_row("road", name, "road.type = " + repr(name))
    console.print(table)


@command(run_app)
def modes(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    dampers: Annotated[str, typer.Option(help="'removed' or 'locked'.")] = "removed",
) -> None:
    """Eigenfrequencies of the linear part of a scenario's model, and its static sag."""
    from cargoride.scenario import load_scenario
    from cargoride.vehicle.assembly import build_model

    model = build_model(load_scenario(scenario).configuration())
    result = model.modes(dampers)  # type: ignore[arg-type]
    table = Table(title=f"modes, dampers {dampers}")
    table.add_column("mode")
    table.add_column("frequency [Hz]", justify="right")
    table.add_column("largest coordinate")
    for i, (f, c) in enumerate(
        zip(result.frequencies, result.dominant_coordinate(), strict=True), start=1
    ):
        table.add_row(str(i), f"{f:.3f}", c)
    console.print(table)
    sag = Table(title="static sag")
    sag.add_column("spring")
    sag.add_column("compression [m]", justify="right")
    for name, value in model.static_sag().items():
        sag.add_row(name, f"{value:.4f}")
    console.print(sag)
