"""Blitting in two layers, axes by axes: a step redraws only the axes whose artists it moves.

A figure's moving artists come in two kinds, each listed by the axes it is drawn in: the
*slow* ones (what a parameter such as alpha moves: lines recomputed) and the *fast* ones
(what time moves: cursors, boxes), drawn over the slow ones. After each full draw, every
axes' background is kept; after the slow artists are drawn, so is every axes' picture with
them. A step then restores and redraws only the axes it names: an alpha step the time
plots, the error curve and the complementary filter's box; a time step the cursors and
the four boxes. Axes are restored within their own box: their artists are clipped to it.
"""
from __future__ import annotations

from matplotlib.transforms import Bbox


def _region(ax, pad: float = 1.0) -> Bbox:
    """``ax``'s box in the canvas's pixels, ``pad`` px wider each side (antialiased edges)."""
    return Bbox(ax.bbox.get_points() + [[-pad, -pad], [pad, pad]])


def _draw(fig, artists) -> None:
    for artist in artists:
        if hasattr(artist, "do_3d_projection"):  # 3-D artists project with their axes' last view first
            artist.do_3d_projection()
        fig.draw_artist(artist)


class Layers:
    """The slow and fast artists of ``fig``, each ``{axes: [artist, ...]}``; their axes' backgrounds."""

    def __init__(self, fig, slow: dict, fast: dict):
        self.fig, self.slow, self.fast = fig, slow, fast
        self.axes = list(dict.fromkeys([*slow, *fast]))
        for artist in [a for group in (*slow.values(), *fast.values()) for a in group]:
            artist.set_animated(True)
        self._background, self._with_slow = {}, {}

    @property
    def ready(self) -> bool:
        """Whether the backgrounds are kept (a full draw has happened since :meth:`forget`)."""
        return bool(self._background)

    def forget(self) -> None:
        """Drop the backgrounds: the next redraw must be a full one."""
        self._background, self._with_slow = {}, {}

    def kept(self):
        """The backgrounds, to put back with :meth:`restore` (after a draw made for something else)."""
        return self._background, self._with_slow

    def restore(self, kept) -> None:
        self._background, self._with_slow = kept

    def after_full_draw(self) -> None:
        """Keep every axes' background, then draw all moving artists on it."""
        canvas = self.fig.canvas
        self._background = {ax: canvas.copy_from_bbox(_region(ax)) for ax in self.axes}
        self.step(self.axes, self.axes)

    def step(self, slow_axes, fast_axes) -> None:
        """Redraw the slow artists of ``slow_axes`` and the fast ones of ``fast_axes`` (and of ``slow_axes``)."""
        canvas = self.fig.canvas
        slow_axes = [ax for ax in slow_axes if ax in self.slow]
        for ax in slow_axes:
            canvas.restore_region(self._background[ax])
            _draw(self.fig, self.slow[ax])
            self._with_slow[ax] = canvas.copy_from_bbox(_region(ax))
            _draw(self.fig, self.fast.get(ax, ()))
        for ax in fast_axes:
            if ax in slow_axes or ax not in self.fast:
                continue
            canvas.restore_region(self._with_slow.get(ax, self._background[ax]))
            _draw(self.fig, self.fast[ax])
