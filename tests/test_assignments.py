"""Classroom assignments end to end, with nbgrader: build the release, grade source, untouched and
mistaken submissions, feedback with hints, the release under nbval, nbgrader validate on the sources,
broken submissions that get a score and a reason, a rebuild that keeps the gradebook and the config,
grading against an edited course folder, hand grades and merged scores. Runs on the default data."""
import dataclasses
import html
import json
import os
import re
import shutil
import subprocess
import sys

import nbformat
import pytest

from alohamora_lib import assignments
from alohamora_lib.checks import HINTS
from paths import DEFAULT_DATA, REPO

pytest.importorskip("nbgrader", reason="nbgrader not installed: pip install -r requirements.txt")
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("assignments")]  # one course, built and graded once

LESSONS = assignments.LESSONS
HANDOUT_ACCEL = ("def accel_to_mps2(vals, params):\n    scale, bias = params\n"
                 "    return (vals[[0, 1, 2]].T + bias) / scale\n")
DEGREES_GYRO = ("def gyro_to_rads(vals, n_rest=200):\n    raw = vals[[4, 5, 3]].T.astype(float)\n"
                "    return 3300 / 1023 * 0.3 * (raw - raw[:n_rest].mean(axis=0))   # deg/s\n")


@pytest.fixture(scope="module", autouse=True)
def default_data(default_data_env):
    return default_data_env


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    out = tmp_path_factory.mktemp("course")
    assignments.build(out)
    return out


def release(course, lesson):
    return nbformat.read(course / "release" / lesson / f"{lesson}.ipynb", as_version=4)


def solved(course, lesson, replace=None):
    """The release with every solution cell filled in from the source, except ``replace`` {grade_id: code}."""
    source = {c.metadata["nbgrader"]["grade_id"]: c for c in nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb",
                                                                               as_version=4).cells
              if "nbgrader" in c.metadata}
    nb = release(course, lesson)
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("solution") and not meta.get("grade"):
            cell.source = (replace or {}).get(meta["grade_id"], source[meta["grade_id"]].source)
    return nb


@pytest.fixture(scope="module")
def graded(course, tmp_path_factory):
    subs = tmp_path_factory.mktemp("submissions")
    for lesson in LESSONS:
        for student, nb in [("teacher", nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4)),
                            ("blank", release(course, lesson))]:
            (subs / student).mkdir(exist_ok=True)
            nbformat.write(nb, subs / student / f"{lesson}.ipynb")
    lesson = "01-raw-to-physical"
    for student, fix in [("handout", {"ex-accel_to_mps2": HANDOUT_ACCEL}),
                         ("degrees", {"ex-gyro_to_rads": DEGREES_GYRO})]:
        (subs / student).mkdir()
        nbformat.write(solved(course, lesson, fix), subs / student / f"{lesson}.ipynb")
    out = tmp_path_factory.mktemp("graded")
    (out / "hand.csv").write_text("student,lesson,grade_id,points,comment\n"
                                  "teacher,01,answer-01-1,1.5,rest length right; why 200 is safe missing\n"
                                  "teacher,01-raw-to-physical,answer-01-2,,not yet\n"
                                  "teahcer,01,answer-01-3,2,\n")  # a typo: no such student
    results = assignments.grade(subs, json_out=out / "scores.json", feedback=out / "feedback",
                                hand_grades=out / "hand.csv")
    shutil.copy(out / "scores.json", out / "scores-first.json")
    out.joinpath("messages.txt").write_text("\n".join(results.messages))
    return {(r.student, r.lesson): r for r in results}, out


