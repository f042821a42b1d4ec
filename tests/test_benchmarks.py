"""The benchmark scripts run (quickly, on the generated default data) and print their tables.

Slow: each script is a process that estimates every set, 5-17 s apiece."""
import subprocess
import sys

import pytest

from paths import DEFAULT_DATA, REPO


@pytest.mark.slow
@pytest.mark.parametrize("script, args, expect", [
    ("accuracy.py", ["--sweep", "--repair", "--calibrate", "--peers"], "leave-one-set-out mean"),
    ("peers.py", ["--repair"], "ours complementary offline"),
    ("speed.py", ["--runs", "1"], "ours complementary"),
    ("tuning.py", [], "beta"),
    ("grading.py", ["--lessons", "01-raw-to-physical", "--jobs", "2", "--no-own"], "; 0 stopped by a time limit"),
    ("lessons.py", ["--only", "00-"], "00-start-here"),
])
def test_benchmark_scripts_run_in_a_quick_mode(script, args, expect):
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / script), "--data", str(DEFAULT_DATA), *args],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert expect in proc.stdout
