"""Latency of the explorer's controls, driven headless on the largest training set.

    python benchmarks/explorer_latency.py [--data ROOT] [--steps 30]
    python benchmarks/explorer_latency.py --browser [--data ROOT]   # in JupyterLab, key press to redraw

One alpha step = the slider's value changes, the complementary filter is recomputed,
the plots and the four boxes are redrawn (blitted) on the ipympl canvas, including the
PNG it would send to the browser. Prints the median and 90th percentile.

``--browser`` runs lesson 05 in JupyterLab in headless Chromium (as
``tests/browser/test_jupyterlab.py`` does) and times, in the page, each arrow-key press on
the alpha slider up to the canvas drawing the new image.
"""
import argparse
import os
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("module://ipympl.backend_nbagg")

import numpy as np  # noqa: E402

from alohamora_lib import data  # noqa: E402
from alohamora_lib.viz.widgets import ALPHA_GRID, Explorer  # noqa: E402


def timed(action, values):
    out = []
    for v in values:
        start = time.perf_counter()
        action(v)
        out.append(time.perf_counter() - start)
    return 1e3 * np.array(out)


def report(name, ms):
    print(f"{name:>10}: median {np.median(ms):6.1f} ms, 90th percentile {np.percentile(ms, 90):6.1f} ms "
          f"({len(ms)} steps)")


def in_kernel(args):
    sizes = {d.number: data.load_dataset(d.number, args.data).vals.shape[1]
             for d in data.find_datasets(args.data) if d.has_vicon}
    largest = max(sizes, key=sizes.get)
    start = time.perf_counter()
    explorer = Explorer(args.data, numbers=[largest])
    explorer.fig.canvas.syncing_data_url = False  # act as if a browser showed the canvas
    explorer.fig.canvas.draw()
    print(f"set {largest} ({sizes[largest]} IMU samples); explorer built in {time.perf_counter() - start:.2f} s")
    alphas = [ALPHA_GRID[i % len(ALPHA_GRID)] for i in range(args.steps)]

    def set_alpha(v):
        explorer.alpha_slider.value = v
        explorer.fig.canvas.get_diff_image()  # the PNG ipympl sends

    def set_time(v):
        explorer.time_slider.value = float(v)
        explorer.fig.canvas.get_diff_image()

    report("alpha step", timed(set_alpha, alphas))
    report("time step", timed(set_time, np.linspace(0, explorer.time_slider.max, args.steps)))


def in_browser(args):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "browser"))
    from harness import Lab, explorer_latency, open_notebook, run_all  # noqa: E402
    env = {"ALOHAMORA_DATA": args.data} if args.data else {}
    with Lab(env=env) as lab, lab.page((1366, 768)) as page:
        open_notebook(page, lab, "05-complementary-filter.ipynb")
        run_all(page)
        ms = explorer_latency(page, args.steps)
    report("alpha key", np.array(ms))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--browser", action="store_true", help="key press to redraw in JupyterLab (Chromium)")
    args = parser.parse_args()
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    in_browser(args) if args.browser else in_kernel(args)


if __name__ == "__main__":
    main()
