"""Graded classroom assignments from the lessons, released and graded by nbgrader.

``python -m alohamora_lib assignments build --out DIR`` makes an nbgrader course folder
(``source/``, ``release/``, ``gradebook.db``, ``nbgrader_config.py``) from the graded lessons
and runs nbgrader's own ``generate_assignment`` in it: solutions become
``raise NotImplementedError()`` stubs, hidden tests are removed, outputs are cleared.

Building again into such a folder rewrites ``source/`` and ``release/`` of the five lessons
and keeps ``gradebook.db`` (its students and grades) and the instructor's ``nbgrader_config.py``.

``python -m alohamora_lib assignments grade SUBMISSION.ipynb|FOLDER`` runs nbgrader's
``autograde`` (a fresh kernel per notebook, a time limit per cell and per run, a sqlite
gradebook in a temporary course folder) and prints a score table per exercise; ``--json``
writes it for an LMS (merged into a scores file it wrote before), ``--feedback DIR`` writes
nbgrader's feedback (the graded notebook as HTML, with each failed check's hint),
``--course DIR`` grades against an instructor's course folder's ``source/`` instead of the
repository's ``notebooks/``, ``--hand-grades CSV`` adds the points of the answers graded by
hand. A notebook that crashes, loops or is not a notebook gets a score and a reason, never a
traceback.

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

def _shipped(folder: str, package: str) -> Path:
    """A folder of the repository (``notebooks``, ``classroom``), or where a plain install put it."""
    here = Path(__file__).resolve().parent
    installed = here / package
    return installed if installed.is_dir() and any(installed.iterdir()) else here.parent / folder


NOTEBOOKS = _shipped("notebooks", "lessons")
CLASSROOM = _shipped("classroom", "classroom")
#: The lessons with graded exercises; each becomes one nbgrader assignment of the same name.
LESSONS = ("01-raw-to-physical", "02-aligning-vicon", "03-gyro-integration", "04-accelerometer-tilt",
           "05-complementary-filter")
MARKER = ".alohamora-assignments"
#: Seconds a single cell may run before nbgrader stops it (a loop), and a whole notebook.
CELL_TIMEOUT = 120
NOTEBOOK_TIMEOUT = 600


@dataclass
class Exercise:
    """One graded cell's result: ``points`` of ``max_points`` (None: graded by hand, not yet), status, reason."""

    id: str
    max_points: float
    points: float | None = 0.0
    status: str = "not graded"
    reason: str = ""
    manual: bool = False


@dataclass
class Result:
    """One submitted notebook: its student, lesson, file, points and exercises.

    ``auto_points`` of ``auto_max`` are autograded; ``manual_points`` of ``manual_max`` are graded by
    hand, ``manual_pending`` of them not yet (``manual_points`` is None while none is graded);
    ``points`` of ``max_points`` is the total so far.
    """

    student: str
    lesson: str | None
    file: str
    auto_points: float = 0.0
    auto_max: float = 0.0
    manual_points: float | None = None
    manual_max: float = 0.0
    manual_pending: float = 0.0
    reason: str = ""
    notes: list[str] = field(default_factory=list)
    exercises: list[Exercise] = field(default_factory=list)
    data: str = ""
    feedback: str | None = None
    points: float = 0.0
    max_points: float = 0.0

    def totals(self) -> None:
        """Recompute the totals from the exercises (``points`` of ``max_points``: both parts, pending ones as 0)."""
        auto = [e for e in self.exercises if not e.manual]
        manual = [e for e in self.exercises if e.manual]
        self.auto_points = sum(e.points or 0.0 for e in auto)
        self.auto_max = sum(e.max_points for e in auto)
        self.manual_max = sum(e.max_points for e in manual)
        self.manual_pending = sum(e.max_points for e in manual if e.points is None)
        graded = [e.points for e in manual if e.points is not None]
        self.manual_points = sum(graded) if graded else None
        self.points = self.auto_points + (self.manual_points or 0.0)
        self.max_points = self.auto_max + self.manual_max


class Graded(list):
    """The :class:`Result` list of a grade run, with ``messages``: what it wrote, merged or kept."""

    def __init__(self, *results):
        super().__init__(*results)
        self.messages: list[str] = []


# --- the course folder --------------------------------------------------------------------------------------

