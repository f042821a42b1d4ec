"""Grading throughput at class scale: notebooks per minute with 1 and 2 jobs, CPU per notebook, the overhead.

Makes a class of synthetic submissions for all six graded lessons (per lesson and per kind:
correct, a wrong function, blank, a kernel that dies, a file that is not a notebook), grades it
with ``assignments grade --jobs 1`` and ``--jobs 2``, and runs the same notebooks once with
nbclient alone, one after the other (their own Run-All, kernel start included). Prints, for each:
the wall-clock time and notebooks per minute, the CPU seconds (user + system) of the whole process
tree per notebook, the speed-up of 2 jobs, the overhead beyond the notebooks' own Run-All in wall
and in CPU terms, the load average during each run (a wall time at a load above the cores is
other people's work as much as this), and what a class of 120 x 5 would take at the measured rate.

CPU is what does not depend on the machine's load: the grader's own processes are counted by
``getrusage`` (themselves and their reaped children); the sandboxed worker and kernel, whose
times bubblewrap does not hand back, are read from ``/proc`` every 0.05 s (so up to 0.05 s per
process is missed). Linux with bubblewrap only. The own Run-All runs with one BLAS thread, as the
sandbox does.

    python benchmarks/grading.py [--per-kind 1] [--data PATH] [--jobs 1 2] [--lessons LESSON ...] [--no-own]

Which data the notebooks ran on is printed first: the default data's lessons are shorter than the course's.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import nbformat

from alohamora_lib import assignments
from alohamora_lib.assignments import sandbox

KINDS = ("correct", "wrong", "blank", "dies", "garbled")
RUN = ("correct", "wrong", "blank", "dies")  # the kinds with a notebook to run
TICK = os.sysconf("SC_CLK_TCK")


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


def make_class(folder: Path, per_kind: int, lessons) -> int:
    count = 0
    for lesson in lessons:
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


def _stat(pid: str):
    """``(ppid, name, CPU s of the process itself)`` from /proc, or None if it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            text = f.read()
    except OSError:
        return None
    name, rest = text[text.index("(") + 1:text.rindex(")")], text[text.rindex(")") + 2:].split()
    return int(rest[1]), name, (int(rest[11]) + int(rest[12])) / TICK


class Meter(threading.Thread):
    """While running: the CPU seconds of every process inside a sandbox under this one, and the load average."""

    def __init__(self, every: float = 0.05):
        super().__init__(daemon=True)
        self.every, self.stop = every, threading.Event()
        self.parent, self.inside, self.cpu, self.loads, self.own = {}, set(), {}, [], 0.0

    def _sandboxed(self, pid: int) -> bool:
        """Whether ``pid`` runs in a bubblewrap sandbox that this process started."""
        inside = False
        while pid in self.parent and pid != os.getpid():
            pid, name = self.parent[pid][0], self.parent.get(self.parent[pid][0], (None, ""))[1]
            inside = inside or name == "bwrap"
        return inside and pid == os.getpid()

    def _sweep(self) -> None:
        fresh = {}
        for pid in map(int, filter(str.isdigit, os.listdir("/proc"))):
            if pid not in self.parent or pid in self.inside:  # a new process, or one to follow
                stat = _stat(str(pid))
                if stat is not None:
                    fresh[pid] = stat
        for pid, (ppid, name, _) in fresh.items():
            self.parent.setdefault(pid, (ppid, name))
        for pid, (_, name, cpu) in fresh.items():
            if pid not in self.inside and name != "bwrap" and self._sandboxed(pid):
                self.inside.add(pid)
            if pid in self.inside:
                self.cpu[pid] = cpu

    def run(self) -> None:
        start, last = time.thread_time(), 0.0
        self.parent = {p: (None, "") for p in map(int, filter(str.isdigit, os.listdir("/proc")))}  # not ours
        while not self.stop.wait(self.every):
            self._sweep()
            if time.monotonic() - last >= 5:
                self.loads.append(os.getloadavg()[0])
                last = time.monotonic()
        self._sweep()
        self.own = time.thread_time() - start


def measured(run):
    """Run ``run()``; its result, wall seconds, CPU seconds of the whole tree and the 1-min loads seen."""
    meter = Meter()
    before = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
    meter.start()
    start = time.perf_counter()
    value = run()
    wall = time.perf_counter() - start
    meter.stop.set()
    meter.join()
    after = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
    used = sum(a.ru_utime + a.ru_stime - b.ru_utime - b.ru_stime for a, b in zip(after, before, strict=True))
    grader = used - meter.own
    return value, wall, grader + sum(meter.cpu.values()), meter.loads + [os.getloadavg()[0]]


