"""Any recording: our CSV and NPZ, phyphox's export on two clocks, units stated never guessed, one-line errors."""
import json
import re
import warnings
import zipfile

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import COURSE_PARAMS, DEFAULT_PARAMS, ESTIMATORS, GRAVITY, Prepared, metrics
from alohamora_lib.errors import AlohamoraDataError, DataRepairWarning, ImplausibleDataWarning
from alohamora_lib.recording import load_recording, resample, write_recording
from alohamora_lib.rotations import up_in_body
from alohamora_lib.synthetic import simulate_imu
from motion import moving_session


@pytest.fixture(scope="module")
def session():
    t, gyro, accel, truth = moving_session(600, seed=3)
    return {"t": t + 12.5, "gyro": gyro, "accel": accel, "truth": truth}


def same(prep, s, truth=True):
    assert np.allclose(prep.timestamps, s["t"], atol=1e-8) and np.allclose(prep.t, s["t"] - s["t"][0], atol=1e-8)
    assert np.allclose(prep.gyro, s["gyro"], rtol=1e-8, atol=1e-8)
    assert np.allclose(prep.accel, s["accel"], rtol=1e-8, atol=1e-8)
    if truth:
        assert np.degrees((prep.truth.inv() * s["truth"]).magnitude()).max() < 1e-5
    assert prep.number is None and not prep.in_gap.any() and np.array_equal(prep.imu_index, np.arange(len(prep)))


@pytest.mark.parametrize("name, units", [
    ("rec.csv", {}),
    ("rec.csv", {"time_unit": "ms", "gyro_unit": "deg/s", "accel_unit": "g"}),
    ("rec.npz", {}),
    ("rec.npz", {"time_unit": "ns", "gyro_unit": "deg/s", "accel_unit": "g"}),
])
def test_csv_and_npz_round_trip_with_their_units(tmp_path, session, name, units):
    path = write_recording(session, tmp_path / name, **units)
    prep = load_recording(path)
    same(prep, session)
    assert prep.source == str(path) and prep.repairs == {"imu_repeated": 0, "imu_time_jumps": 0}


@pytest.mark.parametrize("name", ["export", "export.zip"])
def test_phyphox_round_trip(tmp_path, session, name):
    path = write_recording(session, tmp_path / name, format="phyphox")
    prep = load_recording(path)
    assert prep.truth is None  # phyphox has no place for truth
    assert np.allclose(prep.t, session["t"] - session["t"][0], atol=1e-8)
    assert np.allclose(prep.gyro, session["gyro"], rtol=1e-8) and np.allclose(prep.accel, session["accel"], rtol=1e-8)
    assert prep.repairs["gyro_outside_accel"] == 0 and prep.repairs["accel_samples"] == len(session["t"])


def test_phyphox_export_looks_like_the_apps(tmp_path, session):
    path = write_recording(session, tmp_path / "export")
    gyro = (path / "Gyroscope.csv").read_text().splitlines()
    assert gyro[0] == '"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z (rad/s)"'
    assert gyro[1].startswith("0.000000000E0,")
    accel = (path / "Accelerometer.csv").read_text().splitlines()[0]
    assert accel == '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)"'
    assert (path / "meta" / "device.csv").is_file() and (path / "meta" / "time.csv").is_file()


def test_writing_is_bit_for_bit_repeatable(tmp_path, session):
    for name in ("a.csv", "a.npz", "a.zip"):
        first = write_recording(session, tmp_path / name).read_bytes()
        assert write_recording(session, tmp_path / name, force=True).read_bytes() == first
    with pytest.raises(AlohamoraDataError, match="exists; pass force=True"):
        write_recording(session, tmp_path / "a.csv")


@pytest.mark.parametrize("name", ["rec.npz", "rec.csv", "export"])
def test_write_recording_never_overwrites_its_input_nor_writes_into_data(tmp_path, session, name):
    """The commands' output guard, for the library's writer: force=True changes neither rule."""
    data = tmp_path / "course" / "Train" / "IMU"
    data.mkdir(parents=True)
    path = write_recording(session, tmp_path / name)
    before = sorted((p.relative_to(tmp_path), p.read_bytes()) for p in tmp_path.rglob("*") if p.is_file())
    prep = load_recording(path)
    with pytest.raises(AlohamoraDataError, match="is an input of this run"):
        write_recording(prep, path, force=True)
    (tmp_path / "link.npz").symlink_to(path)
    with pytest.raises(AlohamoraDataError, match="is an input of this run"):
        write_recording(prep, tmp_path / "link.npz", force=True)  # the link followed
    (tmp_path / "link.npz").unlink()
    if path.is_dir():
        with pytest.raises(AlohamoraDataError, match="inside the input folder"):
            write_recording(prep, path / "copy.csv")
    with pytest.raises(AlohamoraDataError, match="inside the data folder"):
        write_recording(session, data / "rec.csv", force=True)
    assert sorted((p.relative_to(tmp_path), p.read_bytes()) for p in tmp_path.rglob("*") if p.is_file()) == before
    write_recording(prep, tmp_path / ("other" + path.suffix))  # elsewhere: fine


