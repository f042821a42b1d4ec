"""Regenerate the generated parts of INSTRUCTOR.md: the exercises and points, the lesson sizes, the answer key.

    python tools/instructor.py                              # exercises, sizes, answers on the default data
    python tools/instructor.py --data PATH/TO/course-data   # ... and the answers on the course data
    python tools/instructor.py --check [--data PATH]        # exit 1 if INSTRUCTOR.md is not current
    python tools/instructor.py --time [--data PATH]         # run each graded lesson once, print seconds

Everything comes from the source notebooks' nbgrader metadata and from the exercises' reference
solutions (``alohamora_lib.checks.REFERENCES``, the library's own functions), so the tables stay
true when the lessons or the library change. The tables go between ``<!-- NAME:start -->`` and
``<!-- NAME:end -->`` markers.
"""
import argparse
import io
import os
import re
import sys
import time
import tokenize
import warnings
from pathlib import Path

import nbformat
import numpy as np
from markers import splice

REPO = Path(__file__).resolve().parent.parent
GUIDE = REPO / "INSTRUCTOR.md"
LESSONS = ("01-raw-to-physical", "02-aligning-vicon", "03-gyro-integration", "04-accelerometer-tilt",
           "05-complementary-filter", "09-choosing-tau")
#: Rates behind the time estimates (stated in the guide): words of lesson text per minute, lines of code per minute.
WORDS_PER_MINUTE = 100
CODE_LINES_PER_MINUTE = 6
#: Minutes of work per graded point, and per answer graded by hand.
MINUTES_PER_POINT = 8
MINUTES_PER_ANSWER = 15


def notebook(lesson):
    return nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4)


def exercises_table() -> str:
    """Every graded cell of the source notebooks: what it assesses, points, how it is graded."""
    rows = ["| lesson | exercise (grade id) | assesses | points | graded |", "|---|---|---|---:|---|"]
    for lesson in LESSONS:
        cells = notebook(lesson).cells
        for i, c in enumerate(cells):
            meta = c.metadata.get("nbgrader", {})
            if not meta.get("grade"):
                continue
            statement = next((cells[j].source for j in range(i - 1, -1, -1) if cells[j].cell_type == "markdown"), "")
            title = next((m for pattern in (r"— \*\*(.+?)\*\*", r"\*\*Exercise \d+ — (.+?)\*\*",
                                            r"\*\*\d+\. (.+?)\*\*") if (m := re.search(pattern, statement))), None)
            what = title.group(1).rstrip(".") if title else ""
            how = "by hand (formgrader)" if meta.get("solution") else "autograded, hidden tests"
            rows.append(f"| {lesson[:2]} | `{meta['grade_id']}` | {what} | {meta['points']:g} | {how} |")
    return "\n".join(rows) + "\n"


def statements(source: str) -> int:
    """Logical lines of code (a statement wrapped over several lines counts once; comments, magics do not)."""
    text = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
    try:
        return sum(tok.type == tokenize.NEWLINE for tok in tokenize.generate_tokens(io.StringIO(text).readline))
    except (tokenize.TokenError, SyntaxError, IndentationError):
        return len([x for x in text.splitlines() if x.strip() and not x.strip().startswith("#")])


def sizes_table() -> str:
    """Per lesson: text and code size, points, and the reading and working time they imply."""
    rows = ["| lesson | words of text | statements of code | graded points (auto + by hand) | reading (min) | "
            "working (min) |", "|---|---:|---:|---|---:|---:|"]
    for lesson in LESSONS:
        cells = notebook(lesson).cells
        words = sum(len(re.findall(r"[A-Za-z]+", c.source)) for c in cells if c.cell_type == "markdown")
        code = sum(statements(c.source) for c in cells if c.cell_type == "code" and "nbgrader" not in c.metadata)
        meta = [c.metadata["nbgrader"] for c in cells if c.metadata.get("nbgrader", {}).get("grade")]
        auto = sum(m["points"] for m in meta if not m["solution"])
        manual = [m["points"] for m in meta if m["solution"]]
        reading = words / WORDS_PER_MINUTE + code / CODE_LINES_PER_MINUTE
        working = auto * MINUTES_PER_POINT + len(manual) * MINUTES_PER_ANSWER
        rows.append(f"| {lesson} | {words} | {code} | {auto:g} + {sum(manual):g} | {reading:.0f} | {working:.0f} |")
    return "\n".join(rows) + "\n"


