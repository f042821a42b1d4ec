"""The rig drawn as a box with coloured faces, for any attitude (our take on the course's ``rotplot``).

The box is long along body x (the "nose", red face), medium along y (green left side) and
flat along z (blue top). It is drawn in world coordinates, z up, so a level rig at yaw 0
shows its red nose pointing along world x.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial.transform import Rotation

#: Half-lengths of the box along body x, y, z.
HALF_SIZE = np.array([1.0, 0.55, 0.2])
#: The box's 8 corners as sign patterns (multiply by :data:`HALF_SIZE`).
CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
#: Faces as corner indices into :data:`CORNERS`, with their colours: the nose (+x) red, the left side (+y)
#: green, the top (+z) blue; the opposite sides grey, so that a box showing its underside never looks
#: like one the right way up.
_FACES = {  # name: (corner indices in order around the face, colour)
    "+x (nose)": ([4, 5, 7, 6], "#d62728"),
    "-x": ([0, 2, 3, 1], "#d9d9d9"),
    "+y": ([2, 6, 7, 3], "#2ca02c"),
    "-y": ([0, 1, 5, 4], "#cccccc"),
    "+z (top)": ([1, 3, 7, 5], "#1f77b4"),
    "-z": ([0, 4, 6, 2], "#bfbfbf"),
}
FACE_COLORS = [c for _, c in _FACES.values()]
#: The world's x, y, z axes and their letters: the faces' hues, dark enough for text on white (>= 4.5:1).
AXIS_COLORS = ("#b22222", "#1e7b1e", "#1f5fa0")


def box_faces(rot: Rotation) -> np.ndarray:
    """``(6, 4, 3)`` world coordinates of the box's faces for one body-to-world attitude."""
    corners = rot.apply(CORNERS * HALF_SIZE)
    return np.stack([corners[idx] for idx, _ in _FACES.values()])


def draw_box(ax, rot: Rotation, title: str = "") -> Poly3DCollection:
    """Draw the box for ``rot`` on a 3-D axes (world axes for reference); returns the faces' artist."""
    faces = Poly3DCollection(box_faces(rot), facecolors=FACE_COLORS, edgecolors="k", linewidths=0.6)
    ax.add_collection3d(faces)
    for axis, color, name in zip(np.eye(3), AXIS_COLORS, "xyz"):
        ax.plot(*np.stack([np.zeros(3), 1.35 * axis]).T, color=color, lw=1.1, alpha=0.8)
        ax.text(*(1.5 * axis), name, color=color, fontsize=8, ha="center", va="center")  # the world's axes
    lim = 1.1
    ax.set(xlim=(-lim, lim), ylim=(-lim, lim), zlim=(-lim, lim))
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=22, azim=40)  # from the front-left, above: nose, left side and top in view
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=10)
    return faces


def update_box(faces: Poly3DCollection, rot: Rotation) -> None:
    """Turn an existing box (from :func:`draw_box`) to ``rot`` in place."""
    faces.set_verts(box_faces(rot))


def rotplot(rotations, titles=None, fig=None, panel_size: float = 2.6, title: str = "", rows: int = 1):
    """Draw one box per attitude, side by side.

    Parameters
    ----------
    rotations : Rotation or dict of str to Rotation
        Single attitudes (body to world); a dict's keys are the panel titles.
    titles : list of str, optional
        Titles when ``rotations`` is a single Rotation or a sequence.
    fig : Figure, optional
        Figure to draw on (cleared first).
    panel_size : float
        Width and height of one panel, inches.
    title : str, optional
        The figure's title, in a band of its own above the panel titles.
    rows : int
        Rows of panels (filled left to right, top to bottom).

    Returns
    -------
    fig, dict of title to Poly3DCollection
        The figure and each panel's box artist (for :func:`update_box`).
    """
    if isinstance(rotations, Rotation):
        rotations = [rotations] if rotations.single else list(rotations)
    if not isinstance(rotations, dict):
        rotations = dict(zip(titles or [f"{i}" for i in range(len(rotations))], rotations))
    n = len(rotations)
    cols = -(-n // rows)
    band = 0.4 * len(title.splitlines()) if title else 0.0  # inches for the figure's title
    if fig is None:
        fig = plt.figure(figsize=(panel_size * cols, (panel_size + 0.3) * rows + band))
    else:
        fig.clear()
    boxes = {}
    for i, (name, rot) in enumerate(rotations.items()):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        boxes[name] = draw_box(ax, rot if rot.single else rot[0], name)
    height = fig.get_figheight()
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1 - (0.28 + band) / height, wspace=0, hspace=0.12 * (rows > 1))
    if title:
        fig.suptitle(title, y=1 - 0.08 / height, va="top")
    return fig, boxes
