"""The ``cargoride`` command line: a thin layer over the library that computes nothing itself.

One package on top of every other: :mod:`~cargoride.cli.common` (the ``--debug`` state, the
consoles, the exception -> message and exit code mapping every command goes through),
:mod:`~cargoride.cli.run` (``run``, ``modes``), :mod:`~cargoride.cli.presets`
(``presets``), :mod:`~cargoride.cli.damper` (``damper ...``), :mod:`~cargoride.cli.study`
(``study ...``), :mod:`~cargoride.cli.design` (``design ...``) and
:mod:`~cargoride.cli.dashboard` (``dashboard``, a local web page). Exit codes: 0 success, 2 bad
input, 1 a run that failed, 130 interrupted. The numerics are imported inside the commands, so
that ``cargoride --help`` answers at once.
"""

from __future__ import annotations

from typing import Annotated

import typer

from cargoride.cli.common import STATE, short_help
from cargoride.cli.damper import damper_app
from cargoride.cli.dashboard import dashboard_app
from cargoride.cli.design import design_app
from cargoride.cli.presets import presets, presets_app
from cargoride.cli.run import run_app
from cargoride.cli.study import study_app

app = typer.Typer(
    help="Protect sensitive cargo in road transport: MR-damped pallet suspension models.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


@app.callback()
def main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    STATE.debug = debug


app.add_typer(run_app)
app.add_typer(presets_app, name="presets", short_help=short_help(presets))
app.add_typer(damper_app, name="damper", help="Damper design, test rig, fitting.")
app.add_typer(study_app, name="study", help="Batches of scenarios and the paper study.")
app.add_typer(design_app, name="design", help="Design search of the secondary suspension.")
app.add_typer(dashboard_app)

__all__ = ["app"]
