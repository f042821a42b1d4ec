"""Time-synchronised rotplot animations of several estimates (the seed's four-panel video).

``animate`` builds a :class:`matplotlib.animation.FuncAnimation`; ``inline`` shows a short
one in a notebook; ``export`` writes the whole one to MP4 when an ffmpeg is available and
to GIF otherwise.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation as mpl_animation

from .rotplot import rotplot, update_box


def frame_indices(t: np.ndarray, fps: float = 10.0, speed: float = 1.0, start: float | None = None,
                  stop: float | None = None) -> np.ndarray:
    """Sample indices of the frames: one every ``speed / fps`` seconds of data between ``start`` and ``stop`` (s)."""
    start = t[0] if start is None else start
    stop = t[-1] if stop is None else stop
    if stop <= start:
        raise ValueError(f"the clip must have stop > start, got {start} and {stop}")
    times = np.arange(start, stop, speed / fps)
    return np.unique(np.clip(np.searchsorted(t, times), 0, len(t) - 1))


def animate(t, rotations: dict, fps: float = 10.0, speed: float = 1.0, start=None, stop=None,
            panel_size: float = 2.4, dpi: int = 72):
    """Animate one box per estimate, all at the same instant, with a clock.

    Parameters
    ----------
    t : (N,) array, s
    rotations : dict of str to Rotation of length N
        Body-to-world attitudes to show side by side (e.g. gyro, accel, complementary, Vicon).
    fps : float
        Frames per second of the animation.
    speed : float
        Seconds of data per second of animation (2 plays twice as fast as real time).
    start, stop : float, optional
        The clip, in the units of ``t``; the whole record by default.

    Returns
    -------
    FuncAnimation
        With ``anim.frame_samples`` (the sample index of each frame).
    """
    t = np.asarray(t, dtype=float)
    idx = frame_indices(t, fps, speed, start, stop)
    with plt.ioff():
        fig, boxes = rotplot({name: rot[int(idx[0])] for name, rot in rotations.items()}, panel_size=panel_size)
    fig.set_dpi(dpi)
    clock = fig.text(0.01, 0.02, "", fontsize=10, family="monospace")

    def draw(k):
        i = int(idx[k])
        for name, rot in rotations.items():
            update_box(boxes[name], rot[i])
        clock.set_text(f"t = {t[i]:6.2f} s")
        return [*boxes.values(), clock]

    anim = mpl_animation.FuncAnimation(fig, draw, frames=len(idx), interval=1000 / fps, blit=False)
    anim.frame_samples = idx
    return anim


def inline(anim, max_mb: float = 8.0):
    """The animation as an HTML player for a notebook, refusing clips that would be cut short.

    ``to_jshtml`` silently drops frames beyond ``animation.embed_limit``; this raises
    instead, so keep inline clips short (a few seconds, small panels).
    """
    from IPython.display import HTML

    with plt.rc_context({"animation.embed_limit": max_mb}):
        html = anim.to_jshtml(default_mode="once")
    plt.close(anim._fig)
    if len(html) > max_mb * 1024 * 1024 * 0.98:
        raise ValueError(f"inline animation is over {max_mb} MB: use a shorter clip or export() it")
    return HTML(html)


def export(anim, path) -> Path:
    """Write the whole animation: MP4 if ``path`` ends in .mp4 and ffmpeg is available, else GIF.

    Returns the path written (``.gif`` when MP4 was asked for without ffmpeg, with a warning).
    """
    path = Path(path)
    if path.suffix == ".mp4" and mpl_animation.writers.is_available("ffmpeg"):
        anim.save(path, writer=mpl_animation.FFMpegWriter(fps=1000 / anim._interval, bitrate=1200))
    else:
        if path.suffix == ".mp4":
            warnings.warn("no ffmpeg found: writing a GIF instead of an MP4", stacklevel=2)
        path = path.with_suffix(".gif")
        anim.save(path, writer=mpl_animation.PillowWriter(fps=1000 / anim._interval))
    plt.close(anim._fig)
    return path
