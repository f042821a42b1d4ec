"""Any recording, not only the course's: our CSV, NPZ, and a phone's phyphox or Sensor Logger export.

:func:`load_recording` returns a :class:`~alohamora_lib.prepared.Prepared` in the library's
units (s, rad/s, m/s²; the accelerometer reads +g along the body's up at rest), ready for
every estimator. :func:`write_recording` writes the same three formats, for tests, the
lessons and a student's own conversions.

Formats
-------
**CSV** (``.csv``, ``.txt``): one header line naming the columns, then one row per sample;
comma, semicolon or tab separated (with ``;`` a decimal comma is accepted); lines starting
with ``#`` before the header are skipped. Columns, in any order, names case-insensitive:

========  ==============================================  ==================================
what      names                                           units it may carry
========  ==============================================  ==================================
time      ``t``, ``time``, ``timestamp``                  ``s``, ``ms``, ``us``, ``ns``
gyro      ``gyro_x`` (``gyr_x``, ``gx``, ``wx``, ...)     ``rad/s``, ``deg/s`` (``dps``)
accel     ``accel_x`` (``acc_x``, ``ax``, ...)            ``m/s^2`` (``m/s2``, ``mps2``), ``g``
truth     ``qx, qy, qz, qw`` (or ``truth_qx`` ...)        optional: body-to-world quaternion
========  ==============================================  ==================================

A unit is stated in the header, as ``gyro_x[deg/s]``, ``gyro_x (deg/s)`` or
``gyro_x_dps``, or by the caller (``gyro_unit="deg/s"``); never guessed. With neither, the
loader refuses and says how to state it; where both are given they must agree.

**NPZ** (``.npz``): arrays ``t`` (N,), ``gyro`` (N, 3), ``accel`` (N, 3), optional
``truth`` (N, 4) quaternions ``[x, y, z, w]`` body to world, and optional 0-d strings
``time_unit``, ``gyro_unit``, ``accel_unit`` (the same rule: stored or stated, never guessed).

**phyphox** (a folder, or the ``.zip`` the app shares): the export of a phyphox "simple
experiment" with the *Accelerometer* and *Gyroscope* sensors ticked (phyphox.org, RWTH
Aachen; free on Android and iOS). Its CSV export holds one file per sensor, each on that
sensor's own clock, plus ``meta/``::

    Accelerometer.csv   "Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)"
    Gyroscope.csv       "Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z (rad/s)"
    meta/device.csv     "property","value" (app version, device model, ...)
    meta/time.csv       "event","experiment time","system time","system time text" (START/PAUSE)

(the set and column names are those of phyphox-android's ``SimpleExperimentCreator``
export definitions; numbers are written like ``9.806650000E0``; time is seconds since the
experiment's start). Units are in the headers, so nothing needs stating. The accelerometer
includes gravity and follows Android's sign, +9.81 m/s² on z for a phone lying face up;
phyphox-iOS multiplies CoreMotion's readings (in g, -1 on z at rest) by -9.81 to match, so
both platforms agree with this library. phyphox's "Linear Acceleration" ("Acceleration
without g") leaves gravity out and is refused: tilt needs gravity.

**Sensor Logger** (a folder or zip; Kelvin Choi's app, Android and iOS): ``Gyroscope.csv``
and an accelerometer with gravity, each ``time`` (ns since the epoch), ``seconds_elapsed``
(s, used here), ``z, y, x``; gyro in rad/s, accelerometer in m/s² (the app's
``awesome-sensor-logger`` UNITS.md and COORDINATES.md). Its ``Accelerometer.csv`` has gravity
removed, so on Android ``TotalAcceleration.csv`` (Android's sign) is read; on iOS
``Accelerometer.csv`` + ``Gravity.csv`` are summed, in iOS's sign (gravity -z for a phone
face up) unless the app's "Standardise Units & Frames" was on, which no file records: there
``accel_sign`` must be given (-1 for the app's default, 1 when standardised).

Two clocks become one: the accelerometer is linearly interpolated onto the **gyro's**
timestamps, and gyro samples outside the accelerometer's time span are dropped (counted in
``repairs["gyro_outside_accel"]``). The gyro's clock is kept because the gyro is what gets
integrated: interpolating it would smooth the rates that the filters sum up, while the
accelerometer only steers tilt slowly, through the filter's time constant.

The accelerometer's sign
------------------------
This library wants +g along the body's up at rest (Android's convention, phyphox's, and the
course rig's). An app that writes CoreMotion's raw ``CMAccelerometerData`` (iOS, in g, -1 on
z at rest) needs ``accel_sign=-1`` and ``accel_unit="g"``. The sign cannot be found from the
data: the gravity direction in the body frame obeys the same equation whichever its sign.
With the wrong sign every estimate of tilt is upside down (errors near 180°). So a recording
whose accelerometer reads -g along an axis over its first second (CoreMotion's sign, or a device
lying face down or on its side with that axis down) is refused unless ``accel_sign`` is stated: -1
flips it, 1 uses it as it is (:func:`alohamora_lib.validate.validate_accel_sign`).

Reading safely
--------------
Every file is checked before it is opened (a regular file, not a pipe or a device) and read
within :func:`alohamora_lib.files.max_input_bytes`; a zip or an NPZ is inflated within the
limits of :func:`alohamora_lib.files.open_zip`, each NPZ member's header checked against its
size first. A zip holding several experiments (one folder each) is read only once one is
chosen (``experiment``). Readings beyond ``constants.MAX_SENSOR_RATE`` or
``MAX_SENSOR_ACCEL`` are refused with their sample. A CSV's body is parsed by numpy's C reader in one pass (a
10-million-row file in under a minute, in about its own size of memory).
"""
from __future__ import annotations

import csv
import io
import os
import re
import warnings
import zipfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from . import validate
from .constants import GRAVITY
from .errors import AlohamoraDataError, DataRepairWarning
from .files import validate_output_place, write_atomic, write_text
from .prepared import Prepared

