"""Shared fixtures: the generated default data, and the real course data when it is available."""
import os

import matplotlib
import pytest

from paths import DEFAULT_DATA, course_data_root

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def default_root():
    return DEFAULT_DATA


@pytest.fixture(scope="session")
def course_root():
    root = course_data_root()
    if root is None:
        if os.environ.get("ALOHAMORA_REQUIRE_COURSE_DATA"):
            pytest.fail("ALOHAMORA_REQUIRE_COURSE_DATA is set but the course data was not found")
        pytest.skip("course data not found: set ALOHAMORA_DATA or put it in data/course/")
    return root
