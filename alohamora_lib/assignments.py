"""Graded classroom assignments from the lessons, released and graded by nbgrader.

``python -m alohamora_lib assignments build --out DIR`` makes an nbgrader course folder
(``source/``, ``release/``, ``gradebook.db``, ``nbgrader_config.py``) from the graded lessons
and runs nbgrader's own ``generate_assignment`` in it: solutions become
``raise NotImplementedError()`` stubs, hidden tests are removed, outputs are cleared.

``python -m alohamora_lib assignments grade SUBMISSION.ipynb|FOLDER`` runs nbgrader's
``autograde`` (a fresh kernel per notebook, a time limit per cell and per run, a sqlite
gradebook in a temporary course folder) and prints a score table per exercise; ``--json``
writes it for an LMS, ``--feedback DIR`` writes nbgrader's feedback (the graded notebook as
HTML, with each failed check's hint). A notebook that crashes, loops or is not a notebook
gets a score and a reason, never a traceback.

nbgrader is an optional dependency (``pip install alohamora_lib[classroom]``); it is only
imported, in a subprocess, when these commands run.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .errors import AlohamoraDataError

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
CLASSROOM = REPO / "classroom"
#: The lessons with graded exercises; each becomes one nbgrader assignment of the same name.
LESSONS = ("01-raw-to-physical", "02-aligning-vicon", "03-gyro-integration", "04-accelerometer-tilt",
           "05-complementary-filter")
MARKER = ".alohamora-assignments"
#: Seconds a single cell may run before nbgrader stops it (a loop), and a whole notebook.
CELL_TIMEOUT = 120
NOTEBOOK_TIMEOUT = 600


@dataclass
class Exercise:
    """One graded cell's result: ``points`` of ``max_points``, a status and the reason in words."""

    id: str
    max_points: float
    points: float = 0.0
    status: str = "not graded"
    reason: str = ""
    manual: bool = False


@dataclass
class Result:
    """One submitted notebook: its student, lesson, file, autograded score and exercises."""

    student: str
    lesson: str | None
    file: str
    score: float = 0.0
    max_score: float = 0.0
    manual_points: float = 0.0
    reason: str = ""
    exercises: list[Exercise] = field(default_factory=list)
    feedback: str | None = None


# --- the course folder --------------------------------------------------------------------------------------

def _nbgrader_env() -> dict:
    """The environment for nbgrader's subprocesses: this interpreter's scripts first (nbgrader calls alembic)."""
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _require_nbgrader() -> None:
    import importlib.util

    if importlib.util.find_spec("nbgrader") is None:
        raise AlohamoraDataError("nbgrader is not installed: pip install 'alohamora_lib[classroom]' "
                                 "(or pip install -r requirements.txt)")


def _nbgrader(course: Path, *args: str, timeout: float) -> subprocess.CompletedProcess:
    """Run ``python -m nbgrader ARGS`` in the course folder; a run past ``timeout`` s is stopped, not raised."""
    try:
        return subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, env=_nbgrader_env(),
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        return subprocess.CompletedProcess(exc.cmd, -9, out, err + f"\nstopped after {timeout:.0f} s")


def _source(lesson: str) -> Path:
    path = NOTEBOOKS / f"{lesson}.ipynb"
    if not path.is_file():
        raise AlohamoraDataError(f"{path}: the lesson's source notebook is missing; run from a clone of the repository")
    return path


def make_course(course: Path, lessons=LESSONS, cell_timeout: int = CELL_TIMEOUT) -> None:
    """Write an nbgrader course folder: ``nbgrader_config.py`` and ``source/<lesson>/<lesson>.ipynb``."""
    import nbformat

    config = (CLASSROOM / "nbgrader_config.py").read_text()
    course.mkdir(parents=True, exist_ok=True)
    (course / "nbgrader_config.py").write_text(config + f"\nc.Execute.timeout = {int(cell_timeout)}\n")
    for lesson in lessons:
        nb = nbformat.read(_source(lesson), as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        (course / "source" / lesson).mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, course / "source" / lesson / f"{lesson}.ipynb")


def _generate(course: Path) -> None:
    proc = _nbgrader(course, "generate_assignment", "*", "--force", "--create", timeout=NOTEBOOK_TIMEOUT)
    if proc.returncode != 0 or "[GenerateAssignmentApp | ERROR]" in proc.stderr:
        errors = [line for line in proc.stderr.splitlines() if "ERROR" in line or "Error" in line]
        raise AlohamoraDataError(f"{course}: nbgrader generate_assignment failed: {' / '.join(errors[-3:])}")