__all__ = ["ACCEL_UNITS", "FORMATS", "GYRO_UNITS", "TIME_UNITS", "load_recording", "resample", "write_recording"]

#: Factor from each accepted time unit to seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: Factor from each accepted gyro unit to rad/s.
GYRO_UNITS = {"rad/s": 1.0, "deg/s": np.pi / 180}
#: Factor from each accepted accelerometer unit to m/s² (``g`` is :data:`~alohamora_lib.constants.GRAVITY`).
ACCEL_UNITS = {"m/s2": 1.0, "g": GRAVITY}
#: What :func:`write_recording` writes and :func:`load_recording` reads.
FORMATS = ("csv", "npz", "phyphox", "sensorlogger")

_ALIASES = {
    "time": {"s": ("s", "sec", "secs", "second", "seconds"), "ms": ("ms", "msec", "millisecond", "milliseconds"),
             "us": ("us", "µs", "μs", "usec", "microseconds"), "ns": ("ns", "nsec", "nanoseconds")},
    "gyro": {"rad/s": ("rad/s", "rads", "radps", "rad/sec", "rad_s", "rad s^-1", "rad*s^-1"),
             "deg/s": ("deg/s", "dps", "degs", "degps", "deg/sec", "deg_s", "°/s", "degrees/s")},
    "accel": {"m/s2": ("m/s2", "m/s^2", "m/s²", "ms2", "mps2", "m_s2", "m s^-2", "ms^-2", "m/s/s"),
              "g": ("g", "gs", "gee")},
}
_UNIT_OF = {kind: {alias: unit for unit, names in table.items() for alias in names}
            for kind, table in _ALIASES.items()}
_TIME_NAMES = ("t", "time", "timestamp", "ts", "time_stamp")
_GYRO = re.compile(r"^(?:gyro|gyr|gyroscope|gyroscope_rate|rate|omega|w|g|angular_velocity|angvel)[ _.-]?([xyz])$")
_ACCEL = re.compile(r"^(?:accel|acc|accelerometer|acceleration|a)[ _.-]?([xyz])$")
_QUAT = re.compile(r"^(?:truth|true|quat)?[ _.-]?q[ _.-]?([xyzw])$")
_BRACKET = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]\s*$")
_HOW = ("state the {kind} unit in the header (e.g. {example}) or pass {arg}=" + "{choices}")


def _how(kind: str) -> str:
    example, arg = {"time": ("'t[s]', 'time_ms', 'Time (s)'", "time_unit"),
                    "gyro": ("'gyro_x[rad/s]', 'gyro_x_dps', 'gyro_x (deg/s)'", "gyro_unit"),
                    "accel": ("'accel_x[m/s^2]', 'accel_x_g'", "accel_unit")}[kind]
    choices = {"time": TIME_UNITS, "gyro": GYRO_UNITS, "accel": ACCEL_UNITS}[kind]
    return _HOW.format(kind=kind, example=example, arg=arg, choices="|".join(choices))


def _unit(kind: str, text: str | None, where: str) -> str | None:
    """The canonical unit for ``text`` (as written in a header, a file or an argument), or an error."""
    if text is None:
        return None
    key = str(text).strip().lower().replace("**", "^")
    unit = _UNIT_OF[kind].get(key) or _UNIT_OF[kind].get(key.replace(" ", ""))
    if unit is None:
        raise AlohamoraDataError(f"{where}: unknown {kind} unit {text!r}; use one of {list(_ALIASES[kind])}")
    return unit


# --- reading ----------------------------------------------------------------------------------


def load_recording(path: str | os.PathLike, *, time_unit: str | None = None, gyro_unit: str | None = None,
                   accel_unit: str | None = None, accel_sign: int | None = None,
                   experiment: str | None = None) -> Prepared:
    """Read a recording in our CSV, NPZ, or a phyphox or Sensor Logger export (see the module's docstring).

    Parameters
    ----------
    path : path
        A ``.csv``/``.txt`` file, a ``.npz`` file, or a phone app's export (folder or ``.zip``).
    time_unit, gyro_unit, accel_unit : str, optional
        Units of the file's columns when its header does not state them: ``"s"|"ms"|"us"|"ns"``,
        ``"rad/s"|"deg/s"``, ``"m/s2"|"g"``. Where the header states one too, they must agree.
    accel_sign : {1, -1}, optional
        -1 for a file whose accelerometer reads -g along up at rest (CoreMotion's raw sign);
        default 1, except for a Sensor Logger export from iOS, where it must be stated. A recording
        whose accelerometer reads -g along an axis at rest (CoreMotion's sign, or a device face down) is
        refused unless it is stated: it is never flipped, nor used as it is, silently.
    experiment : str, optional
        A phone app's archive holding several experiments (one folder each): the folder to read.

    Returns
    -------
    Prepared
        ``t`` (N,) s from the first sample, ``timestamps`` (N,) the file's own, s; ``gyro``
        (N, 3) rad/s; ``accel`` (N, 3) m/s², +g up at rest; ``truth`` if the file carries
        it; ``number`` None, ``source`` the path; ``repairs`` counts what was dropped.
    """
    path = Path(path).expanduser()
    if accel_sign not in (None, 1, -1):
        raise AlohamoraDataError(f"{path}: accel_sign must be 1 or -1, got {accel_sign!r}")
    if not path.exists():
        raise AlohamoraDataError(f"{path}: no such file or folder")
    units = {"time": time_unit, "gyro": gyro_unit, "accel": accel_unit}
    units = {k: _unit(k, v, f"{path}: argument {k}_unit") for k, v in units.items()}
    repairs: dict = {}
    if path.is_dir() or path.suffix.lower() == ".zip":
        t, gyro, accel, truth, index = _read_phone(path, units, repairs, accel_sign, experiment)
    elif path.suffix.lower() == ".npz":
        t, gyro, accel, truth, index = _read_npz(path, units, repairs)
    elif path.suffix.lower() in (".csv", ".txt", ".tsv"):
        t, gyro, accel, truth, index = _read_csv_file(path, units, repairs)
    else:
        raise AlohamoraDataError(f"{path}: unknown recording format {path.suffix!r}; expected .csv, .npz, "
                                 "or a phyphox export (a folder or .zip holding Accelerometer.csv and Gyroscope.csv)")
    validate.validate_ranges(path, gyro, accel)
    if accel_sign is None:
        validate.validate_accel_sign(path, t, accel)
    accel = -accel if accel_sign == -1 else accel
    validate.validate_units(path, t, gyro, accel, _how)
    validate.report_time_jumps(path, t, repairs)
    validate.warn_short(path, t)
    return Prepared(number=None, t=t - t[0], timestamps=t, gyro=gyro, accel=accel, truth=truth, imu_index=index,
                    repairs=repairs, source=str(path))


