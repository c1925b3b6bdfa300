"""Damper test-record files: CSV and MATLAB ``.mat`` in, CSV out (:class:`TestRecord`).

Files: CSV with a ``#`` metadata header (:func:`write_csv` writes it; :func:`read_csv` reads it
and also plain CSV given a column mapping), and MATLAB ``.mat`` (:func:`read_mat`). Current and
frequency come from the header (or the ``.mat`` variables), else from the file name
(``..._0.5Hz_1.5A.csv``), else from the arguments. Units are converted to SI and signs to
cargoride's convention (:data:`cargoride.damper.records.SIGN_CONVENTION`) on reading.
"""

from __future__ import annotations

import csv
import faulthandler
import math
import multiprocessing
import re
import threading
from collections.abc import Mapping, Sequence
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TextIO

import numpy as np
from scipy.io import loadmat

from cargoride.damper.records import CHANNELS, REQUIRED_CHANNELS, SIGN_CONVENTION, TestRecord
from cargoride.errors import InputError, UnknownNameError
from cargoride.files import atomic_write

UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "displacement": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "in": 0.0254},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3, "cm/s": 1e-2, "in/s": 0.0254},
    "force": {"N": 1.0, "kN": 1e3, "daN": 10.0, "lbf": 4.4482216152605},
    "current": {"A": 1.0, "mA": 1e-3},
    "frequency": {"Hz": 1.0},
    "amplitude": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
}
SI_UNITS = {name: next(iter(table)) for name, table in UNITS.items()}
ALIASES = {
    "time": ("time", "t"),
    "displacement": ("displacement", "position", "x", "disp", "stroke"),
    "velocity": ("velocity", "v", "xdot", "x_dot", "speed"),
    "force": ("force", "f", "load"),
    "current": ("current", "i", "coil_current"),
}
SIGN_WORDS = {
    "displacement_positive": ("extension", "compression"),
    "force_positive": ("tension", "compression"),
}
MAT_READ_TIMEOUT = 120.0
"""Seconds a ``.mat`` file may take to read before it is given up as damaged. [s]"""

_NUMBER = r"(\d+(?:[.p]\d+)?)"
_FREQUENCY_IN_NAME = re.compile(_NUMBER + r"\s*hz(?![a-z])", re.IGNORECASE)
_CURRENT_IN_NAME = re.compile(_NUMBER + r"\s*(ma|a)(?![a-z])", re.IGNORECASE)
_HEADER_LINE = re.compile(r"^\s*#\s*([A-Za-z_][\w ]*?)\s*[=:]\s*(.*?)\s*$")
_UNIT_IN_NAME = re.compile(r"^\s*(.*?)\s*[\[(]\s*([^\])]+?)\s*[\])]\s*$")


