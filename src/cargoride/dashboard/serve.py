"""Start the dashboard's local server: Panel on Bokeh's Tornado server, resources inlined."""

from __future__ import annotations

import socket
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cargoride.dashboard.design import read_design


def serve(
    scenario: str | Path | None = None,
    port: int = 5006,
    show: bool = True,
    announce: Callable[[str], None] = print,
) -> None:
    """Serve the dashboard on ``http://localhost:port/`` until interrupted.

    Parameters
    ----------
    scenario : the scenario file to start from; None for the paper's speed bump.
    port : the local port; 0 picks a free one. [-]
    show : open the page in the default browser.
    announce : called with the page's address once the server listens.
    """
    data, source, base_dir = read_design(scenario)  # a bad file fails before the server starts
    port = port or free_port()
    import panel as pn

    from cargoride.dashboard.app import Dashboard

    # Every JavaScript and CSS resource is part of the page or served by this server, so that
    # the page needs no internet connection (docs/dashboard.md).
    pn.extension(inline=True)

    def page() -> Any:
        return Dashboard(data, source, base_dir).layout

    server = pn.serve(
        {"/": page}, port=port, address="127.0.0.1", show=False, start=False,
        title="cargoride dashboard", websocket_origin=[f"localhost:{port}", f"127.0.0.1:{port}"],
        print=False,
    )  # fmt: skip
    url = f"http://localhost:{port}/"
    announce(url)
    if show:
        server.io_loop.add_callback(server.show, "/")
    server.io_loop.start()


def free_port() -> int:
    """A local TCP port that no process listens on now. [-]"""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])
