"""Property-based tests (hypothesis) of damper test records (issue 6).

Thousands of hand-written-looking CSV and ``.mat`` files, most of them broken (random or missing
columns, NaN, non-monotone time, energy-generating loops, odd headers and units, empty files,
binary junk): reading each one either gives a record that passes :meth:`TestRecord.check` with
finite channels, or raises a :class:`~cargoride.errors.CargorideError` with a message naming the
file; never another exception. ``CARGORIDE_HYPOTHESIS_EXAMPLES`` sets the number of examples;
``CARGORIDE_RELIABILITY_COUNTS`` names a JSON-lines file the outcome counts are appended to
(for ``docs/reliability.md``).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.io import savemat

from cargoride.damper import record_files as records
from cargoride.damper.record_files import read_record, write_csv
from cargoride.damper.records import TestRecord
from cargoride.errors import CargorideError, InputError
from tests.outcome_counts import OutcomeCounts

EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "300"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
OUTCOMES = OutcomeCounts()
record_outcome = OUTCOMES.record

ODD_NUMBERS = st.sampled_from([0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf, -0.0])
NUMBER = st.one_of(st.floats(-1e3, 1e3, allow_nan=False), ODD_NUMBERS)
COLUMN_NAMES = st.sampled_from(
    [
        "time", "time [s]", "t (ms)", "Time [min]", "time [h]",
        "displacement", "displacement [mm]", "x [in]", "stroke (cm)", "position [furlong]",
        "force", "force [kN]", "Load (lbf)", "f [daN]", "force [tonne]",
        "velocity [m/s]", "v (mm/s)", "current [A]", "i [mA]",
        "foo", "", " ", "time [s", "force []", "x,y", '"quoted"',
    ]
)  # fmt: skip
HEADER_KEYS = st.sampled_from(
    ["frequency", "current", "amplitude", "displacement_positive", "force_positive", "format",
     "Frequency", "sign convention", "junk"]
)  # fmt: skip
HEADER_VALUES = st.one_of(
    st.sampled_from(
        ["0.5 Hz", "0.5", "2 kHz", "1.5 A", "500 mA", "15 mm", "0", "-1", "nan", "inf", "",
         "extension", "compression", "tension", "up", "1e400", "0.5 Hz extra words"]
    ),
    st.text(max_size=8),
)  # fmt: skip
FILE_NAMES = st.sampled_from(
    ["r.csv", "r_0.5Hz_1A.csv", "r_0Hz_1A.csv", "r_0.5Hz_500mA.txt", "r.dat", "r_1e9Hz_1A.csv",
     "r_0.0001Hz_0A.csv", "r.mat.csv", "r_0p5Hz_1p5A.csv"]
)  # fmt: skip


def teardown_module() -> None:
    OUTCOMES.write()


def read_or_reject(path: Path, test: str, **options: object) -> TestRecord | None:
    """Read ``path``; return the record if accepted (checked again here), None if rejected."""
    try:
        record = read_record(path, **options)
    except CargorideError as error:
        message = str(error)
        assert message
        assert path.name in message, message
        record_outcome(test, True)
        return None
    record_outcome(test, False)
    for channel in (record.time, record.displacement, record.force, record.v):
        assert np.all(np.isfinite(channel))
    assert np.all(np.diff(record.time) > 0)
    assert math.isfinite(record.frequency) and record.frequency > 0
    assert math.isfinite(record.current) and record.current >= 0
    energies = record.cycle_energies()
    assert energies.size >= 1 and np.all(energies > 0)
    return record


@st.composite
def signals(draw, n_min: int = 0, n_max: int = 400):
    """Time, displacement and force columns of a test, damaged in one of several ways."""
    n = draw(st.integers(n_min, n_max))
    frequency = draw(st.sampled_from([0.5, 1.0, 2.0]))
    rate = draw(st.sampled_from([10.0, 50.0, 200.0]))
    t = np.arange(n) / rate
    w = 2 * np.pi * frequency
    x = 0.015 * np.sin(w * t)
    v = 0.015 * w * np.cos(w * t)
    force = 2000.0 * v + 300.0 * np.tanh(v / 0.01)
    damage = draw(
        st.sampled_from(
            ["none", "nan", "inf", "swap", "repeat", "reverse", "generating", "constant",
             "scale", "noise"]
        )
    )  # fmt: skip
    if n and damage in ("nan", "inf"):
        column = draw(st.sampled_from([t, x, force]))
        column[draw(st.integers(0, n - 1))] = math.nan if damage == "nan" else math.inf
    elif n > 2 and damage == "swap":
        i = draw(st.integers(0, n - 2))
        t[i], t[i + 1] = t[i + 1], t[i]
    elif n > 2 and damage == "repeat":
        i = draw(st.integers(1, n - 1))
        t[i] = t[i - 1]
    elif damage == "reverse":
        t = t[::-1].copy()
    elif damage == "generating":
        force = -force
    elif damage == "constant":
        x = np.zeros(n)
    elif damage == "scale":
        factor = draw(st.sampled_from([1e-300, 1e300, 1e-30, 1e30]))
        which = draw(st.sampled_from(["t", "x", "force"]))
        t, x, force = (c * factor if name == which else c for name, c in
                       (("t", t), ("x", x), ("force", force)))  # fmt: skip
    elif damage == "noise":
        force = force + draw(st.floats(0, 1e4)) * np.sin(7.3 * np.arange(n))
    return t, x, force, v


def _cell(value: float) -> str:
    return repr(float(value)) if math.isfinite(value) else str(value)


@st.composite
def csv_texts(draw):
    """The text of a CSV record: header lines, column names, rows, some cells broken."""
    lines = []
    for _ in range(draw(st.integers(0, 4))):
        lines.append(f"# {draw(HEADER_KEYS)} = {draw(HEADER_VALUES)}")
    t, x, force, v = draw(signals())
    columns = {"time": t, "displacement": x, "force": force, "velocity": v}
    layout = draw(
        st.sampled_from(["standard", "aliases", "random names", "missing", "extra", "velocity"])
    )
    if layout == "standard":
        names = ["time [s]", "displacement [m]", "force [N]"]
        data = [t, x, force]
    elif layout == "aliases":
        names = ["t", "x [mm]", "load [kN]"]
        data = [t, x / 1e-3, force / 1e3]
    elif layout == "velocity":
        names = ["time", "displacement", "force", "velocity [m/s]"]
        data = [t, x, force, v]
    elif layout == "missing":
        keep = draw(st.lists(st.sampled_from(list(columns)), max_size=2, unique=True))
        names = keep
        data = [columns[k] for k in keep]
    elif layout == "extra":
        names = ["time", "displacement", "force", draw(COLUMN_NAMES)]
        data = [t, x, force, np.arange(t.size, dtype=float)]
    else:
        names = draw(st.lists(COLUMN_NAMES, min_size=1, max_size=5))
        data = [draw(st.sampled_from([t, x, force, v])) for _ in names]
    delimiter = draw(st.sampled_from([",", ";", "\t", " "]))
    if draw(st.integers(0, 4)):
        lines.append(delimiter.join(names))
    rows = [delimiter.join(_cell(c[i]) for c in data) for i in range(t.size)]
    if rows and draw(st.integers(0, 5)) == 0:
        i = draw(st.integers(0, len(rows) - 1))
        rows[i] = draw(st.sampled_from(["", "1,2", "a,b,c", "1;2;3;4;5", "nan,nan,nan", "--"]))
    lines += rows
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\r\n"]))


@SETTINGS
@given(csv_texts(), FILE_NAMES)
def test_any_csv_record_reads_or_gets_a_clean_error(text, name):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_text(text, encoding="utf-8")
        read_or_reject(path, "csv records")


JUNK = (st.binary(max_size=300), st.sampled_from(["r_0.5Hz_1A.csv", "r.txt", "r_1Hz_0A.mat"]))


@settings(SETTINGS, max_examples=min(EXAMPLES, 80))  # a quick run; the full count under slow
@given(*JUNK)
def test_binary_junk_gets_a_clean_error(junk, name):
    read_junk(junk, name)


@pytest.mark.slow
@SETTINGS
@given(*JUNK)
def test_binary_junk_gets_a_clean_error_full_count(junk, name):
    read_junk(junk, name)


def read_junk(junk: bytes, name: str) -> None:
    """Write ``junk`` as a record file ``name`` and read it: a record or a clean error."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(junk)
        read_or_reject(path, "binary junk")


