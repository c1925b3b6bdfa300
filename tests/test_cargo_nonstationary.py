"""Moving-RMS distribution and kurtosis."""

import numpy as np
import pytest

from cargoride.cargo.nonstationary import kurtosis, moving_rms
from cargoride.errors import InputError
from cargoride.vehicle.assembly import GRAVITY


def test_kurtosis_of_a_sine_and_of_gaussian_noise() -> None:
    t = np.arange(4000) / 1000.0
    # whole cycles: mean sin^4 / (mean sin^2)^2 = (3/8) / (1/4) = 1.5
    assert kurtosis(np.sin(2 * np.pi * 5.0 * t)) == pytest.approx(1.5, rel=1e-12)
    # Gaussian: 3, with standard error sqrt(24 / n)
    x = np.random.default_rng(8).standard_normal(200_000)
    assert kurtosis(x) == pytest.approx(3.0, abs=4 * np.sqrt(24 / x.size))


def test_bursts_raise_the_kurtosis_and_widen_the_rms_distribution() -> None:
    rng = np.random.default_rng(9)
    fs = 500.0
    quiet = rng.standard_normal(int(200 * fs))
    bursty = quiet * np.where((np.arange(quiet.size) // int(5 * fs)) % 10 == 0, 4.0, 1.0)
    for x in (quiet, bursty):
        m = moving_rms(GRAVITY * x, fs, window=1.0)
        assert m.rms.shape == (200,)
    mq = moving_rms(GRAVITY * quiet, fs)
    mb = moving_rms(GRAVITY * bursty, fs)
    # a Gaussian mixture, 10 % at variance 16 and 90 % at 1: kurtosis 3 (0.1 * 256 + 0.9) /
    # (0.1 * 16 + 0.9)^2 = 12.7, 4.2 times the Gaussian's 3
    assert kurtosis(bursty) > 2 * kurtosis(quiet)
    # the bursts are 10 % of the time at 4x: the 95th percentile sits in them. A 500-sample
    # window's RMS of Gaussian noise scatters by 1 / sqrt(2 n) = 3 %, so its 95th percentile
    # lies ~1.645 x 3 % = 5 % above the level, inside the 10 %
    assert mb.distribution[-2] == pytest.approx(4.0, rel=0.1)
    assert mq.distribution[-2] == pytest.approx(1.0, rel=0.1)


def test_moving_rms_of_a_sine_windows_and_overlap() -> None:
    fs = 1000.0
    t = np.arange(10_000) / fs
    m = moving_rms(GRAVITY * 2.0 * np.sin(2 * np.pi * 4.0 * t), fs, window=0.5, overlap=0.5)
    assert m.rms.size == 39  # (10 s - 0.5 s) / 0.25 s + 1 windows
    # each window holds two whole cycles of 4 Hz: the RMS of A sin is A / sqrt 2 = sqrt 2 g
    np.testing.assert_allclose(m.rms, np.sqrt(2.0), rtol=1e-10)
    np.testing.assert_allclose(m.time[:2], [0.25, 0.5])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"window": 20.0}, "window"),
        ({"overlap": -0.1}, "overlap"),
        ({"percentiles": (101,)}, "perc"),
    ],
)
def test_input_errors(kwargs: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        moving_rms(np.zeros(1000), 100.0, **kwargs)
