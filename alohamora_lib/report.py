"""The ``report`` command: every method on every set, as figures and error tables."""
from __future__ import annotations

import json
import logging
import subprocess
import warnings
from pathlib import Path

import matplotlib
import numpy as np

from .align import MAX_GAP
from .data import find_datasets, load_dataset, resolve_root
from .errors import AlohamoraDataError
from .files import claimed_folder, write_atomic, write_text
from .estimators import COURSE_ALPHA, COURSE_PARAMS, ESTIMATORS, METHODS
from .pipeline import euler_degrees, run_estimators, score
from .preparation import prepare

MARKER = ".alohamora-report"
#: Most samples per line of a report's Euler figure (longer recordings are drawn at every k-th sample).
MAX_PLOTTED = 20_000


def _not_scored(prep) -> str | None:
    """Why a training set cannot be scored (every sample inside a Vicon gap), or None."""
    if prep.in_gap.all():
        return (f"all {len(prep)} samples fall inside Vicon gaps longer than {MAX_GAP:g} s: no truth to score "
                "them against")
    return None


def markdown_table(results: dict, alpha: float, not_scored: dict | None = None, animations=()) -> str:
    """Markdown tables of mean tilt error, mean rotation error and Euler RMSE per set and method.

    ``not_scored`` ``{set: reason}`` lists the training sets left out; ``animations`` ``[(file, speed)]``.
    """
    not_scored = not_scored or {}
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
    if not_scored:
        lines += ["", "Not scored:", ""] + [f"- set {n}: {why}" for n, why in not_scored.items()]
    if animations:
        lines += ["", "Animations: " + ", ".join(f"{name} ({speed:g}x real time)" for name, speed in animations)]
    repaired = sorted({k for r in results.values() for k, v in r["repairs"].items() if v})
    if repaired:
        lines += ["", "Repairs made before scoring (counts; see the lessons for what each means):", "",
                  "| set | " + " | ".join(k.replace("_", " ") for k in repaired) + " |",
                  "|---:|" + "---:|" * len(repaired)]
        for n, r in results.items():
            lines.append(f"| {n} | " + " | ".join(str(r["repairs"].get(k, 0)) for k in repaired) + " |")
    return "\n".join(lines) + "\n"


def figures_page(figures) -> str:
    """``figures.md``: every figure of the report with its text alternative, every animation with its description.

    ``figures`` ``[(file name, text)]``: an image (``.png``) is shown with the text as its alt; an
    animation (``.mp4``, ``.gif``) is linked, its description beside it.
    """
    lines = ["# Figures", ""]
    for name, text in figures:
        lines += [f"![{text}]({name})" if name.endswith(".png") else f"[{name}]({name}): {text}", ""]
    return "\n".join(lines)


def make_report(out, root=None, alpha: float = COURSE_ALPHA, force: bool = False, progress: bool = True,
                animation: bool = True, numbers=None) -> dict:
    """Write ``setN-euler.png`` for every set, ``errors.md`` / ``errors.json`` for the training sets and
    ``figures.md`` (each figure with its text alternative).

    With ``animation``, also ``setN-rotplot.mp4`` (``.gif`` without ffmpeg): the four-panel
    rotplot animation of the whole set at twice real time, faster where a long recording
    would need more than :data:`~alohamora_lib.viz.animation.MAX_FRAMES` frames (the
    speed is in ``errors.md``). ``numbers`` limits the sets. A training set whose samples
    all lie in Vicon gaps is listed as not scored, with the reason. Every file is written
    beside and renamed into place; a second report into the same folder at once is refused.

    Returns the results: ``{set number: {'samples', 'repairs', 'errors': {method: summary}}}``.
    """
    matplotlib.use("Agg")
    from tqdm.auto import tqdm

    base = resolve_root(root).path
    out = Path(out)
    infos = find_datasets(base)
    if numbers:
        unknown = sorted(set(numbers) - {d.number for d in infos})
        if unknown:
            raise AlohamoraDataError(f"no set(s) {unknown} in {base}; available sets: {[d.number for d in infos]}")
        infos = [d for d in infos if d.number in numbers]
    results, not_scored, animations, figures = {}, {}, [], []
    params = COURSE_PARAMS.with_alpha(alpha)
    with claimed_folder(out, MARKER, "report", force):
        for info in tqdm(infos, desc="sets", unit="set", disable=not progress):
            prep = prepare(load_dataset(info.number, base))
            estimates = run_estimators(prep, params=params)
            figures.append(_euler_figure(out / f"set{info.number}-euler.png", info.number, prep, estimates, alpha))
            if animation:
                *shown, description = _animation(out / f"set{info.number}-rotplot.mp4", prep, estimates, progress,
                                                 f"complementary filter at alpha = {alpha:g} "
                                                 f"(tau = {params.tau:.3g} s)")
                animations.append(tuple(shown))
                figures.append((shown[0], description))
            if prep.truth is not None:
                why = _not_scored(prep)
                if why:
                    not_scored[info.number] = why
                    continue
                results[info.number] = {"samples": len(prep), "repairs": prep.repairs,
                                        "errors": score(prep, estimates)}
        summary = {"alpha": alpha, "settings": params.as_dict(), "data": str(base), "sets": results,
                   "not_scored": {str(n): why for n, why in not_scored.items()}}
        write_text(out / "errors.json", json.dumps(summary, indent=2))
        write_text(out / "errors.md", markdown_table(results, alpha, not_scored, animations))
        write_text(out / "figures.md", figures_page(figures))
    if animations and animations[0][0].endswith(".gif"):
        print("animations written as GIF: no ffmpeg found (pip install imageio-ffmpeg, or install ffmpeg, for MP4)")
    return results