def _split_header(cell: str) -> tuple[str, str | None]:
    """``'Gyroscope x (rad/s)'`` -> ``('gyroscope x', 'rad/s')``; ``'gyro_x_dps'`` -> ``('gyro_x', 'dps')``."""
    cell = cell.strip().strip('"').strip("'").strip().lower()
    m = _BRACKET.match(cell)
    if m:
        return m.group(1).strip(), m.group(2).strip()
    if "_" in cell:
        name, suffix = cell.rsplit("_", 1)
        if any(suffix in table for table in _UNIT_OF.values()) and (name in _TIME_NAMES or _role(name)):
            return name, suffix
    return cell, None


def _role(name: str) -> tuple[str, int] | None:
    """``('time', 0)``, ``('gyro', axis)``, ``('accel', axis)``, ``('truth', component)`` or None."""
    name = name.strip()
    if name in _TIME_NAMES:
        return "time", 0
    for kind, pattern, axes in (("gyro", _GYRO, "xyz"), ("accel", _ACCEL, "xyz"), ("truth", _QUAT, "xyzw")):
        m = pattern.match(name)
        if m:
            return kind, axes.index(m.group(1))
    return None


#: The longest header line read, characters: a longer one is not a header.
MAX_HEADER = 2**20


def _read_table(stream, where: str) -> tuple[list[str], np.ndarray]:
    """Header cells and an ``(N, C)`` float array of a delimited text (a text stream, or a str); errors name
    the line and the column.

    The body is parsed by numpy's C reader in one pass (memory: the array, about the size of the
    numbers); only a table it refuses is read again, row by row, to say where and what is wrong.
    """
    if isinstance(stream, str):
        stream = io.StringIO(stream)
    start, header = 0, ""
    while True:
        header = stream.readline(MAX_HEADER)
        if not header:
            raise AlohamoraDataError(f"{where}: empty: expected a header line naming the columns, then one row per "
                                     "sample")
        if len(header) >= MAX_HEADER and not header.endswith("\n"):
            raise AlohamoraDataError(f"{where}: line {start + 1} is over {MAX_HEADER} characters long: not a header "
                                     "naming the columns")
        start += 1
        if header.strip() and not header.lstrip().startswith("#"):
            break
    delimiter = max((";", "\t", ","), key=header.count)
    if header.count(delimiter) == 0:
        raise AlohamoraDataError(f"{where}: the first line {header.strip()[:60]!r} is not a header of several columns "
                                 "(comma, semicolon or tab separated)")
    names = [c.strip() for c in next(csv.reader([header], delimiter=delimiter))]
    body_at = stream.tell() if stream.seekable() else None
    data = None
    if body_at is not None:
        data = _fast_body(stream, delimiter, len(names))
        if data is None:
            stream.seek(body_at)
    if data is None:
        data = _exact_body(stream, delimiter, names, where, start)
    if not data.size:
        raise AlohamoraDataError(f"{where}: a header but no samples")
    return names, data


def _decimal_comma(cell: str) -> float:
    return float(cell.replace(",", "."))


