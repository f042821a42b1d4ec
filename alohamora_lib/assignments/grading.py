"""``assignments grade``: every submission graded in its own sandbox, in parallel, one result per notebook.

For each (student, lesson) one submission is graded, chosen by a stated rule (:func:`choose`);
the others are named in its notes. What runs is the instructor's source notebook with the student's
answers in it (:mod:`.assemble`), by :mod:`.autograde` (the student's code in a sandbox, the checks
here) in a throw-away folder of its own, ``jobs`` at a time, with a time limit per cell, per call of
a graded function and per notebook, and limits of memory and processes. Each notebook is graded
under one guard: whatever goes wrong with it, it gets a result that says so, and the others are
graded; each result is kept as it finishes. The hidden tests draw their random cases from a seed
made of a course secret and the student's name (:func:`grading_secret`). The feedback page is the
graded run as HTML (nbconvert), with the score of each exercise beside its cell and a summary at the
top. nbgrader's gradebook is not used for grading: no submission can reach it.
"""
from __future__ import annotations

import hashlib
import hmac
import os
import secrets
import shutil
import tempfile
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict
from multiprocessing import get_context
from pathlib import Path

from ..errors import AlohamoraDataError
from . import assemble, autograde, cache, sandbox
from .course import (CELL_TIMEOUT, LESSONS, NOTEBOOK_TIMEOUT, SECRET, check_out_folder, graded_cells, require_nbgrader,
                     source_notebook)
from .feedback import write_feedback
from .scores import Exercise, Graded, Result, read_hand_grades, read_scores, write_scores
from .startup import skip_iri_parser
from .defences import library_names, notes
from .submissions import choose, find_submissions, lesson_of, read_submission

#: Bytes of memory (address space) the sandboxed notebook and its kernel may use.
MEMORY_LIMIT = 8 * 2**30
MISSING_ANSWER = "the answer cell is missing (deleted?)"

def _points(cells) -> dict:
    return {c["id"]: c["points"] for c in cells}


def _solutions(source_nb) -> dict:
    return {assemble.grade_id(c): c.source for c in source_nb.cells
            if assemble.nbgrader_meta(c).get("solution") and not assemble.nbgrader_meta(c).get("grade")}


def _exercises(result: Result, cells, run: autograde.Graded, assembly: assemble.Assembly,
               source_nb) -> None:  # noqa: C901  (one rule per outcome, in order)
    """Fill ``result``'s exercises from the outcomes and the answers (the hand grades come after: :func:`_hand`)."""
    answers, missing = assembly.answers, assembly.missing
    published, library = _solutions(source_nb), library_names(source_nb)
    for e, c in zip(result.exercises, cells, strict=True):
        if e.manual:
            if e.id in missing:
                e.status, e.reason, e.points = "not attempted", MISSING_ANSWER, 0.0
            elif e.id in assembly.markdown_answers:
                e.status, e.points = "to grade by hand", None
                e.reason = "answered in the markdown cell below its answer cell"
            elif autograde.is_stub(answers.get(e.id, "")):
                e.status, e.reason, e.points = "not attempted", "the answer cell is unchanged", 0.0
            else:
                e.status, e.points = "to grade by hand", None
            continue
        ex_id = e.id.replace("test-", "ex-", 1)
        outcome = run.outcomes.get(e.id)
        if ex_id in missing:
            e.status, e.reason, e.points = "failed", "its solution cell is missing from the submission (deleted?)", 0.0
        elif outcome is None:
            e.status, e.points = "failed", 0.0
            e.reason = f"not run: {run.reason}" if run.reason else "not run"
        else:
            e.status, e.reason, e.points = outcome.status, outcome.reason, outcome.points
            timed_out = _timed_out(run.notebook, ex_id)
            if e.status != "passed" and timed_out:
                e.reason = timed_out
        if e.status == "passed":
            answer = answers.get(ex_id, "")
            reason, note = notes(answer, c["writes"], library, list(outcome.library if outcome else []),
                                 published.get(ex_id))
            e.reason = reason or e.reason
            if note:
                result.notes.append(f"{ex_id}: {note}")
    result.totals()


def _timed_out(nb, grade_id: str) -> str:
    for cell in nb.cells:
        if assemble.grade_id(cell) == grade_id:
            for o in cell.get("outputs", []):
                if o.get("output_type") == "error" and o.get("ename") == "CellTimeoutError":
                    return "stopped: the solution cell ran longer than the time limit (an endless loop?)"
    return ""


