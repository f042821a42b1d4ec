"""Finding and loading data in the course's file layout (the prepared value: :mod:`alohamora_lib.prepared`).

::

    ROOT/
      IMUParams.mat                    IMUParams (2, 3): accel scale row, accel bias row
      Train/IMU/imuRawN.mat            vals (6, N) raw counts [ax ay az wz wx wy], ts (1, N) s
      Train/Vicon/viconRotN.mat        rots (3, 3, M) body-to-world rotations, ts (1, M) s
      Test/IMU/imuRawN.mat             IMU only, no ground truth

The data root is chosen in this order: the ``root`` argument, the
``ALOHAMORA_DATA`` environment variable, ``data/course/`` in the repository
(git-ignored, where a student drops the course folder), and finally the
generated default data in ``data/``. The choice is reported in one line.
"""
from __future__ import annotations

import functools
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.io

from . import validate
from .errors import AlohamoraDataError, DataRootWarning, printable
from .files import input_problem, is_data_layout, kind_of, link_problem as _link_problem, open_input

ENV_VAR = "ALOHAMORA_DATA"


def _default_data() -> Path:
    """The generated default data: inside the installed package, or the repository's ``data/``."""
    here = Path(__file__).resolve().parent
    shipped = here / "default_data"  # where ``pip install .`` puts the repository's data/
    return shipped if shipped.is_dir() else here.parent / "data"


#: The repository's ``data/`` folder: generated default data, and ``course/`` for the real data.
REPO_DATA = _default_data()
DEFAULT_ROOT = REPO_DATA
COURSE_DROP = REPO_DATA / "course"

#: File names of a set's IMU and Vicon data; the number may be zero-padded (``imuRaw01.mat`` is set 1).
_NAMES = {"IMU": re.compile(r"^imuRaw(\d+)\.mat$"), "Vicon": re.compile(r"^viconRot(\d+)\.mat$")}
_EXPECTED = {"IMU": "imuRawN.mat", "Vicon": "viconRotN.mat"}
_reported: set[str] = set()


def _os_errors_as_ours(fn):
    """The operating system's refusals (a folder that cannot be entered, say) as the library's one error."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except OSError as exc:
            where = exc.filename if exc.filename is not None else "the data folder"
            raise AlohamoraDataError(f"{where}: cannot read it ({exc.strerror or exc})") from None
    return wrapper


@dataclass(frozen=True)
class DataRoot:
    """A chosen data folder and why it was chosen."""

    path: Path
    reason: str

    def __str__(self) -> str:
        return f"data: {self.path} ({self.reason})"


@dataclass(frozen=True)
class DatasetInfo:
    """One set found under a root: its number, ``'Train'`` or ``'Test'``, whether Vicon exists, and its files."""

    number: int
    split: str
    has_vicon: bool
    imu: Path | None = None
    vicon: Path | None = None


@dataclass
class Dataset:
    """The raw arrays of one set, exactly as the files hold them.

    Attributes
    ----------
    number : int
        Set number (``imuRawN.mat``).
    vals : (6, N) ndarray
        Raw 10-bit counts, rows ``[ax, ay, az, wz, wx, wy]``.
    imu_ts : (N,) ndarray
        IMU timestamps, unix seconds.
    params : (2, 3) ndarray
        ``IMUParams``: accelerometer scale (row 0) and bias (row 1), per axis.
    rots : (3, 3, M) ndarray or None
        Vicon body-to-world rotation matrices, as in the file (may hold NaN frames).
    vicon_ts : (M,) ndarray or None
        Vicon timestamps, unix seconds.
    paths : dict
        Source file of each array: keys ``'imu'``, ``'params'`` and ``'vicon'``.
    repairs : dict
        What loading repaired, with counts: ``imu_not_finite`` and ``imu_repeated`` (samples
        dropped), ``vicon_repeated`` (frames dropped), ``imu_time_jumps`` (steps over 0.1 s).
    """

    number: int
    vals: np.ndarray
    imu_ts: np.ndarray
    params: np.ndarray
    rots: np.ndarray | None = None
    vicon_ts: np.ndarray | None = None
    paths: dict = field(default_factory=dict)
    repairs: dict = field(default_factory=dict)

    @property
    def has_vicon(self) -> bool:
        return self.rots is not None


@_os_errors_as_ours
def resolve_root(root: str | os.PathLike | None = None, report: bool = True) -> DataRoot:
    """Choose the data folder (argument, ``$ALOHAMORA_DATA``, ``data/course/``, default data).

    Parameters
    ----------
    root : path, optional
        An explicit folder; it wins when given.
    report : bool
        Print the choice in one line (once per process for each choice).
    """
    if root is not None:
        chosen = DataRoot(Path(root).expanduser(), "given as argument")
        if not chosen.path.is_dir():
            problem = _layout_problem(chosen.path)
            raise AlohamoraDataError(f"data folder {chosen.path} ({chosen.reason}) {problem}")
    else:
        chosen = _implicit_root()
    key = str(_resolved(chosen.path))
    if report and key not in _reported:
        _reported.add(key)
        print(printable(str(chosen)))
    return chosen


def _resolved(path: Path) -> Path:
    """``path.resolve()``, or ``path`` itself where it cannot be resolved (a symlink loop)."""
    try:
        return path.resolve()
    except (OSError, RuntimeError):
        return path


def _listing(folder: Path, limit: int = 8) -> list[str]:
    """The first names in ``folder``, sorted; an unreadable folder raises the library's error."""
    try:
        return sorted(p.name for p in folder.iterdir())[:limit]
    except OSError as exc:
        raise AlohamoraDataError(f"{folder}: cannot list the folder ({exc.strerror or exc})") from None


