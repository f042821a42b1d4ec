"""Lesson 05 executed headless N times, as a student's ``jupyter nbconvert --execute`` runs it.

    python benchmarks/lesson05_headless.py [--runs 20] [--data ROOT] [--timeout 300] [--notebook PATH]

Each run starts a fresh kernel and executes every cell with plain nbclient (the library behind
``nbconvert --execute``), with none of the grader's or the static site's protections: nbclient
plays its own stand-in for every Output widget it is shown. A run that waits longer than
``--timeout`` seconds on one cell counts as stalled (the hang of nbclient issue 312 that
``ipywidgets.interact`` could trigger), one that raises as failed. Prints each run's time and
the count of runs that finished.
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

REPO = Path(__file__).resolve().parent.parent
LESSON = REPO / "notebooks" / "05-complementary-filter.ipynb"


def run_once(path: Path, timeout: float) -> tuple[str, float]:
    """``(outcome, seconds)`` of one execution of the notebook at ``path``: finished, stalled or failed."""
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    try:
        client.execute()
        outcome = "finished"
    except CellTimeoutError:
        outcome = "stalled"
    except (CellExecutionError, DeadKernelError) as err:
        outcome = f"failed: {str(err).strip().splitlines()[-1][:120]}"
    return outcome, time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="executions (default 20)")
    parser.add_argument("--data", default=None, help="the data folder (ALOHAMORA_DATA for the kernels)")
    parser.add_argument("--timeout", type=float, default=300.0, help="s one cell may take before it counts as stalled")
    parser.add_argument("--notebook", type=Path, default=LESSON, help="the notebook (default lesson 05)")
    args = parser.parse_args()
    if args.data:
        os.environ["ALOHAMORA_DATA"] = str(Path(args.data).resolve())
    # the kernels import the library of this checkout
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    print(f"{args.notebook.name}, {args.runs} runs, data: {os.environ.get('ALOHAMORA_DATA', 'default')}, "
          f"a cell may take {args.timeout:g} s", flush=True)
    outcomes, times = [], []
    for i in range(1, args.runs + 1):
        outcome, seconds = run_once(args.notebook, args.timeout)
        outcomes.append(outcome)
        times.append(seconds)
        print(f"run {i:>3}: {outcome} in {seconds:.1f} s", flush=True)
    done = [t for o, t in zip(outcomes, times, strict=True) if o == "finished"]
    stalled = outcomes.count("stalled")
    print(f"{len(done)} of {args.runs} finished, {stalled} stalled, {args.runs - len(done) - stalled} failed; "
          + (f"finished runs: median {statistics.median(done):.1f} s, {min(done):.1f}-{max(done):.1f} s"
             if done else "no run finished"))
    return 0 if len(done) == args.runs else 1


if __name__ == "__main__":
    sys.exit(main())
