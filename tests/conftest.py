"""Shared fixtures: the generated default data, and the real course data when it is available."""
import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

REPO = Path(__file__).resolve().parent.parent
DEFAULT_DATA = REPO / "data"


def course_data_root():
    """The real course data: ``$ALOHAMORA_DATA``, else ``../shared/course-data`` beside the repository."""
    candidates = [os.environ.get("ALOHAMORA_DATA"), REPO.parent / "shared" / "course-data"]
    for c in candidates:
        if c and (Path(c) / "Train" / "Vicon").is_dir() and Path(c).resolve() != DEFAULT_DATA.resolve():
            return Path(c)
    return None


@pytest.fixture(scope="session")
def default_root():
    return DEFAULT_DATA


@pytest.fixture(scope="session")
def course_root():
    root = course_data_root()
    if root is None:
        if os.environ.get("ALOHAMORA_REQUIRE_COURSE_DATA"):
            pytest.fail("ALOHAMORA_REQUIRE_COURSE_DATA is set but the course data was not found")
        pytest.skip("course data not found: set ALOHAMORA_DATA or put it in ../shared/course-data")
    return root