def _layout_problem(path: Path) -> str | None:
    """Why ``path`` is not a data folder in the course layout, or None if it is one."""
    link = _link_problem(path)
    if link:
        return link
    if path.exists() and not path.is_dir():
        return f"is {kind_of(path)}, not a folder"
    if not path.is_dir():
        return "does not exist"
    if not is_data_layout(path):
        try:
            held = _listing(path)
        except AlohamoraDataError:
            return "cannot be read (permission denied?)"
        return f"has no Train/IMU or Test/IMU in it (it holds {held or 'nothing'})"
    return None


def _implicit_root() -> DataRoot:
    """``$ALOHAMORA_DATA``, then ``data/course/``, then the default data; a wrong folder falls back loudly."""
    fallback = f"generated default data; set ${ENV_VAR} or fill data/course/ for the course data"
    if os.environ.get(ENV_VAR):
        path = Path(os.environ[ENV_VAR]).expanduser()
        if not path.is_absolute() and not path.is_dir() and (REPO_DATA.parent / path).is_dir():
            path = REPO_DATA.parent / path  # relative to the repository, e.g. from a notebook's folder
        problem = _layout_problem(path)
        if problem is None:
            return DataRoot(path, f"from ${ENV_VAR}")
        warnings.warn(f"${ENV_VAR}={os.environ[ENV_VAR]} ({_resolved(path)}): {problem}; "
                      "using the generated default data instead", DataRootWarning, stacklevel=3)
        return DataRoot(DEFAULT_ROOT, f"fallback: ${ENV_VAR} is not a data folder")
    if COURSE_DROP.is_dir() and any(COURSE_DROP.iterdir()):
        candidates = [COURSE_DROP] + sorted(p for p in COURSE_DROP.iterdir() if p.is_dir())
        for path in candidates:  # the course folder itself, or dropped in as a subfolder
            if _layout_problem(path) is None:
                return DataRoot(path, "course data found in data/course/")
        warnings.warn(f"data/course/ ({COURSE_DROP}): {_layout_problem(COURSE_DROP)}; "
                      "using the generated default data instead", DataRootWarning, stacklevel=3)
        return DataRoot(DEFAULT_ROOT, "fallback: data/course/ holds no data sets")
    return DataRoot(DEFAULT_ROOT, fallback)


