"""Wall and CPU time of building the static edition (``python -m alohamora_lib site``), per job count.

    python benchmarks/site.py [--data ROOT] [--jobs 1 2]

Each build executes every lesson once (myst-nb, ``nb_execution_mode = "force"``, ``--jobs``
lessons at a time as Sphinx's parallel read) and writes the HTML; the CPU time counts the
build's processes and the lessons' kernels. Prints one line per job count.
"""
from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

from alohamora_lib.site import build_site


def cpu_of_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder the lessons run on (default: the generated default data)")
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2], help="job counts to time")
    args = parser.parse_args()
    for jobs in args.jobs:
        with tempfile.TemporaryDirectory() as tmp:
            cpu, start = cpu_of_children(), time.perf_counter()
            out = build_site(Path(tmp) / "site", args.data, jobs=jobs)
            wall, cpu = time.perf_counter() - start, cpu_of_children() - cpu
            size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file()) / 1e6
            print(f"jobs {jobs}: {wall:.0f} s wall, {cpu:.0f} s CPU, {len(list(out.glob('*.html')))} pages, "
                  f"{size:.0f} MB")


if __name__ == "__main__":
    main()
