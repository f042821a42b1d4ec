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

from limits import within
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
    for estimate in (lambda: filters.complementary(t, gyro, accel, params=filters.DEFAULT_PARAMS.with_alpha(alpha)),
                     lambda: filters.complementary_euler(t, gyro, accel,
                                                         params=filters.DEFAULT_PARAMS.with_alpha(alpha)),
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


# -- the third round: recordings, archives, outputs and grading inputs --------------------------
import contextlib  # noqa: E402
import functools  # noqa: E402
import zipfile  # noqa: E402
from pathlib import Path  # noqa: E402


def load_or_our_error(path, **kwargs):
    from alohamora_lib.recording import load_recording
    with within():
        prep = valid_or_our_error(lambda: load_recording(path, **kwargs))
    if prep is not None:
        assert np.all(np.isfinite(prep.gyro)) and np.all(np.isfinite(prep.accel)) and np.all(np.diff(prep.t) > 0)
    return prep


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """A short tumbling recording as CSV, NPZ (plain and compressed) and a phyphox zip: ``{format: bytes}``."""
    from alohamora_lib.recording import write_recording
    from alohamora_lib.synthetic import GOOD_IMU, simulate_imu
    folder = tmp_path_factory.mktemp("recordings")
    rec = simulate_imu(100, 12, seed=4, sensor=GOOD_IMU)
    out = {}
    for name in ("rec.csv", "rec.npz", "phone.zip"):
        out[name] = write_recording(rec, folder / name).read_bytes()
    with np.load(folder / "rec.npz") as z:
        np.savez_compressed(folder / "packed.npz", **{k: z[k] for k in z.files})
    out["packed.npz"] = (folder / "packed.npz").read_bytes()
    return Recordings(out)


class Recordings(dict):
    """``{file name: bytes}``, shown by its names only (hypothesis prints a failing example's arguments)."""

    def __repr__(self):
        return f"Recordings({sorted(self)})"


@settings(settings.get_profile(PROFILE))
@given(st.sampled_from(["rec.npz", "packed.npz", "phone.zip"]), st.data())
def test_archives_corrupted_anywhere_give_our_error_in_time(tmp_path, recordings, name, draw):
    """Archives family: any bytes changed or cut in an NPZ or a phyphox zip: a result or one line, in time."""
    raw = bytearray(recordings[name])
    for _ in range(draw.draw(st.integers(1, 12))):
        raw[draw.draw(st.integers(0, len(raw) - 1))] = draw.draw(st.integers(0, 255))
    raw = raw[: draw.draw(st.integers(0, len(raw)))]
    path = tmp_path / f"f{draw.draw(st.integers(0, 10**9))}-{name}"
    path.write_bytes(bytes(raw))
    load_or_our_error(path)


npy_shapes = st.lists(st.one_of(st.integers(0, 5), st.integers(10**6, 10**15)), min_size=0, max_size=3)


@settings(settings.get_profile(PROFILE))
@given(npy_shapes, st.sampled_from(["<f8", "<i4", "|O", "<U3", "|b1", "<c16"]), st.integers(0, 200),
       st.sampled_from([zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED]))
def test_npz_members_with_any_header_give_our_error_in_time(tmp_path, shape, descr, body, compression):
    """Archives family: an .npy member announcing any shape and type over a body of any length."""
    import io
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": descr, "fortran_order": False, "shape": tuple(shape)})
    path = tmp_path / f"m{abs(hash((tuple(shape), descr, body, compression)))}.npz"
    t = np.arange(300) * 0.01
    with zipfile.ZipFile(path, "w", compression=compression) as z:
        for key, a in (("t", t), ("accel", np.tile([0.0, 0.0, 9.81], (300, 1))), ("time_unit", np.array("s")),
                       ("gyro_unit", np.array("rad/s")), ("accel_unit", np.array("m/s2"))):
            buf = io.BytesIO()
            np.save(buf, a)
            z.writestr(f"{key}.npy", buf.getvalue())
        z.writestr("gyro.npy", header.getvalue() + bytes(body))
    load_or_our_error(path)


@settings(settings.get_profile(PROFILE))
@given(st.integers(1, 4096), st.integers(1, 64))
def test_a_zip_bomb_of_any_ratio_is_read_or_refused_before_inflating(tmp_path, kilobytes, copies):
    """Archives family: a member of repeated bytes (any size, any ratio) is refused from its header or read."""
    path = tmp_path / f"b{kilobytes}-{copies}.zip"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("Gyroscope.csv", b"t,gx,gy,gz\n" + b"0,0,0,0\n" * (kilobytes * 128))
        z.writestr("Accelerometer.csv", b"t,ax,ay,az\n" * copies)
    load_or_our_error(path)


NOT_FILES = ["named pipe", "link to /dev/zero", "link to /dev/urandom", "folder", "broken link", "socket"]


def make_not_a_file(path: Path, kind: str) -> Path:
    import os
    import socket
    if kind == "named pipe":
        os.mkfifo(path)
    elif kind.startswith("link to /dev/"):
        path.symlink_to(kind.removeprefix("link to "))
    elif kind == "folder":
        path.mkdir()
    elif kind == "broken link":
        path.symlink_to(path.parent / "gone")
    else:
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(path))
        s.close()
    return path


