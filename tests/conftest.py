"""Shared fixtures: the generated default data, and the real course data when it is available."""
import os
import subprocess
import sys

import matplotlib
import pytest
from hypothesis import settings

from paths import DEFAULT_DATA, course_data_root

matplotlib.use("Agg")
# as alohamora_lib.assignments does: jsonschema (under nbformat) would build rfc3987_syntax's parser for 4 s
sys.modules.setdefault("rfc3987_syntax", None)
# no wall-clock deadline for a property test's example: a busy machine is slower, not wrong
settings.register_profile("alohamora", deadline=None)
settings.load_profile("alohamora")


def pytest_collection_modifyitems(config, items):
    """Spread the suite over the workers (``-n auto --dist loadgroup``) so that they finish together.

    A file's tests stay on one worker (their module fixtures are built once) unless the file
    names its own ``xdist_group``; a test marked ``slow`` outside such a group runs as a unit
    of its own. The slow tests and groups are handed out first, the quick ones fill in behind.
    """
    for item in items:
        if not item.get_closest_marker("xdist_group"):
            alone = item.get_closest_marker("slow") is not None
            item.add_marker(pytest.mark.xdist_group(item.nodeid if alone else str(item.path)))
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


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


@pytest.fixture(scope="module")
def default_data_env():
    """``$ALOHAMORA_DATA`` set to the generated default data for a module's tests (and the processes they start)."""
    old = os.environ.get("ALOHAMORA_DATA")
    os.environ["ALOHAMORA_DATA"] = str(DEFAULT_DATA)
    yield DEFAULT_DATA
    os.environ.pop("ALOHAMORA_DATA") if old is None else os.environ.__setitem__("ALOHAMORA_DATA", old)


@pytest.fixture
def cli(capsys, monkeypatch):
    """``python -m alohamora_lib ARGS`` in this process, where a new one adds nothing:
    ``cli(*args, cwd=None)`` returns a ``CompletedProcess`` with the exit code, stdout and stderr."""
    from alohamora_lib.cli import main

    def run(*args, cwd=None):
        if cwd is not None:
            monkeypatch.chdir(cwd)
        capsys.readouterr()  # only this call's output
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse's usage errors and --help
            code = exc.code
        out = capsys.readouterr()
        return subprocess.CompletedProcess(["alohamora_lib", *map(str, args)], code, out.out, out.err)
    return run
