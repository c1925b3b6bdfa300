"""The cargo items' three-axis accelerations and cargo metrics (docs/cargo_metrics.md)."""

import dataclasses

import numpy as np
import pytest
import xarray as xr

from cargoride.batch import simulate_batch
from cargoride.errors import InputError
from cargoride.item_metrics import CargoOptions
from cargoride.metrics import HISTORY_METRICS
from cargoride.presets.paper import M5, paper_configuration
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.scenario import load_scenario
from cargoride.simulation import simulate


@pytest.fixture(scope="module")
def layout_c():  # type: ignore[no-untyped-def]
    """m5 alone (1200 kg, a 1 m high box at the centre) on the 321 kg frame, over a bump."""
    return simulate(paper_configuration("C", geometry="layout"), BumpRoad(), 0.5, duration=3.0)


def test_item_longitudinal_acceleration_is_h_times_pitch_acceleration(layout_c) -> None:  # type: ignore[no-untyped-def]
    # Hand computation (docs/cargo_metrics.md): the frame's plate is in the deck plane, the
    # box centre 0.5 m above it, so the loaded pallet's centre of mass is 1200 * 0.5 / 1521 m
    # above the deck and the item's centre h = 0.5 - 600 / 1521 m above it; a_x = h theta_p''.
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


def test_batch_with_histories_and_single_run_give_identical_cargo_metrics() -> None:
    # Consistency, bit for bit: both reduce the same histories with the registry's definitions; the
    # metrics-only batch leaves the history metrics (the band-limited Grms, which needs the
    # Welch PSD) out (cargoride.metrics, slot None).
    configs = [paper_configuration("A"), paper_configuration("C")]
    batch = simulate_batch(configs, BumpRoad(), 0.5, duration=3.0, channels=None, workers=1)
    names = [m.name for m in HISTORY_METRICS]
    assert names == [f"grms_{a}" for a in ("x", "y", "z")]
    for case, config in enumerate(configs):
        single = simulate(config, BumpRoad(), 0.5, duration=3.0)
        one, own = batch.metrics(case), single.metrics()
        for name in names:  # the batch's cargo_item axis is the union of its cases' items
            xr.testing.assert_identical(one[name].sel(cargo_item=own["cargo_item"]), own[name])
        cargo = single.cargo_metrics()
        for axis in ("x", "y", "z"):
            np.testing.assert_array_equal(
                cargo["peak_g"].sel(axis=axis).values, own[f"peak_g_{axis}"].values
            )
            compiled = one[f"peak_g_{axis}"].sel(cargo_item=own["cargo_item"]).values
            np.testing.assert_allclose(compiled, own[f"peak_g_{axis}"].values, rtol=1e-12)
            np.testing.assert_allclose(  # Welch over (item, axis) at once: equal to rounding
                cargo["grms"].sel(axis=axis).values,
                single.metrics()[f"grms_{axis}"].values,
                rtol=1e-12,
            )
    only = simulate_batch(configs, BumpRoad(), 0.5, duration=3.0, channels="metrics", workers=1)
    assert not set(names) & set(only.data.data_vars)


def test_metrics_only_batch_gives_each_items_peak_and_rms_g_of_its_history() -> None:
    # The compiled pass (its own row sums, running peaks and sums of squares) against numpy on
    # the history of the same case: max |a| / g and sqrt(mean a^2) / g, g = 9.80665 m/s^2
    # (CGPM 1901), for three items of layout A on a rough road (ISO 8608 class C), which pitches
    # and rolls the pallet: all three axes are non-zero.
    config, road = paper_configuration("A", geometry="layout"), ISO8608Road(seed=11)
    only = simulate_batch(config, [road], 0.5, duration=2.0, channels="metrics", workers=1)
    acc = simulate(config, road, 0.5, duration=2.0).data["acc"]
    for axis in ("x", "y", "z"):
        values = acc.sel(axis=axis).values  # (cargo_item, time)
        assert np.all(np.abs(values).max(axis=1) > 1e-3)
        for name, expected in (
            (f"peak_g_{axis}", np.abs(values).max(axis=1) / 9.80665),
            (f"rms_g_{axis}", np.sqrt(np.mean(values**2, axis=1)) / 9.80665),
        ):
            got = only.data[name].isel(case=0).sel(cargo_item=acc["cargo_item"]).values
            np.testing.assert_allclose(got, expected, rtol=1e-12, err_msg=name)
            assert only.data[name].attrs["units"] == "g"


