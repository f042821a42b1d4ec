"""Grading's defences, one test each: the kernel's one function, the library's routes, the twins, the published
solution, the notes; and the classroom's imports (no edit of sys.modules on import, the site apart)."""
import ast
import contextlib
import io
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import checks
from alohamora_lib.assignments import defences, kernel, wire, worker


def _in_a_kernel(namespace: dict, request: dict) -> dict:
    """What the worker reads back of one call: the kernel's source run in ``namespace`` (the notebook's), then the
    worker's call code, its display caught as IPython's ``display`` prints it outside a kernel."""
    source, function = worker.kernel_code()
    exec(compile(source, worker.KERNEL, "exec"), namespace)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(worker.call_code(function, request), namespace)
    return ast.literal_eval(printed.getvalue())[worker.MIME]


def _request(name, *args, iterate=False):
    return {"call": name, "args": wire.encode((list(args), {})), "iterate": iterate}


def test_the_kernel_calls_the_notebook_function_by_the_name_the_worker_reads_from_the_kernel_module():
    source, function = worker.kernel_code()
    assert callable(getattr(kernel, function)) and source.startswith(f"def {function}(")
    namespace = {"double": lambda x: 2 * np.asarray(x)}
    reply = _in_a_kernel(namespace, _request("double", np.arange(3.0)))
    assert np.array_equal(wire.decode(reply["ok"]), [0.0, 2.0, 4.0])
    assert set(namespace) == {"double", function, "__builtins__"}  # one name added to the notebook's


def test_the_kernel_runs_a_filters_loop_in_one_call():
    reply = _in_a_kernel({"step": lambda h, a: h + a}, _request("step", np.zeros(2), [(1.0,), (2.0,)], iterate=True))
    assert np.array_equal(wire.decode(reply["ok"]), [[1.0, 1.0], [3.0, 3.0]])


def test_the_kernel_tells_a_missing_name_from_a_keyerror_of_the_students_own():
    assert _in_a_kernel({}, _request("absent")) == {"error": ["NameError", "name 'absent' is not defined"]}
    reply = _in_a_kernel({"lookup": lambda key: {}[key]}, _request("lookup", "x"))
    assert reply == {"error": ["KeyError", "'x'"]}


def test_the_worker_refuses_a_kernel_file_of_two_functions(tmp_path):
    path = tmp_path / "kernel.py"
    path.write_text("def a():\n    pass\n\n\ndef b():\n    pass\n")
    with pytest.raises(ValueError, match=r"kernel.py: the kernel's code must define one function, it defines"):
        worker.kernel_code(str(path))


def test_a_table_of_the_checks_is_a_route_by_its_own_name_not_a_string(monkeypatch):
    assert defences.library_call("f = REFERENCES['slerp']", ["slerp"]) == "checks.REFERENCES"
    assert defences.library_call("f = PROBES  # not REFERENCES", ["slerp"]) == "checks.PROBES"
    assert defences.library_call("def slerp(R, ts, t):\n    # REFERENCES would do\n    return R", ["slerp"]) is None
    monkeypatch.setattr(checks, "ANSWERS", checks.REFERENCES, raising=False)  # a table renamed: still found
    assert defences.library_call("f = ANSWERS['slerp']", ["slerp"]) == "checks.ANSWERS"


def test_a_route_through_a_name_the_lesson_binds_is_found():
    library = {"convert": __import__("alohamora_lib.convert", fromlist=["convert"]), "checks": checks}
    assert defences.library_route("f = convert.accel_to_mps2", library) == "convert.accel_to_mps2"
    assert defences.library_route("n = convert.ACCEL_ROWS", library) is None  # a constant is data
    assert defences.library_route("g = getattr(np, 'sum')", library) == "getattr"
    assert defences.library_route("f = checks.yours_or_library(f)", library) == "checks.yours_or_library"


@pytest.mark.parametrize("a, b, same", [
    (np.array([1.0, 2.0]), np.array([1.0, 2.0]), True),
    (np.array([1.0, 2.0]), np.array([1.0, np.nextafter(2.0, 3.0)]), False),  # one bit off
    (Rotation.from_rotvec([0.1, 0, 0]), Rotation.from_rotvec([0.1, 0, 0]), True),
    ((np.ones(2), 1.5), [np.ones(2), 1.5], True),
    ((np.ones(2), 1.5), (np.ones(2),), False),
    ("1.0", 1.0, False),
])
def test_twins_are_the_same_bit_for_bit(a, b, same):
    assert defences.same_bits(a, b) is same


def test_the_published_solution_is_found_under_new_names_but_a_short_one_never():
    published = ("def accel_to_mps2(vals, params):\n    scale, bias = params\n"
                 "    raw = vals[[0, 1, 2]].T.astype(float)\n    return GRAVITY * (raw * scale + bias)\n")
    renamed = published.replace("raw", "counts").replace("scale, bias", "s, b").replace("* scale + bias", "* s + b")
    assert defences.matches_published(renamed + "# mine\n", published)
    assert not defences.matches_published(renamed.replace("GRAVITY *", "9.81 *"), published)
    short = "def alpha_from_tau(tau, dt=0.01):\n    return np.exp(-dt / tau)\n"
    assert not defences.matches_published(short, short)


def test_the_notes_say_the_route_the_twins_and_the_published_copy():
    answer = "def slerp(R, ts, t):\n    return align.slerp(R, ts, t)\n"
    reason, note = defences.notes(answer, ["slerp"], {}, ["slerp"], None)
    assert reason == ("note: the solution calls the library (align.slerp); slerp returns exactly what the "
                      "library's returns on fresh random inputs; full marks by the course's policy") and note == ""
    assert defences.notes("def slerp(R, ts, t):\n    return R\n", ["slerp"], {}, [], None) == ("", "")


def test_no_import_edits_sys_modules_or_imports_nbgrader_and_the_site_finds_the_lessons_without_the_grader():
    """One process (an interpreter's start is most of the time): the site, then the library's commands and checks,
    then the classroom package, each imported as a student's or an instructor's code would."""
    code = ("import sys, alohamora_lib.site\n"
            "print('alohamora_lib.assignments' in sys.modules)\n"
            "import alohamora_lib.cli, alohamora_lib.checks, alohamora_lib.assignments as a\n"
            "print('nbgrader' in sys.modules)\n"
            "print('rfc3987_syntax' in sys.modules and sys.modules['rfc3987_syntax'] is None)\n"
            "from alohamora_lib.assignments.startup import skip_iri_parser\n"
            "skip_iri_parser()\n"
            "print(sys.modules['rfc3987_syntax'] is None, a.NOTEBOOKS == alohamora_lib.site.NOTEBOOKS)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False", "False", "True", "True"], out
