import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from alohamora_lib.viz import animation, rotplot


def test_the_box_turns_with_the_rotation():
    level = rotplot.box_faces(Rotation.identity())
    assert level.shape == (6, 4, 3)
    nose = level[0].mean(axis=0)
    assert nose == pytest.approx([rotplot.HALF_SIZE[0], 0, 0])
    yawed = rotplot.box_faces(Rotation.from_euler("z", 90, degrees=True))
    assert yawed[0].mean(axis=0) == pytest.approx([0, rotplot.HALF_SIZE[0], 0])
    top = rotplot.box_faces(Rotation.from_euler("y", -90, degrees=True))[4].mean(axis=0)
    assert top == pytest.approx([-rotplot.HALF_SIZE[2], 0, 0])  # pitched nose up: the top faces backwards


def test_rotplot_draws_one_panel_per_attitude_and_update_moves_it():
    fig, boxes = rotplot.rotplot({"a": Rotation.identity(), "b": Rotation.from_euler("x", 40, degrees=True)})
    assert len(fig.axes) == 2 and list(boxes) == ["a", "b"]
    fig.canvas.draw()
    before = np.asarray(fig.canvas.buffer_rgba()).copy()
    rotplot.update_box(boxes["a"], Rotation.from_euler("z", 60, degrees=True))
    fig.canvas.draw()
    assert not np.array_equal(np.asarray(fig.canvas.buffer_rgba()), before)
    plt.close(fig)


def test_frame_indices_cover_the_clip_at_the_requested_rate():
    t = np.arange(0, 10, 0.01)
    idx = animation.frame_indices(t, fps=10, speed=2, start=1.0, stop=5.0)
    assert t[idx[0]] == pytest.approx(1.0) and t[idx[-1]] == pytest.approx(4.8)
    assert np.allclose(np.diff(t[idx]), 0.2)
    with pytest.raises(ValueError):
        animation.frame_indices(t, start=5, stop=1)


def test_inline_and_exported_animations_are_complete(tmp_path):
    t = np.arange(0, 3, 0.01)
    rots = {"spin": Rotation.from_euler("z", 60 * t[:, None], degrees=True), "still": Rotation.identity(t.size)}
    html = animation.inline(animation.animate(t, rots, fps=10, speed=1))
    assert html.data.count("data:image/png;base64") == 30
    path = animation.export(animation.animate(t, rots, fps=10, speed=3), tmp_path / "clip.mp4")
    assert path.exists()
    if path.suffix == ".gif":
        assert Image.open(path).n_frames == 10


@pytest.mark.parametrize("title", ["one line", "a title\non two lines"])
def test_the_figure_title_sits_above_the_panel_titles_inside_the_figure(title):
    fig, _ = rotplot.rotplot({"level": Rotation.identity(), "turned": Rotation.from_euler("z", 45, degrees=True)},
                             title=title)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    head = fig._suptitle.get_window_extent(renderer)
    panels = [ax.title.get_window_extent(renderer) for ax in fig.axes]
    assert head.y0 > max(p.y1 for p in panels) and head.y1 <= fig.bbox.y1
    plt.close(fig)


def test_an_exported_video_is_720p_labelled_and_its_letters_readable(tmp_path):
    t = np.arange(0, 2, 0.01)
    spin = Rotation.from_euler("z", 60 * t[:, None], degrees=True)
    anim = animation.animate(t, {"gyro": spin, "accel": spin, "complementary": spin, "Vicon": spin}, fps=5,
                             dpi=100, frame=animation.VIDEO_FRAME, title="Set 4: alpha = 0.96 (tau = 0.24 s)")
    fig = anim._fig
    fig.canvas.draw()
    assert tuple(np.round(fig.get_size_inches() * fig.dpi)) == animation.VIDEO_FRAME == (1280, 720)
    assert fig._suptitle.get_text() == "Set 4: alpha = 0.96 (tau = 0.24 s)"
    names = {text.get_text() for ax in fig.axes for text in ax.texts}
    assert {"gyro", "accel", "complementary", "Vicon"} <= names
    smallest = min(text.get_fontsize() for ax in fig.axes for text in ax.texts)
    assert smallest * fig.dpi / 72 >= 16, smallest  # px: every letter at least 16 px tall on the frame
    path = animation.export(anim, tmp_path / "clip.mp4")
    if path.suffix == ".gif":
        assert Image.open(path).size == (1280, 720)
    else:
        import imageio_ffmpeg
        reader = imageio_ffmpeg.read_frames(str(path))
        assert next(reader)["size"] == (1280, 720)
