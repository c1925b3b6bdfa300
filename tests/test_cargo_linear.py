"""Spectra of records that are linear combinations of a few: equal to the direct computation.

A rigid pallet's items move as combinations of its heave, pitch and roll (small-angle rigid-body
kinematics, docs/cargo_metrics.md), so their Welch PSD and shock response spectra can be formed from
three transforms. The references are independent implementations applied to every item signal
on its own: ``scipy.signal.welch`` (Welch 1967) and the direct ramp-invariant SRS filter
(Smallwood 1981), one record at a time.
"""

import numpy as np
import pytest
import scipy.signal

from cargoride.cargo import spectra
from cargoride.cargo.kinematics import point_acceleration
from cargoride.cargo.linear import linear_basis
from cargoride.cargo.shock import shock_response_spectrum, shock_response_spectrum_by_scaling
from cargoride.cargo.spectra import acceleration_psd
from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.vehicle.assembly import GRAVITY

# items off the pallet's centre in x and y, at different heights, one at the centre's height
POSITIONS = np.array([[0.7, 0.3, 0.4], [-0.5, -0.25, 0.1], [0.2, -0.4, 0.25], [1.1, 0.05, 0.0]])


@pytest.fixture(scope="module")
def run():  # type: ignore[no-untyped-def]
    """Paper layout A (m1 at (0.76, -0.305), m2 at (1.76, -0.605), m3 at (-0.24, -0.005) m
    from the pallet's centre) on an ISO 8608 class-D road with independent tracks."""
    road = ISO8608Road(k=7.0, speed=12.0, seed=3)
    return simulate(paper_configuration("A"), road, 1.0, duration=5.0)


def welch(x: np.ndarray, fs: float, seconds: float = 2.0, window: str = "hann", overlap=0.5):  # type: ignore[no-untyped-def]
    nperseg = min(x.shape[-1], round(seconds * fs))
    noverlap = min(nperseg - 1, round(overlap * nperseg))
    return scipy.signal.welch(
        x / GRAVITY, fs, window=window, nperseg=nperseg, noverlap=noverlap, axis=-1
    )


def assert_close_to_each_peak(fast: np.ndarray, direct: np.ndarray, rtol: float) -> None:
    """Every spectrum equal to ``rtol`` of its own largest value (a density far below its peak
    holds the transform's rounding of the peak, in either implementation)."""
    scale = np.max(np.abs(direct), axis=-1, keepdims=True)
    assert np.all(scale > 0)
    assert np.max(np.abs(fast - direct) / scale) <= rtol


def assert_srs_equal(fast, where: tuple[int, int], direct, only: str | None = None) -> None:  # type: ignore[no-untyped-def]
    """Maximax and primary equal to 1e-12 of themselves, the residual to 1e-12 of the record's
    largest maximax: the free vibration after a record can be a few per cent of the forced
    peak (where it cancels), and its rounding is that of the forced response."""
    scale = float(np.max(direct.maximax))
    for name in (only,) if only else ("maximax", "primary", "residual"):
        ours = (fast if only else getattr(fast, name))[where]
        theirs = getattr(direct, name)
        atol = 1e-12 * scale if name == "residual" else 0.0
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=atol, err_msg=f"{name} {where}")


def test_basis_of_scalings_and_combinations() -> None:
    # the weights are known by construction of the records; 1e-12 / 1e-13: double rounding
    rng = np.random.default_rng(1)
    a, b, c = rng.standard_normal((3, 2000))
    records = np.stack([a, -2.0 * a, b, np.zeros(2000), a - 3.0 * b, c, 0.5 * c + b])
    fit = linear_basis(records)
    assert fit.basis.tolist() == [0, 2, 5]
    np.testing.assert_allclose(
        fit.weights,
        [[1, 0, 0], [-2, 0, 0], [0, 1, 0], [0, 0, 0], [1, -3, 0], [0, 0, 1], [0, 1, 0.5]],
        rtol=1e-12,
        atol=1e-12,
    )
    column, factor = fit.scaling()
    assert column.tolist() == [0, 0, 1, 0, -1, 2, -1]
    assert factor.tolist()[:4] == [1.0, -2.0, 1.0, 0.0]
    assert np.max(np.abs(fit.weights @ records[fit.basis] - records)) < 1e-13


def test_independent_records_are_their_own_basis() -> None:
    records = np.random.default_rng(2).standard_normal((5, 500))
    records[3] += 1e-9 * records[0]  # nearly, not exactly, a scaling of another: its own
    fit = linear_basis(records)
    assert fit.basis.tolist() == [0, 1, 2, 3, 4]
    np.testing.assert_array_equal(fit.weights, np.eye(5))


@pytest.mark.parametrize(
    ("seconds", "window", "overlap", "n"),
    [(2.0, "hann", 0.5, 10_001), (3.0, "boxcar", 0.25, 9_999), (1.001, "hamming", 0.6, 5_001)],
)
def test_psd_equals_scipy_welch(seconds: float, window: str, overlap: float, n: int) -> None:
    rng = np.random.default_rng(3)
    x = GRAVITY * rng.standard_normal((2, n)).cumsum(axis=-1)  # red noise: a wide range
    frequency, direct = welch(x, 1000.0, seconds, window, overlap)
    psd = acceleration_psd(x, 1000.0, segment_duration=seconds, window=window, overlap=overlap)
    np.testing.assert_array_equal(psd.frequency, frequency)
    assert_close_to_each_peak(psd.density, direct, 1e-12)


