"""The feedback page: the graded notebook as HTML, a summary at the top, each exercise's score after its cell."""
from __future__ import annotations

import copy
import html
from pathlib import Path

from .course import MARKER
from .scores import Exercise, Result


def _score_text(e: Exercise) -> str:
    if e.manual and e.points is None:
        return f"Score: pending / {e.max_points:.1f} (graded by hand)"
    return f"Score: {e.points:g} / {e.max_points:.1f}" if e.points != int(e.points or 0) else \
        f"Score: {e.points:.1f} / {e.max_points:.1f}"


def feedback_notebook(r: Result, graded_nb):
    """The graded notebook with a summary at the top and each exercise's score and reason after its cell."""
    import nbformat

    nb = copy.deepcopy(graded_nb)
    by_id = {e.id: e for e in r.exercises}
    cells = []
    for cell in nb.cells:
        cells.append(cell)
        gid = cell.metadata.get("alohamora_test") or cell.metadata.get("nbgrader", {}).get("grade_id")
        e = by_id.get(gid)
        if e is not None and (cell.metadata.get("alohamora_test") or e.manual):
            text = f"**{_score_text(e)}** — {e.status}" + (f": {html.escape(e.reason)}" if e.reason else "")
            cells.append(nbformat.v4.new_markdown_cell(text))
    pending = f"; {r.manual_pending:g} points graded by hand pending" if r.manual_pending else ""
    lines = [f"# Feedback: {html.escape(r.student)}, {r.lesson}",
             f"**Autograded: {r.auto_points:g} / {r.auto_max:g} points{pending}.**"
             + (" The answers graded by hand are not graded yet: pending, not lost." if r.manual_pending else ""),
             "", "| exercise | score | status |", "|---|---:|---|"]
    lines += [f"| {e.id} | {_score_text(e).removeprefix('Score: ')} | {e.status} |" for e in r.exercises]
    if r.reason:
        lines += ["", f"**Note:** {html.escape(r.reason)}"]
    lines += [f"- {html.escape(n)}" for n in r.notes]
    nb.cells = [nbformat.v4.new_markdown_cell("\n".join(lines))] + cells
    return nb


def accessible_css() -> str:
    """CSS the feedback page adds to nbconvert's: code in a high-contrast style (accessible-pygments),
    prompts dark enough to read, links underlined (WCAG 2.1 AA: contrast 4.5:1, links not by colour alone)."""
    from pygments.formatters import HtmlFormatter

    code = HtmlFormatter(style="a11y-high-contrast-light").get_style_defs(".highlight")
    return ("<style>\n" + code
            + "\n.jp-InputPrompt, .jp-OutputPrompt { color: #595959 !important; opacity: 1 !important; }"
            "\n.jp-RenderedHTMLCommon a:link, .jp-RenderedHTMLCommon a:visited, a[href] "
            "{ text-decoration: underline !important; }\n</style>\n")


def write_feedback(results, out: Path) -> None:
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab")
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("made by python -m alohamora_lib assignments grade --feedback\n")
    for r in results:
        graded_nb = getattr(r, "graded_notebook", None)
        if graded_nb is None:
            continue
        import nbformat

        body, _ = exporter.from_notebook_node(feedback_notebook(r, nbformat.reads(graded_nb, as_version=4)))
        body = body.replace("</head>", accessible_css() + "</head>", 1)
        dest = out / r.student / f"{r.lesson}.html"
        dest.parent.mkdir(parents=True, exist_ok=True)
        part = dest.with_name(f".{dest.name}.part")
        part.write_text(body, encoding="utf-8")
        part.replace(dest)
        r.feedback = str(dest)
