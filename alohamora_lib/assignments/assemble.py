"""The notebook that is graded: the instructor's source notebook, with the student's answers in its answer cells.

A submission is read for one thing only, the text of its answer cells. Everything else — the cells'
order, the locked cells (imports, fallbacks), the test cells, every cell's metadata, the outputs — comes
from the source notebook, so nothing a student moves, adds, deletes or re-tags changes what runs:

- an answer cell is found by its ``grade_id``; where that id is gone, an autograded exercise's
  function is looked for by name in the student's other code cells (a retyped function), and this
  is said in the result's notes;
- a missing answer gets the release's stub (the source's solution never runs);
- a hand-graded answer left as the stub, with a markdown cell of the student's below it, takes that
  markdown as the answer (it is not "unchanged").

The student's metadata is read defensively: a cell's ``nbgrader`` may be any JSON value. Of the
lesson's own cells, only those that an answer, a test or a locked cell depends on are run
(:func:`prune`): the figures and animations that nothing graded reads are left out.
"""
from __future__ import annotations

import ast
import copy
import re
from dataclasses import dataclass, field

STUB_LINES = {"raise NotImplementedError()", "YOUR ANSWER HERE"}
#: Cell metadata marking a cell of the assembled notebook whose text is the student's (a markdown answer is
#: then shown as plain text in the feedback, never rendered).
STUDENT = "alohamora_student"
#: Cell metadata of a test cell in the assembled notebook: the grader runs the test while the notebook pauses.
TEST = "alohamora_test"


@dataclass
class Assembly:
    """The notebook to run, the tests by grade id (hidden tests included), the student's answer text by grade id,
    the answers that are missing, and notes on how answers were found."""

    notebook: object
    tests: dict
    answers: dict = field(default_factory=dict)
    missing: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    markdown_answers: set = field(default_factory=set)


def nbgrader_meta(cell) -> dict:
    """A cell's ``nbgrader`` metadata as a dict (empty for anything else: a student may have written any value)."""
    meta = cell.get("metadata") if isinstance(cell, dict) else None
    value = meta.get("nbgrader") if isinstance(meta, dict) else None
    return value if isinstance(value, dict) else {}


def grade_id(cell) -> str | None:
    """A cell's grade id, or None where it has none (or one that is not a string)."""
    gid = nbgrader_meta(cell).get("grade_id")
    return gid if isinstance(gid, str) and gid else None


def cell_text(cell) -> str:
    """A cell's source as one string (a list of lines joined; anything else is no text)."""
    source = cell.get("source", "") if isinstance(cell, dict) else ""
    if isinstance(source, list):
        return "".join(s for s in source if isinstance(s, str))
    return source if isinstance(source, str) else ""


def is_stub(code: str) -> bool:
    """Whether an answer is still the release's stub (only comments, the stub line, blank lines)."""
    lines = [line.split("#")[0].strip() for line in code.splitlines()]
    return all(not line or line in STUB_LINES for line in lines)


def stub(source: str, markdown: bool = False) -> str:
    """The release's text of a solution cell, as nbgrader's ``generate_assignment`` makes it: each
    ``### BEGIN SOLUTION`` ... ``### END SOLUTION`` region replaced by ``# YOUR CODE HERE`` and
    ``raise NotImplementedError()`` at its indentation (the whole cell where it has no region)."""
    if markdown:
        return "YOUR ANSWER HERE"
    out, inside, found = [], False, False
    for line in source.splitlines():
        if line.strip() == "### BEGIN SOLUTION":
            indent = line[: len(line) - len(line.lstrip())]
            out += [f"{indent}# YOUR CODE HERE", f"{indent}raise NotImplementedError()"]
            inside = found = True
        elif line.strip() == "### END SOLUTION":
            inside = False
        elif not inside:
            out.append(line)
    return "\n".join(out) if found else "# YOUR CODE HERE\nraise NotImplementedError()"


def defined_functions(code: str) -> set[str]:
    """The names of the functions a cell defines at its top level (by ``def``), none if it does not parse."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError):
        return set(re.findall(r"(?m)^def (\w+)", code))
    return {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}


def _is_solution(cell) -> bool:
    return bool(nbgrader_meta(cell).get("solution"))


def _is_test(cell) -> bool:
    meta = nbgrader_meta(cell)
    return bool(meta.get("grade")) and not meta.get("solution")


def _student_cells(submitted) -> list[tuple[str, str, str | None]]:
    """``(cell type, text, grade id)`` of every cell of the submission, read leniently."""
    cells = submitted.get("cells", []) if isinstance(submitted, dict) else []
    return [(c.get("cell_type") if isinstance(c.get("cell_type"), str) else "", cell_text(c), grade_id(c))
            for c in (cells if isinstance(cells, list) else []) if isinstance(c, dict)]


def _retyped(student: list, known: set, names: list[str]) -> tuple[str, list[int]] | None:
    """The student's code cells (without a known grade id) that define ``names``, the last definition of each,
    joined in notebook order, and their cell numbers; None if one of the names is defined nowhere."""
    last = {}
    for k, (kind, text, gid) in enumerate(student):
        if kind == "code" and gid not in known:
            for name in defined_functions(text) & set(names):
                last[name] = k
    if not names or set(last) != set(names):
        return None
    picked = sorted(set(last.values()))
    return "\n\n".join(student[k][1] for k in picked), [k + 1 for k in picked]


def _markdown_below(student: list, k: int, known: set, released: set) -> str | None:
    """The text of a markdown cell of the student's right below cell ``k`` (not one of the source's: no known grade
    id, and a text that none of the source's markdown cells has, as released), if any."""
    if k + 1 < len(student):
        kind, text, gid = student[k + 1]
        if kind == "markdown" and gid not in known and text.strip() and text.strip() not in released:
            return text
    return None


