"""The lessons' figures, one function each, so that a lesson's cell reads as one idea.

A lesson computes what it teaches (a bias, an error, a fit) in its own cells and hands
the results to one of these, which only draws: ``fig = figures.dropout(...)``, then
``show_figure(fig, alt=...)``. Every function returns its figure and leaves the text
alternative to the lesson, which knows what the picture is meant to show. Times are
seconds on the lesson's clock, angles degrees and rates deg/s unless a docstring says
otherwise; ``(N, 3)`` arrays hold x, y, z (or roll, pitch, yaw) in their columns.
Estimators keep their palette (:func:`.plotting.style`), data sets theirs (:func:`.plotting.set_style`).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..constants import GRAVITY
from ..convert import DEFAULT_BIAS_SAMPLES, GYRO_ROWS
from ..diagnostics import DROPOUT_LEVEL, dropout_mask
from ..metrics import rotation_error, tilt_error
from .plotting import COLORS, LABELS, break_at_wraps, set_style, style

#: Colours of the x, y and z axes (and of roll, pitch and yaw) in the lessons' figures.
XYZ = ("tab:red", "tab:green", "tab:blue")


def _panels(rows=1, cols=1, size=(11, 3.8), **kw):
    """A figure with its axes, laid out by matplotlib's constrained layout."""
    return plt.subplots(rows, cols, figsize=size, layout="constrained", **kw)


def _finish(axes, legend=True, **legend_kw):
    """A light grid on each of ``axes``, and a small legend where ``legend``."""
    for ax in np.atleast_1d(axes).flat:
        ax.grid(alpha=0.3)
        if legend:
            ax.legend(fontsize=8, **legend_kw)


# -- 01: raw counts to physical units ----------------------------------------------------

def gravity_check(t, a_g, rest_g: dict, handout_g: float, number: int, rest: int):
    """Left: ``|a|`` (g) of one set against time ``t`` (N,) s, from ``a_g`` (N, 3) g, its first
    ``rest`` samples shaded; right: each set's ``|a|`` at rest (``rest_g``: set -> (M,) g) as
    mean and range. ``handout_g``: the handout formula's mean ``|a|`` at rest (g), in the title."""
    fig, (left, right) = _panels(1, 2, width_ratios=[2, 1])
    left.plot(t, np.linalg.norm(a_g, axis=1), lw=0.6, color=COLORS["accel"], label="|a| = |raw·s + b|")
    left.axhline(1, color="k", lw=1, label="1 g")
    left.axvspan(t[0], t[rest - 1], color="0.85", label=f"first {rest} samples (rest)")
    left.set(xlabel="time (s)", ylabel="|a| (g)",
             title=f"Set {number}: the fitted formula (the handout's gives {handout_g:,.0f} g)")
    _finish(left, loc="upper right")
    right.axhspan(0.98, 1.02, color="0.5", alpha=0.15, label="1 g ± 2 %")
    for x, g in enumerate(rest_g.values()):
        right.errorbar(x, g.mean(), yerr=[[g.mean() - g.min()], [g.max() - g.mean()]], fmt="o",
                       color=COLORS["accel"], capsize=3)
    right.set_xticks(range(len(rest_g)), [str(n) for n in rest_g])
    right.set(ylim=(0.96, 1.04), xlabel="set", ylabel="|a| at rest (g): mean, min-max",
              title="gravity check, every set")
    right.legend(loc="lower right", fontsize=8)
    right.grid(alpha=0.3, axis="y")
    return fig


