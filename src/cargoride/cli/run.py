"""``cargoride run`` and ``modes``: one scenario, and the linear modes of its model."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table
from rich.text import Text

from cargoride.cli.common import (
    announce_compiling,
    command,
    console,
    err_console,
    open_output,
    warn,
)
from cargoride.errors import RunInterrupted, SimulationError
from cargoride.files import atomic_output

if TYPE_CHECKING:
    import xarray as xr

    from cargoride.item_metrics import CargoOptions
    from cargoride.output_folder import OutputFolder
    from cargoride.scenario import Scenario

run_app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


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
    verbose: Annotated[
        bool, typer.Option("--verbose", help="Also show the solver's steps and RHS calls.")
    ] = False,
) -> None:
    """Simulate one scenario: writes results.nc, summary.csv, cargo.csv and PNG plots."""
    from cargoride.scenario import load_scenario

    spec = load_scenario(scenario)
    inputs = input_files(scenario, spec)
    with open_output(output, "run", overwrite=overwrite, inputs=inputs) as folder:
        result = _simulate(spec, folder)
        with console.status(Text("writing results.nc ...")) as status:
            metrics, cargo = write_outputs(
                spec, result, folder.path, plots, lambda what: status.update(Text(f"{what} ..."))
            )
    show_header(spec)
    show_summary("metrics", metrics, result.data.attrs if verbose else None)
    line = coil_power_line(spec, metrics)
    if line:
        console.print(Text(line), soft_wrap=True)
    if cargo is not None:
        from cargoride.report.cargo_figures import comparison_hints

        show_cargo_table(cargo)
        for hint in comparison_hints(cargo):
            err_console.print(Text.assemble(("notice:", "cyan"), f" {hint}"))
        _warn_resolution(spec, float(cargo.attrs["resolution"]))
    for warning in result.warnings:
        warn(warning)
    _notice_fixed_centre_of_mass(spec, result.data.attrs)
    _warn_locking(spec)
    console.print(f"results written to {output}/", highlight=False)


def coil_power_line(spec: Scenario, metrics: xr.Dataset) -> str:
    """The run's coil power and energy in one line, when a law runs or a current is not zero
    (empty otherwise); says why there is none for dampers without a coil resistance."""
    currents = [spec.current] if isinstance(spec.current, float | int) else list(spec.current)
    if not spec.control_law().switching and not any(currents):
        return ""
    power = float(metrics["total_coil_power"])
    if power != power:  # NaN
        return (
            "coil power: not known (the damper has no coil_resistance, or is voltage-driven: "
            "no coil current)"
        )
    per_damper = ", ".join(f"{float(p):.3g}" for p in metrics["mean_coil_power"].values)
    return (
        f"coil power I^2 R: {power:.4g} W mean in total ({per_damper} W per damper), "
        f"{float(metrics['coil_energy']):.4g} J over the run"
    )


def write_outputs(
    spec: Scenario, result: Any, out: Path, plots: bool, step: Callable[[str], None]
) -> tuple[xr.Dataset, xr.Dataset | None]:
    """Write a run's files into ``out``: results.nc, summary.csv, cargo.csv and the plots;
    ``step`` is told each thing being done (the console's status line).

    Parameters
    ----------
    spec : the scenario.
    result : its :class:`~cargoride.results.Result`.
    out : the folder.
    plots : also write the PNG plots.
    step : called with the name of each step as it starts.

    Returns
    -------
    tuple
        The run's metrics and its cargo metrics (None without cargo items).
    """
    from cargoride.results import write_cargo_table, write_summary

    options = spec.cargo_options()
    result.save(out / "results.nc")
    step("metrics, summary.csv")
    metrics = result.metrics()
    write_summary(out / "summary.csv", metrics)
    cargo = None
    if result.data.sizes["cargo_item"]:
        step("cargo metrics (PSD, SRS), cargo.csv")
        cargo = result.cargo_metrics(options)
        write_cargo_table(out / "cargo.csv", cargo)
    if plots:
        from cargoride.report.result_figures import plot_time_histories

        title = describe(spec)
        step("plotting time_history.png")
        save_png(plot_time_histories([result.data], title), out / "time_history.png")
        if cargo is not None:
            save_cargo_figures(result, options, cargo, title, out, step)
    return metrics, cargo


def show_header(spec: Scenario) -> None:
    """Print the scenario's name, what it simulates and its damper control, each a paragraph
    of its own (wrapped at the terminal's width, not into a table's title)."""
    console.print(Text(f"scenario: {spec.name}"))
    console.print(Text(describe(spec)), style="dim")
    console.print(Text(f"damper control: {spec.control_law().describe()}"))


def _notice_fixed_centre_of_mass(spec: Scenario, attrs: dict[str, Any]) -> None:
    """Say it when a custom cargo layout keeps the paper's fixed centre of mass by default.

    The default ``geometry = "paper-table3"`` stays (the paper's layouts and study need it);
    with ``vehicle.cargo`` items and no ``geometry`` given, the notice says where the centre of
    mass is and how to take it from the items instead."""
    import json

    vehicle = spec.vehicle
    if vehicle.cargo is None or "geometry" in vehicle.model_fields_set:
        return
    notes = [n for n in json.loads(attrs.get("notes", "[]")) if n.startswith("geometry ")]
    where = f" ({notes[0]})" if notes else ""
    err_console.print(
        Text.assemble(
            ("notice:", "cyan"),
            " custom cargo items with the default vehicle.geometry = 'paper-table3': the pallet's "
            f"centre of mass stays at the paper's Table 3 position{where}; set "
            "vehicle.geometry = 'layout' to take it from the items",
        )
    )


def _warn_locking(spec: Scenario) -> None:
    """Warn when the scenario's dampers lock the pallet at 0 A."""
    from cargoride.vehicle.locking import locking_at_zero_current, locking_warning

    text = locking_warning(locking_at_zero_current(spec.model()), spec.damper.force_scale)
    if text:
        warn(text)


def _simulate(spec: Scenario, folder: OutputFolder) -> Any:
    """Run ``spec``; a failed or interrupted run's partial result is written into the folder
    first."""
    announce_compiling()
    with console.status(Text(f"simulating {spec.duration:g} s: {describe(spec)} ...")):
        try:
            return spec.run()
        except SimulationError as error:
            _keep_partial(error.partial, folder)
            raise
        except RunInterrupted as interrupt:
            where = _keep_partial(interrupt.partial, folder, announce=False)
            interrupt.add_note(
                f"stopped at t = {interrupt.time:.6g} s; the samples up to there: {where}"
            )
            raise


def _keep_partial(partial: Any, folder: OutputFolder, announce: bool = True) -> Path | None:
    """Write a partial result as ``results.partial.nc`` in the output folder; its path."""
    if partial is None:
        return None
    path = folder.path / "results.partial.nc"
    partial.save(path)
    if announce:
        err_console.print(f"partial result kept in {path}", highlight=False)
    return path


def input_files(path: Path, spec: Scenario) -> list[Path]:
    """The scenario file and the files it names (a measured road, a damper file, a schedule)."""
    names = [getattr(spec.road, "file", None), spec.damper.file, spec.control.schedule_file]
    return [path, *(Path(spec.base_dir) / name for name in names if name)]


def save_png(figure: Any, path: Path) -> None:
    """Write a matplotlib figure as a PNG file, atomically."""
    import matplotlib.pyplot as plt

    with atomic_output(path) as tmp:
        figure.savefig(tmp, dpi=120, format="png")
    plt.close(figure)


def describe(spec: Scenario) -> str:
    """The scenario in words from its values: road, layout, damper and current (or the control
    law and its initial current)."""
    road = spec.road
    if road.type in ("bump", "haversine"):
        shape = "bump" if road.type == "bump" else "haversine bump"
        what = f"{shape} {road.height:g} m high, {road.length:g} m long at {road.speed:g} m/s"
    elif road.type == "harmonic":
        what = f"harmonic road {road.height:g} m, wavelength {road.wavelength:g} m"
        what += f" at {road.speed:g} m/s"
    elif road.type == "iso8608":
        k = road.k if road.k is not None else getattr(spec.road_model(), "k", None)
        grade = f"class {road.road_class}" if road.road_class else f"k = {k:g}"
        what = f"ISO 8608 road ({grade}, seed {road.seed}) at {road.speed:g} m/s"
    elif road.type == "measured":
        what = f"measured road {road.file} at {road.speed:g} m/s"
    else:
        what = f"four-post rig {1e3 * road.amplitude:g} mm at {road.frequency:g} Hz"
    vehicle = spec.vehicle
    cargo = f"layout {vehicle.layout}" if vehicle.cargo is None else f"{len(vehicle.cargo)} items"
    damper = spec.damper
    source = damper.file or damper.preset or "damper parameters"
    current = spec.current
    amps = f"{current:g}" if isinstance(current, float) else ", ".join(f"{c:g}" for c in current)
    scale = f" (force x {damper.force_scale:g})" if damper.force_scale != 1.0 else ""
    law = spec.control_law()
    command = f"under {law.law} control from {amps} A" if law.switching else f"at {amps} A"
    return f"{what}; {cargo}; {source} damper{scale} {command}"


def _warn_resolution(spec: Scenario, resolution: float) -> None:
    from cargoride.item_metrics import band_warning, resolution_warning
    from cargoride.vehicle.assembly import build_model

    message = resolution_warning(resolution, build_model(spec.configuration()))
    if message:
        warn(message)
    message = band_warning(spec.cargo_options().band, spec.sample_rate)
    if message:
        warn(message)


def save_cargo_figures(
    result: Any,
    options: CargoOptions,
    cargo: xr.Dataset,
    title: str,
    out: Path,
    step: Callable[[str], None] = lambda what: None,
) -> None:
    """``psd.png`` (each item's PSD over the chosen profile), ``srs.png``, ``fds.png`` and
    ``cargo_lights.png`` (fragility and profile margins of ``cargo``, the run's cargo
    metrics); ``step`` is told what is being done (the console's status line)."""
    from cargoride.cargo.fatigue import variance_below
    from cargoride.report.cargo_figures import (
        plot_item_fds,
        plot_item_psd,
        plot_item_srs,
        plot_traffic_light,
    )

    step("plotting psd.png")
    psd = plot_item_psd(result.psd(options), options.profile_model(), options.band, title)
    save_png(psd, out / "psd.png")
    step("computing the SRS, plotting srs.png")
    save_png(plot_item_srs(result.srs(q=options.q), title), out / "srs.png")
    step("computing the fatigue damage spectrum (rainflow), plotting fds.png")
    fds = result.fds(q=options.q)
    time = result.data["time"].values
    below = variance_below(
        result.data["acc"].values, 1.0 / float(time[1] - time[0]), float(fds.frequency.min())
    )
    save_png(plot_item_fds(fds, title, below), out / "fds.png")
    step("plotting cargo_lights.png")
    save_png(plot_traffic_light(cargo, title), out / "cargo_lights.png")


def show_cargo_table(cargo: xr.Dataset) -> None:
    """Print what each cargo item feels, in g, per axis."""
    low, high = cargo.attrs["band"]
    profile = cargo.attrs.get("profile")
    title = f"what the cargo feels (Grms {low:g}-{high:g} Hz, PSD resolution "
    title += f"{cargo.attrs['resolution']:g} Hz" + (f"; profile {profile})" if profile else ")")
    table = Table(title=title)
    table.add_column("item")
    table.add_column("axis")
    from cargoride.results import cargo_rows

    heads, rows = cargo_rows(cargo, printed=True)
    for _, heading, unit in heads:
        table.add_column(f"{heading} [{unit}]" if unit else heading, justify="right")
    for row in rows:
        table.add_row(*row)
    console.print(table)


def show_summary(title: str, metrics: xr.Dataset, attrs: dict[str, Any] | None) -> None:
    """Print the run's metrics but those of the items' three axes (their peak g and Grms are
    in the cargo table) and the coil power's (:func:`coil_power_line`); ``attrs``
    (``--verbose``) adds the solver's steps and RHS calls."""
    from cargoride.metrics import COIL_POWER_METRICS, ITEM_AXIS_METRICS, flatten

    shown_apart = [m.name for m in (*ITEM_AXIS_METRICS, *COIL_POWER_METRICS)]
    metrics = metrics.drop_vars([name for name in shown_apart if name in metrics])
    table = Table(title=title)
    if attrs is not None:
        table.caption = f"{attrs.get('steps')} steps, {attrs.get('rhs_calls')} RHS calls"
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in flatten(metrics).data_vars.items():
        number = float(value)
        if number != number:  # NaN: nothing happened (no lift-off) or nothing to measure
            table.add_row(str(key), "none", "")
        else:
            table.add_row(str(key), f"{number:.4g}", value.attrs["units"])
    console.print(table)


@command(run_app)
def modes(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    dampers: Annotated[
        str, typer.Option(help="'removed' (pallet on its springs) or 'locked' (pallet rigid).")
    ] = "removed",
) -> None:
    """Eigenfrequencies of the linear part of a scenario's model, its static sag, and which
    limit (dampers removed or locked) describes the MR-damped suspension."""
    from cargoride.presets.paper_damper import TABLE2_AMPLITUDE
    from cargoride.scenario import load_scenario
    from cargoride.vehicle.locking import LIGHT, locking

    spec = load_scenario(scenario)
    model = spec.model()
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
    sag = Table(title="static sag under gravity")
    sag.add_column("spring")
    sag.add_column("compression", justify="right")
    sag.add_column("unit")
    unloaded = []
    for name, value in model.static_sag().items():
        sag.add_row(name, f"{1e3 * value:.1f}", "mm")
        if abs(value) < 1e-9:
            unloaded.append(name)
    console.print(sag)
    if unloaded:
        x, y = model.pallet_centre_of_mass
        console.print(
            f"{', '.join(unloaded)} carries no static load: with four equal springs at the "
            "corners (x_i, y_i) = (+-a, +-b) a corner carries W/4 (1 + x x_i/a^2 + y y_i/b^2) of "
            f"the pallet's weight W, zero for its centre of mass at x = {x:+.3f} m, "
            f"y = {y:+.3f} m (geometry {model.config.geometry!r}).",
            highlight=False,
        )
    heave = model.modes("removed").frequencies[0]
    current = spec.current if isinstance(spec.current, float) else float(max(spec.current))
    verdict = locking(model, current, heave, TABLE2_AMPLITUDE)
    meaning = {
        "locked": "'dampers locked' describes the real system (the pallet moves with the chassis)",
        "removed": "'dampers removed' describes the real system (the pallet rides its springs)",
        "neither": "neither limit describes it; the frequencies lie between the two tables",
    }[verdict.limit]
    console.print(
        f"at {current:g} A on a +-{1e3 * verdict.amplitude:g} mm stroke at {heave:.3f} Hz (the "
        f"first mode, dampers removed) the damper's equivalent viscous damping is "
        f"{verdict.equivalent_damping:.3g} N s/m, {verdict.damping_ratio:.2f} times the critical "
        f"damping of one corner ({verdict.critical_damping:.3g} N s/m): {meaning} "
        f"(locked above 1, removed below {LIGHT:g}).",
        highlight=False,
    )
    _warn_locking(spec)
