"""Every kind of bad input the project promises to handle, as small runnable cases.

Each case builds its input in a fresh folder (a copy of the default data, then broken),
does what a user would do, and returns what happened. ``tests/test_reliability.py`` runs
them all, checks each outcome, and regenerates ``docs/reliability.md`` from them.
"""
from __future__ import annotations

import contextlib
import functools
import io
import shutil
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io

from alohamora_lib import data, estimators as filters, prepare
from alohamora_lib.cli import main
from alohamora_lib.errors import (AlohamoraDataError, DataRepairWarning, DataRootWarning, ImplausibleDataWarning,
                                  ShortRecordingWarning)

from paths import DEFAULT_DATA

IMU3 = Path("Test/IMU/imuRaw3.mat")
IMU1 = Path("Train/IMU/imuRaw1.mat")
VICON1 = Path("Train/Vicon/viconRot1.mat")


@dataclass
class Outcome:
    kind: str      # "error" (AlohamoraDataError / exit 2), "repaired" (DataRepairWarning), "fallback", "ok"
    message: str


@dataclass
class Case:
    group: str
    name: str
    expected: str
    run: callable


CASES: list[Case] = []


def case(group, name, expected):
    def register(fn):
        CASES.append(Case(group, name, expected, fn))
        return fn
    return register


def copy_default(tmp: Path) -> Path:
    root = tmp / "course"
    shutil.copytree(DEFAULT_DATA, root, ignore=shutil.ignore_patterns("course"))
    return root


def load_mat(path):
    return {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}


def rewrite(path, **changes):
    content = load_mat(path)
    content.update(changes)
    for key in [k for k, v in changes.items() if v is None]:
        del content[key]
    scipy.io.savemat(path, content)


def load_and_prepare(root, number):
    return prepare(data.load_dataset(number, root))


