"""Random and corrupted input: the loaders and estimators give a valid result or the library's
own error, never anything else. Short in CI; a long run:

    ALOHAMORA_FUZZ=long python -m pytest tests/test_fuzz.py
"""
import os
import shutil
import warnings

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from alohamora_lib import data, estimators as filters, prepare
from alohamora_lib.errors import AlohamoraDataError

from paths import DEFAULT_DATA

settings.register_profile("ci", max_examples=25, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.register_profile("long", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
PROFILE = "long" if os.environ.get("ALOHAMORA_FUZZ") == "long" else "ci"

IMU3 = "Test/IMU/imuRaw3.mat"
VICON1 = "Train/Vicon/viconRot1.mat"


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "course"
    shutil.copytree(DEFAULT_DATA, path, ignore=shutil.ignore_patterns("course"))
    return path


def valid_or_our_error(action):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = action()
        except AlohamoraDataError as exc:
            assert str(exc)
            return None
    return result


def check_prepared(prep):
    assert np.all(np.isfinite(prep.gyro)) and np.all(np.isfinite(prep.accel)) and np.all(np.diff(prep.t) > 0)
    if prep.truth is not None:
        assert np.all(np.isfinite(prep.truth.as_quat()))


@settings(settings.get_profile(PROFILE))
@given(st.binary(max_size=3000))
def test_random_bytes_as_a_mat_file(root, raw):
    original = (root / IMU3).read_bytes()
    try:
        (root / IMU3).write_bytes(raw)
        valid_or_our_error(lambda: data.load_dataset(3, root))
    finally:
        (root / IMU3).write_bytes(original)


@settings(settings.get_profile(PROFILE))
@given(st.data())
def test_corrupted_real_files(root, draw):
    name = draw.draw(st.sampled_from([IMU3, VICON1]))
    original = (root / name).read_bytes()
    raw = bytearray(original)
    for _ in range(draw.draw(st.integers(1, 20))):
        raw[draw.draw(st.integers(0, len(raw) - 1))] = draw.draw(st.integers(0, 255))
    raw = raw[: draw.draw(st.integers(0, len(raw)))]
    try:
        (root / name).write_bytes(bytes(raw))
        number = 3 if name == IMU3 else 1
        prep = valid_or_our_error(lambda: prepare(data.load_dataset(number, root)))
        if prep is not None:
            check_prepared(prep)
    finally:
        (root / name).write_bytes(original)


special = st.sampled_from([np.nan, np.inf, -np.inf, 0.0, 1023.0, 1e12, -5.0])
counts = st.one_of(st.floats(0, 1023), special)


@settings(settings.get_profile(PROFILE))
@given(st.integers(1, 400).flatmap(lambda n: st.tuples(
    arrays(float, st.sampled_from([(6, n), (5, n), (6, n + 1), (n,)]), elements=counts),
    arrays(float, st.sampled_from([(1, n), (1, n - 1), (n,)]), elements=st.one_of(st.floats(0, 100), special)))))
def test_random_arrays_in_an_imu_file(root, arrs):
    vals, ts = arrs
    original = (root / IMU3).read_bytes()
    try:
        scipy.io.savemat(root / IMU3, {"vals": vals, "ts": np.sort(ts, axis=-1) if ts.size else ts})
        prep = valid_or_our_error(lambda: prepare(data.load_dataset(3, root)))
        if prep is not None:
            check_prepared(prep)
    finally:
        (root / IMU3).write_bytes(original)


finite_or_not = st.one_of(st.floats(-50, 50), special)


@settings(settings.get_profile(PROFILE))
@given(st.integers(1, 60).flatmap(lambda n: st.tuples(
    arrays(float, st.sampled_from([(n,), (n + 1,)]), elements=st.one_of(st.floats(0, 10), special)),
    arrays(float, st.sampled_from([(n, 3), (n, 2)]), elements=finite_or_not),
    arrays(float, st.sampled_from([(n, 3), (n - 1, 3)]), elements=finite_or_not),
    st.one_of(st.floats(-1, 2), special))))
def test_random_estimator_inputs(inputs):
    t, gyro, accel, alpha = inputs
    t = np.sort(t)
    for estimate in (lambda: filters.complementary(t, gyro, accel, alpha=alpha),
                     lambda: filters.complementary_euler(t, gyro, accel, alpha=alpha),
                     lambda: filters.integrate_gyro(t, gyro),
                     lambda: filters.tilt_from_gravity(accel)):
        result = valid_or_our_error(estimate)
        if result is not None:
            assert np.all(np.isfinite(result.as_quat()))


# -- which files make a set: random folder trees ------------------------------------------------
ENTRY_NAMES = ["imuRaw{n}.mat", "imuRaw0{n}.mat", "viconRot{n}.mat", "viconRot0{n}.mat", "viconrot{n}.mat",
               "ImuRaw{n}.MAT", "notes{n}.txt", ".imuRaw{n}.mat"]
entries = st.lists(st.tuples(st.sampled_from(["Train", "Test"]), st.sampled_from(["IMU", "Vicon"]),
                             st.sampled_from(ENTRY_NAMES), st.integers(1, 3),
                             st.sampled_from(["file", "folder", "broken link", "link"])), max_size=8)


@settings(settings.get_profile(PROFILE))
@given(entries)
def test_random_folder_trees_name_each_set_once(root, tree):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "d"
        shutil.copytree(root, base)
        for split, kind, name, n, what in tree:
            path = base / split / kind / name.format(n=n)
            path.parent.mkdir(parents=True, exist_ok=True)
            if path.exists() or path.is_symlink():
                continue
            source = root / ("Train/IMU/imuRaw1.mat" if kind == "IMU" else "Train/Vicon/viconRot1.mat")
            if what == "file":
                shutil.copy(source, path)
            elif what == "folder":
                path.mkdir()
            elif what == "link":
                path.symlink_to(source)
            else:
                path.symlink_to(base / "gone.mat")
        found = valid_or_our_error(lambda: data.find_datasets(base))
        if found is not None:
            numbers = [d.number for d in found]
            assert len(numbers) == len(set(numbers))
            assert all(d.imu.is_file() and (d.vicon is None or d.vicon.is_file()) for d in found)
            assert all(d.has_vicon for d in found if d.split == "Train")


# -- plausibility: garbage must never run silently ---------------------------------------------
IMU1 = "Train/IMU/imuRaw1.mat"
GARBAGE = {
    "IMUParams rows swapped": lambda m: m["IMUParams.mat"].update(IMUParams=m["IMUParams.mat"]["IMUParams"][::-1]),
    "IMUParams 1/scale": lambda m: m["IMUParams.mat"].update(
        IMUParams=np.vstack([1 / m["IMUParams.mat"]["IMUParams"][0], m["IMUParams.mat"]["IMUParams"][1]])),
    "gyro rows first": lambda m: m[IMU1].update(vals=np.roll(m[IMU1]["vals"], 3, axis=0)),
    "accelerometer stuck": lambda m: m[IMU1]["vals"].__setitem__(slice(0, 3), m[IMU1]["vals"][:3, :1]),
    "all-zero vals": lambda m: m[IMU1].update(vals=np.zeros_like(m[IMU1]["vals"])),
    "IMU ts in ms": lambda m: m[IMU1].update(ts=m[IMU1]["ts"] * 1e3),
    "IMU ts in µs": lambda m: m[IMU1].update(ts=m[IMU1]["ts"] * 1e6),
    "Vicon ts in ms": lambda m: m[VICON1].update(ts=m[VICON1]["ts"] * 1e3),
    "Vicon world-to-body": lambda m: m[VICON1].update(rots=np.transpose(m[VICON1]["rots"], (1, 0, 2))),
}


@settings(settings.get_profile(PROFILE))
@given(st.lists(st.sampled_from(sorted(GARBAGE)), min_size=1, max_size=3, unique=True),
       st.sampled_from([None, True]))
def test_garbage_is_refused_never_run(root, kinds, repair):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "d"
        shutil.copytree(root, base)
        mats = {name: {k: v for k, v in scipy.io.loadmat(base / name).items() if not k.startswith("__")}
                for name in ("IMUParams.mat", IMU1, VICON1)}
        for kind in kinds:
            GARBAGE[kind](mats)
        for name, content in mats.items():
            scipy.io.savemat(base / name, content)
        with warnings.catch_warnings(), pytest.raises(AlohamoraDataError):
            warnings.simplefilter("ignore")
            prepare(data.load_dataset(1, base), repair=repair)


@settings(settings.get_profile(PROFILE))
@given(st.floats(-7, 7), st.floats(-40, 40))
def test_rescaled_or_shifted_clocks_are_refused_or_sound(root, log_scale, shift):
    """Any IMU clock scale and Vicon shift: the library's error, or a result on a plausible clock and overlap."""
    import tempfile
    from pathlib import Path

    from alohamora_lib.constants import MIN_OVERLAP, SAMPLE_PERIOD_RANGE

    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "d"
        shutil.copytree(root, base)
        imu = scipy.io.loadmat(base / IMU1)
        ts = imu["ts"] * 10.0 ** log_scale
        scipy.io.savemat(base / IMU1, {"vals": imu["vals"], "ts": ts})
        vic = scipy.io.loadmat(base / VICON1)
        scipy.io.savemat(base / VICON1, {"rots": vic["rots"], "ts": vic["ts"] + shift})
        prep = valid_or_our_error(lambda: prepare(data.load_dataset(1, base)))
        if prep is not None:
            check_prepared(prep)
            lo, hi = SAMPLE_PERIOD_RANGE
            assert lo <= np.median(np.diff(prep.timestamps)) <= hi
            assert len(prep) >= MIN_OVERLAP * ts.size
