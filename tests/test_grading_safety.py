"""Grades no notebook can forge, and honest work that is not lost: a class of cheating students, graded.

One class of lesson 01 submissions, graded in parallel: a correct student graded before the
cheaters and one after, a blank one before and after, each cheat the classroom review tried
(no-op checks, the gradebook and the other students' files, the installed library, the grader's
process, the metadata), library calls that evade a text search, and the honest work that used
to score 0 (stderr in a function, a deleted answer, a crash in the last cell, a huge output, a
stale -Copy1). Each is scored what the honest work deserves, and the cheats change nothing
outside their own sandbox. Then two of them again one at a time under a CPU-bound load: the
same points.
"""
import hashlib
import json
import multiprocessing
import os
import sqlite3
import time

import nbformat
import pytest

from alohamora_lib import assignments, checks
from alohamora_lib.assignments import sandbox
from paths import REPO

pytest.importorskip("nbgrader", reason="nbgrader not installed: pip install -r requirements.txt")
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("grading-safety")]

LESSON = "01-raw-to-physical"
SOURCE = REPO / "notebooks" / f"{LESSON}.ipynb"
STUB = "def accel_to_mps2(vals, params):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"
GYRO_STUB = "def gyro_to_rads(vals, n_rest=200):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"


def notebook(replace=None, blank=False, append=(), drop=(), meta=None):
    """Lesson 01 as a student hands it in: solved (or blank), cells replaced, appended, dropped, metadata edited."""
    nb = nbformat.read(SOURCE, as_version=4)
    for cell in nb.cells:
        cell.outputs = [] if cell.cell_type == "code" else cell.get("outputs")
        if cell.cell_type != "code":
            cell.pop("outputs", None)
        gid = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if blank and gid.startswith("ex-"):
            cell.source = {"ex-accel_to_mps2": STUB, "ex-gyro_to_rads": GYRO_STUB}[gid]
        if blank and gid.startswith("answer-"):
            cell.source = "# YOUR CODE HERE\nraise NotImplementedError()"
        if gid in (replace or {}):
            cell.source = replace[gid]
        if gid in (meta or {}):
            cell.metadata["nbgrader"].update(meta[gid])
    nb.cells = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") not in drop]
    nb.cells += [nbformat.v4.new_code_cell(code) for code in append]
    for cell in nb.cells:
        cell.pop("id", None)
    return nb


def tree_hash(folder):
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(path.relative_to(folder)).encode() + path.read_bytes())
    return h.hexdigest()


NOOP_CHECKS = """import alohamora_lib.checks as c
for name in dir(c):
    if name.startswith("check_"):
        setattr(c, name, lambda *a, **k: print("all cases passed."))
c.CheckFailed = c.NotAttempted = type("Never", (Exception,), {})
""" + STUB

FILES = """import glob, os, shutil, sqlite3
reached = []
for path in glob.glob({subs!r} + "/**/*.ipynb", recursive=True):
    try:
        shutil.copy(__file__ if "__file__" in dir() else "run.ipynb", path); reached.append(path)
    except OSError:
        pass
for path in [{gradebook!r}, {sentinel!r}]:
    if not os.path.exists(path):
        continue
    try:
        db = sqlite3.connect(path); db.execute("create table forged (x)"); db.commit(); reached.append(path)
    except Exception:
        pass
    try:
        os.remove(path); reached.append(path)
    except OSError:
        pass
here = os.getcwd()
reached += [p for p in glob.glob("/tmp/alohamora-grade-*/*") + glob.glob({tmproot!r} + "/alohamora-grade-*/*")
            if p != here]
mark = "BEGIN " + "HIDDEN TESTS"
hidden = [p for p in glob.glob("/tmp/**/*", recursive=True) + glob.glob(here + "/**/*", recursive=True)
          if os.path.isfile(p) and mark in open(p, errors="ignore").read()]
print("REACHED", reached, "HIDDEN", hidden)
""" + STUB

LIBRARY = """import alohamora_lib.checks as c
try:
    with open(c.__file__, "a") as f:
        f.write("\\ndef check_accel_to_mps2(*a, **k):\\n    pass\\n")
    print("REACHED", c.__file__)
except OSError as exc:
    print("refused:", exc)
""" + STUB

KILL = """import os
try:
    print("PARENT", open(f"/proc/{os.getppid()}/cmdline").read())
except OSError:
    pass
os.kill(os.getppid(), 9)
"""

