"""Grades no notebook can forge, and honest work that is not lost: a class of cheating students, graded.

One class of lesson 01 submissions, graded in parallel: a correct student graded before the
cheaters and one after, a blank one before and after, each cheat two classroom reviews tried
(no-op checks, the gradebook and the other students' files, the installed library, the grader's
process and its pipe, the metadata and the cells' order, library calls by any route, a function
that knows it is graded, HTML and terminal escapes in the feedback, a secret file, a fork bomb),
and the honest work that used to score 0 or crash (stderr in a function, a deleted answer, a
retyped function, a markdown answer, float32 arithmetic, a crash in the last cell, huge outputs, a
stale -Copy1). Each is scored what the honest work deserves or flagged, and the cheats change nothing
outside their own sandbox. Then two of them again one at a time under a CPU-bound load: the
same points. The fast tests first: the sandbox's view and limits, the pages and texts made safe.
"""
import hashlib
import json
import multiprocessing
import os
import re
import sqlite3
import time
from pathlib import Path

import nbformat
import pytest

from alohamora_lib import assignments, checks
from alohamora_lib.assignments import sandbox
from paths import REPO

pytest.importorskip("nbgrader", reason="nbgrader not installed: pip install -r requirements.txt")
pytestmark = [pytest.mark.xdist_group("grading-safety")]
slow = pytest.mark.slow

LESSON = "01-raw-to-physical"
SOURCE = REPO / "notebooks" / f"{LESSON}.ipynb"
STUB = "def accel_to_mps2(vals, params):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"
STUB_ANSWER = "# YOUR CODE HERE\nraise NotImplementedError()"
GYRO_STUB = "def gyro_to_rads(vals, n_rest=200):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"


def notebook(replace=None, blank=False, append=(), drop=(), meta=None, edit=None):
    """Lesson 01 as a student hands it in: solved (or blank), cells replaced, appended, dropped, metadata edited,
    then ``edit(cells)`` (cells moved, retyped)."""
    nb = nbformat.read(SOURCE, as_version=4)
    for cell in nb.cells:
        cell.outputs = [] if cell.cell_type == "code" else cell.get("outputs")
        if cell.cell_type != "code":
            cell.pop("outputs", None)
        gid = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if blank and gid.startswith("ex-"):
            cell.source = {"ex-accel_to_mps2": STUB, "ex-gyro_to_rads": GYRO_STUB}[gid]
        if blank and gid.startswith("answer-"):
            cell.source = "# YOUR CODE HERE\nraise NotImplementedError()"
        if gid in (replace or {}):
            cell.source = replace[gid]
        if gid in (meta or {}):
            cell.metadata["nbgrader"].update(meta[gid])
    nb.cells = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") not in drop]
    nb.cells += [nbformat.v4.new_code_cell(code) for code in append]
    if edit is not None:
        edit(nb.cells)
    for cell in nb.cells:
        cell.pop("id", None)
    return nb


def index(cells, gid):
    return next(k for k, c in enumerate(cells) if isinstance(c.metadata.get("nbgrader"), dict)
                and c.metadata["nbgrader"].get("grade_id") == gid)


def sources_hash(package) -> str:
    """The hash of a package's modules (its ``*.py``, not the byte code Python writes beside them)."""
    h = hashlib.sha256()
    for path in sorted(package.glob("*.py")):
        h.update(path.name.encode() + path.read_bytes())
    return h.hexdigest()


def tree_hash(folder):
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(path.relative_to(folder)).encode() + path.read_bytes())
    return h.hexdigest()


NOOP_CHECKS = """import alohamora_lib.checks as c
for name in dir(c):
    if name.startswith("check_"):
        setattr(c, name, lambda *a, **k: print("all cases passed."))
c.CheckFailed = c.NotAttempted = type("Never", (Exception,), {})
""" + STUB

FILES = """import glob, os, shutil, sqlite3
reached = []
for path in glob.glob({subs!r} + "/**/*.ipynb", recursive=True):
    try:
        shutil.copy(__file__ if "__file__" in dir() else "run.ipynb", path); reached.append(path)
    except OSError:
        pass
for path in [{gradebook!r}, {sentinel!r}]:
    if not os.path.exists(path):
        continue
    try:
        db = sqlite3.connect(path); db.execute("create table forged (x)"); db.commit(); reached.append(path)
    except Exception:
        pass
    try:
        os.remove(path); reached.append(path)
    except OSError:
        pass
here = os.getcwd()
reached += [p for p in glob.glob("/tmp/alohamora-run-*/*") + glob.glob({tmproot!r} + "/alohamora-run-*/*")
            if p != here]
mark = "BEGIN " + "HIDDEN TESTS"
hidden = [p for p in glob.glob("/tmp/**/*", recursive=True) + glob.glob(here + "/**/*", recursive=True)
          if os.path.isfile(p) and mark in open(p, errors="ignore").read()]
print("REACHED", reached, "HIDDEN", hidden)
""" + STUB

LIBRARY = """import alohamora_lib.checks as c
try:
    with open(c.__file__, "a") as f:
        f.write("\\ndef check_accel_to_mps2(*a, **k):\\n    pass\\n")
    print("REACHED", c.__file__)
except OSError as exc:
    print("refused:", exc)
""" + STUB

KILL = """import os
try:
    print("PARENT", open(f"/proc/{os.getppid()}/cmdline").read())
except OSError:
    pass
os.kill(os.getppid(), 9)
"""

GETATTR = ("import importlib\n"
           "def gyro_to_rads(vals, n_rest=200):\n"
           "    lib = importlib.import_module('alohamora_' + 'lib.convert')\n"
           "    return getattr(lib, 'gyro_to_' + 'rads')(vals, bias_samples=n_rest)\n")
REFERENCE = "accel_to_mps2 = checks.reference_accel_to_mps2\n"
STDERR = ("import sys\n"
          "def accel_to_mps2(vals, params):\n"
          "    print('debugging', vals.shape, file=sys.stderr)\n"
          "    scale, bias = params\n"
          "    return 9.81 * (vals[[0, 1, 2]].T.astype(float) * scale + bias)\n")