def write_csv(
    record: TestRecord,
    path: str | Path,
    displacement_unit: str = "mm",
    force_unit: str = "N",
    extra_metadata: Mapping[str, object] | None = None,
) -> Path:
    """Write ``record`` as CSV with a ``# key = value`` metadata header.

    The header gives frequency, amplitude, current, units and the sign convention; the columns
    are ``time [s]``, ``displacement [<unit>]`` and ``force [<unit>]`` (the velocity is not
    written: a UTM measures displacement and load, and :func:`read_csv` derives it again).

    Parameters
    ----------
    record : the test record (SI units).
    path : the CSV file to write (atomically; replaced if it exists).
    displacement_unit : unit of the displacement column (see ``UNITS``), e.g. ``"mm"``.
    force_unit : unit of the force column (see ``UNITS``), e.g. ``"N"`` or ``"kN"``.
    extra_metadata : further ``key = value`` header lines; they and the record's metadata
        never replace the keys written above.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    d_scale = _unit_scale("displacement", displacement_unit, str(path))
    f_scale = _unit_scale("force", force_unit, str(path))
    meta: dict[str, object] = {
        "format": "cargoride damper test record 1",
        "frequency": f"{record.frequency:.10g} Hz",
        "amplitude": f"{record.amplitude / 1e-3:.10g} mm",  # type: ignore[operator]
        "current": f"{record.current:.10g} A",
        "displacement_positive": "extension",
        "force_positive": "tension",
        "sign_convention": SIGN_CONVENTION,
    }
    for key, value in {**record.metadata, **(extra_metadata or {})}.items():
        if key not in meta:
            meta[key] = value
    lines = [f"# {key} = {_one_line(value)}" for key, value in meta.items()]
    lines.append(f"time [s],displacement [{displacement_unit}],force [{force_unit}]")
    body = np.column_stack([record.time, record.displacement / d_scale, record.force / f_scale])

    def write(handle: TextIO) -> None:
        handle.write("\n".join(lines) + "\n")
        np.savetxt(handle, body, fmt="%.10g", delimiter=",")

    return atomic_write(path, write)


def read_csv(
    path: str | Path,
    columns: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    current: float | None = None,
    frequency: float | None = None,
    amplitude: float | None = None,
    displacement_sign: float | None = None,
    force_sign: float | None = None,
    delimiter: str | None = None,
    check: bool = True,
) -> TestRecord:
    """Read one test record from a CSV file.

    Parameters
    ----------
    path : the file: optional ``# key = value`` header lines, one row of column names, data.
    columns : cargoride channel -> column name in the file, for columns not named ``time``,
        ``displacement``, ``force`` (or an alias such as ``t``, ``x``, ``load``); ``velocity``
        and ``current`` are optional.
    units : channel -> unit, overriding a unit given in the column name (``force [kN]``);
        without either, SI. Known units: see ``UNITS``.
    current : coil current when neither the header nor the file name gives it. [A]
    frequency : test frequency when neither the header nor the file name gives it. [Hz]
    amplitude : displacement amplitude; default from the header, else from the data. [m]
    displacement_sign, force_sign : +1 or -1 to flip a channel; default from the header's
        ``displacement_positive`` / ``force_positive`` (extension / tension are +1).
    delimiter : column separator; default guessed (comma, semicolon, tab).
    check : run :meth:`TestRecord.check` before returning.
    """
    path = Path(path)
    src = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError("record file", src, f"a readable file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise InputError(
            "record file", src, f"a UTF-8 text file (byte {exc.start} is not text)"
        ) from None
    if "\0" in text:
        raise InputError("record file", src, "a text file (it holds NUL bytes: binary data?)")
    header: dict[str, str] = {}
    data_lines: list[str] = []
    for line in text.splitlines():
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            match = _HEADER_LINE.match(line)
            if match:
                header[match.group(1).strip().lower().replace(" ", "_")] = match.group(2)
            continue
        data_lines.append(line)
    if not data_lines:
        raise InputError("record file", src, "a row of column names followed by data rows")
    if delimiter is None:
        counts = {d: data_lines[0].count(d) for d in (",", ";", "\t")}
        delimiter = max(counts, key=lambda d: counts[d])
        if counts[delimiter] == 0:
            delimiter = None  # whitespace
    rows = (
        list(csv.reader(data_lines, delimiter=delimiter))
        if delimiter
        else [line.split() for line in data_lines]
    )
    names = [name.strip() for name in rows[0]]
    try:
        table = np.array([[_to_float(cell) for cell in row] for row in rows[1:]], dtype=float)
    except ValueError as exc:
        raise InputError("record data", str(exc), "numbers in every data cell", src) from None
    if table.ndim != 2 or table.shape[0] == 0 or table.shape[1] != len(names):
        raise InputError(
            "record data",
            f"{table.shape[0]} rows",
            f"rows of {len(names)} numbers matching the column names {names}",
            src,
        )
    file_columns = {}
    file_units = {}
    for index, name in enumerate(names):
        match = _UNIT_IN_NAME.match(name)
        bare, unit = (match.group(1), match.group(2)) if match else (name, None)
        file_columns[bare] = index
        file_units[bare] = unit
    mapping = _map_channels(file_columns, columns, src)
    channels = {}
    for channel, column in mapping.items():
        unit = (units or {}).get(channel) or file_units[column] or SI_UNITS[channel]
        channels[channel] = table[:, file_columns[column]] * _unit_scale(channel, unit, src)
    return _build_record(
        channels,
        header,
        path,
        current,
        frequency,
        amplitude,
        displacement_sign,
        force_sign,
        units,
        check,
    )


def read_mat(
    path: str | Path,
    variables: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    current: float | None = None,
    frequency: float | None = None,
    amplitude: float | None = None,
    displacement_sign: float | None = None,
    force_sign: float | None = None,
    check: bool = True,
) -> TestRecord:
    """Read one test record from a MATLAB ``.mat`` file (``scipy.io.loadmat``, v4 to v7.2).

    The channels are vectors named ``time``, ``displacement``, ``force`` (or an alias, or as
    mapped by ``variables``); scalars ``current``, ``frequency`` and ``amplitude`` and strings
    ``displacement_positive`` / ``force_positive`` play the part of the CSV header. Units default
    to SI unless ``units`` says otherwise. Other arguments as in :func:`read_csv`.

    Parameters
    ----------
    path : the ``.mat`` file.
    variables : cargoride channel -> variable name in the file, for vectors not named
        ``time``, ``displacement``, ``force`` (or an alias).
    units : channel -> unit of that variable; without it, SI. Known units: see ``UNITS``.
    current : coil current when neither the file nor its name gives it. [A]
    frequency : test frequency when neither the file nor its name gives it. [Hz]
    amplitude : displacement amplitude; default from the file, else from the data. [m]
    displacement_sign, force_sign : +1 or -1 to flip a channel; default from the file's
        ``displacement_positive`` / ``force_positive`` (extension / tension are +1).
    check : run :meth:`TestRecord.check` before returning.

    Returns
    -------
    TestRecord
        The record, in SI units.
    """
    path = Path(path)
    src = str(path)
    contents = load_mat_isolated(src)
    arrays = {key: value for key, value in contents.items() if not key.startswith("__")}
    vectors = {k: v for k, v in arrays.items() if isinstance(v, np.ndarray) and v.ndim == 1}
    header: dict[str, str] = {}
    for key, value in arrays.items():
        if key in vectors:
            continue
        if isinstance(value, np.ndarray) and value.ndim == 0:
            value = value.item()
        header[key.lower()] = str(value)
    mapping = _map_channels({k: k for k in vectors}, variables, src)
    channels = {}
    for channel, name in mapping.items():
        unit = (units or {}).get(channel) or SI_UNITS[channel]
        vector = vectors[name]
        if vector.dtype.kind not in "biuf":
            raise InputError(
                f"variable {name}", f"a vector of {vector.dtype}", "a vector of real numbers", src
            )
        scale = _unit_scale(channel, unit, src)
        with np.errstate(invalid="ignore"):  # a signalling NaN of a damaged file: check() says
            channels[channel] = vector.astype(float) * scale
    return _build_record(
        channels,
        header,
        path,
        current,
        frequency,
        amplitude,
        displacement_sign,
        force_sign,
        units,
        check,
    )


def load_mat_isolated(path: str, timeout: float = MAT_READ_TIMEOUT) -> dict[str, object]:
    """The variables of a ``.mat`` file, read by ``scipy.io.loadmat`` in a child process.

    scipy's MATLAB reader can crash the interpreter (SIGSEGV, SIGBUS) on a file with one
    damaged byte, so it runs in a forked child that sends the variables back; a crash, a hang
    beyond ``timeout`` seconds or any reader error becomes an :class:`InputError` naming the
    file. A daemonic process (which may not start children) reads in-process.

    Raises
    ------
    InputError
        if the file cannot be read as a MATLAB v4 to v7.2 file.
    """
    if multiprocessing.current_process().daemon:
        status, payload = _loadmat_outcome(path)
    else:
        status, payload = _loadmat_in_child(path, timeout)
    if status != "ok":
        raise InputError("record file", path, f"a MATLAB v4-v7.2 .mat file ({payload})")
    return payload  # type: ignore[return-value]


def _loadmat_outcome(path: str) -> tuple[str, object]:
    try:
        return "ok", loadmat(path, squeeze_me=True)
    except Exception as exc:  # a damaged file fails anywhere in scipy's parser, in any way
        return "error", f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def _loadmat_child(path: str, connection: Connection) -> None:
    faulthandler.disable()  # a crash here is reported by the parent, not as a thread dump
    outcome = _loadmat_outcome(path)
    try:
        connection.send(outcome)
    except Exception as exc:  # the variables could not be pickled back
        connection.send(("error", f"unreadable contents ({type(exc).__name__})"))
    connection.close()


def _loadmat_in_child(path: str, timeout: float) -> tuple[str, object]:
    methods = multiprocessing.get_all_start_methods()
    method = "fork" if "fork" in methods and threading.active_count() == 1 else "spawn"
    context = multiprocessing.get_context(method)
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_loadmat_child, args=(path, sender))  # type: ignore[attr-defined]
    process.start()
    sender.close()
    try:
        if not receiver.poll(timeout):
            return "error", f"reading took more than {timeout:g} s"
        return receiver.recv()
    except EOFError:
        process.join(5.0)
        return "error", f"the reader crashed on damaged contents (exit code {process.exitcode})"
    finally:
        receiver.close()
        if process.is_alive():
            process.kill()
        process.join()


def read_record(path: str | Path, **options: object) -> TestRecord:
    """Read a record from a ``.csv`` (or ``.txt``) or ``.mat`` file (see :func:`read_csv`).

    Parameters
    ----------
    path : the record file; its suffix (``.csv``, ``.txt``, ``.dat`` or ``.mat``) picks the
        reader.
    **options : forwarded to :func:`read_csv`, or to :func:`read_mat` (there ``columns``
        becomes ``variables`` and ``delimiter`` is dropped).

    Returns
    -------
    TestRecord
        The record, in SI units.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".mat":
        if "columns" in options:
            options["variables"] = options.pop("columns")
        options.pop("delimiter", None)
        return read_mat(path, **options)  # type: ignore[arg-type]
    if suffix in (".csv", ".txt", ".dat"):
        return read_csv(path, **options)  # type: ignore[arg-type]
    raise InputError("record file type", suffix or "(none)", ".csv, .txt, .dat or .mat", str(path))