@pytest.fixture(scope="module")
def regraded(course, graded, tmp_path_factory):
    """An instructor's copy of the course: a student added, course_id edited, rebuilt, a test's points raised
    from 3 to 4 in its source/; then the teacher's lesson 01 resubmitted with a last answer that loops, graded
    against that course into the same scores.json."""
    from nbgrader.api import Gradebook

    mine = tmp_path_factory.mktemp("mine") / "course"
    shutil.copytree(course, mine)
    with Gradebook(f"sqlite:///{mine / 'gradebook.db'}") as gb:
        gb.add_student("alice")
    config = mine / "nbgrader_config.py"
    config.write_text(config.read_text().replace('course_id = "alohamora"', 'course_id = "aero-2025"'))
    messages = []
    assignments.build(mine, messages=messages)
    lesson = "01-raw-to-physical"
    src = mine / "source" / lesson / f"{lesson}.ipynb"
    nb = nbformat.read(src, as_version=4)
    next(c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "test-accel_to_mps2"
         ).metadata["nbgrader"]["points"] = 4
    nbformat.write(nb, src)
    again = nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4)
    last = [c for c in again.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "answer-01-3"][0]
    last.source = "while True:\n    pass"   # the last answer loops (a cell of the student's own would not run)
    resub = tmp_path_factory.mktemp("resubmitted") / "teacher" / f"{lesson}.ipynb"
    resub.parent.mkdir()
    nbformat.write(again, resub)
    _, out = graded
    results = assignments.grade(resub, json_out=out / "scores.json", course=mine, cell_timeout=5)
    return mine, messages, results, out


def test_the_release_is_stubbed_without_hidden_tests_or_outputs(course):
    for lesson in LESSONS:
        nb = release(course, lesson)
        text = "\n".join(c.source for c in nb.cells)
        assert "BEGIN SOLUTION" not in text and "HIDDEN TESTS" not in text and "thorough=True" not in text
        stubs = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("solution")]
        assert len(stubs) >= 2 and all("raise NotImplementedError()" in c.source for c in stubs)
        graded_cells = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade")
                        and not c.metadata["nbgrader"]["solution"]]
        assert len(graded_cells) >= 2 and all(c.metadata["nbgrader"]["points"] > 0 for c in graded_cells)
        assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
        assert (course / "release" / lesson / "README.md").is_file()
    assert (course / "gradebook.db").is_file() and (course / "nbgrader_config.py").is_file()
    assert (course / "nbgrader_config.py").read_text().count("c.Execute.timeout") == 1
    readme = (course / "release" / "README.md").read_text()
    assert "as a comment or a string" in readme and "replacing the `raise" in readme


