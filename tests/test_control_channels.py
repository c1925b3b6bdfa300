"""The commanded input as a channel (``damper_command``) next to the actual one
(``damper_current``): on-off skyhook (Karnopp, Crosby, Harwood 1974) commands 0 or I_max, and
the current follows its held command through the coil's first-order lag
``u_dot = -eta (u - I_cmd)`` (Spencer, Dyke, Sain, Carlson 1997, eq. 5), whose exact solution
over one controller period T with the command held at ``c`` is
``u(t + T) = c + (u(t) - c) exp(-eta T)``."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.control import ControlLaw
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.simulation import simulate

I_MAX = 2.0  # the paper damper's max_input [A]
RATE = 1000.0  # the controller's default rate [Hz]


def lagged(configuration, eta: float):
    dampers = tuple(replace(d, eta=eta) for d in configuration.secondary.dampers)
    return replace(configuration, secondary=replace(configuration.secondary, dampers=dampers))


def test_constant_command_is_the_constant(paper_a):
    """A constant current's command channel is that current, exactly."""
    result = simulate(paper_a, BumpRoad(), (0.5, 1.0, 1.5, 2.0), duration=0.5)
    command = result.data["damper_command"]
    assert command.attrs["units"] == "A" and "command" in command.attrs["long_name"]
    np.testing.assert_array_equal(command.values, np.tile([0.5, 1.0, 1.5, 2.0], (501, 1)))


def test_skyhook_command_is_on_off_and_the_current_follows_it_through_the_lag(paper_a):
    """Output at the controller rate: the command of sample n is the one held over
    ``(t_(n-1), t_n]``, so ``u_n = c_n + (u_(n-1) - c_n) exp(-eta T)`` (to the integrator's
    tolerance), and the current differs from the command."""
    eta = 190.0  # Spencer et al. (1997)'s command filter [1/s]
    result = simulate(lagged(paper_a, eta), BumpRoad(), duration=1.0, control=ControlLaw("skyhook"))
    command = result.data["damper_command"].values
    current = result.data["damper_current"].values
    assert set(np.unique(command)) == {0.0, I_MAX}
    decay = np.exp(-eta / RATE)
    expected = command[1:] + (current[:-1] - command[1:]) * decay
    np.testing.assert_allclose(current[1:], expected, rtol=0, atol=1e-6)
    assert np.abs(current - command).max() > 0.5


def test_slew_limited_current_steps_towards_the_on_off_command(paper_a):
    """No coil lag, a slew limit of 0.1 A per sample: the command stays on-off while the
    current moves towards it by at most 0.1 A a sample, ``u_n = u_(n-1) + clip(c_n - u_(n-1),
    -0.1, 0.1)``."""
    law = ControlLaw("skyhook", slew_rate=100.0)
    result = simulate(paper_a, ISO8608Road(seed=2), duration=1.0, control=law)
    command = result.data["damper_command"].values
    current = result.data["damper_current"].values
    assert set(np.unique(command)) == {0.0, I_MAX}
    step = np.clip(command[1:] - current[:-1], -0.1, 0.1)
    np.testing.assert_allclose(current[1:], current[:-1] + step, rtol=0, atol=1e-12)


def test_command_channel_in_a_batch_equals_single(paper_a):
    """Consistency: the batch's command channel against a single run's, bit for bit."""
    law = ControlLaw("skyhook")
    single = simulate(paper_a, BumpRoad(), duration=0.5, control=law)
    batch = simulate_batch(paper_a, [BumpRoad()] * 2, duration=0.5, control=law, workers=1)
    for c in range(2):
        np.testing.assert_array_equal(
            batch.data["damper_command"].values[c], single.data["damper_command"].values
        )


@pytest.mark.parametrize("law", ["skyhook", "constant"])
def test_quarter_car_command_channel(law):
    """The quarter car's command: the constant itself, or skyhook's on-off values (Karnopp
    et al. 1974) equal to the current without a coil lag."""
    from cargoride.presets.paper_damper import paper_prototype_damper
    from cargoride.quarter_car import simulate_quarter_car
    from cargoride.vehicle.quarter_car import QuarterCar

    car = QuarterCar(
        damper=paper_prototype_damper(), sprung_mass=250.0, unsprung_mass=40.0,
        spring_stiffness=2e4, tyre_stiffness=2e5,
    )  # fmt: skip
    data = simulate_quarter_car(car, BumpRoad(), 1.0, control=ControlLaw(law), duration=2.0)
    if law == "constant":
        np.testing.assert_array_equal(data["command"].values, 1.0)
    else:  # the initial command at t = 0; no coil lag: the current is the command held before
        assert data["command"].values[0] == 1.0
        assert set(np.unique(data["command"].values[1:])) == {0.0, I_MAX}
        np.testing.assert_array_equal(data["command"].values[1:], data["current"].values[1:])
