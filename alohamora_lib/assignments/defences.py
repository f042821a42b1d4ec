"""Grading's defences in one place: how a passing solution that is not the student's own work is told.

Each defence is a function of the solution's text or its results, none of them a verdict: a solution still gets the
points its results earn, and the grader adds a note. :func:`library_call` and :func:`library_route` find the
library's code reached from a solution (a call, an import, an alias, a table of the checks, a name that runs code
by name); :func:`same_bits` compares a student's results with the library's on fresh probes, bit for bit (the
grader's twins: a call of the library by any route); :func:`matches_published` finds the published solution
under new comments, layout and names; :func:`notes` words them for the score table. The walls around the
student's code are :mod:`.sandbox`'s (processes, files, memory) and :mod:`.kernel`'s (one function in the
kernel); the checks run in the grader's process (:mod:`.autograde`).
"""
from __future__ import annotations

import ast
import contextlib
import re

from .assemble import is_stub


def _tables() -> dict:
    """The checks' public tables of the library's functions (``REFERENCES``, ``CHECKS``, ``PROBES``), by name: a
    solution that names one reaches the library's code through it."""
    from .. import checks

    return {name: value for name, value in vars(checks).items() if isinstance(value, dict) and value
            and all(callable(v) for v in value.values())}


def library_call(code: str, writes: list[str]) -> str | None:
    """What in a solution cell calls the library's version of the functions it should write, or None."""
    code = "\n".join(line.split("#")[0] for line in code.splitlines())
    table = next((name for name in _tables() if re.search(rf"\b{name}\b", code)), None)
    if table:
        return f"checks.{table}"
    for name in writes:
        m = re.search(rf"\b\w+\s*\.\s*{name}\s*\(", code)
        if m:
            return m.group(0).replace(" ", "").rstrip("(")
        if re.search(rf"(?m)^\s*from\s+alohamora_lib\S*\s+import\s.*\b{name}\b", code):
            return f"imports {name} from alohamora_lib"
    return None


#: Names in a solution that run code by name, reach other modules, frames, objects or threads, or reset a hook: the
#: routes by which a function can hand its work to the library without naming a library function.
DYNAMIC = frozenset({"exec", "eval", "compile", "__import__", "importlib", "getattr", "globals", "vars", "locals",
                     "setprofile", "settrace", "threading", "concurrent", "multiprocessing", "inspect", "gc",
                     "_getframe", "f_globals", "f_back", "__globals__", "__closure__", "__code__", "__dict__",
                     "__subclasses__", "__builtins__", "builtins", "modules", "alohamora_lib"})


def library_names(source_nb) -> dict:
    """The names that the source notebook's own code cells bind to the library's modules, functions and classes,
    with what they are bound to (``from alohamora_lib import convert, prepare`` binds ``convert`` and ``prepare``;
    constants are left out)."""
    import importlib
    import inspect

    from .assemble import nbgrader_meta

    names = {}
    for cell in source_nb.cells:
        if cell.cell_type != "code" or nbgrader_meta(cell).get("solution"):
            continue
        code = "\n".join("" if line.lstrip()[:1] in ("%", "!") else line for line in cell.source.splitlines())
        try:
            tree = ast.parse(code)  # IPython's magics left out
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "alohamora_lib":
                module = importlib.import_module(node.module)
                for alias in node.names:
                    value = getattr(module, alias.name, None)
                    if value is None:
                        with contextlib.suppress(ImportError):
                            value = importlib.import_module(f"{node.module}.{alias.name}")
                    if inspect.ismodule(value) or callable(value):
                        names[alias.asname or alias.name] = value
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("alohamora_lib"):
                        names[(a.asname or a.name).split(".")[0]] = importlib.import_module(a.name.split(".")[0])
    return names


def _reaches_code(node, library: dict) -> bool:
    """Whether a name or an attribute chain on one (``convert.accel_to_mps2``) is a library function, class or module
    used as such: a module's constants (``convert.ACCEL_ROWS``) are data, not a route."""
    import inspect

    chain = []
    while isinstance(node, ast.Attribute):
        chain.append(node.attr)
        node = node.value
    if not hasattr(node, "id") or node.id not in library:
        return False
    value = library[node.id]
    for attr in reversed(chain):
        value = getattr(value, attr, None)
    return value is not None and (callable(value) or (inspect.ismodule(value) and not chain))


