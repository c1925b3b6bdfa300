"""``cargoride study``: the paper study, the control study and user-defined sweeps (a thin
layer over the library)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from cargoride.cli.common import Phases, announce_compiling, command, console, open_output, warn
from cargoride.errors import InputError

if TYPE_CHECKING:
    from cargoride.output_folder import OutputFolder

study_app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

Output = Annotated[Path, typer.Option("-o", "--output", help="Output folder.")]
Overwrite = Annotated[
    bool, typer.Option(help="Replace a previous cargoride output in that folder.")
]
Resume = Annotated[
    bool, typer.Option(help="Keep the finished cases in OUT/cases/ and run only the others.")
]
Workers = Annotated[int | None, typer.Option(help="Worker processes (default: every core).", min=1)]
Serial = Annotated[bool, typer.Option(help="Run every case in this process.")]
Dask = Annotated[bool, typer.Option(help="Run on a Dask LocalCluster started for the study.")]
Scheduler = Annotated[
    str | None, typer.Option(help="Run on the Dask cluster at this address (tcp://host:8786).")
]
Progress = Annotated[bool, typer.Option(help="Show each phase with its time, and a progress bar.")]


def _executor_kind(serial: bool, dask: bool, scheduler: str | None) -> str:
    if serial and (dask or scheduler):
        raise InputError("--serial", True, "not together with --dask or --scheduler")
    return "serial" if serial else ("dask" if dask or scheduler else "processes")


def _executor(kind: str, workers: int | None, scheduler: str | None) -> Any:
    from cargoride.studies.executors import make_executor

    return make_executor(kind, workers, scheduler)


def _shown(folder: OutputFolder, output: Path, path: Path) -> Path:
    """``path`` (written under ``folder.path``) as it is named once the folder is in place."""
    return output / path.relative_to(folder.path)


@command(study_app)
def paper(
    output: Output = Path("out/paper"),
    overwrite: Overwrite = False,
    resume: Resume = False,
    workers: Workers = None,
    serial: Serial = False,
    dask: Dask = False,
    scheduler: Scheduler = None,
    progress: Progress = True,
) -> None:
    """The seed paper's study: Tables 2, 4, 5 and Figs. 2, 7-11, compared with the paper."""
    from cargoride.report.paper_report import write_paper_report
    from cargoride.studies.paper import run_paper_study

    options = (overwrite, resume, workers, serial, dask, scheduler, progress)
    _report_study("paper", output, options, run_paper_study, write_paper_report)


@command(study_app)
def control(
    output: Output = Path("out/control"),
    overwrite: Overwrite = False,
    resume: Resume = False,
    workers: Workers = None,
    serial: Serial = False,
    dask: Dask = False,
    scheduler: Scheduler = None,
    progress: Progress = True,
) -> None:
    """Every control law against passive-off and -on: paper roads, ISO seeds, two dampers."""
    from cargoride.report.control_report import write_control_report
    from cargoride.studies.control import run_control_study

    options = (overwrite, resume, workers, serial, dask, scheduler, progress)
    _report_study("control", output, options, run_control_study, write_control_report)


def _report_study(name: str, output: Path, options: tuple[Any, ...], run: Any, write: Any) -> None:
    """Run a built-in study (``run(folder, executor, resume=, progress=, phase=)``) into
    ``output`` and write its report (``write(study, folder)``); ``options`` are the command's
    overwrite, resume, workers, serial, dask, scheduler and progress."""
    overwrite, resume, workers, serial, dask, scheduler, progress = options
    started = time.perf_counter()
    kind = _executor_kind(serial, dask, scheduler)
    phases = Phases(progress)
    phases(f"starting the {name} study")
    with open_output(output, f"study {name}", overwrite=overwrite, resume=resume) as folder:
        announce_compiling()
        with _executor(kind, workers, scheduler) as executor:
            study = run(folder.path, executor, resume=resume, progress=progress, phase=phases)
        study.timings["total"] = time.perf_counter() - started
        phases("writing the report (tables and figures)")
        paths = write(study, folder.path)
        phases.end()
    _print_stats(study.stats, time.perf_counter() - started)
    _print_warnings(*study.datasets.values())
    html, markdown = (_shown(folder, output, paths[k]) for k in ("html", "markdown"))
    console.print(f"report: {html} and {markdown}", highlight=False)


@command(study_app)
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="Sweep TOML file.")],
    output: Output = Path("out/sweep"),
    overwrite: Overwrite = False,
    resume: Resume = False,
    workers: Workers = None,
    serial: Serial = False,
    dask: Dask = False,
    scheduler: Scheduler = None,
    progress: Progress = True,
) -> None:
    """A user-defined grid of scenarios: writes <name>.nc, CSV tables, figures and a report."""
    from cargoride.report.sweep_report import write_sweep_report
    from cargoride.results import save_dataset
    from cargoride.studies.runner import run_study
    from cargoride.studies.sweep import load_sweep

    started = time.perf_counter()
    phases = Phases(progress)
    phases("reading the sweep")
    study = load_sweep(sweep_file)
    kind = _executor_kind(serial, dask, scheduler)
    with open_output(
        output, "study sweep", overwrite=overwrite, resume=resume, inputs=[sweep_file]
    ) as folder:
        out = folder.path
        announce_compiling()
        with _executor(kind, workers, scheduler) as executor:
            result = run_study(
                study, executor, out / "cases", resume=resume, progress=progress, phase=phases,
                of=study.name,
            )  # fmt: skip
        phases("writing the dataset and the report")
        save_dataset(result.data, out / f"{_file_name(study.name)}.nc")
        paths = write_sweep_report(result, out)
        phases.end()
    _print_stats(result.stats, time.perf_counter() - started)
    _print_warnings(result.data)
    html, markdown = (_shown(folder, output, paths[k]) for k in ("html", "markdown"))
    console.print(f"report: {html} and {markdown}", highlight=False)


def _print_stats(stats: Any, total: float) -> None:
    """The cases and their time as the report states them, and the command's total time [s]."""
    console.print(
        f"{stats.cases} cases ({stats.ran} run, {stats.resumed} resumed, {stats.failed} failed) "
        f"on the {stats.executor} executor with {stats.workers} worker(s) in "
        f"{stats.wall_time:.1f} s (the report's time; case wall time {stats.case_time:.3g} s, "
        f"CPU {stats.case_cpu_time:.3g} s); total with set-up and report {total:.1f} s"
    )


def _print_warnings(*datasets: Any) -> None:
    """Each kind of warning with the number of cases that gave it (``count_warnings``)."""
    from cargoride.simulation import count_warnings

    for data in datasets:
        if "warnings" in data:
            for line in count_warnings(data["warnings"].values.ravel().tolist()):
                warn(line)


def _file_name(name: str) -> str:
    keep = "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_")
    return keep or "sweep"


__all__ = ["study_app"]