def _fast_body(stream, delimiter: str, columns: int) -> np.ndarray | None:
    """The body by ``np.loadtxt`` (C, one pass), or None where it refuses the table (then read exactly)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": said as ours
            data = np.loadtxt(stream, delimiter=delimiter, ndmin=2, comments=None, quotechar='"', dtype=float,
                              converters=_decimal_comma if delimiter == ";" else None)
    except (ValueError, TypeError, OverflowError, MemoryError):
        return None
    if data.size and data.shape[1] != columns:
        return None
    return data.reshape(-1, columns) if not data.size else data


def _exact_body(stream, delimiter: str, names: list[str], where: str, start: int) -> np.ndarray:
    """The body row by row (rows of empty cells skipped), stopping at the first row that is not numbers."""
    from array import array

    values = array("d")
    reader = csv.reader(stream, delimiter=delimiter)
    line = start
    try:
        for row in reader:
            line = start + reader.line_num
            if not any(cell.strip() for cell in row):
                continue
            if len(row) != len(names):
                raise AlohamoraDataError(f"{where}: line {line} has {len(row)} values, the header {len(names)}")
            for j, cell in enumerate(row):
                try:
                    values.append(float(cell.replace(",", ".") if delimiter == ";" else cell))
                except ValueError:
                    why = (": an empty cell; a sensor logged at another rate leaves gaps: save each sensor in its "
                           "own CSV (Gyroscope.csv and Accelerometer.csv in one folder, read on their own clocks)"
                           if not cell.strip() else "")
                    shown = cell if len(cell) <= 40 else cell[:40] + f"... ({len(cell)} characters)"
                    raise AlohamoraDataError(f"{where}: line {line}, column {names[j]!r}: {shown!r} is not "
                                             f"a number{why}") from None
    except csv.Error as exc:
        raise AlohamoraDataError(f"{where}: line {start + reader.line_num}: not a table of numbers ({exc})") from None
    return np.frombuffer(values, dtype=float).reshape(-1, len(names)).copy()


def _columns(names: list[str], data: np.ndarray, where: str, units: dict, need=("time", "gyro", "accel")) -> dict:
    """``{kind: (values, unit)}`` for the kinds a table holds, resolving each unit (header or argument)."""
    found: dict = {}
    header_units: dict = {}
    for j, cell in enumerate(names):
        name, unit_text = _split_header(cell)
        if name.startswith("linear acceleration") or name.startswith("linear_acceleration"):
            raise AlohamoraDataError(f"{where}: column {cell!r} is acceleration without gravity; tilt needs the "
                                     "accelerometer with gravity (phyphox: the 'Accelerometer' sensor)")
        role = _role(name)
        if role is None:
            continue
        kind, axis = role
        if (kind, axis) in found:
            raise AlohamoraDataError(f"{where}: two columns are {kind} {('xyzw' if kind == 'truth' else 'xyz')[axis]}:"
                                     f" {names[found[(kind, axis)]]!r} and {cell!r}")
        found[(kind, axis)] = j
        if unit_text is not None and kind != "truth":
            header_units.setdefault(kind, set()).add(_unit(kind, unit_text, f"{where}: column {cell!r}"))
    out = {}
    for kind in ("time", "gyro", "accel", "truth"):
        axes = {"time": 1, "truth": 4}.get(kind, 3)
        have = [a for a in range(axes) if (kind, a) in found]
        if not have:
            if kind in need:
                raise AlohamoraDataError(f"{where}: no {kind} column{'s' if axes > 1 else ''} among {names}; "
                                         f"expected {_expected(kind)}")
            continue
        if len(have) < axes:
            missing = [("xyzw" if kind == "truth" else "xyz")[a] for a in range(axes) if a not in have]
            raise AlohamoraDataError(f"{where}: {kind} lacks axis {', '.join(missing)} (columns: {names})")
        values = data[:, [found[(kind, a)] for a in range(axes)]]
        if kind == "time":
            values = values[:, 0]
        if kind == "truth":
            out[kind] = (values, None)
            continue
        stated = header_units.get(kind, set())
        if len(stated) > 1:
            raise AlohamoraDataError(f"{where}: the {kind} columns carry different units {sorted(stated)}")
        header_unit = next(iter(stated)) if stated else None
        unit = header_unit or units[kind]
        if header_unit and units[kind] and header_unit != units[kind]:
            raise AlohamoraDataError(f"{where}: the header says the {kind} is in {header_unit}, the argument "
                                     f"{kind}_unit says {units[kind]}")
        if unit is None:
            raise AlohamoraDataError(f"{where}: the {kind} unit is not stated; " + _how(kind))
        out[kind] = (values, unit)
    return out


def _expected(kind: str) -> str:
    return {"time": f"one of {list(_TIME_NAMES)} (e.g. 't[s]'; rename a column such as 'micros' to 't[us]')",
            "gyro": "gyro_x, gyro_y, gyro_z (or gx.., wx..)",
            "accel": "accel_x, accel_y, accel_z (or ax.., acc_x..)", "truth": "qx, qy, qz, qw"}[kind]


def _time_seconds(where: str, values: np.ndarray, unit: str) -> np.ndarray:
    """Seconds, checked (:func:`~alohamora_lib.validate.validate_timestamps`); repeated ones are dropped later."""
    t = _scaled(values, TIME_UNITS[unit])
    validate.validate_timestamps(where, t)
    return t


def _scaled(values: np.ndarray, factor: float) -> np.ndarray:
    """``values * factor``, without a copy where the factor is 1 (a long recording's arrays are large)."""
    return values if factor == 1.0 else values * factor


def _finite(where: str, kind: str, values: np.ndarray) -> np.ndarray:
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.argmax(bad.any(axis=1)))
        raise AlohamoraDataError(f"{where}: {kind} holds {bad.sum()} NaN/Inf value(s), first at sample {row} (data "
                                 f"row {row + 1}); drop or fill those rows before loading")
    return values


def _truth(where: str, quats: np.ndarray | None) -> Rotation | None:
    if quats is None:
        return None
    quats = _finite(where, "truth", np.asarray(quats, float))
    norms = np.linalg.norm(quats, axis=1)
    if np.any(np.abs(norms - 1) > 0.01):
        i = int(np.argmax(np.abs(norms - 1)))
        raise AlohamoraDataError(f"{where}: truth quaternion {i} has norm {norms[i]:.3f}, not 1: expected [x, y, z, w] "
                                 "unit quaternions")
    return Rotation.from_quat(quats)


def _read_csv_file(path: Path, units: dict, repairs: dict):
    from .files import decode_text, open_input

    if path.name.lower() in (n.lower() for n in _PHONE_FILES):
        raise AlohamoraDataError(f"{path}: one sensor's file of a phone app's export; load the export's folder "
                                 f"({path.parent}) or its .zip, which holds the gyro and the accelerometer")
    with open_input(path, "a recording (a CSV text file)") as fh:
        head = fh.read(65536)
        _, encoding = decode_text(head, str(path), "a recording (a CSV text file)", partial=True)
        fh.seek(0)
        with io.TextIOWrapper(fh, encoding="utf-8-sig" if encoding == "UTF-8" else encoding, errors="strict",
                              newline="") as text:
            try:
                names, data = _read_table(text, str(path))
            except UnicodeDecodeError as exc:
                raise AlohamoraDataError(f"{path}: not {encoding} text after its first 64 kB ({exc.reason}); "
                                         "save it as UTF-8") from None
    cols = _columns(names, data, str(path), units)
    del data  # the columns are copies: the whole table goes before the arrays are checked
    return _assemble(str(path), cols, repairs)