def test_every_link_between_the_lessons_opens_in_the_release(course):
    """Each assignment is a folder of its own: a link to another lesson must lead there (and its anchor exist)."""
    links = 0
    for path in sorted((course / "release").glob("*/*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            if cell.cell_type != "markdown":
                continue
            for target, anchor in re.findall(r"\]\(([^)#:]+\.ipynb)(#[^)]*)?\)", cell.source):
                links += 1
                linked = (path.parent / target).resolve()
                assert linked.is_file(), f"{path.name}: the link {target} opens nothing in the release"
                if anchor:
                    cells = nbformat.read(linked, as_version=4).cells
                    headings = [line.lstrip("#").strip().replace(" ", "-") for c in cells
                                if c.cell_type == "markdown" for line in c.source.splitlines() if line.startswith("#")]
                    assert anchor[1:] in headings, f"{path.name}: {target}{anchor}: no such heading"
    assert links > 30
    assert {p.name for p in (course / "release" / "lessons").glob("*.ipynb")} == {
        f"{n}.ipynb" for n in assignments.course.UNGRADED}


def test_a_rebuild_keeps_the_gradebook_and_the_instructors_config(regraded):
    from nbgrader.api import Gradebook

    mine, messages, _, _ = regraded
    with Gradebook(f"sqlite:///{mine / 'gradebook.db'}") as gb:
        assert [s.id for s in gb.students] == ["alice"]
    assert 'course_id = "aero-2025"' in (mine / "nbgrader_config.py").read_text()
    assert any("kept" in m and "nbgrader_config.py" in m for m in messages)
    assert any("kept" in m and "gradebook.db (1 students" in m for m in messages), messages
    assert "raise NotImplementedError()" in (mine / "release" / "01-raw-to-physical" / "01-raw-to-physical.ipynb"
                                             ).read_text()


def test_grading_against_a_course_folder_honours_its_points_and_merges_the_scores(regraded):
    _, _, results, out = regraded
    (r,) = results
    assert (r.student, r.lesson) == ("teacher", "01-raw-to-physical")
    accel = next(e for e in r.exercises if e.id == "test-accel_to_mps2")
    assert accel.max_points == 4 and accel.points == 4 and r.auto_points == r.auto_max == 7, assignments.table([r])
    assert any("stopped by the time limit (5 s per cell)" in n for n in r.notes), r.notes   # full marks, yet a note
    assert "note: cell" in assignments.table([r])
    first = json.loads((out / "scores-first.json").read_text())
    merged = json.loads((out / "scores.json").read_text())
    assert len(merged) == len(first) == 2 * len(LESSONS) + 2
    assert [(s["student"], s["lesson"]) for s in merged] == [(s["student"], s["lesson"]) for s in first]
    entry = next(s for s in merged if (s["student"], s["lesson"]) == ("teacher", "01-raw-to-physical"))
    assert entry["auto_max"] == 7 and entry["notes"]
    kept = 2 * len(LESSONS) + 1  # every submission of the first grading but the one graded again
    merged = f"1 replaced, 0 added, {kept} kept"
    assert any("merged into" in m and merged in m for m in results.messages), results.messages


def test_build_never_overwrites_a_folder_it_did_not_create(tmp_path):
    (tmp_path / "mine.txt").write_text("keep me")
    proc = subprocess.run([sys.executable, "-m", "alohamora_lib", "assignments", "build", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "not made by 'assignments'" in proc.stderr and "Traceback" not in proc.stderr
    assert (tmp_path / "mine.txt").read_text() == "keep me" and not (tmp_path / "source").exists()


def test_the_source_notebooks_grade_100_percent(graded):
    results, _ = graded
    for lesson in LESSONS:
        r = results[("teacher", lesson)]
        assert r.auto_max >= 4 and r.auto_points == r.auto_max, assignments.table([r])
        assert all(e.status == "passed" and "calls the library" not in e.reason for e in r.exercises if not e.manual)


def test_the_untouched_release_grades_0_not_attempted(graded):
    results, _ = graded
    for lesson in LESSONS:
        r = results[("blank", lesson)]
        assert r.auto_points == 0 and r.auto_max > 0
        assert all(e.status == "not attempted" for e in r.exercises), assignments.table([r])
        assert r.manual_pending == 0 and r.manual_points == 0   # unchanged answer cells: graded 0, nothing pending


@pytest.mark.parametrize("student, exercise, hint", [("handout", "test-accel_to_mps2", "handout"),
                                                      ("degrees", "test-gyro_to_rads", "degrees")])
def test_a_typical_mistake_loses_exactly_its_points_and_feedback_gives_the_hint(graded, student, exercise, hint):
    results, out = graded
    r = results[(student, "01-raw-to-physical")]
    lost = {e.id: e.max_points - e.points for e in r.exercises if not e.manual}
    assert lost[exercise] > 0 and all(v == 0 for k, v in lost.items() if k != exercise), assignments.table([r])
    assert r.auto_points == r.auto_max - lost[exercise]
    bad = next(e for e in r.exercises if e.id == exercise)
    assert bad.status == "failed" and HINTS[hint] in bad.reason
    page = html.unescape(re.sub(r"<[^>]+>", "", (out / "feedback" / student / "01-raw-to-physical.html").read_text()))
    assert HINTS[hint] in page


def test_the_json_scores_and_the_fallback_line_in_the_feedback(graded):
    _, out = graded
    scores = json.loads((out / "scores-first.json").read_text())
    assert len(scores) == 2 * len(LESSONS) + 2
    one = next(s for s in scores if s["student"] == "teacher" and s["lesson"] == "02-aligning-vicon")
    assert {"student", "lesson", "file", "auto_points", "auto_max", "manual_points", "manual_max", "manual_pending",
            "exercises", "feedback", "data"} <= set(one)
    assert {e["id"] for e in one["exercises"]} >= {"test-overlap_mask", "test-slerp"}
    assert one["data"] == f"data: {DEFAULT_DATA} (from $ALOHAMORA_DATA)"
    # hand-graded answers not graded yet: null, pending, not 0
    assert one["manual_points"] is None and one["manual_pending"] == one["manual_max"] == 6
    assert all(e["points"] is None and e["status"] == "to grade by hand" for e in one["exercises"] if e["manual"])
    page = (out / "feedback" / "blank" / "01-raw-to-physical.html").read_text()
    assert "accel_to_mps2 is not written yet: the rest of the lesson uses the library" in html.unescape(page)
    assert "00-start-here.ipynb" not in page  # no navigation between lessons: the page is alone


def test_hand_grades_from_a_csv_and_the_feedback_says_what_is_pending(graded):
    results, out = graded
    r = results[("teacher", "01-raw-to-physical")]
    hand = {e.id: e for e in r.exercises if e.manual}
    assert hand["answer-01-1"].points == 1.5 and hand["answer-01-1"].status == "graded by hand"
    assert hand["answer-01-1"].reason == "rest length right; why 200 is safe missing"   # the grader's comment
    assert hand["answer-01-2"].points is None and hand["answer-01-3"].points is None     # an empty cell: not yet
    assert r.manual_points == 1.5 and r.manual_pending == 4 and r.manual_max == 6
    assert (r.points, r.max_points) == (r.auto_points + 1.5, r.auto_max + 6)
    line = assignments.table([r]).splitlines()[0]
    assert (f"by hand 1.5 / 6 so far, 4 points of them pending (not graded yet, not lost); total {r.points:g} / 12"
            in line)
    page = html.unescape(re.sub(r"<[^>]+>", "", (out / "feedback" / "teacher" / "01-raw-to-physical.html").read_text()))
    assert "4 points graded by hand pending" in page and "pending, not lost" in page
    assert "Score: pending / 2.0 (graded by hand)" in page and "Score: 1.5 / 2.0" in page
    assert "why 200 is safe missing" in page
    assert "hand grades for teahcer 01-raw-to-physical match no submission graded here (a typo" in \
        (out / "messages.txt").read_text()


def test_new_hand_grades_run_no_notebook_again(course, graded, tmp_path, monkeypatch):
    """Grading again into the same scores file with a new CSV reuses the kept result: no sandbox starts, and the
    hand grades, the totals and the feedback page are the new ones; as the README's commands do, the first
    grading had no course folder and this one has (its source/ differs from the lessons in their links only)."""
    results, out = graded
    first = results[("teacher", "01-raw-to-physical")]
    assert assignments.grading.cache.clean(dataclasses.asdict(first))  # a run that ended cleanly is kept
    subs = tmp_path / "moved"  # the same file, elsewhere: the text counts, not where it is
    (subs / "teacher").mkdir(parents=True)
    shutil.copy(first.file, subs / "teacher")
    shutil.copy(out / "scores.json", tmp_path / "scores.json")
    shutil.copytree(out / "scores.json.graded", tmp_path / "scores.json.graded")

    def no_run(*args, **kwargs):
        raise AssertionError("a notebook was run again")
    monkeypatch.setattr(assignments.grading.autograde, "run", no_run)
    (tmp_path / "hand.csv").write_text("student,lesson,grade_id,points,comment\n"
                                       "teacher,01,answer-01-1,2,now complete\nteacher,01,answer-01-2,0.5,\n")
    again = assignments.grade(subs, json_out=tmp_path / "scores.json", feedback=tmp_path / "feedback",
                              hand_grades=tmp_path / "hand.csv", course=course, jobs=1)
    assert f"{len(again)} of {len(again)} notebooks were not run again" in "\n".join(again.messages)
    r = next(r for r in again if (r.student, r.lesson) == ("teacher", "01-raw-to-physical"))
    assert r.file == str(subs / "teacher" / "01-raw-to-physical.ipynb")
    assert (r.manual_points, r.manual_pending, r.auto_points) == (2.5, 2, first.auto_points)
    assert [e.status for e in r.exercises if not e.manual] == [e.status for e in first.exercises if not e.manual]
    page = html.unescape(re.sub(r"<[^>]+>", "",
                                (tmp_path / "feedback" / "teacher" / "01-raw-to-physical.html").read_text()))
    assert "now complete" in page and "Score: 0.5 / 2.0" in page
    saved = {(s["student"], s["lesson"]): s for s in json.loads((tmp_path / "scores.json").read_text())}
    assert saved[("teacher", "01-raw-to-physical")]["manual_points"] == 2.5


def test_bad_hand_grades_and_a_foreign_scores_file_are_refused_in_one_line(tmp_path):
    (tmp_path / "h.csv").write_text("student,lesson,grade_id,points\nalice,01,answer-01-1,3\n")
    with pytest.raises(assignments.AlohamoraDataError, match=r"h.csv, line 2: 3 points for answer-01-1 is outside 0-2"):
        assignments.read_hand_grades(tmp_path / "h.csv")
    (tmp_path / "h.csv").write_text("student,lesson,grade_id,points\nalice,01,test-accel_to_mps2,3\n")
    with pytest.raises(assignments.AlohamoraDataError, match="is not a hand-graded answer of '01-raw-to-physical'"):
        assignments.read_hand_grades(tmp_path / "h.csv")
    (tmp_path / "other.json").write_text('{"grades": []}')
    with pytest.raises(assignments.AlohamoraDataError, match="other.json: exists and is not a scores file"):
        assignments.write_scores(tmp_path / "other.json", [])


def test_lms_file_names_give_the_student_and_the_lesson(tmp_path):
    for name in ("alice_01-raw-to-physical", "alice-02-aligning-vicon", "bob_smith_03-gyro-integration", "notes",
                 "lee_48213_991234_04-accelerometer-tilt", "gina_05-complementary-filter-1"):  # Canvas's ids, -1
        (tmp_path / f"{name}.ipynb").write_text("{}")
    pairs = {p.name: student for student, p in assignments.find_submissions(tmp_path)}
    assert pairs == {"alice_01-raw-to-physical.ipynb": "alice", "alice-02-aligning-vicon.ipynb": "alice",
                     "bob_smith_03-gyro-integration.ipynb": "bob_smith", "notes.ipynb": "notes",
                     "lee_48213_991234_04-accelerometer-tilt.ipynb": "lee",
                     "gina_05-complementary-filter-1.ipynb": "gina"}
    assert assignments.find_submissions(tmp_path / "alice_01-raw-to-physical.ipynb")[0][0] == "alice"
    assert assignments.lesson_in_name("alice_01-raw-to-physical") == "01-raw-to-physical"


def test_a_solution_calling_the_library_is_flagged():
    assert assignments.library_call("def slerp(R, t, tk):\n    return align.slerp(R, t, tk)",
                                    ["slerp"]) == "align.slerp"
    assert assignments.library_call("f = REFERENCES['slerp']", ["slerp"]) == "checks.REFERENCES"
    assert "imports slerp" in assignments.library_call("from alohamora_lib.align import slerp", ["slerp"])
    assert assignments.library_call("def slerp(R, t, tk):\n    # not align.slerp(R)\n    return R", ["slerp"]) is None


def test_the_release_runs_under_nbval_with_the_stubs_raising(course, tmp_path):
    for lesson in LESSONS:
        shutil.copy(course / "release" / lesson / f"{lesson}.ipynb", tmp_path)
    env = dict(os.environ, ALOHAMORA_DATA=str(DEFAULT_DATA), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "pytest", "--nbval-lax", "-q", "-p", "no:cacheprovider", "-o",
                           "addopts=",
                           "--rootdir", str(tmp_path), *sorted(map(str, tmp_path.glob("*.ipynb")))],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-2000:]


def test_nbgrader_validate_passes_on_the_source_notebooks(tmp_path):
    paths = [str(REPO / "notebooks" / f"{lesson}.ipynb") for lesson in LESSONS]
    proc = subprocess.run([sys.executable, "-m", "nbgrader", "validate", *paths], capture_output=True, text=True,
                          cwd=tmp_path, env=dict(os.environ, ALOHAMORA_DATA=str(DEFAULT_DATA), MPLBACKEND="Agg"))
    assert proc.stdout.count("Success! Your notebook passes all the tests.") == len(LESSONS), proc.stdout[-4000:]
    assert "VALIDATION FAILED" not in proc.stdout


def test_broken_submissions_get_a_score_and_a_reason_never_a_traceback(course, tmp_path):
    lesson = "01-raw-to-physical"
    subs = tmp_path / "subs"
    for student, code in [("looping", "while True:\n    pass"), ("crashing", "import os\nos._exit(1)"),
                          ("calls_loop", "def accel_to_mps2(vals, params):\n    while True:\n        pass")]:
        (subs / student).mkdir(parents=True)
        nbformat.write(solved(course, lesson, {"ex-accel_to_mps2": code}), subs / student / f"{lesson}.ipynb")
    deleted = solved(course, lesson)
    deleted.cells = [c for c in deleted.cells if c.metadata.get("nbgrader", {}).get("grade_id") not in
                     ("test-accel_to_mps2", "ex-gyro_to_rads")]
    (subs / "deleting").mkdir()
    nbformat.write(deleted, subs / "deleting" / f"{lesson}.ipynb")
    (subs / "garbled").mkdir()
    (subs / "garbled" / f"{lesson}.ipynb").write_text('{"cells": [')
    (subs / "stranger").mkdir()
    nbformat.write(nbformat.v4.new_notebook(), subs / "stranger" / "notes.ipynb")
    proc = subprocess.run([sys.executable, "-m", "alohamora_lib", "assignments", "grade", str(subs),
                           "--json", str(tmp_path / "s.json"), "--cell-timeout", "5"],
                          capture_output=True, text=True, env=dict(os.environ, ALOHAMORA_DATA=str(DEFAULT_DATA)))
    assert proc.returncode == 0 and "Traceback" not in proc.stdout + proc.stderr, proc.stdout + proc.stderr
    scores = {s["student"]: s for s in json.loads((tmp_path / "s.json").read_text())}
    assert all(s["auto_points"] == 0 for name, s in scores.items() if name not in ("looping", "deleting", "calls_loop"))
    looping = {e["id"]: e for e in scores["looping"]["exercises"]}
    assert looping["test-accel_to_mps2"]["points"] == 0 and "time limit" in looping["test-accel_to_mps2"]["reason"]
    assert looping["test-gyro_to_rads"]["status"] == "passed"     # the rest of the notebook was still graded
    calls = {e["id"]: e for e in scores["calls_loop"]["exercises"]}   # a function that loops only when called
    assert calls["test-accel_to_mps2"]["points"] == 0 and "per call" in calls["test-accel_to_mps2"]["reason"]
    assert calls["test-gyro_to_rads"]["status"] == "passed"
    assert "kernel died" in scores["crashing"]["reason"]
    deleting = {e["id"]: e for e in scores["deleting"]["exercises"]}
    assert deleting["test-accel_to_mps2"]["status"] == "passed"    # nbgrader put the deleted test cell back
    assert deleting["test-gyro_to_rads"]["points"] == 0 and "solution cell is missing" in \
        deleting["test-gyro_to_rads"]["reason"]
    assert "not a readable notebook" in scores["garbled"]["reason"]
    assert scores["garbled"]["lesson"] == lesson and scores["garbled"]["auto_max"] == 6   # 0 / 6, by its file name
    assert "not one of the graded lessons" in scores["stranger"]["reason"]
    assert "reason:" in proc.stdout
    assert proc.stdout.startswith(f"data: {DEFAULT_DATA} (from $ALOHAMORA_DATA)\n"), proc.stdout[:300]


def test_a_filters_steps_cross_the_wire_as_columns_with_the_same_values():
    import numpy as np
    from scipy.spatial.transform import Rotation

    from alohamora_lib.assignments import wire

    turns = Rotation.random(40, random_state=3)
    steps = [(turns[k], np.full(3, float(k)), 0.5 + k / 100) for k in range(40)]
    text = wire.encode(steps)
    assert '"__rows__"' in text and len(text) < len(wire.encode(steps[:15])) * 40 / 15
    back = wire.decode(text)
    assert [type(x) for x in back[0]] == [Rotation, np.ndarray, float]
    for (r, a, alpha), one in zip(back, steps, strict=True):  # the same values as each step sent alone
        r0, a0, alpha0 = wire.decode(wire.encode(one))
        assert np.array_equal(r.as_quat(), r0.as_quat()) and np.array_equal(a, a0) and alpha == alpha0
    assert wire.decode(wire.encode([(1, "x")] * 20)) == [(1, "x")] * 20  # not alike enough: as before
    for bad in ('{"__rows__": [[1]], "n": 1}', '{"__rows__": [{"rot": {"__nd__": "<f8", "shape": [1, 3], '
                '"b64": "' + "A" * 32 + '"}}], "n": 1}'):
        with pytest.raises(wire.WireError):
            wire.decode(bad)


def test_a_widget_cells_output_lands_in_the_cell_and_the_worker_never_answers_its_comms(tmp_path):
    """The worker plays no Output widget: nbclient's mimic answers the kernel on the shell socket while
    the client waits there for the cell's reply, which was then sometimes not seen until the time limit
    (lesson 05's ``interact`` cell, about 1 notebook in 8 in one grading run)."""
    import nbformat

    from alohamora_lib.assignments import autograde

    code = ("import ipywidgets as widgets\n"
            "widgets.interact(lambda a: print('toy', a), a=widgets.IntSlider(3))\n"
            "print('after')")
    from alohamora_lib.assignments.assemble import Assembly

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(code)])
    graded = autograde.run(Assembly(notebook=nb, tests={}), {}, {}, tmp_path / "w", cell_timeout=60,
                           notebook_timeout=120, memory=None, data=None)
    text = "".join(o.get("text", "") for o in graded.notebook.cells[0].outputs if o.get("output_type") == "stream")
    assert "toy 3" in text and "after" in text, graded.notebook.cells[0]
    assert graded.reason == ""


def test_only_a_published_solution_of_some_length_is_flagged_when_copied():
    from alohamora_lib.assignments.defences import matches_published
    from alohamora_lib.assignments.grading import _solutions

    def solution(lesson, gid):
        return _solutions(nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4))[gid]

    accel = solution("01-raw-to-physical", "ex-accel_to_mps2")  # three statements: a copy says something
    assert matches_published(accel.replace("# (N, 3) counts", "") + "\n# mine\n", accel)
    assert not matches_published(accel.replace("GRAVITY * ", "9.81 * "), accel)
    alpha_tau = solution("05-complementary-filter", "ex-alpha_tau")  # return tau / (tau + dt): any correct one
    assert not matches_published(alpha_tau, alpha_tau)