def _nbgrader_env(data: Path | None = None) -> dict:
    """The environment for nbgrader's subprocesses: this interpreter's scripts first (nbgrader calls alembic),
    and ``$ALOHAMORA_DATA`` as an absolute path when the data came from it (the kernels run elsewhere)."""
    from .data import ENV_VAR

    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    if data is not None and env.get(ENV_VAR):
        env[ENV_VAR] = str(Path(data).resolve())
    return env


def _require_nbgrader() -> None:
    import importlib.util

    if importlib.util.find_spec("nbgrader") is None:
        raise AlohamoraDataError("nbgrader is not installed: pip install 'alohamora_lib[classroom]' "
                                 "(or pip install -r requirements.txt)")


def _nbgrader(course: Path, *args: str, timeout: float, data: Path | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m nbgrader ARGS`` in the course folder; a run past ``timeout`` s is stopped, not raised."""
    try:
        return subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, env=_nbgrader_env(data),
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        return subprocess.CompletedProcess(exc.cmd, -9, out, err + f"\nstopped after {timeout:.0f} s")


def _source(lesson: str, course: Path | None = None) -> Path:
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
    """``classroom/nbgrader_config.py`` (or ``text``) with its one ``c.Execute.timeout`` line set to ``cell_timeout`` s."""
    text = (CLASSROOM / "nbgrader_config.py").read_text() if text is None else text
    line = f"c.Execute.timeout = {int(cell_timeout)}"
    new, n = re.subn(r"(?m)^c\.Execute\.timeout\s*=.*$", line, text)
    return new if n else text.rstrip("\n") + f"\n{line}\n"


def make_course(course: Path, lessons=LESSONS, cell_timeout: int | None = CELL_TIMEOUT, source: Path | None = None,
                config: bool = True) -> None:
    """Write an nbgrader course folder: ``nbgrader_config.py`` (if ``config``) and ``source/<lesson>/<lesson>.ipynb``
    from the repository's notebooks or from the course folder ``source``."""
    import nbformat

    course.mkdir(parents=True, exist_ok=True)
    if config:
        (course / "nbgrader_config.py").write_text(_config(CELL_TIMEOUT if cell_timeout is None else cell_timeout))
    for lesson in lessons:
        nb = nbformat.read(_source(lesson, source), as_version=4)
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


def _students(gradebook: Path) -> int:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{gradebook}") as gb:
        return len(gb.students)


def build(out, cell_timeout: int | None = None, messages: list | None = None) -> Path:
    """Build the course folder ``out`` and its student release ``out/release/<lesson>/``; returns ``out/release``.

    Refuses a non-empty folder that an earlier build did not create. A rebuild rewrites ``source/`` and
    ``release/`` of the lessons and keeps ``gradebook.db`` and ``nbgrader_config.py`` (``cell_timeout``, s,
    when given, updates only its ``c.Execute.timeout`` line); what was kept is appended to ``messages``.
    """
    _require_nbgrader()
    out = Path(out)
    _check_out_folder(out)
    messages = [] if messages is None else messages
    config = out / "nbgrader_config.py"
    if config.is_file():
        if cell_timeout is not None:
            config.write_text(_config(cell_timeout, config.read_text()))
        messages.append(f"kept {config} (your edits)" + (f"; set its c.Execute.timeout = {cell_timeout}"
                                                          if cell_timeout is not None else ""))
    if (out / "gradebook.db").is_file():
        messages.append(f"kept {out / 'gradebook.db'} ({_students(out / 'gradebook.db')} students, their grades)")
    for lesson in LESSONS:
        for part in ("source", "release"):
            shutil.rmtree(out / part / lesson, ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("made by python -m alohamora_lib assignments build; safe to rebuild\n")
    make_course(out, cell_timeout=cell_timeout, config=not config.is_file())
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

def _graded_cells(lesson: str, source: Path | None = None) -> list[dict]:
    """The source notebook's graded cells in notebook order: ``{"id", "points", "manual", "writes"}``
    (``writes``: the functions its solution cell defines, for a test cell)."""
    import nbformat

    nb = nbformat.read(_source(lesson, source), as_version=4)
    solutions = {c.metadata["nbgrader"].get("grade_id"): c.source for c in nb.cells if "nbgrader" in c.metadata}
    cells = []
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("grade"):
            ex = solutions.get(meta["grade_id"].replace("test-", "ex-", 1), "") if not meta.get("solution") else ""
            cells.append({"id": meta["grade_id"], "points": float(meta.get("points", 0)),
                          "manual": bool(meta.get("solution")), "writes": re.findall(r"(?m)^def (\w+)", ex)})
    return cells


def _lesson_in_name(stem: str) -> str | None:
    """The lesson a file name names: ``01-raw-to-physical``, ``alice_01-raw-to-physical``, or ``01...``."""
    return (next((lesson for lesson in LESSONS if lesson in stem), None)
            or next((lesson for lesson in LESSONS if stem.startswith(lesson[:2])), None))


def _split_name(stem: str) -> tuple[str, str] | None:
    """``(student, lesson)`` of an LMS file name, else None: ``<student>_<lesson>`` or ``<student>-<lesson>``,
    also with the numeric ids Canvas puts after the name (``lee_48213_991234_<lesson>``) and its ``-1`` after
    a resubmitted file's name."""
    for lesson in LESSONS:
        m = re.fullmatch(rf"(.+?)(?:[_-]\d+)*[_-]{re.escape(lesson)}(?:-\d+)?", stem)
        if m:
            return _student_id(m.group(1)), lesson
    return None


def _lesson_of(nb, path: Path, cells: dict) -> str | None:
    """Which lesson a submission is: by its graded cells' ids, else (or if unreadable) by its file name."""
    ids = {c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells} - {None} if nb is not None else set()
    best = max(LESSONS, key=lambda lesson: len(ids & {c["id"] for c in cells[lesson]}))
    if ids & {c["id"] for c in cells[best]}:
        return best
    return _lesson_in_name(path.stem)


def _student_id(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text).strip("_") or "student"


def _submissions(target: Path) -> list[tuple[str, Path]]:
    """``(student, notebook)`` pairs: a single file (student = the ``<student>`` of ``<student>_<lesson>.ipynb``,
    else its folder), or every ``.ipynb`` under a folder (student = its subfolder; for files directly in the
    folder, the ``<student>`` of ``<student>_<lesson>.ipynb`` or ``<student>-<lesson>.ipynb``, else the name)."""
    if target.is_file():
        split = _split_name(target.stem)
        return [(split[0] if split else _student_id(target.resolve().parent.name), target)]
    if not target.is_dir():
        raise AlohamoraDataError(f"{target}: no such file or folder")
    found = sorted(p for p in target.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not found:
        raise AlohamoraDataError(f"{target}: holds no .ipynb submissions")
    pairs = []
    for p in found:
        rel = p.relative_to(target)
        if len(rel.parts) > 1:
            pairs.append((_student_id(rel.parts[0]), p))
        else:
            split = _split_name(p.stem)
            pairs.append((split[0] if split else _student_id(p.stem), p))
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


def _library_call(code: str, writes: list[str]) -> str | None:
    """What in a solution cell calls the library's version of the functions it should write, or None."""
    code = "\n".join(line.split("#")[0] for line in code.splitlines())
    if "REFERENCES" in code:
        return "checks.REFERENCES"
    for name in writes:
        m = re.search(rf"\b\w+\s*\.\s*{name}\s*\(", code)
        if m:
            return m.group(0).replace(" ", "").rstrip("(")
        if re.search(rf"(?m)^\s*from\s+alohamora_lib\S*\s+import\s.*\b{name}\b", code):
            return f"imports {name} from alohamora_lib"
    return None


# --- hand grades and the scores file ----------------------------------------------------------------------

HAND_GRADE_COLUMNS = ("student", "lesson", "grade_id", "points")


def read_hand_grades(path, cells: dict | None = None) -> dict:
    """Hand grades from a CSV with columns ``student,lesson,grade_id,points`` (``comment`` optional):
    ``{(student, lesson, grade_id): (points, comment)}``. An empty ``points`` is skipped (not graded yet)."""
    import csv

    path = Path(path)
    cells = cells if cells is not None else {lesson: _graded_cells(lesson) for lesson in LESSONS}
    try:
        with path.open(newline="", encoding="utf-8-sig") as f:
            rows = list(csv.DictReader(f))
            header = rows[0].keys() if rows else []
    except OSError as exc:
        raise AlohamoraDataError(f"{path}: cannot read the hand grades ({exc.strerror or exc})") from None
    if rows and not set(HAND_GRADE_COLUMNS) <= set(header):
        raise AlohamoraDataError(f"{path}: the hand grades need the columns {','.join(HAND_GRADE_COLUMNS)}")
    grades = {}
    for line, row in enumerate(rows, start=2):
        if not (row.get("points") or "").strip():
            continue
        lesson = _lesson_in_name((row["lesson"] or "").strip())
        manual = {c["id"]: c["points"] for c in cells.get(lesson, []) if c["manual"]}
        gid = (row["grade_id"] or "").strip()
        if gid not in manual:
            raise AlohamoraDataError(f"{path}, line {line}: {gid!r} is not a hand-graded answer of "
                                     f"{lesson or row['lesson']!r}")
        try:
            points = float(row["points"])
        except ValueError:
            raise AlohamoraDataError(f"{path}, line {line}: points {row['points']!r} is not a number") from None
        if not 0 <= points <= manual[gid]:
            raise AlohamoraDataError(f"{path}, line {line}: {points:g} points for {gid} is outside 0-{manual[gid]:g}")
        grades[(_student_id(row["student"].strip()), lesson, gid)] = (points, (row.get("comment") or "").strip())
    return grades


def _read_scores(path: Path) -> list[dict]:
    """An existing scores file written by ``grade --json`` (a list of results), or [] if there is none."""
    if not path.exists():
        return []
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise AlohamoraDataError(f"{path}: exists and is not a scores file of 'assignments grade' ({exc}); "
                                 "choose another --json") from None
    if not (isinstance(old, list) and all(isinstance(r, dict) and {"student", "lesson", "file", "exercises"} <= set(r)
                                          for r in old)):
        raise AlohamoraDataError(f"{path}: exists and is not a scores file of 'assignments grade'; choose another --json")
    return old


def _key(r: dict) -> tuple:
    return (r["student"], r["lesson"]) if r["lesson"] else (r["student"], r["file"])


def write_scores(path, results: list[Result]) -> str:
    """Write ``results`` to the JSON file ``path``, merged by (student, lesson) into the file if ``grade`` wrote it
    before (a new result replaces the old one); returns what it did, in words."""
    path = Path(path)
    old = _read_scores(path)
    new = [asdict(r) for r in results]
    fresh = {_key(r): r for r in new}
    merged = [fresh.pop(_key(r), r) for r in old]
    replaced = len(new) - len(fresh)
    merged += list(fresh.values())
    path.write_text(json.dumps(merged, indent=2) + "\n")
    if not old:
        return f"wrote {path} ({len(merged)} results)"
    return (f"merged into {path}: {replaced} replaced, {len(fresh)} added, {len(old) - replaced} kept "
            f"({len(merged)} results)")


# --- grading ----------------------------------------------------------------------------------------------

def grade(target, json_out=None, feedback=None, cell_timeout: int = CELL_TIMEOUT,
          notebook_timeout: int = NOTEBOOK_TIMEOUT, course=None, hand_grades=None, jobs: int | None = None,
          memory: int | None = None) -> Graded:
    """Autograde one submitted notebook or a folder of them, each in its own sandbox: :func:`grading.grade`."""
    from . import grading

    _require_nbgrader()
    return grading.grade(target, json_out=json_out, feedback=feedback, cell_timeout=cell_timeout,
                         notebook_timeout=notebook_timeout, course=course, hand_grades=hand_grades, jobs=jobs,
                         memory=grading.MEMORY_LIMIT if memory is None else memory)


def table(results: list[Result]) -> str:
    """The score table: one line per exercise, a total per submitted notebook."""
    lines = []
    for r in results:
        head = f"{r.student} · {r.lesson or '?'} · {Path(r.file).name}"
        hand = ""
        if r.manual_max:
            hand = f"; by hand {r.manual_points or 0:g} / {r.manual_max:g}" + (
                f" so far, {r.manual_pending:g} of them pending (not graded yet, not lost)" if r.manual_pending else "")
        lines.append(f"{head}: {r.auto_points:g} / {r.auto_max:g} autograded points"
                     + (f" ({100 * r.auto_points / r.auto_max:.0f} %)" if r.auto_max else "") + hand
                     + (f"; total {r.points:g} / {r.max_points:g}" if r.manual_max else ""))
        if r.reason:
            lines.append(f"  reason: {r.reason}")
        lines += [f"  note: {n}" for n in r.notes]
        width = max([len(e.id) for e in r.exercises] + [8])
        for e in r.exercises:
            pts = f"{'-' if e.points is None else f'{e.points:g}'} / {e.max_points:g}"
            lines.append(f"  {e.id.removeprefix('test-'):<{width}}  {pts:>9}  {e.status}" + (f": {e.reason}" if e.reason and
                                                                          e.reason != r.reason else ""))
    return "\n".join(lines)


# --- command line -------------------------------------------------------------------------------------------

def _build_cmd(args) -> None:
    messages = []
    release = build(args.out, cell_timeout=args.cell_timeout, messages=messages)
    print(f"wrote the course folder {args.out} and the student release {release} "
          f"({len(LESSONS)} assignments: {', '.join(LESSONS)}; source/ and release/ of each rewritten from notebooks/)")
    for m in messages:
        print(m)


def _grade_cmd(args) -> None:
    from .data import resolve_root

    print(resolve_root(report=False))  # the data the hidden tests use: the kernels resolve it the same way
    if args.course:
        print(f"grading against the course folder {args.course} (its source/)")
    results = grade(args.submission, json_out=args.json, feedback=args.feedback, cell_timeout=args.cell_timeout,
                    notebook_timeout=args.timeout, course=args.course, hand_grades=args.hand_grades,
                    jobs=args.jobs, memory=int(args.memory_limit * 2**30) if args.memory_limit else 0)
    print(table(results))
    for m in results.messages:
        print(m)
    if args.feedback:
        without = [f"{r.student} {r.lesson or Path(r.file).name}" for r in results if not r.feedback]
        print(f"wrote feedback for {len(results) - len(without)} of {len(results)} notebooks to {args.feedback}"
              + (f" (none for {', '.join(without)}: see their reasons above)" if without else ""))


def register(subparsers) -> None:
    """Add ``assignments build`` and ``assignments grade`` to the command line's subcommands."""
    parser = subparsers.add_parser("assignments", help="graded assignments with nbgrader: build a release, grade")
    sub = parser.add_subparsers(dest="assignments_command", required=True)
    b = sub.add_parser("build", help="an nbgrader course folder and its student release (solutions stubbed)")
    b.add_argument("--out", required=True, help="course folder to create or rebuild (keeps its gradebook.db and "
                                                "nbgrader_config.py; refuses a non-empty folder it did not make)")
    b.add_argument("--cell-timeout", type=int, default=None,
                   help=f"s per cell when grading (default {CELL_TIMEOUT}; on a rebuild, sets it in the kept config)")
    b.set_defaults(run=_build_cmd)
    g = sub.add_parser("grade", help="autograde submissions: a score table per exercise")
    g.add_argument("submission", help="a submitted .ipynb, or a folder of them (one subfolder per student, "
                                      "or files named <student>_<lesson>.ipynb)")
    g.add_argument("--json", help="write the scores to this JSON file (for an LMS); merged into one it wrote before")
    g.add_argument("--feedback", help="folder for nbgrader's HTML feedback, <student>/<lesson>.html")
    g.add_argument("--course", help="grade against this course folder's source/ (made by build, maybe edited) "
                                    "instead of the repository's notebooks/")
    g.add_argument("--hand-grades", help="CSV of hand grades: student,lesson,grade_id,points (see INSTRUCTOR.md)")
    g.add_argument("--cell-timeout", type=int, default=CELL_TIMEOUT, help=f"s per cell (default {CELL_TIMEOUT})")
    g.add_argument("--timeout", type=int, default=NOTEBOOK_TIMEOUT,
                   help=f"s per notebook, all its cells and tests (default {NOTEBOOK_TIMEOUT})")
    g.add_argument("--jobs", type=int, default=None, help="notebooks graded at once (default: the machine's cores)")
    g.add_argument("--memory-limit", type=float, default=8,
                   help="GB of memory per notebook, its kernel included (default 8; 0: no limit)")
    g.set_defaults(run=_grade_cmd)
