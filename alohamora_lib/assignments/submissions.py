"""Finding the submitted notebooks: whose, which lesson, readable or not, and which one to grade."""
from __future__ import annotations

import re
from pathlib import Path

from ..errors import AlohamoraDataError
from .course import LESSONS

def lesson_in_name(stem: str) -> str | None:
    """The lesson a file name names: ``01-raw-to-physical``, ``alice_01-raw-to-physical``, or ``01...``."""
    return (next((lesson for lesson in LESSONS if lesson in stem), None)
            or next((lesson for lesson in LESSONS if stem.startswith(lesson[:2])), None))


def split_name(stem: str) -> tuple[str, str] | None:
    """``(student, lesson)`` of an LMS file name, else None: ``<student>_<lesson>`` or ``<student>-<lesson>``,
    also with the numeric ids Canvas puts after the name (``lee_48213_991234_<lesson>``) and its ``-1`` after
    a resubmitted file's name, and a copy's ``-Copy1`` (JupyterLab) or `` (1)`` (a browser's second download)."""
    for lesson in LESSONS:
        m = re.fullmatch(rf"(.+?)(?:[_-]\d+)*[_-]{re.escape(lesson)}(?:-\d+)?(?:-Copy\d+| ?\(\d+\))?", stem)
        if m:
            return student_id(m.group(1)), lesson
    return None


def lesson_of(nb, path: Path, cells: dict) -> str | None:
    """Which lesson a submission is: by its graded cells' ids, else (or if unreadable) by its file name."""
    from .assemble import grade_id

    found = nb.get("cells") if isinstance(nb, dict) else None
    ids = {grade_id(c) for c in found if isinstance(c, dict)} - {None} if isinstance(found, list) else set()
    best = max(LESSONS, key=lambda lesson: len(ids & {c["id"] for c in cells[lesson]}))
    if ids & {c["id"] for c in cells[best]}:
        return best
    return lesson_in_name(path.stem)


def student_id(text: str) -> str:
    """A student's name as an id: its letters and digits in any script kept (Müller and Möller stay two students),
    anything else one ``_``; terminal escapes and other control characters never survive."""
    import unicodedata

    text = unicodedata.normalize("NFC", text)
    return re.sub(r"[^\w-]+", "_", text).strip("_") or "student"


def find_submissions(target: Path) -> list[tuple[str, Path]]:
    """``(student, notebook)`` pairs: a single file (student = the ``<student>`` of ``<student>_<lesson>.ipynb``,
    else its folder), or every ``.ipynb`` under a folder (student = its subfolder; for files directly in the
    folder, the ``<student>`` of ``<student>_<lesson>.ipynb`` or ``<student>-<lesson>.ipynb``, else the name)."""
    if target.is_file():
        split = split_name(target.stem)
        return [(split[0] if split else student_id(target.resolve().parent.name), target)]
    if not target.is_dir():
        raise AlohamoraDataError(f"{target}: no such file or folder")
    found = sorted(p for p in target.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not found:
        raise AlohamoraDataError(f"{target}: holds no .ipynb submissions")
    pairs = []
    for p in found:
        rel = p.relative_to(target)
        if len(rel.parts) > 1:
            pairs.append((student_id(rel.parts[0]), p))
        else:
            split = split_name(p.stem)
            pairs.append((split[0] if split else student_id(p.stem), p))
    return pairs


#: The largest notebook read, bytes (a lesson's with its figures and clips is a few MB), its most cells (a lesson has
#: about 60) and the most characters of text in them: a submission past these is refused, said in its reason.
MAX_NOTEBOOK = 40 * 2**20
MAX_CELLS = 2_000
MAX_TEXT = 2 * 2**20
#: The most JSON objects in a notebook read (a lesson's has a few thousand, widget states included).
MAX_OBJECTS = 200_000


def read_submission(path: Path):
    """The notebook's cells as grading reads them (:func:`_answers_only`), or the reason it cannot be graded (one line).

    Only the cells' types, texts and grade ids are read (:mod:`.assemble`), so a notebook that nbformat would
    call invalid (odd metadata, a cell of an unknown type) is still graded; an old format is converted."""
    import json

    from ..files import input_problem, read_input_bytes

    problem = input_problem(path)
    if problem:
        return None, f"{problem}: skipped, not graded"
    try:
        raw = read_input_bytes(path, "a notebook (.ipynb)", MAX_NOTEBOOK)
        if raw.count(b"{") > MAX_OBJECTS:  # millions of tiny objects cost gigabytes to parse: refused unparsed
            return None, f"not a notebook to grade (over {MAX_OBJECTS:,} JSON objects in it)"
        nb = json.loads(raw.decode("utf-8"))
    except AlohamoraDataError as exc:
        return None, str(exc).removeprefix(f"{path}: ")
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        return None, f"not a readable notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    if isinstance(nb, dict) and nb.get("nbformat") != 4 and "worksheets" in nb:
        try:
            import nbformat

            nb = json.loads(nbformat.writes(nbformat.reads(json.dumps(nb), as_version=4)))
        except Exception as exc:  # noqa: BLE001  (an old notebook that does not convert)
            return None, f"not a readable notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        return None, "not a notebook (no list of cells in it)"
    return _answers_only(nb)


def _answers_only(nb: dict):
    """What grading reads of a notebook, and no more (its outputs dropped, so that a class's submissions do not
    all sit in memory): each cell's type, text and grade id; or the reason it is too large to grade."""
    from .assemble import cell_text, grade_id

    cells = [c for c in nb["cells"] if isinstance(c, dict)]
    if len(cells) > MAX_CELLS:
        return None, f"too many cells ({len(cells):,}; a lesson has about 60, at most {MAX_CELLS:,} are read)"
    kept = [{"cell_type": c.get("cell_type") if isinstance(c.get("cell_type"), str) else "",
             "source": cell_text(c), "metadata": {"nbgrader": {"grade_id": grade_id(c)}} if grade_id(c) else {}}
            for c in cells]
    text = sum(len(c["source"]) for c in kept)
    if text > MAX_TEXT:
        return None, f"too much text in its cells ({text:,} characters; at most {MAX_TEXT:,} are read)"
    return {"cells": kept}, ""


COPY = re.compile(r"-Copy\d+$")


def choose(candidates: list[tuple[Path, object]]) -> tuple[int, str]:
    """Which of one student's submissions of one lesson is graded, and the rule in words.

    ``candidates``: ``(path, notebook or None)``. The rule: a readable notebook before an unreadable
    one, a file not named like JupyterLab's ``-Copy1`` before a copy, then the latest modified.
    """
    def key(i):
        path, nb = candidates[i]
        return (nb is not None, not COPY.search(path.stem), path.stat().st_mtime if path.exists() else 0.0, str(path))
    best = max(range(len(candidates)), key=key)
    return best, "a readable notebook first, then one not named -Copy1, then the latest modified"


