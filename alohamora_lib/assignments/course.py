"""The nbgrader course folder: the graded lessons' sources, the student release, the limits.

``python -m alohamora_lib assignments build --out DIR`` makes an nbgrader course folder
(``source/``, ``release/``, ``gradebook.db``, ``nbgrader_config.py``) from the graded lessons
and runs nbgrader's own ``generate_assignment`` in it: solutions become
``raise NotImplementedError()`` stubs, hidden tests are removed, outputs are cleared.
Building again into such a folder rewrites ``source/`` and ``release/`` of the graded lessons
and keeps ``gradebook.db`` (its students and grades) and the instructor's ``nbgrader_config.py``.
The lessons and the classroom files come from the repository, or from a plain install's copy.
"""
from __future__ import annotations

import contextlib
import os
import re
import shutil
import sys
import warnings
from pathlib import Path

from ..errors import AlohamoraDataError
from ..shipped import CLASSROOM, NOTEBOOKS
from .startup import skip_iri_parser

#: The lessons with graded exercises; each becomes one nbgrader assignment of the same name.
LESSONS = ("01-raw-to-physical", "02-aligning-vicon", "03-gyro-integration", "04-accelerometer-tilt",
           "05-complementary-filter", "09-choosing-tau")
#: The other notebooks (start page, primer, results, beyond, own IMU, explorer): released together, ungraded,
#: as the assignment :data:`NOTES`, so that every link between the lessons opens in the release too.
UNGRADED = ("00-start-here", "00a-rotations-primer", "06-results-all-sets", "07-beyond", "08-your-own-imu",
            "10-hand-held-motion", "explorer-dashboard")
NOTES = "lessons"
MARKER = ".alohamora-assignments"
#: Seconds a single cell may run before nbgrader stops it (a loop), and a whole notebook.
CELL_TIMEOUT = 120
NOTEBOOK_TIMEOUT = 600



# --- the course folder --------------------------------------------------------------------------------------

def require_nbgrader() -> None:
    import importlib.util

    if importlib.util.find_spec("nbgrader") is None:
        raise AlohamoraDataError("nbgrader is not installed: pip install 'alohamora_lib[classroom]' "
                                 "(or pip install -r requirements.txt)")


def source_notebook(lesson: str, course: Path | None = None) -> Path:
    """The lesson's source notebook: the repository's ``notebooks/``, or ``course/source/<lesson>/``."""
    if course is not None:
        path = Path(course) / "source" / lesson / f"{lesson}.ipynb"
        if not path.is_file():
            raise AlohamoraDataError(f"{path}: missing: the course folder has no source notebook of {lesson}")
        return path
    path = NOTEBOOKS / f"{lesson}.ipynb"
    if not path.is_file():
        raise AlohamoraDataError(f"{path}: the lesson's source notebook is missing (a broken install? "
                                 "pip install alohamora_lib again, or run from a clone of the repository)")
    return path


def _config(cell_timeout: int, text: str | None = None) -> str:
    """``classroom/nbgrader_config.py`` (or ``text``) with its one ``c.Execute.timeout`` line set to
    ``cell_timeout`` s."""
    text = (CLASSROOM / "nbgrader_config.py").read_text() if text is None else text
    line = f"c.Execute.timeout = {int(cell_timeout)}"
    new, n = re.subn(r"(?m)^c\.Execute\.timeout\s*=.*$", line, text)
    return new if n else text.rstrip("\n") + f"\n{line}\n"


def assignment_of(notebook: str) -> str:
    """The assignment (folder of the course) a notebook of ``notebooks/`` is released in."""
    return notebook if notebook in LESSONS else NOTES


def course_links(text: str) -> str:
    """Markdown links between the lessons, ``(NAME.ipynb#...)``, as they must read from a folder of the course:
    ``(../ASSIGNMENT/NAME.ipynb#...)``, every assignment being a folder of its own."""
    names = "|".join(re.escape(n) for n in (*LESSONS, *UNGRADED))
    return re.sub(rf"\]\(({names})\.ipynb([#)])", lambda m: f"](../{assignment_of(m.group(1))}/{m.group(1)}.ipynb"
                  f"{m.group(2)}", text)