def answers_table(root) -> str:
    """The numbers a correct solution of each graded exercise gives on every set of ``root``."""
    from alohamora_lib import COURSE_PARAMS, complementary, find_datasets, load_dataset, metrics, prepare
    from alohamora_lib.checks import REFERENCES as R
    from alohamora_lib.rotations import from_euler_zyx

    rows = ["| set | \\|a\\| at rest (g) | gyro bias [wx wy wz] (counts) | IMU samples kept / of | in Vicon gaps | "
            "tilt error, your `integrate` (deg, mean / end) | tilt error, your `roll_pitch` (deg) | "
            "tilt error, your `complementary_step` loop (deg) |", "|---:|---:|---|---:|---:|---:|---:|---:|"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for info in find_datasets(root):
            d = load_dataset(info.number, root)
            accel = R["accel_to_mps2"](d.vals, d.params)
            rest_g = np.linalg.norm(accel[:200], axis=1).mean() / 9.81
            bias = d.vals[[4, 5, 3]].T[:200].mean(axis=0)
            cols = [str(d.number), f"{rest_g:.3f}", " ".join(f"{b:.1f}" for b in bias)]
            if d.rots is None:
                rows.append("| " + " | ".join(cols + ["test set: no Vicon"] + [""] * 4) + " |")
                continue
            p = prepare(d)
            kept = int(R["overlap_mask"](d.imu_ts, d.vicon_ts).sum())
            gyro = R["integrate"](p.t, p.gyro, p.truth[0])
            tilt_g = metrics.tilt_error(gyro, p.truth, p.in_gap)
            roll, pitch = R["roll_pitch"](p.accel).T
            acc = metrics.tilt_error(from_euler_zyx(roll, pitch, 0.0), p.truth, p.in_gap).mean()
            comp = complementary(p.t, p.gyro, p.accel, params=COURSE_PARAMS.replace(gate=None), initial=p.truth[0])
            comp_err = metrics.tilt_error(comp, p.truth, p.in_gap).mean()
            cols += [f"{kept} / {d.imu_ts.size}", str(int(p.in_gap.sum())), f"{tilt_g.mean():.2f} / {tilt_g[-1]:.2f}",
                     f"{acc:.2f}", f"{comp_err:.2f}"]
            rows.append("| " + " | ".join(cols) + " |")
    tau = R["tau_from_alpha"](0.96, 0.01)
    rows.append("")
    rows.append(f"`alpha_from_tau` / `tau_from_alpha`: alpha = 0.96 at dt = 0.01 s is tau = {tau:.3f} s "
                f"(exp(-dt / tau) = alpha); tau = 1 s is alpha = {R['alpha_from_tau'](1.0, 0.01):.4f}; the same tau "
                f"at 200 Hz is alpha = {R['alpha_from_tau'](tau, 0.005):.4f}.")
    return "\n".join(rows) + "\n"


def render(data) -> str:
    text = GUIDE.read_text()
    text = splice(text, "exercises", exercises_table(), "INSTRUCTOR.md")
    text = splice(text, "sizes", sizes_table(), "INSTRUCTOR.md")
    text = splice(text, "answers-default", answers_table(REPO / "data"), "INSTRUCTOR.md")
    if data is not None:
        text = splice(text, "answers-course", answers_table(data), "INSTRUCTOR.md")
    return text


def measure(data) -> None:
    """Run each graded lesson once in a fresh kernel (nbclient), as a student's Run All would; print seconds."""
    from nbclient import NotebookClient

    if data is not None:
        os.environ["ALOHAMORA_DATA"] = str(data)
    os.environ.setdefault("MPLBACKEND", "Agg")
    for lesson in LESSONS:
        nb = notebook(lesson)
        start = time.perf_counter()
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(REPO / "notebooks")}}).execute()
        print(f"{lesson}: {time.perf_counter() - start:.1f} s")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="the course data folder (its answer table is regenerated only with it)")
    parser.add_argument("--check", action="store_true", help="do not write: exit 1 if INSTRUCTOR.md is not current")
    parser.add_argument("--time", action="store_true", help="run each graded lesson once and print its seconds")
    args = parser.parse_args()
    if args.time:
        measure(args.data)
        return 0
    text = render(args.data)
    if args.check:
        if text != GUIDE.read_text():
            print("INSTRUCTOR.md is not current: run python tools/instructor.py" +
                  (f" --data {args.data}" if args.data else ""))
            return 1
        print("INSTRUCTOR.md is current")
        return 0
    GUIDE.write_text(text)
    print("INSTRUCTOR.md updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
