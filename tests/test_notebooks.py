"""The lessons: stored without outputs, navigation up to date, and every notebook run by nbval
on the course data (when it is found); on the default data each is a test of its own (conftest.py)."""
import json
import os
import subprocess
import sys

import pytest

from paths import REPO, course_data_root

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebooks_are_stored_without_outputs(path):
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert not [i for i, c in enumerate(code) if c.get("outputs") or c.get("execution_count")], \
        f"{path.name} has outputs: clear them before committing (jupyter nbconvert --clear-output --inplace)"


#: Longest code line a lesson shows (black's default): a 1366-px screen shows it without scrolling.
MAX_CODE_LINE = 88


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_code_lines_fit_the_cell_without_scrolling(path):
    cells = [c for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
    long = [line.rstrip("\n") for c in cells for line in c["source"] if len(line.rstrip("\n")) > MAX_CODE_LINE]
    assert not long, f"{path.name}: code lines over {MAX_CODE_LINE} characters: {long}"


def test_navigation_is_generated_and_no_link_is_dead():
    proc = subprocess.run([sys.executable, str(REPO / "tools" / "nav.py"), "--check"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_every_lesson_has_exercises_with_solutions():
    for path in NOTEBOOKS:
        if path.name.startswith("00-") or not path.name[:2].isdigit():  # the start page, the dashboard
            continue
        text = "".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"])
        assert text.count("### BEGIN SOLUTION") >= 2 and text.count("### BEGIN SOLUTION") == text.count(
            "### END SOLUTION"), path.name


def _browser_runs_the_lessons() -> bool:
    from harness import missing

    return missing() is None or bool(os.environ.get("ALOHAMORA_REQUIRE_BROWSER"))


@pytest.mark.slow
@pytest.mark.skipif(course_data_root() is None and not os.environ.get("ALOHAMORA_REQUIRE_COURSE_DATA"),
                    reason="course data not found: set ALOHAMORA_DATA or put it in data/course/")
@pytest.mark.skipif(_browser_runs_the_lessons(), reason="each lesson runs once on the course data: in JupyterLab, "
                    "in the browser tests (tests/browser/test_jupyterlab.py)")
def test_every_notebook_runs_under_nbval_on_the_course_data(tmp_path):
    """On the default data each notebook is a test of its own (conftest.py at the top); here the course data,
    where no browser runs them (with Chromium, tests/browser/test_jupyterlab.py runs every lesson on it)."""
    root = course_data_root()
    assert root is not None, "ALOHAMORA_REQUIRE_COURSE_DATA is set but the course data was not found"
    env = dict(os.environ, ALOHAMORA_DATA=str(root), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "pytest", "--nbval-lax", "-q", "-p", "no:cacheprovider", "-o",
                           "addopts=",
                           "--rootdir", str(tmp_path), *map(str, NOTEBOOKS)],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-2000:]


def test_a_lesson_pointed_at_a_wrong_folder_says_so_and_falls_back(tmp_path):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(REPO / "notebooks" / "00-start-here.ipynb", as_version=4)
    old = os.environ.get("ALOHAMORA_DATA")
    os.environ["ALOHAMORA_DATA"] = str(tmp_path / "not-the-course-data")
    try:
        NotebookClient(nb, timeout=120, kernel_name="python3",
                       resources={"metadata": {"path": str(REPO / "notebooks")}}).execute()
    finally:
        os.environ.pop("ALOHAMORA_DATA") if old is None else os.environ.__setitem__("ALOHAMORA_DATA", old)
    text = "\n".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "not-the-course-data" in text and "does not exist" in text
    assert "using the generated default data instead" in text and "fallback" in text
