"""``python -m alohamora_lib assignments build|grade``: the command line."""
from __future__ import annotations

from pathlib import Path

from .course import CELL_TIMEOUT, LESSONS, NOTEBOOK_TIMEOUT, NOTES, build
from .grading import grade
from .scores import table

# --- command line -------------------------------------------------------------------------------------------

def _build_cmd(args) -> None:
    messages = []
    release = build(args.out, cell_timeout=args.cell_timeout, messages=messages)
    print(f"wrote the course folder {args.out} and the student release {release} "
          f"({len(LESSONS)} graded assignments: {', '.join(LESSONS)}; and '{NOTES}', the other notebooks, ungraded; "
          "source/ and release/ of each rewritten from notebooks/)")
    for m in messages:
        print(m)


def _grade_cmd(args) -> None:
    from ..data import resolve_root

    print(resolve_root(report=False))  # the data the hidden tests use: the kernels resolve it the same way
    if args.course:
        print(f"grading against the course folder {args.course} (its source/)")
    results = grade(args.submission, json_out=args.json, feedback=args.feedback, cell_timeout=args.cell_timeout,
                    notebook_timeout=args.timeout, course=args.course, hand_grades=args.hand_grades,
                    jobs=args.jobs, memory=int(args.memory_limit * 2**30) if args.memory_limit else 0,
                    rerun=args.rerun)
    print(table(results))
    for m in results.messages:
        print(m)
    if args.feedback:
        without = [f"{r.student} {r.lesson or Path(r.file).name}" for r in results if not r.feedback]
        print(f"wrote feedback for {len(results) - len(without)} of {len(results)} notebooks to {args.feedback}"
              + (f" (none for {', '.join(without)}: see their reasons above)" if without else ""))


def register(subparsers, jobs) -> None:
    """Add ``assignments build`` and ``assignments grade`` to the command line's subcommands; ``jobs`` is the
    command line's argparse type of ``--jobs`` (a whole number of at least 1)."""
    parser = subparsers.add_parser("assignments", help="graded assignments with nbgrader: build a release, grade")
    sub = parser.add_subparsers(dest="assignments_command", required=True)
    b = sub.add_parser("build", help="an nbgrader course folder and its student release (solutions stubbed)")
    b.add_argument("--out", required=True, help="course folder to create or rebuild (keeps its gradebook.db and "
                                                "nbgrader_config.py; refuses a non-empty folder it did not make)")
    b.add_argument("--cell-timeout", type=int, default=None,
                   help=f"s per cell when grading (default {CELL_TIMEOUT}; on a rebuild, sets it in the kept config)")
    b.set_defaults(run=_build_cmd)
    g = sub.add_parser("grade", help="autograde submissions: a score table per exercise")
    g.add_argument("submission", help="a submitted .ipynb, or a folder of them (one subfolder per student, "
                                      "or files named <student>_<lesson>.ipynb)")
    g.add_argument("--json", help="write the scores to this JSON file (for an LMS); merged into one it wrote before")
    g.add_argument("--feedback", help="folder for nbgrader's HTML feedback, <student>/<lesson>.html")
    g.add_argument("--course", help="grade against this course folder's source/ (made by build, maybe edited) "
                                    "instead of the repository's notebooks/")
    g.add_argument("--hand-grades", help="CSV of hand grades: student,lesson,grade_id,points (see INSTRUCTOR.md)")
    g.add_argument("--rerun", action="store_true",
                   help="run every notebook again, even those graded into --json before and unchanged since")
    g.add_argument("--cell-timeout", type=int, default=CELL_TIMEOUT, help=f"s per cell (default {CELL_TIMEOUT})")
    g.add_argument("--timeout", type=int, default=NOTEBOOK_TIMEOUT,
                   help=f"s per notebook, all its cells and tests (default {NOTEBOOK_TIMEOUT})")
    g.add_argument("--jobs", type=jobs, default=None, help="notebooks graded at once (default: the machine's cores)")
    g.add_argument("--memory-limit", type=float, default=8,
                   help="GB of memory per notebook, its kernel included (default 8; 0: no limit)")
    g.set_defaults(run=_grade_cmd)

