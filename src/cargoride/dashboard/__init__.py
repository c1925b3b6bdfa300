"""``cargoride dashboard``: a local web page that re-simulates a design on every change.

:mod:`~cargoride.dashboard.design` turns the controls into a scenario and evaluates it (no web
framework); :mod:`~cargoride.dashboard.app` is the Panel page; :mod:`~cargoride.dashboard.serve`
starts the local server with every resource served by it (no internet needed). Panel and Bokeh
come with the ``dashboard`` extra (``pip install "cargoride[dashboard]"``).
"""

from __future__ import annotations
