"""One convention, checked everywhere a student reads: no lesson, guide, hint, check case or docstring says
what contradicts lesson 00's conventions cell.

The conventions (lesson 00, README "Conventions"): positive pitch is nose-**down** (z up, x forward, y left);
quaternions are scalar-last ``[x, y, z, w]``, so a pure quaternion is ``[v, 0]``; the accelerometer at rest,
``a/|a|``, ``h`` and ``gravity_in_body`` are world **up** in the body frame, which is not "gravity".
"""
import ast
import io
import json
import re
import tokenize
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "alohamora_lib"

# --- the rules --------------------------------------------------------------------------------------------

NOSE = re.compile(r"\bnose[\s-]+(up|down)\b")
PITCH_SIGN = [  # (regex, sign): an explicit sign of pitch; unsigned magnitudes ("pitched 30 degrees") say nothing
    (re.compile(r"positive pitch|pitch\s*(?:angle\s*)?(?:of|by|=|is|at)?\s*\+\s*\d|pitch(?:ed)?\s+(?:by\s+)?\+\d"
                r"|pitch\s*>\s*0|\+\d+(?:\.\d+)?\s*°?\s*(?:degrees?\s+)?(?:of\s+)?pitch|θ\s*>\s*0"), +1),
    (re.compile(r"negative pitch|pitch\s*(?:angle\s*)?(?:of|by|=|is|at)?\s*-\s*\d|pitch(?:ed)?\s+(?:by\s+)?-\d"
                r"|pitch\s*<\s*0|-\d+(?:\.\d+)?\s*°?\s*(?:degrees?\s+)?(?:of\s+)?pitch|θ\s*<\s*0"), -1),
]
VECTOR = r"(?:\\boldsymbol\s*\{?\\omega\}?|\\omega|ω|omega|e_z|\\hat\s*\{?[av]\}?|[âv̂]|\\mathbf\s*\{?[a-z]\}?)"
SCALAR_FIRST = [
    re.compile(r"[\[(]\s*(?:w|q_?w|q_?0)\s*,\s*(?:x|q_?x|q_?1)\s*,\s*(?:y|q_?y|q_?2)\s*,\s*(?:z|q_?z|q_?3)\s*[\])]"),
    re.compile(r"[\[(]\s*0\s*,\s*" + VECTOR + r"[^,\])]{0,12}[\])]"),
]
#: A sentence that names the other convention as another's (ahrs, vqf, "scalar-first") may show it.
NAMES_OTHER = re.compile(r"scalar[\s-]first|\bw first|\bahrs\b|\bvqf\b")
GRAVITY_DIRECTION = re.compile(r"direction of gravity|gravity(?:'s)?\s+direction|gravity vector|"
                               r"gravity in the body frame")
#: What shows the vector meant points up: a / |a|, e_z seen from the body, h, +9.81, gravity_in_body's result.
UP_EVIDENCE = re.compile(r"a\s*/\s*\|a\||a\s*/\s*‖a‖|\\lvert a|\be_z\b|\bh\b|h_k|\+9\.81|gravity_in_body")
GRAVITY_FOR_UP = [
    re.compile(r"\b(?:measures?|reads?|reading)\s+(?:only\s+)?gravity\b(?!'s pull| check)"),
    re.compile(r"\bgravity\s*(?:\+|plus)\s*(?:the\s+)?(?:motion|linear|body|whatever|acceleration)"),
    re.compile(r"gravity\s*\(up\)|\bup\s*\(gravity\)|gravity,?\s+(?:which\s+)?points?\s+up"),
]


def normalise(text: str) -> str:
    """Lower case, markdown emphasis and code marks dropped, one minus sign, one space."""
    text = text.replace("−", "-").replace("–", "-").replace("**", "").replace("`", "").replace("$", "")
    text = re.sub(r"(?<!\w)[*_](?=\w)|(?<=\w)[*_](?!\w)", "", text)
    return " ".join(text.lower().split())


def sentences(text: str):
    """The sentences (and table cells) of ``text``, normalised."""
    for part in re.split(r"(?<=[.!?])\s+(?=[A-Z(])|\n\s*\n|\||;", text):
        part = normalise(part)
        if part:
            yield part


