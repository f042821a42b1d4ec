"""Time-synchronised rotplot animations of several estimates (the seed's four-panel video).

``animate`` builds a :class:`matplotlib.animation.FuncAnimation`; ``inline`` shows a short
one in a notebook; ``export`` writes the whole one to MP4 when an ffmpeg is available (the
one ``imageio-ffmpeg`` installs, or one on the PATH) and to GIF otherwise. MP4 frames stream
to ffmpeg one at a time, so memory stays flat however long the recording.
"""
from __future__ import annotations

import base64
import io
import os
import re
import shutil
import warnings
from html import escape
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation as mpl_animation

from .rotplot import rotplot, update_box


#: Most frames of an exported MP4 (45 s at 10 fps): a longer recording plays faster.
MAX_FRAMES = 450
#: Most frames of an exported GIF (the GIF writer holds every frame in memory until the end).
MAX_GIF_FRAMES = 300


def ffmpeg_path() -> str | None:
    """An ffmpeg executable: imageio-ffmpeg's (a pip-installable ffmpeg), else one on the PATH, else None."""
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:  # not installed, or its binary missing for this platform
        return shutil.which("ffmpeg")


def playback_speed(duration: float, fps: float = 10.0, speed: float = 1.0, max_frames: int = MAX_FRAMES) -> float:
    """``speed`` (s of data per s of animation), raised where needed so that ``duration`` s fit ``max_frames``."""
    return max(speed, duration * fps / max_frames)


def frame_indices(t: np.ndarray, fps: float = 10.0, speed: float = 1.0, start: float | None = None,
                  stop: float | None = None) -> np.ndarray:
    """Sample indices of the frames: one every ``speed / fps`` seconds of data between ``start`` and ``stop`` (s)."""
    start = t[0] if start is None else start
    stop = t[-1] if stop is None else stop
    if stop <= start:
        raise ValueError(f"the clip must have stop > start, got {start} and {stop}")
    times = np.arange(start, stop, speed / fps)
    return np.unique(np.clip(np.searchsorted(t, times), 0, len(t) - 1))


#: Size of an exported video frame, px (width, height): 720p, what a student hands in or a projector shows.
VIDEO_FRAME = (1280, 720)


