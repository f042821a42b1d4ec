"""Output files: checked before computing, never left truncated, never silently lost to a concurrent run."""
import os
import subprocess
import sys

from pathlib import Path

import numpy as np
import pytest

from alohamora_lib.cli import main
from alohamora_lib.errors import AlohamoraDataError
from alohamora_lib.files import FolderLock, write_atomic


def test_a_write_that_dies_midway_leaves_nothing_behind(tmp_path):
    out = tmp_path / "x.npz"

    def dies(fh):
        fh.write(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt  # the run is killed while writing

    with pytest.raises(KeyboardInterrupt):
        write_atomic(out, dies)
    assert list(tmp_path.iterdir()) == []


def test_a_write_that_dies_midway_keeps_the_old_file(tmp_path):
    out = tmp_path / "x.npz"
    out.write_bytes(b"the old result")
    with pytest.raises(ZeroDivisionError):
        write_atomic(out, lambda fh: (fh.write(b"new"), 1 / 0))
    assert out.read_bytes() == b"the old result" and len(list(tmp_path.iterdir())) == 1


def test_an_exclusive_write_does_not_overwrite_a_file_that_appeared_meanwhile(tmp_path):
    out = tmp_path / "x.npz"
    out.write_bytes(b"the other run's result")
    with pytest.raises(AlohamoraDataError, match="created by another run"):
        write_atomic(out, lambda fh: fh.write(b"ours"), exclusive=True)
    assert out.read_bytes() == b"the other run's result" and len(list(tmp_path.iterdir())) == 1


def test_estimate_killed_during_its_write_leaves_no_npz(tmp_path, default_root, monkeypatch):
    out = tmp_path / "set1.npz"

    def killed(fh, **arrays):
        fh.write(b"PK\x03\x04")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", killed)
    with pytest.raises(KeyboardInterrupt):
        main(["estimate", "--data", str(default_root), "--set", "1", "--out", str(out)])
    assert list(tmp_path.iterdir()) == []


def test_two_estimates_into_one_new_out_do_not_both_succeed(tmp_path, default_root):
    out = tmp_path / "same.npz"
    args = [sys.executable, "-m", "alohamora_lib", "estimate", "--data", str(default_root), "--set", "1",
            "--out", str(out)]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.wait(), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)  # warnings, then one error line
    assert loser.splitlines()[-1].startswith("error: ") and "Traceback" not in loser
    assert "another run" in loser or "exists" in loser
    assert np.load(out)["t"].size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same.npz"]


def test_two_reports_into_one_folder_at_once_one_is_refused(tmp_path, default_root):
    out = tmp_path / "report"
    args = [sys.executable, "-m", "alohamora_lib", "report", "--data", str(default_root), "--out", str(out),
            "--no-animation"]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.wait(), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    # either the second started while the first ran (refused), or after it finished (both complete)
    assert codes in ([0, 2], [0, 0]), results
    if codes == [0, 2]:
        assert "another run" in next(err for code, err in results if code == 2)
    assert (out / "errors.md").is_file() and not (out / FolderLock.NAME).exists()
    assert not [p for p in out.iterdir() if p.name.endswith(".part")]


@pytest.mark.parametrize("command", ["report", "synthesize"])
def test_a_folder_another_run_is_filling_is_refused_as_busy_not_as_foreign(tmp_path, default_root, command,
                                                                           capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / ".errors.json.x1y2.part").write_text("{")  # the first run's file, half written
    args = ["--data", str(default_root), "--no-animation"] if command == "report" else []
    with FolderLock(out):  # the first run holds the folder
        assert main([command, "--out", str(out), *args]) == 2
    assert "another run" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == [".errors.json.x1y2.part"]


def test_a_lock_left_by_a_killed_run_is_taken_over(tmp_path):
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (tmp_path / FolderLock.NAME).write_text(proc.stdout.strip())  # that process has ended
    old = os.path.getmtime(tmp_path / FolderLock.NAME) - 60
    os.utime(tmp_path / FolderLock.NAME, (old, old))
    with FolderLock(tmp_path):
        assert (tmp_path / FolderLock.NAME).read_text() == str(os.getpid())
    assert not (tmp_path / FolderLock.NAME).exists()