def test_psd_of_items_equals_welch_of_each_item_signal(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(4)
    pallet = rng.standard_normal((3, 10_001))  # heave, pitch, roll accelerations
    acc = point_acceleration(POSITIONS, *pallet)
    transformed = []
    original = spectra._Welch.spectra

    def counting(self, x):  # type: ignore[no-untyped-def]
        transformed.append(x.reshape(-1, x.shape[-1]).shape[0])
        return original(self, x)

    monkeypatch.setattr(spectra._Welch, "spectra", counting)
    psd = acceleration_psd(acc, 1000.0)
    assert transformed == [3]  # the pallet's three motions, not the 12 item records
    assert psd.density.shape == (4, 3, psd.frequency.size)
    for item in range(4):
        for axis in range(3):
            record = acc[item, axis]
            if not record.any():
                np.testing.assert_array_equal(psd.density[item, axis], 0.0)  # h = 0: x, y
                continue
            frequency, direct = welch(record, 1000.0)
            np.testing.assert_array_equal(psd.frequency, frequency)
            assert_close_to_each_peak(psd.density[item, axis], direct, 1e-12)


def test_srs_by_scaling_equals_the_srs_of_each_item_signal() -> None:
    rng = np.random.default_rng(5)
    pallet = rng.standard_normal((3, 3000))
    acc = point_acceleration(POSITIONS, *pallet)
    fast = shock_response_spectrum_by_scaling(acc, 1000.0)
    for item in range(4):
        for axis in range(3):
            assert_srs_equal(fast, (item, axis), shock_response_spectrum(acc[item, axis], 1e3))


def test_result_psd_grms_and_srs_equal_the_direct_ones(run) -> None:  # type: ignore[no-untyped-def]
    data = run.data
    acc = data["acc"].values
    assert np.abs(data["phi_p_acc"].values).max() > 0.01  # the tracks differ: the pallet rolls
    psd, srs = run.psd(), run.srs()
    for item in range(acc.shape[0]):
        for axis in range(3):
            frequency, direct = welch(acc[item, axis], 1000.0)
            assert_close_to_each_peak(psd["psd"].values[item, axis], direct, 1e-12)
            one = shock_response_spectrum(acc[item, axis] / GRAVITY, 1000.0)
            for name in ("maximax", "primary", "residual"):
                assert_srs_equal(srs[name].values, (item, axis), one, name)
    band = (frequency >= 1.0) & (frequency <= 200.0)
    # Grms = sqrt(sum of the Welch PSD over 1-200 Hz x df), df = 1 / (2 s segments) = 0.5 Hz
    direct_grms = np.sqrt(welch(acc, 1000.0)[1][..., band].sum(axis=-1) * 0.5)
    np.testing.assert_allclose(run.grms().values, direct_grms, rtol=1e-12)
    metrics = run.metrics()
    for k, axis in enumerate("xyz"):
        np.testing.assert_allclose(metrics[f"grms_{axis}"].values, direct_grms[:, k], rtol=1e-12)


def test_a_record_with_nan_is_its_own_basis_and_its_spectra_are_nan() -> None:
    rng = np.random.default_rng(6)
    a = rng.standard_normal(3000)
    records = np.stack([np.full(3000, np.nan), a, 2.0 * a])
    fit = linear_basis(records)
    assert fit.basis.tolist() == [0, 1]
    np.testing.assert_array_equal(fit.weights, [[1, 0], [0, 1], [0, 2]])
    psd = acceleration_psd(records, 1000.0)
    assert np.isnan(psd.density[0]).all() and np.isfinite(psd.density[1:]).all()
    srs = shock_response_spectrum_by_scaling(records, 1000.0)
    # the SRS is linear in the record: twice the record, twice its maximax
    np.testing.assert_allclose(srs.maximax[2], 2.0 * srs.maximax[1], rtol=1e-15)


def test_all_zero_records_have_zero_spectra() -> None:
    zeros = np.zeros((2, 3, 4000))
    fit = linear_basis(zeros.reshape(6, -1))
    assert fit.basis.size == 0 and fit.scaling()[0].tolist() == [-1] * 6
    np.testing.assert_array_equal(acceleration_psd(zeros, 1000.0).density, 0.0)
    np.testing.assert_array_equal(shock_response_spectrum_by_scaling(zeros, 1000.0).maximax, 0.0)


def test_a_basis_found_before_gives_the_same_spectra_and_must_fit_the_records() -> None:
    """Consistency: a given basis and a found one give bit-identical spectra."""
    rng = np.random.default_rng(7)
    acc = point_acceleration(POSITIONS, *rng.standard_normal((3, 4000)))
    fit = linear_basis(acc.reshape(-1, 4000) / GRAVITY)
    psd = acceleration_psd(acc, 1000.0)
    np.testing.assert_array_equal(acceleration_psd(acc, 1000.0, basis=fit).density, psd.density)
    srs = shock_response_spectrum_by_scaling(acc / GRAVITY, 1000.0)
    again = shock_response_spectrum_by_scaling(acc / GRAVITY, 1000.0, basis=fit)
    np.testing.assert_array_equal(again.maximax, srs.maximax)
    with pytest.raises(InputError, match="basis"):
        acceleration_psd(acc[:2], 1000.0, basis=fit)  # 6 records, a basis of 12
