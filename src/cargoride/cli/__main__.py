"""``python -m cargoride.cli``: the ``cargoride`` command."""

from cargoride.cli import app

app()