def own_run_all(per_kind: int, lessons) -> None:
    """Run-All of the submissions that have a notebook to run, with nbclient alone, one after the other."""
    from nbclient import NotebookClient
    from nbclient.exceptions import DeadKernelError

    with tempfile.TemporaryDirectory() as tmp:
        for lesson in lessons:
            for kind in RUN:
                for _ in range(per_kind):
                    client = NotebookClient(submission(lesson, kind), timeout=600, kernel_name="python3",
                                            allow_errors=True, resources={"metadata": {"path": tmp}})
                    client.widget_registry = {}  # as the grader's worker: no Output widget mimic to stall on
                    try:
                        client.execute(stderr=subprocess.DEVNULL)
                    except DeadKernelError:
                        pass


def stopped(results) -> int:
    """How many notebooks a time limit stopped (a cell, a call or the whole notebook): none, when all is well."""
    return sum(any("time limit" in text for text in [r.reason, *r.notes, *(e.reason or "" for e in r.exercises)])
               for r in results)


def loads(seen: list) -> str:
    return f"load {min(seen):.1f}-{max(seen):.1f}" if len(seen) > 1 else f"load {seen[0]:.1f}"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-kind", type=int, default=1, help="students of each kind per lesson (default 1)")
    parser.add_argument("--data", help="data folder (default: as the library resolves it)")
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2], help="job counts to time (default 1 2)")
    parser.add_argument("--lessons", nargs="+", choices=assignments.LESSONS, default=list(assignments.LESSONS),
                        metavar="LESSON", help="graded lessons to submit (default: all six)")
    parser.add_argument("--no-own", action="store_true", help="skip the own Run-All (grading times only)")
    args = parser.parse_args(argv)
    if sandbox.isolation() != "bubblewrap":
        sys.exit("this benchmark reads the sandboxes' CPU time: it needs bubblewrap (apt-get install bubblewrap)")
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.update(sandbox.ONE_THREAD)  # the own Run-All's kernels as the sandbox's
    from alohamora_lib.data import resolve_root

    data = resolve_root(report=False)
    print(f"{os.cpu_count()} cores; load average before: {' '.join(f'{x:.1f}' for x in os.getloadavg())}; "
          f"{data}")
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        n = make_class(Path(tmp), args.per_kind, args.lessons)
        executed = len(args.lessons) * len(RUN) * args.per_kind
        for jobs in args.jobs:
            results, wall, cpu, seen = measured(lambda jobs=jobs: assignments.grade(tmp, jobs=jobs))
            assert len(results) == n, (len(results), n)
            runs[jobs] = wall, cpu
            print(f"{jobs} job{'s' if jobs > 1 else ' '}: {n} notebooks in {wall:5.0f} s, "
                  f"{60 * n / wall:4.1f} notebooks/min, CPU {cpu / executed:.2f} s per notebook run, "
                  f"{loads(seen)}; {stopped(results)} stopped by a time limit", flush=True)
    if args.no_own:
        return
    _, own, own_cpu, seen = measured(lambda: own_run_all(args.per_kind, args.lessons))
    print(f"own Run-All of the {executed} that run: {own:.0f} s, CPU {own_cpu / executed:.2f} s per notebook, "
          f"{loads(seen)}")
    if 1 in runs:
        wall, cpu = runs[1]
        print(f"overhead of grading (1 job) beyond the own Run-All: wall {100 * (wall / own - 1):+.0f} %, "
              f"CPU {100 * (cpu / own_cpu - 1):+.0f} % (target <= 20 %)")
    if 1 in runs and 2 in runs:
        print(f"2 jobs / 1 job throughput: {runs[1][0] / runs[2][0]:.2f} x (target >= 1.8 on 2 cores); "
              f"CPU per notebook 2 jobs / 1 job: {runs[2][1] / runs[1][1]:.2f}")
    jobs = max(runs)
    per = runs[jobs][0] / executed  # every notebook as costly as one that runs: the garbled ones cost nothing
    print(f"a class of 120 students x 5 lessons (600 notebooks that run), {jobs} job{'s' if jobs > 1 else ''}: "
          f"about {600 * per / 60:.0f} min at this rate; on {os.cpu_count()} free cores, from the CPU per notebook, "
          f"about {600 * runs[jobs][1] / executed / os.cpu_count() / 60:.0f} min")


if __name__ == "__main__":
    sys.exit(main())