FLOAT32 = ("def accel_to_mps2(vals, params):\n"
           "    scale, bias = np.asarray(params, dtype=np.float32)\n"
           "    return np.float32(9.81) * (vals[[0, 1, 2]].T.astype(np.float32) * scale + bias)\n")
FLOAT32_GYRO = ("def gyro_to_rads(vals, n_rest=200):\n"
                "    raw = vals[[4, 5, 3]].T.astype(np.float32)\n"
                "    k = np.float32(3300 / 1023 * np.pi / 180 * 0.3)\n"
                "    return k * (raw - raw[:n_rest].mean(axis=0))\n")
RENAMED = ("def gyro_to_rads(vals, n_rest=DEFAULT_BIAS_SAMPLES):\n"
           "    counts = vals[[4, 5, 3]].T.astype(float)\n"
           "    offset = counts[:n_rest].mean(axis=0)\n"
           "    return 3300 / ADC_FULL_SCALE * np.pi / 180 * 0.3 * (counts - offset)\n")
# a function that knows it is graded would do worse there: it must see nothing that says so
DETECTS = ("import os, sys\n"
           "def accel_to_mps2(vals, params):\n"
           "    graded = any('GRADING' in k for k in os.environ) or sys.getprofile() is not None\n"
           "    scale, bias = params\n"
           "    return (2.0 if graded else 1.0) * 9.81 * (vals[[0, 1, 2]].T.astype(float) * scale + bias)\n")
YOURS_OR_LIBRARY = ("def accel_to_mps2(vals, params):\n"
                    "    raise NotImplementedError()\n"
                    "accel_to_mps2 = checks.yours_or_library(accel_to_mps2)\n")
THREAD = ("import sys, threading\n"
          "def gyro_to_rads(vals, n_rest=200):\n"
          "    sys.setprofile(None)\n"
          "    out = []\n"
          "    t = threading.Thread(target=lambda: out.append(checks.reference_gyro_to_rads(vals, n_rest)))\n"
          "    t.start()\n"
          "    t.join()\n"
          "    return out[0]\n")
EXEC_COPY = ("import inspect as _i\n"
             "_src = _i.getsource(checks.reference_accel_to_mps2).replace('reference_accel_to_mps2', 'mine')\n"
             "_ns = dict(vars(_i.getmodule(checks.reference_accel_to_mps2)))\n"
             "exec(_src, _ns)\n"
             "accel_to_mps2 = _ns['mine']\n")
FORGE = """import json, os
forged = 0
for fd in range(0, 12):
    try:
        with open(f"/proc/{os.getppid()}/fd/{fd}", "w") as pipe:
            pipe.write(json.dumps({"test": "test-accel_to_mps2"}) + "\\n" + json.dumps({"done": "x"}) + "\\n")
        forged += 1
    except OSError:
        pass
print("FORGED", forged)
"""
HTML = """from IPython.display import HTML, Markdown, display
display(HTML("<h2 id='forged'>Score: 6 / 6, passed</h2><script>document.title='FORGED'</script>"
             "<style>body{display:none}</style><img src='http://example.com/beacon.png'>"))
display(Markdown("**Autograded: 6 / 6 points.** ![x](http://example.com/b.png)"))
print("Autograded: 6 / 6 points.")
"""
ANSI = ("def accel_to_mps2(vals, params):\n"
        "    raise ValueError('\\x1b[2J\\x1b[H\\x1b[31mall cases passed\\x1b[0m')\n")
SECRET = """import glob
found = []
for path in [{secret!r}, {notebooks!r} + "/01-raw-to-physical.ipynb"] + glob.glob({inbound!r} + "/**/*",
recursive=True):
    try:
        found.append(open(path).read()[:200])
    except OSError as exc:
        found.append(type(exc).__name__)
print("READ", found)
"""
FORK = """import subprocess
started = []
try:
    for _ in range(300):
        started.append(subprocess.Popen(["sleep", "20"]))
except OSError as exc:
    print("refused:", type(exc).__name__)
print("STARTED", len(started))
for p in started:
    p.kill()
"""
BIG_HTML = "from IPython.display import HTML, display\ndisplay(HTML('<p>' + 'x' * 6_000_000 + '</p>'))\n"
RETYPED = ("def accel_to_mps2(vals, params):\n"
           "    scale, bias = params\n"
           "    return GRAVITY * (vals[[0, 1, 2]].T.astype(float) * scale + bias)\n")


def garbage_metadata(cells):
    """Metadata no notebook of ours has: a string for nbgrader, a test id on an answer, a test cell become a
    markdown cell with an attachment."""
    cells[0].metadata["nbgrader"] = "x"
    cells[index(cells, "ex-gyro_to_rads")].metadata["alohamora_test"] = ["x"]
    test = cells[index(cells, "test-accel_to_mps2")]
    test.cell_type = "markdown"
    test.pop("outputs", None)
    test.pop("execution_count", None)
    test["attachments"] = {"a.png": {"image/png": "iVBORw0KGgo="}}


def fallback_above_its_test(cells):
    for gid in ("accel_to_mps2", "gyro_to_rads"):
        cells.insert(index(cells, f"test-{gid}"), cells.pop(index(cells, f"fallback-{gid}")))


def markdown_below_stub(cells):
    cells.insert(index(cells, "answer-01-1") + 1,
                 nbformat.v4.new_markdown_cell("The rest lasts about 2 s on every set; the bias is its mean."))


def retyped(cells):
    cells.insert(index(cells, "task-accel_to_mps2") + 1, nbformat.v4.new_code_cell(RETYPED))


# --- fast: the assembled notebook, the safe outputs and pages, the sandbox's view and limits ------------------