def observe(action) -> Outcome:
    """Run ``action``; classify what happened (anything but the library's own error is a crash)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = action()
        except AlohamoraDataError as exc:
            return Outcome("error", str(exc))
    repairs = [str(w.message) for w in caught if issubclass(w.category, DataRepairWarning)]
    fallbacks = [str(w.message) for w in caught if issubclass(w.category, DataRootWarning)]
    doubts = [str(w.message) for w in caught if issubclass(w.category, (ImplausibleDataWarning, ShortRecordingWarning))]
    if isinstance(result, tuple) and result and result[0] == "exit":
        code, stderr = result[1], result[2]
        return Outcome("error" if code == 2 else f"exit {code}", stderr.strip().removeprefix("error: "))
    if fallbacks:
        return Outcome("fallback", fallbacks[0])
    if repairs:
        return Outcome("repaired", " / ".join(repairs))
    if doubts:
        return Outcome("warned", " / ".join(doubts))
    return Outcome("ok", describe(result))


def describe(result) -> str:
    if hasattr(result, "repairs"):
        return f"{len(result)} samples"
    if hasattr(result, "as_quat"):
        q = result.as_quat()
        return f"{len(q)} attitudes, all finite: {bool(np.all(np.isfinite(q)))}"
    return str(result)


def cli(*args):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(list(map(str, args)))
    return ("exit", code, err.getvalue())


# -- files -------------------------------------------------------------------------------------
@case("files", "data folder does not exist", "error")
def _(tmp):
    return lambda: data.find_datasets(tmp / "nope")


@contextlib.contextmanager
def data_root_env(value: str):
    """``$ALOHAMORA_DATA`` set to ``value`` for the block, and restored (or unset) after it."""
    import os
    old = os.environ.get(data.ENV_VAR)
    os.environ[data.ENV_VAR] = value
    try:
        yield
    finally:
        os.environ.pop(data.ENV_VAR) if old is None else os.environ.__setitem__(data.ENV_VAR, old)


@case("files", "folder without the course layout", "error")
def _(tmp):
    (tmp / "notes.txt").write_text("x")
    return lambda: data.find_datasets(tmp)


@case("files", "IMUParams.mat missing", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / "IMUParams.mat").unlink()
    return lambda: data.load_dataset(1, root)


@case("files", "unknown set number", "error")
def _(tmp):
    root = copy_default(tmp)
    return lambda: data.load_dataset(42, root)


@case("files", "empty .mat file", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU3).write_bytes(b"")
    return lambda: data.load_dataset(3, root)


@case("files", "truncated .mat file (half its bytes)", "error")
def _(tmp):
    root = copy_default(tmp)
    raw = (root / IMU3).read_bytes()
    (root / IMU3).write_bytes(raw[: len(raw) // 2])
    return lambda: data.load_dataset(3, root)


@case("files", "random bytes named .mat", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU3).write_bytes(np.random.default_rng(0).bytes(4096))
    return lambda: data.load_dataset(3, root)


@case("files", "text file named .mat", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU3).write_text("ts,ax,ay,az\n0.0,1,2,3\n")
    return lambda: data.load_dataset(3, root)


@case("files", "MATLAB v7.3 (HDF5) file", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU3).write_bytes(b"MATLAB 7.3 MAT-file, Platform: GLNXA64".ljust(512, b" ") + b"\x89HDF\r\n\x1a\n")
    return lambda: data.load_dataset(3, root)


# -- contents ----------------------------------------------------------------------------------
@case("contents", "missing key 'ts'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, ts=None)
    return lambda: data.load_dataset(3, root)


@case("contents", "'vals' not 6xN (5 rows)", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=load_mat(root / IMU3)["vals"][:5])
    return lambda: data.load_dataset(3, root)


@case("contents", "'rots' not 3x3xM", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, rots=np.zeros((9, 100)))
    return lambda: data.load_dataset(1, root)


@case("contents", "IMUParams not 2x3", "error")
def _(tmp):
    root = copy_default(tmp)
    scipy.io.savemat(root / "IMUParams.mat", {"IMUParams": np.ones((3, 2))})
    return lambda: data.load_dataset(1, root)


@case("contents", "IMUParams with a zero scale", "error")
def _(tmp):
    root = copy_default(tmp)
    scipy.io.savemat(root / "IMUParams.mat", {"IMUParams": np.array([[0.0, 1, 1], [0, 0, 0]])})
    return lambda: data.load_dataset(1, root)


@case("contents", "'ts' of another length than 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, ts=load_mat(root / IMU3)["ts"][:, :-7])
    return lambda: data.load_dataset(3, root)


@case("contents", "complex 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=load_mat(root / IMU3)["vals"] * (1 + 1j))
    return lambda: data.load_dataset(3, root)


@case("contents", "text in 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=np.array(["abcdef"] * 6))
    return lambda: data.load_dataset(3, root)


@case("contents", "NaN/Inf in 5 IMU samples", "repaired")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU1)["vals"].astype(float)
    vals[2, 1000:1004] = np.nan
    vals[4, 2000] = np.inf
    rewrite(root / IMU1, vals=vals)
    return lambda: load_and_prepare(root, 1)


@case("contents", "NaN in most IMU samples", "error")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU3)["vals"].astype(float)
    vals[0, 100:] = np.nan
    rewrite(root / IMU3, vals=vals)
    return lambda: data.load_dataset(3, root)


@case("contents", "repeated IMU timestamps", "repaired")
def _(tmp):
    root = copy_default(tmp)
    ts = load_mat(root / IMU1)["ts"].copy()
    ts[0, 501] = ts[0, 500]
    ts[0, 1501] = ts[0, 1500]
    rewrite(root / IMU1, ts=ts)
    return lambda: load_and_prepare(root, 1)


@case("contents", "IMU timestamps that go backwards", "error")
def _(tmp):
    root = copy_default(tmp)
    ts = load_mat(root / IMU3)["ts"].copy()
    ts[0, 700] -= 1.0
    rewrite(root / IMU3, ts=ts)
    return lambda: data.load_dataset(3, root)


@case("contents", "IMU timestamps that jump by 2 s", "repaired")
def _(tmp):
    root = copy_default(tmp)
    ts = load_mat(root / IMU3)["ts"].copy()
    ts[0, 1200:] += 2.0
    rewrite(root / IMU3, ts=ts)
    return lambda: load_and_prepare(root, 3)


@case("contents", "no time overlap between IMU and Vicon", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, ts=load_mat(root / VICON1)["ts"] + 3600.0)
    return lambda: load_and_prepare(root, 1)


@case("contents", "every Vicon frame invalid (NaN)", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, rots=np.full_like(load_mat(root / VICON1)["rots"], np.nan))
    return lambda: load_and_prepare(root, 1)


@case("contents", "Vicon matrices slightly off (1e-4)", "repaired")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, rots=load_mat(root / VICON1)["rots"] + 1e-4)
    return lambda: load_and_prepare(root, 1)


@case("contents", "Vicon matrices scaled by 2 in 50 frames", "repaired")
def _(tmp):
    root = copy_default(tmp)
    rots = load_mat(root / VICON1)["rots"].copy()
    rots[:, :, 300:350] *= 2.0
    rewrite(root / VICON1, rots=rots)
    return lambda: load_and_prepare(root, 1)


@case("contents", "Vicon matrices reflected (det -1) in 20 frames", "repaired")
def _(tmp):
    root = copy_default(tmp)
    rots = load_mat(root / VICON1)["rots"].copy()
    rots[:, 2, 400:420] *= -1.0
    rewrite(root / VICON1, rots=rots)
    return lambda: load_and_prepare(root, 1)


@case("contents", "saturated counts (1023) in 30 samples", "repaired")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU3)["vals"].copy()
    vals[4, 1500:1530] = 1023
    rewrite(root / IMU3, vals=vals)
    return lambda: load_and_prepare(root, 3)


# -- estimator inputs --------------------------------------------------------------------------
def session(n=300):
    t = np.arange(n) * 0.01
    return t, np.zeros((n, 3)) + 0.1, np.tile([0.0, 0.0, 9.81], (n, 1))


@case("estimators", "gyro and accel of different lengths", "error")
def _(tmp):
    t, g, a = session()
    return lambda: filters.complementary(t, g, a[:-1])


@case("estimators", "gyro of shape (N, 2)", "error")
def _(tmp):
    t, g, a = session()
    return lambda: filters.integrate_gyro(t, g[:, :2])


@case("estimators", "alpha = 1.5", "error")
def _(tmp):
    t, g, a = session()
    return lambda: filters.complementary(t, g, a, params=filters.DEFAULT_PARAMS.with_alpha(1.5))


@case("estimators", "time that does not increase", "error")
def _(tmp):
    t, g, a = session()
    t[100] = t[99]
    return lambda: filters.complementary(t, g, a)


@case("estimators", "zero accelerometer samples (free fall)", "ok")
def _(tmp):
    t, g, a = session()
    a[100:120] = 0.0
    return lambda: filters.complementary(t, g, a)


@case("estimators", "gyro in deg/s instead of rad/s", "warned")
def _(tmp):
    t, g, a = session()
    g[150] = [0.0, 0.0, 1500.0]
    return lambda: filters.integrate_gyro(t, g)


@case("estimators", "NaN in the gyro", "error")
def _(tmp):
    t, g, a = session()
    g[5, 1] = np.nan
    return lambda: filters.complementary(t, g, a)


@case("estimators", "text instead of numbers", "error")
def _(tmp):
    t, g, a = session()
    return lambda: filters.tilt_from_gravity([["a", "b", "c"]])


# -- command line and the user's folders -------------------------------------------------------
@case("nothing lost", "report --out inside the data folder", "error")
def _(tmp):
    root = copy_default(tmp)
    return lambda: cli("report", "--data", root, "--out", root / "report", "--no-animation")


@case("nothing lost", "synthesize into a folder it did not make", "error")
def _(tmp):
    (tmp / "mine.txt").write_text("precious")
    return lambda: cli("synthesize", "--out", tmp)


@case("nothing lost", "estimate over an existing file without --force", "error")
def _(tmp):
    (tmp / "old.npz").write_bytes(b"precious")
    return lambda: cli("estimate", "--data", DEFAULT_DATA, "--set", "1", "--out", tmp / "old.npz")


@case("nothing lost", "ALOHAMORA_DATA pointing at a wrong folder", "fallback")
def _(tmp):
    (tmp / "notes.txt").write_text("x")

    def action():
        with data_root_env(str(tmp)):
            return data.resolve_root(report=False)
    return action


# -- plausibility: garbage that would otherwise run to the end ----------------------------------
PARAMS = Path("IMUParams.mat")
IMU2 = Path("Train/IMU/imuRaw2.mat")
VICON2 = Path("Train/Vicon/viconRot2.mat")


@case("plausibility", "IMUParams with its rows swapped", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / PARAMS, IMUParams=load_mat(root / PARAMS)["IMUParams"][::-1])
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "IMUParams holding the handout's 1/scale", "error")
def _(tmp):
    root = copy_default(tmp)
    params = load_mat(root / PARAMS)["IMUParams"].astype(float)
    params[0] = 1 / params[0]
    rewrite(root / PARAMS, IMUParams=params)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "'vals' with the gyro rows first", "error")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU3)["vals"]
    rewrite(root / IMU3, vals=np.vstack([vals[3:], vals[:3]]))
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "accelerometer stuck at its first counts", "error")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU3)["vals"].copy()
    vals[:3] = vals[:3, :1]
    rewrite(root / IMU3, vals=vals)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "one gyro channel stuck over the whole recording", "error")
def _(tmp):
    root = copy_default(tmp)
    vals = load_mat(root / IMU3)["vals"].copy()
    vals[4] = 374
    rewrite(root / IMU3, vals=vals)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "all-zero 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=np.zeros_like(load_mat(root / IMU3)["vals"]))
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "boolean (logical) 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=load_mat(root / IMU3)["vals"] > 500)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "16-bit counts in 'vals'", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, vals=load_mat(root / IMU3)["vals"].astype(np.uint16) * 64)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "IMU timestamps in milliseconds", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, ts=load_mat(root / IMU3)["ts"] * 1e3)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "IMU timestamps in microseconds", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / IMU3, ts=load_mat(root / IMU3)["ts"] * 1e6)
    return lambda: load_and_prepare(root, 3)


@case("plausibility", "Vicon timestamps in milliseconds", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, ts=load_mat(root / VICON1)["ts"] * 1e3)
    return lambda: load_and_prepare(root, 1)


@case("plausibility", "Vicon stored world-to-body (transposed)", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, rots=np.transpose(load_mat(root / VICON1)["rots"], (1, 0, 2)))
    return lambda: load_and_prepare(root, 1)


@case("plausibility", "Vicon of another recording (set 2's rotations on set 1's clock)", "error")
def _(tmp):
    root = copy_default(tmp)
    ours, theirs = load_mat(root / VICON1)["rots"], load_mat(root / VICON2)["rots"]
    m = min(ours.shape[2], theirs.shape[2])
    rewrite(root / VICON1, rots=theirs[:, :, :m], ts=load_mat(root / VICON1)["ts"][:, :m])
    return lambda: load_and_prepare(root, 1)


@case("plausibility", "Vicon overlapping the IMU by 3 samples", "error")
def _(tmp):
    root = copy_default(tmp)
    imu_ts = load_mat(root / IMU1)["ts"].ravel()
    vts = load_mat(root / VICON1)["ts"]
    rewrite(root / VICON1, ts=vts - vts[0, 0] + imu_ts[-3] - 1e-4)
    return lambda: load_and_prepare(root, 1)


@case("plausibility", "Vicon 0.3 s late, repaired with the clock search (edge of its range)", "error")
def _(tmp):
    root = copy_default(tmp)
    rewrite(root / VICON1, ts=load_mat(root / VICON1)["ts"] + 0.3)
    return lambda: prepare(data.load_dataset(1, root), repair=True)


@case("plausibility", "a recording's slow gyro in deg/s, labelled rad/s (under 40 rad/s)", "error")
def _(tmp):
    from scipy.spatial.transform import Rotation

    from alohamora_lib.recording import load_recording, write_recording
    t = np.arange(0, 30, 0.01)
    roll = 0.3 * np.sin(0.5 * t)  # rocking gently, 8.6 deg/s at most
    gyro = np.column_stack([0.15 * np.cos(0.5 * t), 0 * t, 0 * t])
    accel = Rotation.from_euler("x", roll[:, None]).inv().apply([0.0, 0.0, 9.81])
    assert np.abs(np.degrees(gyro)).max() < 40  # the rate warning stays silent: only gravity can tell
    path = write_recording({"t": t, "gyro": np.degrees(gyro), "accel": accel}, tmp / "phone.csv")
    return lambda: load_recording(path)


@case("plausibility", "a recording whose gyro signs are flipped", "error")
def _(tmp):
    from alohamora_lib.recording import load_recording, write_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 30, seed=4, sensor=GOOD_IMU)
    path = write_recording({"t": rec.t, "gyro": -rec.gyro, "accel": rec.accel}, tmp / "phone.csv")
    return lambda: load_recording(path)


@case("plausibility", "too short for the gyro bias (150 samples)", "error")
def _(tmp):
    root = copy_default(tmp)
    content = load_mat(root / IMU3)
    rewrite(root / IMU3, vals=content["vals"][:, :150], ts=content["ts"][:, :150])
    return lambda: load_and_prepare(root, 3)


# -- which files make a set: one recording per set number ---------------------------------------
@case("sets", "Vicon file that is a broken link", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / VICON1).unlink()
    (root / VICON1).symlink_to(root / "gone.mat")
    return lambda: data.find_datasets(root)


@case("sets", "Vicon file that is a folder", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / VICON1).unlink()
    (root / VICON1).mkdir()
    return lambda: data.find_datasets(root)


@case("sets", "Vicon file named viconRot01.mat (zero-padded: set 1)", "ok")
def _(tmp):
    root = copy_default(tmp)
    (root / VICON1).rename(root / "Train/Vicon/viconRot01.mat")
    return lambda: f"set 1 has its Vicon: {data.load_dataset(1, root).has_vicon}"


@case("sets", "Vicon file named viconrot1.mat (wrong case)", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / VICON1).rename(root / "Train/Vicon/viconrot1.mat")
    return lambda: data.find_datasets(root)


@case("sets", "imuRaw1.mat beside imuRaw01.mat", "error")
def _(tmp):
    root = copy_default(tmp)
    shutil.copy(root / IMU1, root / "Train/IMU/imuRaw01.mat")
    return lambda: data.load_dataset(1, root)


@case("sets", "set 1 in both Train/ and Test/", "error")
def _(tmp):
    root = copy_default(tmp)
    shutil.copy(root / IMU3, root / "Test/IMU/imuRaw1.mat")
    return lambda: data.find_datasets(root)


@case("sets", "training IMU file without its Vicon partner", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / VICON1).unlink()
    return lambda: data.load_dataset(1, root)


@case("sets", "Vicon file without its IMU partner", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU1).unlink()
    return lambda: data.find_datasets(root)


@case("sets", "IMU file name that is a folder", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / IMU3).unlink()
    (root / IMU3).mkdir()
    (root / IMU3 / "imuRaw3.mat").write_bytes(b"")
    return lambda: data.load_dataset(3, root)


@case("sets", "IMUParams.mat that is a folder", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / PARAMS).unlink()
    (root / PARAMS).mkdir()
    return lambda: data.load_dataset(3, root)


@case("sets", "load_dataset('1') (a string)", "ok")
def _(tmp):
    root = copy_default(tmp)
    return lambda: f"set {data.load_dataset('1', root).number}"


@case("sets", "load_dataset(1.0) (a float)", "ok")
def _(tmp):
    root = copy_default(tmp)
    return lambda: f"set {data.load_dataset(1.0, root).number}"


@case("sets", "load_dataset(1.5)", "error")
def _(tmp):
    root = copy_default(tmp)
    return lambda: data.load_dataset(1.5, root)


# -- the operating system: permissions, links, odd bytes, output paths ---------------------------
def shared_folder(tmp) -> Path:
    """A folder another user can enter: permissions do not bind root, so root's cases run as 'nobody'."""
    import os
    import tempfile
    if os.geteuid() != 0:
        return tmp
    folder = Path(tempfile.mkdtemp(prefix="alohamora-"))
    folder.chmod(0o755)
    _CLEANUP.append(folder)
    return folder