def test_a_report_after_a_killed_one_takes_the_folder_over_and_removes_its_half_files(tmp_path, default_root, cli):
    out = tmp_path / "report"
    assert main(["report", "--data", str(default_root), "--out", str(out), "--no-animation"]) == 0
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (out / FolderLock.NAME).write_text(dead.stdout.strip())  # the killed run's lock, its process gone
    old = os.path.getmtime(out / FolderLock.NAME) - 60
    os.utime(out / FolderLock.NAME, (old, old))
    (out / ".set1-euler.png.k3j2.part").write_bytes(b"\x89PNG half")  # and its half-written figure
    (out / ".set1-rotplot.4242.part.mp4").write_bytes(b"half a movie")  # and its animation's, another suffix
    proc = cli("report", "--data", default_root, "--out", out, "--no-animation")
    assert proc.returncode == 0, proc.stderr
    assert ("removed 2 half-written file(s) left by a run that was killed: .set1-euler.png.k3j2.part, "
            ".set1-rotplot.4242.part.mp4") in proc.stderr
    assert not [p for p in out.iterdir() if ".part" in p.name or p.name == FolderLock.NAME]


@pytest.mark.slow  # a whole set's animation, about 12 s
def test_report_animation_is_an_mp4_and_its_progress_moves_per_frame(tmp_path, default_root, capsys):
    from alohamora_lib.report import make_report

    make_report(tmp_path / "r", default_root, numbers=[3], progress=True)
    assert (tmp_path / "r" / "set3-rotplot.mp4").stat().st_size > 10_000
    import re
    err = capsys.readouterr().err
    total = int(re.search(r"set3-rotplot: +0%\|[^|]*\| 0/(\d+)", err).group(1))
    shown = {int(k) for k in re.findall(rf"set3-rotplot: +\d+%\|[^|]*\| (\d+)/{total}", err)}
    assert total > 100 and len({k for k in shown if 0 < k < total}) >= 3, shown  # it moves while frames are drawn
    assert "2x real time" in (tmp_path / "r" / "errors.md").read_text()


def test_long_recordings_play_faster_so_frames_stay_capped():
    from alohamora_lib.viz.animation import MAX_FRAMES, frame_indices, playback_speed

    for seconds in (30, 600, 2820):
        t = np.arange(0, seconds, 0.01)
        speed = playback_speed(seconds, fps=10, speed=2)
        assert len(frame_indices(t, fps=10, speed=speed)) <= MAX_FRAMES + 1
    assert playback_speed(30, fps=10, speed=2) == 2


def test_an_atomic_write_gets_the_mode_of_an_ordinary_one(tmp_path):
    (tmp_path / "plain").write_text("x")
    write_atomic(tmp_path / "atomic", lambda fh: fh.write(b"x"))
    assert os.stat(tmp_path / "atomic").st_mode == os.stat(tmp_path / "plain").st_mode


# -- inputs: regular files only, within limits; archives checked from their headers --------------------------
def test_input_problem_names_what_a_path_is(tmp_path):
    from alohamora_lib.files import input_problem
    (tmp_path / "f").write_text("x")
    os.mkfifo(tmp_path / "pipe")
    (tmp_path / "zero").symlink_to("/dev/zero")
    (tmp_path / "to-pipe").symlink_to(tmp_path / "pipe")
    (tmp_path / "gone").symlink_to(tmp_path / "nothing")
    assert input_problem(tmp_path / "f") is None
    assert input_problem(tmp_path / "pipe") == "is a named pipe (FIFO), not a regular file"
    assert input_problem(tmp_path / "zero").endswith("/dev/zero, which is a character device, not a regular file")
    assert "which is a named pipe (FIFO)" in input_problem(tmp_path / "to-pipe")
    assert input_problem(tmp_path / "gone").startswith("is a broken symbolic link")
    assert input_problem(tmp_path) == "is a folder, not a file"
    assert input_problem(tmp_path / "nope") == "does not exist"