def _assemble(where: str, cols: dict, repairs: dict):
    """Checked ``t, gyro, accel, truth`` from one table's columns (one clock)."""
    t = _time_seconds(where, *cols["time"])
    gyro = _scaled(_finite(where, "gyro", cols["gyro"][0]), GYRO_UNITS[cols["gyro"][1]])
    accel = _scaled(_finite(where, "accel", cols["accel"][0]), ACCEL_UNITS[cols["accel"][1]])
    quats = cols["truth"][0] if "truth" in cols else None
    t, (gyro, accel, quats), index = validate.drop_repeated(where, t, [gyro, accel, quats], repairs, "imu_repeated")
    return t, gyro, accel, _truth(where, quats), index


def read_npz(path: Path, what: str = "an NPZ recording (np.savez)") -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file, each member checked before it is inflated: its header's shape and
    type must fit the member's size (no absurd shape, no pickled object); a corrupt file or member is the
    library's error naming both."""
    from .files import input_problem, open_input, open_zip

    problem = input_problem(path)
    if problem:
        raise AlohamoraDataError(f"{path}: {problem}; expected {what}")
    with open_input(path, what) as fh:
        magic = fh.read(6)
    if magic == b"\x93NUMPY":
        raise AlohamoraDataError(f"{path}: a single .npy array (np.save), not an .npz archive of named arrays; "
                                 "save the recording with np.savez(path, t=..., gyro=..., accel=...)")
    if not magic.startswith(b"PK"):
        raise AlohamoraDataError(f"{path}: not a readable .npz file (it does not start like a zip archive); expected "
                                 f"{what}")
    arrays = {}
    with open_zip(path, what) as z:
        for info in z.infolist():
            if info.is_dir():
                continue
            key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            arrays[key] = _npz_member(z, info, path)
    return arrays


def _npz_member(z, info, path: Path) -> np.ndarray:
    """One member of an ``.npz``: its ``.npy`` header checked against the member's size, then the array."""
    from numpy.lib import format as npy

    where = f"{path}: member {info.filename}"
    try:
        with z.open(info) as fh:
            version = npy.read_magic(fh)
            header = npy.read_array_header_1_0 if version == (1, 0) else npy.read_array_header_2_0
            shape, fortran, dtype = header(fh, max_header_size=10000)
            if dtype.hasobject:
                raise AlohamoraDataError(f"{where}: holds Python objects (a pickle), not an array of numbers; "
                                         "not read")
            need = int(np.prod(shape, dtype=object)) * dtype.itemsize
            if need > info.file_size:
                raise AlohamoraDataError(f"{where}: its header announces shape {shape} of {dtype} "
                                         f"({need:.3g} bytes), the member holds {info.file_size}: corrupt")
            count = int(np.prod(shape, dtype=object))
            raw = fh.read(need)
            if len(raw) != need:
                raise AlohamoraDataError(f"{where}: truncated ({len(raw)} of {need} bytes)")
            a = np.frombuffer(raw, dtype=dtype, count=count)
            return a.reshape(shape[::-1]).T if fortran else a.reshape(shape)
    except AlohamoraDataError:
        raise
    except Exception as exc:  # zlib.error, a bad magic or header, a CRC mismatch: all corrupt
        raise AlohamoraDataError(f"{where}: not a readable array ({type(exc).__name__}: {exc})") from None


def _read_npz(path: Path, units: dict, repairs: dict):
    arrays = read_npz(path)
    missing = [k for k in ("t", "gyro", "accel") if k not in arrays]
    if missing:
        raise AlohamoraDataError(f"{path}: lacks {missing}; an NPZ recording holds t (N,), gyro (N, 3), accel (N, 3) "
                                 f"and optionally truth (N, 4) [x y z w] (it holds {sorted(arrays)})")
    cols = {}
    n = np.asarray(arrays["t"]).size
    for key, shape in (("t", (n,)), ("gyro", (n, 3)), ("accel", (n, 3)), ("truth", (n, 4))):
        a = arrays.get(key)
        if a is not None and (a.dtype.kind not in "fiu" or a.shape != shape):
            raise AlohamoraDataError(f"{path}: {key!r} must be numbers of shape {shape}, got {a.dtype} {a.shape}")
    for kind, key in (("time", "t"), ("gyro", "gyro"), ("accel", "accel"), ("truth", "truth")):
        if key not in arrays:
            continue
        a = arrays[key]
        if kind == "truth":
            cols[kind] = (a.astype(float), None)
            continue
        stored = arrays.get(f"{kind}_unit")
        stored = _unit(kind, str(stored[()]), f"{path}: '{kind}_unit'") if stored is not None else None
        if stored and units[kind] and stored != units[kind]:
            raise AlohamoraDataError(f"{path}: the file says the {kind} is in {stored}, the argument {kind}_unit "
                                     f"says {units[kind]}")
        unit = stored or units[kind]
        if unit is None:
            raise AlohamoraDataError(f"{path}: the {kind} unit is not stated; store '{kind}_unit' in the file or pass "
                                     f"{kind}_unit=" + "|".join({"time": TIME_UNITS, "gyro": GYRO_UNITS,
                                                                 "accel": ACCEL_UNITS}[kind]))
        cols[kind] = (a.astype(float), unit)
    if n < 2:
        raise AlohamoraDataError(f"{path}: fewer than two samples")
    return _assemble(str(path), cols, repairs)


_PHONE_FILES = ("Accelerometer.csv", "Gyroscope.csv", "TotalAcceleration.csv", "Gravity.csv")