@_os_errors_as_ours
def find_datasets(root: str | os.PathLike | None = None) -> list[DatasetInfo]:
    """List the sets under a root, sorted by number.

    A set is an ``imuRawN.mat`` in ``Train/IMU`` or ``Test/IMU``, with its Vicon partner
    ``viconRotN.mat`` in the split's ``Vicon`` folder (required in ``Train``). A set number
    must name exactly one recording: a file named like data that is not a readable file
    (a folder, a broken link), a ``.mat`` file not named like the course's, two files for one
    number (``imuRaw1.mat`` and ``imuRaw01.mat``, or set 1 in both ``Train`` and ``Test``),
    and a file without its partner are errors that name the files.
    """
    base = resolve_root(root).path
    files = {split: {kind: _data_files(base / split / kind, kind) for kind in ("IMU", "Vicon")}
             for split in ("Train", "Test")}
    found = []
    for split, kinds in files.items():
        imu, vicon = kinds["IMU"], kinds["Vicon"]
        for n in sorted(set(vicon) - set(imu)):
            raise AlohamoraDataError(
                f"{vicon[n]}: Vicon data without its IMU partner: expected {base / split / 'IMU' / f'imuRaw{n}.mat'}")
        for n, path in sorted(imu.items()):
            if split == "Train" and n not in vicon:
                raise AlohamoraDataError(
                    f"{path}: a training set without its Vicon partner: expected "
                    f"{base / split / 'Vicon' / f'viconRot{n}.mat'} (move the IMU file to Test/IMU for a set "
                    "without ground truth)")
            found.append(DatasetInfo(n, split, n in vicon, path, vicon.get(n)))
    numbers = [d.number for d in found]
    twice = sorted({n for n in numbers if numbers.count(n) > 1})
    if twice:
        both = [str(d.imu) for d in found if d.number == twice[0]]
        raise AlohamoraDataError(f"set {twice[0]} is in both Train and Test: {both}; a set number must name "
                                 "one recording: remove or renumber one of them")
    if not found:
        present = _listing(base) if base.is_dir() else []
        raise AlohamoraDataError(
            f"no data sets in {base}: expected Train/IMU/imuRawN.mat or Test/IMU/imuRawN.mat; "
            f"the folder holds {present or 'nothing'}")
    return sorted(found, key=lambda d: d.number)


def _data_files(folder: Path, kind: str) -> dict[int, Path]:
    """``{set number: file}`` of the ``kind`` (``"IMU"`` or ``"Vicon"``) files in ``folder``, refusing doubt."""
    if not folder.exists() and not folder.is_symlink():
        return {}
    if not folder.is_dir():
        raise AlohamoraDataError(f"{folder}: {_layout_problem(folder) or 'is not a folder'}; expected a folder "
                                 f"of {_EXPECTED[kind]} files")
    try:
        entries = sorted(folder.iterdir())
    except OSError as exc:
        raise AlohamoraDataError(f"{folder}: cannot list the folder ({exc.strerror or exc})") from None
    out: dict[int, Path] = {}
    for path in entries:
        if path.name.startswith("."):  # hidden files, macOS's ._imuRaw1.mat
            continue
        m = _NAMES[kind].match(path.name)
        if m is None:
            if path.name.lower().endswith(".mat"):
                raise AlohamoraDataError(
                    f"{path}: a .mat file in {kind}/ not named {_EXPECTED[kind]}; rename it (e.g. "
                    f"{_EXPECTED[kind].replace('N', '1')}) or move it out of the data folder")
            continue
        problem = input_problem(path)
        if problem is not None:
            raise AlohamoraDataError(f"{path}: {problem}; expected a MATLAB file")
        n = int(m.group(1))
        if n in out:
            raise AlohamoraDataError(f"set {n} has two {kind} files: {out[n]} and {path}; a set number must name "
                                     "one recording: remove or renumber one of them")
        out[n] = path
    return out


