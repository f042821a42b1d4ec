"""The package's shape: no import cycle, display code imported only on demand, one list of estimators, short
functions."""
import ast
import io
import subprocess
import sys
import tokenize
from pathlib import Path

import alohamora_lib

PACKAGE = Path(alohamora_lib.__file__).parent


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path) -> set[str]:
    """Modules of the package that ``path`` imports at module level or inside functions."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:  # "from . import metrics" imports a module
                candidate = f"{target}.{alias.name}"
                found.add(candidate if (PACKAGE.parent / candidate.replace(".", "/")).with_suffix(".py").exists()
                          or (PACKAGE.parent / candidate.replace(".", "/")).is_dir() else target)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return {m for m in found if m.startswith("alohamora_lib") and m != name}


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every cycle a depth-first walk of ``graph`` (module -> modules it imports) meets."""
    cycles, state = [], {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return cycles


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    assert find_cycles({"a": {"b"}, "b": set()}) == []


def test_the_package_has_no_import_cycle():
    graph = {module_name(p): imports_of(p) for p in PACKAGE.rglob("*.py")}
    assert "alohamora_lib.estimators.common" in graph["alohamora_lib.estimators.complementary"]
    cycles = find_cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_importing_the_library_and_estimating_needs_no_display_packages():
    code = ("import sys\n"
            "for blocked in ('ipywidgets', 'ipympl', 'IPython', 'matplotlib'): sys.modules[blocked] = None\n"
            "import numpy as np, alohamora_lib as al\n"
            "t = np.arange(100) * 0.01; g = np.zeros((100, 3)); a = np.tile([0, 0, 9.81], (100, 1))\n"
            "for e in al.ESTIMATORS.values(): e.run(t, g, a)\n"
            "from alohamora_lib import cli, pipeline, preparation\n"
            "print('ok')\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


def test_ruff_finds_nothing():
    """The linter's rules (pyproject.toml, [tool.ruff]) over the library, the tests, the benchmarks and the tools."""
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], cwd=PACKAGE.parent,
                          capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-1000:]


def test_every_subpackage_is_installed():
    """A plain ``pip install .`` installs only the packages pyproject.toml lists: each folder of modules is one."""
    import tomllib

    listed = set(tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    folders = {module_name(p) for p in PACKAGE.rglob("__init__.py")}
    assert folders and folders <= listed, sorted(folders - listed)


def test_no_module_imports_another_ones_private_names():
    """What one module uses of another is public (no leading underscore); aliases of public names are fine."""
    private = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("alohamora_lib")):
                private += [f"{path.relative_to(PACKAGE)}: {alias.name}" for alias in node.names
                            if alias.name.startswith("_") and not alias.name.startswith("__")]
    assert not private, private


#: The longest a function of the library may be, in lines of code (its docstring, blank lines and comments not counted).
MAX_FUNCTION_LINES = 60


def function_lengths(source: str) -> dict[str, int]:
    """``{"name": lines of code}`` of every function in ``source`` (methods as ``Class.name``): the lines that
    hold code, not counting docstrings, blank lines or lines with only a comment; a nested function counts in its
    outer one too."""
    tree = ast.parse(source)
    code = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                            tokenize.ENDMARKER):
            code.update(range(tok.start[0], tok.end[0] + 1))
    for node in ast.walk(tree):  # docstrings are not code
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Module)) and node.body \
                and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant) \
                and isinstance(node.body[0].value.value, str):
            code -= set(range(node.body[0].lineno, node.body[0].end_lineno + 1))
    lengths = {}

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lengths[prefix + child.name] = len(code & set(range(child.lineno, child.end_lineno + 1)))
            visit(child, prefix + child.name + "." if isinstance(child, ast.ClassDef) else prefix)

    visit(tree, "")
    return lengths


def test_the_length_counter_skips_docstrings_blank_lines_and_comments():
    body = "\n".join(f"    x{i} = {i}  # a comment" for i in range(3))
    source = (f'class A:\n    def f(self):\n        """Doc\n\n        string."""\n\n        # only a comment\n'
              f'        return (1,\n                2)\n\n\ndef g():\n{body}\n\n    return x0\n')
    assert function_lengths(source) == {"A.f": 3, "g": 5}


def test_no_function_of_the_library_is_over_60_lines_of_code():
    long = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        for name, lines in function_lengths(path.read_text()).items():
            if lines > MAX_FUNCTION_LINES:
                long[f"{path.relative_to(PACKAGE).as_posix()}:{name}"] = lines
    assert not long, long


LESSONS = sorted((PACKAGE.parent / "notebooks").glob("*.ipynb"))
#: Longest code cell of a lesson: one idea a cell; figures are drawn by ``viz.figures``.
MAX_CODE_CELL = 30


def lesson_code(path: Path) -> list[str]:
    """The sources of the notebook's code cells."""
    import json

    return ["".join(c["source"]) for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]


def test_no_code_cell_of_a_lesson_is_over_30_lines():
    long = {f"{p.name} code cell {i}": n for p in LESSONS for i, src in enumerate(lesson_code(p))
            if (n := len(src.strip("\n").splitlines())) > MAX_CODE_CELL}
    assert LESSONS and not long, f"code cells over {MAX_CODE_CELL} lines (move the plotting into viz.figures): {long}"


def test_lessons_handle_warnings_one_way_and_write_no_number_the_library_names():
    """Warnings through ``show_warnings`` only; g, the dropout level and the ADC's full scale by name."""
    import re

    from alohamora_lib.constants import ADC_FULL_SCALE, GRAVITY
    from alohamora_lib.diagnostics import DROPOUT_LEVEL

    named = {str(GRAVITY): "GRAVITY", str(DROPOUT_LEVEL): "DROPOUT_LEVEL", str(ADC_FULL_SCALE): "ADC_FULL_SCALE"}
    found = []
    for path in LESSONS:
        for src in lesson_code(path):
            code = "\n".join(line.split("#")[0] for line in src.splitlines())  # not the comments
            warned = re.findall(r"warnings\.(catch_warnings|simplefilter)", code)
            numbers = re.findall(r"(?<![\w.])(9\.81|383|1023)(?![\w.])", code)
            found += [f"{path.name}: warnings.{w}" for w in warned]
            found += [f"{path.name}: {n} (use {named[n]})" for n in numbers]
    assert not found, found
