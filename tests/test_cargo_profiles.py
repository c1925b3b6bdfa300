"""Standard test profiles as data, the profile file format, band margins and test time."""

from pathlib import Path

import numpy as np
import pytest

from cargoride.cargo.fatigue import fatigue_spectra_from_psd
from cargoride.cargo.profiles import (
    band_margins,
    equivalent_test_time,
    load_profile,
    standard_profile,
    standard_profiles,
)
from cargoride.cargo.spectra import Psd
from cargoride.errors import InputError, UnknownNameError

# MIL-STD-810H Method 514.8 Annex A, common carrier, printed overall levels [g]
MIL_810H = {"vertical": 1.08, "lateral": 0.21, "longitudinal": 0.76, "envelope": 1.17}
# ASTM D4169 (pre-2016 editions) truck, assurance levels I / II / III [g]
D4169 = {1: 0.73, 2: 0.52, 3: 0.37}


def test_shipped_profiles() -> None:
    assert standard_profiles() == [
        "astm_d4169_truck_level_1",
        "astm_d4169_truck_level_2",
        "astm_d4169_truck_level_3",
        "mil_std_810g_common_carrier",
        "mil_std_810h_common_carrier",
    ]


@pytest.mark.parametrize(("axis", "printed"), MIL_810H.items())
def test_mil_std_810h_grms_matches_printed_levels(axis: str, printed: float) -> None:
    p = standard_profile("mil_std_810h_common_carrier")
    assert p.verified and p.distance == 1609e3
    assert p.axes[axis].duration == 3600.0
    assert abs(p.axes[axis].grms - printed) <= 0.005  # printed to two decimals


def test_mil_std_810g_is_810h_from_10_hz() -> None:
    g, h = (
        standard_profile("mil_std_810g_common_carrier"),
        standard_profile("mil_std_810h_common_carrier"),
    )
    assert abs(g.axes["vertical"].grms - 1.04) <= 0.005  # MIL-STD-810G: vertical 1.04 Grms
    f = np.geomspace(10.0, 500.0, 500)
    for axis in MIL_810H:
        assert g.axes[axis].frequency[0] == 10.0
        np.testing.assert_allclose(
            g.axes[axis].density_at(f), h.axes[axis].density_at(f), rtol=1e-12
        )


@pytest.mark.parametrize(("level", "printed"), D4169.items())
def test_astm_d4169_grms_matches_printed_levels(level: int, printed: float) -> None:
    p = standard_profile(f"astm_d4169_truck_level_{level}")
    assert not p.verified and "UNVERIFIED" in p.notes
    # level II's breakpoints integrate to 0.517 (ASTM D4169); I and III are its shape scaled by the
    # printed levels' ratio squared, so all three are 0.6 % below their printed levels
    assert p.axes["vertical"].grms == pytest.approx(printed, rel=7e-3)
    assert p.for_axis("vertical") is p.axes["vertical"]


def test_d4169_levels_are_one_shape() -> None:
    two = standard_profile("astm_d4169_truck_level_2").axes["vertical"]
    for level in (1, 3):
        other = standard_profile(f"astm_d4169_truck_level_{level}").axes["vertical"]
        np.testing.assert_array_equal(other.frequency, two.frequency)
        # the printed levels' ratio squared, stored to six digits (1.97078 for level I): 1e-5
        np.testing.assert_allclose(
            other.density / two.density, (D4169[level] / 0.52) ** 2, rtol=1e-5
        )


def test_envelope_stands_for_every_axis() -> None:
    p = standard_profile("mil_std_810h_common_carrier")
    assert p.for_axis("lateral") is p.axes["lateral"]
    q = standard_profile("astm_d4169_truck_level_2")
    with pytest.raises(UnknownNameError, match="lateral"):
        q.for_axis("lateral")