def make_course(course: Path, lessons=LESSONS, cell_timeout: int | None = CELL_TIMEOUT, source: Path | None = None,
                config: bool = True, notes: bool = False) -> None:
    """Write an nbgrader course folder: ``nbgrader_config.py`` (if ``config``) and ``source/<lesson>/<lesson>.ipynb``
    from the repository's notebooks or from the course folder ``source``; with ``notes``, the ungraded notebooks
    as ``source/lessons/``. Links between the notebooks are rewritten to open from the course's folders."""
    import nbformat

    course.mkdir(parents=True, exist_ok=True)
    if config:
        (course / "nbgrader_config.py").write_text(_config(CELL_TIMEOUT if cell_timeout is None else cell_timeout))
    paths = [(lesson, source_notebook(lesson, source)) for lesson in lessons]
    paths += [(NOTES, NOTEBOOKS / f"{name}.ipynb") for name in (UNGRADED if notes else ())]
    for assignment, path in paths:
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
            elif cell.cell_type == "markdown" and source is None:
                cell.source = course_links(cell.source)
        (course / "source" / assignment).mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, course / "source" / assignment / path.name)


@contextlib.contextmanager
def _scripts_on_path():
    """This interpreter's scripts first on ``PATH`` for the while: nbgrader's gradebook runs ``alembic`` by name."""
    old = os.environ.get("PATH", "")
    os.environ["PATH"] = str(Path(sys.executable).parent) + os.pathsep + old
    try:
        yield
    finally:
        os.environ["PATH"] = old


def _generate(course: Path) -> None:
    """nbgrader's ``generate_assignment`` on every assignment of ``course/source``, through nbgrader's Python API
    (with the course's ``nbgrader_config.py``): solutions stubbed, hidden tests removed, ``release/`` written."""
    from nbgrader.apps import NbGraderAPI
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(course)).load_config()
    config.CourseDirectory.root = str(course)
    api = NbGraderAPI(coursedir=CourseDirectory(config=config), config=config)
    with _scripts_on_path():
        for assignment in sorted(p.name for p in (course / "source").iterdir() if p.is_dir()):
            result = api.generate_assignment(assignment, force=True, create=True)
            if not result["success"]:
                text = "\n".join(result.get(key) or "" for key in ("log", "error"))
                causes = re.findall(r"^\s*([\w.]*(?:Error|Exception): .*)$", text, flags=re.M) or ["no message"]
                raise AlohamoraDataError(f"{course}: nbgrader generate_assignment {assignment} failed: "
                                         f"{causes[0].strip()}")


