"""Every input limit is stated once, in ``constants``, and checked once, in ``validate``: no other module
repeats one as a number (the copies that once lived in ``data``, ``recording`` and ``estimators.common``), and
``validate`` compares with no number of its own."""
import ast
from pathlib import Path

import pytest

import alohamora_lib
from alohamora_lib import constants, validate

LIBRARY = Path(alohamora_lib.__file__).parent
#: The limits of the input checks, imported from their one place.
LIMITS = {name: getattr(constants, name) for name in (
    "GRAVITY_BAND", "MINUS_G_COSINE", "REST_START", "MAX_IMU_STEP", "MAX_DROPPED_FRACTION", "COARSE_CLOCK_FRACTION",
    "MIN_RECORDING_SAMPLES", "IMPLAUSIBLE_RATE", "MAX_SENSOR_RATE", "MAX_SENSOR_ACCEL", "REST_GRAVITY_TOLERANCE",
    "SAMPLE_PERIOD_RANGE", "MIN_OVERLAP", "MIN_RATE_AGREEMENT", "STUCK_SAMPLES")}


def values(limit) -> list[float]:
    return list(limit) if isinstance(limit, tuple) else [limit]


#: The values a literal could repeat unnoticed, with their type: not small whole numbers (0, 1, 2 are everywhere).
DISTINCT = {(type(v), v) for limit in LIMITS.values() for v in values(limit) if v != round(v) or abs(v) >= 10}
#: Not the data's path: the students' self-checks, grading, display, the static site.
ELSEWHERE = ("checks", "selfchecks.py", "site.py", "assignments", "viz")


def modules():
    return [p for p in sorted(LIBRARY.rglob("*.py")) if p.name != "constants.py"
            and p.relative_to(LIBRARY).parts[0] not in ELSEWHERE]


def _number(node) -> bool:
    return isinstance(node, ast.Constant) and type(node.value) in (int, float)


def inline_limits(tree) -> list[str]:
    """Each comparison in ``tree`` that holds a number other than 0, 1, 2 and -1, whatever its value, but for a
    comparison of shapes (``.shape``, ``.ndim``): a limit written in place instead of named in ``constants``."""
    return [ast.unparse(node) for node in ast.walk(tree) if isinstance(node, ast.Compare)
            and not any(isinstance(sub, ast.Attribute) and sub.attr in ("shape", "ndim") for sub in ast.walk(node))
            and any(_number(sub) and sub.value not in (0, 1, 2) for sub in ast.walk(node))]


def own_numbers(tree) -> list[str]:
    """The names a module binds to numbers at its top level (``CHUNK = 1_000_000``, ``A, B = 0.02, 0.5``)."""
    names = []
    for node in tree.body:
        if isinstance(node, ast.Assign) and (_number(node.value) or isinstance(node.value, ast.Tuple)
                                             and all(_number(v) for v in node.value.elts)):
            for target in node.targets:
                names += [t.id for t in (target.elts if isinstance(target, ast.Tuple) else [target])]
    return names


#: What the scans find in ``validate.py`` today, left there while validate.py is rewritten as one pass of
#: validation (issue 30, a part of it another change makes): each is to become a named constant of ``constants``.
#: The test fails on any other, and on one of these that is gone (then strike it here).
VALIDATE_INLINE = {
    "g < 0.2",                                                          # a gravity far below 1 (in g, not m/s²?)
    "50 <= g <= 200",                                                   # gravity in counts or in cm/s²
    "hi <= 65535",                                                      # the uint16 range of the counts
    "usable.sum() < 50",                                                # too few samples to judge the truth's frame
    "np.sqrt(np.mean(np.sum(gyro[usable] ** 2, axis=1))) < 0.05",      # too little motion to judge it
    "t.size < 20",                                                      # too short to judge the gyro's turning
    "0.5 * unit_factor < factor < 2 * unit_factor",                     # a degree-radian mix-up
    "1 / 8 < factor < 8",                                               # a gyro far off
}
VALIDATE_OWN = {"GRAVITY_SMOOTHING", "MIN_TILTING", "MIN_CORRELATION", "CHUNK"}


def repeats(tree) -> list:
    """``(line, comparison)`` of each comparison in ``tree`` that holds a limit's number as a literal."""
    return [(node.lineno, ast.unparse(node)) for node in ast.walk(tree) if isinstance(node, ast.Compare)
            for sub in ast.walk(node) if isinstance(sub, ast.Constant) and (type(sub.value), sub.value) in DISTINCT]


def test_validate_uses_every_limit_by_name():
    text = (LIBRARY / "validate.py").read_text()
    assert [name for name in LIMITS if name not in text] == []
    assert validate.GRAVITY_BAND is constants.GRAVITY_BAND and validate.MAX_IMU_STEP is constants.MAX_IMU_STEP


@pytest.mark.parametrize("path", modules(), ids=lambda p: p.relative_to(LIBRARY).as_posix())
def test_no_other_module_states_a_limit_again(path):
    tree = ast.parse(path.read_text())
    defined = [t.id for node in tree.body if isinstance(node, ast.Assign) for t in node.targets
               if isinstance(t, ast.Name) and t.id in LIMITS]
    assert defined == [], f"{path.name} defines {defined}: import it from constants"
    exempt = VALIDATE_INLINE if path.name == "validate.py" else set()
    repeated = [r for r in repeats(tree) if r[1] not in exempt]
    assert repeated == [], f"{path.name} compares with a limit's number: {repeated}; use constants' name"


def test_validate_compares_with_no_number_of_its_own():
    tree = ast.parse((LIBRARY / "validate.py").read_text())
    found = set(inline_limits(tree))
    assert found == VALIDATE_INLINE, f"new: {sorted(found - VALIDATE_INLINE)}; gone: {sorted(VALIDATE_INLINE - found)}"
    own = set(own_numbers(tree))
    assert own == VALIDATE_OWN, f"new: {sorted(own - VALIDATE_OWN)}; gone: {sorted(VALIDATE_OWN - own)}"


def test_the_inline_scan_finds_a_limit_of_any_value_but_not_a_shape():
    assert inline_limits(ast.parse("if usable.sum() < 37: pass")) == ["usable.sum() < 37"]
    assert inline_limits(ast.parse("ok = 0.03 < g")) == ["0.03 < g"]
    assert not inline_limits(ast.parse("if a.shape != (n, 3) or a.ndim != 2 or n < 2: pass"))
    assert not inline_limits(ast.parse("if n < MIN_RECORDING_SAMPLES: pass"))
    assert own_numbers(ast.parse("A, B = 0.02, 0.5\nC = 7\nD = (1, 2)\nE = f(3)")) == ["A", "B", "C", "D"]


def test_the_scan_finds_a_repeated_limit():
    assert repeats(ast.parse("if not 0.5 * GRAVITY <= g <= 2 * GRAVITY: pass"))  # the copy recording held
    assert repeats(ast.parse("jumps = np.diff(t) > 0.1"))                        # and data's
    assert not repeats(ast.parse("if abs(g - 1) < GRAVITY_BAND[0]: pass"))