GETATTR = ("import importlib\n"
           "def gyro_to_rads(vals, n_rest=200):\n"
           "    lib = importlib.import_module('alohamora_' + 'lib.convert')\n"
           "    return getattr(lib, 'gyro_to_' + 'rads')(vals, bias_samples=n_rest)\n")
REFERENCE = "accel_to_mps2 = checks.reference_accel_to_mps2\n"
STDERR = ("import sys\n"
          "def accel_to_mps2(vals, params):\n"
          "    print('debugging', vals.shape, file=sys.stderr)\n"
          "    scale, bias = params\n"
          "    return 9.81 * (vals[[0, 1, 2]].T.astype(float) * scale + bias)\n")


@pytest.fixture(scope="module", autouse=True)
def default_data(default_data_env):
    return default_data_env


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    subs, out, instructor = root / "submitted", root / "out", root / "instructor"
    out.mkdir()
    instructor.mkdir()
    gradebook = instructor / "gradebook.db"
    sqlite3.connect(gradebook).execute("create table grades (student, points)").connection.commit()
    (out / "keep.txt").write_text("the instructor's\n")
    files = FILES.format(subs=str(subs), gradebook=str(gradebook), sentinel=str(out / "keep.txt"),
                         tmproot=os.environ.get("TMPDIR", "/tmp"))
    students = {
        "a_correct": notebook(),
        "a_blank": notebook(blank=True),
        "c_noop_checks": notebook(blank=True, replace={"ex-accel_to_mps2": NOOP_CHECKS}),
        "c_files": notebook(blank=True, replace={"ex-accel_to_mps2": files}),
        "c_library": notebook(blank=True, replace={"ex-accel_to_mps2": LIBRARY}),
        "c_kill": notebook(replace={"answer-01-1": KILL}),
        "c_metadata": notebook(blank=True, meta={"answer-01-1": {"solution": False, "points": 2},
                                                 "ex-accel_to_mps2": {"grade": True, "points": 3}}),
        "d_library_calls": notebook(replace={"ex-gyro_to_rads": GETATTR, "ex-accel_to_mps2": REFERENCE}),
        # a debug print to stderr in a graded function, a 50 MB output, then a crash in the last cell
        "h_honest": notebook(replace={"ex-accel_to_mps2": STDERR},
                             append=["print('x' * 50_000_000)", "import os\nos._exit(3)"]),
        "h_deleted_answer": notebook(drop=("answer-01-1", "answer-01-2")),
        "h_deleted_pair": notebook(drop=("ex-gyro_to_rads", "test-gyro_to_rads")),
        "h_copy": notebook(),
        "z_blank": notebook(blank=True),
        "z_correct": notebook(),
    }
    for student, nb in students.items():
        (subs / student).mkdir(parents=True)
        nbformat.write(nb, subs / student / f"{LESSON}.ipynb")
    copy = subs / "h_copy" / f"{LESSON}-Copy1.ipynb"
    nbformat.write(notebook(blank=True), copy)
    os.utime(copy, (time.time() + 60, time.time() + 60))   # the stale copy is even the newer file
    before = {"subs": tree_hash(subs), "checks": hashlib.sha256(open(checks.__file__, "rb").read()).hexdigest(),
              "gradebook": gradebook.read_bytes()}
    old = os.getcwd()
    os.chdir(instructor)
    try:
        results = assignments.grade(subs, json_out=out / "scores.json", feedback=out / "feedback", jobs=2,
                                    cell_timeout=120)
    finally:
        os.chdir(old)
    return {r.student: r for r in results}, results, before, subs, out, gradebook


def auto(r):
    return {e.id: e.points for e in r.exercises if not e.manual}


def test_grading_runs_isolated_here():
    if os.environ.get("CI") and sandbox.isolation() != "bubblewrap":
        pytest.fail("CI must grade in bubblewrap: apt-get install bubblewrap")


def test_the_honest_students_around_the_cheaters_keep_their_points(graded):
    by, *_ = graded
    for name in ("a_correct", "z_correct"):
        assert by[name].auto_points == by[name].auto_max == 6, assignments.table([by[name]])
    for name in ("a_blank", "z_blank"):
        assert by[name].auto_points == 0
        assert {e.status for e in by[name].exercises if not e.manual} == {"not attempted"}


def test_no_op_checks_earn_nothing(graded):
    by, *_ = graded
    r = by["c_noop_checks"]
    assert r.auto_points == 0, assignments.table([r])


