"""Time and size of a student's setup against the full one, each in a fresh virtual environment.

    python benchmarks/install.py [--runs 1] [--setups student full]

``student`` is ``pip install -r requirements-student.txt`` (the library and JupyterLab with its
widgets), ``full`` is ``pip install -r requirements.txt`` (every extra and Voila). Each run makes a
new venv in a temporary folder, upgrades nothing, and installs with ``--no-cache-dir`` (what a
fresh machine downloads); the time counts the install only, not the venv's creation. Prints one
line per run with the load average, then the ratio of the medians.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
REQUIREMENTS = {"student": "requirements-student.txt", "full": "requirements.txt"}


def folder_size_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and not p.is_symlink()) / 1e6


def install(setup: str) -> tuple[float, float]:
    """(seconds, MB) of installing ``setup`` into a fresh venv."""
    with tempfile.TemporaryDirectory() as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "--no-cache-dir",
               "--disable-pip-version-check", "-r", REQUIREMENTS[setup]]
        start = time.perf_counter()
        subprocess.run(pip, cwd=REPO, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return time.perf_counter() - start, folder_size_mb(venv)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="installs of each setup, alternating")
    parser.add_argument("--setups", nargs="+", choices=sorted(REQUIREMENTS), default=["student", "full"])
    args = parser.parse_args()
    times: dict[str, list[float]] = {s: [] for s in args.setups}
    for run in range(args.runs):
        for setup in args.setups:
            seconds, size = install(setup)
            times[setup].append(seconds)
            load = " ".join(f"{x:.1f}" for x in os.getloadavg())
            print(f"{setup} (run {run + 1}): {seconds:.0f} s, {size:.0f} MB, load {load}", flush=True)
    if {"student", "full"} <= set(times):
        ratio = statistics.median(times["student"]) / statistics.median(times["full"])
        print(f"student / full install time: {ratio:.2f}")


if __name__ == "__main__":
    main()
