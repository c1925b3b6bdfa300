"""A study's four-post transmissibility against the linear closed form (the
steady-state response of ``M q'' + C q' + K q = B r`` to ``r = R e^{i w t}`` is
``(K - w^2 M + i w C)^-1 B R``), with the MR damper in its linear limit: a dashpot (Spencer et
al. 1997: alpha = k0 = 0 leaves the dashpot c0 c1 / (c0 + c1))."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.presets.paper import paper_configuration
from cargoride.solver.status import Status
from cargoride.studies.cases import run_case
from cargoride.studies.grid import make_case
from cargoride.vehicle import build_model
from tests.conftest import dashpot

C_DAMPER = 3000.0  # [N s/m]
DASHPOT = {
    "format": "cargoride-damper",
    "version": 1,
    "kind": "dashpot",
    "laws": {"c0": C_DAMPER},
}


@pytest.mark.parametrize("frequency", [0.9, 2.5, 6.0])
def test_four_post_transmissibility_is_the_linear_response(frequency):
    """The case's fitted heave amplitude over the post amplitude equals ``|H_zp(f)|`` of the
    linear model to 1e-3 (40 s: the free vibration of the lightly damped chassis has died away)."""
    scenario = {
        "duration": 40.0,
        "sample_rate": 200.0,
        "vehicle": {"layout": "A", "geometry": "layout"},
        "damper": {"preset": None, "parameters": DASHPOT},
        "road": {"type": "four-post", "frequency": frequency, "amplitude": 0.01},
    }
    output = run_case(make_case(scenario))
    assert output["status"] == Status.SUCCESS, output["message"]
    model = build_model(paper_configuration("A", "layout", damper=dashpot(C_DAMPER)))
    expected = abs(model.frequency_response(np.array([frequency]), C_DAMPER)[0, 7])
    assert output["metrics"]["transmissibility"] == pytest.approx(expected, rel=1e-3)
