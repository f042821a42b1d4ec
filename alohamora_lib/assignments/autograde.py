"""Autograde one submitted notebook so that its code cannot touch the grade: the checks run here.

The student's notebook runs in a sandbox (:mod:`.sandbox`) through
:mod:`.worker`: the instructor's locked cells (imports, fallbacks) restored
from the source notebook, the student's answers as written, and at each test cell a pause. There
the instructor's test — the source notebook's test cell, hidden tests included — runs in *this*
process, on this process's ``alohamora_lib.checks``, with the student's functions standing in as
proxies that call into the sandbox and bring back plain values (:mod:`.wire`). A
notebook that rebinds the checks, edits the installed library, kills its parent, rewrites files
or forges output changes nothing here: what counts is what its functions return, compared here.
Points, status and reason per exercise come from this module; the graded notebook (outputs of
the student's cells, and each test's outcome in its test cell) is returned for the feedback page.
"""
from __future__ import annotations

import ast
import builtins
import contextlib
import copy
import io
import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import sandbox, wire, worker

#: The largest message of the worker read (the graded notebook is its longest).
MAX_LINE = 64 * 2**20
STUB_LINES = {"raise NotImplementedError()", "YOUR ANSWER HERE"}


@dataclass
class Outcome:
    """One exercise's autograded outcome: ``points``, ``status``, ``reason`` and what the test printed."""

    points: float = 0.0
    status: str = "not graded"
    reason: str = ""
    printed: str = ""
    library: list[str] = field(default_factory=list)


@dataclass
class Graded:
    """A submission's outcomes by grade id, notes, and the graded notebook (outputs and test outcomes)."""

    outcomes: dict
    notes: list[str]
    notebook: object
    reason: str = ""


# --- the notebook to run -----------------------------------------------------------------------------------

def _meta(cell) -> dict:
    return cell.metadata.get("nbgrader", {}) if "metadata" in cell else {}


def _test_code(source: str) -> str:
    return "\n".join(line for line in source.splitlines() if "HIDDEN TESTS" not in line)


def is_stub(code: str) -> bool:
    """Whether an answer cell is still the release's stub (only comments, the stub line, blank lines)."""
    lines = [line.split("#")[0].strip() for line in code.splitlines()]
    return all(not line or line in STUB_LINES for line in lines)


def prepare(source_nb, submitted_nb):
    """The notebook the sandbox runs, and ``(tests, missing)``.

    Cells the source notebook knows by grade id take their metadata from it (so a student's edit
    to ``solution``, ``points`` or ``locked`` counts for nothing); locked cells take its text too;
    test cells become pauses (``metadata.alohamora_test``) whose code, hidden tests included, is in
    ``tests``; a source cell missing from the submission is put back where it belongs, and a
    missing answer's grade id is in ``missing``.
    """
    import nbformat

    source = [c for c in source_nb.cells if _meta(c).get("grade_id")]
    by_id = {_meta(c)["grade_id"]: c for c in source}
    run = copy.deepcopy(submitted_nb)
    placed, cells = set(), []
    for cell in run.cells:
        gid = _meta(cell).get("grade_id")
        if gid in by_id and gid not in placed:
            placed.add(gid)
            cells.append(_from_source(cell, by_id[gid]))
        else:
            cell.metadata.pop("nbgrader", None)
            cell.metadata.pop("alohamora_test", None)
            cells.append(cell)
    missing = []
    for k, src in enumerate(source):  # put back what was deleted, after its predecessor in the source
        gid = _meta(src)["grade_id"]
        if gid in placed:
            continue
        if _meta(src).get("solution"):
            missing.append(gid)
            continue
        before = {_meta(s)["grade_id"] for s in source[:k]}
        at = max((i + 1 for i, c in enumerate(cells) if c.metadata.get("nbgrader", {}).get("grade_id") in before),
                 default=0)
        cells.insert(at, _from_source(copy.deepcopy(src), src))
        placed.add(gid)
    run.cells = cells
    tests = {_meta(c)["grade_id"]: c.source for c in source
             if _meta(c).get("grade") and not _meta(c).get("solution")}
    nbformat.validate(run)
    return run, tests, missing


def _from_source(cell, src):
    meta = copy.deepcopy(dict(_meta(src)))
    cell.metadata["nbgrader"] = meta
    if meta.get("grade") and not meta.get("solution"):  # a test: the grader runs it, the notebook pauses
        cell.cell_type, cell.source = "code", f"# the grader runs the test {meta['grade_id']} here"
        cell.metadata["alohamora_test"] = meta["grade_id"]
        cell.setdefault("outputs", [])
        cell.setdefault("execution_count", None)
    elif meta.get("locked"):
        cell.source = src.source
    if src.cell_type != cell.cell_type and not cell.metadata.get("alohamora_test"):
        cell.cell_type = src.cell_type
        if src.cell_type == "code":
            cell.setdefault("outputs", [])
            cell.setdefault("execution_count", None)
        else:
            cell.pop("outputs", None)
            cell.pop("execution_count", None)
    return cell


