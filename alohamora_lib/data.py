"""Finding and loading data in the course's file layout.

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

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.io

from .errors import AlohamoraDataError

ENV_VAR = "ALOHAMORA_DATA"
#: The repository's ``data/`` folder: generated default data, and ``course/`` for the real data.
REPO_DATA = Path(__file__).resolve().parent.parent / "data"
DEFAULT_ROOT = REPO_DATA
COURSE_DROP = REPO_DATA / "course"

_IMU_NAME = re.compile(r"^imuRaw(\d+)\.mat$")
_reported: set[str] = set()


@dataclass(frozen=True)
class DataRoot:
    """A chosen data folder and why it was chosen."""

    path: Path
    reason: str

    def __str__(self) -> str:
        return f"data: {self.path} ({self.reason})"


@dataclass(frozen=True)
class DatasetInfo:
    """One set found under a root: its number, ``'Train'`` or ``'Test'``, and whether Vicon exists."""

    number: int
    split: str
    has_vicon: bool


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
    """

    number: int
    vals: np.ndarray
    imu_ts: np.ndarray
    params: np.ndarray
    rots: np.ndarray | None = None
    vicon_ts: np.ndarray | None = None
    paths: dict = field(default_factory=dict)

    @property
    def has_vicon(self) -> bool:
        return self.rots is not None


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
    elif os.environ.get(ENV_VAR):
        path = Path(os.environ[ENV_VAR]).expanduser()
        if not path.is_absolute() and not path.is_dir() and (REPO_DATA.parent / path).is_dir():
            path = REPO_DATA.parent / path  # relative to the repository, e.g. from a notebook's folder
        chosen = DataRoot(path, f"from ${ENV_VAR}")
    elif (COURSE_DROP / "IMUParams.mat").is_file():
        chosen = DataRoot(COURSE_DROP, "course data found in data/course/")
    else:
        chosen = DataRoot(DEFAULT_ROOT, f"generated default data; set ${ENV_VAR} or fill data/course/ for the course data")
    if not chosen.path.is_dir():
        raise AlohamoraDataError(f"data folder {chosen.path} ({chosen.reason}) does not exist")
    key = str(chosen.path.resolve())
    if report and key not in _reported:
        _reported.add(key)
        print(chosen)
    return chosen


def find_datasets(root: str | os.PathLike | None = None) -> list[DatasetInfo]:
    """List the sets under a root, sorted by number.

    A set is an ``imuRawN.mat`` in ``Train/IMU`` or ``Test/IMU``; it has Vicon when
    ``Train/Vicon/viconRotN.mat`` exists.
    """
    base = resolve_root(root).path
    found = []
    for split in ("Train", "Test"):
        folder = base / split / "IMU"
        if not folder.is_dir():
            continue
        for f in folder.iterdir():
            m = _IMU_NAME.match(f.name)
            if m:
                n = int(m.group(1))
                vicon = base / split / "Vicon" / f"viconRot{n}.mat"
                found.append(DatasetInfo(n, split, vicon.is_file()))
    if not found:
        present = sorted(p.name for p in base.iterdir()) if base.is_dir() else []
        raise AlohamoraDataError(
            f"no data sets in {base}: expected Train/IMU/imuRawN.mat or Test/IMU/imuRawN.mat; "
            f"the folder holds {present or 'nothing'}")
    return sorted(found, key=lambda d: d.number)


