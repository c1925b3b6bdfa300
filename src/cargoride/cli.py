"""The ``cargoride`` command line: a thin layer over the library that computes nothing itself.

Exit codes: 0 success, 2 bad input, 1 a run that failed. Errors go to stderr as one message;
``--debug`` shows the traceback.
"""

from __future__ import annotations

import csv
import functools
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from cargoride.errors import CargorideError, InputError, SimulationError

app = typer.Typer(
    help="Protect sensitive cargo in road transport: MR-damped pallet suspension models.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console()
err_console = Console(stderr=True)
STATE = {"debug": False}


@app.callback()
def main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    STATE["debug"] = debug


def handle_errors(function: Callable[..., Any]) -> Callable[..., Any]:
    """Turn cargoride errors into a message on stderr and an exit code (2 input, 1 failure)."""

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except typer.Exit:
            raise
        except KeyboardInterrupt:
            if STATE["debug"]:
                raise
            err_console.print(
                "[bold red]interrupted:[/] what was finished is kept; a study continues with "
                "--resume",
                highlight=False,
            )
            raise typer.Exit(130) from None
        except InputError as error:
            if STATE["debug"]:
                raise
            err_console.print(f"[bold red]error:[/] {escape(str(error))}", highlight=False)
            raise typer.Exit(2) from None
        except (SimulationError, CargorideError, OSError) as error:
            if STATE["debug"]:
                raise
            err_console.print(f"[bold red]run failed:[/] {escape(str(error))}", highlight=False)
            raise typer.Exit(1) from None

    return wrapper


def prepare_output(out: Path, overwrite: bool, resume: bool = False) -> Path:
    """Create the output folder; refuse to replace a non-empty one without ``--overwrite``."""
    if out.exists() and not out.is_dir():
        raise InputError("--output", str(out), "a folder (a file of that name exists)")
    if out.exists() and any(out.iterdir()) and not (overwrite or resume):
        raise InputError(
            "--output", str(out), "an empty or new folder; pass --overwrite to replace it"
        )
    try:
        if out.exists() and overwrite and not resume:
            shutil.rmtree(out)
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError("--output", str(out), f"a folder that can be written ({error})") from None
    return out


@app.command()
@handle_errors
def run(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")] = Path(
        "out/run"
    ),
    overwrite: Annotated[bool, typer.Option(help="Replace an existing output folder.")] = False,
    plots: Annotated[bool, typer.Option(help="Write PNG plots.")] = True,
) -> None:
    """Simulate one scenario: writes results.nc, summary.csv and PNG plots."""
    from cargoride.scenario import load_scenario

    spec = load_scenario(scenario)
    out = prepare_output(output, overwrite)
    with console.status(f"simulating {spec.name} ..."):
        try:
            result = spec.run()
        except SimulationError as error:
            if error.partial is not None:
                error.partial.save(out / "results.partial.nc")  # type: ignore[attr-defined]
                err_console.print(f"partial result kept in {out / 'results.partial.nc'}")
            raise
    result.save(out / "results.nc")
    metrics = result.metrics()
    write_summary(out / "summary.csv", metrics)
    if plots:
        from cargoride.report.result_figures import plot_spectra, plot_time_histories

        title = f"{spec.name}: {result.data.attrs['road']}"
        plot_time_histories([result.data], title).savefig(out / "time_history.png", dpi=120)
        plot_spectra([result.data], title).savefig(out / "spectrum.png", dpi=120)
    show_summary(spec.name, metrics, result.data.attrs)
    for warning in result.warnings:
        err_console.print(f"[yellow]warning:[/] {escape(warning)}", highlight=False)
    console.print(f"results written to {out}/")


def write_summary(path: Path, metrics: dict[str, float]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["metric", "value", "unit"])
        for name, value in metrics.items():
            writer.writerow([name, f"{value:.6g}", metric_unit(name)])


def metric_unit(name: str) -> str:
    if "acc" in name:
        return "m/s^2"
    if name.endswith("force"):
        return "N"
    if "theta" in name or "phi" in name:
        return "rad"
    return "m"


def show_summary(name: str, metrics: dict[str, float], attrs: dict[str, Any]) -> None:
    table = Table(title=f"{name}  ({attrs.get('steps')} steps, {attrs.get('rhs_calls')} RHS calls)")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in metrics.items():
        table.add_row(key, f"{value:.4g}", metric_unit(key))
    console.print(table)


@app.command()
def presets() -> None:
    """List the named parameter sets: vehicles, layouts, dampers, roads."""
    from cargoride.presets.paper import LAYOUTS
    from cargoride.scenario import DAMPER_PRESETS, ROAD_SPECS, VEHICLE_PRESETS, damper_preset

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


@app.command()
@handle_errors
def modes(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    dampers: Annotated[str, typer.Option(help="'removed' or 'locked'.")] = "removed",
) -> None:
    """Eigenfrequencies of the linear part of a scenario's model, and its static sag."""
    from cargoride.scenario import load_scenario

    model = load_scenario(scenario).model()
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


def _mount_subcommands() -> None:
    try:
        from cargoride.damper.cli import damper_app

        app.add_typer(damper_app, name="damper", help="Damper design, test rig, fitting.")
    except ImportError:
        pass
    try:
        from cargoride.studies.cli import study_app

        app.add_typer(study_app, name="study", help="Batches of scenarios and the paper study.")
    except ImportError:
        pass


_mount_subcommands()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