@pytest.mark.parametrize("kind", NOT_FILES)
@pytest.mark.parametrize("reader", ["csv", "npz", "zip", "mat", "hand grades", "submission", "scores"])
def test_what_is_not_a_file_is_refused_in_time(tmp_path, kind, reader):
    """Files that are not files: each reader refuses a pipe, a device, a socket or a link to one at once."""
    from alohamora_lib.assignments import read_hand_grades
    from alohamora_lib.assignments.scores import read_scores
    from alohamora_lib.assignments.submissions import read_submission
    from alohamora_lib.recording import load_recording

    name = {"csv": "rec.csv", "npz": "rec.npz", "zip": "rec.zip", "mat": "IMUParams.mat", "hand grades": "h.csv",
            "submission": "alice_01-raw-to-physical.ipynb", "scores": "s.json"}[reader]
    if reader == "mat":
        shutil.copytree(DEFAULT_DATA, tmp_path / "d", ignore=shutil.ignore_patterns("course", "IMUParams.mat"))
        path = make_not_a_file(tmp_path / "d" / name, kind)
    else:
        path = make_not_a_file(tmp_path / name, kind)
    with within():
        if reader == "submission":
            nb, why = read_submission(path)
            assert nb is None and why, why
            return
        act = {"mat": lambda: data.load_dataset(1, tmp_path / "d"), "hand grades": lambda: read_hand_grades(path),
               "scores": lambda: read_scores(path)}.get(reader, lambda: load_recording(path))
        with pytest.raises(AlohamoraDataError) as err:
            act()
    assert str(path) in str(err.value) and "\n" not in str(err.value)


extreme = st.sampled_from([1e300, -1e300, 1e30, -4e4, 3e4, np.inf, np.nan, 1e-300, 0.0])


@settings(settings.get_profile(PROFILE))
@given(st.lists(st.tuples(st.sampled_from(["gyro", "accel"]), st.integers(0, 1199), st.integers(0, 2), extreme),
                min_size=1, max_size=6), st.sampled_from(["rec.csv", "rec.npz"]))
def test_extreme_values_are_refused_or_give_a_finite_result(tmp_path, recordings, spikes, name):
    """Values family: spikes past any sensor's range, Inf, NaN, denormals: our error, or a finite result."""
    from alohamora_lib.recording import load_recording, write_recording
    base = tmp_path / f"base-{name}"
    base.write_bytes(recordings[name])
    prep = load_recording(base)
    arrays = {"t": prep.timestamps, "gyro": prep.gyro.copy(), "accel": prep.accel.copy()}
    for kind, i, axis, value in spikes:
        arrays[kind][i % len(prep), axis] = value
    path = write_recording(arrays, tmp_path / f"spiked-{abs(hash(tuple(spikes)))}-{name}", force=True)
    load_or_our_error(path)


@settings(settings.get_profile(PROFILE))
@given(st.sampled_from([1, -1]), st.sampled_from([None, 1, -1]), st.sampled_from(["rec.csv", "rec.npz"]))
def test_an_accelerometer_reading_minus_g_at_rest_is_never_used_silently(tmp_path, recordings, sign, stated, name):
    """Values family: -g on z at rest is refused unless a sign is stated; a stated sign is applied as stated."""
    from alohamora_lib.recording import load_recording, write_recording
    base = tmp_path / f"base-{name}"
    base.write_bytes(recordings[name])
    prep = load_recording(base)
    path = write_recording({"t": prep.timestamps, "gyro": prep.gyro, "accel": sign * prep.accel},
                           tmp_path / f"s{sign}-{name}", force=True)
    result = valid_or_our_error(lambda: load_recording(path, accel_sign=stated))
    if sign == -1 and stated is None:
        assert result is None
    if result is not None:
        assert np.allclose(result.accel, (stated or 1) * sign * prep.accel, atol=1e-6)


RELATIONS = ["the input", "a link to the input", "inside the data folder", "inside a linked data folder",
             "through '..' into the data folder", "inside the phone export"]