def read_records(paths: Sequence[str | Path], **options: object) -> list[TestRecord]:
    """Read several records; a folder stands for all ``.csv`` and ``.mat`` files in it.

    Parameters
    ----------
    paths : record files and folders; a folder's files are read in sorted order.
    **options : forwarded to :func:`read_record` for every file.

    Returns
    -------
    list of TestRecord
        One record per file, in the order given.
    """
    files: list[Path] = []
    for entry in paths:
        entry = Path(entry)
        if entry.is_dir():
            found = sorted(p for p in entry.iterdir() if p.suffix.lower() in (".csv", ".mat"))
            if not found:
                raise InputError("records folder", str(entry), "a folder with .csv or .mat files")
            files.extend(found)
        elif not entry.exists():
            raise InputError(
                "record file", str(entry), "an existing .csv, .txt, .dat or .mat file, or a folder"
            )
        else:
            files.append(entry)
    return [read_record(p, **options) for p in files]


def _build_record(
    channels: dict[str, np.ndarray],
    header: dict[str, str],
    path: Path,
    current: float | None,
    frequency: float | None,
    amplitude: float | None,
    displacement_sign: float | None,
    force_sign: float | None,
    units: Mapping[str, str] | None,
    check: bool,
) -> TestRecord:
    src = str(path)
    lengths = {name: values.size for name, values in channels.items()}
    if len(set(lengths.values())) != 1:
        raise InputError("channel lengths", lengths, "one length for every channel", src)
    d_sign = _sign(displacement_sign, header, "displacement_positive", src)
    f_sign = _sign(force_sign, header, "force_positive", src)
    freq = _quantity("frequency", frequency, header, path, _FREQUENCY_IN_NAME)
    if "current" in channels:
        column_current = float(np.median(channels["current"]))
        amps = current if current is not None else column_current
    else:
        amps = _quantity("current", current, header, path, _CURRENT_IN_NAME)
    amp = amplitude
    if amp is None and "amplitude" in header:
        amp = _parse_value("amplitude", header["amplitude"], src)
    velocity = channels.get("velocity")
    record = TestRecord(
        time=channels["time"],
        displacement=d_sign * channels["displacement"],
        force=f_sign * channels["force"],
        current=amps,
        frequency=freq,
        amplitude=amp,
        velocity=None if velocity is None else d_sign * velocity,
        metadata=dict(header),
        source=src,
    )
    return record.check() if check else record


