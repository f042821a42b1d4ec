"""What grading gives: each exercise's points, status and reason; hand grades; the JSON for an LMS; the table."""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import AlohamoraDataError
from ..files import write_text
from .course import LESSONS, graded_cells
from .submissions import lesson_in_name, student_id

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

    def clean(self) -> None:
        """Strip terminal escapes and control characters from every text of the result (its reasons and notes may
        quote what a student's code raised or printed), so that no table, JSON or page carries them."""
        from .outputs import clean_text

        self.reason = clean_text(self.reason)
        self.notes = [clean_text(n) for n in self.notes]
        for e in self.exercises:
            e.reason = clean_text(e.reason)


class Graded(list):
    """The :class:`Result` list of a grade run, with ``messages``: what it wrote, merged or kept."""

    def __init__(self, *results):
        super().__init__(*results)
        self.messages: list[str] = []



# --- hand grades and the scores file ----------------------------------------------------------------------

HAND_GRADE_COLUMNS = ("student", "lesson", "grade_id", "points")


def read_hand_grades(path, cells: dict | None = None) -> dict:
    """Hand grades from a CSV with columns ``student,lesson,grade_id,points`` (``comment`` optional):
    ``{(student, lesson, grade_id): (points, comment)}``. An empty ``points`` is skipped (not graded yet)."""
    import csv
    import io

    from ..files import read_input_text

    path = Path(path)
    cells = cells if cells is not None else {lesson: graded_cells(lesson) for lesson in LESSONS}
    text = read_input_text(path, "a CSV of hand grades (student,lesson,grade_id,points)", limit=64 * 2**20)
    try:
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise AlohamoraDataError(f"{path}: not a CSV of hand grades ({exc})") from None
    header = rows[0].keys() if rows else []
    if rows and not set(HAND_GRADE_COLUMNS) <= set(header):
        raise AlohamoraDataError(f"{path}: the hand grades need the columns {','.join(HAND_GRADE_COLUMNS)}")
    grades = {}
    for line, row in enumerate(rows, start=2):
        if not (row.get("points") or "").strip():
            continue
        lesson = lesson_in_name((row["lesson"] or "").strip())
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
        grades[(student_id((row["student"] or "").strip()), lesson, gid)] = (points, (row.get("comment") or "").strip())
    return grades


def read_scores(path: Path) -> list[dict]:
    """An existing scores file written by ``grade --json`` (a list of results), or [] if there is none."""
    from ..files import read_input_text

    if not path.exists() and not path.is_symlink():
        return []
    try:
        old = json.loads(read_input_text(path, "a scores file of 'assignments grade' (JSON)"))
    except ValueError as exc:
        raise AlohamoraDataError(f"{path}: exists and is not a scores file of 'assignments grade' ({exc}); "
                                 "choose another --json") from None
    if not (isinstance(old, list) and all(isinstance(r, dict) and {"student", "lesson", "file", "exercises"} <= set(r)
                                          for r in old)):
        raise AlohamoraDataError(f"{path}: exists and is not a scores file of 'assignments grade'; choose another "
                                 "--json")
    return old


def _key(r: dict) -> tuple:
    return (r["student"], r["lesson"]) if r["lesson"] else (r["student"], r["file"])


def write_scores(path, results: list[Result]) -> str:
    """Write ``results`` to the JSON file ``path``, merged by (student, lesson) into the file if ``grade`` wrote it
    before (a new result replaces the old one); returns what it did, in words."""
    path = Path(path)
    old = read_scores(path)
    new = [asdict(r) for r in results]
    fresh = {_key(r): r for r in new}
    merged = [fresh.pop(_key(r), r) for r in old]
    replaced = len(new) - len(fresh)
    merged += list(fresh.values())
    write_text(path, json.dumps(merged, indent=2) + "\n")  # complete or not there: never half a grades file
    if not old:
        return f"wrote {path} ({len(merged)} results)"
    return (f"merged into {path}: {replaced} replaced, {len(fresh)} added, {len(old) - replaced} kept "
            f"({len(merged)} results)")



def table(results: list[Result]) -> str:
    """The score table: one line per exercise, a total per submitted notebook (no terminal escapes in it, whatever
    a file's name or a student's code said)."""
    from .outputs import clean_text

    lines = []
    for r in results:
        head = f"{r.student} · {r.lesson or '?'} · {Path(r.file).name}"
        hand = ""
        if r.manual_max:
            pending = (f" so far, {r.manual_pending:g} points of them pending (not graded yet, not lost)"
                       if r.manual_pending else "")
            hand = f"; by hand {r.manual_points or 0:g} / {r.manual_max:g}{pending}"
        lines.append(f"{head}: {r.auto_points:g} / {r.auto_max:g} autograded points"
                     + (f" ({100 * r.auto_points / r.auto_max:.0f} %)" if r.auto_max else "") + hand
                     + (f"; total {r.points:g} / {r.max_points:g}" if r.manual_max else ""))
        if r.reason:
            lines.append(f"  reason: {r.reason}")
        lines += [f"  note: {n}" for n in r.notes]
        width = max([len(e.id) for e in r.exercises] + [8])
        for e in r.exercises:
            pts = f"{'-' if e.points is None else f'{e.points:g}'} / {e.max_points:g}"
            why = f": {e.reason}" if e.reason and e.reason != r.reason else ""
            lines.append(f"  {e.id.removeprefix('test-'):<{width}}  {pts:>9}  {e.status}{why}")
    return clean_text("\n".join(lines))