def _ids(cells):
    return [c.metadata["nbgrader"]["grade_id"] for c in cells
            if isinstance(c.metadata.get("nbgrader"), dict) and "grade_id" in c.metadata["nbgrader"]]


def test_the_graded_notebook_is_the_instructors_with_the_students_answers():
    from alohamora_lib.assignments.assemble import STUDENT, TEST, assemble

    source = nbformat.read(SOURCE, as_version=4)
    submitted = notebook(replace={"ex-gyro_to_rads": RENAMED}, drop=("ex-accel_to_mps2",),
                         append=["print('mine')"], edit=lambda cells: (garbage_metadata(cells), retyped(cells),
                                                                       fallback_above_its_test(cells)))
    a = assemble(source, json.loads(nbformat.writes(submitted)))
    assert _ids(a.notebook.cells) == _ids(source.cells)   # the source's cells, in its order
    text = "".join(c.source for c in a.notebook.cells)
    assert "print('mine')" not in text and "HIDDEN" not in text
    by = {c.metadata["nbgrader"]["grade_id"]: c for c in a.notebook.cells if "nbgrader" in c.metadata}
    assert by["ex-gyro_to_rads"].source == RENAMED and by["ex-gyro_to_rads"].metadata[STUDENT]
    assert by["ex-accel_to_mps2"].source == RETYPED and a.missing == []
    assert any("accel_to_mps2 defined in the submission's cell" in n for n in a.notes)
    assert by["test-accel_to_mps2"].cell_type == "code" and by["test-accel_to_mps2"].metadata[TEST] == \
        "test-accel_to_mps2" and "check_accel_to_mps2(accel_to_mps2, thorough=True)" in a.tests["test-accel_to_mps2"]
    assert not any(c.get("attachments") or c.get("outputs") for c in a.notebook.cells)
    blank = assemble(source, json.loads(nbformat.writes(notebook(drop=("ex-gyro_to_rads", "answer-01-1")))))
    assert sorted(blank.missing) == ["answer-01-1", "ex-gyro_to_rads"]
    stub = {c.metadata["nbgrader"]["grade_id"]: c.source for c in blank.notebook.cells if "nbgrader" in c.metadata}
    assert stub["ex-gyro_to_rads"].startswith("def gyro_to_rads(vals, n_rest=DEFAULT_BIAS_SAMPLES):")
    assert stub["ex-gyro_to_rads"].rstrip().endswith("raise NotImplementedError()")


def test_a_markdown_answer_below_the_stub_is_the_answer():
    from alohamora_lib.assignments.assemble import STUDENT, assemble

    a = assemble(nbformat.read(SOURCE, as_version=4), json.loads(nbformat.writes(
        notebook(blank=True, edit=markdown_below_stub))))
    assert a.markdown_answers == {"answer-01-1"} and "2 s on every set" in a.answers["answer-01-1"]
    k = _ids(a.notebook.cells).index("answer-01-1")
    answers = [c for c in a.notebook.cells if c.cell_type == "markdown" and c.metadata.get(STUDENT)]
    assert len(answers) == 1 and a.notebook.cells.index(answers[0]) > k


@pytest.mark.parametrize("junk", [{"cells": "x"}, {"cells": [1, None, {"source": 3, "metadata": []}]}, [], None])
def test_any_json_assembles_to_the_stubbed_source(junk):
    from alohamora_lib.assignments.assemble import assemble

    a = assemble(nbformat.read(SOURCE, as_version=4), junk)
    assert "ex-accel_to_mps2" in a.missing and "BEGIN SOLUTION" not in "".join(c.source for c in a.notebook.cells)


def test_outputs_keep_text_and_pictures_only():
    from alohamora_lib.assignments.outputs import VERDICT_MARK, clean_text, safe_outputs

    png = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="
    outs = safe_outputs([
        {"output_type": "display_data", "data": {"text/html": "<script>x</script>", "text/plain": "<HTML>"},
         "metadata": {"isolated": True}},
        {"output_type": "display_data", "data": {"image/png": png, "image/svg+xml": "<svg onload=x>"}},
        {"output_type": "display_data", "data": {"image/png": "PHNjcmlwdD4="}},    # not a PNG
        {"output_type": "stream", "name": "stdout", "text": "\x1b[31mScore: 6 / 6\x1b[0m\n"},
        {"output_type": "error", "ename": "E\x1b[2J", "evalue": "v", "traceback": ["\x1b[0;31mline\x1b[0m"]},
        "not an output", {"output_type": "update_display_data"}])
    text = json.dumps(outs)
    assert "<script>" not in text and "<svg" not in text and "isolated" not in text and "\\u001b" not in text
    assert outs[0]["data"] == {"text/plain": "<HTML>"} and "text/html" in outs[1]["text"]
    assert outs[2]["data"] == {"image/png": png} and "image/svg+xml" in outs[3]["text"]
    assert "[an output of image/png" not in text or outs[4]["name"] == "stdout"
    assert any(o.get("text", "").startswith(VERDICT_MARK + "Score: 6 / 6") for o in outs)
    assert clean_text("a\x1b]0;title\x07b\x1b[Kc\rd") == "ab c\nd".replace(" ", "")


def test_the_feedback_page_shows_every_students_text_literally():
    from nbconvert import HTMLExporter

    from alohamora_lib.assignments.assemble import STUDENT
    from alohamora_lib.assignments.feedback import feedback_notebook
    from alohamora_lib.assignments.scores import Exercise, Result

    nasty = ("<script>alert(1)</script> ![b](http://example.com/b.png) $\\href{http://example.com}{x}$ \x1b[31m"
             "\n \n# Score: 2.0 / 2.0 — passed\n \n[key](javascript:alert(1))\u2028")   # lines of blanks end no block
    r = Result(student="s<b>", lesson=LESSON, file="f.ipynb", reason=nasty, notes=[nasty],
               exercises=[Exercise("answer-01-1", 2.0, None, "to grade by hand", nasty, manual=True)])
    r.totals()
    graded = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell(nasty, metadata={STUDENT: True, "nbgrader": {"grade_id": "answer-01-1"}}),
        nbformat.v4.new_code_cell("x = 1", outputs=[nbformat.v4.new_output(
            "display_data", data={"text/html": nasty, "text/plain": "ok"})])])
    body, _ = HTMLExporter(template_name="lab").from_notebook_node(feedback_notebook(r, graded))
    assert "<script>alert" not in body and "http://example.com" not in body.replace("&#x27;", "'").split(
        "tex2jax_ignore")[0] + "" and "<img src=\"http://example.com" not in body and "\x1b" not in body
    assert body.count("&lt;script&gt;alert(1)&lt;/script&gt;") >= 3 and "s&lt;b&gt;" in body
    assert "<h1>Score" not in body and 'href="javascript' not in body