_CLEANUP: list[Path] = []


def _cleanup():
    for folder in _CLEANUP:
        for p in [folder, *folder.rglob("*")]:
            if p.is_dir() and not p.is_symlink():
                p.chmod(0o755)
        shutil.rmtree(folder, ignore_errors=True)


import atexit  # noqa: E402
atexit.register(_cleanup)


#: Runs a command as the user 'nobody' (uid and gid 65534, no groups).
AS_NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


class NobodyCannotRun(Exception):
    """The user 'nobody' cannot run this interpreter with the library: the case cannot be run as it means."""


@functools.cache
def nobody_problem(interpreter) -> str | None:
    """Why the user 'nobody' cannot run ``interpreter`` and import the library (one line), or None.

    Root running the suite from a private home folder (mode 700, a Docker container's /root) is the usual
    cause: 'nobody' cannot reach the interpreter or the library inside it."""
    import subprocess

    try:
        find = ("import importlib.util as u, sys\n"  # found and readable, not imported: a tenth of the time
                "for m in ('numpy', 'alohamora_lib'):\n"
                "    spec = u.find_spec(m)\n"
                "    sys.exit(f'No module named {m}') if spec is None else open(spec.origin, 'rb').close()\n")
        proc = subprocess.run([*AS_NOBODY, str(interpreter), "-c", find], capture_output=True, cwd="/", timeout=120)
    except OSError as exc:
        return f"the permission cases run as the user 'nobody', and {AS_NOBODY[0]} cannot start ({exc.strerror})"
    if proc.returncode == 0:
        return None
    said = [line for line in proc.stderr.decode("utf-8", "backslashreplace").splitlines() if line.strip()]
    return (f"the permission cases run as the user 'nobody', who cannot run {interpreter} with the library "
            f"({said[-1].strip() if said else f'exit {proc.returncode}'}): a private home folder (mode 700)? "
            "Run the suite from a folder others can read, or as a user other than root")


