"""The ``report`` command: every method on every set, as figures and error tables."""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import matplotlib
import numpy as np

from .data import find_datasets, load_dataset, resolve_root
from .errors import AlohamoraDataError
from .estimators import DEFAULT_ALPHA, ESTIMATORS, METHODS
from .pipeline import euler_degrees, run_estimators, score
from .preparation import prepare

MARKER = ".alohamora-report"


def _output_folder(out: Path, force: bool) -> Path:
    if out.exists() and not out.is_dir():
        raise AlohamoraDataError(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file() and not force:
        raise AlohamoraDataError(f"{out}: not empty and not made by 'report'; choose another folder or pass --force")
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("Written by 'python -m alohamora_lib report'; safe to overwrite.\n")
    return out


def markdown_table(results: dict, alpha: float) -> str:
    """Markdown tables of mean tilt error, mean rotation error and Euler RMSE per set and method."""
    names = {"gyro": "gyro", "accel": "accel", "complementary": "compl."}
    names.update({m: ESTIMATORS[m].label for m in METHODS if m not in names})
    lines = [f"Errors against Vicon in degrees, complementary alpha = {alpha:g}; "
             "samples inside Vicon gaps are left out.", "",
             "| set | samples | tilt: " + " | tilt: ".join(names[m] for m in METHODS)
             + " | rotation: " + " | rotation: ".join(names[m] for m in METHODS) + " |",
             "|---:|---:|" + "---:|" * (2 * len(METHODS))]
    for n, r in results.items():
        tilt = [r["errors"][m]["tilt_mean"] for m in METHODS]
        rot = [r["errors"][m]["rotation_mean"] for m in METHODS]
        best = int(np.argmin(tilt))
        cells = [f"**{v:.2f}**" if i == best else f"{v:.2f}" for i, v in enumerate(tilt)]
        lines.append(f"| {n} | {r['samples']} | " + " | ".join(cells) + " | "
                     + " | ".join(f"{v:.1f}" for v in rot) + " |")
    if results:
        mean_tilt = [np.mean([r["errors"][m]["tilt_mean"] for r in results.values()]) for m in METHODS]
        mean_rot = [np.mean([r["errors"][m]["rotation_mean"] for r in results.values()]) for m in METHODS]
        lines.append("| mean | | " + " | ".join(f"{v:.2f}" for v in mean_tilt) + " | "
                     + " | ".join(f"{v:.1f}" for v in mean_rot) + " |")
    lines += ["", "ZYX Euler-angle RMSE (deg; misleading near pitch ±90°, see the lessons):", "",
              "| set | " + " | ".join(f"{names[m]} roll / pitch / yaw" for m in METHODS) + " |",
              "|---:|" + "---|" * len(METHODS)]
    for n, r in results.items():
        cells = [" / ".join(f"{r['errors'][m][a + '_rmse']:.1f}" for a in ("roll", "pitch", "yaw")) for m in METHODS]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    repaired = sorted({k for r in results.values() for k, v in r["repairs"].items() if v})
    if repaired:
        lines += ["", "Repairs made before scoring (counts; see the lessons for what each means):", "",
                  "| set | " + " | ".join(k.replace("_", " ") for k in repaired) + " |",
                  "|---:|" + "---:|" * len(repaired)]
        for n, r in results.items():
            lines.append(f"| {n} | " + " | ".join(str(r["repairs"].get(k, 0)) for k in repaired) + " |")
    return "\n".join(lines) + "\n"


def make_report(out, root=None, alpha: float = DEFAULT_ALPHA, force: bool = False, progress: bool = True,
                animation: bool = True, numbers=None) -> dict:
    """Write ``setN-euler.png`` for every set and ``errors.md`` / ``errors.json`` for the training sets.

    With ``animation``, also ``setN-rotplot.mp4`` (``.gif`` without ffmpeg): the four-panel
    rotplot animation of the whole set at twice real time. ``numbers`` limits the sets.

    Returns the results: ``{set number: {'samples', 'repairs', 'errors': {method: summary}}}``.
    """
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from .viz.plotting import LABELS, plot_euler

    base = resolve_root(root).path
    out = _output_folder(Path(out), force)
    results = {}
    animations = []
    infos = find_datasets(base)
    if numbers:
        unknown = sorted(set(numbers) - {d.number for d in infos})
        if unknown:
            raise AlohamoraDataError(f"no set(s) {unknown} in {base}; available sets: {[d.number for d in infos]}")
        infos = [d for d in infos if d.number in numbers]
    for info in tqdm(infos, desc="sets", unit="set", disable=not progress):
        prep = prepare(load_dataset(info.number, base))
        estimates = run_estimators(prep, alpha=alpha)
        series = {"vicon": euler_degrees(prep.truth)} if prep.truth is not None else {}
        series.update({m: euler_degrees(estimates[m]) for m in METHODS})
        kind = "training set, against Vicon" if prep.truth is not None else "test set, no ground truth"
        fig = plot_euler(prep.t, series, title=f"Set {info.number} ({kind}), alpha = {alpha:g}")
        fig.savefig(out / f"set{info.number}-euler.png", dpi=90)
        plt.close(fig)
        if animation:
            from .viz.animation import animate, export
            shown = {LABELS[m]: estimates[m] for m in METHODS}
            if prep.truth is not None:
                shown["Vicon"] = prep.truth
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "no ffmpeg: GIF instead" is said once below
                written = export(animate(prep.t, shown, fps=10, speed=2), out / f"set{info.number}-rotplot.mp4")
            animations.append(written.name)
        if prep.truth is not None:
            results[info.number] = {"samples": len(prep), "repairs": prep.repairs, "errors": score(prep, estimates)}
    (out / "errors.json").write_text(json.dumps({"alpha": alpha, "data": str(base), "sets": results}, indent=2))
    (out / "errors.md").write_text(markdown_table(results, alpha))
    if animations and animations[0].endswith(".gif"):
        print("animations written as GIF: no ffmpeg found (pip install imageio-ffmpeg, or install ffmpeg, for MP4)")
    return results
