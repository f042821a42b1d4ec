"""The lessons as tests: ``pytest`` runs each notebook in ``notebooks/`` under nbval, on the default data.

nbval (in its lax mode: a cell passes when it runs without an exception; no notebook stores
outputs) runs each notebook in its own kernel, one test per code cell. The kernel starts with
``ALOHAMORA_DATA`` pointing at the generated default data, whatever the environment says, so the
quick tier always checks what a fresh clone shows; ``tests/test_notebooks.py`` runs them on the
course data too. ``pytest --nbval-lax notebooks/`` (nbval's own collection) still works as usual.
"""
import os
from pathlib import Path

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


def pytest_collect_file(file_path, parent):
    opt = parent.config.option
    if file_path.suffix == ".ipynb" and file_path.parent == LESSONS and not (opt.nbval or opt.nbval_lax):
        return Lesson.from_parent(parent, path=file_path)
