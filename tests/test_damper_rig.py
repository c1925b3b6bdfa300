"""The virtual UTM: the programme of the paper (§2), noise, offset, delay, CSV output."""

import numpy as np
import pytest

from cargoride.damper.record_files import read_records
from cargoride.damper.rig import (
    PAPER_AMPLITUDE,
    PAPER_CURRENTS,
    PAPER_FREQUENCIES,
    record_file_name,
    run_programme,
    run_test,
    write_records,
)
from cargoride.damper.spencer import harmonic_force
from cargoride.errors import InputError
from cargoride.presets.paper_damper import paper_reference_damper
from cargoride.presets.spencer1997 import spencer1997


@pytest.fixture(scope="module")
def damper():
    return paper_reference_damper()


def test_a_test_is_the_prescribed_sinusoid(damper):
    """The seed paper's (§2) test: ``x = A sin(2 pi f t)`` at 0.5 Hz, +-15 mm, written out."""
    r = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0, cycles=3.0, sample_rate=200.0)
    assert r.time.size == 1201
    assert r.cycles == pytest.approx(3.0)
    np.testing.assert_allclose(r.displacement, 0.015 * np.sin(np.pi * r.time), atol=1e-15)
    assert r.amplitude == 0.015
    assert (r.current, r.frequency) == (1.0, 0.5)
    r.check()


def test_noise_free_force_matches_the_model(damper):
    """Consistency check: the rig's force against ``harmonic_force`` (two integrations of
    Spencer et al. 1997 eqs. 2-4), to 0.1 % of the peak."""
    r = run_test(damper, 0.5, PAPER_AMPLITUDE, 2.0, cycles=2.0, sample_rate=400.0)
    t, _, _, f = harmonic_force(damper, 0.5, 0.015, 2.0, cycles=2.0, sample_rate=400.0)
    # harmonic_force's fixed 4 substeps are coarse in the first samples; compare after them.
    np.testing.assert_allclose(r.force[10:], f[10:], rtol=0, atol=1e-3 * np.max(np.abs(f)))


def test_noise_offset_and_delay(damper):
    clean = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0)
    noisy = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0, relative_noise=0.01, noise_std=0.0, seed=1)
    residual = noisy.force - clean.force
    # relative_noise is the std over the peak force by definition; 1200 samples: the sample
    # std's relative error is 1/sqrt(2 N) = 2 % (rel=0.1 is 5 sigma), the mean's std/sqrt(N)
    assert np.std(residual) == pytest.approx(0.01 * np.max(np.abs(clean.force)), rel=0.1)
    assert abs(np.mean(residual)) < 0.1 * np.std(residual)
    again = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0, relative_noise=0.01, seed=1)
    np.testing.assert_array_equal(again.force, noisy.force)
    shifted = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0, force_offset=50.0)
    np.testing.assert_allclose(shifted.force - clean.force, 50.0)
    late = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0, force_delay=0.05)  # 10 samples at 200 Hz
    np.testing.assert_allclose(late.force[10:], clean.force[:-10], rtol=0, atol=1e-6)
    assert late.metadata["force_delay"] == "0.05 s"


def test_programme_of_the_paper(damper, tmp_path):
    records = run_programme(damper, relative_noise=0.01, seed=0, cycles=2.0, sample_rate=100.0)
    assert len(records) == len(PAPER_FREQUENCIES) * len(PAPER_CURRENTS) == 10
    assert sorted({(r.frequency, r.current) for r in records}) == sorted(
        (f, i) for f in PAPER_FREQUENCIES for i in PAPER_CURRENTS
    )
    paths = write_records(records, tmp_path / "records")
    assert paths[0].name == record_file_name(records[0]) == "record_0.25Hz_0A.csv"
    back = read_records(paths)
    for a, b in zip(records, back, strict=True):
        assert (a.frequency, a.current) == (b.frequency, b.current)
        np.testing.assert_allclose(a.force, b.force, rtol=1e-8)
    with pytest.raises(InputError, match="overwrite"):
        write_records(records, tmp_path / "records")
    write_records(records, tmp_path / "records", overwrite=True)


def test_bad_settings_are_rejected(damper):
    with pytest.raises(InputError, match="sample_rate"):
        run_test(damper, 5.0, PAPER_AMPLITUDE, 0.0, sample_rate=50.0)
    with pytest.raises(InputError, match="current"):
        run_test(damper, 0.5, PAPER_AMPLITUDE, 3.0)
    with pytest.raises(InputError, match="frequency"):
        run_test(damper, -1.0, PAPER_AMPLITUDE, 0.0)


def test_voltage_damper_on_the_rig():
    # Spencer, Dyke, Sain & Carlson 1997 (J. Eng. Mech. 123(3)): their damper, 2.5 Hz, +-1.5 cm;
    # every loop dissipates energy.
    r = run_test(spencer1997(), 2.5, PAPER_AMPLITUDE, 1.5, sample_rate=1000.0)
    assert np.all(r.check().cycle_energies() > 0)


def test_any_force_model_runs_on_the_rig():
    def viscous(time, displacement, velocity, current):
        """A 1000 N s/m dashpot."""
        return 1000.0 * velocity

    r = run_test(viscous, 0.5, PAPER_AMPLITUDE, 0.0)
    # closed form: F = c A w cos(w t) with w = 2 pi 0.5 Hz
    np.testing.assert_allclose(r.force, 1000.0 * 0.015 * np.pi * np.cos(np.pi * r.time))
    assert r.metadata["damper"] == "A 1000 N s/m dashpot."
    with pytest.raises(InputError, match="damper model output"):
        run_test(lambda t, x, v, i: np.ones(3), 0.5, PAPER_AMPLITUDE, 0.0)