MAT_DAMAGE = ["vector", "vector", "vector", "missing", "column", "matrix", "text", "complex",
              "short", "cell", "int", "bool"]  # fmt: skip


@st.composite
def mat_contents(draw):
    """Variables of a .mat file: channel vectors (maybe broken) and scalars or odd values."""
    t, x, force, v = draw(signals(n_min=0, n_max=300))
    contents: dict[str, object] = {}
    for name, values in (("time", t), ("displacement", x), ("force", force)):
        kind = draw(st.sampled_from(MAT_DAMAGE))
        if kind == "vector":
            contents[name] = values
        elif kind == "column":
            contents[name] = values.reshape(-1, 1)
        elif kind == "matrix":
            contents[name] = np.column_stack([values, values])
        elif kind == "text":
            contents[name] = "not numbers"
        elif kind == "complex":
            contents[name] = values + 1j
        elif kind == "short":
            contents[name] = values[: max(0, values.size - 3)]
        elif kind == "cell":
            cell = np.empty(2, dtype=object)
            cell[0], cell[1] = values, "x"
            contents[name] = cell
        elif kind == "int":
            small = np.all(np.abs(values) < 1e15)  # also False with NaN
            contents[name] = values.astype(np.int64) if small else values
        elif kind == "bool":
            contents[name] = values > 0
    for name in ("frequency", "current", "amplitude", "force_positive", "displacement_positive"):
        choice = draw(st.integers(0, 5))
        if choice == 0:
            continue
        contents[name] = draw(
            st.one_of(
                NUMBER,
                st.sampled_from(["extension", "tension", "compression", "sideways", "1 Hz"]),
                st.just(np.array([1.0, 2.0])),
                st.just({"a": 1.0}),
            )
        )
    if draw(st.booleans()):
        contents[draw(st.sampled_from(["t", "x", "load", "extra", "Force"]))] = draw(
            st.sampled_from([t, x, force, np.arange(3.0)])
        )
    return contents