def contradictions(text: str) -> list[str]:
    """What in ``text`` contradicts the course's conventions: one line per finding, naming the rule."""
    found = []
    for s in sentences(text):
        signs = [(m.start(), sign) for rx, sign in PITCH_SIGN for m in rx.finditer(s)]
        for nose in NOSE.finditer(s):
            if signs:
                _, sign = min(signs, key=lambda p: abs(p[0] - nose.start()))
                if sign == (+1 if nose.group(1) == "up" else -1):
                    found.append(f"pitch sign: {'positive' if sign > 0 else 'negative'} pitch is nose-"
                                 f"{'down' if sign > 0 else 'up'} here, not nose-{nose.group(1)}: {s!r}")
        if not NAMES_OTHER.search(s):
            found += [f"scalar-first quaternion (the course writes [x, y, z, w], a pure one [v, 0]): {s!r}"
                      for rx in SCALAR_FIRST if rx.search(s)]
        if GRAVITY_DIRECTION.search(s) and UP_EVIDENCE.search(s) and not re.search(r"opposite|minus|-h\b|down", s):
            found.append(f"'gravity' for world up in the body frame (what a still accelerometer reads): {s!r}")
        if any(rx.search(s) for rx in GRAVITY_FOR_UP):
            found.append(f"'gravity' for the accelerometer's reading, which points up: {s!r}")
    return found


