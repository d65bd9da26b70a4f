import numpy as np
import pybullet as pb
import pybullet_data
import pytest
from PIL import Image

from vkc_up.viz.animation import AnimationRecorder, CameraOptions, RenderError, write_animation


@pytest.fixture
def client():
    cid = pb.connect(pb.DIRECT)
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
    pb.loadURDF("plane.urdf", physicsClientId=cid)
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.3, 0.3, 0.3], physicsClientId=cid)
    pb.createMultiBody(0, col, basePosition=[0, 0, 0.3], physicsClientId=cid)
    yield cid
    pb.disconnect(cid)


def test_recorder_writes_a_captioned_gif(client, tmp_path):
    rec = AnimationRecorder(client, CameraOptions(width=96, height=64, distance=3))
    rec.capture("(pick-vkc stick0 on_table1 vkc)")
    rec.capture("(place-vkc stick0 on_table1 vkc)")
    out = rec.write(tmp_path / "demo.gif", fps=5)
    im = Image.open(out)
    assert im.n_frames == 2
    assert im.info["duration"] == 200
    first = np.asarray(im.convert("RGB"))
    assert first.shape == (64, 96, 3)
    # the caption band is dark, the rendered scene below it is not uniform
    assert first[:10].mean() < first[30:].mean()
    assert first[30:].std() > 1.0


def test_bad_animation_requests_are_clear_errors(tmp_path):
    with pytest.raises(RenderError, match="no frames"):
        write_animation([], tmp_path / "x.gif")
    with pytest.raises(RenderError, match="unknown format"):
        write_animation([np.zeros((16, 16, 3), np.uint8)], tmp_path / "x.avi")
    with pytest.raises(RenderError, match="at least 16x16"):
        CameraOptions(width=4, height=4)
    assert list(tmp_path.iterdir()) == []


def test_a_held_picture_is_one_longer_gif_frame(tmp_path):
    a = np.zeros((16, 16, 3), np.uint8)
    b = np.full((16, 16, 3), 200, np.uint8)
    out = write_animation([a, a.copy(), a, b], tmp_path / "held.gif", fps=10)
    im = Image.open(out)
    assert im.n_frames == 2
    durations = []
    for k in range(im.n_frames):
        im.seek(k)
        durations.append(im.info["duration"])
    assert durations == [300, 100]