def test_peak_g_is_the_peak_acceleration_over_standard_gravity(layout_c) -> None:  # type: ignore[no-untyped-def]
    # g = 9.80665 m/s^2 exactly (CGPM 1901); the z axis is the vertical item acceleration.
    m = layout_c.cargo_metrics()
    vertical = layout_c.data["item_acceleration"].sel(cargo_item="m5").values
    assert float(m["peak_g"].sel(cargo_item="m5", axis="z")) == np.max(np.abs(vertical)) / 9.80665
    assert m["peak_g"].attrs["units"] == m["grms"].attrs["units"] == "g"


def test_fragility_verdict_and_margin_against_the_peak() -> None:
    # Fragility just below and just above the unpackaged item's own vertical peak.
    base = simulate(paper_configuration("C"), BumpRoad(), 0.5, duration=3.0).cargo_metrics()
    peak_z = float(base["peak_g"].sel(cargo_item="m5", axis="z"))
    for factor, verdict in ((0.9, "exceeded"), (1.1, "within")):
        m5 = dataclasses.replace(M5, fragility=factor * peak_z)
        config = dataclasses.replace(paper_configuration("C"), cargo=(m5,))
        m = simulate(config, BumpRoad(), 0.5, duration=3.0).cargo_metrics()
        assert m["fragility_verdict"].sel(cargo_item="m5", axis="z").item() == verdict
        margin = float(m["fragility_margin"].sel(cargo_item="m5", axis="z"))
        assert margin == pytest.approx((factor - 1.0) * peak_z, rel=1e-12)


def test_a_stiff_cushion_transmits_the_base_motion() -> None:
    # Base-excited SDOF transmissibility -> 1 for forcing far below f_n (Harris' Shock and
    # Vibration Handbook, ch. 2): on a 400 Hz cushion the product moves with the pallet, whose
    # bump response lies below 30 Hz; to 2 % at the peak (T = sqrt((1 + (2 zeta r)^2) /
    # ((1 - r^2)^2 + (2 zeta r)^2)) is 1.006 at r = 30 / 400, zeta = 0.1). A product without
    # its cushion would pass too: the cushion's own closed forms are in test_cargo_packaging.
    m5 = dataclasses.replace(M5, cushion_frequency=400.0, cushion_damping=0.1)
    config = dataclasses.replace(paper_configuration("C"), cargo=(m5,))
    m = simulate(config, BumpRoad(), 0.5, duration=3.0).cargo_metrics()
    product = float(m["product_peak_g"].sel(cargo_item="m5", axis="z"))
    assert product == pytest.approx(float(m["peak_g"].sel(cargo_item="m5", axis="z")), rel=0.02)


def test_profile_margin_is_the_worst_band_margin() -> None:
    # A trip 10 dB below MIL-STD-810H's vertical plateau everywhere would give +10 dB; here the
    # check is the definition: the worst of cargoride.cargo.profiles.band_margins per axis.
    from cargoride.cargo.profiles import band_margins, standard_profile
    from cargoride.cargo.spectra import Psd

    result = simulate(paper_configuration("C"), BumpRoad(), 0.5, duration=3.0)
    name = "mil_std_810h_common_carrier"
    m = result.cargo_metrics(CargoOptions(profile=name))
    psd = result.psd()
    one = psd["psd"].sel(cargo_item="m5", axis="z").values
    expected = band_margins(
        Psd(psd["frequency"].values, one, psd.attrs["resolution"], psd.attrs["averages"]),
        standard_profile(name).for_axis("vertical"),
    ).worst_db
    assert float(m["profile_margin"].sel(cargo_item="m5", axis="z")) == expected
    assert m["profile_margin"].attrs["units"] == "dB"


def test_psd_integral_is_the_variance() -> None:
    # Parseval for one boxcar segment (the periodogram): sum(PSD) * df = the variance of the
    # segment, the 4000 samples of a 4 s segment at 1 kHz (the record has 4001).
    result = simulate(paper_configuration("C"), BumpRoad(), 0.5, duration=4.0)
    psd = result.psd(CargoOptions(segment_duration=4.0, window="boxcar"))
    z = result.data["acc"].sel(cargo_item="m5", axis="z").values[:4000] / 9.80665
    power = float(psd["psd"].sel(cargo_item="m5", axis="z").sum()) * psd.attrs["resolution"]
    assert power == pytest.approx(np.var(z), rel=1e-9)
    assert psd["psd"].attrs["units"] == "g^2/Hz"


@pytest.mark.parametrize(
    "options, field",
    [
        ({"band": (200.0, 1.0)}, "cargo.band"),
        ({"segment_duration": 0.0}, "cargo.segment_duration"),
        ({"overlap": 1.0}, "cargo.overlap"),
        ({"window": "no-such-window"}, "window"),
        ({"q": 0.5}, "cargo.q"),
        ({"profile": "no_such_profile"}, "profile"),
    ],
)
def test_bad_cargo_options_are_refused(options, field) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError) as error:
        CargoOptions(**options)
    assert field in str(error.value)


