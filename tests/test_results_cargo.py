"""The cargo items' three-axis accelerations and cargo metrics of a Result (MODEL.md §7)."""

import numpy as np
import pytest

from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.simulate import simulate


@pytest.fixture(scope="module")
def layout_c():  # type: ignore[no-untyped-def]
    """m5 alone (1200 kg, a 1 m high box at the centre) on the 321 kg frame, over a bump."""
    return simulate(paper_configuration("C", geometry="layout"), BumpRoad(), 0.5, duration=3.0)


def test_item_longitudinal_acceleration_is_h_times_pitch_acceleration(layout_c) -> None:  # type: ignore[no-untyped-def]
    # Hand computation (MODEL.md §2, §7): the frame's plate is in the deck plane, the box centre
    # 0.5 m above it, so the loaded pallet's centre of mass is 1200 * 0.5 / 1521 m above the
    # deck and the item's centre h = 0.5 - 600 / 1521 m above it; a_x = h theta_p''.
    h = 0.5 - 1200.0 * 0.5 / (1200.0 + 321.0)
    data = layout_c.data
    acc = data["acc"].sel(cargo_item="m5")
    theta_dd, phi_dd = data["theta_p_acc"].values, data["phi_p_acc"].values
    assert np.abs(theta_dd).max() > 0.1  # the bump pitches the pallet
    np.testing.assert_allclose(acc.sel(axis="x").values, h * theta_dd, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(acc.sel(axis="y").values, -h * phi_dd, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(
        acc.sel(axis="z").values, data["item_acceleration"].sel(cargo_item="m5").values
    )
    assert data["acc"].dims == ("cargo_item", "axis", "time")
    assert data["acc"].attrs["units"] == "m/s^2"
