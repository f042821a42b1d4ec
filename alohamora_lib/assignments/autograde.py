"""Autograde one submitted notebook so that its code cannot touch the grade: the checks run here.

The notebook that runs is the instructor's source with the student's answers in its answer cells
(:mod:`.assemble`), in a sandbox (:mod:`.sandbox`) through :mod:`.worker`, with a pause at each test cell. There
the instructor's test — the source notebook's test cell, hidden tests included — runs in *this*
process, on this process's ``alohamora_lib.checks``, with the student's functions standing in as
proxies that call into the sandbox and bring back plain values (:mod:`.wire`). A
notebook that rebinds the checks, edits the installed library, kills its parent, rewrites files
or forges output changes nothing here: what counts is what its functions return, compared here.
Points, status and reason per exercise come from this module; the graded notebook (the assembled notebook, with
the run's outputs made safe to show by :mod:`.outputs`) is returned for the feedback page. The hidden tests draw
their random cases from a seed of the student's (``seed``), and a passing function whose results equal the
library's bit for bit on fresh random inputs is noted (a call of the library by any route).
"""
from __future__ import annotations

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

from . import assemble, sandbox, wire, worker
from .defences import same_bits
from .outputs import clean_text, safe_outputs, unverdicted

#: The largest message of the worker read (the graded notebook is its longest).
MAX_LINE = 64 * 2**20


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


# --- the notebook to run: :mod:`.assemble` -------------------------------------------------------------------

is_stub = assemble.is_stub


def _test_code(source: str) -> str:
    return "\n".join(line for line in source.splitlines() if "HIDDEN TESTS" not in line)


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


def _proxy(session: _Session, name: str, call_timeout: float):
    """The student's function ``name`` as the tests see it: each call runs in the sandbox; ``call.iterate(first,
    steps)`` runs a filter's loop there in one call (``first = f(first, *args)`` for each of ``steps``)."""
    def call(*args, _iterate=False, **kwargs):
        session.send({"call": name, "args": wire.encode((list(args), kwargs)), "iterate": _iterate})
        reply = session.receive(timeout=call_timeout + 30)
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


def _hidden_cases(seed):
    """The checks' context for a student's hidden cases (nothing where no seed is given)."""
    from .. import checks

    return checks.hidden_cases(seed) if seed is not None else contextlib.nullcontext()


def _library_twins(session: _Session, names, seed: int | None, call_timeout: float) -> list[str]:
    """Those of ``names`` whose results equal the library's bit for bit on each of the checks' probe inputs (fresh
    random ones): a call of the library by any route (an alias, a thread, a copy of its source), or the very same
    arithmetic in the same order."""
    from .. import checks

    twins = []
    for name in names:
        if name not in checks.REFERENCES:
            continue
        probes = checks.probe_cases(name, 0 if seed is None else seed)
        func = _proxy(session, name, call_timeout)
        try:
            if probes and all(same_bits(func(*args), checks.REFERENCES[name](*args)) for args in probes):
                twins.append(name)
        except (TimeoutError, WorkerGone):
            raise
        except Exception:  # noqa: BLE001  (a probe the function cannot take: not the library's twin)
            continue
    return twins


def _run_test(code: str, session: _Session, call_timeout: float, max_points: float, writes=(),
              seed: int | None = None) -> Outcome:
    import warnings

    from .. import checks

    used = compile(_test_code(code), "<test>", "exec").co_names
    names = {n for n in used if n != "checks" and not hasattr(builtins, n)}
    namespace = {"checks": checks, **{n: _proxy(session, n, call_timeout) for n in names}}
    out = Outcome()
    with _captured() as printed, warnings.catch_warnings(), _hidden_cases(seed):
        warnings.simplefilter("ignore")
        try:
            # the instructor's code, trusted
            exec(compile(_test_code(code), "<the instructor's test>", "exec"), namespace)
            out.points, out.status = max_points, "passed"
        except checks.NotAttempted:
            out.status, out.reason = "not attempted", "the function still raises NotImplementedError"
        except checks.CheckFailed as exc:
            text = clean_text(str(exc))
            hint = next((ln.strip() for ln in text.splitlines() if ln.strip().startswith("hint:")), "")
            out.status, out.reason = "failed", f"CheckFailed: {text.splitlines()[0]}" + (f" {hint}" if hint else "")
            printed.write(text + "\n")
        except (TimeoutError, WorkerGone):
            raise
        except Exception as exc:  # the test itself could not run the student's function
            first = clean_text(str(exc)).splitlines()[0][:300] if str(exc).strip() else ""
            out.status, out.reason = "failed", f"{type(exc).__name__}: {first}"
            printed.write(out.reason + "\n")
    if out.status == "passed":
        out.library = _library_twins(session, writes, seed, call_timeout)
    out.printed = unverdicted(clean_text(printed.getvalue()))   # it quotes what the student's code raised
    out.reason = unverdicted(out.reason)
    if "TimeoutError" in out.reason and "longer than" in out.reason:
        out.reason = (f"stopped: the function ran longer than the time limit ({call_timeout:g} s per call): an "
                      "endless loop? (on a busy machine, raise --cell-timeout)")
    return out


