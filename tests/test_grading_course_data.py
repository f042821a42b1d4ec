"""Grading on the course data: a lesson 03 run there holds a large animation, which the default data's does not.

Its own module: the grading-safety tests run on the default data, and the course data's session fixture must
not be first asked for under their setting."""
from pathlib import Path

import nbformat
import pytest

from alohamora_lib import assignments
from paths import REPO

pytest.importorskip("nbgrader", reason="nbgrader not installed: pip install -r requirements.txt")
slow = pytest.mark.slow


@slow
def test_a_correct_lesson_03_on_the_course_data_is_graded_clean(course_root, tmp_path, monkeypatch):
    """On the course data a lesson 03 run holds a large animation: the graded result is clean, with no false crash."""
    monkeypatch.setenv("ALOHAMORA_DATA", str(course_root))
    lesson = "03-gyro-integration"
    (tmp_path / "subs" / "alice").mkdir(parents=True)
    nbformat.write(nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4),
                   tmp_path / "subs" / "alice" / f"{lesson}.ipynb")
    r, = assignments.grade(tmp_path / "subs", jobs=1, feedback=tmp_path / "fb")
    assert r.auto_points == r.auto_max > 0 and not r.reason, assignments.table([r])
    assert not any("ended" in n or "crash" in n for n in r.notes)
    assert Path(r.feedback).is_file() and str(course_root) in r.data