@_os_errors_as_ours
def read_mat(path: Path, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Read the named arrays of a MATLAB file; raise :class:`AlohamoraDataError` naming the file."""
    path = Path(path)
    problem = input_problem(path)
    if problem == "does not exist":
        siblings = _listing(path.parent, limit=20) if path.parent.is_dir() else []
        raise AlohamoraDataError(f"{path}: file not found; its folder holds {siblings or 'nothing'}")
    if problem:
        raise AlohamoraDataError(f"{path}: {problem}; expected a MATLAB file")
    with open_input(path, "a MATLAB file") as fh:
        head = fh.read(128)
    if not head:
        raise AlohamoraDataError(f"{path}: the file is empty (0 bytes); copy it again from the course data")
    if head.startswith(b"\x89HDF") or b"MATLAB 7.3" in head:
        raise AlohamoraDataError(
            f"{path}: a MATLAB v7.3 (HDF5) file, which this library does not read; re-save it in MATLAB "
            "with save(name, 'vals', 'ts', '-v7') (or 'rots', 'ts' / 'IMUParams')")
    if not head.startswith(b"MATLAB") and all(32 <= b < 127 or b in b"\r\n\t" for b in head):
        first = head.decode("ascii").splitlines()[0][:40]
        raise AlohamoraDataError(
            f"{path}: a text file (it starts with {first!r}), not a MATLAB .mat file; save the arrays "
            "with MATLAB's save or scipy.io.savemat")
    _check_inflated(path, keys)
    try:
        content = scipy.io.loadmat(path, variable_names=list(keys))  # only these: not a large extra variable
    except PermissionError as exc:
        raise AlohamoraDataError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    except Exception as exc:  # scipy raises many kinds for broken files
        raise AlohamoraDataError(f"{path}: not a readable MATLAB v5 file ({type(exc).__name__}: {exc})") from None
    missing = [k for k in keys if k not in content]
    if missing:
        have = sorted(name for name, _, _ in _variables(path))
        raise AlohamoraDataError(f"{path}: missing key(s) {missing}; the file holds {have}")
    out = {}
    for k in keys:
        arr = np.asarray(content[k])
        if arr.dtype.kind not in "iuf":  # not bool, complex, text, cell or struct
            raise AlohamoraDataError(f"{path}: '{k}' must be real numbers, got dtype {arr.dtype}")
        out[k] = arr
    return out


def _check_inflated(path: Path, keys) -> None:
    """Refuse, from the file's headers, variables that would inflate far beyond the file (a compressed bomb)."""
    from .files import MAX_RATIO, RATIO_FREE, max_input_bytes, size_text

    sizes = {name: int(np.prod(shape, dtype=object)) * 8 for name, shape, _ in _variables(path) if name in keys}
    announced = sum(sizes.values())
    size = max(path.stat().st_size, 1)
    if announced > max_input_bytes() or (announced > RATIO_FREE and announced > MAX_RATIO * size):
        raise AlohamoraDataError(
            f"{path}: {', '.join(repr(k) for k in sizes)} would inflate to {size_text(announced)} from a file of "
            f"{size_text(size)} ({announced / size:.0f} times, more than the {MAX_RATIO} any recording needs, or "
            "over the input limit): not read")


def _variables(path: Path) -> list:
    """``scipy.io.whosmat``: the variables' names, shapes and classes, without reading their values."""
    try:
        return scipy.io.whosmat(path)
    except Exception:  # the file already read once: what it holds is only for the message
        return []


@_os_errors_as_ours
def load_params(root: str | os.PathLike | None = None) -> np.ndarray:
    """``IMUParams`` of a root, ``(2, 3)``: accelerometer scale row and bias row."""
    path = resolve_root(root).path / "IMUParams.mat"
    params = np.asarray(read_mat(path, ("IMUParams",))["IMUParams"], dtype=float)
    validate.validate_imu_params(path, params)
    return params


def set_number(number) -> int:
    """``number`` as a set number: a whole number (``1``, ``1.0``, ``"1"`` or ``"01"``), else the library's error."""
    if isinstance(number, (bool, np.bool_)):
        raise AlohamoraDataError(f"a set number must be a whole number like 1, got {number!r}")
    if isinstance(number, str) and number.strip().isdigit():
        return int(number.strip())
    if isinstance(number, (int, np.integer)):
        return int(number)
    if isinstance(number, (float, np.floating)) and float(number).is_integer():
        return int(number)
    raise AlohamoraDataError(f"a set number must be a whole number like 1 (imuRaw1.mat), got {number!r} "
                             f"({type(number).__name__})")


@_os_errors_as_ours
def load_dataset(number: int, root: str | os.PathLike | None = None) -> Dataset:
    """Load one set's raw arrays (IMU, IMUParams and, for training sets, Vicon).

    Parameters
    ----------
    number : int
        Set number, as in ``imuRawN.mat`` (``1.0`` and ``"1"`` mean set 1).
    root : path, optional
        Data folder; see :func:`resolve_root` for the order in which one is chosen.

    The timestamps, the counts and the sample periods are checked (:mod:`alohamora_lib.validate`).
    """
    number = set_number(number)
    base = resolve_root(root).path
    infos = {d.number: d for d in find_datasets(base)}
    if number not in infos:
        raise AlohamoraDataError(f"no set {number} in {base}; available sets: {sorted(infos)}")
    info = infos[number]
    imu_path = info.imu
    imu = read_mat(imu_path, ("vals", "ts"))
    vals = imu["vals"]
    if vals.ndim != 2 or vals.shape[0] != 6:
        raise AlohamoraDataError(f"{imu_path}: 'vals' must be 6xN [ax ay az wz wx wy], got shape {vals.shape}")
    imu_ts = validate.as_timestamps(imu_path, imu["ts"], vals.shape[1])
    repairs: dict = {}
    keep = validate.keep_samples(imu_path, "IMU samples", np.all(np.isfinite(vals), axis=0), repairs,
                                 "imu_not_finite", "NaN/Inf counts")
    keep &= validate.keep_samples(imu_path, "IMU samples", validate.not_repeated(imu_ts), repairs, "imu_repeated",
                                  "repeated timestamps")
    vals, imu_ts = vals[:, keep], imu_ts[keep]
    validate.validate_counts(imu_path, vals)
    validate.validate_sample_period(imu_path, imu_ts, "an IMU")
    validate.report_time_jumps(imu_path, imu_ts, repairs)
    params_path = base / "IMUParams.mat"
    ds = Dataset(number, vals, imu_ts, load_params(base), paths={"imu": imu_path, "params": params_path},
                 repairs=repairs)
    if info.has_vicon:
        vicon_path = info.vicon
        vic = read_mat(vicon_path, ("rots", "ts"))
        rots = np.asarray(vic["rots"], dtype=float)
        if rots.ndim != 3 or rots.shape[:2] != (3, 3):
            raise AlohamoraDataError(f"{vicon_path}: 'rots' must be 3x3xM, got shape {rots.shape}")
        vicon_ts = validate.as_timestamps(vicon_path, vic["ts"], rots.shape[2])
        validate.validate_sample_period(vicon_path, vicon_ts, "a motion-capture system")
        keep = validate.keep_samples(vicon_path, "Vicon frames", validate.not_repeated(vicon_ts), repairs,
                                     "vicon_repeated", "repeated timestamps")
        ds.rots, ds.vicon_ts = rots[:, :, keep], vicon_ts[keep]
        ds.paths["vicon"] = vicon_path
    return ds