def cli_as_user(cwd, *args, as_nobody=True):
    """The command line in a fresh process, as 'nobody' when run by root (so that permissions bind); raises
    :class:`NobodyCannotRun`, saying why, where 'nobody' cannot run this interpreter."""
    import os
    import subprocess
    import sys

    drop = AS_NOBODY if as_nobody and os.geteuid() == 0 else []
    if drop and nobody_problem(sys.executable):
        raise NobodyCannotRun(nobody_problem(sys.executable))
    env = {**os.environ, "PYTHONIOENCODING": "utf-8", "MPLCONFIGDIR": str(writable(Path(cwd) / "mpl"))}
    proc = subprocess.run([*drop, sys.executable, "-m", "alohamora_lib", *map(str, args)], capture_output=True,
                          cwd=cwd, env=env)
    return ("exit", proc.returncode, proc.stderr.decode("utf-8", "backslashreplace"))


def writable(folder: Path) -> Path:
    """``folder``, made, that anyone may write into (for the output of a run as 'nobody')."""
    folder.mkdir(exist_ok=True)
    folder.chmod(0o777)
    return folder


@case("system", "unreadable IMU file (no read permission)", "error")
def _(tmp):
    root = copy_default(shared_folder(tmp))
    (root / IMU3).chmod(0)
    out = writable(root.parent / "out") / "x.npz"
    return lambda: cli_as_user(root.parent, "estimate", "--data", root, "--set", 3, "--out", out)


@case("system", "unreadable Train/IMU folder", "error")
def _(tmp):
    root = copy_default(shared_folder(tmp))
    (root / "Train/IMU").chmod(0)
    out = writable(root.parent / "out") / "x.npz"
    return lambda: cli_as_user(root.parent, "estimate", "--data", root, "--set", 3, "--out", out)


@case("system", "--out in a read-only folder (refused before computing)", "error")
def _(tmp):
    base = shared_folder(tmp)
    (base / "locked").mkdir()
    (base / "locked").chmod(0o555)
    return lambda: cli_as_user(base, "report", "--data", DEFAULT_DATA, "--out", base / "locked" / "report")


@case("system", "estimate --out whose parent is a file", "error")
def _(tmp):
    (tmp / "notes.txt").write_text("x")
    return lambda: cli("estimate", "--data", DEFAULT_DATA, "--set", 1, "--out", tmp / "notes.txt" / "x.npz")


@case("system", "report --out whose parent is a file", "error")
def _(tmp):
    (tmp / "notes.txt").write_text("x")
    return lambda: cli("report", "--data", DEFAULT_DATA, "--out", tmp / "notes.txt" / "report")


@case("system", "estimate --out onto an existing folder, with --force", "error")
def _(tmp):
    (tmp / "old.npz").mkdir()
    return lambda: cli("estimate", "--data", DEFAULT_DATA, "--set", 1, "--out", tmp / "old.npz", "--force")


@case("system", "report into a folder another report is writing", "error")
def _(tmp):
    from alohamora_lib.files import FolderLock
    out = tmp / "report"
    out.mkdir()
    (out / ".alohamora-report").write_text("made by report")
    (out / FolderLock.NAME).write_text("1")  # process 1 is always alive
    return lambda: cli("report", "--data", DEFAULT_DATA, "--out", out, "--no-animation", "--sets", 3)