def nose_case_contradictions(source: str) -> list[str]:
    """Check cases named "nose up/down" (a tuple: name, ..., pitch) whose pitch, in degrees, says the other."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Tuple) and node.elts and isinstance(node.elts[0], ast.Constant)
                and isinstance(node.elts[0].value, str)):
            continue
        name = normalise(node.elts[0].value)
        noses = NOSE.findall(name)
        arrays = [_degrees(e) for e in node.elts[1:]]
        arrays = [a for a in arrays if a is not None]
        if not noses or not arrays:
            continue
        pitch = arrays[-1]  # the checks' cases are (name, ..., pitch)
        for nose in noses:
            if (nose == "down" and max(pitch) <= 0) or (nose == "up" and min(pitch) >= 0):
                found.append(f"case {node.elts[0].value!r} has pitch {pitch} degrees: nose-{nose} is "
                             f"{'positive' if nose == 'down' else 'negative'} pitch here")
    return found


def _degrees(node):
    """The list of numbers in ``np.radians([...])`` (or a plain list), else None."""
    if isinstance(node, ast.Call) and getattr(node.func, "attr", "") in ("radians", "deg2rad") and node.args:
        node = node.args[0]
    try:
        value = ast.literal_eval(node)
    except (ValueError, SyntaxError, TypeError):
        return None
    value = value if isinstance(value, (list, tuple)) else [value]
    return list(value) if value and all(isinstance(v, (int, float)) for v in value) else None


# --- what a student reads -----------------------------------------------------------------------------------

def code_text(code: str) -> str:
    """The comments and string literals of Python ``code`` (IPython magics left out), one per paragraph."""
    code = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in code.splitlines())
    parts = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(code).readline):
            if tok.type == tokenize.COMMENT:
                parts.append(tok.string.lstrip("#"))
            elif tok.type == tokenize.STRING:
                parts.append(_string_value(tok.string))
            elif tok.type == getattr(tokenize, "FSTRING_MIDDLE", -1):
                parts.append(tok.string)
    except (tokenize.TokenError, IndentationError, SyntaxError):
        pass
    return "\n\n".join(parts)


def _string_value(literal: str) -> str:
    try:
        value = ast.literal_eval(literal)
        return value if isinstance(value, str) else ""
    except (ValueError, SyntaxError):  # an f-string: its text without the braces' code
        return re.sub(r"\{[^{}]*\}", " ", literal.strip("fFrRbB'\""))


def _module_declares_scalar_first(source: str) -> bool:
    """A module whose own docstring says its algebra is written scalar-first (Madgwick's, Mahony's)."""
    doc = ast.get_docstring(ast.parse(source)) or ""
    return bool(re.search(r"written scalar-first", " ".join(doc.split())))


def documents():
    """``(where, text)`` of every lesson's markdown and code text, the guides, and the library's strings."""
    for path in sorted((REPO / "notebooks").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(path.read_text(encoding="utf-8"))["cells"]):
            source = "".join(cell["source"])
            text = source if cell["cell_type"] == "markdown" else code_text(source)
            yield f"{path.name} cell {i}", text
    for path in [REPO / "README.md", REPO / "INSTRUCTOR.md", *sorted((REPO / "docs").glob("*.md"))]:
        yield path.relative_to(REPO).as_posix(), path.read_text(encoding="utf-8")
    for path in sorted(PACKAGE.rglob("*.py")):
        source = path.read_text(encoding="utf-8")
        text = code_text(source)
        if _module_declares_scalar_first(source):  # its own, stated convention; the rest still applies
            text = "\n\n".join(p for p in text.split("\n\n") if not any(rx.search(normalise(p)) for rx in SCALAR_FIRST))
        yield path.relative_to(REPO).as_posix(), text


# --- the tests --------------------------------------------------------------------------------------------

ISSUE_PHRASES = [  # the contradictions issue 26 found, as they were written
    "pitch has the wrong sign: nose up (positive pitch about y) puts gravity along the body's -x, so pitch = "
    "np.arctan2(-ax, np.sqrt(ay**2 + az**2)), with the minus",
    "we filter a *vector* instead of angles: the direction of gravity in the body frame, $h$.",
    "`gravity_in_body(roll, pitch)` returns the direction of gravity in the body frame.",
    "$\\dot q = \\tfrac12\\, q \\otimes (0, \\omega)$, exactly as our gyro integrator does.",
    "the quaternion as [w, x, y, z]",
    "positive pitch is nose-up here",
    "pitch −90° (nose down)",
    "A board lying still measures only gravity.",
    "| accelerometer | specific force (gravity + motion) | knows where down is |",
]
CONSISTENT = [
    "a right-handed turn about $y$ tips the nose **down**: positive pitch is nose-down here",
    "pitched by −30° (nose up), rolled by +45°",
    "quaternions are scalar-last $[x, y, z, w]$ (some libraries, e.g. `ahrs`, put $w$ first)",
    "the direction of world **up** in the body frame, $h$ (the opposite of gravity's pull)",
    "tilt error: the angle between the true and the estimated direction of gravity",
    "the pure quaternion $[\\boldsymbol\\omega, 0]$",
    "ahrs quaternions are scalar-first [w, x, y, z]",
]


@pytest.mark.parametrize("phrase", ISSUE_PHRASES)
def test_the_scan_finds_each_contradiction_the_issue_listed(phrase):
    assert contradictions(phrase), phrase


@pytest.mark.parametrize("phrase", CONSISTENT)
def test_the_scan_leaves_the_conventions_own_words_alone(phrase):
    assert not contradictions(phrase), contradictions(phrase)


def test_a_check_case_named_nose_down_must_have_positive_pitch():
    wrong = 'cases = [("upside down and nose down", np.radians([180, 0]), np.radians([0, -90]))]'
    right = 'cases = [("upside down and nose down", np.radians([180, 0]), np.radians([0, 90]))]'
    assert nose_case_contradictions(wrong) and not nose_case_contradictions(right)


CHECKS = "alohamora_lib/checks/"


def findings(checks: bool) -> list[str]:
    """Every contradiction in what a student reads: in the checks' hints and case names, or everywhere else."""
    found = [f"{where}: {c}" for where, text in documents() if where.startswith(CHECKS) == checks
             for c in contradictions(text)]
    return found + [f"{p.relative_to(REPO).as_posix()}: {c}" for p in sorted(PACKAGE.rglob("*.py"))
                    if p.relative_to(REPO).as_posix().startswith(CHECKS) == checks
                    for c in nose_case_contradictions(p.read_text(encoding="utf-8"))]


def test_no_lesson_guide_or_docstring_contradicts_the_conventions():
    found = findings(checks=False)
    assert not found, f"{len(found)} contradictions of lesson 00's conventions:\n" + "\n".join(found)


def test_no_hint_or_check_case_name_contradicts_the_conventions():
    found = findings(checks=True)
    assert not found, f"{len(found)} contradictions of lesson 00's conventions:\n" + "\n".join(found)


def test_lesson_00_states_every_convention_the_scan_holds_the_lessons_to():
    cells = json.loads((REPO / "notebooks" / "00-start-here.ipynb").read_text(encoding="utf-8"))["cells"]
    text = normalise("\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown"))
    for stated in ("positive pitch is nose-down", "scalar-last [x, y, z, w]", "intrinsic zyx", "body to world",
                   "points up", "not gravity"):
        assert stated in text, stated
