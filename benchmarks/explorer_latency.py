"""Latency of the explorer's controls, quiet and beside one CPU-bound process per core.

    python benchmarks/explorer_latency.py [--data ROOT] [--steps 30]      # in the kernel, headless
    python benchmarks/explorer_latency.py --browser [--data ROOT]         # JupyterLab: key press to picture
    python benchmarks/explorer_latency.py --voila [--data ROOT]           # Voilà: page opened to first picture

Each measurement runs twice: on the machine as it is ("quiet"), then with one busy-loop
process per core running beside it ("loaded"). Each line says the load average (1 min) seen
when it started: on a shared machine "quiet" is only as quiet as the others let it be.

In the kernel, one alpha step = the slider's value changes, the complementary filter is
recomputed, the axes it changes are redrawn (blitted) on the ipympl canvas and the frame
the browser would get is encoded; a time step likewise. ``--browser`` runs lesson 05 in
JupyterLab in headless Chromium (as ``tests/browser/test_jupyterlab.py`` does) and times,
in the page, each arrow-key press on the alpha slider up to the canvas drawing the new
image. ``--voila`` opens the dashboard under Voilà (configured by the repository's ``voila.json``)
and times the page's navigation start to the explorer canvas's first drawn image. Each prints
the median and the 90th percentile.
"""
import argparse
import contextlib
import os
import subprocess
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("module://ipympl.backend_nbagg")

import numpy as np  # noqa: E402

from alohamora_lib import data  # noqa: E402
from alohamora_lib.viz.widgets import ALPHA_GRID, Explorer  # noqa: E402

HERE = Path(__file__).resolve().parent


@contextlib.contextmanager
def busy_cores(count: int):
    """``count`` busy-loop processes (one per core), stopped on leaving."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]
    try:
        time.sleep(1.0)  # running before the measurement starts
        yield
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()


def timed(action, values):
    out = []
    for v in values:
        start = time.perf_counter()
        action(v)
        out.append(time.perf_counter() - start)
    return 1e3 * np.array(out)


def report(name, ms, load):
    print(f"{name:>24}: median {np.median(ms):6.1f} ms, 90th percentile {np.percentile(ms, 90):6.1f} ms "
          f"({len(ms)} samples, load {load:.1f})")


def in_kernel(args, label):
    sizes = {d.number: data.load_dataset(d.number, args.data).vals.shape[1]
             for d in data.find_datasets(args.data) if d.has_vicon}
    largest = max(sizes, key=sizes.get)
    load = os.getloadavg()[0]
    explorer = Explorer(args.data, numbers=[largest])
    explorer.fig.canvas.syncing_data_url = False  # act as if a browser showed the canvas
    sent = []
    explorer.fig.canvas.send_binary = lambda frame: sent.append(len(frame))
    explorer.fig.canvas.draw()
    alphas = [ALPHA_GRID[i % len(ALPHA_GRID)] for i in range(args.steps)]

    def set_alpha(v):
        explorer.alpha_slider.value = v

    def set_time(v):
        explorer.time_slider.value = float(v)

    report(f"{label} alpha step (kernel)", timed(set_alpha, alphas), load)
    report(f"{label} time step (kernel)", timed(set_time, np.linspace(0, explorer.time_slider.max, args.steps)), load)
    print(f"{'':>24}  set {largest} ({sizes[largest]} IMU samples); frames sent {np.median(sent) / 1e3:.0f} kB median")


def _harness():
    sys.path.insert(0, str(HERE.parent / "tests" / "browser"))
    import harness
    return harness


def in_browser(args, label):
    h = _harness()
    env = {"ALOHAMORA_DATA": args.data} if args.data else {}
    with h.Lab(env=env) as lab, lab.page((1366, 768)) as page:
        h.open_notebook(page, lab, "05-complementary-filter.ipynb")
        h.run_all(page)
        load = os.getloadavg()[0]
        ms = h.explorer_latency(page, args.steps)
    report(f"{label} alpha key (JupyterLab)", np.array(ms), load)


def in_voila(args, label):
    h = _harness()
    env = {"ALOHAMORA_DATA": args.data} if args.data else {}
    ms = []
    with h.Lab(env=env, voila=True) as server:
        load = os.getloadavg()[0]
        for _ in range(args.opens):
            with server.page((1280, 720)) as page:
                h.count_draws_from_the_start(page)
                page.goto(f"{server.base}/voila/render/explorer-dashboard.ipynb", wait_until="commit")
                ms.append(h.first_picture_ms(page))
                h.wait_for_explorer(page)
    report(f"{label} first picture (Voilà)", np.array(ms), load)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--opens", type=int, default=3, help="Voilà pages opened (--voila)")
    parser.add_argument("--browser", action="store_true", help="key press to picture in JupyterLab (Chromium)")
    parser.add_argument("--voila", action="store_true", help="page opened to first picture under Voilà")
    parser.add_argument("--quiet-only", action="store_true", help="leave out the loaded run")
    args = parser.parse_args()
    if args.data:
        os.environ["ALOHAMORA_DATA"] = args.data
    run = in_voila if args.voila else in_browser if args.browser else in_kernel
    run(args, "quiet")
    if not args.quiet_only:
        with busy_cores(os.cpu_count() or 1):
            run(args, "loaded")


if __name__ == "__main__":
    main()
