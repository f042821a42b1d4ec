"""What of a graded run may be shown to anyone: plain text without terminal escapes, and pictures.

A student's notebook controls its own outputs, so every output that leaves the sandbox is rebuilt here
from its plain parts: stream text, ``text/plain`` and PNG or JPEG pictures (checked to be base64 of the
right kind), and errors as text. HTML, Markdown, SVG, JavaScript, LaTeX, widget views and every output's
metadata are left out (one line says what was), so a feedback page shows no student HTML, CSS, script or
remote image. Text loses its ANSI escapes and other control characters, which would otherwise colour or
redraw a terminal, and a line that reads like the grader's verdict is marked as printed by the notebook.

>>> clean_text("\\x1b[2J\\x1b[31mred\\x1b[0m\\tok\\x07")
'red\\tok'
"""
from __future__ import annotations

import base64
import binascii
import re

#: ANSI escape sequences (CSI, OSC, and two-character escapes), then any other control character but tab and newline.
_ANSI = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b[@-Z\\-_]|\x9b[0-?]*[ -/]*[@-~]")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")
#: A line that looks like a score or verdict of the grader's (``Score: 6 / 6``, ``Autograded: 6/6 points``).
_VERDICT = re.compile(r"(?i)\b(score|autograded|points?|passed|grade[sd]?|marks?)\b.*\d\s*/\s*\d|"
                      r"\d\s*/\s*\d.*\b(score|autograded|points?|passed|grade[sd]?|marks?)\b")
VERDICT_MARK = "[printed by the notebook, not the grader] "
#: Characters of text kept from one output, and pictures' bytes.
MAX_TEXT = 100_000
MAX_PICTURE = 5 * 2**20
#: Outputs of one cell shown (a loop of ``display`` calls makes thousands).
MAX_OUTPUTS = 100
PICTURES = {"image/png": b"\x89PNG\r\n\x1a\n", "image/jpeg": b"\xff\xd8\xff"}


def clean_text(text) -> str:
    """``text`` without ANSI escape sequences and control characters (tab and newline kept); '' for a non-string."""
    if not isinstance(text, str):
        text = "".join(t for t in text if isinstance(t, str)) if isinstance(text, list) else ""
    return _CONTROL.sub("", _ANSI.sub("", text.replace("\r\n", "\n").replace("\r", "\n")))


def unverdicted(text: str) -> str:
    """``text`` with each line that reads like a score marked as the notebook's own print."""
    return "\n".join(VERDICT_MARK + line if _VERDICT.search(line) and not line.startswith(VERDICT_MARK) else line
                     for line in text.split("\n"))


def _cut(text: str) -> str:
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT] + "\n[... cut]\n"


def _picture(kind: str, data) -> str | None:
    """``data`` if it is base64 of a picture of ``kind`` no larger than :data:`MAX_PICTURE`, else None."""
    if not isinstance(data, str) or len(data) > MAX_PICTURE * 4 // 3 + 16:
        return None
    try:
        raw = base64.b64decode("".join(data.split()), validate=True)
    except (binascii.Error, ValueError):
        return None
    return base64.b64encode(raw).decode() if raw.startswith(PICTURES[kind]) else None


def _left_out(kinds) -> list:
    import nbformat

    kinds = sorted({k for k in kinds if isinstance(k, str)})[:5]
    return [nbformat.v4.new_output("stream", name="stdout",
                                   text=f"[an output of {', '.join(kinds)} is not shown here]\n")
            ] if kinds else []


def safe_output(out) -> list:
    """The shown part of one output of a graded run (a list of 0-2 nbformat outputs)."""
    import nbformat

    if not isinstance(out, dict):
        return []
    kind = out.get("output_type")
    if kind == "stream":
        name = out.get("name") if out.get("name") in ("stdout", "stderr") else "stdout"
        return [nbformat.v4.new_output("stream", name=name, text=_cut(unverdicted(clean_text(out.get("text", "")))))]
    if kind == "error":
        trace = out.get("traceback") if isinstance(out.get("traceback"), list) else []
        return [nbformat.v4.new_output("error", ename=clean_text(out.get("ename", ""))[:200],
                                       evalue=_cut(unverdicted(clean_text(out.get("evalue", "")))),
                                       traceback=[_cut(unverdicted(clean_text(t))) for t in trace[:200]])]
    if kind not in ("execute_result", "display_data"):
        return []
    data = out.get("data") if isinstance(out.get("data"), dict) else {}
    kept = {k: p for k in PICTURES if (p := _picture(k, data.get(k))) is not None}
    if not kept and "text/plain" in data:
        kept["text/plain"] = _cut(unverdicted(clean_text(data["text/plain"])))
    shown = [nbformat.v4.new_output("display_data", data=kept)] if kept else []
    return shown + _left_out(k for k in data if k not in kept and k != "text/plain")


def safe_outputs(outputs) -> list:
    """:func:`safe_output` of each of ``outputs`` (anything but a list: none), the first :data:`MAX_OUTPUTS` of them
    and a line saying how many more there were."""
    import nbformat

    outputs = outputs if isinstance(outputs, list) else []
    shown = [o for out in outputs[:MAX_OUTPUTS] for o in safe_output(out)]
    if len(outputs) > MAX_OUTPUTS:
        shown.append(nbformat.v4.new_output("stream", name="stdout",
                                            text=f"[{len(outputs) - MAX_OUTPUTS:,} more outputs are not shown here]\n"))
    return shown