def test_write_recording_onto_a_full_disk_leaves_nothing(tmp_path, session, monkeypatch):
    import errno

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(np, "savez", full)
    with pytest.raises(AlohamoraDataError, match=r"rec.npz: cannot write it \(No space left on device\); nothing"):
        write_recording(session, tmp_path / "rec.npz")
    assert list(tmp_path.iterdir()) == []


#: Writes every format of a 600-sample recording under a 16 kB file-size limit (``ulimit -f``) in one process.
_UNDER_LIMIT = """
import json, resource, sys
import numpy as np
from alohamora_lib.errors import AlohamoraDataError
from alohamora_lib.recording import write_recording
s = {k: np.asarray(v) for k, v in json.loads(sys.argv[1]).items()}
resource.setrlimit(resource.RLIMIT_FSIZE, (16384, 16384))
for name, fmt in (("r.csv", None), ("r.npz", None), ("p", "phyphox"), ("p.zip", None), ("sl", "sensorlogger")):
    try:
        write_recording(s, sys.argv[2] + "/" + name, fmt)
        print("written", name)
    except AlohamoraDataError as exc:
        print(exc)
"""


def test_every_format_past_a_file_size_limit_leaves_nothing(tmp_path, session):
    import subprocess
    import sys

    plain = {k: np.asarray(v).tolist() for k, v in session.items() if k != "truth"}
    proc = subprocess.run([sys.executable, "-c", _UNDER_LIMIT, json.dumps(plain), str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    lines = proc.stdout.splitlines()
    assert proc.returncode == 0 and len(lines) == 5, proc.stderr[-2000:]
    for line, name in zip(lines, ("r.csv", "r.npz", "p", "p.zip", "sl"), strict=True):
        assert line == f"{tmp_path / name}: cannot write it (File too large); nothing half-written was left", line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["phyphox", "sensorlogger"])
def test_a_phone_folder_on_a_full_disk_leaves_nothing_and_keeps_the_old_one(tmp_path, session, monkeypatch, fmt):
    import errno
    import os

    old = write_recording(session, tmp_path / "export", fmt)
    before = sorted((p.relative_to(tmp_path), p.read_bytes()) for p in tmp_path.rglob("*") if p.is_file())
    calls = []

    def full(fd):
        calls.append(fd)
        if len(calls) == 2:  # the second file: the first is whole, the second cut
            raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(AlohamoraDataError, match=r"export: cannot write it \(No space left on device\); nothing"):
        write_recording(dict(session, gyro=session["gyro"] * 2), old, fmt, force=True)
    assert sorted((p.relative_to(tmp_path), p.read_bytes()) for p in tmp_path.rglob("*") if p.is_file()) == before


def test_force_replaces_a_whole_export_folder_at_once(tmp_path, session):
    path = write_recording(session, tmp_path / "export", "phyphox")
    write_recording(session, path, "sensorlogger", force=True)
    assert sorted(p.name for p in path.rglob("*")) == ["Gyroscope.csv", "TotalAcceleration.csv"]  # no phyphox file
    assert [p.name for p in tmp_path.iterdir()] == ["export"]  # no hidden folder left beside it
    assert len(load_recording(path, accel_sign=1)) == len(session["t"])


@pytest.mark.parametrize("name", ["r.csv", "r.npz", "r.zip", "export"])
def test_a_read_only_folder_is_named_not_the_hidden_file(tmp_path, session, monkeypatch, name):
    """The operating system refuses the hidden file beside the output (a read-only folder; faked, so that it
    binds root too): the message names the output."""
    import os
    import tempfile

    def refuse(path, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))
    hidden = lambda *args, dir=None, prefix="", **kwargs: refuse(os.path.join(dir, prefix + "x.part"))  # noqa: E731
    monkeypatch.setattr(tempfile, "mkstemp", hidden)
    monkeypatch.setattr(os, "mkdir", refuse)
    with pytest.raises(AlohamoraDataError) as err:
        write_recording(session, tmp_path / name)
    assert str(err.value) == f"{tmp_path / name}: cannot write it (Permission denied)"
    assert list(tmp_path.iterdir()) == []