def _euler_figure(path: Path, number: int, prep, estimates: dict, alpha: float) -> tuple[str, str]:
    """``setN-euler.png``: roll, pitch and yaw of every method (and Vicon), written atomically;
    ``(file name, text alternative)``."""
    import matplotlib.pyplot as plt

    from .viz.plotting import alt_text, plot_euler

    step = max(1, len(prep) // MAX_PLOTTED)  # a 90-dpi figure shows no more; memory stays flat in the length
    series = {"vicon": euler_degrees(prep.truth[::step])} if prep.truth is not None else {}
    series.update({m: euler_degrees(estimates[m][::step]) for m in METHODS})
    kind = "training set, against Vicon" if prep.truth is not None else "test set, no ground truth"
    fig = plot_euler(prep.t[::step], series, title=f"Set {number} ({kind}), alpha = {alpha:g}")
    write_atomic(path, lambda fh: fig.savefig(fh, format="png", dpi=90))
    plt.close(fig)
    return path.name, alt_text(fig)


def _animation(path: Path, prep, estimates: dict, progress: bool, title: str) -> tuple[str, float, str]:
    """The set's rotplot animation (MP4, or GIF without ffmpeg), 1280×720 px, its frames capped and
    ``title`` (the filter's settings) on each; ``(file name, speed, description of the motion)``."""
    from tqdm.auto import tqdm

    from .viz.animation import MAX_FRAMES, MAX_GIF_FRAMES, VIDEO_FRAME, animate, export, ffmpeg_path, playback_speed
    from .viz.plotting import LABELS

    shown = {LABELS[m]: estimates[m] for m in METHODS}
    if prep.truth is not None:
        shown["Vicon"] = prep.truth
    cap = MAX_FRAMES if ffmpeg_path() else MAX_GIF_FRAMES
    speed = playback_speed(float(prep.t[-1] - prep.t[0]), fps=10, speed=2, max_frames=cap)
    anim = animate(prep.t, shown, fps=10, speed=speed, dpi=100, frame=VIDEO_FRAME,
                   title=f"Set {prep.number}: {title}, {speed:g}× real time")
    frames = len(anim.frame_samples)
    with tqdm(total=frames, desc=f"{path.stem}", unit="frame", leave=False, disable=not progress) as bar, \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "no ffmpeg: GIF instead" is said once by make_report
        log = logging.getLogger("matplotlib.animation")
        level = log.level
        log.setLevel(logging.ERROR)  # ffmpeg's own lines on failure: said below in one
        try:
            written = export(anim, path, progress=lambda i, n: bar.update(1))
        except (OSError, subprocess.SubprocessError) as exc:  # ffmpeg stopped: a full disk, mostly
            raise AlohamoraDataError(f"{path}: the animation could not be written ({_why(exc)}); nothing "
                                     "half-written was left; --no-animation skips the animations") from None
        finally:
            log.setLevel(level)
    return written.name, round(speed, 2), anim.description


def _why(exc: Exception) -> str:
    """What stopped the animation writer, in a few words (ffmpeg's last line names a full disk)."""
    if isinstance(exc, OSError):
        return exc.strerror or str(exc)
    said = [line.strip() for line in (getattr(exc, "stderr", "") or "").splitlines() if line.strip()]
    full = next((line for line in said if "No space left" in line), None)
    if full:
        return "ffmpeg: no space left on the device"
    code = getattr(exc, "returncode", None)
    return f"ffmpeg stopped with exit code {code}" + (f": {said[-1][:120]}" if said else "")
