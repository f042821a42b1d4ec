"""Command line: ``python -m alohamora_lib {estimate,report,site,synthesize,assignments}``."""
from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .errors import AlohamoraDataError, DataRootWarning, clipped, escaped, printable
from .estimators import BIAS_MODES, COURSE_ALPHA, COURSE_TAU, DEFAULT_TAU
from .repair import REPAIRED_ALPHA

def _estimate(args) -> None:
    from .data import load_dataset, resolve_root
    from .files import validate_output_file, validate_output_place, write_atomic
    from .pipeline import params_for, run_estimators
    from .preparation import prepare

    out = Path(args.out)
    validate_output_file(out, args.force, ".npz")
    if args.recording is not None:
        recording = Path(args.recording).expanduser()
        validate_output_place(out, inputs=[recording], roots=[recording] if recording.is_dir() else [])
        prep, truth_key = _recording(args), "truth"
    else:
        validate_output_place(out, roots=[resolve_root(args.data, report=False).path])
        prep = prepare(load_dataset(args.set, args.data), repair=args.repair)
        truth_key = "vicon"
    params = _chosen_params(args, params_for(prep))
    whose = "the course rig's" if prep.number is not None else "the defaults for any IMU"
    say(f"settings ({whose}; --params NAME=VALUE,... to change): {params.describe()}")
    estimates = run_estimators(prep, "all", params=params)
    arrays = {"t": prep.timestamps, **{k: v.as_quat() for k, v in estimates.items()},
              "settings": np.array(json.dumps(params.as_dict()))}
    if prep.truth is not None:
        arrays[truth_key] = prep.truth.as_quat()
    write_atomic(out, lambda fh: np.savez(fh, **arrays), exclusive=not args.force)
    say(f"wrote {out}: {len(prep)} samples, keys {sorted(arrays)}")


def _chosen_params(args, base):
    """``base`` with what the flags change: ``--repair``'s alpha, then ``--alpha``/``--tau``/``--bias``, then
    ``--params``."""
    from .estimators import EstimatorParams

    params = base.with_alpha(REPAIRED_ALPHA) if args.repair else base
    if args.alpha is not None:
        params = params.with_alpha(args.alpha)
    if args.tau is not None:
        params = params.replace(tau=args.tau)
    if args.bias is not None:
        params = params.replace(bias=args.bias)
    return EstimatorParams.parse(args.params or "", params)


def _recording(args):
    """``estimate --recording``: any recording (CSV, NPZ, a phone app's export); the default tau unless --alpha."""
    from .recording import load_recording

    if args.repair or args.data is not None:
        raise AlohamoraDataError(f"{args.recording}: --repair and --data are for the course sets (--set), "
                                 "not for --recording")
    return load_recording(args.recording, time_unit=args.time_unit, gyro_unit=args.gyro_unit,
                          accel_unit=args.accel_unit, accel_sign=args.accel_sign, experiment=args.experiment)


def _report(args) -> None:
    from .data import resolve_root
    from .files import validate_output_folder, validate_output_place
    from .report import make_report

    validate_output_folder(Path(args.out))
    validate_output_place(Path(args.out), roots=[resolve_root(args.data, report=False).path])

    results = make_report(args.out, args.data, args.alpha, force=args.force, animation=not args.no_animation,
                          numbers=args.sets, progress=sys.stderr.isatty())  # no bars in a log file
    say(f"wrote {args.out}: {len(results)} scored set(s); see errors.md")


def _site(args) -> None:
    from .data import resolve_root
    from .files import validate_output_folder, validate_output_place
    from .site import build_site

    validate_output_folder(Path(args.out))
    validate_output_place(Path(args.out), roots=[resolve_root(args.data, report=False).path])
    out = build_site(args.out, args.data, jobs=args.jobs)
    say(f"wrote {out}: the lessons as a static site; open {out / 'index.html'} or publish the folder")


def _synthesize(args) -> None:
    from .files import validate_output_place
    from .synthetic import write_default_data

    validate_output_place(Path(args.out), regenerate=True)
    written = write_default_data(args.out, seed=args.seed, force=args.force)
    say(f"wrote {len(written)} files to {args.out}")


def say(text: str, stream=None) -> None:
    """Print one line, whatever bytes the paths in it hold."""
    stream = stream or sys.stdout
    print(printable(text, stream), file=stream)


def _alpha(text: str) -> float:
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"alpha must lie in [0, 1], got {value}")
    return value


