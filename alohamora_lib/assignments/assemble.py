"""The notebook that is graded: the instructor's source notebook, with the student's answers in its answer cells.

A submission is read for one thing only, the text of its answer cells. Everything else — the cells'
order, the locked cells (imports, fallbacks), the test cells, every cell's metadata, the outputs — comes
from the source notebook, so nothing a student moves, adds, deletes or re-tags changes what runs:

- an answer cell is found by its ``grade_id``; where that id is gone, an autograded exercise's
  function is looked for by name in the student's other code cells (a retyped function), and this
  is said in the result's notes;
- a missing answer gets the release's stub (the source's solution never runs);
- the cells a student added right beside an answer cell (a helper above it, a function, code or a
  markdown answer below it) are graded with it, and the notes say so; a hand-graded answer left as
  the stub with a markdown cell of the student's below it takes that markdown as the answer (it is
  not "unchanged"); of an answer cell copied (its id twice), the last that is not the stub counts.

The student's metadata is read defensively: a cell's ``nbgrader`` may be any JSON value. Of the
lesson's own cells, only those that an answer, a test or a locked cell depends on are run
(:func:`prune`): the figures and animations that nothing graded reads are left out.
"""
from __future__ import annotations

import ast
import copy
import re
from dataclasses import dataclass, field

from . import worker

STUB_LINES = {"raise NotImplementedError()", "YOUR ANSWER HERE"}
#: Cell metadata marking a cell of the assembled notebook whose text is the student's (a markdown answer is
#: then shown as plain text in the feedback, never rendered).
STUDENT = "alohamora_student"
#: Cell metadata of a test cell in the assembled notebook: the grader runs the test while the notebook pauses
#: (the worker's, which reads it: one name, defined where the library is not imported).
TEST = worker.TEST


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


def _released(source_nb) -> set[str]:
    """The source's cell texts, as written and as the release has them (links rewritten for the course): a cell of
    the submission with one of these texts is the lesson's own, not one the student added."""
    from .course import course_links

    texts = [c.source for c in source_nb.cells if not _is_solution(c)]
    return {t.strip() for t in texts} | {course_links(t).strip() for t in texts}


def _answer_cells(student: list, answers: set) -> dict:
    """Each answer's cell in the submission, by grade id: the one cell of that id, or of several (a cell copied in
    JupyterLab keeps its id) the last that is not the stub."""
    found: dict = {}
    for k, (_, _, gid) in enumerate(student):
        if gid in answers:
            found.setdefault(gid, []).append(k)
    return {gid: next((k for k in reversed(ks) if not is_stub(student[k][1])), ks[0]) for gid, ks in found.items()}


def _beside(student: list, answers: dict, known: set, released: set) -> dict:
    """The cells a student added beside each answer, by grade id: ``(before, after)`` lists of cell numbers, those
    right above the answer cell (code only) and right below it, up to the next cell of the lesson's own. A cell
    between two answers goes with the one above it."""
    def added(k):
        kind, text, gid = student[k]
        return gid not in known and kind in ("code", "markdown") and text.strip() and text.strip() not in released
    taken, beside = set(), {}
    for gid, k in sorted(answers.items(), key=lambda item: item[1]):
        after = []
        j = k + 1
        while j < len(student) and (added(j) or not student[j][1].strip()) and j not in answers.values():
            if added(j):
                after.append(j)
            j += 1
        before = []
        j = k - 1
        while j >= 0 and j not in taken and (added(j) or not student[j][1].strip()) and j not in answers.values():
            if added(j) and student[j][0] == "code":
                before.insert(0, j)
            j -= 1
        taken |= set(after) | set(before)
        beside[gid] = (before, after)
    return beside


def assemble(source_nb, submitted) -> Assembly:
    """The notebook to grade: ``source_nb``'s cells in its order, the student's answer texts in its solution cells
    (``submitted``: the submission's JSON as a dict, or a notebook node), with the cells the student added right
    beside an answer (a helper above it, a function or a markdown answer below it); outputs, metadata and every
    other cell of the submission dropped."""
    import nbformat

    student = _student_cells(submitted)
    known = {grade_id(c) for c in source_nb.cells} - {None}
    where = _answer_cells(student, {grade_id(c) for c in source_nb.cells if _is_solution(c)} - {None})
    beside = _beside(student, where, known, _released(source_nb))
    solutions = {grade_id(c): c.source for c in source_nb.cells if _is_solution(c)}
    copies = {gid for gid in where if sum(g == gid for _, _, g in student) > 1}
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
        if not (gid and _is_solution(cell)):
            cells.append(cell)
            continue
        before, after = beside.get(gid, ([], []))
        if gid in where:
            text = student[where[gid]][1]
        else:
            names = re.findall(r"(?m)^def (\w+)", solutions[gid]) if gid.startswith("ex-") else []
            found = _retyped(student, known, names)
            if found is None:
                text = stub(solutions[gid], cell.cell_type == "markdown")
                out.missing.append(gid)
            else:
                text, numbers = found
                out.notes.append(f"{gid}: its answer cell was not found (deleted?); graded the "
                                 f"{', '.join(names)} defined in the submission's cell {', '.join(map(str, numbers))}")
        if gid in copies:
            out.notes.append(f"{gid}: the submission has this answer cell more than once; graded cell {where[gid] + 1}")
        if before or after:
            out.notes.append(f"{gid}: graded with the {len(before) + len(after)} cell(s) added beside its answer cell "
                             f"(cell {', '.join(str(k + 1) for k in before + after)} of the submission)")
        for k in before:
            cells.append(nbformat.v4.new_code_cell(student[k][1], metadata={STUDENT: True}))
        cell.source = text
        cell.metadata[STUDENT] = True
        cells.append(cell)
        for k in after:
            kind = "markdown" if student[k][0] == "markdown" else "code"
            cells.append(getattr(nbformat.v4, f"new_{kind}_cell")(student[k][1], metadata={STUDENT: True}))
        parts = [student[k][1] for k in before] + [text] + [student[k][1] for k in after]
        out.answers[gid] = "\n\n".join(p for p in parts if not is_stub(p)) or text
        if is_stub(text) and after and all(student[k][0] == "markdown" for k in after):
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
            bool(cell.metadata.get(STUDENT)) or bool(effects[2] & written)
        if effects is None:  # run, and every name in it counted as read
            keep[k] = True
            wanted |= set(re.findall(r"[A-Za-z_]\w*", source))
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
    imports = [node for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))]
    return {(a.asname or a.name).split(".")[0] for node in imports for a in node.names}


def prune(assembly: Assembly) -> int:
    """Leave out of the assembled notebook the code cells that grading does not need (:func:`needed`); how many."""
    keep = needed(assembly)
    assembly.notebook.cells = [c for c, k in zip(assembly.notebook.cells, keep, strict=True) if k]
    return keep.count(False)