@case("system", "--data a symbolic link that loops back on itself", "error")
def _(tmp):
    (tmp / "loop").symlink_to(tmp / "loop")
    return lambda: cli("estimate", "--data", tmp / "loop", "--set", 1, "--out", tmp / "x.npz")


@case("system", "ALOHAMORA_DATA a symbolic link that loops back on itself", "fallback")
def _(tmp):
    (tmp / "loop").symlink_to(tmp / "loop")

    def action():
        with data_root_env(str(tmp / "loop")):
            return data.resolve_root(report=False)
    return action


@case("system", "data path whose bytes are not UTF-8, printed to a UTF-8 terminal", "error")
def _(tmp):
    import os
    folder = Path(os.fsdecode(os.fsencode(str(tmp)) + b"/caf\xe9"))
    folder.mkdir()
    root = copy_default(folder)
    (root / IMU3).write_bytes(b"")
    return lambda: cli_as_user(tmp, "estimate", "--data", root, "--set", 3, "--out", tmp / "x.npz", as_nobody=False)


@case("system", "Train folder that cannot be entered", "error")
def _(tmp):
    root = copy_default(shared_folder(tmp))
    (root / "Train").chmod(0)
    out = writable(root.parent / "out") / "x.npz"
    return lambda: cli_as_user(root.parent, "estimate", "--data", root, "--set", 3, "--out", out)


# -- long recordings -----------------------------------------------------------------------------
@case("long recordings", "report on a set whose samples all fall in Vicon gaps", "ok")
def _(tmp):
    from alohamora_lib.report import make_report
    root = copy_default(tmp)
    imu_ts = load_mat(root / IMU1)["ts"].ravel()
    # 100 Hz Vicon for 0.5 s before the IMU's first sample and 0.5 s after its last: one gap over all of it
    steps = np.arange(50) * 0.01
    ts = np.r_[imu_ts[0] - 0.001 - steps[::-1], imu_ts[-1] + 0.001 + steps]
    rewrite(root / VICON1, rots=np.repeat(np.eye(3)[:, :, None], ts.size, axis=2), ts=ts[None])

    def action():
        make_report(tmp / "report", root, progress=False, animation=False, numbers=[1])
        return (tmp / "report" / "errors.md").read_text().split("Not scored:")[1].strip()
    return action



# -- recordings: archives and compression ---------------------------------------------------------
def phone_recording(tmp, name="phone.zip", **changes):
    """A short phyphox export (a zip) of a tumbling GOOD_IMU, 20 s at 100 Hz."""
    from alohamora_lib.recording import write_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 20, seed=4, sensor=GOOD_IMU)
    arrays = {"t": rec.t, "gyro": rec.gyro, "accel": rec.accel, **changes}
    tmp.mkdir(parents=True, exist_ok=True)
    return write_recording(arrays, tmp / name)


def npz_arrays(tmp):
    path = phone_recording(tmp, "rec.npz")
    with np.load(path) as z:
        return path, {k: z[k] for k in z.files}


def zip_with(path, members: dict, compression=None):
    import zipfile
    with zipfile.ZipFile(path, "w", compression=compression or zipfile.ZIP_DEFLATED) as z:
        for name, raw in members.items():
            z.writestr(name, raw)
    return path


@case("archives", "phyphox zip whose Gyroscope.csv inflates 64 kB to 64 MB (a zip bomb)", "error")
def _(tmp):
    import zipfile
    path = tmp / "bomb.zip"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
        with z.open("Gyroscope.csv", "w", force_zip64=True) as fh:
            block = b"0" * 2**20
            for _ in range(64):
                fh.write(block)
        z.writestr("Accelerometer.csv", "t,ax,ay,az\n")
    return lambda: __import__("alohamora_lib.recording").recording.load_recording(path)


@case("archives", "npz whose member inflates 64 kB to 64 MB (a zip bomb)", "error")
def _(tmp):
    import zipfile
    path = tmp / "bomb.npz"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
        with z.open("gyro.npy", "w", force_zip64=True) as fh:
            np.lib.format.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (2**23,)})
            block = bytes(2**20)
            for _ in range(64):
                fh.write(block)
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(path)


@case("archives", "npz with a corrupt deflate stream", "error")
def _(tmp):
    path, arrays = npz_arrays(tmp)
    np.savez_compressed(path, **arrays)
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 3: len(raw) // 3 + 8] = b"\xff" * 8
    path.write_bytes(bytes(raw))
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(path)


@case("archives", "an .npy file named .npz", "error")
def _(tmp):
    with open(tmp / "rec.npz", "wb") as fh:
        np.save(fh, np.zeros((100, 3)))
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(tmp / "rec.npz")


@case("archives", "npz member that is not an array (a pickled object)", "error")
def _(tmp):
    path, arrays = npz_arrays(tmp)
    np.savez(path, **{**arrays, "gyro": np.array([{"x": 1}], dtype=object)})
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(path)


@case("archives", "npz member whose header announces shape (10**12, 3)", "error")
def _(tmp):
    path, arrays = npz_arrays(tmp)
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 3)})
    members = {f"{k}.npy": _npy(v) for k, v in arrays.items() if k != "gyro"}
    zip_with(path, {**members, "gyro.npy": header.getvalue() + bytes(64)})
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(path)


def _npy(a) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


def two_experiments(tmp):
    """A phyphox zip holding the same export twice, as experiments 'walk' and 'table'."""
    import zipfile
    with zipfile.ZipFile(phone_recording(tmp)) as z:
        members = {n: z.read(n) for n in z.namelist()}
    return zip_with(tmp / "two.zip", {f"{e}/{n}": raw for e in ("walk", "table") for n, raw in members.items()})


@case("archives", "phyphox zip holding two experiments", "error")
def _(tmp):
    two = two_experiments(tmp)
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(two)


@case("archives", "phyphox zip holding two experiments, one chosen (experiment='walk')", "ok")
def _(tmp):
    two = two_experiments(tmp)
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(two, experiment="walk")


@case("archives", "a folder holding two phyphox experiments", "error")
def _(tmp):
    phone_recording(tmp / "exports", "walk")
    phone_recording(tmp / "exports", "table")
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(tmp / "exports")


# -- files that are not files ----------------------------------------------------------------------
@case("not files", "a named pipe given as a recording", "error")
def _(tmp):
    import os
    os.mkfifo(tmp / "rec.csv")
    return lambda: cli("estimate", "--recording", tmp / "rec.csv", "--out", tmp / "x.npz")


