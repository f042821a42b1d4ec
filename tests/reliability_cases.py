"""Every kind of bad input the project promises to handle, as small runnable cases.

Each case builds its input in a fresh folder (a copy of the default data, then broken),
does what a user would do, and returns what happened. ``tests/test_reliability.py`` runs
them all, checks each outcome, and regenerates ``docs/reliability.md`` from them.
"""
from __future__ import annotations

import contextlib
import io
import shutil
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io

from alohamora_lib import data, estimators as filters, prepare
from alohamora_lib.cli import main
from alohamora_lib.errors import AlohamoraDataError, DataRepairWarning, DataRootWarning, ImplausibleDataWarning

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
    doubts = [str(w.message) for w in caught if issubclass(w.category, ImplausibleDataWarning)]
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
    return lambda: filters.complementary(t, g, a, alpha=1.5)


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
    import os
    (tmp / "notes.txt").write_text("x")

    def action():
        old = os.environ.get(data.ENV_VAR)
        os.environ[data.ENV_VAR] = str(tmp)
        try:
            return data.resolve_root(report=False)
        finally:
            os.environ.pop(data.ENV_VAR) if old is None else os.environ.__setitem__(data.ENV_VAR, old)
    return action
