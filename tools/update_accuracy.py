"""Regenerate the accuracy tables of docs/benchmarks.md and the README's figure.

    python tools/update_accuracy.py --data PATH/TO/course-data

Runs ``python -m alohamora_lib report`` on the course data and splices its
``errors.md`` between the ``<!-- accuracy -->`` markers of ``docs/benchmarks.md``;
copies one set's Euler figure to ``docs/img/`` (the README shows it).
"""
import argparse
import shutil
import tempfile
from pathlib import Path

from alohamora_lib.report import make_report
from markers import splice

REPO = Path(__file__).resolve().parent.parent
BENCHMARKS = REPO / "docs" / "benchmarks.md"
FIGURE_SET = 4


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="the course data folder")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        make_report(tmp, args.data, animation=False, progress=False)
        table = (Path(tmp) / "errors.md").read_text()
        shutil.copy(Path(tmp) / f"set{FIGURE_SET}-euler.png", REPO / "docs" / "img" / "course-set4-euler.png")
    BENCHMARKS.write_text(splice(BENCHMARKS.read_text(), "accuracy", table, "docs/benchmarks.md"))
    print("docs/benchmarks.md accuracy tables and docs/img/course-set4-euler.png updated")


if __name__ == "__main__":
    main()
