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
    ax.plot(t, truth_yaw, color=COLORS["vicon"], lw=2, zorder=1.9, label=LABELS["vicon"])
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
    fig, axes = _panels(4, 1, size=(11, 7), sharex=True)
    for i, name in enumerate(["roll", "pitch", "yaw"]):
        axes[i].plot(*break_at_wraps(t, truth_deg[:, i]), color=COLORS["vicon"], lw=2, zorder=1.9,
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
    left.plot(t, truth_pitch, color=COLORS["vicon"], lw=2, zorder=1.9, label=LABELS["vicon"])
    left.plot(t, raw_pitch, color=COLORS["accel"], lw=0.8, label="accel tilt, raw")
    left.plot(t, smooth_pitch, color="tab:brown", lw=1.5, label="accel tilt, trailing 30-sample average")
    left.set(xlabel="time (s)", ylabel="pitch (deg)", title=f"Set {number}: smoother, but late")
    right.plot(windows, errors["trailing"], "o-", color="tab:brown", label="trailing (real time)")
    right.plot(windows, errors["centred"], "s--", color="tab:olive", label="centred (needs the future)")
    right.set(xlabel="moving-average window (samples at ~100 Hz)", ylabel="mean tilt error (deg)",
              title="the trade-off")
    _finish((left, right), loc="best")
    return fig


# -- 05: the complementary filter ------------------------------------------------------------

def toy_fusion(t, truth, accel, gyro_only, fused, alpha: float, title: str, shaken=(12, 16)):
    """The toy angle (deg) against ``t`` (N,) s: the truth, the accelerometer's angle, the gyro
    integrated and the ``fused`` estimate at ``alpha``, the ``shaken`` stretch (s) shaded.
    9 in wide: 900 px even once a lesson has switched to ``%matplotlib widget``."""
    fig, ax = _panels(size=(9, 3.6))
    ax.plot(t, accel, color=COLORS["accel"], lw=0.6, label="accelerometer angle")
    ax.plot(t, gyro_only, color=COLORS["gyro"], lw=1.2, label="gyro, integrated (α = 1)")
    ax.plot(t, truth, color=COLORS["vicon"], lw=2, label="truth")
    ax.plot(t, fused, color=COLORS["complementary"], lw=1.5, label=f"fused, α = {alpha:g}")
    ax.axvspan(*shaken, color="0.9", zorder=0, label="shaken")
    ax.set(xlabel="time (s)", ylabel="angle (deg)", ylim=(-45, 45), title=title)
    _finish(ax, ncol=5, loc="lower left")
    return fig


def path_gains(f, low, high, f_c: float, tau: float, alpha: float):
    """Gains of the filter's two paths against frequency ``f`` (K,) Hz, log-log: ``low`` and
    ``high`` (K,) complex responses, their sum, and the crossing ``f_c`` Hz = 1/(2πτ)."""
    fig, ax = _panels(size=(8, 3.2))
    ax.loglog(f, np.abs(low), color=COLORS["accel"], label="accelerometer path: low-pass")
    ax.loglog(f, np.abs(high), color=COLORS["gyro"], label="gyro path: high-pass")
    ax.loglog(f, np.abs(low + high), color="k", lw=1, ls=":", label="|low + high|: the complex sum")
    ax.axvline(f_c, color="0.5", ls="--", lw=1, label=f"1/(2πτ), τ = {tau:.3f} s")
    ax.set(xlabel="frequency (Hz)", ylabel="gain", ylim=(1e-2, 2), title=f"alpha = {alpha}")
    ax.legend(fontsize=8, loc="lower center")
    ax.grid(alpha=0.3, which="both")
    return fig


def tau_sweep(taus, curves: dict, mean_curve, marked_tau: float, marked_label: str):
    """Mean tilt error (deg) against the time constant ``taus`` (K,) s, log scale: one line per
    set (``curves``: set -> (K,) deg), their mean, and ``marked_tau`` s drawn as ``marked_label``."""
    fig, ax = _panels(size=(10, 4))
    for n, c in curves.items():  # sets: not the methods' colours
        ax.plot(taus, c, lw=1, **set_style(n, len(curves)), label=f"set {n}")
    ax.plot(taus, mean_curve, color="k", lw=2.5, label="mean over sets")
    ax.axvline(marked_tau, color=COLORS["complementary"], lw=2, label=marked_label)
    ax.set_xscale("log")
    ax.set(xlabel="time constant tau (s)", ylabel="mean tilt error (deg)",
           title="complementary filter: error against its time constant (alpha = exp(-dt / tau))")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.grid(alpha=0.3, which="both")
    return fig


# -- 06: results on every set ----------------------------------------------------------------

def tilt_bars(tilt, sets, methods, title: str):
    """Grouped bars of the mean tilt error (deg, log scale; ``tilt`` (S, M)) of each method
    (``methods``, M registry names) on each of ``sets`` (S), each value written on its bar."""
    fig, ax = _panels(size=(9, 3.6))
    width = 0.8 / len(methods)
    for j, m in enumerate(methods):
        x = np.arange(len(sets)) + (j - (len(methods) - 1) / 2) * width
        bars = ax.bar(x, tilt[:, j], width, color=COLORS[m], label=LABELS[m])
        ax.bar_label(bars, fmt="%.1f", fontsize=7, padding=1)  # the number on each bar
    ax.set_xticks(range(len(sets)), [f"set {n}" for n in sets])
    ax.set_yscale("log")
    ax.set_ylim(top=tilt.max() * 1.5)  # room for the numbers on the bars
    ticks = [t for t in (0.5, 1, 2, 3, 5, 10, 20, 50) if tilt.min() / 1.5 < t < tilt.max() * 1.5]
    ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set(ylabel="mean tilt error (deg, log scale)", title=title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y", which="both")
    return fig


def gaps_on_test_sets(t: dict, gaps: dict):
    """Per test set (``t``: set -> (N,) s), how far the complementary filter's tilt is (deg) from
    each other method's (``gaps``: set -> {method: (N,) deg}), one panel per set."""
    fig, axes = _panels(len(t), 1, size=(11, 2.2 * len(t)), squeeze=False)
    for ax, n in zip(axes[:, 0], t):
        for m, gap in gaps[n].items():
            ax.plot(t[n], gap, color=COLORS[m], lw=0.8, label=f"complementary vs {LABELS[m]}")
        ax.set(ylabel="tilt difference (deg)", title=f"test set {n}")
        _finish(ax, loc="upper left")
    axes[-1, 0].set_xlabel("time (s)")
    return fig


# -- 07: beyond the handout ------------------------------------------------------------------

def gimbal_errors(t, err, combo, tilt, rotation, t_lock: float, means: dict, number: int, half: float = 2.0):
    """Near gimbal lock at ``t_lock`` s (``t`` (N,) s, ±``half`` s): left, |roll| and |yaw| error
    (``err`` (N, 3) deg), the rotation and tilt errors (N,) deg and |``combo``| (N,) deg, the
    error of ψ − sign(θ)φ; right, bars of ``means`` (deg): "roll", "pitch", "yaw" (Euler RMSE),
    "tilt" and "rotation" (mean errors)."""
    fig, (ax, bx) = _panels(1, 2, size=(12, 4), width_ratios=[2.2, 1])
    ax.plot(t, np.abs(err[:, 0]), color="tab:red", lw=1, label="|roll error|")
    ax.plot(t, np.abs(err[:, 2]), color="tab:purple", lw=1, label="|yaw error|")
    ax.plot(t, rotation, color="black", lw=2.5, label="rotation error")
    ax.plot(t, np.abs(combo), color="tab:brown", ls=(0, (4, 2)), lw=2, zorder=5,
            label=r"|error of $\psi - $sign$(\theta)\,\phi$|")
    ax.plot(t, tilt, color="tab:cyan", lw=2, label="tilt error")
    ax.axvline(t_lock, color="0.4", ls=":", lw=1)
    ax.set(xlabel="time (s)", ylabel="error (deg)", ylim=(0, 185), title=f"Complementary filter, set {number}")
    _finish(ax, loc="center right", framealpha=0.95)
    names = ["roll\nRMSE", "pitch\nRMSE", "yaw\nRMSE", "mean\ntilt", "mean\nrotation"]
    values = [means[k] for k in ("roll", "pitch", "yaw", "tilt", "rotation")]
    bars = bx.bar(names, values, color=["tab:red", "tab:gray", "tab:purple", "tab:cyan", "black"])
    bx.bar_label(bars, fmt="%.1f°", fontsize=8)
    bx.set(ylabel="deg", title=f"Over t = {t_lock - half:.1f}-{t_lock + half:.1f} s")
    bx.grid(alpha=0.3, axis="y")
    return fig


def body_rates(t, vicon_dps, gyro_dps, title: str):
    """Body rates about x, y and z (deg/s; ``vicon_dps``, ``gyro_dps`` (N, 3)) against ``t`` (N,) s."""
    fig, axes = _panels(3, 1, size=(11, 6), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(t, vicon_dps[:, i], color=COLORS["vicon"], lw=2, zorder=1.9, label="Vicon-derived")
        ax.plot(t, gyro_dps[:, i], color=COLORS["gyro"], lw=1, label="gyro (handout scale)")
        ax.set_ylabel(f"$\\omega_{name}$ (deg/s)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    return fig


def grouped_bars(groups, values: dict, colors: dict, ylabel: str, title: str = "", ax=None, labels=True,
                 legend=True):
    """Bars of ``values`` (name -> one value per group, drawn in ``colors[name]``) side by side
    for each of ``groups`` (their tick labels); each value written on its bar where ``labels``.
    Returns the axes (drawn on ``ax``, or on a figure of its own)."""
    if ax is None:
        _, ax = _panels(size=(9, 4))
    x = np.arange(len(groups))
    width = 0.8 / len(values)
    for j, (name, vals) in enumerate(values.items()):
        bars = ax.bar(x + (j - (len(values) - 1) / 2) * width, vals, width, color=colors[name], label=name)
        if labels:
            ax.bar_label(bars, fmt="%.1f", fontsize=7)
    ax.set(xticks=x, xticklabels=groups, ylabel=ylabel, title=title)
    ax.grid(alpha=0.3, axis="y")
    if legend:
        ax.legend(fontsize=8)
    return ax


def repair_worth(groups, tilt: dict, rotation: dict, colors: dict):
    """The complementary filter's mean tilt error (top) and mean rotation error (bottom, log
    scale), deg, per repair (``tilt``, ``rotation``: repair -> one value per group) and group
    (the sets, then their mean, shaded)."""
    fig, axes = _panels(2, 1, size=(12, 7), sharex=True)
    for ax, values, what in zip(axes, (tilt, rotation), ("mean tilt error (deg)", "mean rotation error (deg)")):
        grouped_bars(groups, values, colors, what, ax=ax, labels=False, legend=False)
        ax.axvspan(len(groups) - 1.5, len(groups) - 0.5, color="0.93", zorder=0)
    axes[0].set_title("Complementary filter: what each repair is worth")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("mean rotation error (deg, log scale)")
    ticks = [0.5, 1, 2, 5, 10, 20, 30, 50, 70, 100]
    axes[1].set_yticks(ticks, [f"{t:g}" for t in ticks])
    axes[1].yaxis.set_minor_formatter(plt.NullFormatter())
    per_set = np.array([v[:-1] for v in rotation.values()])  # the mean of the sets left out
    axes[1].set_ylim(0.7 * per_set.min(), 1.5 * per_set.max())
    axes[0].legend(ncol=len(tilt), fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.08),
                   title="prepare(ds, repair=...)")
    return fig


def alpha_sweep(taus, curves: dict, best: dict, colors=("0.5", "#08306b")):
    """Mean tilt error (deg) against the time constant ``taus`` (K,) s, log scale, one line per
    variant (``curves``: name -> (K,) deg), its ``best[name]`` alpha in the legend."""
    fig, ax = _panels(size=(7, 3.5))
    for (name, c), col in zip(curves.items(), colors):
        ax.plot(taus, c, "o-", color=col, label=f"{name}: best alpha {best[name]}")
    ax.set_xscale("log")
    ax.set_xticks([0.2, 0.5, 1, 2], ["0.2", "0.5", "1", "2"])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set(xlabel="time constant (s)", ylabel="mean tilt error (deg)", title="Complementary filter: alpha sweep")
    _finish(ax)
    return fig


# -- 08: your own IMU ------------------------------------------------------------------------

def resampled_accel(t, accel, own_t=None, own_accel=None):
    """The accelerometer brought onto the gyro's clock (``accel`` (N, 3) m/s² at ``t`` (N,) s), and,
    where given, its own samples (``own_accel`` (M, 3) at ``own_t`` (M,) s), x, y and z."""
    fig, ax = _panels(size=(10, 3))
    for k, name in enumerate("xyz"):
        (line,) = ax.plot(t, accel[:, k], ".-", ms=3, label=f"{name}: on the gyro's clock")
        if own_t is not None:
            ax.plot(own_t, own_accel[:, k], "o", color=line.get_color(), ms=5, mfc="none",
                    label=f"{name}: accelerometer's own samples")
    ax.set(xlabel="time (s)", ylabel="specific force (m/s²)", title="The accelerometer brought onto the gyro's clock")
    ax.legend(ncol=3, fontsize=8, loc="center left", bbox_to_anchor=(0, 0.35))
    return fig


def every_estimator(t, roll: dict, tilt_gap: dict, truth_roll=None, gap_label: str = "tilt error, 1 s mean (deg)"):
    """Top: roll (deg) of each estimator (``roll``: name -> (N,) deg) against ``t`` (N,) s, with
    ``truth_roll`` where there is a truth; bottom: each one's tilt gap to the reference
    (``tilt_gap``: name -> (N,) deg), log scale."""
    fig, axes = _panels(2, 1, size=(11, 5.5), sharex=True)
    for name, r in roll.items():
        axes[0].plot(*break_at_wraps(t, r), lw=0.9, **style(name, markers=False))
    if truth_roll is not None:  # on top, thin and dashed: the estimates lie on it
        axes[0].plot(*break_at_wraps(t, truth_roll), color="black", lw=1.2, ls=(0, (4, 2)), label="truth", zorder=5)
    for name, gap in tilt_gap.items():
        axes[1].plot(t, gap, lw=1.3, **style(name))
    axes[0].set_ylabel("roll (deg)")
    axes[1].set(ylabel=gap_label, xlabel="time (s)", yscale="log", ylim=(1e-2, None))
    axes[0].legend(ncol=3, fontsize=8, loc="upper left")
    axes[1].legend(ncol=len(tilt_gap), fontsize=8, loc="lower right")
    axes[0].set_title("Every estimator on the phone recording")
    return fig


def tau_with_bias(taus, learnt, given, marks: dict, title: str):
    """Mean tilt error (deg) against ``taus`` (K,) s, log scale, with the gyro bias ``learnt`` and
    as ``given`` (each (K,) deg); ``marks``: label -> tau (s), drawn as dotted lines."""
    fig, ax = _panels(size=(7, 3.2))
    ax.semilogx(taus, learnt, "o-", color=COLORS["complementary"], label="bias learnt")
    ax.semilogx(taus, given, "s--", color="0.4", label="bias as given")
    for name, x in marks.items():
        ax.axvline(x, color="0.6", lw=1, ls=":")
        ax.annotate(name, (x, ax.get_ylim()[1]), ha="center", va="top", fontsize=8)
    ax.set(xlabel="time constant tau (s)", ylabel="mean tilt error (deg)", title=title)
    ax.legend(fontsize=8)
    return fig


def rate_lines(rates, lines: dict, ylabel: str, title: str):
    """One value per sample rate ``rates`` (Hz, log axis) for each entry of ``lines``: label ->
    (values, name of the estimator whose colour it takes, marker and line format)."""
    fig, ax = _panels(size=(7, 3.5))
    for label, (values, name, fmt) in lines.items():
        ax.plot(rates, values, fmt, color=COLORS[name], label=label)
    ax.set_xscale("log")
    ax.minorticks_off()
    ax.set_xticks(rates, [str(r) for r in rates])
    ax.set(xlabel="sample rate (Hz)", ylim=(0, None), ylabel=ylabel, title=title)
    ax.legend()
    return fig