def _released_markdown(source_nb) -> set[str]:
    """The source's markdown texts, as written and as the release has them (links rewritten for the course)."""
    from .course import course_links

    texts = [c.source for c in source_nb.cells if c.cell_type == "markdown"]
    return {t.strip() for t in texts} | {course_links(t).strip() for t in texts}


def assemble(source_nb, submitted) -> Assembly:
    """The notebook to grade: ``source_nb``'s cells in its order, the student's answer texts in its solution cells
    (``submitted``: the submission's JSON as a dict, or a notebook node), outputs and student metadata dropped."""
    import nbformat

    student = _student_cells(submitted)
    where = {}
    for k, (_, _, gid) in enumerate(student):
        where.setdefault(gid, k)  # the first cell of an id: a duplicated cell counts once, as the first
    known = {grade_id(c) for c in source_nb.cells} - {None}
    released = _released_markdown(source_nb)
    solutions = {grade_id(c): c.source for c in source_nb.cells if _is_solution(c)}
    out = Assembly(notebook=copy.deepcopy(source_nb), tests={})
    cells = []
    for cell in out.notebook.cells:
        gid = grade_id(cell)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        cell.metadata.pop(STUDENT, None)
        cell.metadata.pop(TEST, None)
        if gid and _is_test(cell):
            out.tests[gid] = cell.source
            cell.source = f"# the grader runs the test {gid} here"
            cell.metadata[TEST] = gid
        cells.append(cell)
        if not (gid and _is_solution(cell)):
            continue
        markdown = cell.cell_type == "markdown"
        if gid in where:
            text = student[where[gid]][1]
            below = _markdown_below(student, where[gid], known, released) if is_stub(text) else None
        else:
            names = re.findall(r"(?m)^def (\w+)", solutions[gid]) if gid.startswith("ex-") else []
            found = _retyped(student, known, names)
            below = None
            if found is None:
                text = stub(solutions[gid], markdown)
                out.missing.append(gid)
            else:
                text, numbers = found
                out.notes.append(f"{gid}: its answer cell was not found (deleted?); graded the "
                                 f"{', '.join(names)} defined in the submission's cell {', '.join(map(str, numbers))}")
        cell.source = text
        cell.metadata[STUDENT] = True
        out.answers[gid] = text
        if below is not None:
            answer = nbformat.v4.new_markdown_cell(below, metadata={STUDENT: True})
            cells.append(answer)
            out.answers[gid] = below
            out.markdown_answers.add(gid)
    out.notebook.cells = cells
    out.notebook.metadata = {k: v for k, v in out.notebook.metadata.items() if k in ("kernelspec", "language_info")}
    for cell in out.notebook.cells:
        cell.pop("attachments", None)
        cell.pop("id", None)
    out.notebook.nbformat, out.notebook.nbformat_minor = 4, 4
    return out


# --- what grading needs to run --------------------------------------------------------------------------------

#: Names whose use means a cell's effects cannot be read from its text: it is always run.
OPAQUE = frozenset({"globals", "locals", "vars", "exec", "eval", "get_ipython", "__builtins__", "setattr", "delattr"})


_SCOPES = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ListComp, ast.SetComp, ast.DictComp,
           ast.GeneratorExp, ast.ClassDef)