def jobs(text: str) -> int:
    """``--jobs``: a whole number of at least 1 (argparse's type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, got {clipped(text)!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, got {value}")
    return value


def _tau(text: str) -> float:
    value = float(text)
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"tau is a time constant in seconds and must be > 0, got {value}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors in one line, like every other error of the command line."""

    def error(self, message):
        self.exit(2, printable(f"error: {escaped(message)} (see '{self.prog} --help')", sys.stderr) + "\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m alohamora_lib", description="IMU attitude estimation against Vicon.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    data_help = "data folder in the course layout (default: $ALOHAMORA_DATA, data/course/, then the default data)"

    est = sub.add_parser("estimate",
                         help="estimate a set's or a recording's attitude and write it as quaternions (.npz)")
    est.add_argument("--data", help=data_help)
    which = est.add_mutually_exclusive_group(required=True)
    which.add_argument("--set", type=int, help="set number (imuRawN.mat)")
    which.add_argument("--recording", metavar="FILE",
                       help="any recording instead: .csv with a header, .npz, or a phyphox or Sensor Logger export")
    for what, choices in (("time", ["s", "ms", "us", "ns"]), ("gyro", ["rad/s", "deg/s"]), ("accel", ["m/s2", "g"])):
        est.add_argument(f"--{what}-unit", choices=choices, help=f"--recording: {what} unit, if the file does not say")
    est.add_argument("--out", required=True,
                     help="output .npz: t and one (M, 4) [x y z w] array per estimator[, vicon or truth]")
    est.add_argument("--accel-sign", type=int, choices=[1, -1], default=None,
                     help="--recording: -1 for an accelerometer that reads -1 g on z face up (iOS CoreMotion), "
                          "1 to use one that reads -g on z at the start as it is (a device face down)")
    est.add_argument("--experiment", metavar="FOLDER", default=None,
                     help="--recording: the experiment's folder inside an archive that holds several")
    weight = est.add_mutually_exclusive_group()
    weight.add_argument("--alpha", type=_alpha, default=None,
                        help=f"gyro weight at 100 Hz (default {COURSE_ALPHA}; {REPAIRED_ALPHA} with --repair)")
    weight.add_argument("--tau", type=_tau, default=None,
                        help=f"time constant, s, the same filter at any rate (default: {DEFAULT_TAU} s for a "
                             f"--recording, the rig's {COURSE_TAU} s for a --set)")
    est.add_argument("--bias", choices=list(BIAS_MODES), default=None,
                     help="the gyro bias: learnt while running (the default for a --recording), learnt at rest "
                          "only, or none (the default for a --set: its bias is taken at the start)")
    est.add_argument("--params", metavar="NAME=VALUE,...", default=None,
                     help="any estimator's parameters to change, e.g. 'tau_acc=2,bias_memory=5,gate=None' "
                          "(every name, value and unit is printed when it runs, and stored in the .npz)")
    est.add_argument("--repair", action="store_true",
                     help="repair the inputs first: gyro dropouts, gyro scale, clock offset, Vicon glitches")
    est.add_argument("--force", action="store_true", help="overwrite an existing output file")
    est.set_defaults(run=_estimate)

    rep = sub.add_parser("report", help="every method on every set: Euler figures and error tables")
    rep.add_argument("--data", help=data_help)
    rep.add_argument("--out", required=True, help="output folder")
    rep.add_argument("--alpha", type=_alpha, default=COURSE_ALPHA, help=f"gyro weight (default {COURSE_ALPHA})")
    rep.add_argument("--force", action="store_true", help="write into a non-empty folder not made by report")
    rep.add_argument("--sets", type=int, nargs="+", metavar="N", help="only these sets (default: all found)")
    rep.add_argument("--no-animation", action="store_true", help="skip the rotplot animations (the slow part)")
    rep.set_defaults(run=_report)

    site = sub.add_parser("site", help="the lessons, executed, as a static HTML site (no server, no network)")
    site.add_argument("--out", required=True, help="output folder (new, or made by an earlier 'site')")
    site.add_argument("--data", help="data folder the lessons run on (default: the generated default data)")
    site.add_argument("--jobs", type=jobs, default=1, help="lessons run at a time (default 1)")
    site.set_defaults(run=_site)

    syn = sub.add_parser("synthesize", help="regenerate the default data in the course's file format")
    syn.add_argument("--out", required=True, help="output folder (the repository's default data: data/)")
    syn.add_argument("--seed", type=int, default=None, help="base seed (default: the one the shipped data uses)")
    syn.add_argument("--force", action="store_true", help="write into a non-empty folder not made by synthesize")
    syn.set_defaults(run=_synthesize)

    from .assignments.cli import register as register_assignments  # nbgrader itself is imported only when run
    register_assignments(sub, jobs)
    return parser


#: The library's keyword arguments that its messages name, as this command line's flags.
_FLAGS = {"time_unit=": "--time-unit ", "gyro_unit=": "--gyro-unit ", "accel_unit=": "--accel-unit ",
          "accel_sign=": "--accel-sign ", "experiment=": "--experiment "}


def _as_flags(text: str) -> str:
    """A library message for the command line: ``pass time_unit=ms`` becomes ``pass --time-unit ms``."""
    for keyword, flag in _FLAGS.items():
        text = text.replace(keyword, flag)
    return text


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if getattr(args, "seed", 0) is None:
        from .synthetic import DEFAULT_SEED
        args.seed = DEFAULT_SEED
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.simplefilter("error", DataRootWarning)  # a script must not run on the default data by mistake
        shown = set()  # one line per warning, however many estimators raise it

        def show(msg, *args, **kwargs):
            line = printable(_as_flags(f"warning: {escaped(msg)}"), sys.stderr)
            if line not in shown:
                shown.add(line)
                tqdm.write(line, file=sys.stderr)

        warnings.showwarning = show
        try:
            args.run(args)
        except AlohamoraDataError as exc:
            say(_as_flags(f"error: {escaped(exc)}"), sys.stderr)
            return 2
        except DataRootWarning as exc:  # the lessons fall back to the default data; the command line refuses
            problem = str(exc).split("; using the generated default data instead")[0]
            say(f"error: {escaped(problem)}; fix it, or unset it to use the default data", sys.stderr)
            return 2
        except OSError as exc:  # what could not be checked beforehand: a disk full, a file vanished
            where = f"{exc.filename}: " if exc.filename else ""
            say(f"error: {escaped(where)}{exc.strerror or exc}", sys.stderr)
            return 2
        except RuntimeError as exc:
            if "symlink loop" not in str(exc).lower():
                raise
            say(f"error: {escaped(exc)}: a symbolic link that loops back on itself", sys.stderr)
            return 2
    return 0
