"""How long each lesson takes to run top to bottom, as a student's "Run All" or ``nbconvert --execute`` does.

    python benchmarks/lessons.py [--data ROOT] [--notebooks DIR] [--only 01 05 ...]
    python benchmarks/lessons.py --against OTHER_CHECKOUT [--repeat 2] [--json docs/lesson-times.json]

Each lesson runs once in a fresh kernel with plain nbclient (kernel start included), one after the
other, on the data the library resolves (``--data``: the course data's folder). Prints one line per
lesson with its wall time, then the total and the load average (the machine's other work slows a
run; compare runs made at the same load). ``--notebooks`` times another checkout's lessons (run it
with that checkout's library first on ``PYTHONPATH``), for a before-and-after. ``--against`` does the
before-and-after in one run: each lesson of another checkout (its own library on the kernel's
``PYTHONPATH``) and then the same lesson here, one after the other, so that both see the same load
(``--repeat``: that many times, the order swapped each time, the faster run of each kept);
``--json`` writes both columns, the load and the commits for ``tools/nav.py``'s table in the README.
"""
import argparse
import json
import os
import subprocess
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


def run_with(path: Path, library: Path) -> tuple[str, float]:
    """:func:`run` with ``library`` (a checkout's folder) first on the kernel's ``PYTHONPATH``."""
    before = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(library)] + ([before] if before else []))
    try:
        return run(path)
    finally:
        if before is None:
            os.environ.pop("PYTHONPATH")
        else:
            os.environ["PYTHONPATH"] = before


def commit(checkout: Path) -> str:
    return subprocess.run(["git", "-C", str(checkout), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip() or "?"


def against(other: Path, only, out: Path | None, repeat: int = 1) -> int:
    """Each lesson of ``other`` and of this checkout, one after the other, ``repeat`` times (the order swapped each
    time); the faster run of each, in two columns, printed (and written)."""
    names = sorted({p.name for p in (REPO / "notebooks").glob("[0-9]*.ipynb")}
                   | {p.name for p in (other / "notebooks").glob("[0-9]*.ipynb")})
    loads, times, failed = [os.getloadavg()[0]], {}, 0
    print(f"{'lesson':28s} {commit(other):>9s} {commit(REPO):>9s}  (s)", flush=True)
    for name in names:
        if only and not any(name.startswith(n) for n in only):
            continue
        runs = {other: [], REPO: []}
        for k in range(repeat):
            for checkout in (other, REPO) if k % 2 == 0 else (REPO, other):
                path = checkout / "notebooks" / name
                outcome, seconds = run_with(path, checkout) if path.is_file() else ("absent", float("nan"))
                failed += outcome not in ("ok", "absent")
                runs[checkout].append(seconds if outcome == "ok" else None)
                loads.append(os.getloadavg()[0])
        row = [None if None in r else round(min(r), 1) for r in runs.values()]
        times[name.split("-")[0]] = row
        print(f"{Path(name).stem:28s} " + " ".join(f"{x:9.1f}" if x is not None else f"{'-':>9s}" for x in row),
              flush=True)
    load = f"{min(loads):.1f}-{max(loads):.1f}"
    print(f"load average {load} ({os.cpu_count()} cores)")
    if out is not None:
        out.write_text(json.dumps({"before": commit(other), "now": commit(REPO), "load": load, "cores": os.cpu_count(),
                                   "repeat": repeat, "seconds": times}, indent=1) + "\n")
    return 1 if failed else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: as the library resolves it)")
    parser.add_argument("--notebooks", type=Path, default=REPO / "notebooks", help="the lessons' folder")
    parser.add_argument("--only", nargs="+", default=[], help="lesson numbers to run (default: all)")
    parser.add_argument("--against", type=Path, help="another checkout: time its lessons and these, alternately")
    parser.add_argument("--json", type=Path, help="with --against: write the two columns to this file")
    parser.add_argument("--repeat", type=int, default=1, help="with --against: runs of each, the faster kept")
    args = parser.parse_args(argv)
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    os.environ.setdefault("MPLBACKEND", "Agg")
    if args.against:
        return against(args.against.resolve(), args.only, args.json, args.repeat)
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