def _scan(node, modules: set, out: dict) -> None:
    """Fill ``out["bound"]``, ``out["used"]`` (in order of evaluation, roughly: a name read before this statement
    binds it) and ``out["mutated"]`` for ``node``; a nested function, class or comprehension is a scope of its own,
    whose free names count as read (a function reads them when called)."""
    if isinstance(node, _SCOPES) and node is not out.get("top"):
        inner = {"bound": set(), "used": set(), "mutated": set(), "top": node}
        args = node.args if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) else None
        if args is not None:
            inner["bound"] |= {a.arg for a in [*args.posonlyargs, *args.args, *args.kwonlyargs, args.vararg, args.kwarg]
                               if a is not None}
            for default in [*args.defaults, *[d for d in args.kw_defaults if d is not None]]:
                _scan(default, modules, out)
        for decorator in getattr(node, "decorator_list", []):
            _scan(decorator, modules, out)
        if isinstance(node, ast.ClassDef):
            for base in node.bases:
                _scan(base, modules, out)
        body = node.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) else \
            [node.body] if isinstance(node, ast.Lambda) else [*node.generators, getattr(node, "elt", None),
                                                             getattr(node, "key", None), getattr(node, "value", None)]
        for child in body:
            if child is not None:
                _scan(child, modules, inner)
        out["used"] |= inner["used"] - inner["bound"]
        out["mutated"] |= inner["mutated"] - inner["bound"]
        if hasattr(node, "name"):
            out["bound"].add(node.name)
        return
    if isinstance(node, ast.Name):
        (out["bound"] if isinstance(node.ctx, (ast.Store, ast.Del)) else out["used"]).add(node.id)
    elif isinstance(node, (ast.Import, ast.ImportFrom)):
        out["bound"] |= {(a.asname or a.name).split(".")[0] for a in node.names}
    elif isinstance(node, (ast.Global, ast.Nonlocal)):
        out["mutated"] |= set(node.names)
    elif isinstance(node, (ast.Subscript, ast.Attribute)) and isinstance(node.ctx, (ast.Store, ast.Del)):
        out["mutated"].add(_root(node))
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and _root(node.func) not in modules:
        out["mutated"].add(_root(node.func))
    for child in ast.iter_child_nodes(node):
        _scan(child, modules, out)


def _effects(code: str, modules: set) -> tuple[set, set, set] | None:
    """``(rebinds, mutates, reads)``: the names a cell binds, the names whose object it may change (an item or
    attribute set, a method called, ``global``), and the names it reads before binding them itself (a function's
    body reads its free names when called: they count); None if it cannot be read (a magic, a syntax error, a name
    in :data:`OPAQUE`)."""
    if any(line.lstrip()[:1] in ("%", "!") for line in code.splitlines()):
        return None
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError):
        return None
    rebinds, mutates, reads = set(), set(), set()
    for statement in tree.body:
        out = {"bound": set(), "used": set(), "mutated": set()}
        _scan(statement, modules, out)
        if out["used"] & OPAQUE:
            return None
        reads |= out["used"] - rebinds   # what earlier statements of the cell bound is its own
        rebinds |= out["bound"]
        mutates |= out["mutated"]
    return rebinds, mutates - {None}, reads


def _root(node) -> str | None:
    while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call)):
        node = node.func if isinstance(node, ast.Call) else node.value
    return node.id if isinstance(node, ast.Name) else None


def needed(assembly: Assembly) -> list[bool]:
    """For each cell of the assembled notebook, whether grading must run it: the answer, test and locked cells, the
    cells that use what the student's answers define (the feedback shows what the student's functions did), any
    cell whose effects cannot be read from its text, and every cell that binds or changes a name such a cell reads
    later (found backwards, cell by cell). The rest only shows (a figure, an animation) and is not run."""
    cells = assembly.notebook.cells
    modules = {n for c in cells if c.cell_type == "code" for n in _imported(c.source)}
    written = set()  # the names the student's answers bind: a cell that uses them shows what they do
    for cell in cells:
        if cell.cell_type == "code" and nbgrader_meta(cell).get("solution"):
            effects = _effects(cell.source, modules)
            written |= effects[0] if effects else set()
    keep, wanted = [False] * len(cells), set()
    for k in range(len(cells) - 1, -1, -1):
        cell = cells[k]
        if cell.cell_type != "code":
            keep[k] = True
            continue
        meta = nbgrader_meta(cell)
        source = assembly.tests.get(cell.metadata.get(TEST), cell.source) if cell.metadata.get(TEST) else cell.source
        effects = _effects(source, modules)
        root = effects is None or bool(meta.get("solution") or meta.get("locked") or cell.metadata.get(TEST)) or \
            bool(effects[2] & written)
        if effects is None:
            keep[k] = True
            continue
        rebinds, mutates, reads = effects
        if root or (rebinds | mutates) & wanted:
            keep[k] = True
            wanted = (wanted - rebinds) | reads | (mutates & wanted)
    return keep


def _imported(code: str) -> set[str]:
    try:
        tree = ast.parse("\n".join("" if ln.lstrip()[:1] in ("%", "!") else ln for ln in code.splitlines()))
    except (SyntaxError, ValueError):
        return set()
    return {(a.asname or a.name).split(".")[0] for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
            for a in node.names}


def prune(assembly: Assembly) -> int:
    """Leave out of the assembled notebook the code cells that grading does not need (:func:`needed`); how many."""
    keep = needed(assembly)
    assembly.notebook.cells = [c for c, k in zip(assembly.notebook.cells, keep) if k]
    return keep.count(False)
