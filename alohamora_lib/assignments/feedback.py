"""The feedback page: the graded notebook as HTML, a summary at the top, each exercise's score after its cell."""
from __future__ import annotations

import copy
import html
import shutil
from pathlib import Path

from . import assemble
from .assemble import STUDENT, TEST
from .course import MARKER
from .outputs import clean_text, safe_outputs, unverdicted
from .scores import Exercise, Result


def _score_text(e: Exercise) -> str:
    if e.manual and e.points is None:
        return f"Score: pending / {e.max_points:.1f} (graded by hand)"
    return f"Score: {e.points:g} / {e.max_points:.1f}" if e.points != int(e.points or 0) else \
        f"Score: {e.points:.1f} / {e.max_points:.1f}"


def _text(value) -> str:
    """Any text of a result or a student's as HTML that shows it literally: escaped, on one line, and out of
    MathJax's reach where it sits in a :func:`_html` block."""
    return html.escape(" ".join(clean_text(str(value)).split()))


def _html(*lines: str) -> str:
    """A markdown cell's text that is one HTML block (no blank line, so markdown reads none of it) of ``lines``,
    each already escaped; MathJax skips it (``tex2jax_ignore``)."""
    body = "".join(lines)
    for end, entity in (("\n", "&#10;"), ("\u2028", "&#8232;"), ("\u2029", "&#8233;")):
        body = body.replace(end, entity)  # a line break, even one of blanks, would end the block: none is left
    return '<div class="tex2jax_ignore alohamora-grader">' + body + "</div>"


def _summary(r: Result) -> str:
    pending = f"; {r.manual_pending:g} points graded by hand pending" if r.manual_pending else ""
    rows = "".join(f"<tr><td>{_text(e.id)}</td><td>{_text(_score_text(e).removeprefix('Score: '))}</td>"
                   f"<td>{_text(e.status)}</td></tr>" for e in r.exercises)
    lines = [f"<h1>Feedback: {_text(r.student)}, {_text(r.lesson)}</h1>",
             f"<p><strong>Autograded: {r.auto_points:g} / {r.auto_max:g} points{pending}.</strong>"
             + (" The answers graded by hand are not graded yet: pending, not lost." if r.manual_pending else "")
             + "</p>", "<table><thead><tr><th>exercise</th><th>score</th><th>status</th></tr></thead>"
             f"<tbody>{rows}</tbody></table>"]
    lines.append("<p>The page shows the graded run: the lesson's cells that no answer or test depends on (its "
                 "figures and animations) were not run for it.</p>")
    if r.reason:
        lines.append(f"<p><strong>Note:</strong> {_text(r.reason)}</p>")
    if r.notes:
        lines.append("<ul>" + "".join(f"<li>{_text(n)}</li>" for n in r.notes) + "</ul>")
    return _html(*lines)


def _student_markdown(cell):
    """A markdown answer of the student's, shown as the text it is (never rendered as HTML or markdown)."""
    import nbformat

    text = html.escape(clean_text(cell.source))
    return nbformat.v4.new_markdown_cell(_html("<p><em>Your answer, as written:</em></p>",
                                               f'<pre class="tex2jax_ignore">{text}</pre>'))


def feedback_notebook(r: Result, graded_nb):
    """The graded run as a page: a summary at the top, each exercise's score and reason after its cell, the
    students' texts shown literally, the outputs made safe again (:mod:`.outputs`), the navigation between the
    lessons left out; ``graded_nb`` None (a notebook that could not be graded): the summary alone."""
    import nbformat

    nb = copy.deepcopy(graded_nb) if graded_nb is not None else nbformat.v4.new_notebook()
    nb.metadata = {k: v for k, v in nb.metadata.items() if k in ("kernelspec", "language_info")}
    by_id = {e.id: e for e in r.exercises}
    cells = []
    for cell in nb.cells:
        if "nav" in cell.metadata.get("tags", []):  # links to the other lessons: none is beside a feedback page
            continue
        cell.pop("attachments", None)
        if cell.cell_type == "markdown" and cell.metadata.get(STUDENT):
            cell = _student_markdown(cell)
        elif cell.cell_type == "code":
            outputs = cell.get("outputs", [])
            cell.outputs = ([nbformat.v4.new_output("stream", name="stdout",
                                                    text=unverdicted(clean_text(o.get("text", ""))))
                             for o in outputs if o.get("output_type") == "stream"]
                            if cell.metadata.get(TEST) else safe_outputs(outputs))
        elif cell.cell_type != "markdown":
            continue
        cells.append(cell)
        gid = cell.metadata.get(TEST) or assemble.grade_id(cell)
        e = by_id.get(gid)
        if e is not None and (cell.metadata.get(TEST) or e.manual) and not cell.metadata.get("alohamora_scored"):
            reason = f": {_text(e.reason)}" if e.reason else ""
            cells.append(nbformat.v4.new_markdown_cell(
                _html(f"<p><strong>{_text(_score_text(e))}</strong> — {_text(e.status)}{reason}</p>"),
                metadata={"alohamora_scored": True}))
    nb.cells = [nbformat.v4.new_markdown_cell(_summary(r))] + cells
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


def write_feedback(results, out: Path) -> list[str]:
    """Write each graded result's feedback page (:func:`feedback_path`); nbgrader's files beside it where it has
    them. A page that cannot be written is said in the returned messages; the others are written."""
    import nbformat
    from nbconvert import HTMLExporter

    from ..files import write_text

    try:
        exporter = HTMLExporter(template_name="lab")
    except Exception as exc:  # noqa: BLE001  (nbconvert without its templates: the scores stand, no page is made)
        return [f"warning: no feedback page was written: nbconvert's 'lab' template cannot be loaded "
                f"({type(exc).__name__}: {clean_text(str(exc))[:200]}); reinstall nbconvert"]
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("made by python -m alohamora_lib assignments grade --feedback\n")
    messages = []
    for r in results:
        if not hasattr(r, "graded_notebook") or r.lesson is None:
            continue
        try:
            graded = nbformat.reads(r.graded_notebook, as_version=4) if r.graded_notebook else None
            body, _ = exporter.from_notebook_node(feedback_notebook(r, graded))
            body = body.replace("</head>", accessible_css() + "</head>", 1)
            dest = feedback_path(r, out)
            dest.parent.mkdir(parents=True, exist_ok=True)
            for name in EXCHANGE_FILES if _collected(r) else ():
                if (Path(r.file).parent / name).is_file():
                    shutil.copyfile(Path(r.file).parent / name, dest.parent / name)
            write_text(dest, body)  # complete or not there (a full disk: one line, no half page)
            r.feedback = str(dest)
        except Exception as exc:  # noqa: BLE001  (one page's failure is said; the other pages are written)
            messages.append(f"warning: the feedback page of {r.student} {r.lesson} ({r.file}) could not be written: "
                            f"{type(exc).__name__}: {clean_text(str(exc))[:200]}")
    return messages
