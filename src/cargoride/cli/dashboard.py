"""``cargoride dashboard``: the local web page of :mod:`cargoride.dashboard` (Panel, imported
only when the command runs, so that ``cargoride --help`` stays quick)."""

from __future__ import annotations

import errno
from pathlib import Path
from typing import Annotated

import typer
from rich.text import Text

from cargoride.cli.common import RUN_FAILED, announce_compiling, command, console, err_console

dashboard_app = typer.Typer(
    add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None
)


@command(dashboard_app)
def dashboard(
    scenario: Annotated[
        Path | None, typer.Argument(help="Scenario TOML file (default: the paper's speed bump).")
    ] = None,
    port: Annotated[int, typer.Option(help="Local port (0: any free one).")] = 5006,
    no_browser: Annotated[
        bool, typer.Option("--no-browser", help="Do not open the page in a browser.")
    ] = False,
) -> None:
    """A local web page that re-simulates a design on every change (needs cargoride[dashboard])."""
    try:
        import panel  # noqa: F401
    except ImportError:
        err_console.print('the dashboard needs Panel: pip install "cargoride[dashboard]"')
        raise typer.Exit(RUN_FAILED) from None
    from cargoride.dashboard.serve import serve

    announce_compiling()

    def announce(url: str) -> None:
        console.print(Text(f"cargoride dashboard at {url} (Ctrl-C stops it)"), soft_wrap=True)

    try:
        serve(scenario, port=port, show=not no_browser, announce=announce)
    except KeyboardInterrupt:  # Ctrl-C is how the dashboard is meant to stop: no error
        console.print("dashboard stopped")
    except OSError as error:
        if error.errno != errno.EADDRINUSE:
            raise
        from cargoride.errors import InputError

        allowed = "a free local port (this one is in use: another --port, or 0 for any free one)"
        raise InputError("--port", port, allowed) from None
