"""Start the dashboard's local server: Panel on Bokeh's Tornado server, resources inlined."""

from __future__ import annotations

import os
import queue
import re
import socket
import subprocess
import sys
import threading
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
        verbose=False,  # Panel's own "Launching server at ...": the CLI prints the address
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


def launch(
    scenario: str | Path | None = None,
    port: int = 0,
    timeout: float = 120.0,
    printed: list[str] | None = None,
) -> tuple[subprocess.Popen[str], str]:
    """Start ``cargoride dashboard`` in a child process (for tests and benchmarks).

    Parameters
    ----------
    scenario : the scenario file, or None for the paper's speed bump.
    port : the local port; 0 picks a free one. [-]
    timeout : how long to wait for the server to listen. [s]
    printed : if given, receives the lines the command printed up to the address.

    Returns
    -------
    (process, address): the running server (its output piped; terminate it when done) and the
    page's address.
    """
    port = port or free_port()
    command = [sys.executable, "-m", "cargoride.cli", "dashboard", "--no-browser"]
    command += ["--port", str(port), *([str(scenario)] if scenario is not None else [])]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    lines: queue.Queue[str] = queue.Queue()
    assert process.stdout is not None
    output = process.stdout

    def forward() -> None:
        for line in output:
            lines.put(line)

    threading.Thread(target=forward, daemon=True).start()
    seen: list[str] = [] if printed is None else printed
    while True:
        try:
            line = lines.get(timeout=timeout)
        except queue.Empty:
            process.terminate()
            raise RuntimeError(f"the dashboard did not start: {''.join(seen)}") from None
        seen.append(line)
        found = re.search(r"dashboard at (http://\S+/)", line)
        if found:
            return process, found.group(1)
        if process.poll() is not None:
            raise RuntimeError(f"the dashboard did not start: {''.join(seen)}")
