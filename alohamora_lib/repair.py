"""Repairing what the course data gets wrong: gyro dropouts, gyro scale, clock offset, Vicon glitches.

``prepare(dataset, repair=True)`` switches them all on, or ``repair={"dropouts", ...}``
some of them, so that a lesson can show what each is worth:

* ``"dropouts"``: the gyro's three channels freeze near 383 counts for 1-3 s
  (:func:`~alohamora_lib.diagnostics.gyro_dropouts`); those samples are marked invalid
  (``Prepared.gyro_valid``; the counts are kept as measured) and the filters take their
  rate as zero, so that they hold the attitude and let the accelerometer steer tilt
  instead of integrating a false ~10 deg/s;
* ``"scale"``: the handout's gyro constant overstates x and y; :data:`GYRO_SCALE`, fitted
  against Vicon on the training sets (:func:`fit_gyro_scale`), corrects it;
* ``"clock"``: the IMU and Vicon clocks differ by a few to 25 ms; :func:`clock_offset`
  finds it by cross-correlating the two rate magnitudes, and Vicon is SLERPed at the
  shifted times (the IMU's own timestamps are kept);
* ``"glitches"``: Vicon frames that jump out and back far faster than the gyro turns are
  left out of scoring (added to ``in_gap``), like the NaN frames.

The scale and the clock need no Vicon to *apply* (the scale is a constant; the clock is
only needed to compare with Vicon), so the repaired inputs are what a real-time filter
would see.
"""
from __future__ import annotations

import numpy as np

from .constants import COURSE_DT
from .estimators.common import time_constant

#: Repairs that ``prepare(dataset, repair=True)`` makes.
ALL_REPAIRS = frozenset({"dropouts", "scale", "clock", "glitches"})
#: Per-axis correction of the handout's gyro constant, ``[x, y, z]``: true rate = GYRO_SCALE * rate.
#: Fitted by :func:`fit_gyro_scale` on the six course training sets, dropouts and gaps left
#: out, after the clock repair (``python benchmarks/accuracy.py --calibrate``): per set
#: x 0.910-0.922, y 0.943-0.951, z 1.007-1.042; left-one-set-out fits differ by < 0.003.
GYRO_SCALE = np.array([0.918, 0.948, 1.037])
#: Largest clock offset searched, s (an offset found at this edge is refused: none was found inside).
MAX_OFFSET = 0.1
#: Step of the clock-offset search, s.
OFFSET_STEP = 0.001
#: Gyro weight of the complementary filter on repaired inputs, per sample at 100 Hz: a better
#: gyro earns more weight (through dropouts the filter still uses ``FAULT_TAU``).
#: Mean tilt error over the six course sets with every repair on, alpha = 0.96, 0.98, 0.99,
#: 0.992, 0.994, 0.996: 1.36, 1.14, 1.02, **1.01**, 1.02, 1.07 degrees; chosen
#: leave-one-set-out, alpha is 0.992-0.994 and the held-out mean 1.03 degrees
#: (``python benchmarks/accuracy.py --sweep --repair``).
REPAIRED_ALPHA = 0.992
#: :data:`REPAIRED_ALPHA` as a time constant, s (1.245 s): what the estimators take.
REPAIRED_TAU = round(time_constant(REPAIRED_ALPHA, COURSE_DT), 6)
#: A Vicon rate this much faster than the gyro's (rad/s) is a glitch, not motion.
GLITCH_RATE = 5.0


def repairs_asked(repair) -> frozenset:
    """The set of repairs meant by ``repair``: True/"all", False/None, or names from :data:`ALL_REPAIRS`."""
    if repair is True or repair == "all":
        return ALL_REPAIRS
    if not repair:
        return frozenset()
    asked = frozenset([repair] if isinstance(repair, str) else repair)
    unknown = asked - ALL_REPAIRS
    if unknown:
        raise ValueError(f"unknown repair(s) {sorted(unknown)}; choose from {sorted(ALL_REPAIRS)}")
    return asked


def rate_magnitude_lag(t, gyro_rate, vicon_rate, usable, max_lag=MAX_OFFSET, step=OFFSET_STEP):
    """Lag (s) that best aligns ``|vicon_rate|(t + lag)`` with ``|gyro_rate|(t)``, by correlation.

    ``usable`` ``(N,)`` bool leaves samples out (dropouts, gaps) — left out, not zeroed, or the
    shared zeros would pull the peak to 0. Returns ``(lag, lags, correlation)``.
    """
    grid = np.arange(t[0] + max_lag, t[-1] - max_lag, step)
    g = np.interp(grid, t, np.linalg.norm(gyro_rate, axis=1))
    ok_g = np.interp(grid, t, usable.astype(float)) == 1.0
    v_mag = np.linalg.norm(vicon_rate, axis=1)
    lags = np.arange(-max_lag, max_lag + step / 2, step)
    corr = np.empty(lags.size)
    for i, lag in enumerate(lags):
        v = np.interp(grid + lag, t, v_mag)
        ok = ok_g & (np.interp(grid + lag, t, usable.astype(float)) == 1.0)
        corr[i] = np.corrcoef(g[ok], v[ok])[0, 1]
    return float(lags[np.argmax(corr)]), lags, corr


def fit_gyro_scale(pairs) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis gyro scale by least squares on integrated rotations over short windows.

    Parameters
    ----------
    pairs : iterable of (gyro, vicon_rate, t, usable)
        Per set: gyro rates ``(N, 3)`` rad/s, Vicon-derived body rates ``(N, 3)``, time ``(N,)``
        and the usable samples ``(N,)`` (no dropouts or gaps).

    Returns
    -------
    scale : (3,) the fit over all sets; per_set : (S, 3) the fit of each set (its spread).

    In windows of 0.25 s the rotation angles per axis satisfy
    :math:`\\Delta\\theta_{vicon} \\approx s\\,\\Delta\\theta_{gyro} + b\\,\\Delta t`;
    the residual bias ``b`` is fitted with ``s`` and discarded.
    """
    rows = []
    for gyro, vicon, t, usable in pairs:
        dt = np.diff(t, prepend=t[0])[:, None]
        edges = np.arange(0, t.size, max(1, int(0.25 / np.median(np.diff(t)))))
        good = np.add.reduceat(~usable, edges) == 0
        dg = np.add.reduceat(gyro * dt, edges)[good]
        dv = np.add.reduceat(vicon * dt, edges)[good]
        span = np.add.reduceat(dt[:, 0], edges)[good]
        rows.append((dg, dv, span))
    per_set = np.array([[_scale_axis(dg[:, k], dv[:, k], span) for k in range(3)] for dg, dv, span in rows])
    dg, dv, span = (np.concatenate(x) for x in zip(*rows, strict=True))
    return np.array([_scale_axis(dg[:, k], dv[:, k], span) for k in range(3)]), per_set


def _scale_axis(dg, dv, span):
    design = np.column_stack([dg, span])
    return float(np.linalg.lstsq(design, dv, rcond=None)[0][0])


def vicon_glitches(gyro_rate, vicon_rate, usable, rate=GLITCH_RATE, widen=3) -> np.ndarray:
    """``(N,)`` bool: samples where Vicon turns ``rate`` rad/s faster than a working gyro, widened by ``widen``."""
    excess = np.linalg.norm(vicon_rate, axis=1) - np.linalg.norm(gyro_rate, axis=1) > rate
    excess &= usable
    if widen:
        excess = np.convolve(excess.astype(float), np.ones(2 * widen + 1), mode="same") > 0
    return excess