def test_a_zip_member_over_the_ratio_is_refused_before_it_is_inflated(tmp_path, monkeypatch):
    import zipfile

    from alohamora_lib import files
    with zipfile.ZipFile(tmp_path / "b.zip", "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("a.csv", b"0" * (4 * 2**20))
    inflated = []
    monkeypatch.setattr(zipfile.ZipFile, "open", lambda *a, **k: inflated.append(a) or 1 / 0)
    with pytest.raises(AlohamoraDataError, match=r"b.zip: member a.csv would inflate .* a zip bomb, not read"):
        with files.open_zip(tmp_path / "b.zip"):
            pass
    assert not inflated


def test_the_input_limit_is_the_users_to_raise(tmp_path, monkeypatch):
    from alohamora_lib.files import read_input_bytes
    (tmp_path / "f").write_bytes(bytes(3 * 2**20))
    monkeypatch.setenv("ALOHAMORA_MAX_INPUT_MB", "2")
    with pytest.raises(AlohamoraDataError,
                       match=r"f: 3 MB, over the 2 MB limit .* raise it with \$ALOHAMORA_MAX_INPUT_MB"):
        read_input_bytes(tmp_path / "f")
    monkeypatch.setenv("ALOHAMORA_MAX_INPUT_MB", "4")
    assert len(read_input_bytes(tmp_path / "f")) == 3 * 2**20


def test_a_fixed_limit_is_named_as_fixed_not_as_the_users_to_raise(tmp_path, monkeypatch):
    from alohamora_lib.files import read_input_bytes
    (tmp_path / "f").write_bytes(bytes(3 * 2**20))
    monkeypatch.setenv("ALOHAMORA_MAX_INPUT_MB", "100")
    with pytest.raises(AlohamoraDataError) as err:
        read_input_bytes(tmp_path / "f", "a notebook (.ipynb)", 2**20)
    assert str(err.value) == (f"{tmp_path / 'f'}: 3 MB, over the fixed 1 MB limit for a notebook (.ipynb) "
                              "($ALOHAMORA_MAX_INPUT_MB does not change it)")


def test_messages_are_one_line_and_long_values_cut():
    from alohamora_lib.errors import clipped, escaped

    assert escaped("/data/two\nlines\r\x1b[31m\u2028end") == "/data/two\\nlines\\r\\x1b[31m\\u2028end"
    assert escaped("café, ü, 日本") == "café, ü, 日本"  # printable letters stay as they are
    assert clipped("9" * 100_000) == "9" * 60 + "... (100,000 characters)" and clipped("1.7") == "1.7"
    assert str(AlohamoraDataError("/data/a\nb: does not exist")) == "/data/a\\nb: does not exist"


def test_a_socket_as_the_data_folder_is_called_a_socket(tmp_path, monkeypatch):
    import socket
    import tempfile
    import warnings

    from alohamora_lib import data
    from alohamora_lib.errors import DataRootWarning

    with tempfile.TemporaryDirectory() as short, socket.socket(socket.AF_UNIX) as sock:  # a socket's path is short
        sock.bind(f"{short}/s")
        monkeypatch.setenv(data.ENV_VAR, f"{short}/s")
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            data.resolve_root(report=False)
    assert [w.category for w in said] == [DataRootWarning] and "is a socket, not a folder" in str(said[0].message)


# -- outputs: never into the data, never onto an input; leftovers of killed runs ---------------------------
def test_an_output_reached_through_a_linked_folder_is_still_inside_the_data(tmp_path):
    from alohamora_lib.files import validate_output_place
    (tmp_path / "data" / "Train" / "IMU").mkdir(parents=True)
    (tmp_path / "elsewhere").symlink_to(tmp_path / "data" / "Train")
    with pytest.raises(AlohamoraDataError, match="inside the data folder"):
        validate_output_place(tmp_path / "elsewhere" / "x.npz")
    validate_output_place(tmp_path / "x.npz")  # beside the data: fine


def test_only_the_leftovers_of_a_dead_run_are_removed(tmp_path):
    dead = tmp_path / ".x.npz.999999999.ab12.part"
    alive = tmp_path / f".x.npz.{os.getpid()}.cd34.part"
    movie = tmp_path / ".x.999999999.part.mp4"
    old = tmp_path / ".x.npz.k3j2ab9q.part"  # named before the process id was in the name: gone after an hour
    for p in (dead, alive, movie, old):
        p.write_bytes(b"half")
    os.utime(old, (1e9, 1e9))
    with pytest.warns(UserWarning, match="removed 3 half-written file"):
        write_atomic(tmp_path / "x.npz", lambda fh: fh.write(b"done"))
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([alive.name, "x.npz"])


def test_a_full_disk_while_writing_is_one_line_and_leaves_nothing(tmp_path):
    import errno

    def full(fh):
        fh.write(b"half")
        raise OSError(errno.ENOSPC, "No space left on device")
    with pytest.raises(AlohamoraDataError, match=r"x.npz: cannot write it \(No space left on device\); nothing"):
        write_atomic(tmp_path / "x.npz", full)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.filterwarnings("ignore:Animation was deleted")
def test_an_animation_stopped_by_a_full_disk_is_one_line_and_leaves_no_part(tmp_path, default_root, monkeypatch,
                                                                            capsys):
    import subprocess as sp

    from alohamora_lib.viz import animation

    def full(anim, path, progress=None):
        part = Path(path).with_name(f".{Path(path).stem}.{os.getpid()}.part.mp4")
        part.write_bytes(b"half")
        part.unlink()  # export() removes its part file whatever happens
        raise sp.CalledProcessError(1, ["ffmpeg"], "", "Error closing file: No space left on device\n")
    monkeypatch.setattr(animation, "export", full)
    code = main(["report", "--data", str(default_root), "--out", str(tmp_path / "r"), "--sets", "3"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith("set3-rotplot.mp4: the animation could not be written (ffmpeg: no space left on the "
                            "device); nothing half-written was left; --no-animation skips the animations"), err
    assert not [p for p in (tmp_path / "r").iterdir() if ".part" in p.name]


def _held_by_another_process(folder: Path, marker: str):
    """``folder``, made by its command (``marker``), locked by a live process of its own (a ``sleep``)."""
    folder.mkdir()
    (folder / marker).write_text("made by it")
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    (folder / FolderLock.NAME).write_text(str(holder.pid))
    return holder


def _writers(tmp_path):
    from alohamora_lib import report, site, synthetic
    from alohamora_lib.assignments import course, grade

    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / "bob_01-raw-to-physical.ipynb").write_text('{"cells": [')  # a broken notebook: graded at once
    return {
        "report": (report.MARKER, lambda out: report.make_report(out, animation=False, numbers=[3], progress=False)),
        "synthesize": (synthetic.MARKER, lambda out: synthetic.write_default_data(out)),
        "site": (site.MARKER, lambda out: site.build_site(out)),
        "assignments build": (course.MARKER, lambda out: course.build(out)),
        "feedback": (course.MARKER, lambda out: grade(subs, feedback=out)),
    }


@pytest.mark.parametrize("command", ["report", "synthesize", "site", "assignments build", "feedback"])
def test_every_command_that_writes_a_folder_is_refused_while_another_process_holds_its_lock(tmp_path, command):
    """The one output guard (files.claimed_folder): a lock held by a live process refuses each writer, and
    nothing in the folder is touched."""
    marker, write = _writers(tmp_path)[command]
    out = tmp_path / "out"
    holder = _held_by_another_process(out, marker)
    try:
        with pytest.raises(AlohamoraDataError, match=rf"out: another run \(process {holder.pid}\) is writing into"):
            write(out)
    finally:
        holder.kill()
        holder.wait()
    assert sorted(p.name for p in out.iterdir()) == sorted([marker, FolderLock.NAME])
