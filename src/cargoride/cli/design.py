"""``cargoride design``: the design search of the secondary suspension (a thin layer over
:mod:`cargoride.design`)."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from cargoride.cli.common import Phases, announce_compiling, command, console, open_output, warn
from cargoride.cli.study import Dask, Scheduler

design_app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

DesignFile = Annotated[Path, typer.Argument(help="Design TOML file (docs/design.md).")]
Output = Annotated[Path, typer.Option("-o", "--output", help="Output folder.")]
Overwrite = Annotated[
    bool, typer.Option(help="Replace a previous cargoride output in that folder.")
]
Workers = Annotated[
    int | None, typer.Option(help="Threads of each batch (default: every core).", min=1)
]


DESCRIPTION_WIDTH = 44
"""Characters of the progress line's text: with the bar, count and time it fits 80 columns."""


def progress_bar(disable: bool = False) -> Progress:
    """The search's progress line: the best so far, a bar, generations done, time."""
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(bar_width=12),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        disable=disable,
    )


def best_so_far(best: dict[str, float], units: list[str]) -> str:
    """The progress line's text: each objective's best feasible value so far, in the order of
    the design file, ``-`` while no design is feasible (cut to :data:`DESCRIPTION_WIDTH`).

    >>> best_so_far({"worst_item_rms_g_z:iso+1std": 0.0123456, "peak:bump": math.nan},
    ...             ["g", "m/s^2"])
    'best each: 0.0123 g | - m/s^2'
    """
    values = [f"{v:.3g}" if math.isfinite(v) else "-" for v in best.values()]
    shown = [f"{v} {u}".strip() for v, u in zip(values, units, strict=True)]
    text = "best each: " + " | ".join(shown)
    return text if len(text) <= DESCRIPTION_WIDTH else text[: DESCRIPTION_WIDTH - 1] + "…"


@command(design_app)
def optimise(
    design_file: DesignFile,
    output: Output = Path("out/design"),
    overwrite: Overwrite = False,
    resume: Annotated[
        bool, typer.Option(help="Continue from the checkpoint in the output folder.")
    ] = False,
    workers: Workers = None,
    progress: Annotated[
        bool, typer.Option(help="Show a progress bar with the best so far.")
    ] = True,
    dask: Dask = False,
    scheduler: Scheduler = None,
) -> None:
    """Search the design space of DESIGN_FILE: writes the front, a report and the tables.

    With --dask or --scheduler every generation runs in chunks on the Dask cluster (--workers:
    the local cluster's worker processes); the front is the same as without."""
    from cargoride.design.search import CHECKPOINT, run_design
    from cargoride.design.truck import describe_design, load_design
    from cargoride.report.design_report import write_design_report

    started = time.perf_counter()
    phases = Phases(progress)
    phases("reading the design file")
    problem = load_design(design_file)
    with open_output(
        output, "design optimise", overwrite=overwrite, resume=resume, inputs=[design_file]
    ) as folder:
        if resume and not (folder.path / CHECKPOINT).is_file():
            console.print(
                f"--resume: no checkpoint ({CHECKPOINT}) in {output}; the search starts at "
                "generation 1",
                highlight=False,
            )
        announce_compiling()
        phases(
            f"{problem.generations} generations x {problem.population} designs x "
            f"{len(problem.roads.roads)} roads"
        )
        if progress:
            console.print(
                "the bar shows the best feasible value of each objective so far, each on its "
                "own (from different designs; the recommended design comes at the end): "
                + ", ".join(f"{o.name} [{o.units}]" for o in problem.objectives),
                highlight=False,
            )
        with progress_bar(disable=not progress) as bar:
            task = bar.add_task("generation", total=problem.generations)
            units = [o.units for o in problem.objectives]

            def show(done: int, total: int, best: dict[str, float]) -> None:
                bar.update(task, completed=done, description=best_so_far(best, units))

            if dask or scheduler:
                from cargoride.studies.executors import make_executor

                with make_executor("dask", workers, scheduler) as executor:
                    run = run_design(
                        problem, folder.path, resume=resume, progress=show, executor=executor
                    )
            else:
                run = run_design(
                    problem, folder.path, resume=resume, workers=workers, progress=show
                )
        phases("writing the report")
        paths = write_design_report(run, folder.path)
        phases.end()
    if resume:
        replayed, total = run.result.resumed, problem.generations
        console.print(
            f"resumed: {replayed} of {total} generation{'s' if total != 1 else ''} came from "
            f"the checkpoint, {total - replayed} ran",
            highlight=False,
        )
    if run.recommended >= 0:
        design = run.result.designs([run.recommended])[0]
        console.print(f"recommended design: {describe_design(design)}", highlight=False)
        shown = output / run.files["recommended.toml"].relative_to(folder.path)
        console.print(f"as a scenario: cargoride run {shown}", highlight=False)
    console.print(
        f"active constraint(s): {', '.join(run.active) or 'none'}; "
        f"{time.perf_counter() - started:.1f} s",
        highlight=False,
    )
    shown = output / paths["markdown"].relative_to(folder.path)
    console.print(f"report: {shown}", highlight=False)