@case("not files", "a symbolic link to /dev/zero given as a recording", "error")
def _(tmp):
    (tmp / "rec.npz").symlink_to("/dev/zero")
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(tmp / "rec.npz")


@case("not files", "a named pipe as a phyphox export's Gyroscope.csv", "error")
def _(tmp):
    import os
    folder = phone_recording(tmp, "export")
    (folder / "Gyroscope.csv").unlink()
    os.mkfifo(folder / "Gyroscope.csv")
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(folder)


@case("not files", "a named pipe as a course IMU file", "error")
def _(tmp):
    import os
    root = copy_default(tmp)
    (root / IMU3).unlink()
    os.mkfifo(root / IMU3)
    return lambda: data.load_dataset(3, root)


@case("not files", "a recording over the size limit ($ALOHAMORA_MAX_INPUT_MB=0.01)", "error")
def _(tmp):
    import os
    path = phone_recording(tmp, "rec.csv")

    def action():
        os.environ["ALOHAMORA_MAX_INPUT_MB"] = "0.01"
        try:
            from alohamora_lib.recording import load_recording
            return load_recording(path)
        finally:
            del os.environ["ALOHAMORA_MAX_INPUT_MB"]
    return action


# -- values that no sensor gives ------------------------------------------------------------------
@case("values", "a gyro spike of 1e300 rad/s", "error")
def _(tmp):
    from alohamora_lib.recording import load_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 20, seed=4, sensor=GOOD_IMU)
    gyro = rec.gyro.copy()
    gyro[700, 1] = 1e300
    path = phone_recording(tmp, "rec.csv", gyro=gyro)
    return lambda: load_recording(path)


@case("values", "a CSV field of 20 MB", "error")
def _(tmp):
    from alohamora_lib.recording import load_recording
    path = phone_recording(tmp, "rec.csv")
    lines = path.read_text().splitlines()
    lines[50] = lines[50].rsplit(",", 1)[0] + "," + "7" * 10 + "x" * (20 * 2**20)
    path.write_text("\n".join(lines) + "\n")
    return lambda: load_recording(path)


@case("values", "an NPZ whose stored accel_unit ('g') its values contradict (m/s^2)", "error")
def _(tmp):
    path, arrays = npz_arrays(tmp)
    np.savez(path, **{**arrays, "accel_unit": np.array("g")})
    from alohamora_lib.recording import load_recording
    return lambda: load_recording(path)


@case("values", "a gentle gyro in rad/s labelled deg/s", "error")
def _(tmp):
    from scipy.spatial.transform import Rotation

    from alohamora_lib.recording import load_recording, write_recording
    t = np.arange(0, 30, 0.01)
    roll = 0.3 * np.sin(0.5 * t)  # rocking gently: 0.15 rad/s, read as deg/s 0.0026 rad/s
    gyro = np.column_stack([0.15 * np.cos(0.5 * t), 0 * t, 0 * t])
    accel = Rotation.from_euler("x", roll[:, None]).inv().apply([0.0, 0.0, 9.81])
    path = write_recording({"t": t, "gyro": gyro, "accel": accel}, tmp / "rec.csv")
    path.write_text(path.read_text().replace("[rad/s]", "[deg/s]"))  # the label wrong, the values rad/s
    return lambda: load_recording(path)


@case("values", "an accelerometer reading -g on z at rest (sign flipped)", "error")
def _(tmp):
    from alohamora_lib.recording import load_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 20, seed=4, sensor=GOOD_IMU)
    path = phone_recording(tmp, "rec.npz", accel=-rec.accel)
    return lambda: load_recording(path)


@case("values", "the same, flipped when asked (accel_sign=-1)", "ok")
def _(tmp):
    from alohamora_lib.recording import load_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 20, seed=4, sensor=GOOD_IMU)
    path = phone_recording(tmp, "rec.npz", accel=-rec.accel)
    return lambda: load_recording(path, accel_sign=-1)


@case("values", "a .mat with a 72 MB extra variable: only 'vals' and 'ts' are read", "ok")
def _(tmp):
    root = copy_default(tmp)
    content = load_mat(root / IMU3)
    content["extra"] = np.zeros((3000, 3000))  # 72 MB uncompressed, little on disk
    scipy.io.savemat(root / IMU3, content, do_compression=True)

    def action():
        import tracemalloc
        tracemalloc.start()
        try:
            ds = data.load_dataset(3, root)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        return f"{ds.vals.shape[1]} samples; peak memory under 20 MB: {peak < 20 * 2**20}"
    return action