def _grade_job(job: dict) -> tuple[dict, str | None]:
    """One submission, start to end (runs in a worker process): its result as a dict and its graded notebook.
    Whatever goes wrong, the result says so ("could not be graded: ...") and the other notebooks are not touched."""
    skip_iri_parser()  # a spawned process: nothing imported yet
    try:
        return _grade(job)
    except Exception as exc:  # noqa: BLE001  (one notebook's failure, of any kind, is that notebook's result)
        result = _result_of(job)
        where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        cause = f"{type(exc).__name__}: {str(exc).splitlines()[0][:200] if str(exc).strip() else ''}"
        _fail(result, f"could not be graded: {job['result']['file']}: {cause}"
                      + (f" (in {Path(where.filename).name}, line {where.lineno}: please report it)" if where else ""))
        return asdict(result), None
    finally:
        shutil.rmtree(job["workdir"], ignore_errors=True)


def _result_of(job: dict) -> Result:
    result = Result(**{k: v for k, v in job["result"].items() if k != "exercises"})
    result.exercises = [Exercise(**e) for e in job["result"]["exercises"]]
    return result


def _fail(result: Result, reason: str) -> None:
    """Every exercise of ``result`` 0 points, for ``reason``."""
    result.reason = reason
    for e in result.exercises:
        e.status, e.reason, e.points = "failed", reason, 0.0
    result.totals()