MAT_FILES = (mat_contents(), st.sampled_from(["r.mat", "r_0.5Hz_1A.mat", "r_1Hz_0A.MAT"]),
             st.sampled_from(["5", "4"]), st.integers(0, 3))  # fmt: skip


@settings(SETTINGS, max_examples=min(EXAMPLES, 60))  # a quick run; the full count under slow
@given(*MAT_FILES)
def test_any_mat_record_reads_or_gets_a_clean_error(contents, name, fmt, damage):
    write_damaged_mat_and_read(contents, name, fmt, damage)


@pytest.mark.slow
@SETTINGS
@given(*MAT_FILES)
def test_any_mat_record_reads_or_gets_a_clean_error_full_count(contents, name, fmt, damage):
    write_damaged_mat_and_read(contents, name, fmt, damage)


def write_damaged_mat_and_read(contents: dict, name: str, fmt: str, damage: int) -> None:
    """Write ``contents`` as a MATLAB file, truncate it or flip a byte (``damage`` 1, 2)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        try:
            savemat(path, contents, format=fmt)
        except (TypeError, ValueError):
            savemat(path, {k: v for k, v in contents.items() if not isinstance(v, dict)})
        if damage == 1:  # truncated in transfer
            data = path.read_bytes()
            path.write_bytes(data[: len(data) // 2])
        elif damage == 2:  # one byte flipped
            data = bytearray(path.read_bytes())
            if data:
                data[len(data) // 3] ^= 0xFF
            path.write_bytes(bytes(data))
        read_or_reject(path, "mat records")


@settings(max_examples=max(20, EXAMPLES // 10), deadline=None)
@given(
    st.sampled_from([0.25, 0.5, 1.0]),
    st.floats(0.0, 2.0),
    st.sampled_from([100.0, 200.0]),
    st.sampled_from(["mm", "m", "in"]),
    st.sampled_from(["N", "kN", "lbf"]),
)
def test_valid_records_round_trip_to_the_same_numbers(frequency, current, rate, d_unit, f_unit):
    """Every valid record written by cargoride reads back, with finite, matching channels."""
    t = np.arange(int(3 * rate / frequency) + 1) / rate
    w = 2 * np.pi * frequency
    x = 0.015 * np.sin(w * t)
    force = (1000.0 + 500 * current) * 0.015 * w * np.cos(w * t)
    record = TestRecord(t, x, force, current, frequency)
    with tempfile.TemporaryDirectory() as folder:
        path = write_csv(record, Path(folder) / "r.csv", d_unit, f_unit)
        back = read_or_reject(path, "valid records")
    assert back is not None
    np.testing.assert_allclose(back.displacement, x, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(back.force, force, rtol=1e-8, atol=1e-9)
    assert back.current == pytest.approx(current, rel=1e-9, abs=1e-12)


def test_files_that_once_crashed_get_a_clean_error(tmp_path):
    """Regressions found by the properties above, each once an internal exception."""
    cases = {
        "latin1.csv": "time,displacement,force\n0,1,2\n".encode("utf-16"),
        "nul.csv": b"time,displacement,force\n0,\x001,2\n",
        "junk.mat": b"\x00\x01\x02junk that is not a MATLAB file",
        "empty.mat": b"",
        "inf.csv": b"time [s],displacement [m],force [N]\n0.0,inf,394.2\n",
        "tiny_1A.csv": b"# frequency = 1e-300\ntime,displacement,force\n0,0,1\n1e-301,1,2\n"
        b"2e-301,2,3\n3e-301,3,4\n4e-301,4,5\n",
    }
    for name, data in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(CargorideError, match=name):
            read_record(path)


def test_one_byte_damaged_mat_files_never_take_the_caller_down(tmp_path):
    """scipy's loadmat reads out of bounds on these one-byte-damaged files (scipy 1.16, 1.17):
    on most machines it dies with SIGSEGV/SIGBUS, elsewhere it may return whatever it read.
    The reader runs in a child process, so the caller survives either way and sees only a
    CargorideError or a record that passed the usual checks."""
    t = np.arange(50) / 10.0
    path = tmp_path / "r.mat"
    contents = {"time": t, "displacement": np.sin(t), "force": np.cos(t), "frequency": 0.5,
                "force_positive": "tension"}  # fmt: skip
    savemat(path, contents)
    good = path.read_bytes()
    for position in (177, 1073, 1584):
        damaged = bytearray(good)
        damaged[position] ^= 0xFF
        path.write_bytes(bytes(damaged))
        try:
            record = read_record(path, current=1.0)
        except CargorideError as error:
            assert "r.mat" in str(error)
        else:
            assert np.all(np.isfinite(record.force)) and record.time.size >= 2


def _skip_unless_the_reader_forks() -> None:
    """The reader forks only from a single-threaded process; an injected fault reaches only a
    forked child."""
    if "fork" not in multiprocessing.get_all_start_methods() or threading.active_count() != 1:
        pytest.skip("the reader would spawn, and the injected fault would not reach it")


def test_a_reader_that_crashes_gives_a_clean_error_naming_the_file(tmp_path, monkeypatch):
    """A deterministic stand-in for scipy's crash: the forked reader kills itself with SIGSEGV."""
    _skip_unless_the_reader_forks()
    path = tmp_path / "crash.mat"
    savemat(path, {"time": np.arange(5.0)})
    monkeypatch.setattr(records, "_loadmat_outcome", lambda _: os.kill(os.getpid(), signal.SIGSEGV))
    with pytest.raises(
        InputError, match=r"crash\.mat.*crashed on damaged contents \(exit code -11\)"
    ):
        records.load_mat_isolated(str(path))