def test_phyphox_two_clocks_are_resampled_onto_the_gyros(tmp_path):
    """Gyro at ~400 Hz, accelerometer at ~250 Hz starting later: accel interpolated at the gyro's instants."""
    rng = np.random.default_rng(5)
    tg = np.cumsum(np.full(2000, 1 / 400) + rng.uniform(-2e-4, 2e-4, 2000))
    ta = 0.0123 + np.cumsum(np.full(1240, 1 / 250) + rng.uniform(-2e-4, 2e-4, 1240))

    def att(tt):
        return Rotation.from_rotvec(np.column_stack([0.5 * np.sin(1.1 * tt), 0.3 * np.sin(0.7 * tt), 0.2 * tt]))

    truth_g, truth_a = att(tg), att(ta)
    gyro = (att(tg - 1e-5).inv() * att(tg + 1e-5)).as_rotvec() / 2e-5
    path = write_recording((tg, gyro, GRAVITY * up_in_body(truth_g)), tmp_path / "phone",
                           accel_source=(ta, GRAVITY * up_in_body(truth_a)))
    with pytest.warns(DataRepairWarning, match=r"dropped \d+ of 2000 gyro samples outside the accelerometer"):
        prep = load_recording(path)
    start = min(tg[0], ta[0])
    inside = (tg - start >= ta[0] - start) & (tg <= ta[-1])
    assert prep.repairs["gyro_outside_accel"] == (~inside).sum() > 0 and prep.repairs["accel_samples"] == 1240
    assert np.allclose(prep.timestamps, tg[inside] - start, atol=1e-8)  # the gyro's own clock
    assert np.array_equal(prep.imu_index, np.flatnonzero(inside))
    assert np.allclose(prep.gyro, gyro[inside], rtol=1e-8)
    # linear interpolation of a slowly turning gravity: within 1e-3 of the truth at the gyro's instants
    assert np.abs(prep.accel - GRAVITY * up_in_body(truth_g[inside])).max() < 1e-3 * GRAVITY


HEADERS = [
    ("t[ms],gyro_x[deg/s],gyro_y[deg/s],gyro_z[deg/s],accel_x[g],accel_y[g],accel_z[g]", {}),
    ("time_ms,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g", {}),
    ('"Time (ms)","gx (deg/s)","gy (deg/s)","gz (deg/s)","ax (g)","ay (g)","az (g)"', {}),
    ("t,wx,wy,wz,ax,ay,az", {"time_unit": "ms", "gyro_unit": "deg/s", "accel_unit": "g"}),
    ("timestamp[ms],gyr_x,gyr_y,gyr_z,acc_x[g],acc_y[g],acc_z[g]", {"gyro_unit": "deg/s"}),
]


@pytest.mark.parametrize("header, units", HEADERS)
def test_units_stated_by_the_header_or_by_argument(tmp_path, session, header, units):
    """Every header states time in ms, gyro in deg/s, accel in g, or the arguments do: the same recording."""
    table = np.column_stack([session["t"] * 1e3, np.degrees(session["gyro"]), session["accel"] / GRAVITY])
    path = tmp_path / "rec.csv"
    path.write_text(header + "\n" + "\n".join(",".join(f"{v:.12g}" for v in row) for row in table) + "\n")
    same(load_recording(path, **units), session, truth=False)


def test_semicolon_and_decimal_comma(tmp_path, session):
    rows = [";".join(f"{v:.12g}".replace(".", ",") for v in row)
            for row in np.column_stack([session["t"], session["gyro"], session["accel"]])]
    path = tmp_path / "rec.csv"
    path.write_text("# exported by hand\nt[s];gyro_x[rad/s];gyro_y[rad/s];gyro_z[rad/s];ax[m/s^2];ay[m/s^2];az[m/s^2]\n"
                    + "\n".join(rows))
    same(load_recording(path), session, truth=False)


def test_an_unstated_unit_is_refused_with_the_ways_to_state_it(tmp_path, session):
    path = write_recording(session, tmp_path / "rec.csv")
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join(["t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z,qx,qy,qz,qw"]
                              + path.read_text().splitlines()[1:]))
    with pytest.raises(AlohamoraDataError) as err:
        load_recording(bare, time_unit="s", accel_unit="m/s2")
    msg = str(err.value)
    assert msg.startswith(str(bare)) and "gyro unit is not stated" in msg
    assert "gyro_x[rad/s]" in msg and "gyro_unit=rad/s|deg/s" in msg
    same(load_recording(bare, time_unit="s", gyro_unit="rad/s", accel_unit="m/s2"), session)


def test_accel_sign_for_a_coremotion_style_file(tmp_path, session):
    """iOS CoreMotion reports g with -1 on z at rest: accel_sign=-1 turns it into ours."""
    path = tmp_path / "ios.csv"
    table = np.column_stack([session["t"], session["gyro"], -session["accel"] / GRAVITY])
    np.savetxt(path, table, delimiter=",", fmt="%.12g", comments="",
               header="t[s],gyro_x[rad/s],gyro_y[rad/s],gyro_z[rad/s],accel_x[g],accel_y[g],accel_z[g]")
    same(load_recording(path, accel_sign=-1), session, truth=False)
    with pytest.raises(AlohamoraDataError, match="accelerometer-sign check.*pass accel_sign=-1 to flip it"):
        load_recording(path)  # -g at rest: never used, nor flipped, silently
    as_is = load_recording(path, accel_sign=1)  # stated: used as it is (tilt upside down)
    assert np.allclose(as_is.accel, -session["accel"], rtol=1e-8)