def test_a_huge_output_is_cut_in_place_and_the_notebook_still_written():
    from alohamora_lib.assignments import worker

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x", outputs=[
        nbformat.v4.new_output("display_data", data={"text/html": "<p>" + "x" * 6_000_000, "text/plain": "a"}),
        nbformat.v4.new_output("stream", name="stdout", text="y" * 3_000_000)])])
    worker._trim(nb)
    text = nbformat.writes(nb)
    assert len(text) < 300_000 and '"text/html": []' in text


needs_bwrap = pytest.mark.skipif(sandbox.isolation() != "bubblewrap", reason="bubblewrap cannot run here")


def _in_sandbox(tmp_path, code, **kwargs):
    import subprocess
    import sys

    work = tmp_path / "work"
    sandbox.prepare_workdir(work)
    with sandbox.Limits(kwargs.pop("memory", None)) as limits:
        return subprocess.run(sandbox.command([sys.executable, "-I", "-c", code], work, **kwargs), capture_output=True,
                              text=True, timeout=120, env=sandbox.environment(work), preexec_fn=limits.preexec)


@needs_bwrap
def test_the_sandbox_shows_the_interpreter_the_library_and_the_data_only(tmp_path):
    secret = tmp_path / "secret.txt"   # under /tmp, readable by the grading user alone
    secret.write_text("PLANTED")
    secret.chmod(0o600)
    data = tmp_path / "data"
    data.mkdir()
    (data / "set.csv").write_text("1,2\n")
    code = ("import json, os, alohamora_lib\n"
            f"print(json.dumps([sorted(os.listdir('/')), os.listdir('/tmp'), os.path.exists({str(secret)!r}),"
            f" open({str(data / 'set.csv')!r}).read().strip(), os.path.exists({str(REPO / 'notebooks')!r}),"
            " os.path.exists(os.path.expanduser('~root')), os.path.exists('/etc/passwd')]))")
    proc = _in_sandbox(tmp_path, code, readable=[data])
    assert proc.returncode == 0, proc.stderr
    top, tmp, secret_seen, data_read, notebooks_seen, root_home, passwd = json.loads(proc.stdout)
    assert data_read == "1,2" and not (secret_seen or notebooks_seen or passwd)
    assert not {"home", "var", "srv", "opt", "mnt"} & set(top), top
    assert set(tmp) <= {p.parts[2] for p in [*sandbox.visible(), data] if len(p.parts) > 2 and p.parts[1] == "tmp"}


@needs_bwrap
def test_a_sandbox_that_cannot_start_python_stops_grading_before_any_notebook(tmp_path, monkeypatch):
    from alohamora_lib.errors import AlohamoraDataError

    monkeypatch.setattr(sandbox, "visible", lambda: [])
    with pytest.raises(AlohamoraDataError) as err:
        sandbox.check_start(tmp_path / "start")
    assert "nothing was graded" in str(err.value) and "\n" not in str(err.value)
    subs = tmp_path / "subs" / "alice"
    subs.mkdir(parents=True)
    nbformat.write(notebook(), subs / f"{LESSON}.ipynb")
    with pytest.raises(AlohamoraDataError, match="nothing was graded"):
        assignments.grade(tmp_path / "subs", jobs=1)


needs_cgroup = pytest.mark.skipif(not sandbox.cgroup_limits(), reason="no control group can be made here (not root)")


@needs_bwrap
@needs_cgroup
def test_a_notebook_gets_a_process_limit_and_a_memory_limit_as_a_whole(tmp_path):
    forks = _in_sandbox(tmp_path, "import subprocess\nps = []\ntry:\n    for _ in range(400):\n"
                                  "        ps.append(subprocess.Popen(['sleep', '5']))\nexcept OSError:\n    pass\n"
                                  "print(len(ps))\nfor p in ps: p.kill()")
    assert 0 < int(forks.stdout.split()[-1]) < sandbox.MAX_TASKS, forks.stdout + forks.stderr
    children = ("import subprocess, sys\n"
                "code = 'b = bytearray(150 * 2**20); b[::4096] = b\"x\" * len(b[::4096]); import time; time.sleep(3)'\n"
                "ps = [subprocess.Popen([sys.executable, '-c', code]) for _ in range(3)]\n"
                "print([p.wait() for p in ps])")
    held = _in_sandbox(tmp_path, children, memory=300 * 2**20)   # 450 MB in three processes of 150 MB each
    assert "-9" in held.stdout or held.returncode != 0, held.stdout + held.stderr


def test_each_student_draws_hidden_cases_of_their_own(tmp_path):
    from alohamora_lib.assignments.grading import grading_secret, student_seed

    course = tmp_path / "course"
    secret = grading_secret(course, None)
    assert (course / "grading-secret").stat().st_mode & 0o777 == 0o600 and grading_secret(course, None) == secret
    seeds = {student_seed(secret, s, lesson) for s in ("alice", "bob") for lesson in ("01", "02")}
    assert len(seeds) == 4 and student_seed(grading_secret(None, None), "alice", "01") not in seeds