def _check_out_folder(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise AlohamoraDataError(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists():
        raise AlohamoraDataError(f"{out}: not empty and not made by 'assignments'; choose a new folder")


def build(out, cell_timeout: int = CELL_TIMEOUT) -> Path:
    """Build the course folder ``out`` and its student release ``out/release/<lesson>/``; returns ``out/release``.

    Refuses a non-empty folder that an earlier build did not create.
    """
    _require_nbgrader()
    out = Path(out)
    _check_out_folder(out)
    for part in ("source", "release", "gradebook.db"):
        target = out / part
        shutil.rmtree(target) if target.is_dir() else target.unlink(missing_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("made by python -m alohamora_lib assignments build; safe to rebuild\n")
    make_course(out, cell_timeout=cell_timeout)
    _generate(out)
    readme = (CLASSROOM / "README-students.md").read_text()
    for lesson in LESSONS:
        _check_release(out / "release" / lesson / f"{lesson}.ipynb")
        (out / "release" / lesson / "README.md").write_text(readme)
    (out / "release" / "README.md").write_text(readme)
    return out / "release"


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


# --- grading ------------------------------------------------------------------------------------------------

def _graded_cells(lesson: str) -> list[dict]:
    """The source notebook's graded cells: ``{"id", "points", "manual"}`` in notebook order."""
    import nbformat

    cells = []
    for cell in nbformat.read(_source(lesson), as_version=4).cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("grade"):
            cells.append({"id": meta["grade_id"], "points": float(meta.get("points", 0)),
                          "manual": bool(meta.get("solution"))})
    return cells


def _lesson_of(nb, path: Path) -> str | None:
    """Which lesson a submission is: by its graded cells' ids, else by its file name."""
    ids = {c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells} - {None}
    best = max(LESSONS, key=lambda lesson: len(ids & {c["id"] for c in _graded_cells(lesson)}))
    if ids & {c["id"] for c in _graded_cells(best)}:
        return best
    return next((lesson for lesson in LESSONS if path.stem.startswith(lesson[:2])), None)


def _student_id(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text).strip("_") or "student"


def _submissions(target: Path) -> list[tuple[str, Path]]:
    """``(student, notebook)`` pairs: a single file (student = its folder), or every ``.ipynb`` under a folder
    (student = its subfolder, or the file's name for files directly in the folder)."""
    if target.is_file():  # the student is the folder it was collected into
        return [(_student_id(target.resolve().parent.name), target)]
    if not target.is_dir():
        raise AlohamoraDataError(f"{target}: no such file or folder")
    found = sorted(p for p in target.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not found:
        raise AlohamoraDataError(f"{target}: holds no .ipynb submissions")
    pairs = []
    for p in found:
        rel = p.relative_to(target)
        pairs.append((_student_id(rel.parts[0] if len(rel.parts) > 1 else p.stem), p))
    return pairs


def _read_submission(path: Path):
    """The notebook, or the reason it cannot be graded (one line)."""
    import nbformat

    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # not JSON, not a notebook, unreadable: all one answer
        return None, f"not a readable notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    try:
        nbformat.validate(nb)
    except nbformat.ValidationError as exc:
        return None, f"not a valid notebook ({str(exc).splitlines()[0][:120]})"
    return nb, ""


def _first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


TIMEOUTS = ("CellTimeoutError", "KeyboardInterrupt", "TimeoutError")


def _explain(cell, solution=None) -> tuple[str, str]:
    """Status and reason of a failed test cell, from its error output (and its solution cell's)."""
    for o in (solution or {}).get("outputs", []):
        if o.get("output_type") == "error" and o.get("ename") in TIMEOUTS:
            return "failed", "stopped: the solution cell ran longer than the time limit (an endless loop?)"
    errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
    if not errors:
        return "failed", "the cell did not run (an earlier cell stopped the kernel?)"
    err = errors[-1]
    name, value = err.get("ename", ""), err.get("evalue", "")
    if name == "NotAttempted" or (name == "NotImplementedError" and not value):
        return "not attempted", "the function still raises NotImplementedError"
    if name in TIMEOUTS:
        return "failed", "stopped: it ran longer than the time limit (an endless loop?)"
    hint = next((line.strip() for line in value.splitlines() if line.strip().startswith("hint:")), "")
    reason = f"{name}: {_first_line(value)}" if value else name
    return "failed", reason + (f" {hint}" if hint else "")


def _crash_reason(log: str, student: str, lesson: str) -> str:
    for pattern, reason in [("DeadKernelError", "the kernel died while running it (os._exit, a crash, memory?)"),
                            ("Kernel died", "the kernel died while running it (os._exit, a crash, memory?)"),
                            ("stopped after", "stopped: the whole notebook ran longer than the time limit"),
                            ("CellTimeoutError", "stopped: a cell ran longer than the time limit")]:
        if pattern in log:
            return reason
    return f"nbgrader could not grade it (see its log for student {student}, lesson {lesson})"


def grade(target, json_out=None, feedback=None, cell_timeout: int = CELL_TIMEOUT,
          notebook_timeout: int = NOTEBOOK_TIMEOUT) -> list[Result]:
    """Autograde one submitted notebook or a folder of them; returns one :class:`Result` per notebook.

    ``feedback``: a folder for nbgrader's HTML feedback, ``<student>/<lesson>.html``.
    """
    import nbformat

    _require_nbgrader()
    target = Path(target)
    if feedback is not None:
        _check_out_folder(Path(feedback))
    results, queued = [], []
    with tempfile.TemporaryDirectory(prefix="alohamora-grade-") as tmp:
        course = Path(tmp)
        seen = set()
        for student, path in _submissions(target):
            nb, problem = _read_submission(path)
            lesson = _lesson_of(nb, path) if nb is not None else None
            result = Result(student=student, lesson=lesson, file=str(path))
            if nb is not None and lesson is None:
                problem = "not one of the graded lessons (no graded cells of lessons 01-05, no lesson file name)"
            if lesson is not None:
                result.exercises = [Exercise(c["id"], c["points"], manual=c["manual"]) for c in _graded_cells(lesson)]
                result.max_score = sum(e.max_points for e in result.exercises if not e.manual)
                result.manual_points = sum(e.max_points for e in result.exercises if e.manual)
            if (student, lesson) in seen:
                problem = f"a second submission of {lesson} by {student}: grade it on its own"
            results.append(result)
            if problem:
                result.reason = problem
                for e in result.exercises:
                    e.status, e.reason = "failed", problem
                continue
            seen.add((student, lesson))
            dest = course / "submitted" / student / lesson / f"{lesson}.ipynb"
            dest.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(nb, dest)
            queued.append(result)
        lessons = sorted({r.lesson for r in queued})
        if queued:
            make_course(course, lessons, cell_timeout)
            _generate(course)
            budget = notebook_timeout * len(queued)
            proc = _nbgrader(course, "autograde", "*", "--create", timeout=budget)
            _collect(course, queued, proc.stderr + proc.stdout)
            if feedback is not None:
                _feedback(course, queued, Path(feedback))
    if json_out is not None:
        Path(json_out).write_text(json.dumps([asdict(r) for r in results], indent=2) + "\n")
    return results


def _collect(course: Path, queued: list[Result], log: str) -> None:
    """Scores from nbgrader's gradebook; status and reason of each exercise from the graded notebook."""
    import nbformat
    from nbgrader.api import Gradebook, MissingEntry

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        for r in queued:
            graded = course / "autograded" / r.student / r.lesson / f"{r.lesson}.ipynb"
            if not graded.is_file():
                r.reason = _crash_reason(log, r.student, r.lesson)
                for e in r.exercises:
                    e.status, e.reason = "failed", r.reason
                continue
            cells = {c.metadata.get("nbgrader", {}).get("grade_id"): c for c in nbformat.read(graded, as_version=4).cells}
            try:
                sub = gb.find_submission_notebook(r.lesson, r.lesson, r.student)
                scores = {g.name: g for g in sub.grades}
            except MissingEntry:
                scores = {}
            for e in r.exercises:
                g = scores.get(e.id)
                if e.manual:
                    e.status = "to grade by hand"
                    e.points = 0.0
                    if g is not None and g.auto_score is not None and not g.needs_manual_grade:
                        e.status, e.reason = "not attempted", "the answer cell is unchanged"
                    continue
                e.points = float(g.auto_score) if g is not None and g.auto_score is not None else 0.0
                if e.points >= e.max_points:
                    e.status = "passed"
                elif e.id not in cells:
                    e.status, e.reason = "failed", "its test cell is missing from the submission (deleted?)"
                elif e.id.startswith("test-") and e.id.replace("test-", "ex-", 1) not in cells:
                    e.status, e.reason = "failed", "its solution cell is missing from the submission (deleted?)"
                else:
                    e.status, e.reason = _explain(cells.get(e.id, {}), cells.get(e.id.replace("test-", "ex-", 1)))
            r.score = sum(e.points for e in r.exercises if not e.manual)


def _feedback(course: Path, queued: list[Result], out: Path) -> None:
    proc = _nbgrader(course, "generate_feedback", "*", "--force", timeout=NOTEBOOK_TIMEOUT)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("made by python -m alohamora_lib assignments grade --feedback\n")
    for r in queued:
        html = course / "feedback" / r.student / r.lesson / f"{r.lesson}.html"
        if html.is_file():
            dest = out / r.student / f"{r.lesson}.html"
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(html, dest)
            r.feedback = str(dest)
    if not any(r.feedback for r in queued) and proc.returncode != 0:
        raise AlohamoraDataError(f"{out}: nbgrader generate_feedback failed: {_first_line(proc.stderr)}")


def table(results: list[Result]) -> str:
    """The score table: one line per exercise, a total per submitted notebook."""
    lines = []
    for r in results:
        head = f"{r.student} · {r.lesson or '?'} · {Path(r.file).name}"
        lines.append(f"{head}: {r.score:g} / {r.max_score:g} autograded points"
                     + (f" ({100 * r.score / r.max_score:.0f} %)" if r.max_score else "")
                     + (f"; {r.manual_points:g} more to grade by hand" if r.manual_points else ""))
        if r.reason:
            lines.append(f"  reason: {r.reason}")
        width = max([len(e.id) for e in r.exercises] + [8])
        for e in r.exercises:
            pts = f"{e.points:g} / {e.max_points:g}" if not e.manual else f"  - / {e.max_points:g}"
            lines.append(f"  {e.id.removeprefix('test-'):<{width}}  {pts:>9}  {e.status}" + (f": {e.reason}" if e.reason and
                                                                          e.reason != r.reason else ""))
    return "\n".join(lines)


# --- command line -------------------------------------------------------------------------------------------

def _build_cmd(args) -> None:
    release = build(args.out, cell_timeout=args.cell_timeout)
    print(f"wrote the course folder {args.out} and the student release {release} "
          f"({len(LESSONS)} assignments: {', '.join(LESSONS)})")


def _grade_cmd(args) -> None:
    results = grade(args.submission, json_out=args.json, feedback=args.feedback, cell_timeout=args.cell_timeout,
                    notebook_timeout=args.timeout)
    print(table(results))
    if args.json:
        print(f"wrote {args.json}")
    if args.feedback:
        print(f"wrote feedback to {args.feedback}")


def register(subparsers) -> None:
    """Add ``assignments build`` and ``assignments grade`` to the command line's subcommands."""
    parser = subparsers.add_parser("assignments", help="graded assignments with nbgrader: build a release, grade")
    sub = parser.add_subparsers(dest="assignments_command", required=True)
    b = sub.add_parser("build", help="an nbgrader course folder and its student release (solutions stubbed)")
    b.add_argument("--out", required=True, help="course folder to create (refuses a non-empty folder it did not make)")
    b.add_argument("--cell-timeout", type=int, default=CELL_TIMEOUT, help=f"s per cell when grading (default {CELL_TIMEOUT})")
    b.set_defaults(run=_build_cmd)
    g = sub.add_parser("grade", help="autograde submissions: a score table per exercise")
    g.add_argument("submission", help="a submitted .ipynb, or a folder of them (one subfolder per student)")
    g.add_argument("--json", help="write the scores to this JSON file (for an LMS)")
    g.add_argument("--feedback", help="folder for nbgrader's HTML feedback, <student>/<lesson>.html")
    g.add_argument("--cell-timeout", type=int, default=CELL_TIMEOUT, help=f"s per cell (default {CELL_TIMEOUT})")
    g.add_argument("--timeout", type=int, default=NOTEBOOK_TIMEOUT,
                   help=f"s per notebook for the whole run (default {NOTEBOOK_TIMEOUT})")
    g.set_defaults(run=_grade_cmd)
