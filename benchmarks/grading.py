"""Grading throughput at class scale: notebooks per minute with 1 and 2 jobs, and the grader's overhead.

Makes a class of synthetic submissions for all five graded lessons (per lesson and per kind:
correct, a wrong function, blank, a kernel that dies, a file that is not a notebook), grades it
with ``assignments grade --jobs 1`` and ``--jobs 2``, and runs the same notebooks' solved source
once with nbclient alone (their own Run-All time). Prints notebooks per minute, the speed-up of
2 jobs, the overhead beyond the notebooks' own run time, and what a class of 120 x 5 would take.

    python benchmarks/grading.py [--per-kind 1] [--data PATH]
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import nbformat

from alohamora_lib import assignments

KINDS = ("correct", "wrong", "blank", "dies", "garbled")


def submission(lesson: str, kind: str):
    nb = nbformat.read(assignments.NOTEBOOKS / f"{lesson}.ipynb", as_version=4)
    first = True
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        if meta.get("solution") and not meta.get("grade"):
            name = cell.source.split("def ", 1)[1].split("(", 1)[0]
            head = cell.source.split("### BEGIN SOLUTION")[0]
            if kind == "blank" or (kind == "wrong" and not first):
                cell.source = head + "    # YOUR CODE HERE\n    raise NotImplementedError()\n"
            elif kind == "wrong":
                cell.source = head + "    return None\n"
            elif kind == "dies" and first:
                cell.source = f"import os\nos._exit(1)\ndef {name}(*args):\n    pass\n"
            first = False
    return nb


def make_class(folder: Path, per_kind: int) -> int:
    count = 0
    for lesson in assignments.LESSONS:
        for kind in KINDS:
            for k in range(per_kind):
                path = folder / f"{kind}{k}" / f"{lesson}.ipynb"
                path.parent.mkdir(parents=True, exist_ok=True)
                if kind == "garbled":
                    path.write_text('{"cells": [')
                else:
                    nbformat.write(submission(lesson, kind), path)
                count += 1
    return count


def own_run_time(per_kind: int) -> float:
    """Seconds to Run-All the correct, wrong and blank submissions with nbclient alone, one after the other."""
    from nbclient import NotebookClient

    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for lesson in assignments.LESSONS:
            for kind in ("correct", "wrong", "blank"):
                nb = submission(lesson, kind)
                start = time.perf_counter()
                NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=True,
                               resources={"metadata": {"path": tmp}}).execute()
                total += (time.perf_counter() - start) * per_kind
    return total


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-kind", type=int, default=1, help="students of each kind per lesson (default 1)")
    parser.add_argument("--data", help="data folder (default: as the library resolves it)")
    args = parser.parse_args(argv)
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    os.environ.setdefault("MPLBACKEND", "Agg")
    with tempfile.TemporaryDirectory() as tmp:
        n = make_class(Path(tmp), args.per_kind)
        executed = n - len(assignments.LESSONS) * args.per_kind  # the garbled files are not run
        times = {}
        for jobs in (1, 2):
            start = time.perf_counter()
            results = assignments.grade(tmp, jobs=jobs)
            times[jobs] = time.perf_counter() - start
            print(f"{jobs} job{'s' if jobs > 1 else ''}: {n} notebooks in {times[jobs]:.0f} s, "
                  f"{60 * n / times[jobs]:.1f} notebooks/min", flush=True)
        assert len(results) == n
    own = own_run_time(args.per_kind)
    print(f"2 jobs / 1 job throughput: {times[1] / times[2]:.2f} x (target >= 1.8 on 2 cores)")
    print(f"the notebooks' own Run-All: {own:.0f} s for the {executed} that run; grading with 1 job: {times[1]:.0f} s, "
          f"overhead {100 * (times[1] / own - 1):.0f} % (target <= 20 %)")
    per = times[2] / n
    print(f"a class of 120 students x 5 lessons (600 notebooks) at this mix, 2 jobs: about {600 * per / 60:.0f} min "
          f"on {os.cpu_count()} cores")


if __name__ == "__main__":
    sys.exit(main())