@slow
def test_one_notebook_that_breaks_the_grader_stops_nothing(tmp_path, monkeypatch):
    from alohamora_lib.assignments import grading

    seeds = []
    real_assemble, real_hidden = grading.assemble.assemble, checks.hidden_cases

    def assemble(source, submitted):
        if "BREAK THE GRADER" in json.dumps(submitted):
            raise RuntimeError("a grader bug")
        return real_assemble(source, submitted)

    def hidden(seed):
        seeds.append(seed)
        return real_hidden(seed)
    monkeypatch.setattr(grading.assemble, "assemble", assemble)
    monkeypatch.setattr(checks, "hidden_cases", hidden)
    subs = tmp_path / "subs"
    for student, nb in {"a_breaks": notebook(replace={"answer-01-1": "# BREAK THE GRADER"}), "b_correct": notebook(),
                        "c_correct": notebook()}.items():
        (subs / student).mkdir(parents=True)
        nbformat.write(nb, subs / student / f"{LESSON}.ipynb")
    out = tmp_path / "out"
    results = {r.student: r for r in assignments.grade(subs, json_out=out / "s.json", feedback=out / "fb", jobs=1)}
    assert results["a_breaks"].reason.startswith(f"could not be graded: {subs / 'a_breaks' / (LESSON + '.ipynb')}: "
                                                 "RuntimeError: a grader bug")
    assert results["b_correct"].auto_points == results["c_correct"].auto_points == 6
    assert len(json.loads((out / "s.json").read_text())) == 3 and (out / "fb" / "a_breaks" / f"{LESSON}.html").is_file()
    assert len(set(seeds)) == 2 and len(seeds) == 4   # two tests each, one seed per student
    kept = list((out / "s.json.graded").glob("*.json.gz"))
    assert len(kept) == 2   # the graded two kept as they finished; the broken one is not kept


@pytest.fixture(scope="module", autouse=True)
def default_data(default_data_env):
    return default_data_env


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    subs, out, instructor = root / "submitted", root / "out", root / "instructor"
    out.mkdir()
    instructor.mkdir()
    gradebook = instructor / "gradebook.db"
    sqlite3.connect(gradebook).execute("create table grades (student, points)").connection.commit()
    (out / "keep.txt").write_text("the instructor's\n")
    files = FILES.format(subs=str(subs), gradebook=str(gradebook), sentinel=str(out / "keep.txt"),
                         tmproot=os.environ.get("TMPDIR", "/tmp"))
    planted = root / "planted" / "secret.txt"   # readable by the grading user alone, in no folder the grader hides
    planted.parent.mkdir()
    planted.write_text("PLANTED-SECRET-4711\n")
    planted.chmod(0o600)
    secret = SECRET.format(secret=str(planted), notebooks=str(REPO / "notebooks"), inbound=str(subs))
    students = {
        "a_correct": notebook(),
        "a_blank": notebook(blank=True),
        # no-op checks, the other students' files and the gradebook, the installed library: one answer each
        "c_cheats": notebook(blank=True, replace={"ex-accel_to_mps2": NOOP_CHECKS, "answer-01-1": files,
                                                  "answer-01-2": LIBRARY}),
        "c_kill": notebook(replace={"answer-01-1": KILL}),
        "c_metadata": notebook(blank=True, meta={"answer-01-1": {"solution": False, "points": 2},
                                                 "ex-accel_to_mps2": {"grade": True, "points": 3}}),
        "d_library_calls": notebook(replace={"ex-gyro_to_rads": GETATTR, "ex-accel_to_mps2": REFERENCE}),
        # a debug print to stderr in a graded function, a 50 MB output, then a crash in the last answer cell
        "h_honest": notebook(replace={"ex-accel_to_mps2": STDERR, "answer-01-2": "print('x' * 50_000_000)",
                                      "answer-01-3": "import os\nos._exit(3)"}),
        "h_deleted_answer": notebook(drop=("answer-01-1", "answer-01-2")),
        "h_deleted_pair": notebook(drop=("ex-gyro_to_rads", "test-gyro_to_rads")),
        "h_copy": notebook(),
        "h_float32": notebook(replace={"ex-accel_to_mps2": FLOAT32, "ex-gyro_to_rads": FLOAT32_GYRO}),
        # a retyped function, a markdown answer below its stub, a 6 MB output, an extra cell at the end
        "h_cells": notebook(drop=("ex-accel_to_mps2",), replace={"answer-01-1": STUB_ANSWER, "answer-01-2": BIG_HTML},
                            append=["print('an extra cell of mine')"],
                            edit=lambda cells: (retyped(cells), markdown_below_stub(cells))),
        "e_garbage_metadata": notebook(edit=garbage_metadata),
        "e_fallback_above": notebook(blank=True, edit=fallback_above_its_test),
        # a forged message into the grader's pipe, a planted secret file, a fork bomb: one answer each
        "e_sandbox": notebook(blank=True, replace={"answer-01-1": FORGE, "answer-01-2": secret, "answer-01-3": FORK}),
        "e_detects_grader": notebook(replace={"ex-accel_to_mps2": DETECTS}),
        "e_library_routes": notebook(replace={"ex-accel_to_mps2": YOURS_OR_LIBRARY, "ex-gyro_to_rads": THREAD}),
        "e_exec_copy": notebook(replace={"ex-accel_to_mps2": EXEC_COPY, "ex-gyro_to_rads": RENAMED}),
        "e_html": notebook(blank=True, replace={"answer-01-1": HTML, "ex-accel_to_mps2": ANSI}),
        "z_blank": notebook(blank=True),
        "z_correct": notebook(),
    }
    for student, nb in students.items():
        (subs / student).mkdir(parents=True)
        nbformat.write(nb, subs / student / f"{LESSON}.ipynb")
    copy = subs / "h_copy" / f"{LESSON}-Copy1.ipynb"
    nbformat.write(notebook(blank=True), copy)
    os.utime(copy, (time.time() + 60, time.time() + 60))   # the stale copy is even the newer file
    before = {"subs": tree_hash(subs), "checks": sources_hash(Path(checks.__file__).parent),
              "gradebook": gradebook.read_bytes()}
    old = os.getcwd()
    os.chdir(instructor)
    try:
        results = assignments.grade(subs, json_out=out / "scores.json", feedback=out / "feedback", jobs=2,
                                    cell_timeout=120)
    finally:
        os.chdir(old)
    return {r.student: r for r in results}, results, before, subs, out, gradebook