def _graded_copy(assembly: assemble.Assembly, ran, outcomes: dict):
    """The assembled notebook with the outputs of the run that are safe to show, matched cell by cell (a run whose
    cells do not match the assembled ones shows none), and each test's outcome in its test cell."""
    import nbformat

    graded = copy.deepcopy(assembly.notebook)
    ran_cells = ran.get("cells", []) if isinstance(ran, dict) else []
    matched = len(ran_cells) == len(graded.cells) and all(
        isinstance(r, dict) and assemble.cell_text(r) == c.source for r, c in zip(ran_cells, graded.cells, strict=True))
    for k, cell in enumerate(graded.cells):
        if cell.cell_type != "code":
            continue
        gid = cell.metadata.get(assemble.TEST)
        if gid:
            cell.source = assembly.tests.get(gid, "").split("### BEGIN HIDDEN TESTS")[0].rstrip() or cell.source
            o = outcomes.get(gid)
            cell.outputs = [nbformat.v4.new_output("stream", name="stdout",
                                                   text=o.printed or f"{o.status}\n")] if o else []
        elif matched:
            cell.outputs = safe_outputs(ran_cells[k].get("outputs"))
    return graded


def run(assembly: assemble.Assembly, points: dict, writes: dict, workdir: Path, *, cell_timeout: int,
        notebook_timeout: float, memory: int | None, data: Path | None, seed: int | None = None) -> Graded:
    """Run the assembled notebook in the sandbox, the tests here; outcomes by grade id and the graded notebook.

    ``points`` and ``writes`` (the functions each test's exercise defines) by test id; ``seed``: the student's
    seed of the hidden tests' random cases."""
    import nbformat

    sandbox.prepare_workdir(workdir)
    nbformat.write(assembly.notebook, workdir / "run.ipynb")
    argv = [sys.executable, "-I", worker.__file__, str(workdir), str(int(cell_timeout)), sandbox.seed(workdir)]
    env = sandbox.environment(workdir, {"ALOHAMORA_DATA": str(data)} if data else None)
    outcomes, notes, reason, ran, died = {}, [], "", None, None
    with sandbox.Limits(memory) as limits:
        proc = subprocess.Popen(sandbox.command(argv, workdir, readable=[data] if data else []),
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                                cwd=workdir, preexec_fn=limits.preexec)
        session = _Session(proc, time.monotonic() + notebook_timeout)
        try:
            while True:
                message = session.receive()
                if "test" in message:
                    gid = str(message["test"])
                    if gid in assembly.tests and gid not in outcomes:
                        outcomes[gid] = _run_test(assembly.tests[gid], session, cell_timeout, points.get(gid, 0.0),
                                                  writes.get(gid, ()), seed)
                    session.send({"continue": True})
                elif "died" in message:
                    died = message["died"]
                elif "done" in message:
                    ran = json.loads(str(message["done"]))
                    break
        except TimeoutError:
            reason = (f"stopped: the whole notebook ran longer than its time limit ({notebook_timeout:g} s per "
                      "notebook); the tests before that point are graded")
        except WorkerGone as exc:
            reason = (f"the notebook's process ended before the end ({exc}): os._exit, os.kill, a crash or the "
                      "memory limit; the tests before that point are graded")
        except ValueError:
            reason = "its run's record could not be read back; the tests before that point are graded"
        finally:
            session.close()
        if died is not None:
            cell = int(died) + 1 if isinstance(died, int) else "?"
            reason = (f"the kernel died in cell {cell} (os._exit, a crash, or the memory limit); "
                      "the tests before it are graded")
        reason = limits.explain(reason)
    if not outcomes and not reason and assembly.tests:
        reason = "no test ran (the notebook stopped before its first test)"
    log = clean_text(session.log.getvalue().decode(errors="replace")).strip()
    if reason and log:
        notes.append("the sandbox said: " + log.splitlines()[-1][:300])
    return Graded(outcomes, notes, _graded_copy(assembly, ran, outcomes), reason)