def rest_bias(t, gyro_counts, bias, rest_end: int, rest: int, dps_per_count: float, number: int):
    """Left: the gyro ``(N, 3)`` counts until 3 s after sample ``rest_end``; right: the bias
    averaged over the first n samples minus ``bias`` (3,) counts (the average of the first
    ``rest``), against n, with deg/s (``dps_per_count``) on its right axis."""
    fig, axes = _panels(1, 2)
    view = t < t[rest_end] + 3
    n = np.arange(1, 2 * rest_end)
    for i, (name, c) in enumerate(zip(["wx", "wy", "wz"], XYZ)):
        axes[0].plot(t[view], gyro_counts[view, i], lw=0.7, color=c, label=name)
        axes[1].plot(n, np.cumsum(gyro_counts[: n[-1], i]) / n - bias[i], color=c, label=name)
    axes[0].axvspan(0, t[rest - 1], color="0.85", label=f"first {rest} samples")
    axes[0].axvline(t[rest_end], color="k", ls="--", lw=1, label="rest ends")
    axes[0].set(xlabel="time (s)", ylabel="gyro (counts)", title=f"Set {number}: the rest period")
    axes[1].axvline(rest, color="0.5", lw=1)
    axes[1].axvline(rest_end, color="k", ls="--", lw=1, label="rest ends")
    axes[1].set(xlabel="samples averaged, n", ylabel=f"bias(n) − bias({rest})  (counts)", ylim=(-2, 2),
                title="the bias estimate against n")
    sec = axes[1].secondary_yaxis("right", functions=(lambda c: c * dps_per_count, lambda d: d / dps_per_count))
    sec.set_ylabel("(deg/s)")
    _finish(axes, loc="upper left")
    return fig


