"""How long each lesson takes to run top to bottom, as a student's "Run All" or ``nbconvert --execute`` does.

    python benchmarks/lessons.py [--data ROOT] [--notebooks DIR] [--only 01 05 ...]

Each lesson runs once in a fresh kernel with plain nbclient (kernel start included), one after the
other, on the data the library resolves (``--data``: the course data's folder). Prints one line per
lesson with its wall time, then the total and the load average (the machine's other work slows a
run; compare runs made at the same load). ``--notebooks`` times another checkout's lessons (run it
with that checkout's library first on ``PYTHONPATH``), for a before-and-after.
"""
import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, DeadKernelError

REPO = Path(__file__).resolve().parent.parent


def run(path: Path) -> tuple[str, float]:
    """``(outcome, seconds)`` of one Run All of the notebook at ``path``."""
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    try:
        client.execute()
        outcome = "ok"
    except (CellExecutionError, DeadKernelError) as err:
        outcome = f"failed: {str(err).strip().splitlines()[-1][:100]}"
    return outcome, time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: as the library resolves it)")
    parser.add_argument("--notebooks", type=Path, default=REPO / "notebooks", help="the lessons' folder")
    parser.add_argument("--only", nargs="+", default=[], help="lesson numbers to run (default: all)")
    args = parser.parse_args(argv)
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    os.environ.setdefault("MPLBACKEND", "Agg")
    from alohamora_lib.data import resolve_root

    print(f"{resolve_root(report=False)}; load average before: {os.getloadavg()[0]:.1f}", flush=True)
    total, failed = 0.0, 0
    for path in sorted(args.notebooks.glob("[0-9]*.ipynb")):
        if args.only and not any(path.name.startswith(n) for n in args.only):
            continue
        outcome, seconds = run(path)
        total += seconds
        failed += outcome != "ok"
        print(f"{path.stem:28s} {seconds:6.1f} s  {outcome}", flush=True)
    print(f"total {total:.0f} s; load average after: {os.getloadavg()[0]:.1f}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
