"""Latency of the explorer's controls, driven headless on the largest training set.

    python benchmarks/explorer_latency.py [--data ROOT] [--steps 30]

One alpha step = the slider's value changes, the complementary filter is recomputed,
the plots are redrawn (blitted) and the rotplot boxes redrawn, on the ipympl canvas,
including the PNG it would send to the browser. Prints the median and 90th percentile.
"""
import argparse
import time

import matplotlib

matplotlib.use("module://ipympl.backend_nbagg")

import numpy as np  # noqa: E402

from alohamora_lib import data  # noqa: E402
from alohamora_lib.viz.widgets import Explorer  # noqa: E402


def timed(action, values):
    out = []
    for v in values:
        start = time.perf_counter()
        action(v)
        out.append(time.perf_counter() - start)
    return 1e3 * np.array(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="data folder (default: $ALOHAMORA_DATA, data/course/, default data)")
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()
    sizes = {d.number: data.load_dataset(d.number, args.data).vals.shape[1]
             for d in data.find_datasets(args.data) if d.has_vicon}
    largest = max(sizes, key=sizes.get)
    start = time.perf_counter()
    explorer = Explorer(args.data, numbers=[largest])
    for fig in (explorer.fig, explorer.boxes_fig):  # act as if a browser showed the canvases
        fig.canvas.syncing_data_url = False
        fig.canvas.draw()
    print(f"set {largest} ({sizes[largest]} IMU samples); explorer built in {time.perf_counter() - start:.2f} s")
    taus = np.geomspace(0.05, 3.0, args.steps)

    def set_tau(v):
        explorer.tau_slider.value = v

    def set_time(v):
        explorer.time_slider.value = int(v)

    for name, action, values in [("alpha step", set_tau, taus),
                                 ("time step", set_time, np.linspace(0, explorer.time_slider.max, args.steps))]:
        ms = timed(action, values)
        print(f"{name:>10}: median {np.median(ms):6.1f} ms, 90th percentile {np.percentile(ms, 90):6.1f} ms "
              f"({len(ms)} steps)")


if __name__ == "__main__":
    main()