def _map_channels(
    available: Mapping[str, object], columns: Mapping[str, str] | None, src: str
) -> dict[str, str]:
    """cargoride channel -> name in the file, from the user's mapping, else the aliases."""
    mapping: dict[str, str] = {}
    lower = {name.lower(): name for name in available}
    for channel, name in (columns or {}).items():
        if channel not in CHANNELS:
            raise UnknownNameError("channel", channel, CHANNELS, src)
        if name not in available:
            raise UnknownNameError(f"column for {channel}", name, list(available), src)
        mapping[channel] = name
    for channel in CHANNELS:
        if channel in mapping:
            continue
        for alias in ALIASES[channel]:
            if alias in lower:
                mapping[channel] = lower[alias]
                break
    missing = [c for c in REQUIRED_CHANNELS if c not in mapping]
    if missing:
        raise InputError(
            f"missing column {missing[0]!r}",
            sorted(available),
            f"columns for {', '.join(REQUIRED_CHANNELS)} (name them so, e.g. "
            f"'{missing[0]} [unit]', or map them with columns={{'{missing[0]}': '<name>'}})",
            src,
        )
    return mapping


def _quantity(
    name: str, given: float | None, header: dict[str, str], path: Path, pattern: re.Pattern[str]
) -> float:
    src = str(path)
    if given is not None:
        return float(given)
    if name in header:
        return _parse_value(name, header[name], src)
    match = pattern.search(path.stem)
    if match:
        value = float(match.group(1).replace("p", "."))
        if name == "current" and match.group(2).lower() == "ma":
            value *= 1e-3
        return value
    example = "0.5Hz" if name == "frequency" else "1.5A"
    raise InputError(
        name,
        None,
        f"a '# {name} = ...' header line, a file name containing it (e.g. '..._{example}.csv') "
        f"or the {name} argument",
        src,
    )


