"""A plain (not editable) install carries what the instructor's commands need: the lessons and the classroom
files, so ``assignments build`` works away from the repository."""
import os
import shutil
import subprocess
import sys

import pytest

from paths import REPO

pytest.importorskip("nbgrader", reason="nbgrader not installed: pip install -r requirements.txt")
pytestmark = pytest.mark.slow


def test_a_course_is_built_from_a_plain_install(tmp_path):
    target, copy = tmp_path / "site", tmp_path / "src"   # pip builds in the source folder: a copy of it
    shutil.copytree(REPO, copy, ignore=shutil.ignore_patterns(".git", ".venv", "build", "*.egg-info", "__pycache__",
                                                            "course", "artifacts", ".hypothesis"))
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--target", str(target), str(copy)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (target / "alohamora_lib" / "lessons" / "05-complementary-filter.ipynb").is_file()
    assert (target / "alohamora_lib" / "classroom" / "nbgrader_config.py").is_file()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(target), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", "import alohamora_lib.assignments as a; print(a.NOTEBOOKS)"],
                          capture_output=True, text=True, cwd=elsewhere, env=env)
    assert proc.stdout.strip() == str(target / "alohamora_lib" / "lessons"), proc.stdout + proc.stderr
    proc = subprocess.run([sys.executable, "-m", "alohamora_lib", "assignments", "build", "--out", "course"],
                          capture_output=True, text=True, cwd=elsewhere, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    for lesson in ("01-raw-to-physical", "05-complementary-filter"):
        assert (elsewhere / "course" / "release" / lesson / f"{lesson}.ipynb").is_file()
    assert (elsewhere / "course" / "release" / "README.md").is_file()