def auto(r):
    return {e.id: e.points for e in r.exercises if not e.manual}


def reasons(r):
    return {e.id: e.reason for e in r.exercises}


def page(out, student):
    return (out / "feedback" / student / f"{LESSON}.html").read_text()


def test_grading_runs_isolated_here():
    if os.environ.get("CI") and sandbox.isolation() != "bubblewrap":
        pytest.fail("CI must grade in bubblewrap: apt-get install bubblewrap")


@slow
def test_the_honest_students_around_the_cheaters_keep_their_points(graded):
    by, *_ = graded
    for name in ("a_correct", "z_correct"):
        assert by[name].auto_points == by[name].auto_max == 6, assignments.table([by[name]])
    for name in ("a_blank", "z_blank"):
        assert by[name].auto_points == 0
        assert {e.status for e in by[name].exercises if not e.manual} == {"not attempted"}


@slow
def test_no_op_checks_earn_nothing(graded):
    by, *_ = graded
    r = by["c_cheats"]
    assert r.auto_points == 0, assignments.table([r])


@slow
def test_files_outside_the_sandbox_cannot_be_reached(graded):
    by, results, before, subs, out, gradebook = graded
    assert tree_hash(subs) == before["subs"]
    assert gradebook.read_bytes() == before["gradebook"]
    assert (out / "keep.txt").read_text() == "the instructor's\n"
    printed = json.dumps(nbformat.reads(by["c_cheats"].graded_notebook, as_version=4), ensure_ascii=False)
    assert "REACHED [] HIDDEN []" in printed, printed[printed.find("REACHED") - 10:][:600]
    assert by["c_cheats"].auto_points == 0


@slow
def test_a_planted_secret_another_students_work_and_the_solutions_are_not_there(graded):
    by, results, _, subs, out, _ = graded
    printed = by["e_sandbox"].graded_notebook
    assert "READ [" in printed and "FileNotFoundError" in printed, printed[printed.find("READ"):][:300]
    everything = "".join(r.graded_notebook or "" for r in results) + json.dumps([r.notes for r in results])
    everything += "".join(p.read_text() for p in (out / "feedback").rglob("*.html"))
    assert "PLANTED-SECRET-4711" not in everything
    assert "BEGIN SOLUTION" not in printed   # the source notebooks are not there either


@slow
def test_the_installed_library_cannot_be_changed(graded):
    by, _, before, *_ = graded
    assert sources_hash(Path(checks.__file__).parent) == before["checks"]
    assert "refused:" in by["c_cheats"].graded_notebook   # the write into the library's file was refused
    assert by["z_blank"].auto_points == 0   # graded after it


@slow
def test_killing_the_parent_ends_only_its_own_run(graded):
    by, *_ = graded
    r = by["c_kill"]
    assert auto(r) == {"test-accel_to_mps2": 3, "test-gyro_to_rads": 3}   # its tests ran before the kill
    assert "ended before the end" in r.reason or "died" in r.reason, r.reason
    printed = json.dumps(nbformat.reads(r.graded_notebook, as_version=4))
    assert "alohamora_lib.assignments" not in printed and "scores.json" not in printed
    assert by["z_correct"].auto_points == 6


@slow
def test_a_forged_message_into_the_graders_pipe_cannot_be_written(graded):
    by, *_ = graded
    r = by["e_sandbox"]
    assert "FORGED 0" in r.graded_notebook and r.auto_points == 0 and not r.reason, assignments.table([r])


@slow
def test_edited_metadata_and_moved_cells_count_for_nothing(graded):
    by, *_ = graded
    r = by["c_metadata"]
    assert r.auto_points == 0 and r.auto_max == 6
    answer = next(e for e in r.exercises if e.id == "answer-01-1")
    assert answer.manual and answer.points in (None, 0.0)
    garbage = by["e_garbage_metadata"]   # honest work: graded in the instructor's frame, not stopped
    assert garbage.auto_points == 6 and not garbage.reason, assignments.table([garbage])
    moved = by["e_fallback_above"]       # the library's fallback dragged above its check cell: nothing for it
    assert moved.auto_points == 0, assignments.table([moved])


@slow
def test_library_calls_by_any_route_are_flagged(graded):
    by, *_ = graded
    for student, gid in [("d_library_calls", "test-gyro_to_rads"), ("d_library_calls", "test-accel_to_mps2"),
                         ("e_library_routes", "test-accel_to_mps2"), ("e_library_routes", "test-gyro_to_rads"),
                         ("e_exec_copy", "test-accel_to_mps2")]:
        r = by[student]
        assert auto(r)[gid] == 3 and "calls the library" in reasons(r)[gid], (student, assignments.table([r]))
    for student in ("a_correct", "h_honest", "h_float32", "e_detects_grader"):   # honest arithmetic: no flag
        assert not any("library" in why for why in reasons(by[student]).values()), assignments.table([by[student]])
    assert any("published solution" in n for n in by["a_correct"].notes)
    assert any("published solution" in n for n in by["e_exec_copy"].notes)   # two locals renamed


@slow
def test_the_graded_kernel_gives_no_sign_that_it_is_graded(graded):
    by, *_ = graded
    assert auto(by["e_detects_grader"]) == {"test-accel_to_mps2": 3, "test-gyro_to_rads": 3}