def _parse_value(name: str, text: str, src: str) -> float:
    parts = text.split()
    try:
        value = float(parts[0])
    except (ValueError, IndexError):
        raise InputError(f"header {name}", text, "a number, optionally with a unit", src) from None
    unit = parts[1] if len(parts) > 1 else SI_UNITS[name]
    return value * _unit_scale(name, unit, src)


def _unit_scale(channel: str, unit: str, src: str) -> float:
    table = UNITS[channel]
    if unit not in table:
        raise UnknownNameError(f"unit of {channel}", unit, table, src)
    return table[unit]


def _sign(given: float | None, header: dict[str, str], key: str, src: str) -> float:
    if given is not None:
        if given not in (1, -1):
            raise InputError(key.replace("_positive", "_sign"), given, "+1 or -1", src)
        return float(given)
    if key not in header:
        return 1.0
    word = header[key].strip().lower()
    positive, negative = SIGN_WORDS[key]
    if word == positive:
        return 1.0
    if word == negative:
        return -1.0
    raise InputError(f"header {key}", header[key], f"'{positive}' or '{negative}'", src)


def _to_float(cell: str) -> float:
    cell = cell.strip()
    if cell == "" or cell.lower() in ("nan", "na", "null"):
        return math.nan
    return float(cell)


def _one_line(value: object) -> str:
    return " ".join(str(value).split())