def _phone_texts(path: Path, experiment: str | None = None) -> dict[str, tuple[str, str]]:
    """``{name: (where, text)}`` of the sensor files in a phone app's folder or zip (names case-insensitive).

    An archive holding the files of more than one experiment (in separate folders) is refused unless
    ``experiment`` names the folder to read.
    """
    from .files import decode_text, input_problem, open_zip, read_input_text, read_member

    texts = {}
    what = "a phone app's sensor file (CSV)"
    if path.is_dir():
        path = _experiment_folder(path, experiment)
        present = {p.name.lower(): p for p in _listed(path)}
        for name in _PHONE_FILES:
            p = present.get(name.lower())
            if p is not None:
                problem = input_problem(p)
                if problem:
                    raise AlohamoraDataError(f"{p}: {problem}; expected {what}")
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # the encoding: numbers and a header, any is fine
                    texts[name] = (str(p), read_input_text(p, what))
        held = sorted(present)
    else:
        with open_zip(path, "a phone app's export (a zip archive)") as z:
            files = [m for m in z.namelist() if not m.endswith("/") and not Path(m).name.startswith(".")
                     and "__MACOSX" not in Path(m).parts]
            folders = sorted({str(Path(m).parent) for m in files if Path(m).name.lower() == "gyroscope.csv"})
            inside = _one_experiment(path, folders, experiment)
            members = {Path(m).name.lower(): m for m in files if inside is None or str(Path(m).parent) == inside}
            for name in _PHONE_FILES:
                m = members.get(name.lower())
                if m is not None:
                    where = f"{path}:{m}"
                    texts[name] = (where, decode_text(read_member(z, m, path), where, what)[0])
            held = sorted(members)
    if "Gyroscope.csv" not in texts or not {"Accelerometer.csv", "TotalAcceleration.csv"} & set(texts):
        missing = [n for n in ("Accelerometer.csv", "Gyroscope.csv") if n not in texts]
        raise AlohamoraDataError(f"{path}: no {' or '.join(missing)} in it (it holds {held[:8] or 'nothing'}); "
                                 "a phyphox export of a simple experiment with the Accelerometer and Gyroscope "
                                 "sensors holds both")
    return texts


def _one_experiment(path: Path, folders: list[str], experiment: str | None) -> str | None:
    """The folder (inside ``path``) of the experiment to read, of ``folders`` that hold a Gyroscope.csv."""
    if experiment is not None:
        if experiment.strip("/") not in folders:
            raise AlohamoraDataError(f"{path}: no experiment {experiment!r} in it; it holds {folders}")
        return experiment.strip("/")
    if len(folders) > 1:
        raise AlohamoraDataError(
            f"{path}: holds {len(folders)} experiments ({', '.join(f + '/' for f in folders[:6])}); choose "
            f"one: pass experiment={folders[0]!r}, or load one experiment's folder")
    return folders[0] if folders else None


def _experiment_folder(path: Path, experiment: str | None) -> Path:
    """``path``, or the one of its subfolders that holds an experiment (``experiment`` chooses among several)."""
    if experiment is None and any(p.name.lower() == "gyroscope.csv" for p in _listed(path)):
        return path
    folders = sorted(p.name for p in _listed(path) if p.is_dir() and not p.name.startswith(".")
                     and any(q.name.lower() == "gyroscope.csv" for q in _listed(p)))
    inside = _one_experiment(path, folders, experiment)
    return path / inside if inside else path


def _listed(folder: Path) -> list[Path]:
    try:
        return sorted(folder.iterdir())
    except OSError as exc:
        raise AlohamoraDataError(f"{folder}: cannot list the folder ({exc.strerror or exc})") from None


def _sensor(where: str, text: str, kind: str, units: dict, repairs: dict, sensor_logger: bool):
    """One phone sensor file: ``(t s, values (M, 3) in the library's units, kept row indices)``."""
    names, data = _read_table(text, where)
    if sensor_logger:  # time,seconds_elapsed,z,y,x -- units fixed by the app (rad/s, m/s^2)
        lower = [n.strip().strip('"').lower() for n in names]
        missing = [c for c in ("seconds_elapsed", "x", "y", "z") if c not in lower]
        if missing:
            raise AlohamoraDataError(f"{where}: lacks {missing} (columns: {names}); Sensor Logger writes "
                                     "time, seconds_elapsed, z, y, x")
        fixed = {"gyro": "rad/s", "accel": "m/s2"}[kind]
        if units[kind] not in (None, fixed):
            raise AlohamoraDataError(f"{where}: Sensor Logger writes the {kind} in {fixed}, the argument "
                                     f"{kind}_unit says {units[kind]}")
        t = _time_seconds(where, data[:, lower.index("seconds_elapsed")], "s")
        values = data[:, [lower.index(a) for a in "xyz"]]
        unit = fixed
    else:
        cols = _columns(names, data, where, units, need=("time", kind))
        t = _time_seconds(where, *cols["time"])
        values, unit = cols[kind]
    values = _scaled(_finite(where, kind, values), (GYRO_UNITS if kind == "gyro" else ACCEL_UNITS)[unit])
    t, (values,), index = validate.drop_repeated(where, t, [values], repairs, f"{kind}_repeated")
    return t, values, index