# --- the session with the sandboxed notebook ----------------------------------------------------------------

class WorkerGone(RuntimeError):
    """The sandboxed notebook's process ended or broke the protocol."""


class _Session:
    def __init__(self, proc, deadline: float):
        self.proc, self.deadline, self.lines = proc, deadline, queue.Queue()
        self.log = io.BytesIO()
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=self._drain, daemon=True).start()

    def _read(self):
        try:
            while True:
                line = self.proc.stdout.readline(MAX_LINE)
                if not line:
                    break
                if not line.endswith(b"\n"):
                    self.lines.put(ValueError(f"a message of over {MAX_LINE // 2**20} MB"))
                    break
                self.lines.put(line)
        finally:
            self.lines.put(None)

    def _drain(self):
        for chunk in iter(lambda: self.proc.stderr.read(65536), b""):
            if self.log.tell() < 2**20:
                self.log.write(chunk)

    def receive(self, timeout: float | None = None) -> dict:
        wait = self.deadline - time.monotonic() if timeout is None else min(timeout, self.deadline - time.monotonic())
        try:
            line = self.lines.get(timeout=max(wait, 0.01))
        except queue.Empty:
            raise TimeoutError("the notebook ran longer than its time limit") from None
        if line is None:
            raise WorkerGone("its process ended")
        if isinstance(line, Exception):
            raise WorkerGone(str(line))
        try:
            message = json.loads(line)
        except ValueError:
            raise WorkerGone("it broke the grader's protocol") from None
        if not isinstance(message, dict):
            raise WorkerGone("it broke the grader's protocol")
        return message

    def send(self, message: dict) -> None:
        try:
            self.proc.stdin.write((json.dumps(message) + "\n").encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            raise WorkerGone("its process ended") from None

    def close(self) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait()
        for stream in (self.proc.stdin, self.proc.stdout, self.proc.stderr):
            with contextlib.suppress(OSError):
                stream.close()


class StudentError(Exception):
    """What a student's function raised in the sandbox (its type's name in ``kind``)."""


def _student_exception(kind: str, message: str) -> Exception:
    if kind == "NotImplementedError":
        return NotImplementedError(message)
    name = kind if re.fullmatch(r"[A-Za-z_]\w{0,60}", kind or "") else "Error"
    return type(name, (StudentError,), {})(message)


def _proxy(session: _Session, name: str, library: list, call_timeout: float):
    """The student's function ``name`` as the tests see it: each call runs in the sandbox; ``call.iterate(first,
    steps)`` runs a filter's loop there in one call (``first = f(first, *args)`` for each of ``steps``)."""
    def call(*args, _iterate=False, **kwargs):
        session.send({"call": name, "args": wire.encode((list(args), kwargs)), "iterate": _iterate})
        reply = session.receive(timeout=call_timeout + 30)
        library.extend(n for n in reply.get("library", []) if isinstance(n, str) and n not in library)
        if "error" in reply:
            kind, message = (list(reply["error"]) + ["", ""])[:2]
            raise _student_exception(str(kind), str(message)[:2000])
        try:
            return wire.decode(reply.get("ok", "null"))
        except wire.WireError as exc:
            raise StudentError(f"it returned {exc}") from None
    call.__name__ = call.__qualname__ = name
    call.iterate = lambda first, steps: call(first, list(steps), _iterate=True)
    return call


class _ThreadStdout(io.TextIOBase):
    """``sys.stdout`` that sends each grading thread's prints to its own buffer."""

    local = threading.local()

    def __init__(self, fallback):
        self.fallback = fallback

    def write(self, text):
        buf = getattr(self.local, "buffer", None)
        return (buf if buf is not None else self.fallback).write(text)

    def flush(self):
        self.fallback.flush()


_STDOUT_LOCK = threading.Lock()


@contextlib.contextmanager
def _captured():
    with _STDOUT_LOCK:
        if not isinstance(sys.stdout, _ThreadStdout):
            sys.stdout = _ThreadStdout(sys.stdout)
    _ThreadStdout.local.buffer = buf = io.StringIO()
    try:
        yield buf
    finally:
        _ThreadStdout.local.buffer = None


def _run_test(code: str, session: _Session, call_timeout: float, max_points: float) -> Outcome:
    import warnings

    from .. import checks

    library: list[str] = []
    names = {n for n in compile(_test_code(code), "<test>", "exec").co_names if n != "checks" and not hasattr(builtins, n)}
    namespace = {"checks": checks, **{n: _proxy(session, n, library, call_timeout) for n in names}}
    out = Outcome(library=library)
    with _captured() as printed, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            exec(compile(_test_code(code), "<the instructor's test>", "exec"), namespace)  # the instructor's code, trusted
            out.points, out.status = max_points, "passed"
        except checks.NotAttempted:
            out.status, out.reason = "not attempted", "the function still raises NotImplementedError"
        except checks.CheckFailed as exc:
            text = str(exc)
            hint = next((ln.strip() for ln in text.splitlines() if ln.strip().startswith("hint:")), "")
            out.status, out.reason = "failed", f"CheckFailed: {text.splitlines()[0]}" + (f" {hint}" if hint else "")
            printed.write(text + "\n")
        except (TimeoutError, WorkerGone):
            raise
        except Exception as exc:  # the test itself could not run the student's function
            out.status, out.reason = "failed", f"{type(exc).__name__}: {str(exc).splitlines()[0][:300] if str(exc) else ''}"
            printed.write(out.reason + "\n")
    out.printed = printed.getvalue()
    if "TimeoutError" in out.reason and "longer than" in out.reason:
        out.reason = (f"stopped: the function ran longer than the time limit ({call_timeout:g} s per call): an "
                      "endless loop? (on a busy machine, raise --cell-timeout)")
    return out


def run(run_nb, tests: dict, points: dict, workdir: Path, *, cell_timeout: int, notebook_timeout: float,
        memory: int | None, data: Path | None, hide=()) -> Graded:
    """Run the prepared notebook in the sandbox, the tests here; outcomes by grade id and the graded notebook."""
    import nbformat

    sandbox.prepare_workdir(workdir)
    nbformat.write(run_nb, workdir / "run.ipynb")
    argv = [sys.executable, "-I", worker.__file__, str(workdir), str(int(cell_timeout))]
    env = sandbox.environment(workdir, {"ALOHAMORA_DATA": str(data)} if data else None)
    proc = subprocess.Popen(sandbox.command(argv, workdir, hide=hide, readable=[data] if data else []),
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            cwd=workdir, preexec_fn=sandbox.limits(memory))
    session = _Session(proc, time.monotonic() + notebook_timeout)
    outcomes, notes, reason, graded_nb, died = {}, [], "", None, None
    try:
        while True:
            message = session.receive()
            if "test" in message:
                gid = str(message["test"])
                if gid in tests and gid not in outcomes:
                    outcomes[gid] = _run_test(tests[gid], session, cell_timeout, points.get(gid, 0.0))
                session.send({"continue": True})
            elif "died" in message:
                died = message["died"]
            elif "done" in message:
                graded_nb = nbformat.reads(str(message["done"]), as_version=4)
                break
    except TimeoutError:
        reason = (f"stopped: the whole notebook ran longer than its time limit ({notebook_timeout:g} s per notebook)"
                  "; the tests before that point are graded")
    except WorkerGone as exc:
        reason = (f"the notebook's process ended before the end ({exc}): os._exit, os.kill, a crash or the memory "
                  "limit; the tests before that point are graded")
    except Exception as exc:  # a malformed graded notebook: the outcomes stand, the copy is the one sent
        reason = f"its graded copy could not be read back ({type(exc).__name__})"
    finally:
        session.close()
    if died is not None:
        cell = int(died) + 1 if isinstance(died, int) else "?"
        reason = (f"the kernel died in cell {cell} (os._exit, a crash, or the memory limit); "
                  "the tests before it are graded")
    if graded_nb is None:
        graded_nb = run_nb
    if not outcomes and not reason and tests:
        reason = "no test ran (the notebook stopped before its first test)"
    log = session.log.getvalue().decode(errors="replace").strip()
    if reason and log:
        notes.append("the sandbox said: " + log.splitlines()[-1][:300])
    return Graded(outcomes, notes, graded_nb, reason)


# --- flags ------------------------------------------------------------------------------------------------

def _normalised(code: str) -> str | None:
    """The solution's syntax tree without docstrings, comments or layout (None if it does not parse)."""
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return None
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and \
                isinstance(getattr(body[0], "value", None), ast.Constant) and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False)


#: Statements in a published solution's longest function below which matching it says nothing: any correct
#: student writes ``return tau / (tau + dt)`` the same way.
MIN_FLAGGED_STATEMENTS = 3


def _longest_body(code: str) -> int:
    """Statements (its docstring left out) in the longest function body of ``code``; 0 if it does not parse."""
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return 0
    bodies = [[s for s in f.body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))]
              for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))]
    return max((len(b) for b in bodies), default=0)


def matches_published(submitted: str, solution: str) -> bool:
    """Whether a solution cell is the published solution, but for comments, docstrings and layout (solutions of
    fewer than :data:`MIN_FLAGGED_STATEMENTS` statements a function are never flagged: every correct one is alike)."""
    a, b = _normalised(submitted), _normalised(solution)
    return (a is not None and a == b and not is_stub(submitted)
            and _longest_body(solution) >= MIN_FLAGGED_STATEMENTS)
