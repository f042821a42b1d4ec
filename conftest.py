"""The lessons as tests: ``pytest`` runs each notebook in ``notebooks/`` under nbval, on the default data.

nbval (in its lax mode: a cell passes when it runs without an exception; no notebook stores
outputs) runs each notebook in its own kernel, one test per code cell. The kernel starts with
``ALOHAMORA_DATA`` pointing at the generated default data, whatever the environment says, so the
quick tier always checks what a fresh clone shows; ``tests/test_notebooks.py`` runs them on the
course data too. ``pytest --nbval-lax notebooks/`` (nbval's own collection) still works as usual.

Each lesson runs once per data set: a run that also builds the static site (``tests/browser/test_site.py``,
which executes every lesson on the default data and fails on any error in a cell) leaves the lessons' nbval
runs out, as deselected; the quick tier (``-m "not slow"``) and a run of ``notebooks/`` alone keep them.
"""
import os
from pathlib import Path

import pytest
from nbval.plugin import IPyNbFile

LESSONS = Path(__file__).resolve().parent / "notebooks"
DEFAULT_DATA = Path(__file__).resolve().parent / "data"


class Lesson(IPyNbFile):
    """A lesson notebook run under nbval's lax mode, its kernel on the default data."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.compare_outputs = False

    def setup(self):
        saved = {k: os.environ.get(k) for k in ("ALOHAMORA_DATA", "MPLBACKEND")}
        os.environ.update(ALOHAMORA_DATA=str(DEFAULT_DATA), MPLBACKEND="Agg")
        try:
            super().setup()  # starts the kernel, which takes this environment
        finally:
            for k, v in saved.items():
                os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)


#: The static site's build test: where it runs, every lesson runs in it (not a unit test of the ``site`` command).
SITE_TEST = LESSONS.parent / "tests" / "browser" / "test_site.py"


def pytest_collect_file(file_path, parent):
    opt = parent.config.option
    if file_path.suffix == ".ipynb" and file_path.parent == LESSONS and not (opt.nbval or opt.nbval_lax):
        return Lesson.from_parent(parent, path=file_path)


@pytest.hookimpl(trylast=True)  # after the markers' deselection and the browser tests' skips
def pytest_collection_modifyitems(config, items):
    if not any(item.path == SITE_TEST and not item.get_closest_marker("skip") for item in items):
        return
    from alohamora_lib.site import lessons

    built = {path.name for path in lessons()}
    left = [item for item in items if isinstance(item.parent, Lesson) and item.path.name in built]
    if left:
        config.hook.pytest_deselected(items=left)
        items[:] = [item for item in items if not (isinstance(item.parent, Lesson) and item.path.name in built)]