def _read_phone(path: Path, units: dict, repairs: dict, accel_sign: int | None, experiment: str | None = None):
    """phyphox's or Sensor Logger's export: two clocks, the accelerometer interpolated onto the gyro's."""
    texts = _phone_texts(path, experiment)
    sensor_logger = "seconds_elapsed" in texts["Gyroscope.csv"][1].splitlines()[0].lower()
    tg, gyro, gyro_index = _sensor(*texts["Gyroscope.csv"], "gyro", units, repairs, sensor_logger)
    if not sensor_logger:
        ta, accel, _ = _sensor(*texts["Accelerometer.csv"], "accel", units, repairs, False)
    elif "TotalAcceleration.csv" in texts:   # Android: with gravity, Android's sign
        ta, accel, _ = _sensor(*texts["TotalAcceleration.csv"], "accel", units, repairs, True)
    elif "Gravity.csv" in texts:             # iOS: user acceleration + gravity, CoreMotion's sign by default
        if accel_sign is None:
            raise AlohamoraDataError(
                f"{path}: a Sensor Logger export from iOS (Accelerometer.csv without gravity, and Gravity.csv): its "
                "sign is iOS's (gravity -z for a phone face up) unless 'Standardise Units & Frames' was on: pass "
                "accel_sign=-1 (the app's default) or accel_sign=1 (standardised)")
        ta, user, _ = _sensor(*texts["Accelerometer.csv"], "accel", units, repairs, True)
        tgrav, grav, _ = _sensor(*texts["Gravity.csv"], "accel", units, repairs, True)
        accel = user + np.column_stack([np.interp(ta, tgrav, grav[:, k]) for k in range(3)])
    else:
        raise AlohamoraDataError(f"{path}: Sensor Logger's Accelerometer.csv is acceleration without gravity and "
                                 "there is no TotalAcceleration.csv (Android) or Gravity.csv (iOS) to add it back: "
                                 "record those too")
    inside = (tg >= ta[0]) & (tg <= ta[-1])
    dropped = int((~inside).sum())
    repairs["gyro_outside_accel"] = dropped
    if inside.sum() < 2:
        raise AlohamoraDataError(f"{path}: the gyro's and the accelerometer's clocks do not overlap (gyro "
                                 f"{tg[0]:.3f}-{tg[-1]:.3f} s, accelerometer {ta[0]:.3f}-{ta[-1]:.3f} s)")
    if dropped:
        warnings.warn(f"{path}: dropped {dropped} of {tg.size} gyro samples outside the accelerometer's time span "
                      f"({ta[0]:.3f}-{ta[-1]:.3f} s)", DataRepairWarning, stacklevel=3)
    tg, gyro = tg[inside], gyro[inside]
    repairs["accel_samples"] = int(ta.size)
    accel_on_gyro = np.column_stack([np.interp(tg, ta, accel[:, k]) for k in range(3)])
    return tg, gyro, accel_on_gyro, None, gyro_index[inside]


# --- writing ----------------------------------------------------------------------------------


def _arrays(source) -> tuple[np.ndarray, np.ndarray, np.ndarray, Rotation | None]:
    """``t, gyro, accel, truth`` of a :class:`Prepared`, a dict or an ``(t, gyro, accel[, truth])`` tuple."""
    if isinstance(source, Prepared):
        return source.timestamps, source.gyro, source.accel, source.truth
    if isinstance(source, dict):
        t, gyro, accel, truth = source["t"], source["gyro"], source["accel"], source.get("truth")
    else:
        t, gyro, accel, *rest = source
        truth = rest[0] if rest else None
    if truth is not None and not isinstance(truth, Rotation):
        truth = Rotation.from_quat(np.asarray(truth, float))
    return np.asarray(t, float), np.asarray(gyro, float), np.asarray(accel, float), truth


def write_recording(source, path: str | os.PathLike, format: str | None = None, *, time_unit: str = "s",
                    gyro_unit: str = "rad/s", accel_unit: str = "m/s2", accel_source=None,
                    force: bool = False) -> Path:
    """Write a recording that :func:`load_recording` reads back.

    Parameters
    ----------
    source : Prepared, dict or tuple
        ``t`` (N,) s, ``gyro`` (N, 3) rad/s, ``accel`` (N, 3) m/s² and optionally ``truth``
        (a Rotation or (N, 4) ``[x y z w]``); a :class:`Prepared` gives its ``timestamps``.
    path : path
        The file (``.csv``, ``.npz``) or, for a phone app, the export folder (or ``.zip``) to create.
    format : {"csv", "npz", "phyphox", "sensorlogger"}, optional
        Default: from the suffix (a path without one, or ``.zip``, is a phyphox export).
        ``"sensorlogger"`` writes the Android layout (``Gyroscope.csv``, ``TotalAcceleration.csv``).
    time_unit, gyro_unit, accel_unit : str
        Units to write (CSV and NPZ state them in the file); the phone apps' are fixed.
    accel_source : Prepared or (t, accel) tuple, optional
        Phone apps only: the accelerometer on a clock of its own (``t`` s, ``accel`` m/s²),
        as a phone records it; by default it shares the gyro's timestamps.
    force : bool
        Overwrite an existing file or phyphox folder; never a recording it was read from (``source``'s or
        ``accel_source``'s) nor a file inside a data folder, whatever ``force`` says (as the commands).

    Truth is written to CSV and NPZ; the phone apps' files have no place for it. Every format, a
    phone app's folder too, appears whole or not at all (written beside it, then renamed: a full disk
    or a file-size limit leaves nothing); a folder that cannot be written is named in one line.
    """
    path = Path(path)
    format = format or {".csv": "csv", ".npz": "npz", "": "phyphox", ".zip": "phyphox"}.get(path.suffix.lower())
    if format not in FORMATS:
        raise AlohamoraDataError(f"{path}: unknown format {format!r}; choose one of {list(FORMATS)}")
    read = [Path(s.source) for s in (source, accel_source) if isinstance(s, Prepared) and s.source
            and Path(s.source).exists()]
    validate_output_place(path, inputs=read, roots=[r for r in read if r.is_dir()])
    if path.exists() and not force:
        raise AlohamoraDataError(f"{path}: exists; pass force=True to overwrite it")
    t, gyro, accel, truth = _arrays(source)
    units = {k: _unit(k, v, f"{path}: {k}_unit") for k, v in
             (("time", time_unit), ("gyro", gyro_unit), ("accel", accel_unit))}
    if format in ("phyphox", "sensorlogger"):
        return _write_phone(path, format, t, gyro, accel, accel_source)
    tw, gw, aw = t / TIME_UNITS[units["time"]], gyro / GYRO_UNITS[units["gyro"]], accel / ACCEL_UNITS[units["accel"]]
    if format == "npz":
        arrays = {"t": tw, "gyro": gw, "accel": aw, "time_unit": np.array(units["time"]),
                  "gyro_unit": np.array(units["gyro"]), "accel_unit": np.array(units["accel"])}
        if truth is not None:
            arrays["truth"] = truth.as_quat()
        return write_atomic(path, lambda fh: np.savez(fh, **arrays))
    u = {"time": units["time"], "gyro": units["gyro"], "accel": "m/s^2" if units["accel"] == "m/s2" else "g"}
    header = ([f"t[{u['time']}]"] + [f"gyro_{a}[{u['gyro']}]" for a in "xyz"]
              + [f"accel_{a}[{u['accel']}]" for a in "xyz"])
    table = [tw[:, None], gw, aw]
    if truth is not None:
        header += [f"truth_q{c}" for c in "xyzw"]
        table.append(truth.as_quat())
    buf = io.StringIO()
    np.savetxt(buf, np.hstack(table), delimiter=",", fmt="%.10g", header=",".join(header), comments="")
    return write_text(path, buf.getvalue())


