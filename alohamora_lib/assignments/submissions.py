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
    ids = {c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells} - {None} if nb is not None else set()
    best = max(LESSONS, key=lambda lesson: len(ids & {c["id"] for c in cells[lesson]}))
    if ids & {c["id"] for c in cells[best]}:
        return best
    return lesson_in_name(path.stem)


def student_id(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text).strip("_") or "student"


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


#: The largest notebook read, bytes (a lesson's with its figures is a few MB).
MAX_NOTEBOOK = 200 * 2**20


def read_submission(path: Path):
    """The notebook, or the reason it cannot be graded (one line)."""
    import nbformat

    from ..files import input_problem, read_input_bytes

    problem = input_problem(path)
    if problem:
        return None, f"{problem}: skipped, not graded"
    try:
        nb = nbformat.reads(read_input_bytes(path, "a notebook (.ipynb)", MAX_NOTEBOOK).decode("utf-8"), as_version=4)
    except AlohamoraDataError as exc:
        return None, str(exc).removeprefix(f"{path}: ")
    except Exception as exc:  # not JSON, not a notebook, unreadable: all one answer
        return None, f"not a readable notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    try:
        nbformat.validate(nb)
    except nbformat.ValidationError as exc:
        return None, f"not a valid notebook ({str(exc).splitlines()[0][:120]})"
    return nb, ""


def _first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


def library_call(code: str, writes: list[str]) -> str | None:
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