def test_a_reader_that_hangs_is_stopped_after_the_timeout(tmp_path, monkeypatch):
    _skip_unless_the_reader_forks()
    path = tmp_path / "hang.mat"
    savemat(path, {"time": np.arange(5.0)})
    monkeypatch.setattr(records, "_loadmat_outcome", lambda _: time.sleep(60))
    started = time.perf_counter()
    with pytest.raises(InputError, match=r"hang\.mat.*reading took more than 0\.5 s"):
        records.load_mat_isolated(str(path), timeout=0.5)
    assert time.perf_counter() - started < 30.0


def test_loops_of_overflowing_size_are_refused(tmp_path):
    """A displacement of 1e298 m overflowed the velocity filter and the loop energy (warnings,
    then a NaN energy that passed the energy check)."""
    t = np.arange(200) / 50.0
    x = 1e298 * np.sin(2 * np.pi * t)
    force = 100.0 * np.cos(2 * np.pi * t)
    path = tmp_path / "r_1Hz_1A.csv"
    rows = "\n".join(
        f"{a!r},{b!r},{c!r}" for a, b, c in zip(t.tolist(), x.tolist(), force.tolist(), strict=True)
    )
    path.write_text("time,displacement,force\n" + rows + "\n")
    with pytest.raises(CargorideError, match=r"r_1Hz_1A.csv: amplitude = .* <= 10 m"):
        read_record(path)