def _phyphox_csv(header: list[str], columns: np.ndarray) -> str:
    """phyphox's "CSV (Comma, decimal point)": quoted header, numbers like ``9.806650000E0``."""
    lines = [",".join(f'"{h}"' for h in header)]
    lines += [",".join(_phyphox_number(v) for v in row) for row in columns]
    return "\n".join(lines) + "\n"


def _phyphox_number(v: float) -> str:
    mantissa, exponent = f"{v:.9E}".split("E")
    return f"{mantissa}E{int(exponent)}"


def _sensor_logger_csv(t: np.ndarray, values: np.ndarray, start: float) -> str:
    """Sensor Logger's columns: ``time`` (ns since the epoch), ``seconds_elapsed`` (s), ``z, y, x``."""
    epoch_ns = 1_700_000_000 * 10**9  # a fixed, made-up start: the same bytes every time
    lines = ["time,seconds_elapsed,z,y,x"]
    lines += [f"{epoch_ns + int(round((tk - start) * 1e9))},{tk - start:.9f},{v[2]:.10g},{v[1]:.10g},{v[0]:.10g}"
              for tk, v in zip(t, values)]
    return "\n".join(lines) + "\n"


def _write_phone(path: Path, format: str, t, gyro, accel, accel_source) -> Path:
    ta = t
    if isinstance(accel_source, Prepared):
        ta, accel = accel_source.timestamps, accel_source.accel
    elif accel_source is not None:
        ta, accel = (np.asarray(a, float) for a in accel_source)
    start = min(t[0], ta[0])
    end = max(t[-1], ta[-1]) - start
    if format == "sensorlogger":
        files = {"Gyroscope.csv": _sensor_logger_csv(t, gyro, start),
                 "TotalAcceleration.csv": _sensor_logger_csv(ta, accel, start)}
    else:
        files = {
            "Accelerometer.csv": _phyphox_csv(["Time (s)"] + [f"Acceleration {a} (m/s^2)" for a in "xyz"],
                                              np.column_stack([ta - start, accel])),
            "Gyroscope.csv": _phyphox_csv(["Time (s)"] + [f"Gyroscope {a} (rad/s)" for a in "xyz"],
                                          np.column_stack([t - start, gyro])),
            "meta/device.csv": '"property","value"\n"version","alohamora_lib.recording"\n"deviceModel","simulated"\n',
            "meta/time.csv": ('"event","experiment time","system time","system time text"\n'
                              '"START",0.000000000E0,0.000000000E0,"1970-01-01 00:00:00.000 UTC+00:00"\n'
                              f'"PAUSE",{_phyphox_number(end)},{_phyphox_number(end)},'
                              '"1970-01-01 00:00:00.000 UTC+00:00"\n'),
        }
    if path.suffix.lower() == ".zip":
        def archive(fh):
            with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as z:
                for name, text in files.items():
                    info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))  # fixed: the same bytes every time
                    info.compress_type = zipfile.ZIP_DEFLATED
                    z.writestr(info, text)
        return write_atomic(path, archive)
    return _write_folder(path, files)


def _write_folder(path: Path, files: dict[str, str]) -> Path:
    """The export folder ``path`` holding ``files`` (name: text), whole or not at all: written into a hidden
    folder beside it, then renamed into place (an older ``path`` replaced only then)."""
    import shutil

    from .files import staging_folder

    try:
        staging = staging_folder(path)
    except OSError as exc:
        raise AlohamoraDataError(f"{path}: cannot write it ({exc.strerror or exc})") from None
    old = None
    try:
        for name, text in files.items():
            target = staging / name
            target.parent.mkdir(parents=True, exist_ok=True)
            with open(target, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        old = path.parent / f"{staging.name}.old" if path.exists() else None
        if old is not None:
            os.replace(path, old)  # force: the old export aside, then the new one in
        os.replace(staging, path)
        if old is not None:
            shutil.rmtree(old) if old.is_dir() and not old.is_symlink() else old.unlink()
    except OSError as exc:  # a full disk, a file-size limit: nothing half-written is left
        if old is not None and old.exists() and not path.exists():
            os.replace(old, path)  # the old export back in its place
        raise AlohamoraDataError(f"{path}: cannot write it ({exc.strerror or exc}); nothing half-written was "
                                 "left") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return path


# --- rates ------------------------------------------------------------------------------------


def resample(prep: Prepared, rate: float) -> Prepared:
    """The same recording on a uniform clock of ``rate`` Hz: gyro and accel interpolated linearly, truth SLERPed.

    Going down in rate this keeps every sample's value at the new instants (no
    anti-alias filter): a fair model of a slower sensor only while the motion is slower
    than half the new rate.
    """
    from scipy.spatial.transform import Slerp

    if not (np.isfinite(rate) and rate > 0):
        raise AlohamoraDataError(f"rate must be a positive number of Hz, got {rate}")
    t = np.arange(prep.t[0], prep.t[-1], 1.0 / rate)
    gyro = np.column_stack([np.interp(t, prep.t, prep.gyro[:, k]) for k in range(3)])
    accel = np.column_stack([np.interp(t, prep.t, prep.accel[:, k]) for k in range(3)])
    truth = Slerp(prep.t, prep.truth)(t) if prep.truth is not None else None
    return Prepared(number=None, t=t, timestamps=t + (prep.timestamps[0] - prep.t[0]), gyro=gyro, accel=accel,
                    truth=truth, repairs=dict(prep.repairs), source=f"{prep.source} resampled to {rate:g} Hz")
