"""Where the files the package ships beside its code are: the lessons and the classroom files.

In a clone they are the repository's ``notebooks/`` and ``classroom/``; a plain install puts them inside the
package as ``alohamora_lib/lessons/`` and ``alohamora_lib/classroom/`` (pyproject.toml). Used by the static
site and the classroom commands alike, so that neither imports the other to find them.
"""
from pathlib import Path


def _shipped(folder: str, package: str) -> Path:
    """A folder of the repository (``notebooks``, ``classroom``), or where a plain install put it."""
    here = Path(__file__).resolve().parent
    installed = here / package
    return installed if installed.is_dir() and any(installed.iterdir()) else here.parent / folder


#: The lessons' notebooks.
NOTEBOOKS = _shipped("notebooks", "lessons")
#: The classroom's files (nbgrader's configuration, the hub's, the students' README).
CLASSROOM = _shipped("classroom", "classroom")