@pytest.mark.parametrize("axis, turn", [("x", ("y", 90)), ("y", ("x", -90))])
def test_a_flipped_sign_is_refused_on_a_device_that_starts_on_its_side(tmp_path, session, axis, turn):
    """The gravity direction at rest on whatever axis: a device on its side reads g on x or y, not z."""
    side = Rotation.from_euler(turn[0], turn[1], degrees=True)  # the body's axes turned: gravity off z
    gyro, accel = side.apply(session["gyro"]), side.apply(session["accel"])
    assert np.argmax(np.abs(accel[:100].mean(axis=0))) == "xyz".index(axis)
    rightly = write_recording({"t": session["t"], "gyro": gyro, "accel": accel}, tmp_path / "side.csv")
    assert np.allclose(load_recording(rightly).accel, accel, rtol=1e-8)  # +g along its up: read as it is
    flipped = write_recording({"t": session["t"], "gyro": gyro, "accel": -accel}, tmp_path / "flipped.csv")
    says = rf"reads -\d+\.\d+ m/s\^2 on {axis}, expected \+g along up at rest.*on its side \(its -{axis} axis up\)"
    with pytest.raises(AlohamoraDataError, match=says + r".*pass accel_sign=1 to use it as it is"):
        load_recording(flipped)
    assert np.allclose(load_recording(flipped, accel_sign=-1).accel, accel, rtol=1e-8)
    # on its other side the right sign reads -g too: it cannot be told from a flipped one, so it must be stated
    other = Rotation.from_euler(turn[0], -turn[1], degrees=True)
    upside = write_recording({"t": session["t"], "gyro": other.apply(session["gyro"]),
                              "accel": other.apply(session["accel"])}, tmp_path / "other.csv")
    with pytest.raises(AlohamoraDataError, match=says):
        load_recording(upside)
    assert np.allclose(load_recording(upside, accel_sign=1).accel, other.apply(session["accel"]), rtol=1e-8)


def test_repeated_timestamps_are_dropped_and_counted(tmp_path, session):
    s = dict(session, t=session["t"].copy())
    s["t"][[10, 20]] = s["t"][[9, 19]]
    path = write_recording(s, tmp_path / "rec.csv")
    with pytest.warns(DataRepairWarning, match="dropped 2 of 600 samples"):
        prep = load_recording(path)
    assert prep.repairs["imu_repeated"] == 2 and len(prep) == 598
    assert 10 not in prep.imu_index and 20 not in prep.imu_index


def test_a_time_column_coarser_than_the_samples_is_named_as_the_cause(tmp_path, session):
    s = dict(session, t=np.floor(session["t"] * 50) / 50)  # 100 Hz samples, timestamps in 20 ms steps
    path = write_recording(s, tmp_path / "coarse.csv")
    with pytest.warns(DataRepairWarning, match="moves in steps of 0.02 s, coarser than the sensor samples"):
        load_recording(path)


@pytest.mark.parametrize("times, says", [
    ([5.0] * 50, "50 samples, all at one timestamp (5 s); at least two samples with distinct timestamps"),
    ([5.0], "one sample; at least two samples with distinct timestamps are needed"),
    ([5.0, 5.0], "2 samples, all at one timestamp (5 s)"),
])
def test_fewer_than_two_distinct_timestamps_are_refused_before_the_clock_is_named(tmp_path, times, says):
    """The order of the checks: too few distinct timestamps first, then the repeats and their clock."""
    path = _csv(tmp_path, rows=[f"{t},0.1,0.2,0.3,0.0,0.0,9.81" for t in times])
    with pytest.raises(AlohamoraDataError, match=re.escape(f"{path}: {says}")):
        load_recording(path)


def test_a_recording_too_short_to_estimate_well_warns(tmp_path, session):
    from alohamora_lib.constants import SHORT_RECORDING
    from alohamora_lib.errors import ShortRecordingWarning

    path = _csv(tmp_path, rows=[f"{0.01 * i},0.1,0.2,0.3,0.0,0.0,9.81" for i in range(3)])
    with pytest.warns(ShortRecordingWarning, match=r"bad.csv: 3 samples over 0.02 s, shorter than the 5 s"):
        assert len(load_recording(path)) == 3
    assert session["t"][-1] - session["t"][0] > SHORT_RECORDING
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShortRecordingWarning)
        load_recording(write_recording(session, tmp_path / "long.csv"))  # 6 s: no warning


