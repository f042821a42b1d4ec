"""Every input limit is stated once, in ``constants``, and checked once, in ``validate``: no other module
repeats one as a number (the copies that once lived in ``data``, ``recording`` and ``estimators.common``)."""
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
ELSEWHERE = ("checks.py", "selfchecks.py", "site.py", "assignments", "viz")


def modules():
    return [p for p in sorted(LIBRARY.rglob("*.py")) if p.name not in ("constants.py", "validate.py")
            and p.relative_to(LIBRARY).parts[0] not in ELSEWHERE]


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
    repeated = repeats(tree)
    assert repeated == [], f"{path.name} compares with a limit's number: {repeated}; use constants' name"


def test_the_scan_finds_a_repeated_limit():
    assert repeats(ast.parse("if not 0.5 * GRAVITY <= g <= 2 * GRAVITY: pass"))  # the copy recording held
    assert repeats(ast.parse("jumps = np.diff(t) > 0.1"))                        # and data's
    assert not repeats(ast.parse("if abs(g - 1) < GRAVITY_BAND[0]: pass"))
