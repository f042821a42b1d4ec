"""The feedback page: the graded notebook as HTML, a summary at the top, each exercise's score after its cell."""
from __future__ import annotations

import copy
import html
import shutil
from pathlib import Path

from .course import MARKER
from .scores import Exercise, Result


def _score_text(e: Exercise) -> str:
    if e.manual and e.points is None:
        return f"Score: pending / {e.max_points:.1f} (graded by hand)"
    return f"Score: {e.points:g} / {e.max_points:.1f}" if e.points != int(e.points or 0) else \
        f"Score: {e.points:.1f} / {e.max_points:.1f}"


def feedback_notebook(r: Result, graded_nb):
    """The graded notebook with a summary at the top and each exercise's score and reason after its cell
    (its navigation between the lessons left out)."""
    import nbformat

    nb = copy.deepcopy(graded_nb)
    by_id = {e.id: e for e in r.exercises}
    cells = []
    for cell in nb.cells:
        if "nav" in cell.metadata.get("tags", []):  # links to the other lessons: none is beside a feedback page
            continue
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


#: What nbgrader's ``collect`` puts beside a submission and ``release_feedback`` needs beside its feedback.
EXCHANGE_FILES = ("timestamp.txt", "submission_secret.txt")


def feedback_path(r: Result, out: Path) -> Path:
    """Where a result's feedback page goes: ``out/<student>/<lesson>.html``, or for a notebook that nbgrader
    collected (``submitted/<student>/<assignment>/<notebook>.ipynb`` beside its ``timestamp.txt``) nbgrader's
    own layout, ``out/<student>/<assignment>/<notebook>.html``, which ``nbgrader release_feedback`` releases."""
    file = Path(r.file)
    return out / r.student / file.parent.name / f"{file.stem}.html" if _collected(r) else \
        out / r.student / f"{r.lesson}.html"


def _collected(r: Result) -> bool:
    return (Path(r.file).parent / "timestamp.txt").is_file()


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
    """Write each graded result's feedback page (:func:`feedback_path`); nbgrader's files beside it where it has them."""
    from nbconvert import HTMLExporter

    from ..files import write_text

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
        dest = feedback_path(r, out)
        dest.parent.mkdir(parents=True, exist_ok=True)
        for name in EXCHANGE_FILES if _collected(r) else ():
            if (Path(r.file).parent / name).is_file():
                shutil.copyfile(Path(r.file).parent / name, dest.parent / name)
        write_text(dest, body)  # complete or not there (a full disk: one line, no half page)
        r.feedback = str(dest)