def bias_in_motion(t, angles_rest, angles_motion, reads_dps, number: int):
    """The angle (deg) integrated while the board lies still, ``t`` (N,) s: ``angles_rest`` and
    ``angles_motion`` (N, 3) with the rest bias and with a bias taken in motion, which makes
    the still gyro read ``reads_dps`` (3,) deg/s."""
    fig, ax = _panels(size=(11, 3.2))
    for i, (name, c) in enumerate(zip(["wx", "wy", "wz"], XYZ)):
        ax.plot(t, angles_rest[:, i], color=c, lw=1.5, label=f"{name}, rest bias")
        ax.plot(t, angles_motion[:, i], color=c, lw=1, ls="--",
                label=f"{name}, bias taken in motion (reads {reads_dps[i]:+.1f} deg/s at rest)")
    ax.set(xlabel="time (s)", ylabel="integrated angle (deg)",
           title=f"Set {number}: integrating the rate while the board lies still")
    _finish(ax, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return fig


# -- 02: aligning Vicon --------------------------------------------------------------------

def start_stop(starts: dict, ends: dict, imu_dt_ms, vicon_dt_ms, number: int):
    """Per set, IMU start minus Vicon start and IMU end minus Vicon end (s; ``starts``, ``ends``:
    set -> s); and set ``number``'s sample intervals (ms), IMU and Vicon, as histograms."""
    fig, axes = _panels(1, 3, size=(12, 3.6))
    names = [str(k) for k in starts]
    axes[0].bar(names, list(starts.values()), color="tab:gray")
    axes[0].set(xlabel="set", ylabel="IMU start − Vicon start (s)", title="who starts first? (< 0: the IMU)")
    axes[1].bar(names, list(ends.values()), color="tab:gray")
    axes[1].set(xlabel="set", ylabel="IMU end − Vicon end (s)", title="who stops last? (> 0: the IMU)")
    bins = np.linspace(0, 40, 81)
    axes[2].hist(imu_dt_ms, bins, color=COLORS["gyro"], alpha=0.7, label="IMU")
    axes[2].hist(vicon_dt_ms, bins, color=COLORS["vicon"], alpha=0.5, label="Vicon")
    axes[2].set(yscale="log", xlabel="sample interval (ms)", ylabel="count", title=f"set {number}: sample intervals")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axhline(0, color="k", lw=0.8)
    return fig


def slerp_close_up(t_vicon_ms, vicon_deg, t_imu_ms, slerp_deg, rate_dps: float, number: int):
    """Euler angles (deg) of Vicon's frames (``vicon_deg`` (M, 3) at ``t_vicon_ms``) and of their
    SLERP at the IMU's times (``slerp_deg`` (K, 3) at ``t_imu_ms``), ms around a turn of ``rate_dps``."""
    fig, ax = _panels(size=(11, 3.5))
    for j, (name, col) in enumerate(zip(["roll", "pitch", "yaw"], XYZ)):
        ax.plot(t_vicon_ms, vicon_deg[:, j], "o", color=col, label=f"{name}, Vicon frames")
        ax.plot(t_imu_ms, slerp_deg[:, j], "x", color=col, ms=8, label=f"{name}, SLERP at IMU times")
    ax.set(xlabel="time (ms, around the fastest turn)", ylabel="angle (deg)",
           title=f"set {number}: SLERP fills in between Vicon frames (about {rate_dps:.0f} deg/s here)")
    _finish(ax, ncol=3)
    return fig


def interpolation_pitfalls(theta_deg, dets, marked: dict, s, yaw_euler, yaw_slerp):
    """Left: det of the linear midpoint of two rotations ``theta_deg`` (K,) apart (``dets`` (K,)),
    with ``marked``: label -> (angle deg, det); right: yaw (deg) against the fraction ``s`` (M,),
    interpolated as Euler angles (``yaw_euler``) and by SLERP (``yaw_slerp``)."""
    fig, (left, right) = _panels(1, 2, size=(12, 3.8))
    left.plot(theta_deg, dets, color="k", label="det of the linear midpoint")
    for (label, (angle, det)), m in zip(marked.items(), ["o", "s"]):
        left.plot(angle, det, m, ms=8, label=label)
    left.axhline(1, color="tab:green", lw=1, ls="--", label="a rotation: det = 1")
    left.set(xlabel="angle between the two rotations (deg)", ylabel="det M(½)", title="linear matrix interpolation")
    right.plot(s, yaw_euler, color="tab:red", label="Euler angles, linearly: through 0°")
    right.plot(*break_at_wraps(s, yaw_slerp), color=COLORS["complementary"], lw=2, label="SLERP: through ±180°")
    right.set(xlabel="interpolation fraction s", ylabel="yaw (deg)", yticks=[-180, -90, 0, 90, 180],
              title="from yaw +170° to −170° (a 20° turn)")
    _finish((left, right))
    return fig


def gaps_bridged(vicon, vicon_t, gaps: dict, slerp, number: int, around: float = 0.3):
    """Per Vicon gap ``i`` (between frames ``i`` and ``i + 1``; ``gaps``: i -> (times (K,) s,
    Rotation (K,)) of the gyro integrated across it), the angle (deg) from the last frame
    before the gap: Vicon's frames, ``slerp(times)`` (a Rotation), and the gyro's path."""
    fig, axes = _panels(1, len(gaps), size=(6 * len(gaps), 3.8), squeeze=False)
    for ax, (i, (tg, rg)) in zip(axes[0], gaps.items()):
        a, b = vicon_t[i], vicon_t[i + 1]
        near = np.flatnonzero((vicon_t > a - around) & (vicon_t < b + around))
        ts = np.linspace(a, b, 50)

        def angle(r, i=i):
            return np.degrees((vicon[i].inv() * r).magnitude())

        apart = np.degrees((slerp(tg).inv() * rg).magnitude()).max()
        ax.axvspan(0, b - a, color="tab:red", alpha=0.1, label=f"Vicon gap ({1e3 * (b - a):.0f} ms)")
        ax.plot(vicon_t[near] - a, angle(vicon[near]), ".", color=COLORS["vicon"], ms=3, label="Vicon frames")
        ax.plot(ts - a, angle(slerp(ts)), color="tab:red", lw=2, label="SLERP across the gap")
        ax.plot(tg - a, angle(rg), color=COLORS["gyro"], lw=1.5, label="gyro, integrated from the gap's start")
        ax.set(xlabel="time since the gap began (s)", ylabel="angle from the last frame before the gap (deg)",
               title=f"set {number}, gap at {a - vicon_t[0]:.2f} s: SLERP and gyro up to {apart:.1f}° apart")
        _finish(ax, loc="upper left")
    return fig


# -- 03 and 07: the gyro -----------------------------------------------------------------

def bias_drift(t, drift: dict, bounds: dict, tilt: dict, number: int):
    """Left: each bias error's angle from the reference estimate (``drift``: name -> (N,) deg)
    with its bound ``bounds[name]`` (deg/s, drawn as rate × t); right: the tilt error against
    the truth (``tilt``: name -> (N,) deg, the reference first), ``t`` (N,) s."""
    fig, (left, right) = _panels(1, 2, size=(12, 3.8))
    colors = [COLORS["gyro"], "tab:purple", "tab:brown"]
    for (name, err), c in zip(drift.items(), colors[1:]):
        left.plot(t, err, color=c, label=name)
        left.plot(t, bounds[name] * t, color=c, ls=":", label=f"bound |δb|·t ({bounds[name]:.2f} deg/s)")
    for (name, err), c in zip(tilt.items(), colors):
        right.plot(t, err, color=c, lw=1, label=name)
    left.set(xlabel="time (s)", ylabel="angle from the 200-sample estimate (deg)",
             title="what the bias error alone does", ylim=(0, None))
    right.set(xlabel="time (s)", ylabel="tilt error vs Vicon (deg)", title=f"set {number}: against the truth")
    _finish((left, right), loc="upper left")
    return fig


def rate_scale(gyro_dps, vicon_dps, slopes, title: str = "", lim: float | None = None):
    """Vicon's body rate against the gyro's, per axis (``gyro_dps``, ``vicon_dps``: (N, 3) deg/s),
    with the 1 : 1 line and the fitted ``slopes`` (3,); axes to ±``lim`` deg/s (default: the data's)."""
    fig, axes = _panels(1, 3, size=(12, 3.6))
    for i, ax in enumerate(axes):
        ax.plot(gyro_dps[:, i], vicon_dps[:, i], ".", ms=1.5, color=COLORS["gyro"], alpha=0.4)
        edge = lim or np.abs(gyro_dps[:, i]).max()
        ax.plot([-edge, edge], [-edge, edge], "k:", lw=1, label="1 : 1")
        ax.plot([-edge, edge], [-slopes[i] * edge, slopes[i] * edge], color="tab:red", lw=1.2,
                label=f"fit: Vicon = {slopes[i]:.3f} × gyro")
        ax.set(xlabel=f"gyro ω{'xyz'[i]} (deg/s)", ylabel=f"Vicon ω{'xyz'[i]} (deg/s)", title=f"axis {'xyz'[i]}")
        if lim:
            ax.set(xlim=(-lim, lim), ylim=(-lim, lim), aspect="equal")
    _finish(axes, loc="upper left")
    if title:
        fig.suptitle(title)
    return fig


def dropout(dataset, prep, run, vicon_rate, estimate=None, around: float = 2.5):
    """A gyro dropout ``run`` (a :class:`~alohamora_lib.diagnostics.Dropout` of ``dataset``)
    on the prepared set ``prep``, ``around`` s either side of it.

    Top: the raw gyro counts at the prepared samples, each channel's bias at rest dotted, the
    dropout level (:data:`~alohamora_lib.diagnostics.DROPOUT_LEVEL` ± 1 counts) shaded; middle:
    the gyro's body rate against ``vicon_rate`` (N, 3) rad/s; bottom, with an ``estimate``
    (a Rotation of N): its rotation and tilt error against ``prep.truth``. The dropout's
    samples are shaded grey in every panel.
    """
    inside = np.flatnonzero(dropout_mask(prep, [run]))
    t, (a, b) = prep.t, (prep.t[inside[0]], prep.t[inside[-1]])
    win = (t > a - around) & (t < b + around)
    counts = dataset.vals[list(GYRO_ROWS)][:, prep.imu_index].T.astype(float)
    fig, axes = _panels(3 if estimate is not None else 2, 1, size=(11, 8 if estimate is not None else 5.5),
                        sharex=True)
    for i, c in enumerate(XYZ):
        axes[0].plot(t[win], counts[win, i], color=c, lw=1, label=f"ω{'xyz'[i]} raw")
        axes[0].axhline(counts[:DEFAULT_BIAS_SAMPLES, i].mean(), color=c, ls=":", lw=1)
        axes[1].plot(t[win], np.degrees(prep.gyro[win, i]), color=c, lw=1, label=f"gyro ω{'xyz'[i]}")
        axes[1].plot(t[win], np.degrees(vicon_rate[win, i]), color=c, lw=2, alpha=0.35, label=f"Vicon ω{'xyz'[i]}")
    axes[0].axhspan(DROPOUT_LEVEL - 1, DROPOUT_LEVEL + 1, color="0.6", alpha=0.5, zorder=0,
                    label=f"{DROPOUT_LEVEL} ± 1 counts")
    axes[0].set(ylabel="raw gyro (counts)",
                title=f"Set {prep.number}: a gyro dropout of {run.samples} samples (dotted: each channel's bias at rest)")
    axes[1].set(ylabel="body rate (deg/s)")
    if estimate is not None:
        axes[2].plot(t[win], rotation_error(estimate, prep.truth)[win], color=COLORS["gyro"],
                     label="rotation error (heading included)")
        axes[2].plot(t[win], tilt_error(estimate, prep.truth)[win], color=COLORS["gyro"], ls="--", label="tilt error")
        axes[2].set(ylabel="gyro integration\nerror vs Vicon (deg)")
    for ax in axes:
        ax.axvspan(a, b, color="0.88", zorder=0, label="gyro dropout" if ax is axes[0] else None)
    axes[-1].set_xlabel("time (s)")
    _finish(axes, loc="center left", bbox_to_anchor=(1.01, 0.5))  # beside the panels, not over the curves
    return fig


# -- 04: accelerometer tilt ----------------------------------------------------------------

def yaw_held(t, truth_yaw, accel_yaw, number: int):
    """Yaw (deg) of the truth and of accelerometer tilt (which holds it), ``t`` (N,) s, the gap shaded."""
    fig, ax = _panels(size=(11, 3.2))
    ax.plot(t, truth_yaw, color=COLORS["vicon"], lw=2, alpha=0.7, label=LABELS["vicon"])
    ax.plot(t, accel_yaw, color=COLORS["accel"], label=LABELS["accel"] + " (yaw held)")
    ax.fill_between(t, truth_yaw, accel_yaw, color=COLORS["accel"], alpha=0.12, label="yaw error")
    ax.set(xlabel="time (s)", ylabel="yaw (deg)", title=f"Set {number}: gravity knows nothing about yaw")
    _finish(ax, loc="upper left")
    return fig


def tilt_vs_acceleration(dev_g, tilt_err, edges, binned: dict, number: int):
    """Left: tilt error (deg) against ``dev_g`` = | |a| − g | (g), every sample of set ``number``;
    right: the median tilt error per bin of ``edges`` (K + 1,) g, per set (``binned``: set -> (K,) deg)."""
    fig, (left, right) = _panels(1, 2, size=(12, 4))
    left.plot(dev_g, tilt_err, ".", ms=2, alpha=0.3, color=COLORS["accel"])
    left.set(xlabel="| |a| − g |  (g)", ylabel="tilt error (deg)", title=f"set {number}: every sample")
    for n, med in binned.items():
        right.plot(range(len(edges) - 1), med, **set_style(n, len(binned)), label=f"set {n}")
    right.set_xticks(range(len(edges) - 1), [f"{a:g}-{b:g}" for a, b in zip(edges[:-1], edges[1:])])
    right.set(xlabel="| |a| − g |  (g)", ylabel="median tilt error (deg)", title="all training sets, binned")
    right.legend(fontsize=8)
    _finish((left, right), legend=False)
    return fig


def roll_noise(pitch_deg, roll_std, sigma: float, samples: int):
    """The spread (deg) of roll from a noisy accelerometer (``sigma`` g, ``samples`` each) against
    pitch (deg), log scale, with σ / cos θ (the last pitch, near 90°, left out of the curve)."""
    fig, ax = _panels(size=(6.5, 3.5))
    ax.semilogy(pitch_deg, roll_std, "o-", color=COLORS["accel"], label=f"simulated ({samples} samples each)")
    ax.semilogy(pitch_deg[:-1], np.degrees(sigma / np.cos(np.radians(pitch_deg[:-1]))), "k:", label="σ / cos θ")
    ax.set(xlabel="pitch θ (deg)", ylabel="std of roll estimate (deg)",
           title=f"{sigma:g} g of noise, seen through atan2(a_y, a_z)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return fig


def gimbal_lock(t, truth_deg, accel_deg, tilt_err, yz_g, t_peak: float, number: int):
    """Roll, pitch, yaw (deg; ``truth_deg``, ``accel_deg`` (N, 3)) around the largest pitch at
    ``t_peak`` s, and the tilt error (deg) with √(a_y² + a_z²) / g (``yz_g`` (N,)) on its own axis."""
    fig, axes = _panels(4, 1, size=(11, 8.5), sharex=True)
    for i, name in enumerate(["roll", "pitch", "yaw"]):
        axes[i].plot(*break_at_wraps(t, truth_deg[:, i]), color=COLORS["vicon"], lw=2, alpha=0.7,
                     label=LABELS["vicon"])  # a wrap at ±180° is a gap
        axes[i].plot(*break_at_wraps(t, accel_deg[:, i]), color=COLORS["accel"], lw=1, label=LABELS["accel"])
        axes[i].set_ylabel(f"{name} (deg)" + ("\naccel: held" if i == 2 else ""))
    (tilt_line,) = axes[3].plot(t, tilt_err, color=COLORS["accel"], label="tilt error (left axis)")
    axes[3].set(ylabel="tilt error (deg)", xlabel="time (s)")
    side = axes[3].twinx()  # its own axis, its own unit
    (norm_line,) = side.plot(t, yz_g, color="0.4", ls="--", label="√(a_y² + a_z²) / g (right axis)")
    side.set(ylabel="√(a_y² + a_z²) / g", ylim=(0, 1.15))
    for ax in axes:
        ax.axvline(t_peak, color="tab:red", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    # the legends beside the panels, off the curves: one for the angles, one for the errors
    axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.07, 1.0))
    axes[3].legend(handles=[tilt_line, norm_line], fontsize=8, loc="upper left", bbox_to_anchor=(1.07, 1.0))
    peak = truth_deg[np.argmin(np.abs(t - t_peak)), 1]
    axes[0].set_title(f"Set {number}, ±3 s around its largest pitch ({peak:.1f}°, dotted red line)")
    return fig


def smoothing_tradeoff(t, truth_pitch, raw_pitch, smooth_pitch, windows, errors: dict, number: int):
    """Left: pitch (deg) of the truth, of raw accelerometer tilt and of its trailing 30-sample
    average, ``t`` (N,) s; right: mean tilt error (deg) against the window (samples), per kind
    of average (``errors``: "trailing" / "centred" -> one per window)."""
    fig, (left, right) = _panels(1, 2, size=(12, 3.8), width_ratios=[2, 1])
    left.plot(t, truth_pitch, color=COLORS["vicon"], lw=2, alpha=0.7, label=LABELS["vicon"])
    left.plot(t, raw_pitch, color=COLORS["accel"], lw=0.8, label="accel tilt, raw")
    left.plot(t, smooth_pitch, color="tab:brown", lw=1.5, label="accel tilt, trailing 30-sample average")
    left.set(xlabel="time (s)", ylabel="pitch (deg)", title=f"Set {number}: smoother, but late")
    right.plot(windows, errors["trailing"], "o-", color="tab:brown", label="trailing (real time)")
    right.plot(windows, errors["centred"], "s--", color="tab:olive", label="centred (needs the future)")
    right.set(xlabel="moving-average window (samples at ~100 Hz)", ylabel="mean tilt error (deg)",
              title="the trade-off")
    _finish((left, right), loc="best")
    return fig