GOOD = """
name = "test"
source = "here"
[axes.vertical]
breakpoints = [[1.0, 0.01], [10.0, 0.01]]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "p.toml"
    path.write_text(text)
    return path


def test_user_profile_loads(tmp_path: Path) -> None:
    p = load_profile(write(tmp_path, GOOD))
    assert p.axes["vertical"].grms == pytest.approx(np.sqrt(0.09))  # flat: G (f2 - f1) = 0.01 * 9
    assert p.axes["vertical"].duration is None and not p.verified


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (GOOD.replace("source", "sorce"), "sorce.*did you mean 'source'"),
        (GOOD.replace("[axes.vertical]", "[axes.verticle]"), "verticle.*did you mean 'vertical'"),
        (GOOD.replace("[10.0, 0.01]", "[0.5, 0.01]"), r"breakpoints\[1\] frequency = 0.5.*above"),
        (GOOD.replace("[10.0, 0.01]", "[10.0, -0.01]"), r"breakpoints\[1\] density = -0.01"),
        (GOOD.replace("[10.0, 0.01]]", "[10.0, 0.01]]\ngrms = 0.5"), "grms = 0.5.*0.3 Grms"),
        (GOOD.replace("[[1.0, 0.01], ", "["), "breakpoints.*at least two"),
        (GOOD.replace('name = "test"', "name = 3"), "name = 3"),
        (GOOD + "duration_minutes = 0\n", "duration_minutes = 0"),
        ("name = ", "valid TOML"),
    ],
)
def test_profile_file_errors_name_file_field_value(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(InputError, match=message) as error:
        load_profile(path)
    assert str(path) in str(error.value)


def test_unknown_profile_suggests() -> None:
    with pytest.raises(UnknownNameError, match="mil_std_810h_common_carrier"):
        standard_profile("mil_std_810h_common_carier")


def test_band_margins_of_a_psd_10_db_below_the_profile() -> None:
    p = standard_profile("mil_std_810h_common_carrier").axes["longitudinal"]
    f = np.arange(0.0, 600.0, 0.125)
    m = band_margins(Psd(f, p.density_at(f) / 10.0, 0.125, 1), p)
    # one-third-octave base-10 centres 10^(n/10) Hz (IEC 61260-1): the first whole band above 5 Hz
    assert m.centre[0] == pytest.approx(10**0.8)
    # bins sample the profile at their centres: within a few hundredths of a dB, except the
    # band holding the 120-121 Hz step (a 0.125 Hz bin straddles it)
    step = (m.low < 121) & (m.high > 120)
    np.testing.assert_allclose(m.margin_db[~step], 10.0, atol=0.05)
    assert m.worst_db == pytest.approx(np.min(m.margin_db))
    two = band_margins(Psd(f, np.stack([p.density_at(f), p.density_at(f) * 2]), 0.125, 1), p)
    assert two.margin_db.shape == (2, m.centre.size)
    # twice the density is 10 log10(2) dB less margin, in every band
    np.testing.assert_allclose(two.margin_db[0] - two.margin_db[1], 10 * np.log10(2), atol=1e-9)


def test_equivalent_test_time_scales_with_route_and_level() -> None:
    p = standard_profile("mil_std_810h_common_carrier").axes["vertical"]
    f = np.geomspace(p.frequency[0], p.frequency[-1], 4000)
    fn = np.geomspace(5.0, 400.0, 20)
    b = 5.0
    hour = fatigue_spectra_from_psd(f, p.density_at(f), fn, 3600.0, b=b)
    same = equivalent_test_time(hour, 1609e3, 1609e3, p)
    assert same.duration == pytest.approx(3600.0, rel=1e-9)  # the test's own hour
    # Miner's rule: damage is linear in exposure, so twice the route is twice the test time
    assert equivalent_test_time(hour, 1609e3, 2 * 1609e3, p).duration == pytest.approx(7200.0)
    # a trip 3 dB above the profile: damage grows as G^(b/2), the test time with it
    loud = fatigue_spectra_from_psd(f, 2 * p.density_at(f), fn, 3600.0, b=b)
    t = equivalent_test_time(loud, 1609e3, 1609e3, p)
    assert t.duration == pytest.approx(3600.0 * 2 ** (b / 2), rel=1e-9)
    assert t.per_frequency.shape == (20,)


def test_equivalent_test_time_needs_frequencies_inside_the_profile() -> None:
    p = standard_profile("mil_std_810h_common_carrier").axes["vertical"]
    low = fatigue_spectra_from_psd(np.array([0.0, 10.0]), np.ones(2), np.array([1.0, 2.0]), 1.0)
    with pytest.raises(InputError, match="inside the profile"):
        equivalent_test_time(low, 1.0, 1.0, p)
