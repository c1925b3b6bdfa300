"""Test records: CSV and .mat import, units, sign conventions, and the record's own checks."""

import numpy as np
import pytest
from scipy.io import savemat

from cargoride.damper.record_files import (
    read_csv,
    read_mat,
    read_record,
    read_records,
    write_csv,
)
from cargoride.damper.records import TestRecord, smooth_velocity
from cargoride.damper.rig import PAPER_AMPLITUDE, run_test
from cargoride.errors import InputError, UnknownNameError
from cargoride.presets.paper_damper import paper_reference_damper


@pytest.fixture(scope="module")
def record():
    return run_test(
        paper_reference_damper(), 0.5, PAPER_AMPLITUDE, 1.0, relative_noise=0.01, seed=3
    )


def _plain_csv(path, header, rows, comments=()):
    lines = [f"# {c}" for c in comments] + [",".join(header)]
    lines += [",".join(f"{v:.10g}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_csv_round_trip(tmp_path, record):
    path = write_csv(record, tmp_path / "r.csv")
    back = read_csv(path)
    np.testing.assert_allclose(back.time, record.time)
    np.testing.assert_allclose(back.displacement, record.displacement, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(back.force, record.force, rtol=1e-9)
    assert (back.current, back.frequency) == (1.0, 0.5)
    assert back.amplitude == pytest.approx(0.015)
    assert back.metadata["force_positive"] == "tension"
    assert back.velocity_source == "savitzky-golay"


def test_savitzky_golay_velocity_of_a_sine():
    """The closed-form derivative ``A w cos(w t)`` of the sine, to 1e-4 of its peak (the
    polynomial filter's bias on a slow, noise-free sine at 400 samples a cycle)."""
    t = np.arange(0, 6.0, 1 / 200)
    w = 2 * np.pi * 0.5
    v = smooth_velocity(t, 0.015 * np.sin(w * t), 0.5)
    np.testing.assert_allclose(v, 0.015 * w * np.cos(w * t), atol=1e-4 * 0.015 * w)


def test_current_and_frequency_from_the_file_name(tmp_path, record):
    rows = np.column_stack([record.time, record.displacement, record.force])
    for name, current, frequency in (
        ("damper_0.25Hz_1.5A.csv", 1.5, 0.25),
        ("test-f0p5hz-I500mA.csv", 0.5, 0.5),
    ):
        path = _plain_csv(tmp_path / name, ["time", "displacement", "force"], rows)
        r = read_csv(path, check=False)
        assert (r.current, r.frequency) == (current, frequency)
    path = _plain_csv(tmp_path / "anonymous.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(InputError, match=r"anonymous.csv.*frequency.*file name"):
        read_csv(path)
    r = read_csv(path, current=1.0, frequency=0.5)
    assert r.cycles == pytest.approx(3.0)


def test_column_mapping_units_and_signs(tmp_path, record):
    rows = np.column_stack([1e3 * record.time, -1e3 * record.displacement, -1e-3 * record.force])
    path = _plain_csv(
        tmp_path / "utm.csv",
        ["t_ms", "pos (mm)", "Load [kN]"],
        rows,
        comments=("frequency = 0.5 Hz", "current = 1000 mA", "displacement_positive: compression",
                  "force_positive = compression"),
    )  # fmt: skip
    r = read_csv(path, columns={"time": "t_ms", "displacement": "pos"}, units={"time": "ms"})
    np.testing.assert_allclose(r.time, record.time, atol=1e-12)
    np.testing.assert_allclose(r.displacement, record.displacement, atol=1e-12)
    np.testing.assert_allclose(r.force, record.force, rtol=1e-8)
    assert r.current == pytest.approx(1.0)
    flipped = read_csv(
        path, columns={"time": "t_ms", "displacement": "pos"}, units={"time": "ms"},
        force_sign=1, check=False,
    )  # fmt: skip
    with pytest.raises(InputError, match="generates energy"):
        flipped.check()
    with pytest.raises(UnknownNameError, match="furlong"):
        read_csv(path, columns={"time": "t_ms", "displacement": "pos"}, units={"time": "furlong"})
    with pytest.raises(UnknownNameError, match="'pos'"):
        read_csv(path, columns={"time": "t_ms", "displacement": "position"})


def test_missing_column_is_named(tmp_path, record):
    rows = np.column_stack([record.time, record.displacement])
    path = _plain_csv(tmp_path / "r_0.5Hz_1A.csv", ["time", "displacement"], rows)
    with pytest.raises(InputError, match=r"r_0.5Hz_1A.csv: missing column 'force'"):
        read_csv(path)


def test_nan_is_named(tmp_path, record):
    force = record.force.copy()
    force[57] = np.nan
    rows = np.column_stack([record.time, record.displacement, force])
    path = _plain_csv(tmp_path / "r_0.5Hz_1A.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(InputError, match=r"r_0.5Hz_1A.csv: force at sample 57 = nan.*finite"):
        read_csv(path)


def test_non_monotone_time_is_named(tmp_path, record):
    time = record.time.copy()
    time[100], time[101] = time[101], time[100]
    rows = np.column_stack([time, record.displacement, record.force])
    path = _plain_csv(tmp_path / "r_0.5Hz_1A.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(InputError, match=r"r_0.5Hz_1A.csv: time at sample 101.*not monotone"):
        read_csv(path)


def test_energy_generating_loop_is_named(tmp_path, record):
    rows = np.column_stack([record.time, record.displacement, -record.force])
    path = _plain_csv(tmp_path / "r_0.5Hz_1A.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(InputError, match=r"r_0.5Hz_1A.csv: loop energy of cycle.*generates energy"):
        read_csv(path)


def test_too_few_cycles_and_samples(record):
    short = record.with_(
        time=record.time[:300], displacement=record.displacement[:300],
        force=record.force[:300], velocity=None,
    )  # fmt: skip
    with pytest.raises(InputError, match="number of cycles"):
        short.check()
    coarse = TestRecord(
        time=record.time[::25], displacement=record.displacement[::25],
        force=record.force[::25], current=1.0, frequency=0.5,
    )  # fmt: skip
    with pytest.raises(InputError, match="samples per cycle"):
        coarse.check()


def test_mat_file(tmp_path, record):
    path = tmp_path / "test.mat"
    savemat(
        path,
        {"t": record.time, "x": 1e3 * record.displacement, "F": record.force,
         "current": 1.0, "frequency": 0.5},
    )  # fmt: skip
    r = read_mat(path, variables={"force": "F"}, units={"displacement": "mm"})
    np.testing.assert_allclose(r.displacement, record.displacement)
    assert (r.current, r.frequency) == (1.0, 0.5)
    assert read_record(path, columns={"force": "F"}, units={"displacement": "mm"}).cycles == 3.0
    savemat(tmp_path / "nan_0.5Hz_1A.mat", {"time": record.time, "displacement": np.full(
        record.time.size, np.nan), "force": record.force})  # fmt: skip
    with pytest.raises(InputError, match=r"nan_0.5Hz_1A.mat: displacement at sample 0"):
        read_mat(tmp_path / "nan_0.5Hz_1A.mat")


def test_read_records_from_a_folder(tmp_path, record):
    write_csv(record, tmp_path / "a.csv")
    write_csv(record.with_(current=2.0), tmp_path / "b.csv")
    loaded = read_records([tmp_path])
    assert [r.current for r in loaded] == [1.0, 2.0]
    with pytest.raises(InputError, match="file type"):
        read_record(tmp_path / "x.xlsx")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="records folder"):
        read_records([tmp_path / "empty"])


def test_record_is_not_collected_by_pytest():
    assert TestRecord.__test__ is False