def _scenario_error(tmp_path, text: str) -> InputError:  # type: ignore[no-untyped-def]
    path = tmp_path / "trip.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as error:
        scenario = load_scenario(path)
        scenario.configuration()
        scenario.cargo_options()
    assert "trip.toml" in str(error.value)  # the file is named
    return error.value


@pytest.mark.parametrize(
    "text, field, allowed",
    [
        ("[cargo]\nprofile = 'mil_std_810x'\n", "profile", "mil_std_810h_common_carrier"),
        ("[cargo]\nband = [200.0, 1.0]\n", "cargo.band", "low < high"),
        ("[cargo]\nsegment_duration = -2.0\n", "cargo.segment_duration", "> 0"),
        ("[cargo]\nbandd = [1.0, 2.0]\n", "cargo", "did you mean 'band'"),
        (
            "[vehicle]\ncargo = [{name = 'tv', mass = 30.0, fragility = -1.0}]\n",
            "cargo item 'tv' fragility",
            "(0, 10000] g",
        ),
        (
            "[vehicle]\ncargo = [{name = 'tv', mass = 30.0, cushion_frequency = 8.0}]\n",
            "cargo item 'tv' cushion",
            "both cushion_frequency",
        ),
        (
            "[vehicle]\ncargo = [{name = 'tv', mass = 30.0, cushion_frequency = 8.0, "
            "cushion_damping = 1.5}]\n",
            "cargo item 'tv' cushion_damping",
            "(0, 1)",
        ),
    ],
)
def test_bad_cargo_tables_name_file_field_value_and_what_is_allowed(
    tmp_path, text, field, allowed
) -> None:  # type: ignore[no-untyped-def]
    error = _scenario_error(tmp_path, text)
    assert field in error.field and allowed in error.allowed


def test_cargo_table_and_item_packaging_reach_the_metrics(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # A profile file next to the scenario (a copy of the shipped ASTM D4169 assurance level II).
    from cargoride.cargo.profiles import _shipped

    profile = tmp_path / "lab.toml"
    profile.write_text(_shipped()["astm_d4169_truck_level_2"].read_text(), encoding="utf-8")
    path = tmp_path / "trip.toml"
    path.write_text(
        "duration = 2.0\n[vehicle]\ncargo = [{name = 'tv', mass = 300.0, height = 0.8, "
        "fragility = 0.01, cushion_frequency = 12.0, cushion_damping = 0.2}]\n"
        "[cargo]\nprofile = 'lab.toml'\nband = [2.0, 100.0]\nsegment_duration = 1.0\n",
        encoding="utf-8",
    )
    scenario = load_scenario(path)
    options = scenario.cargo_options()
    assert options.profile == str(profile) and options.band == (2.0, 100.0)
    m = scenario.run().cargo_metrics(options)
    assert m.attrs["resolution"] == 1.0 and "ASTM D4169" in m.attrs["profile"]
    assert m["fragility_verdict"].sel(cargo_item="tv", axis="z").item() == "exceeded"
    assert {"product_peak_g", "fragility_margin", "profile_margin"} <= set(m.data_vars)
    margin = m["profile_margin"].sel(cargo_item="tv")
    assert np.isnan(margin.sel(axis="x")) and np.isfinite(margin.sel(axis="z"))  # vertical only


def test_resolution_warning_when_coarser_than_the_first_pallet_mode() -> None:
    # Layout A's lowest pallet-dominated mode (dampers removed) is its heave near 0.5 Hz: a 1 s
    # segment (1 Hz bins) cannot resolve it, an 8 s segment (0.125 Hz) can. The bounds: the
    # three-mass heave chain of paper Table 3 (4 x 225 kg wheels on 4 x 75 kN/m, 1800 kg
    # chassis on 4 x 25 kN/m, 2621 kg on 4 x 25 kN/m) has its lowest mode at 0.57 Hz.
    from cargoride.item_metrics import resolution_warning
    from cargoride.vehicle.assembly import build_model

    model = build_model(paper_configuration("A"))
    modes = model.modes("removed")
    first = min(
        f
        for f, c in zip(modes.frequencies, modes.dominant_coordinate(), strict=True)
        if c[-2:] == "_p"
    )
    assert 0.3 < first < 1.0
    message = resolution_warning(1.0, model)
    assert message is not None and f"{first:.3g} Hz" in message
    assert resolution_warning(0.125, model) is None