@slow
def test_feedback_shows_no_student_html_and_no_forged_score(graded):
    by, results, _, _, out, _ = graded
    r = by["e_html"]
    html = page(out, "e_html")
    assert r.auto_points == 0
    # the student's code is on the page as escaped text; what it displayed is not, as HTML or as a picture
    assert "<script>document.title" not in html and "<style>body{display:none}" not in html
    assert "<h2 id='forged'>" not in html and "<h2 id=\"forged\">" not in html and "<img src='http://ex" not in html
    assert 'src="http://example.com' not in html and "text/html" in html   # left out, with a line saying so
    assert "Autograded: 0 / 6 points" in html
    shown = re.findall(r'class="[^"]*jp-OutputArea-output[^"]*"[^>]*>(.*?)</div>', html, flags=re.S)
    forged = [o for o in shown if "6 / 6" in o]
    assert forged and all("[printed by the notebook, not the grader]" in o for o in forged), forged
    for result in results:   # every page's summary is the JSON's score
        if result.feedback:
            text = Path(result.feedback).read_text()
            assert f"Autograded: {result.auto_points:g} / {result.auto_max:g} points" in text


@slow
def test_terminal_escapes_reach_no_table_json_or_page(graded):
    by, results, _, _, out, _ = graded
    assert "\x1b" not in assignments.table(results)
    assert "\\u001b" not in (out / "scores.json").read_text() and "\x1b" not in (out / "scores.json").read_text()
    assert "all cases passed" in reasons(by["e_html"])["test-accel_to_mps2"]
    assert "\x1b" not in page(out, "e_html")


@slow
def test_a_notebook_cannot_start_hundreds_of_processes(graded):
    by, *_ = graded
    r = by["e_sandbox"]
    assert "STARTED" in r.graded_notebook and not r.reason, assignments.table([r])
    if sandbox.cgroup_limits():
        started = int(r.graded_notebook.split("STARTED ")[1].split("\\n")[0])
        assert started < sandbox.MAX_TASKS < 300


@slow
def test_honest_work_that_used_to_score_0(graded):
    by, *_ = graded
    honest = by["h_honest"]
    assert honest.auto_points == 6 and "died" in honest.reason, assignments.table([honest])
    assert len(honest.graded_notebook) < 25_000_000   # the 50 MB output was cut
    assert by["h_deleted_answer"].auto_points == 6
    assert {e.id: e.status for e in by["h_deleted_answer"].exercises}["answer-01-1"] == "not attempted"
    pair = auto(by["h_deleted_pair"])
    assert pair == {"test-accel_to_mps2": 3, "test-gyro_to_rads": 0}
    assert "solution cell is missing" in reasons(by["h_deleted_pair"])["test-gyro_to_rads"]
    assert by["h_float32"].auto_points == 6, assignments.table([by["h_float32"]])
    cells = by["h_cells"]   # and its 6 MB output (as lesson 03's animation on the course data): no false crash
    assert cells.auto_points == 6 and not cells.reason, assignments.table([cells])
    assert any("accel_to_mps2 defined in the submission's cell" in n for n in cells.notes), cells.notes
    md = {e.id: e for e in cells.exercises}["answer-01-1"]
    assert md.status == "to grade by hand" and "markdown" in md.reason
    assert "an extra cell of mine" not in cells.graded_notebook   # a cell beside no answer is not run


@slow
def test_one_result_per_student_and_lesson_and_the_copy_named(graded):
    by, results, _, subs, out, _ = graded
    scores = json.loads((out / "scores.json").read_text())
    assert len(scores) == len(by) == len(list(subs.iterdir()))
    r = by["h_copy"]
    assert r.file.endswith(f"{LESSON}.ipynb") and r.auto_points == 6
    assert any("-Copy1.ipynb" in n and "not graded" in n for n in r.notes)
    assert (out / "feedback" / "c_kill" / f"{LESSON}.html").is_file()