def read_mat(path: Path, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Read the named arrays of a MATLAB file; raise :class:`AlohamoraDataError` naming the file."""
    path = Path(path)
    if not path.is_file():
        siblings = sorted(p.name for p in path.parent.iterdir()) if path.parent.is_dir() else []
        raise AlohamoraDataError(f"{path}: file not found; its folder holds {siblings or 'nothing'}")
    with open(path, "rb") as fh:
        head = fh.read(128)
    if head.startswith(b"\x89HDF") or b"MATLAB 7.3" in head:
        raise AlohamoraDataError(
            f"{path}: a MATLAB v7.3 (HDF5) file; re-save it in MATLAB with save(name, '-v7')")
    try:
        content = scipy.io.loadmat(path)
    except Exception as exc:  # scipy raises many kinds for broken files
        raise AlohamoraDataError(f"{path}: not a readable MATLAB v5 file ({type(exc).__name__}: {exc})") from None
    missing = [k for k in keys if k not in content]
    if missing:
        have = sorted(k for k in content if not k.startswith("__"))
        raise AlohamoraDataError(f"{path}: missing key(s) {missing}; the file holds {have}")
    out = {}
    for k in keys:
        arr = np.asarray(content[k])
        if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
            raise AlohamoraDataError(f"{path}: '{k}' must be real numbers, got dtype {arr.dtype}")
        out[k] = arr
    return out


def _timestamps(path: Path, ts: np.ndarray, n: int) -> np.ndarray:
    ts = np.asarray(ts, dtype=float).ravel()
    if ts.size != n:
        raise AlohamoraDataError(f"{path}: 'ts' has {ts.size} timestamps for {n} samples")
    if not np.all(np.isfinite(ts)):
        raise AlohamoraDataError(f"{path}: 'ts' holds {np.sum(~np.isfinite(ts))} NaN/Inf timestamps")
    bad = np.flatnonzero(np.diff(ts) <= 0)
    if bad.size:
        raise AlohamoraDataError(
            f"{path}: timestamps must increase strictly; {bad.size} step(s) do not, first at sample {bad[0] + 1}")
    return ts


def load_params(root: str | os.PathLike | None = None) -> np.ndarray:
    """``IMUParams`` of a root, ``(2, 3)``: accelerometer scale row and bias row."""
    path = resolve_root(root).path / "IMUParams.mat"
    params = np.asarray(read_mat(path, ("IMUParams",))["IMUParams"], dtype=float)
    if params.shape != (2, 3):
        raise AlohamoraDataError(f"{path}: IMUParams must be 2x3 (scale row, bias row), got {params.shape}")
    return params


def load_dataset(number: int, root: str | os.PathLike | None = None) -> Dataset:
    """Load one set's raw arrays (IMU, IMUParams and, for training sets, Vicon).

    Parameters
    ----------
    number : int
        Set number, as in ``imuRawN.mat``.
    root : path, optional
        Data folder; see :func:`resolve_root` for the order in which one is chosen.
    """
    base = resolve_root(root).path
    infos = {d.number: d for d in find_datasets(base)}
    if number not in infos:
        raise AlohamoraDataError(f"no set {number} in {base}; available sets: {sorted(infos)}")
    info = infos[number]
    imu_path = base / info.split / "IMU" / f"imuRaw{number}.mat"
    imu = read_mat(imu_path, ("vals", "ts"))
    vals = imu["vals"]
    if vals.ndim != 2 or vals.shape[0] != 6:
        raise AlohamoraDataError(f"{imu_path}: 'vals' must be 6xN [ax ay az wz wx wy], got shape {vals.shape}")
    if not np.all(np.isfinite(vals)):
        raise AlohamoraDataError(f"{imu_path}: 'vals' holds {np.sum(~np.isfinite(vals))} NaN/Inf counts")
    imu_ts = _timestamps(imu_path, imu["ts"], vals.shape[1])
    params_path = base / "IMUParams.mat"
    ds = Dataset(number, vals, imu_ts, load_params(base), paths={"imu": imu_path, "params": params_path})
    if info.has_vicon:
        vicon_path = base / info.split / "Vicon" / f"viconRot{number}.mat"
        vic = read_mat(vicon_path, ("rots", "ts"))
        rots = np.asarray(vic["rots"], dtype=float)
        if rots.ndim != 3 or rots.shape[:2] != (3, 3):
            raise AlohamoraDataError(f"{vicon_path}: 'rots' must be 3x3xM, got shape {rots.shape}")
        ds.rots = rots
        ds.vicon_ts = _timestamps(vicon_path, vic["ts"], rots.shape[2])
        ds.paths["vicon"] = vicon_path
    return ds