def test_a_record_write_killed_halfway_leaves_the_old_file_whole(tmp_path, monkeypatch):
    """write_csv wrote in place: a run killed mid-write left a truncated record, which can
    still pass the checks as a shorter test. Now: temporary file, then rename."""
    t = np.arange(0, 4.0, 0.01)
    record = TestRecord(t, 0.01 * np.sin(2 * np.pi * t), 50 * np.cos(2 * np.pi * t), 1.0, 1.0)
    path = write_csv(record, tmp_path / "r.csv")
    before = path.read_bytes()

    def dies_halfway(handle, body, **options):
        handle.write("0,0,0\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savetxt", dies_halfway)
    with pytest.raises(KeyboardInterrupt):
        write_csv(record.with_(current=2.0), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


@settings(max_examples=max(20, EXAMPLES // 10), deadline=None)
@given(st.sampled_from([0.25, 0.5, 1.0]), st.floats(0.0, 2.0), st.sampled_from(["4", "5"]),
       st.booleans())  # fmt: skip
def test_valid_mat_records_read_to_the_same_numbers(frequency, current, fmt, as_column):
    """Every valid .mat record (v4 or v5, row or column vectors) reads back exactly."""
    t = np.arange(int(3 * 100 / frequency) + 1) / 100
    w = 2 * np.pi * frequency
    x = 0.015 * np.sin(w * t)
    force = 1500.0 * 0.015 * w * np.cos(w * t)
    shape = (-1, 1) if as_column else (1, -1)
    contents = {"time": t.reshape(shape), "x": x.reshape(shape), "load": force.reshape(shape),
                "frequency": frequency, "current": current}  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "r.mat"
        savemat(path, contents, format=fmt)
        back = read_or_reject(path, "valid mat records")
    assert back is not None
    np.testing.assert_array_equal(back.displacement, x)
    np.testing.assert_array_equal(back.force, force)
    assert (back.frequency, back.current) == (frequency, current)


def test_a_signalling_nan_in_a_mat_file_gets_a_clean_error(tmp_path):
    """A flipped byte can make a signalling NaN, which warned ("invalid value") when scaled."""
    t = np.arange(200) / 50.0
    force = 100.0 * np.cos(2 * np.pi * t)
    force.view(np.uint64)[7] = 0x7FF0000000000001
    path = tmp_path / "snan.mat"
    savemat(path, {"time": t, "displacement": 0.01 * np.sin(2 * np.pi * t), "force": force,
                   "frequency": 1.0, "current": 0.5})  # fmt: skip
    with pytest.raises(CargorideError, match="snan.mat.*force at sample 7"):
        read_record(path)


def test_mat_files_are_read_in_a_spawned_child_when_threads_run(tmp_path):
    """With other threads running (where fork is unsafe) the child is spawned instead."""
    import threading

    t = np.arange(200) / 50.0
    path = tmp_path / "r.mat"
    x, force = 0.01 * np.sin(2 * np.pi * t), 100.0 * np.cos(2 * np.pi * t)
    savemat(path, {"time": t, "displacement": x, "force": force, "frequency": 1.0, "current": 0.5})
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        record = read_record(path)
    finally:
        stop.set()
        worker.join()
    np.testing.assert_array_equal(record.time, t)