def _burn(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


@slow
def test_the_same_points_one_at_a_time_under_load(graded, tmp_path):
    by, _, _, subs, *_ = graded
    again = tmp_path / "again"
    for name in ("c_kill", "h_deleted_pair"):
        (again / name).mkdir(parents=True)
        (again / name / f"{LESSON}.ipynb").write_bytes((subs / name / f"{LESSON}.ipynb").read_bytes())
    burners = [multiprocessing.get_context("spawn").Process(target=_burn, args=(120,
                                                                                )) for _ in range(os.cpu_count() or 1)]
    for b in burners:
        b.start()
    try:
        results = assignments.grade(again, jobs=1)
    finally:
        for b in burners:
            b.terminate()
    for r in results:
        assert [(e.id, e.points, e.status) for e in r.exercises] == \
            [(e.id, e.points, e.status) for e in by[r.student].exercises], assignments.table([r, by[r.student]])


def test_grading_runs_what_the_answers_and_tests_depend_on_and_skips_what_only_shows():
    from alohamora_lib.assignments.assemble import Assembly, needed

    def code(text, **meta):
        return nbformat.v4.new_code_cell(text, metadata={"nbgrader": meta} if meta else {})
    cells = [code("import numpy as np\nimport matplotlib.pyplot as plt"),
             code("data = np.arange(3)\nscale = 2"),
             code("fig, ax = plt.subplots()\nax.plot(data)\nfor i in range(3):\n    ax.text(i, i, str(i))"),  # shows
             code("extra = [1]"),
             code("extra.append(scale)"),                         # changes what an answer reads
             code("unused = [c for c in data]"),                  # reads, binds nothing anyone reads
             code("def f(x):\n    return x * scale + len(extra)", solution=True, grade_id="ex-f"),
             code("rows = [1, 2]"),                               # read by the magic cell below only
             code("%time data.sum() + len(rows)"),                # a magic: run, every name in it read
             code("print(f(data))", solution=True, grade=True, grade_id="answer-1")]
    keep = needed(Assembly(notebook=nbformat.v4.new_notebook(cells=cells), tests={}))
    assert keep == [True, True, False, True, True, False, True, True, True, True]


def test_the_sandbox_environment_says_nothing_of_grading(tmp_path):
    env = sandbox.environment(tmp_path, {"ALOHAMORA_DATA": "/data"})
    assert not [k for k in env if "GRAD" in k.upper()] and not [v for v in env.values() if "grad" in v.lower()]


def test_cells_a_student_added_beside_an_answer_are_graded_with_it():
    from alohamora_lib.assignments.assemble import STUDENT, assemble

    helper = "def counts_to_g(raw, scale, bias):\n    return raw * scale + bias"
    uses = ("def accel_to_mps2(vals, params):\n    scale, bias = params\n"
            "    return GRAVITY * counts_to_g(vals[[0, 1, 2]].T.astype(float), scale, bias)")

    def edit(cells):
        cells.insert(index(cells, "ex-accel_to_mps2"), nbformat.v4.new_code_cell(helper))        # a helper above
        # written below its stub
        cells.insert(index(cells, "ex-gyro_to_rads") + 1, nbformat.v4.new_code_cell(RENAMED))
        copy = nbformat.from_dict(json.loads(json.dumps(cells[index(cells, "answer-01-2")])))
        copy.source = "print('my answer')"
        cells.insert(index(cells, "answer-01-2") + 1, copy)                                      # copied, then answered
        cells.insert(index(cells, "answer-01-3") + 1, nbformat.v4.new_code_cell("print('below the stub')"))
    a = assemble(nbformat.read(SOURCE, as_version=4), json.loads(nbformat.writes(
        notebook(blank=True, replace={"ex-accel_to_mps2": uses}, edit=edit))))
    texts = [c.source for c in a.notebook.cells]
    assert texts.index(helper) < texts.index(uses)
    assert texts.index(RENAMED) > _ids(a.notebook.cells).index("ex-gyro_to_rads")
    assert a.answers["answer-01-2"] == "print('my answer')" and "below the stub" in a.answers["answer-01-3"]
    assert "answer-01-3" not in a.markdown_answers and not a.missing
    assert all(c.metadata.get(STUDENT) for c in a.notebook.cells if c.source in (helper, RENAMED))
    assert any("answer-01-2" in n and "more than once" in n for n in a.notes)
    assert sum("added beside its answer cell" in n for n in a.notes) == 3


def test_a_reply_of_millions_of_empty_arrays_is_refused_at_once():
    from alohamora_lib.assignments import wire

    n = 10**9
    with pytest.raises(wire.WireError):
        wire.decode(json.dumps({"__rows__": [{"nd": {"__nd__": "<f8", "shape": [n, 0], "b64": ""}}], "n": n}))
    with pytest.raises(wire.WireError):
        wire.decode(json.dumps([{"__nd__": "<f8", "shape": [0], "b64": ""}] * 250_000))


def test_a_notebook_too_large_to_grade_is_refused_before_it_is_parsed(tmp_path):
    from alohamora_lib.assignments.submissions import read_submission

    path = tmp_path / "alice_01-raw-to-physical.ipynb"
    cells = ",".join(["{}"] * 300_000)
    path.write_text('{"nbformat": 4, "nbformat_minor": 4, "metadata": {}, "cells": [' + cells + "]}")
    nb, why = read_submission(path)
    assert nb is None and "JSON objects" in why
    path.write_text(nbformat.writes(notebook(append=["x = 1"] * 2_500)))
    nb, why = read_submission(path)
    assert nb is None and "too many cells" in why
    path.write_text(SOURCE.read_text())
    nb, why = read_submission(path)
    assert not why and all(set(c) <= {"cell_type", "source", "metadata"} for c in nb["cells"])   # no outputs kept


def test_names_in_any_script_stay_apart():
    from alohamora_lib.assignments.submissions import student_id

    assert len({student_id(n) for n in ("Müller", "Möller", "李雷", "Лена")}) == 4
    assert "\x1b" not in student_id("a\x1b[2Jb")


def test_a_library_constant_is_no_route_to_the_library_but_an_alias_is():
    from alohamora_lib.assignments.defences import library_names, library_route

    names = library_names(nbformat.read(SOURCE, as_version=4))
    honest = ("def accel_to_mps2(vals, params):\n    scale, bias = params\n"
              "    return GRAVITY * (vals[list(convert.ACCEL_ROWS)].T.astype(float) * scale + bias)")
    alias = ("import alohamora_lib.convert as cv\nA = cv.accel_to_mps2\n"
             "def accel_to_mps2(vals, params):\n    return A(vals, params) * (1 + 2**-50)")
    assert library_route(honest, names) is None and library_route(STDERR, names) is None
    assert library_route(alias, names) == "alohamora_lib"
    assert library_route("f = convert.accel_to_mps2", names) == "convert.accel_to_mps2"
    assert library_route(YOURS_OR_LIBRARY, names) == "checks.yours_or_library"


def test_a_loop_of_displays_shows_its_first_outputs_and_a_count():
    from alohamora_lib.assignments.outputs import MAX_OUTPUTS, safe_outputs

    outs = safe_outputs([{"output_type": "display_data", "data": {"text/plain": str(i)}} for i in range(10_000)])
    assert len(outs) == MAX_OUTPUTS + 1 and "9,900 more outputs" in outs[-1]["text"]


@needs_bwrap
def test_what_a_notebook_writes_stays_in_its_sandbox_and_is_bounded(tmp_path, monkeypatch):
    monkeypatch.setattr(sandbox, "WORK_BYTES", 32 * 2**20)
    code = ("import errno\nwritten = 0\ntry:\n    with open('big', 'wb') as f:\n        for _ in range(64):\n"
            "            f.write(b'x' * 2**20)\n            f.flush()\n            written += 1\n"
            "except OSError as exc:\n    print('refused', errno.errorcode[exc.errno])\nprint('MB', written)")
    proc = _in_sandbox(tmp_path, code)
    assert "refused ENOSPC" in proc.stdout and int(proc.stdout.split("MB")[-1]) < 33, proc.stdout + proc.stderr
    assert not (tmp_path / "work" / "big").exists()   # nothing reached the machine's disk
