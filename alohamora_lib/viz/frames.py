"""The explorer's frames as the browser gets them: whole images, as small PNGs made fast.

ipympl sends each frame as a PNG of the whole figure (RGBA, zlib level 6): about 160 kB and,
for the explorer's 900 x 490 px, the largest part of a step's time. A chart has few colours:
quantized to 256 (fast octree, no dithering) and written at zlib level 1, the same frame is
about 50 kB, made about four times faster, and differs from the figure by at most a few
levels on a handful of antialiased edge pixels (``python benchmarks/explorer_latency.py``
prints both sizes and times; ``tests/test_widgets.py`` bounds the difference).
"""
from __future__ import annotations

import io
import types

import numpy as np
from PIL import Image

#: Colours a frame keeps (a PNG palette holds at most 256).
COLOURS = 256
#: zlib level of the frames (1: fastest; the palette already makes them small).
ZLIB_LEVEL = 1


def frame_png(rgba: np.ndarray) -> bytes:
    """``(H, W, 4)`` uint8 pixels as a palette PNG of at most :data:`COLOURS` colours."""
    pixels = Image.fromarray(np.ascontiguousarray(rgba, dtype=np.uint8))  # RGBA: no copy into RGB first
    image = pixels.quantize(COLOURS, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    with io.BytesIO() as out:
        image.save(out, format="png", compress_level=ZLIB_LEVEL)
        return out.getvalue()


def _whole_frame(canvas):
    """``get_diff_image`` of matplotlib's web canvas, always a whole frame, as :func:`frame_png`."""
    if not canvas._png_is_old:
        return None
    pixels = np.asarray(canvas.get_renderer().buffer_rgba())
    canvas.set_image_mode("full")
    canvas._last_buff = pixels.view(np.uint32).squeeze(2).copy()
    canvas._frame_key = canvas._lastKey  # the renderer (size, dpi) this frame came from
    canvas._force_full, canvas._png_is_old = False, False
    return frame_png(pixels)


def _draw_if_changed(canvas, event):
    """The browser's ``draw`` request: the figure drawn again only if it changed since the last frame sent.

    An ipympl page asks for a draw twice when it opens (its ``refresh``, then again after the
    figure's size reaches it): the second drew the whole figure again (about 0.3 s, 0.5 s at load 5)
    for the same picture, keeping the kernel from the first key press. Unchanged (not stale, the
    same renderer), the last frame is sent again instead.
    """
    key = (*canvas.get_width_height(physical=True), canvas.figure.dpi)
    if canvas.figure.stale or getattr(canvas, "_frame_key", None) != key or canvas._lastKey != key:
        canvas.draw()
        return
    canvas._png_is_old = True
    canvas.manager.refresh_all()


def send_small_frames(canvas) -> None:
    """Make an ipympl (web) canvas send every frame whole, as :func:`frame_png`, and draw only what changed."""
    canvas.get_diff_image = types.MethodType(_whole_frame, canvas)
    canvas.handle_draw = types.MethodType(_draw_if_changed, canvas)
