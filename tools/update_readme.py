"""Regenerate the generated parts of README.md: the accuracy table and its figure.

    python tools/update_readme.py --data PATH/TO/course-data

Runs ``python -m alohamora_lib report`` on the course data and splices its
``errors.md`` between the README's ``<!-- accuracy -->`` markers; copies one
set's Euler figure to ``docs/img/``.
"""
import argparse
import shutil
import tempfile
from pathlib import Path

from alohamora_lib.report import make_report
from markers import splice

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
FIGURE_SET = 4


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="the course data folder")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        make_report(tmp, args.data, animation=False, progress=False)
        table = (Path(tmp) / "errors.md").read_text()
        shutil.copy(Path(tmp) / f"set{FIGURE_SET}-euler.png", REPO / "docs" / "img" / "course-set4-euler.png")
    README.write_text(splice(README.read_text(), "accuracy", table, "README.md"))
    print("README.md accuracy table and docs/img/course-set4-euler.png updated")


if __name__ == "__main__":
    main()