def test_two_distinct_timestamps_pass_the_repeat_check(tmp_path):
    from alohamora_lib import validate

    repairs = {}
    with pytest.warns(DataRepairWarning, match="dropped 1 of 3 samples"):
        t, (values,), kept = validate.drop_repeated("x", np.array([1.0, 1.0, 1.01]), [np.arange(3.0)], repairs, "k")
    assert t.tolist() == [1.0, 1.01] and values.tolist() == [0.0, 2.0] and kept.tolist() == [0, 2]


def test_an_empty_cell_says_a_sensor_may_run_on_another_clock(tmp_path):
    path = _csv(tmp_path, rows=[f"{0.01 * i},0.1,0.2,0.3" + (",0.0,0.0,9.81" if i % 2 else ",,," ) for i in range(50)])
    with pytest.raises(AlohamoraDataError, match="an empty cell; a sensor logged at another rate leaves gaps"):
        load_recording(path)


def test_the_command_line_takes_tau_and_shows_each_warning_once(tmp_path, session, cli):
    fast = dict(session, t=session["t"] / 60, gyro=session["gyro"] * 60)  # the same motion, 60 times as fast
    assert np.abs(fast["gyro"]).max() > 40  # past any MEMS gyro: every estimator warns
    path = write_recording(fast, tmp_path / "fast.csv")
    proc = cli("estimate", "--recording", str(path), "--tau", "0.5", "--out", "est.npz", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if "beyond what MEMS gyros report" in line]
    assert len(lines) == len(set(lines)) >= 1, proc.stderr
    assert cli("estimate", "--recording", str(path), "--out", "default.npz", cwd=tmp_path).returncode == 0
    tau2, default = np.load(tmp_path / "est.npz"), np.load(tmp_path / "default.npz")
    assert not np.allclose(tau2["complementary"], default["complementary"])  # tau reached the filter
    assert np.allclose(tau2["gyro"], default["gyro"])


def _csv(tmp_path, header="t[s],gx[rad/s],gy[rad/s],gz[rad/s],ax[m/s^2],ay[m/s^2],az[m/s^2]", rows=None,
         name="bad.csv"):
    if rows is None:
        rows = [f"{0.01 * i},0.1,0.2,0.3,0.0,0.0,9.81" for i in range(50)]
    path = tmp_path / name
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    return path


def _rows(edit):
    rows = [[0.01 * i, 0.1, 0.2, 0.3, 0.0, 0.0, 9.81] for i in range(50)]
    edit(rows)
    return [",".join(str(v) for v in r) for r in rows]


