"""A fork server for the mutation run (tools/mutation.py): pytest per mutant without start-up.

Starting pytest costs about 3 s per mutant (numpy, scipy, numba, hypothesis, pytest's own
plugins), more than most mutants' tests take. The server imports those libraries once (never
``cargoride``, which the mutant changes on disk) and forks a child per request; the child runs
``pytest.main`` in a fresh interpreter state as far as the package and the tests go, so it
imports the mutated module from disk. The client is what cosmic-ray runs as its test command:
it sends the pytest arguments, prints the child's output and exits with its exit code.

Usage::

    python tools/mutation_fork.py serve SOCKET TIMEOUT CPU  # in the copy's folder and environment
    python tools/mutation_fork.py run SOCKET PYTEST-ARGS  # the test command
"""

from __future__ import annotations

import json
import os
import resource
import signal
import socket
import sys
import time
import traceback

EXIT_MARK = b"\0exit "
TIMES = "fork-times.txt"  # in the server's folder: CPU [s], wall [s], exit code per request
HARNESS_ERROR = 3  # the child's exit code when the server, not the tests, failed (pytest's own
# internal error has the same code): a mutant "killed" so is not, and tools/mutation.py says so


def _preload() -> None:
    """The libraries the package and its fast tests import, without the package itself, and
    pytest's plugins (playwright's alone took 0.3 s per child); then every object is moved
    out of the collector's reach (``gc.freeze``), so that the collections of pytest's
    shutdown in each child do not walk them (0.3 s a child)."""
    import gc
    import importlib.metadata

    import hypothesis  # noqa: F401
    import numba  # noqa: F401
    import numpy  # noqa: F401
    import pytest  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.interpolate  # noqa: F401
    import scipy.linalg  # noqa: F401
    import scipy.optimize  # noqa: F401
    import scipy.signal  # noqa: F401
    import xarray  # noqa: F401

    for plugin in importlib.metadata.entry_points(group="pytest11"):
        plugin.load()
    gc.freeze()


def _child(connection: socket.socket, arguments: list[str], timeout: int, cpu: int) -> None:
    os.dup2(connection.fileno(), 1)
    os.dup2(connection.fileno(), 2)
    code = HARNESS_ERROR
    try:
        # A mutant that loops for ever (or crawls: a step-size mutant of the integrator) ends
        # with SIGXCPU after ``cpu`` seconds of CPU, whatever the machine's load; the alarm
        # after ``timeout`` seconds of wall time is the backstop.
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
        signal.alarm(timeout)
        import pytest

        # hypothesis's plugin was imported before pytest could rewrite its asserts: no matter
        code = int(pytest.main(["-W", "ignore::pytest.PytestAssertRewriteWarning", *arguments]))
    except BaseException:
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def serve(path: str, timeout: int, cpu: int) -> None:
    """Answer requests on the unix socket ``path`` one at a time, each in a forked child that
    may take ``timeout`` seconds of wall time and ``cpu`` seconds of CPU."""
    _preload()
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(path)
    server.listen(1)
    while True:
        connection, _ = server.accept()
        with connection:
            request = connection.makefile("rb").readline()
            arguments = json.loads(request)
            started = time.monotonic()
            pid = os.fork()
            if pid == 0:
                server.close()
                _child(connection, arguments, timeout, cpu)
            _, status, usage = os.wait4(pid, 0)
            code = os.waitstatus_to_exitcode(status)
            with open(TIMES, "a") as times:  # CPU and wall seconds of each request
                used = usage.ru_utime + usage.ru_stime
                times.write(f"{used:.3f} {time.monotonic() - started:.3f} {code}\n")
            try:
                connection.sendall(EXIT_MARK + str(code).encode())
            except OSError:  # the client was stopped (cosmic-ray's timeout)
                pass


def run(path: str, arguments: list[str]) -> int:
    """Send ``arguments`` to the server, print the output, return the tests' exit code."""
    client = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    client.connect(path)
    client.sendall(json.dumps(arguments).encode() + b"\n")
    received = bytearray()
    while chunk := client.recv(65536):
        received += chunk
    output, mark, code = bytes(received).rpartition(EXIT_MARK)
    if not mark:
        output, code = bytes(received), b"1"
    sys.stdout.buffer.write(output)
    return int(code) if int(code) >= 0 else 1  # killed by a signal: the mutant failed


def main() -> None:
    command, path, *rest = sys.argv[1:]
    if command == "serve":
        serve(path, int(rest[0]), int(rest[1]))
    else:
        sys.exit(run(path, rest))


if __name__ == "__main__":
    main()