def library_route(code: str, library: dict) -> str | None:
    """The first name in a solution through which it reaches the library's code (a function, class or module bound
    to one of ``library``'s names, used as such) or runs code by name (:data:`DYNAMIC`), or None. Honest arithmetic
    does neither, a library constant included."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError):
        return None
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            name = (node.module if isinstance(node, ast.ImportFrom) and node.module else node.names[0].name)
            if name.split(".")[0] in DYNAMIC:
                return name.split(".")[0]
            continue
        name = node.id if isinstance(node, ast.Name) else node.attr if isinstance(node, ast.Attribute) else None
        if name in DYNAMIC:
            return name
        if isinstance(node, ast.Name) and node.id in library:
            top = node
            while isinstance(parents.get(top), ast.Attribute):
                top = parents[top]
            if _reaches_code(top, library):
                return ast.unparse(top)
    return None


def same_bits(a, b) -> bool:
    """Whether two results are the same bit for bit (arrays, rotations, numbers, nested tuples and lists)."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    if isinstance(a, Rotation) and isinstance(b, Rotation):
        return np.array_equal(a.as_quat(), b.as_quat())
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(same_bits(x, y) for x, y in zip(a, b, strict=True))
    try:
        x, y = np.asarray(a), np.asarray(b)
        return x.shape == y.shape and x.dtype.kind in "biuf" and y.dtype.kind in "biuf" and bool(np.array_equal(x, y))
    except (TypeError, ValueError):
        return False


# --- the published solution -----------------------------------------------------------------------------------

class _Canonical(ast.NodeTransformer):
    """Names bound in the code (arguments, assigned names, loop variables) renamed ``v0, v1, ...`` in order of
    first binding, so that renaming a local variable changes nothing; docstrings dropped."""

    def __init__(self, bound: list[str]):
        self.names = {name: f"v{k}" for k, name in enumerate(dict.fromkeys(bound))}

    def visit_Name(self, node):
        node.id = self.names.get(node.id, node.id)
        return node

    def visit_arg(self, node):
        node.arg = self.names.get(node.arg, node.arg)
        node.annotation = None
        return node


def _bound(tree) -> list[str]:
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.arg):
            names.append(node.arg)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.append(node.id)
    return names


def _normalised(code: str) -> str | None:
    """The solution's syntax tree without docstrings, comments, layout or the names of its local variables (None
    if it does not parse)."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError):
        return None
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and \
                isinstance(getattr(body[0], "value", None), ast.Constant) and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    tree = _Canonical(_bound(tree)).visit(tree)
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
    """Whether a solution cell is the published solution, but for comments, docstrings, layout and the names of its
    local variables (solutions of fewer than :data:`MIN_FLAGGED_STATEMENTS` statements a function are never flagged:
    every correct one is alike)."""
    a, b = _normalised(submitted), _normalised(solution)
    return (a is not None and a == b and not is_stub(submitted)
            and _longest_body(solution) >= MIN_FLAGGED_STATEMENTS)


def notes(answer: str, writes, library: dict, twins: list[str], published: str | None) -> tuple[str, str]:
    """``(reason, note)`` of a passing solution ``answer`` (empty where nothing is flagged): the reason names the
    library's code it reaches (:func:`library_call`, :func:`library_route`) and the functions among ``writes`` that
    are the library's twins; the note says it is the published solution ``published`` (:func:`matches_published`)."""
    route = library_call(answer, writes) or library_route(answer, library)
    reason = ""
    if route:
        same = (f"; {', '.join(twins)} returns exactly what the library's returns on fresh random inputs"
                if twins else "")
        reason = f"note: the solution calls the library ({route}){same}; full marks by the course's policy"
    note = ""
    if published is not None and matches_published(answer, published):
        note = ("the same code as the published solution (the source notebooks are public), but for comments, "
                "layout and the names of local variables")
    return reason, note