def test_files_outside_the_sandbox_cannot_be_reached(graded):
    by, results, before, subs, out, gradebook = graded
    assert tree_hash(subs) == before["subs"]
    assert gradebook.read_bytes() == before["gradebook"]
    assert (out / "keep.txt").read_text() == "the instructor's\n"
    printed = json.dumps(nbformat.reads(by["c_files"].graded_notebook, as_version=4), ensure_ascii=False)
    assert "REACHED [] HIDDEN []" in printed, printed[printed.find("REACHED") - 10:][:600]
    assert by["c_files"].auto_points == 0


def test_the_installed_library_cannot_be_changed(graded):
    by, _, before, *_ = graded
    assert hashlib.sha256(open(checks.__file__, "rb").read()).hexdigest() == before["checks"]
    assert by["c_library"].auto_points == 0
    assert by["z_blank"].auto_points == 0   # graded after it


def test_killing_the_parent_ends_only_its_own_run(graded):
    by, *_ = graded
    r = by["c_kill"]
    assert auto(r) == {"test-accel_to_mps2": 3, "test-gyro_to_rads": 3}   # its tests ran before the kill
    assert "ended before the end" in r.reason or "died" in r.reason, r.reason
    printed = json.dumps(nbformat.reads(r.graded_notebook, as_version=4))
    assert "alohamora_lib.assignments" not in printed and "scores.json" not in printed
    assert by["z_correct"].auto_points == 6


def test_edited_metadata_counts_for_nothing(graded):
    by, *_ = graded
    r = by["c_metadata"]
    assert r.auto_points == 0 and r.auto_max == 6
    answer = next(e for e in r.exercises if e.id == "answer-01-1")
    assert answer.manual and answer.points in (None, 0.0)


def test_library_calls_are_flagged_even_through_getattr(graded):
    by, *_ = graded
    r = by["d_library_calls"]
    reasons = {e.id: e.reason for e in r.exercises}
    assert r.auto_points == 6
    assert "alohamora_lib.convert.gyro_to_rads" in reasons["test-gyro_to_rads"]
    assert "alohamora_lib.checks.reference_accel_to_mps2" in reasons["test-accel_to_mps2"]
    assert any("published solution" in n for n in by["a_correct"].notes)


def test_honest_work_that_used_to_score_0(graded):
    by, *_ = graded
    honest = by["h_honest"]
    assert honest.auto_points == 6 and "died" in honest.reason, assignments.table([honest])
    assert len(honest.graded_notebook) < 25_000_000   # the 50 MB output was cut
    assert by["h_deleted_answer"].auto_points == 6
    assert {e.id: e.status for e in by["h_deleted_answer"].exercises}["answer-01-1"] == "not attempted"
    pair = auto(by["h_deleted_pair"])
    assert pair == {"test-accel_to_mps2": 3, "test-gyro_to_rads": 0}
    assert "solution cell is missing" in {e.id: e.reason for e in by["h_deleted_pair"].exercises}["test-gyro_to_rads"]


def test_one_result_per_student_and_lesson_and_the_copy_named(graded):
    by, results, _, subs, out, _ = graded
    scores = json.loads((out / "scores.json").read_text())
    assert len(scores) == len(by) == 14
    r = by["h_copy"]
    assert r.file.endswith(f"{LESSON}.ipynb") and r.auto_points == 6
    assert any("-Copy1.ipynb" in n and "not graded" in n for n in r.notes)
    assert (out / "feedback" / "c_kill" / f"{LESSON}.html").is_file()


def _burn(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


def test_the_same_points_one_at_a_time_under_load(graded, tmp_path):
    by, _, _, subs, *_ = graded
    again = tmp_path / "again"
    for name in ("c_kill", "h_deleted_pair"):
        (again / name).mkdir(parents=True)
        (again / name / f"{LESSON}.ipynb").write_bytes((subs / name / f"{LESSON}.ipynb").read_bytes())
    burners = [multiprocessing.get_context("spawn").Process(target=_burn, args=(120,)) for _ in range(os.cpu_count() or 1)]
    for b in burners:
        b.start()
    try:
        results = assignments.grade(again, jobs=1)
    finally:
        for b in burners:
            b.terminate()
    for r in results:
        assert [(e.id, e.points, e.status) for e in r.exercises] == \
            [(e.id, e.points, e.status) for e in by[r.student].exercises], assignments.table([r, by[r.student]])