@command(design_app)
def screen(
    design_file: DesignFile,
    output: Output = Path("out/screen"),
    samples: Annotated[
        int, typer.Option(help="Base sample size N (a power of 2): N (D + 2) designs run.")
    ] = 16,
    overwrite: Overwrite = False,
    workers: Workers = None,
) -> None:
    """Sobol screening of DESIGN_FILE's space: writes sobol.csv (S1, ST per objective)."""
    from cargoride.design.screening import WIDE, sobol_screening, wide_intervals
    from cargoride.design.truck import load_design
    from cargoride.files import atomic_write

    problem = load_design(design_file)
    n = samples * (len(problem.space.variables) + 2)
    with open_output(output, "design screen", overwrite=overwrite, inputs=[design_file]) as folder:
        announce_compiling()
        console.print(f"{n} designs x {len(problem.roads.roads)} roads in one batch")
        outputs = [*problem.objectives, *problem.constraints]
        table = sobol_screening(
            problem.space,
            lambda designs: problem.evaluate(designs, workers),
            outputs,  # type: ignore[arg-type]
            samples,
            problem.seed,
        )
        path = atomic_write(
            folder.path / "sobol.csv", lambda h: table.to_csv(h, lineterminator="\n")
        )
    console.print(table.round(3).to_string(), highlight=False)
    console.print(f"table: {output / path.name}", highlight=False)
    wide = wide_intervals(table)
    if len(wide):
        top = wide.iloc[0]
        warn(
            f"{len(wide)} of {2 * len(table)} Sobol indices have a 95 % interval wider than "
            f"+-{WIDE:g} (the widest: {top['index']} of {top['variable']} for {top['output']}, "
            f"{top['value']:.2f} +- {top['half_width']:.2f}): with --samples {samples} they "
            "cannot tell a variable that matters from one that can be fixed; raise --samples "
            "(the width falls as 1 / sqrt(N): four times the samples for half the width)"
        )


@command(design_app)
def hardware(
    design_file: DesignFile,
    design_output: Annotated[
        Path, typer.Argument(help="Output folder of `cargoride design optimise` for that file.")
    ],
    output: Output = Path("out/hardware"),
    quick: Annotated[
        bool,
        typer.Option(
            help="Test at 0.5 Hz only; a short identification (population 6, 15 iterations): "
            "about 4 min instead of 19 min for examples/design.toml (2 shared cores, loaded)."
        ),
    ] = False,
    overwrite: Overwrite = False,
    workers: Workers = None,
) -> None:
    """Take the recommended design of DESIGN_OUTPUT to hardware: size the damper's geometry
    for its force, test it on the virtual rig, identify a Spencer damper (written as
    damper.toml) and confirm it on the truck (docs/design.md).

    It takes minutes: for examples/design.toml (four 10 s roads) 19 min in full and 4 min
    with --quick on 2 cores shared with other work (load average 5-6); the identification's
    fits dominate, the truck runs scale with the design file's roads and durations."""
    from cargoride.design.hardware import (
        QUICK_FIT,
        QUICK_PROGRAMME,
        hardware_chain,
        recommended_design,
    )
    from cargoride.design.truck import describe_design, load_design
    from cargoride.report.hardware_report import write_hardware

    started = time.perf_counter()
    problem = load_design(design_file)
    design = recommended_design(design_output)
    console.print(f"recommended design: {describe_design(design)}", highlight=False)
    with open_output(
        output, "design hardware", overwrite=overwrite, inputs=[design_file]
    ) as folder:
        announce_compiling()
        chain = hardware_chain(
            problem,
            design,
            QUICK_FIT if quick else None,
            workers,
            QUICK_PROGRAMME if quick else None,
        )
        paths = write_hardware(chain, problem, folder.path, str(design_output))
    for current, error in chain.nrmse_by_current().items():
        console.print(f"NRMSE at {current:g} A: {100 * error:.2f} %", highlight=False)
    for name, units, scaled, identified in chain.objectives(problem):
        console.print(
            f"{name}: force-scaled {scaled:.4g}, identified {identified:.4g} {units} "
            f"({100 * (identified / scaled - 1):+.1f} %)",
            highlight=False,
        )
    console.print(f"{time.perf_counter() - started:.1f} s", highlight=False)
    console.print(f"damper: {output / paths['damper'].name}", highlight=False)
    console.print(f"report: {output / paths['markdown'].name}", highlight=False)


__all__ = ["design_app"]