@case("values", "a compressed .mat of 64 kB whose 'vals' inflates to 64 MB", "error")
def _(tmp):
    root = copy_default(tmp)
    import zlib
    # a MATLAB v5 file by hand: one miCOMPRESSED element holding 'vals' (6 x 1,398,101 zeros)
    n = 2**23 // 6
    name = b"vals\0\0\0\0"
    body = (np.array([6, 8], "<u4").tobytes() + np.array([6, 0], "<u4").tobytes()   # array flags: double
            + np.array([5, 8], "<u4").tobytes() + np.array([6, n], "<i4").tobytes()  # dimensions
            + np.array([1, 4], "<u4").tobytes() + name                               # name, miINT8
            + np.array([9, 8 * 6 * n], "<u4").tobytes())                             # miDOUBLE data
    element = np.array([14, len(body) + 8 * 6 * n], "<u4").tobytes() + body
    packer = zlib.compressobj(9)
    packed = packer.compress(element)
    zeros = bytes(2**20)
    for _ in range(8 * 6 * n // len(zeros)):
        packed += packer.compress(zeros)
    packed += packer.compress(bytes(8 * 6 * n % len(zeros))) + packer.flush()
    header = b"MATLAB 5.0 MAT-file, made by hand".ljust(116, b" ") + bytes(8) + b"\x00\x01IM"
    (root / IMU3).write_bytes(header + np.array([15, len(packed)], "<u4").tobytes() + packed)
    return lambda: data.load_dataset(3, root)


# -- outputs: never into the data, never onto an input, nothing half-written -------------------------
@case("outputs", "estimate --recording rec.npz --out rec.npz --force", "error")
def _(tmp):
    path = phone_recording(tmp, "rec.npz")
    return lambda: cli("estimate", "--recording", path, "--out", path, "--force")


@case("outputs", "estimate --out a link to its own recording, --force", "error")
def _(tmp):
    path = phone_recording(tmp, "rec.npz")
    (tmp / "out.npz").symlink_to(path)
    return lambda: cli("estimate", "--recording", path, "--out", tmp / "out.npz", "--force")


@case("outputs", "estimate --out inside the phyphox export it reads", "error")
def _(tmp):
    folder = phone_recording(tmp, "export")
    return lambda: cli("estimate", "--recording", folder, "--out", folder / "est.npz")


@case("outputs", "synthesize --out inside the data folder, --force", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / ".alohamora-generated").unlink()  # the user's own data, not generated
    return lambda: cli("synthesize", "--out", root / "Train" / "new", "--force")


@case("outputs", "synthesize --out onto the data folder itself, --force", "error")
def _(tmp):
    root = copy_default(tmp)
    (root / ".alohamora-generated").unlink()
    return lambda: cli("synthesize", "--out", root, "--force")


@case("outputs", "assignments grade --json inside the data folder", "error")
def _(tmp):
    from alohamora_lib.assignments import grade
    root = copy_default(tmp)
    (tmp / "subs").mkdir()
    (tmp / "subs" / "alice_01-raw-to-physical.ipynb").write_text("{}")

    def action():
        with data_root_env(str(root)):
            return grade(tmp / "subs", json_out=root / "scores.json")
    return action


@case("outputs", "estimate onto a full disk (ENOSPC while writing)", "error")
def _(tmp):
    import errno

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    def action():
        saved = np.savez
        np.savez = full
        try:
            result = cli("estimate", "--data", DEFAULT_DATA, "--set", 3, "--out", tmp / "x.npz")
        finally:
            np.savez = saved
        left = sorted(p.name for p in tmp.iterdir())
        return result[:2] + (result[2].strip() + f" [files left: {left}]",)
    return action


@case("outputs", "synthesize onto a full disk (ENOSPC at the third file)", "error")
def _(tmp):
    import errno

    from alohamora_lib import synthetic

    def action():
        saved, calls = scipy.io.savemat, []

        def full(*args, **kwargs):
            calls.append(1)
            if len(calls) >= 3:
                raise OSError(errno.ENOSPC, "No space left on device")
            return saved(*args, **kwargs)
        synthetic.scipy.io.savemat = full
        try:
            result = cli("synthesize", "--out", tmp / "made")
        finally:
            synthetic.scipy.io.savemat = saved
        return result[:2] + (result[2].strip() + f" [folder left: {(tmp / 'made').exists()}]",)
    return action


@case("outputs", "assignments build onto a full disk (ENOSPC at the third notebook), after a killed build", "error")
def _(tmp):
    import errno

    import nbformat
    (tmp / ".made.999999999.part" / "source").mkdir(parents=True)  # a killed build's folder (process gone)

    def action():
        saved, calls = nbformat.write, []

        def full(*args, **kwargs):
            calls.append(1)
            if len(calls) >= 3:
                raise OSError(errno.ENOSPC, "No space left on device")
            return saved(*args, **kwargs)
        nbformat.write = full
        try:
            result = cli("assignments", "build", "--out", tmp / "made")
        finally:
            nbformat.write = saved
        *before, error = result[2].strip().splitlines()  # the killed build's folder removed, loudly, first
        return result[:2] + (f"{error} [{' / '.join(before)}; left: {sorted(p.name for p in tmp.iterdir())}]",)
    return action


@case("outputs", "estimate after a killed estimate left its hidden .part file", "ok")
def _(tmp):
    (tmp / ".x.npz.999999999.k3j2.part").write_bytes(b"half")  # process 999999999 is gone
    (tmp / ".x.999999999.part.mp4").write_bytes(b"half")

    def action():
        result = cli("estimate", "--data", DEFAULT_DATA, "--set", 3, "--out", tmp / "x.npz")
        assert result[1] == 0, result
        return f"files: {sorted(p.name for p in tmp.iterdir())}"
    return action


# -- grades: one result per student and lesson, none dropped ------------------------------------------
def broken_notebooks(folder: Path, names):
    folder.mkdir(exist_ok=True)
    for name in names:
        (folder / name).write_text('{"cells": [')
    return folder


@case("grades", "two submissions of one student (a -Copy1): one graded, the other named", "ok")
def _(tmp):
    import json
    import os

    from alohamora_lib.assignments import grade
    subs = broken_notebooks(tmp / "subs", ["alice_01-raw-to-physical.ipynb", "alice_01-raw-to-physical-Copy1.ipynb"])
    os.utime(subs / "alice_01-raw-to-physical-Copy1.ipynb", (2e9, 2e9))  # the copy is the later one

    def action():
        grade(subs, json_out=tmp / "s.json")
        scores = json.loads((tmp / "s.json").read_text())
        return f"{len(scores)} result: {Path(scores[0]['file']).name}; " + scores[0]["notes"][0].replace(str(tmp), "")
    return action


@case("grades", "a folder of 2,000 submissions", "ok")
def _(tmp):
    import json

    from alohamora_lib.assignments import grade
    subs = broken_notebooks(tmp / "subs", [f"s{i:04d}_01-raw-to-physical.ipynb" for i in range(2000)])

    def action():
        grade(subs, json_out=tmp / "s.json")
        return f"{len(json.loads((tmp / 's.json').read_text()))} results in the JSON"
    return action


@case("grades", "a submission that is a named pipe", "ok")
def _(tmp):
    import os

    from alohamora_lib.assignments import grade
    (tmp / "subs").mkdir()
    os.mkfifo(tmp / "subs" / "bob_01-raw-to-physical.ipynb")
    return lambda: grade(tmp / "subs")[0].reason


@case("grades", "hand grades in Windows-1252", "ok")
def _(tmp):
    from alohamora_lib.assignments import read_hand_grades
    (tmp / "h.csv").write_bytes("student,lesson,grade_id,points,comment\nalice,01,answer-01-1,2,très bien\n"
                                .encode("cp1252"))

    def action():
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            grades = read_hand_grades(tmp / "h.csv")
        return f"{grades}; warning: {said[0].message}"
    return action


@case("grades", "a binary file named .csv as hand grades", "error")
def _(tmp):
    from alohamora_lib.assignments import read_hand_grades
    (tmp / "h.csv").write_bytes(np.random.default_rng(1).bytes(5000))
    return lambda: read_hand_grades(tmp / "h.csv")


# -- scoring --------------------------------------------------------------------------------------------
@case("scoring", "scoring a set whose Vicon runs at 10 Hz (slower than the 0.05 s gap limit)", "ok")
def _(tmp):
    from alohamora_lib.pipeline import run_estimators, score
    root = copy_default(tmp)
    vic = load_mat(root / VICON1)
    rots, ts = vic["rots"][:, :, ::10], vic["ts"][:, ::10]
    finite = np.all(np.isfinite(rots), axis=(0, 1))  # the default data's NaN frames: not what this case is about
    rewrite(root / VICON1, rots=rots[:, :, finite], ts=ts[:, finite])

    def action():
        prep = prepare(data.load_dataset(1, root))
        errors = score(prep, run_estimators(prep))
        return f"scored {len(prep) - int(prep.in_gap.sum())} of {len(prep)} samples; complementary tilt " \
               f"{errors['complementary']['tilt_mean']:.1f} deg"
    return action


# -- the site, the recording writer, the messages (the fourth round) ----------------------------------
def recording_rows(tmp: Path, times) -> Path:
    path = tmp / "rec.csv"
    path.write_text("t[s],gx[rad/s],gy[rad/s],gz[rad/s],ax[m/s^2],ay[m/s^2],az[m/s^2]\n"
                    + "".join(f"{t:.6f},0.01,0.02,0.03,0.1,0.2,9.8\n" for t in times))
    return path


def usage(*args):
    """The command line (:func:`cli`), its usage errors (argparse's exit) included."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(list(map(str, args)))
        except SystemExit as exc:
            code = exc.code
    return ("exit", code, err.getvalue())


@case("site, writers and messages", "recording whose 1,000 timestamps are all equal", "error")
def _(tmp):
    from alohamora_lib.recording import load_recording
    path = recording_rows(tmp, [12.5] * 1000)
    return lambda: load_recording(path)


@case("site, writers and messages", "recording of one row", "error")
def _(tmp):
    path = recording_rows(tmp, [12.5])
    return lambda: cli("estimate", "--recording", path, "--out", tmp / "x.npz")


@case("site, writers and messages", "recording of three rows (too short to estimate well)", "warned")
def _(tmp):
    from alohamora_lib.recording import load_recording
    path = recording_rows(tmp, [0.0, 0.01, 0.02])
    return lambda: load_recording(path)


@case("site, writers and messages", "site --data a folder without the course layout", "error")
def _(tmp):
    (tmp / "data").mkdir()
    (tmp / "data" / "notes.txt").write_text("x")
    return lambda: cli("site", "--data", tmp / "data", "--out", tmp / "site")


@case("site, writers and messages", "site --jobs 0", "error")
def _(tmp):
    return lambda: usage("site", "--jobs", 0, "--out", tmp / "site")


@case("site, writers and messages", "assignments grade --jobs -1", "error")
def _(tmp):
    (tmp / "subs").mkdir()
    return lambda: usage("assignments", "grade", tmp / "subs", "--jobs", -1)


@case("site, writers and messages", "build_site(jobs=-1) from Python", "error")
def _(tmp):
    from alohamora_lib.site import build_site
    return lambda: build_site(tmp / "site", jobs=-1)


def _faked_disk(tmp: Path, fail):
    """``fail(call)`` says which call of ``os.fsync`` meets a full disk."""
    import errno
    import os
    saved, calls = os.fsync, []

    def fsync(fd):
        calls.append(fd)
        if fail(len(calls)):
            raise OSError(errno.ENOSPC, "No space left on device")
        return saved(fd)
    return saved, fsync


@case("site, writers and messages", "write_recording of a phyphox folder onto a full disk", "error")
def _(tmp):
    import os

    from alohamora_lib.recording import write_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 10, seed=4, sensor=GOOD_IMU)

    def action():
        saved, full = _faked_disk(tmp, lambda n: n == 2)  # Accelerometer.csv written whole, Gyroscope.csv cut
        os.fsync = full
        try:
            write_recording({"t": rec.t, "gyro": rec.gyro, "accel": rec.accel}, tmp / "export", "phyphox")
        except AlohamoraDataError as exc:
            return ("exit", 2, f"{exc} [left: {sorted(p.name for p in tmp.iterdir())}]")
        finally:
            os.fsync = saved
    return action


@case("site, writers and messages", "write_recording into a folder the system refuses", "error")
def _(tmp):
    import tempfile

    from alohamora_lib.recording import write_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    rec = simulate_imu(100, 10, seed=4, sensor=GOOD_IMU)

    def action():  # permissions do not bind root: the refusal of the hidden file is the system's, faked
        saved = tempfile.mkstemp

        def refuse(*args, dir=None, prefix="", **kwargs):
            raise PermissionError(13, "Permission denied", f"{dir}/{prefix}x.part")
        tempfile.mkstemp = refuse
        try:
            return write_recording({"t": rec.t, "gyro": rec.gyro, "accel": rec.accel}, tmp / "rec.csv")
        finally:
            tempfile.mkstemp = saved
    return action


@case("site, writers and messages", "a notebook over the fixed 40 MB limit (a sparse 41 MB file)", "ok")
def _(tmp):
    from alohamora_lib.assignments.submissions import read_submission
    path = tmp / "bob_01-raw-to-physical.ipynb"
    with open(path, "wb") as fh:
        fh.truncate(41 * 2**20)
    return lambda: read_submission(path)[1]


@case("site, writers and messages", "the explorer's ?scale= followed by 100,000 digits", "ok")
def _(tmp):
    import os

    from alohamora_lib.viz.widgets import scale_from_address

    def action():
        old = os.environ.get("QUERY_STRING")
        os.environ["QUERY_STRING"] = "scale=" + "9" * 100_000
        try:
            scale_from_address()
        except ValueError as exc:
            return f"ValueError: {exc}"
        finally:
            os.environ.pop("QUERY_STRING") if old is None else os.environ.__setitem__("QUERY_STRING", old)
    return action


@case("site, writers and messages", "ALOHAMORA_DATA a socket", "fallback")
def _(tmp):
    import socket
    import tempfile
    short = Path(tempfile.mkdtemp(prefix="alohamora-"))  # a socket's path must be short
    _CLEANUP.append(short)
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(short / "data.sock"))

    def action():
        try:
            with data_root_env(str(short / "data.sock")):
                return data.resolve_root(report=False)
        finally:
            sock.close()
    return action


@case("site, writers and messages", "a data path holding a newline and an escape sequence", "error")
def _(tmp):
    folder = tmp / "two\nlines\x1b[31m"
    folder.mkdir()
    return lambda: cli("estimate", "--data", folder, "--set", 1, "--out", tmp / "x.npz")