BAD = [
    ("missing column", lambda p: _csv(p, header="t[s],gx[rad/s],gy[rad/s],ax[m/s^2],ay[m/s^2],az[m/s^2]",
                                      rows=["0,1,2,3,4,5"] * 3), "gyro lacks axis z"),
    ("no gyro", lambda p: _csv(p, header="t[s],ax[m/s^2],ay[m/s^2],az[m/s^2]", rows=["0,1,2,3"]), "no gyro columns"),
    ("non-numeric", lambda p: _csv(p, rows=_rows(lambda r: r[7].__setitem__(2, "abc"))),
     "line 9, column 'gy[rad/s]': 'abc' is not a number"),
    ("NaN", lambda p: _csv(p, rows=_rows(lambda r: r[30].__setitem__(5, "nan"))), "accel holds 1 NaN/Inf value(s), "
                                                                                  "first at sample 30"),
    ("backwards", lambda p: _csv(p, rows=_rows(lambda r: r[12].__setitem__(0, 0.05))), "time runs backwards"),
    ("ragged", lambda p: _csv(p, rows=_rows(lambda r: r[3].append(1.0))), "line 5 has 8 values, the header 7"),
    ("g as m/s2", lambda p: _csv(p, rows=[f"{0.01 * i},0.1,0.2,0.3,0,0,1.0" for i in range(50)]),
     "g read as m/s^2"),
    ("m/s2 as g", lambda p: _csv(p, header="t[s],gx[rad/s],gy[rad/s],gz[rad/s],ax[g],ay[g],az[g]"),
     "m/s^2 read as g"),
    ("ms as s", lambda p: _csv(p, rows=[f"{2.5 * i},0.1,0.2,0.3,0,0,9.81" for i in range(50)]),
     "is the time unit right"),
    ("unknown unit", lambda p: _csv(p, header="t[s],gx[rpm],gy[rpm],gz[rpm],ax[m/s^2],ay[m/s^2],az[m/s^2]"),
     "unknown gyro unit 'rpm'"),
    ("mixed units", lambda p: _csv(p, header="t[s],gx[rad/s],gy[deg/s],gz[rad/s],ax[m/s^2],ay[m/s^2],az[m/s^2]"),
     "different units"),
    ("no gravity", lambda p: _csv(p, rows=[f"{0.01 * i},0.1,0.2,0.3,0.01,0,0.02" for i in range(50)]),
     "without gravity"),
    ("linear acceleration", lambda p: _csv(p, header='"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)",'
                                           '"Gyroscope z (rad/s)","Linear Acceleration x (m/s^2)",'
                                           '"Linear Acceleration y (m/s^2)","Linear Acceleration z (m/s^2)"'),
     "acceleration without gravity"),
    ("empty", lambda p: _csv(p, header="", rows=[]), "empty"),
    ("header only", lambda p: _csv(p, rows=[]), "a header but no samples"),
    ("no such file", lambda p: p / "nothing.csv", "no such file or folder"),
    ("wrong suffix", lambda p: _csv(p, name="rec.mat"), "unknown recording format '.mat'"),
    ("npz keys", lambda p: (np.savez(p / "r.npz", t=np.arange(3.0)), p / "r.npz")[1], "lacks ['gyro', 'accel']"),
    ("npz shape", lambda p: (np.savez(p / "r.npz", t=np.arange(3.0), gyro=np.zeros((3, 2)), accel=np.zeros((3, 3))),
                             p / "r.npz")[1], "'gyro' must be numbers of shape (3, 3)"),
    ("npz no unit", lambda p: (np.savez(p / "r.npz", t=np.arange(3.0), gyro=np.zeros((3, 3)), accel=np.zeros((3, 3))),
                               p / "r.npz")[1], "the time unit is not stated"),
    ("not a zip", lambda p: (p / "x.npz").write_bytes(b"hello") and p / "x.npz", "not a readable .npz file"),
    ("phyphox half", lambda p: ((p / "export").mkdir(), _csv(p / "export", name="Accelerometer.csv"),
                                p / "export")[2], "no Gyroscope.csv in it"),
    ("bad zip", lambda p: (p / "e.zip").write_bytes(b"hello") and p / "e.zip", "not a readable zip file"),
    ("one phone file", lambda p: _csv(p, name="Gyroscope.csv"), "one sensor's file of a phone app's export"),
    ("truth not unit", lambda p: _csv(p, header="t[s],gx[rad/s],gy[rad/s],gz[rad/s],ax[m/s^2],ay[m/s^2],az[m/s^2],"
                                       "qx,qy,qz,qw", rows=[f"{0.01 * i},0,0,0,0,0,9.81,0,0,0,2" for i in range(9)]),
     "truth quaternion 0 has norm 2.000"),
]


@pytest.mark.parametrize("make, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_files_get_one_line_naming_the_file(tmp_path, make, message):
    path = make(tmp_path)
    with pytest.raises(AlohamoraDataError) as err:
        load_recording(path)
    text = str(err.value)
    assert message in text, text
    assert text.startswith(str(path)) and "\n" not in text


def test_rates_past_any_mems_gyro_warn_deg_s_and_still_load(tmp_path):
    path = _csv(tmp_path, rows=[f"{0.01 * i},0.1,120,0.3,0,0,9.81" for i in range(50)])
    with pytest.warns(ImplausibleDataWarning, match="deg/s read as rad/s"):
        assert len(load_recording(path)) == 50


def test_header_and_argument_must_agree(tmp_path, session):
    path = write_recording(session, tmp_path / "rec.csv", gyro_unit="deg/s")
    with pytest.raises(AlohamoraDataError, match="the header says the gyro is in deg/s, the argument gyro_unit says"):
        load_recording(path, gyro_unit="rad/s")
    assert np.allclose(load_recording(path, gyro_unit="dps").gyro, session["gyro"])


def test_phyphox_zip_with_a_folder_inside(tmp_path, session):
    """The app's zip may hold the files under a folder of the experiment's name."""
    folder = write_recording(session, tmp_path / "export")
    path = tmp_path / "shared.zip"
    with zipfile.ZipFile(path, "w") as z:
        for f in folder.rglob("*.csv"):
            z.write(f, "My experiment 2026-01-01/" + str(f.relative_to(folder)))
    assert np.allclose(load_recording(path).gyro, session["gyro"])


def test_resample_keeps_the_motion(session):
    prep = Prepared(number=None, t=session["t"] - session["t"][0], timestamps=session["t"], gyro=session["gyro"],
                    accel=session["accel"], truth=session["truth"])
    slow = resample(prep, 50.0)
    assert np.allclose(np.diff(slow.t), 0.02) and slow.timestamps[0] == session["t"][0]
    assert np.allclose(slow.gyro, np.column_stack([np.interp(slow.t, prep.t, prep.gyro[:, k]) for k in range(3)]))
    i = np.searchsorted(prep.t, slow.t[10])
    assert np.isclose(slow.t[10], prep.t[i]) or np.degrees(
        (slow.truth[10].inv() * prep.truth[i]).magnitude()) < 2  # SLERPed between neighbours
    assert metrics.tilt_error(slow.truth, Rotation.from_quat(
        [prep.truth[np.argmin(np.abs(prep.t - x))].as_quat() for x in slow.t])).max() < 2


@pytest.fixture(scope="module")
def fast_csv(tmp_path_factory):
    """A 400 Hz recording with a 2000 deg/s gyro (flips near 30 rad/s), written as CSV in deg/s and g."""
    rec = simulate_imu(400, 20, seed=11)
    path = write_recording(rec, tmp_path_factory.mktemp("fast") / "fast.csv", gyro_unit="deg/s", accel_unit="g")
    return rec, path


def test_a_400hz_2000dps_csv_runs_through_every_estimator_with_defaults(fast_csv):
    rec, path = fast_csv
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImplausibleDataWarning)
        prep = load_recording(path)
        assert np.abs(prep.gyro).max() > 20 and 380 < 1 / np.median(np.diff(prep.t)) < 420
        start = prep.truth[0]
        tilt = {}
        for name, est in ESTIMATORS.items():
            out = est.run(prep.t, prep.gyro, prep.accel, initial=start)   # the defaults run, finite
            assert len(out) == len(prep) and np.all(np.isfinite(out.as_quat())), name
            cheap = {"params": COURSE_PARAMS} if est.tuned else {}
            tilt[name] = metrics.tilt_error(est.run(prep.t, prep.gyro, prep.accel, initial=start, **cheap),
                                            prep.truth).mean()
    # this cheap gyro (scale 4-9 % off, as the course rig's) at the course rig's tuning: the fusing filters hold
    # tilt on this fast motion, the lessons' foils do not (the defaults are for a calibrated modern IMU)
    assert max(tilt[k] for k in ("complementary", "complementary_offline", "madgwick", "mahony")) < 8, tilt
    assert tilt["complementary"] < tilt["gyro"] and tilt["complementary"] < tilt["accel"], tilt