def student_seed(secret: str, student: str, lesson: str | None) -> int:
    """The seed of one student's hidden test cases in one lesson: the course secret's HMAC of both names (64 bits)."""
    digest = hmac.new(secret.encode(), f"{student}\0{lesson}".encode(), hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big")


def _grade(job: dict) -> tuple[dict, str]:
    import json

    import nbformat

    result = _result_of(job)
    source_nb = nbformat.read(job["source"], as_version=4)
    assembly = assemble.assemble(source_nb, json.loads(job["notebook"]))
    assemble.prune(assembly)  # the cells that only show (figures, animations) are not run
    cells = job["cells"]
    writes = {c["id"]: c["writes"] for c in cells}
    seed = student_seed(job["secret"], result.student, result.lesson) if job.get("secret") else None
    run = autograde.run(assembly, _points(cells), writes, Path(job["workdir"]), cell_timeout=job["cell_timeout"],
                        notebook_timeout=job["notebook_timeout"], memory=job["memory"],
                        data=Path(job["data"]) if job["data"] else None, seed=seed)
    graded_nb = run.notebook
    result.reason = run.reason
    result.notes += assembly.notes + run.notes
    _exercises(result, cells, run, assembly, source_nb)
    explained = {x for e in result.exercises if e.status == "failed" for x in (e.id, e.id.replace("test-", "ex-", 1))}
    for number, cell in enumerate(graded_nb.cells, start=1):
        gid = assemble.grade_id(cell)
        if cell.cell_type == "code" and gid not in explained and any(
                o.get("ename") == "CellTimeoutError" for o in cell.get("outputs", [])):
            result.notes.append(f"cell {number}{f' ({gid})' if gid else ''} was stopped by the time limit "
                                f"({job['cell_timeout']} s per cell); the cells after it ran on")
    result.clean()
    return asdict(result), nbformat.writes(graded_nb)


def _hand(r: Result, hand: dict) -> None:
    """Put the hand grades ``{(student, lesson, grade_id): (points, comment)}`` into a graded result (a deleted
    answer cell stays 0), and its totals."""
    for e in r.exercises:
        if e.manual and e.reason != MISSING_ANSWER and (r.student, r.lesson, e.id) in hand:
            (e.points, e.reason), e.status = hand[(r.student, r.lesson, e.id)], "graded by hand"
    r.totals()


def grade(target, json_out=None, feedback=None, cell_timeout: int = CELL_TIMEOUT,
          notebook_timeout: int = NOTEBOOK_TIMEOUT, course=None, hand_grades=None, jobs: int | None = None,
          memory: int | None = None, rerun: bool = False) -> Graded:
    """Autograde one submitted notebook or a folder of them; returns one :class:`Result` per (student, lesson).

    ``feedback``: a folder for the HTML feedback, ``<student>/<lesson>.html``. ``course``: an instructor's
    course folder whose ``source/`` (points, tests) is graded against, instead of the repository's
    ``notebooks/``. ``hand_grades``: a CSV of hand grades (:func:`read_hand_grades`). ``json_out``: merged
    into a scores file it wrote before; a notebook graded into it before and unchanged since is not run again
    (:mod:`.cache`; ``rerun``: run every notebook). ``jobs``: notebooks graded at once (default: the machine's
    cores). Time limits in s, ``memory`` in bytes per notebook (default :data:`MEMORY_LIMIT`; 0: none).
    """
    from ..data import resolve_root

    skip_iri_parser()
    require_nbgrader()
    target = Path(target)
    course = _check_places(target, json_out, feedback, course, hand_grades)
    cells = {lesson: graded_cells(lesson, course) if course is None or (course / "source" / lesson).is_dir()
             else [] for lesson in LESSONS}
    hand = read_hand_grades(hand_grades, cells) if hand_grades is not None else {}
    results = Graded()
    results.messages += _isolation_warning()
    groups = _groups(target, cells)
    tmp = Path(tempfile.mkdtemp(prefix="alohamora-run-"))
    kept = cache.folder(json_out) if json_out is not None else None
    data = resolve_root(report=False)
    settings = {"cell_timeout": int(cell_timeout), "notebook_timeout": float(notebook_timeout),
                "memory": MEMORY_LIMIT if memory is None else memory or None,
                "data": str(data.path), "secret": grading_secret(course, kept)}
    try:
        if groups:
            sandbox.check_start(tmp / "start")
        pending, queued = _queue(groups, cells, course, tmp, settings, str(data), results)
        done = _run_kept(queued, jobs, kept, not rerun, results.messages)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for (r, also), outcome in zip(pending, done, strict=True):
        _merge(r, also, outcome, hand)
    for r in results:
        r.clean()
    results.messages += _unused_hand_grades(hand, results, hand_grades)
    if json_out is not None:  # the scores first: no page can keep them from being written
        results.messages.append(write_scores(json_out, results))
    if feedback is not None:
        from ..files import claimed_folder
        from .course import MARKER

        with claimed_folder(Path(feedback), MARKER, "assignments"):  # the one output guard: its lock held
            results.messages += write_feedback(results, Path(feedback))
        if json_out is not None:  # the pages' paths, now that they exist
            write_scores(json_out, results)
    return results


def grading_secret(course: Path | None, kept: Path | None) -> str:
    """The secret of the hidden tests' seeds: the course folder's :data:`SECRET` (made at ``assignments build``, or
    here where an older course folder has none), else one kept beside the scores file's results, else one for this
    run only. It never enters a sandbox, the release or the repository."""
    folder = course if course is not None else kept
    if folder is None:
        return secrets.token_hex(32)
    path = Path(folder) / SECRET
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as f:
            f.write(secrets.token_hex(32) + "\n")
    text = path.read_text().strip()
    if len(text) < 32:
        raise AlohamoraDataError(f"{path}: not a grading secret (too short); delete it to make a new one")
    return text


def _check_places(target: Path, json_out, feedback, course, hand_grades) -> Path | None:
    """Refuse outputs onto an input or into a data folder, a foreign scores file and a folder that is not a course,
    before anything runs; the course folder as a Path (or None)."""
    from ..data import resolve_root
    from ..files import validate_output_place

    inputs = [target, hand_grades]
    roots = [resolve_root(report=False).path, target if target.is_dir() else None]
    if feedback is not None:
        validate_output_place(Path(feedback), inputs=inputs, roots=roots)
        check_out_folder(Path(feedback))
        if Path(feedback).is_dir():
            from ..files import FolderLock

            with FolderLock(Path(feedback)):  # another run writing there: refused now, not after the grading
                pass
    if json_out is not None:
        validate_output_place(Path(json_out), inputs=inputs, roots=roots)
        read_scores(Path(json_out))  # refuse a foreign file before grading, not after
    if course is None:
        return None
    course = Path(course)
    if not (course / "source").is_dir():
        raise AlohamoraDataError(f"{course}: not a course folder (it has no source/); "
                                 "make one with 'assignments build --out'")
    return course


def _isolation_warning() -> list[str]:
    if sandbox.isolation() == "bubblewrap":
        return []
    return ["warning: bubblewrap is not installed or cannot run here: the notebooks ran "
            + ("as the user nobody, with the rest of the machine visible" if sandbox.isolation() == "nobody" else
               "with your rights: a notebook could read or change your files") + " (apt-get install bubblewrap)"]


def _groups(target: Path, cells: dict) -> dict:
    """The submissions read, by (student, lesson): ``[(path, notebook or None, problem), ...]``."""
    groups: dict = {}
    for student, path in find_submissions(target):
        nb, problem = read_submission(path)
        lesson = lesson_of(nb, path, cells)
        groups.setdefault((student, lesson if nb is not None or lesson else str(path)), []).append((path, nb, problem))
    return groups


def _queue(groups: dict, cells: dict, course, tmp: Path, settings: dict, data: str,
           results: Graded) -> tuple[list, list]:
    """One :class:`Result` per (student, lesson) appended to ``results``; those that cannot run are scored 0 with
    their reason here. Returns ``[(result, notes on the other submissions), ...]`` and the jobs that run them."""
    import json

    pending, queued = [], []
    for (student, _), found in groups.items():
        pick, rule = choose([(p, nb) for p, nb, _ in found])
        path, nb, problem = found[pick]
        lesson = lesson_of(nb, path, cells)
        result = Result(student=student, lesson=lesson, file=str(path), data=data)
        result.notes = [f"also submitted, not graded: {other} (one submission per student and lesson is graded: "
                        f"{rule})" for k, (other, _, _) in enumerate(found) if k != pick]
        results.append(result)
        if nb is not None and lesson is None:
            problem = "not one of the graded lessons (no graded cells of lessons 01-05 or 09, no lesson file name)"
        try:
            if lesson is not None:
                if not cells[lesson]:
                    source_notebook(lesson, course)  # the course folder has no source of this lesson: say so
                result.exercises = [Exercise(c["id"], c["points"], manual=c["manual"]) for c in cells[lesson]]
            if problem:
                _fail(result, problem)
                continue
            job = {"result": asdict(result), "notebook": json.dumps(nb), "source": str(source_notebook(lesson, course)),
                   "cells": cells[lesson], "workdir": str(tmp / f"{len(queued):05d}"), **settings}
        except Exception as exc:  # noqa: BLE001  (this notebook cannot be queued: said, the others go on)
            _fail(result, f"could not be graded: {path}: {type(exc).__name__}: {str(exc)[:200]}")
            continue
        job["result"]["notes"] = []
        queued.append(job)
        pending.append((result, result.notes))
    return pending, queued


def _merge(r: Result, also: list, outcome: tuple, hand: dict) -> None:
    """Put a job's ``(result fields, graded notebook)`` into its result, the notes on other submissions first."""
    fields, graded_nb = outcome
    file = r.file
    r.__dict__.update(Result(**{k: v for k, v in fields.items() if k != "exercises"}).__dict__)
    r.file = file  # a kept result was maybe graded from another folder
    r.exercises = [Exercise(**e) for e in fields["exercises"]]
    r.notes = list(also) + r.notes
    r.graded_notebook = graded_nb
    _hand(r, hand)


def _unused_hand_grades(hand: dict, results: Graded, hand_grades) -> list[str]:
    graded = {(r.student, r.lesson) for r in results}
    unused = sorted({(student, lesson) for student, lesson, _ in hand} - graded)
    if not unused:
        return []
    listed = ", ".join(f"{student} {lesson}" for student, lesson in unused)
    return [f"warning: {hand_grades}: hand grades for {listed} match no submission graded here "
            "(a typo in the student's name?); they were not used"]


def _run_kept(queued: list[dict], jobs: int | None, kept: Path | None, reuse: bool, messages: list) -> list:
    """Each job's ``(result fields, graded notebook)``: kept in ``kept`` from an earlier run of the same job (if
    ``reuse``), or run and kept there as soon as it ends cleanly. ``kept`` None: run them all, keep nothing."""
    keys = [cache.fingerprint(job) for job in queued] if kept is not None else [None] * len(queued)
    done = [cache.load(kept, key) if key and reuse else None for key in keys]
    todo = [k for k, d in enumerate(done) if d is None]
    for k, outcome in _run_jobs({k: queued[k] for k in todo}, jobs):
        done[k] = outcome
        if kept is not None and outcome[1] is not None:
            try:
                cache.store(kept, keys[k], *outcome)
            except OSError as exc:
                messages.append(f"warning: {kept}: a result could not be kept ({exc.strerror or exc})")
    if kept is not None and len(todo) < len(queued):
        messages.append(f"{len(queued) - len(todo)} of {len(queued)} notebooks were not run again: graded before "
                        f"and unchanged since (kept in {kept}; --rerun runs them)")
    return done


def _run_jobs(queued: dict, jobs: int | None):
    """``(key, outcome)`` of each of ``queued`` (``{key: job}``) as it finishes; ``jobs`` at a time, the
    longest-looking first (the lesson with the most code), so that no long notebook is left running alone at the
    end. A job whose worker process is lost gets its own "could not be graded" result."""
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(queued) or 1))
    if jobs == 1:
        for k, job in queued.items():
            yield k, _grade_job(job)
        return
    sizes = {source: _code_size(source) for source in {job["source"] for job in queued.values()}}
    order = sorted(queued, key=lambda k: -sizes[queued[k]["source"]])
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(_grade_job, queued[k]): k for k in order}
        for future in as_completed(futures):
            k = futures[future]
            try:
                yield k, future.result()
            except Exception as exc:  # noqa: BLE001  (the grading process itself died: this notebook says so)
                result = _result_of(queued[k])
                _fail(result, f"could not be graded: {queued[k]['result']['file']}: the grading process was lost "
                              f"({type(exc).__name__}); grade it again")
                yield k, (asdict(result), None)


def _code_size(source: str) -> int:
    """Characters of code in a source notebook: how long it runs, roughly."""
    import nbformat

    return sum(len(c.source) for c in nbformat.read(source, as_version=4).cells if c.cell_type == "code")