def animate(t, rotations: dict, fps: float = 10.0, speed: float = 1.0, start=None, stop=None,
            panel_size: float = 2.4, dpi: int = 72, title: str = "", frame: tuple[int, int] | None = None):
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
    title : str, optional
        A line above the boxes (say the set and the filter's settings), on every frame.
    frame : (width, height) px, optional
        A frame of that size (e.g. :data:`VIDEO_FRAME`, for :func:`export`), the boxes in two
        rows when there are four or more; by default ``panel_size`` inches a box, in one row.

    Returns
    -------
    FuncAnimation
        With ``anim.frame_samples`` (the sample index of each frame) and ``anim.description``
        (a paragraph saying what moves, for readers who cannot see it; :func:`inline` shows it).
    """
    t = np.asarray(t, dtype=float)
    idx = frame_indices(t, fps, speed, start, stop)
    first = {name: rot[int(idx[0])] for name, rot in rotations.items()}
    with plt.ioff():
        if frame is None:
            fig, boxes = rotplot(first, panel_size=panel_size, title=title)
            fig.set_dpi(dpi)
        else:
            fig = plt.figure(figsize=(frame[0] / dpi, frame[1] / dpi), dpi=dpi)
            fig, boxes = rotplot(first, fig=fig, title=title, rows=2 if len(rotations) >= 4 else 1)
            _legible(fig)
    clock = fig.text(0.01, 0.02, "", fontsize=10 if frame is None else 14, family="monospace")

    def draw(k):
        i = int(idx[k])
        for name, rot in rotations.items():
            update_box(boxes[name], rot[i])
        clock.set_text(f"t = {t[i]:6.2f} s")
        return [*boxes.values(), clock]

    anim = mpl_animation.FuncAnimation(fig, draw, frames=len(idx), interval=1000 / fps, blit=False)
    anim.frame_samples = idx
    anim.description = describe(rotations, float(t[idx[0]]), float(t[idx[-1]]), speed, fps)
    anim.alt = f"One frame: the boxes of {', '.join(rotations)} at one instant (the animation is described above)"
    return anim


def _legible(fig) -> None:
    """Boxes and letters sized for a video frame: the boxes fill their panels, text a projector can show."""
    for ax in fig.axes:
        ax.set_box_aspect((1, 1, 1), zoom=1.45)
        for text in ax.texts:  # the world's axis letters
            text.set_fontsize(13)
        # the panel's name under its box: above it, the world's z letter would run into it
        ax.text2D(0.5, 0.03, ax.get_title(), transform=ax.transAxes, ha="center", va="bottom", fontsize=16)
        ax.set_title("")
    if fig._suptitle is not None:
        fig._suptitle.set_fontsize(17)


def describe(rotations: dict, start: float, stop: float, speed: float, fps: float) -> str:
    """One paragraph on what an :func:`animate` clip shows: which boxes, which span, how fast."""
    names = list(rotations)
    which = ", ".join(names[:-1]) + f" and {names[-1]}" if len(names) > 1 else names[0]
    pace = "real time" if speed == 1 else f"{speed:g} times real time"
    return (f"Animation, {len(names)} panel{'s' if len(names) > 1 else ''} side by side: the rig as a box (red face "
            f"the nose, blue the top) at the attitude of {which}, all at the same instant, from t = {start:.1f} s "
            f"to {stop:.1f} s at {pace} ({fps:g} frames a second; the clock is at the bottom left). Where the "
            "estimates are right the boxes turn together; where one goes wrong its box leans or turns away "
            "from the others. The buttons below pause, step frame by frame and play it again.")


#: Font Awesome icons of matplotlib's HTML player, as plain symbols (no web font from a CDN):
#: geometric shapes that common fonts have (the media-control symbols often lack a glyph).
_ICONS = {"minus": "\u2212", "fast-backward": "|\u25c0", "step-backward": "\u25c1",
          "play fa-flip-horizontal": "\u25c0", "pause": "\u25ae\u25ae", "play": "\u25b6",
          "step-forward": "\u25b7", "fast-forward": "\u25b6|", "plus": "+"}


#: Lays the frame out again once it is in view: Chromium left the frame of a lazily rendered
#: JupyterLab cell at 0×0 until its style changed.
_RELAYOUT = """<script>(function () {
  var img = document.getElementById("IMG_ID");
  if (!img) return;
  var kick = function () { img.style.display = "none"; void img.offsetWidth; img.style.display = ""; };
  setTimeout(kick, 100);
  if (window.IntersectionObserver) new IntersectionObserver(function (seen) {
    if (seen.some(function (e) { return e.isIntersecting; })) kick(); }).observe(img.parentElement);
})();</script>"""


def _offline_player(html: str, size: tuple[int, int] | None = None, description: str = "",
                    alt: str = "a frame of the animation described above") -> str:
    """matplotlib's ``to_jshtml`` player without its Font Awesome stylesheet, full width, described.

    The stylesheet is fetched from a CDN (it fails offline); its icons become plain Unicode
    symbols (each button keeps its accessible name, e.g. "Pause"). The frames are scaled to
    the width of the cell, the slider too; the frame gets a text alternative, the slider a
    name, and ``description`` is shown above the player. The frame's ``size`` (width, height)
    px is written on its ``<img>``, and its layout redone once in view: in a cell that
    JupyterLab renders lazily (its default windowing, ``content-visibility: auto``) the frame,
    which arrives by script, was laid out at 0×0 in Chromium and showed no picture.
    """
    html = re.sub(r'<link rel="stylesheet"\s+href="[^"]*font-awesome[^"]*">', "", html)
    sized = f' width="{size[0]}" height="{size[1]}"' if size is not None else ""
    html = re.sub(r'<img id="(_anim_img\w+)">',
                  lambda m: f'<img id="{m.group(1)}" alt="{escape(alt, quote=True)}"{sized}>', html)
    html = html.replace('class="anim-slider"', 'class="anim-slider" aria-label="frame"')
    html = re.sub(r'<i class="fa fa-([a-z -]+)"></i>', lambda m: _ICONS.get(m.group(1), m.group(1)), html)
    html = html.replace("width: 374px;", "width: 100%;")
    style = ("<style>.alohamora-anim .animation {display: block;} "
             ".alohamora-anim .animation img {display: block; width: 100%; height: auto;}</style>")
    found = re.search(r'<img id="(_anim_img\w+)"', html)
    kick = "" if found is None else _RELAYOUT.replace("IMG_ID", found.group(1))
    text = f'<p class="alohamora-anim-description">{escape(description)}</p>' if description else ""
    return f'{style}<div class="alohamora-anim">{text}{html}{kick}</div>'


_PNG_FRAME = re.compile(r'data:image/png;base64,([^"]*)"')
#: Colours of an inline frame's palette: the boxes are flat colours with anti-aliased edges,
#: which 64 colours draw as the full 24-bit frame does (at a quarter of the bytes).
FRAME_COLORS = 64


def palette_frames(html: str, colors: int = FRAME_COLORS) -> str:
    """``html`` (a ``to_jshtml`` player) with each PNG frame re-encoded on a palette of ``colors`` colours."""
    from PIL import Image

    def smaller(m):
        png = base64.b64decode(re.sub(r"\\\n|\\n|\s", "", m.group(1)))
        out = io.BytesIO()
        with Image.open(io.BytesIO(png)) as im:
            im.convert("RGB").quantize(colors, method=Image.Quantize.MEDIANCUT).save(out, "PNG", optimize=True)
        return f'data:image/png;base64,{base64.b64encode(out.getvalue()).decode("ascii")}"'

    return _PNG_FRAME.sub(smaller, html)


def inline(anim, max_mb: float = 8.0, min_width_px: int = 960, description: str | None = None,
           colors: int | None = FRAME_COLORS):
    """The animation as an HTML player for a notebook, refusing clips that would be cut short.

    The frames are rendered at least ``min_width_px`` pixels wide (the figure's dpi is raised
    if needed) and shown at the cell's width; the player's buttons are plain symbols, so
    nothing is fetched from the internet. ``to_jshtml`` silently drops frames beyond
    ``animation.embed_limit``; this raises instead, so keep inline clips short (a few
    seconds, small panels). ``description`` (default: the one :func:`animate` wrote) is
    shown above the player, for readers who cannot see the motion. Each frame is stored on a
    palette of ``colors`` colours (:func:`palette_frames`; None keeps matplotlib's PNGs).
    """
    from IPython.display import HTML

    fig = anim._fig
    if fig.get_figwidth() * fig.dpi < min_width_px:
        fig.set_dpi(min_width_px / fig.get_figwidth())
    with plt.rc_context({"animation.embed_limit": max_mb}):
        html = _jshtml(anim)
    if colors:
        html = palette_frames(html, colors)
    size = (round(fig.get_figwidth() * fig.dpi), round(fig.get_figheight() * fig.dpi))
    plt.close(fig)
    if len(html) > max_mb * 1024 * 1024 * 0.98:
        raise ValueError(f"inline animation is over {max_mb} MB: use a shorter clip or export() it")
    alt = getattr(anim, "alt", "a frame of the animation described above")
    return HTML(_offline_player(html, size, description or getattr(anim, "description", ""), alt))


def _jshtml(anim) -> str:
    """``anim.to_jshtml(default_mode="once")``, each frame drawn once (``to_jshtml`` saves, which draws each twice)."""
    import tempfile

    writer = mpl_animation.HTMLWriter(fps=1000 / anim._interval, embed_frames=True, default_mode="once")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "player.html"
        _write_frames(anim, writer, path, None)
        return path.read_text()


def _write_frames(anim, writer, path: Path, progress) -> None:
    """Draw each frame once and hand it to ``writer`` (``anim.save`` would draw every frame twice)."""
    fig = anim._fig
    n = len(anim.frame_samples) if hasattr(anim, "frame_samples") else None
    if n is None:  # an animation not made by animate(): matplotlib's own loop
        anim.save(path, writer=writer, progress_callback=progress)
        return
    anim._draw_was_started = True  # drawn here, not by anim.save: no "deleted without rendering" warning
    with writer.saving(fig, path, dpi=fig.dpi):
        for k in range(n):
            anim._func(k)
            writer.grab_frame()
            if progress is not None:
                progress(k, n)


def export(anim, path, progress=None) -> Path:
    """Write the whole animation: MP4 if ``path`` ends in .mp4 and an ffmpeg is available, else GIF.

    Frames are drawn one at a time (MP4: piped to ffmpeg as they come) into a temporary file
    beside ``path``, which is renamed into place once complete: a run killed mid-write leaves no
    truncated file. ``progress(i, n)``, if given, is called after each frame. Returns the path
    written (``.gif`` when MP4 was asked for without ffmpeg, with a warning).
    """
    path = Path(path)
    fps = 1000 / anim._interval
    exe = ffmpeg_path() if path.suffix == ".mp4" else None
    if exe is None:
        if path.suffix == ".mp4":
            warnings.warn("no ffmpeg found: writing a GIF instead of an MP4 (pip install imageio-ffmpeg)", stacklevel=2)
        path = path.with_suffix(".gif")
    part = path.with_name(f".{path.stem}.{os.getpid()}.part{path.suffix}")
    try:
        with plt.rc_context({"animation.ffmpeg_path": exe} if exe else {}):
            writer = (mpl_animation.FFMpegWriter(fps=fps, bitrate=1200) if exe
                      else mpl_animation.PillowWriter(fps=fps))
            _write_frames(anim, writer, part, progress)
        os.replace(part, path)
    finally:
        plt.close(anim._fig)
        if part.exists():
            part.unlink()
    return path