def test_cli_estimate_one_experiment_of_an_archive_holding_two(tmp_path, session, capsys):
    import zipfile
    one = write_recording(session, tmp_path / "one.zip")
    with zipfile.ZipFile(one) as z, zipfile.ZipFile(tmp_path / "two.zip", "w") as two:
        for name in z.namelist():
            for experiment in ("walk", "table"):
                two.writestr(f"{experiment}/{name}", z.read(name))
    from alohamora_lib.cli import main
    args = ["estimate", "--recording", str(tmp_path / "two.zip"), "--out", str(tmp_path / "est.npz")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "holds 2 experiments (table/, walk/)" in err and "pass --experiment 'table'" in err  # the flag's name
    assert main([*args, "--experiment", "walk"]) == 0, capsys.readouterr().err
    assert (tmp_path / "est.npz").is_file()


def test_cli_estimate_recording_end_to_end(tmp_path, session, cli):
    bare = tmp_path / "rec.csv"
    table = np.column_stack([session["t"] * 1e3, np.degrees(session["gyro"]), session["accel"],
                             session["truth"].as_quat()])
    np.savetxt(bare, table, delimiter=",", fmt="%.12g", comments="", header="t,gx,gy,gz,ax,ay,az,qx,qy,qz,qw")
    proc = cli("estimate", "--recording", "rec.csv", "--time-unit", "ms", "--gyro-unit", "deg/s",
               "--accel-unit", "m/s2", "--out", "est.npz", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = np.load(tmp_path / "est.npz")
    assert sorted(out.files) == sorted([*ESTIMATORS, "settings", "t", "truth"])
    # any recording gets the defaults for a modern IMU, said in one line and stored
    assert json.loads(str(out["settings"])) == DEFAULT_PARAMS.as_dict()
    assert np.allclose(out["t"], session["t"]) and out["complementary"].shape == (600, 4)
    assert np.allclose(out["truth"], session["truth"].as_quat())
    est = Rotation.from_quat(out["complementary"])
    assert metrics.tilt_error(est, session["truth"]).mean() < 3


@pytest.mark.parametrize("args, message", [
    (["--recording", "rec.csv", "--set", "1"], "not allowed with argument"),
    (["--recording", "rec.csv"], "the time unit is not stated"),
    (["--recording", "rec.csv", "--gyro-unit", "rad/s", "--time-unit", "s", "--accel-unit", "m/s2", "--repair"],
     "--repair and --data are for the course sets"),
    (["--recording", "nothing.csv"], "no such file or folder"),
    (["--recording", "rec.csv", "--time-unit", "s"], "or pass --gyro-unit rad/s|deg/s"),  # its flags, not keywords
    (["--recording", "good.csv", "--tau", "0"], "must be > 0"),
])
def test_cli_recording_errors_are_one_line_and_exit_2(tmp_path, session, args, message, cli):
    write_recording(session, tmp_path / "good.csv")
    (tmp_path / "rec.csv").write_text("t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.8\n0.01,0,0,0,0,0,9.8\n")
    proc = cli("estimate", *args, "--out", "x.npz", cwd=tmp_path)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    if "not allowed" not in message:
        assert proc.stderr.startswith("error: ") and proc.stderr.count("\n") == 1


@pytest.mark.parametrize("name", ["sl-export", "sl-export.zip"])
def test_sensor_logger_android_round_trip_on_two_clocks(tmp_path, session, name):
    accel_t = session["t"][::2] + 0.003
    path = write_recording(session, tmp_path / name, format="sensorlogger",
                           accel_source=(accel_t, session["accel"][::2]))
    if path.is_dir():
        assert (path / "Gyroscope.csv").read_text().startswith("time,seconds_elapsed,z,y,x\n")
        assert (path / "TotalAcceleration.csv").is_file()
    with pytest.warns(DataRepairWarning, match="outside the accelerometer's time span"):
        prep = load_recording(path)
    assert prep.repairs["accel_samples"] == 300 and prep.repairs["gyro_outside_accel"] == 2
    kept = prep.imu_index
    assert np.allclose(prep.gyro, session["gyro"][kept], rtol=1e-8, atol=1e-9)
    assert np.abs(prep.accel - session["accel"][kept]).max() < 0.05  # interpolated between 2 samples at ~50 Hz


def _sensor_logger_file(path, t, xyz):
    rows = [f"{1_700_000_000_000_000_000 + int(tk * 1e9)},{tk:.9f},{v[2]:.10g},{v[1]:.10g},{v[0]:.10g}"
            for tk, v in zip(t, xyz, strict=True)]
    path.write_text("time,seconds_elapsed,z,y,x\n" + "\n".join(rows) + "\n")


def test_sensor_logger_ios_needs_the_sign_stated(tmp_path, session):
    """iOS: Accelerometer.csv without gravity plus Gravity.csv, in CoreMotion's sign unless standardised."""
    folder = tmp_path / "ios"
    folder.mkdir()
    t = session["t"] - session["t"][0]
    _sensor_logger_file(folder / "Gyroscope.csv", t, session["gyro"])
    _sensor_logger_file(folder / "Accelerometer.csv", t, np.zeros_like(session["accel"]))  # no linear acceleration
    _sensor_logger_file(folder / "Gravity.csv", t, -session["accel"])                       # iOS: -z up at rest
    with pytest.raises(AlohamoraDataError, match="pass accel_sign=-1 .the app's default. or accel_sign=1"):
        load_recording(folder)
    prep = load_recording(folder, accel_sign=-1)
    assert np.allclose(prep.accel, session["accel"], rtol=1e-8, atol=1e-8)
    (folder / "Gravity.csv").unlink()
    with pytest.raises(AlohamoraDataError, match="Accelerometer.csv is acceleration without gravity"):
        load_recording(folder, accel_sign=-1)


def test_a_folder_of_one_csv_per_sensor_is_read_on_two_clocks(tmp_path):
    t, ta = np.arange(0, 10, 0.005), np.arange(0.001, 10, 0.01)  # gyro 200 Hz, accelerometer 100 Hz, offset
    np.savetxt(tmp_path / "Gyroscope.csv", np.column_stack([t, 0 * t, 0 * t, 0.1 + 0 * t]), delimiter=",",
               header="t[s],gyro_x[rad/s],gyro_y[rad/s],gyro_z[rad/s]", comments="")
    np.savetxt(tmp_path / "Accelerometer.csv", np.column_stack([ta, 0 * ta, 0 * ta, GRAVITY + 0 * ta]),
               delimiter=",", header="t[s],accel_x[m/s^2],accel_y[m/s^2],accel_z[m/s^2]", comments="")
    with pytest.warns(DataRepairWarning, match="outside the accelerometer's time span"):
        prep = load_recording(tmp_path)
    assert prep.repairs["accel_samples"] == ta.size and len(prep) == t.size - 2
    assert np.allclose(prep.accel, [0, 0, GRAVITY]) and np.allclose(prep.gyro[:, 2], 0.1)


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "utf-16", "utf-16-le", "utf-16-be", "cp1252"])
def test_a_csv_in_any_common_encoding_is_read(tmp_path, session, encoding):
    """UTF-8, UTF-16 with or without its BOM, Windows-1252 (Excel's CSV): read; the encoding told from the start."""
    text = "# recorded at the café, 21 °C\n" + write_recording(session, tmp_path / "r.csv").read_text()
    (tmp_path / "e.csv").write_bytes(text.encode(encoding))
    same(load_recording(tmp_path / "e.csv"), session)