@settings(settings.get_profile(PROFILE), max_examples=12)
@given(st.sampled_from(RELATIONS), st.booleans(), st.sampled_from(["estimate", "report", "synthesize"]))
def test_no_output_ever_lands_on_an_input_or_in_a_data_folder(tmp_path, recordings, relation, force, command):
    """Outputs family: whatever the path's route to an input or a data folder, and --force, it is refused
    before anything runs, and every input is left as it was."""
    import hashlib
    import tempfile

    from hypothesis import assume

    from alohamora_lib.cli import main
    assume(command == "estimate" or "data folder" in relation)  # a recording is an input of estimate's only
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        root = tmp / "course"
        shutil.copytree(DEFAULT_DATA, root, ignore=shutil.ignore_patterns("course", ".alohamora-generated"))
        (tmp / "linked").symlink_to(root)
        rec = tmp / "rec.npz"
        rec.write_bytes(recordings["rec.npz"])
        export = tmp / "export"
        export.mkdir()
        (export / "x").write_text("")
        (tmp / "out-link.npz").symlink_to(rec)
        suffix = ".npz" if command == "estimate" else ""
        out = {"the input": rec, "a link to the input": tmp / "out-link.npz",
               "inside the data folder": root / "Train" / f"o{suffix}",
               "inside a linked data folder": tmp / "linked" / f"o{suffix}",
               "through '..' into the data folder": tmp / "export" / ".." / "course" / f"o{suffix}",
               "inside the phone export": export / f"o{suffix}"}[relation]
        before = {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in [*root.rglob("*.mat"), rec]}
        args = {"estimate": ["estimate", "--recording", rec] if relation in RELATIONS[:2] + RELATIONS[5:]
                else ["estimate", "--data", root, "--set", "3"],
                "report": ["report", "--data", root, "--no-animation", "--sets", "3"],
                "synthesize": ["synthesize"]}[command]
        if command == "estimate" and relation == "inside the phone export":
            args = ["estimate", "--recording", export]
        with within(), contextlib.redirect_stderr(io.StringIO()) as err, contextlib.redirect_stdout(io.StringIO()):
            code = main([*map(str, args), "--out", str(out), *(["--force"] if force else [])])
        assert code == 2, err.getvalue()
        if force and command == "estimate":  # --force never makes it acceptable
            assert "inside the" in err.getvalue() or "is an input" in err.getvalue(), err.getvalue()
        assert before == {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in before}


import io  # noqa: E402


@settings(settings.get_profile(PROFILE), max_examples=10)
@given(st.lists(st.tuples(st.integers(0, 5), st.sampled_from(["", "-Copy1", "-Copy2", " (1)", "-1"]),
                          st.integers(0, 10**6)), min_size=1, max_size=12, unique_by=lambda x: x[:2]))
def test_every_submission_is_graded_or_named_one_result_each(tmp_path, subs):
    """Grades family: one result per (student, lesson), every other submission named in the JSON; no cap."""
    import json
    import os
    import tempfile

    from alohamora_lib.assignments import grade
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "subs"
        folder.mkdir()
        files = []
        for student, copy, mtime in subs:
            path = folder / f"s{student}_01-raw-to-physical{copy}.ipynb"
            path.write_text('{"cells": [')
            os.utime(path, (1e9 + mtime, 1e9 + mtime))
            files.append(path)
        with within():
            grade(folder, json_out=Path(tmp) / "s.json")
        scores = json.loads((Path(tmp) / "s.json").read_text())
        assert sorted(s["student"] for s in scores) == sorted({f"s{student}" for student, _, _ in subs})
        named = {Path(s["file"]).name for s in scores} | {
            Path(n.split("not graded: ")[1].split(" (one submission")[0]).name for s in scores for n in s["notes"]
            if "not graded: " in n}
        assert named == {p.name for p in files}


@functools.lru_cache(maxsize=1)
def lesson_cells() -> dict:
    from alohamora_lib.assignments.course import LESSONS, graded_cells
    return {lesson: graded_cells(lesson) for lesson in LESSONS}


@settings(settings.get_profile(PROFILE))
@given(st.text(max_size=60), st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "cp1252", "latin-1", "binary"]))
def test_hand_grades_in_any_encoding_are_read_or_refused_naming_it(tmp_path, comment, encoding):
    """Grading inputs family: a hand-grades CSV in any encoding (or bytes): read, or one line."""
    from alohamora_lib.assignments import read_hand_grades
    text = f"student,lesson,grade_id,points,comment\nalice,01,answer-01-1,1,{comment}\n"
    raw = (np.random.default_rng(len(comment)).bytes(300) if encoding == "binary"
           else text.encode(encoding, errors="replace"))
    path = tmp_path / f"h-{abs(hash((comment, encoding)))}.csv"
    path.write_bytes(raw)
    with within(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        grades = valid_or_our_error(lambda: read_hand_grades(path, lesson_cells()))
    if grades is not None and encoding in ("utf-8", "utf-8-sig", "utf-16") and "\n" not in comment \
            and "\r" not in comment and '"' not in comment and "," not in comment:
        assert grades[("alice", "01-raw-to-physical", "answer-01-1")][1] == comment.strip()


csv_cells = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(",;\t\"x0.e- \r\n", max_size=8),
                      st.just("9" * 200), st.just(""))


@settings(settings.get_profile(PROFILE))
@given(st.lists(st.lists(csv_cells, min_size=1, max_size=8), max_size=30), st.sampled_from([",", ";", "\t"]))
def test_any_csv_body_is_read_or_refused_naming_the_line(tmp_path, rows, delimiter):
    """Values family, the CSV reader: any cells under a right header: a result, or one line naming where."""
    header = delimiter.join(["t[s]", "gyro_x[rad/s]", "gyro_y[rad/s]", "gyro_z[rad/s]", "accel_x[m/s^2]",
                             "accel_y[m/s^2]", "accel_z[m/s^2]"])
    path = tmp_path / f"c{abs(hash((str(rows), delimiter)))}.csv"
    path.write_text(header + "\n" + "\n".join(delimiter.join(r) for r in rows) + "\n")
    load_or_our_error(path)