def check_out_folder(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise AlohamoraDataError(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists():
        raise AlohamoraDataError(f"{out}: not empty and not made by 'assignments'; choose a new folder")


def _students(gradebook: Path) -> int:
    from nbgrader.api import Gradebook

    with _scripts_on_path(), Gradebook(f"sqlite:///{gradebook}") as gb:
        return len(gb.students)


def build(out, cell_timeout: int | None = None, messages: list | None = None) -> Path:
    """Build the course folder ``out`` and its student release ``out/release/<lesson>/``; returns ``out/release``.

    Refuses a non-empty folder that an earlier build did not create. A rebuild rewrites ``source/`` and
    ``release/`` of the lessons and keeps ``gradebook.db`` and ``nbgrader_config.py`` (``cell_timeout``, s,
    when given, updates only its ``c.Execute.timeout`` line); what was kept is appended to ``messages``.
    Everything is built in a hidden folder beside ``out`` and moved in once complete (a full disk leaves
    no half-built course); such a folder left by a killed build is removed by the next.
    """
    from ..files import claimed_folder, validate_output_place, part_prefix, remove_stale_parts

    skip_iri_parser()
    require_nbgrader()
    out = Path(out)
    validate_output_place(out)  # never inside a data folder
    check_out_folder(out)
    messages = [] if messages is None else messages
    whole = Path(os.path.abspath(out))  # "." too has a name and a folder beside which to build
    with claimed_folder(out, MARKER, "assignments"):  # the one output guard: its lock held while building
        remove_stale_parts(whole)
        staging = whole.parent / f"{part_prefix(whole)}part"
        try:
            staging.mkdir(parents=True)
            with warnings.catch_warnings():  # the lessons are nbformat 4.4, which have no cell ids: nothing wrong
                warnings.filterwarnings("ignore", message="Cell is missing an id field")
                _build_into(staging, out, cell_timeout, messages)
            _move_in(staging, out)
        except OSError as exc:  # a full disk, a quota: said in one line, nothing half-built left (the finally)
            raise AlohamoraDataError(f"{out}: cannot build the course folder ({exc.strerror or exc}); nothing "
                                     "half-built was left") from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return out / "release"


def _build_into(staging: Path, out: Path, cell_timeout: int | None, messages: list) -> None:
    """The whole course folder in ``staging``, with ``out``'s gradebook and config (what a rebuild keeps)."""
    config = out / "nbgrader_config.py"
    if config.is_file():
        text = config.read_text()
        (staging / config.name).write_text(text if cell_timeout is None else _config(cell_timeout, text))
        messages.append(f"kept {config} (your edits)" + (f"; set its c.Execute.timeout = {cell_timeout}"
                                                          if cell_timeout is not None else ""))
    if (out / "gradebook.db").is_file():
        shutil.copy2(out / "gradebook.db", staging / "gradebook.db")
        messages.append(f"kept {out / 'gradebook.db'} ({_students(out / 'gradebook.db')} students, their grades)")
    _keep_secret(out, staging, messages)
    (staging / MARKER).write_text("made by python -m alohamora_lib assignments build; safe to rebuild\n")
    make_course(staging, cell_timeout=cell_timeout, config=not config.is_file(), notes=True)
    _generate(staging)
    readme = (CLASSROOM / "README-students.md").read_text()
    for lesson in LESSONS:
        _check_release(staging / "release" / lesson / f"{lesson}.ipynb")
    for lesson in (*LESSONS, NOTES):
        (staging / "release" / lesson / "README.md").write_text(readme)
    (staging / "release" / "README.md").write_text(readme)


#: The course's secret, from which each student's hidden test cases are drawn: in the course folder only (not in
#: ``source/`` or ``release/``), readable by its owner alone, kept by every rebuild.
SECRET = "grading-secret"


def _keep_secret(out: Path, staging: Path, messages: list) -> None:
    """``out``'s grading secret kept in ``staging``, or a new one made there (mode 0600)."""
    import secrets

    old = out / SECRET
    fd = os.open(staging / SECRET, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(old.read_text() if old.is_file() else secrets.token_hex(32) + "\n")
    if old.is_file():
        messages.append(f"kept {old} (the secret of the hidden tests' cases)")


def _move_in(staging: Path, out: Path) -> None:
    """``staging`` becomes ``out`` (renamed, where ``out`` is new or empty), or its lessons' folders and files
    replace those of ``out`` one rename each (a rebuild: the instructor's other folders stay)."""
    if not out.exists() or (out.is_dir() and not any(out.iterdir())):
        os.replace(staging, out)
        return
    for entry in sorted(staging.iterdir()):
        inner = sorted(entry.iterdir()) if entry.name in ("source", "release") else [entry]
        for item in inner:
            target = out / item.relative_to(staging)
            target.parent.mkdir(parents=True, exist_ok=True)
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            os.replace(item, target)


def _check_release(path: Path) -> None:
    """The release must hold no solution, no hidden test and no output."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        for marker in ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS"):
            if marker in cell.source:
                raise AlohamoraDataError(f"{path}: the release still holds '{marker}'")
        if cell.cell_type == "code" and cell.outputs:
            raise AlohamoraDataError(f"{path}: the release holds outputs")



def graded_cells(lesson: str, source: Path | None = None) -> list[dict]:
    """The source notebook's graded cells in notebook order: ``{"id", "points", "manual", "writes"}``
    (``writes``: the functions its solution cell defines, for a test cell)."""
    import nbformat

    nb = nbformat.read(source_notebook(lesson, source), as_version=4)
    solutions = {c.metadata["nbgrader"].get("grade_id"): c.source for c in nb.cells if "nbgrader" in c.metadata}
    cells = []
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("grade"):
            ex = solutions.get(meta["grade_id"].replace("test-", "ex-", 1), "") if not meta.get("solution") else ""
            cells.append({"id": meta["grade_id"], "points": float(meta.get("points", 0)),
                          "manual": bool(meta.get("solution")), "writes": re.findall(r"(?m)^def (\w+)", ex)})
    return cells


