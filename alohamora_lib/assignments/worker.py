"""The part of grading that runs inside the sandbox, beside the student's kernel: it decides nothing.

``python -I worker.py WORKDIR CELL_TIMEOUT [SEED]`` (run by its path, so that it does not import the library
and its NumPy and SciPy: a second of CPU per notebook the kernel pays anyway) runs ``SEED/run.ipynb`` (the
grader's read-only copy; ``SEED`` defaults to ``WORKDIR``) cell by cell in a fresh kernel working in ``WORKDIR``
(the notebook :mod:`alohamora_lib.assignments.assemble` made: the instructor's source
notebook with the student's answers in it). At each test cell it stops and tells the grader, which
runs the instructor's test in its own process and calls the student's functions through this
worker: each call's arguments and result cross as :mod:`alohamora_lib.assignments.wire` JSON. Nothing the
notebook does can reach the grader's process, files or verdicts, nor this worker's pipes to the grader: the
kernel's standard streams are ``/dev/null`` and this process is not dumpable, so the kernel (the same user)
can neither open its ``/proc/<pid>/fd`` entries nor trace it.

Protocol, one JSON object a line (grader → worker on stdin, worker → grader on its stdout):
``{"ready"}``; per test cell ``{"test": grade_id}``, then any number of ``{"call": name,
"args": wire}`` → ``{"ok": wire}`` or ``{"error": [type, message]}`` (with
``"iterate": true`` the args are ``(first, steps)`` and the function runs a filter's whole loop,
``first = f(first, *args)`` for each of ``steps``, its outputs coming back as one list), ended by
``{"continue": true}``; at the end ``{"done": notebook}``; ``{"died": cell}`` if the kernel died.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

MIME = "application/x-alohamora+json"
#: The largest text of one output kept in the graded notebook, and of all outputs together (characters).
MAX_OUTPUT = 100_000
MAX_NOTEBOOK = 20_000_000
#: The most outputs of one cell kept (the grader shows fewer).
MAX_OUTPUTS = 100
#: The largest picture kept (characters of base64).
MAX_PICTURE = 7_000_000
#: Seconds one call of a graded function may run (the grader's per-cell limit, set at start).
CALL_TIMEOUT = 120

#: Cell metadata of a test cell in the notebook to run, its grade id as value (:mod:`.assemble` marks them): here the
#: worker pauses and the grader runs the test.
TEST = "alohamora_test"

#: The grader's code in the kernel (:mod:`alohamora_lib.assignments.kernel`), run before the notebook: read by its
#: path, as this worker is run (the library is not imported here).
KERNEL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "kernel.py")


def kernel_code(path: str = KERNEL) -> tuple[str, str]:
    """The source of the one function the kernel module defines (without the module's docstring, which would
    become the notebook's ``__doc__``) and its name, read from the file so that nothing here repeats them; a file
    that defines no function, or more than one, is refused."""
    import ast

    with open(path, encoding="utf-8") as f:
        source = f.read()
    functions = [node for node in ast.parse(source).body if isinstance(node, ast.FunctionDef)]
    if len(functions) != 1:
        raise ValueError(f"{path}: the kernel's code must define one function, it defines "
                         f"{[f.name for f in functions]}")
    return ast.get_source_segment(source, functions[0]), functions[0].name


def call_code(function: str, request: dict) -> str:
    """The kernel code of one call request: ``function`` (the kernel module's) on the request's name and wire
    arguments, its reply displayed under :data:`MIME`."""
    return f"{function}({request['call']!r}, {request['args']!r}, {bool(request.get('iterate'))!r}, {MIME!r})"


def _private() -> None:
    """Make this process's ``/proc`` entries (its open pipes to the grader, its memory) unreachable to the kernel,
    which runs as the same user: a process that is not "dumpable" can be neither opened nor traced by it."""
    import ctypes

    PR_SET_DUMPABLE = 4
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_DUMPABLE, 0, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: no /proc to protect
        pass


def _send(channel, message: dict) -> None:
    channel.write(json.dumps(message) + "\n")
    channel.flush()


def _trim(nb) -> None:
    """Keep the graded notebook small: a long text cut, a large value emptied (its kind kept, for the grader
    to say it was left out), the whole bounded. Outputs are only ever shortened in place, never replaced by
    anything but nbformat's own."""
    import nbformat

    total = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            cell.pop("outputs", None)
            continue
        extra = len(cell.get("outputs", [])) - MAX_OUTPUTS
        if extra > 0:  # a loop of display calls: the first ones kept, the rest counted
            cell["outputs"] = cell["outputs"][:MAX_OUTPUTS] + [nbformat.v4.new_output(
                "stream", name="stdout", text=f"[{extra:,} more outputs were left out of the graded copy]\n")]
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream" and len(out.get("text", "")) > MAX_OUTPUT:
                out["text"] = out["text"][:MAX_OUTPUT] + "\n[... cut]\n"
            for key, value in list(out.get("data", {}).items()):
                limit = MAX_PICTURE if key.startswith("image/") else MAX_OUTPUT
                if not isinstance(value, str) or len(value) > limit or total > MAX_NOTEBOOK:
                    out["data"][key] = ""
            for key in ("evalue", "text"):
                if isinstance(out.get(key), str) and total > MAX_NOTEBOOK:
                    out[key] = "[left out: the graded copy is full]\n"
            if out.get("output_type") == "error":
                out["traceback"] = out.get("traceback", [])[:200]
            if "metadata" in out:
                out["metadata"] = {}
            total += len(json.dumps(out))


def _run_in_kernel(client, code: str, timeout: float):
    """Outputs of ``code`` run in the kernel (not stored in the notebook); raises DeadKernelError."""
    import nbformat

    cell = nbformat.v4.new_code_cell(code)
    client.timeout = timeout
    first = client.nb.cells[0] if client.nb.cells else None
    try:
        client.execute_cell(cell, 0, store_history=False)
    finally:  # nbclient stores the executed cell at the index given: put the notebook's own back
        if first is not None:
            client.nb.cells[0] = first
    return cell.outputs


def _call(client, function: str, request: dict) -> dict:
    code = call_code(function, request)
    start = time.monotonic()
    outputs = _run_in_kernel(client, code, CALL_TIMEOUT)
    if time.monotonic() - start >= CALL_TIMEOUT - 1:  # stopped by the limit (its KeyboardInterrupt is no answer)
        return {"error": ["TimeoutError", f"the function ran longer than {CALL_TIMEOUT} s (an endless loop?)"]}
    for out in outputs:
        reply = out.get("data", {}).get(MIME)
        if isinstance(reply, dict):
            return reply
    errors = [o for o in outputs if o.get("output_type") == "error"]
    if errors:
        return {"error": [errors[-1].get("ename", "Error"), errors[-1].get("evalue", "")]}
    return {"error": ["RuntimeError", "the function gave no result (it ended its own process?)"]}


def main(argv: list[str]) -> int:
    sys.modules.setdefault("rfc3987_syntax", None)  # seconds of CPU at import, no use: see .startup
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import DeadKernelError

    global CALL_TIMEOUT
    workdir, cell_timeout = argv[0], int(argv[1])
    seed = argv[2] if len(argv) > 2 else workdir  # the grader's files: read-only beside the (empty) work folder
    CALL_TIMEOUT = cell_timeout
    _private()
    if seed != workdir and os.path.isdir(os.path.join(seed, ".matplotlib")):
        import shutil

        shutil.copytree(os.path.join(seed, ".matplotlib"), os.path.join(workdir, ".matplotlib"), dirs_exist_ok=True)
    channel = os.fdopen(os.dup(1), "w", buffering=1)
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 1)  # nothing but the protocol reaches the grader on this channel
    nb = nbformat.read(os.path.join(seed, "run.ipynb"), as_version=4)
    client = NotebookClient(nb, timeout=cell_timeout, kernel_name="python3", allow_errors=True,
                            interrupt_on_timeout=True, iopub_timeout=60, record_timing=False,
                            shutdown_kernel="immediate", resources={"metadata": {"path": workdir}})
    # No front end's mimic of the Output widget: it answers the kernel on the shell socket while the client
    # waits for the cell's reply on that socket, and that reply is then sometimes not seen until the cell's
    # time limit (nbclient issue 312; ``interact`` in lesson 05 hit it). Widget outputs land in the cell.
    client.widget_registry = {}
    died = None
    with client.setup_kernel(stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL):
        setup, function = kernel_code()
        _run_in_kernel(client, setup, cell_timeout)
        _send(channel, {"ready": True})
        for index, cell in enumerate(nb.cells):
            test = cell.metadata.get(TEST)
            if test:
                _send(channel, {"test": test})
                for line in sys.stdin:  # the grader's requests
                    request = json.loads(line)
                    if "continue" in request:
                        break
                    try:
                        _send(channel, _call(client, function, request))
                    except DeadKernelError:
                        died = index
                        _send(channel, {"error": ["DeadKernelError", "the kernel died while running the function"]})
                if died is not None:
                    break
                continue
            if cell.cell_type != "code":
                continue
            start = time.monotonic()
            client.timeout = cell_timeout
            try:
                client.execute_cell(cell, index)
            except DeadKernelError:
                died = index
                break
            if time.monotonic() - start >= cell_timeout - 0.5:
                cell.outputs.append(nbformat.v4.new_output(
                    "error", ename="CellTimeoutError", traceback=[],
                    evalue=f"stopped: the cell ran longer than the time limit ({cell_timeout} s per cell)"))
    if died is not None:
        _send(channel, {"died": died})
    _trim(nb)
    _send(channel, {"done": nbformat.writes(nb)})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
