"""vkc_up.viz.scene_view: where the GIF's frames fall on a path."""

import numpy as np

from vkc_up.viz.scene_view import path_frames


def test_frames_are_even_along_the_path_not_in_time():
    # a path that dwells at its start (50 samples) and then moves 1 rad in 10 samples
    q = np.concatenate([np.zeros(50), np.linspace(0.0, 1.0, 11)])[:, None]
    f = path_frames(q, 5)
    np.testing.assert_allclose(f[:, 0], [0.0, 0.25, 0.5, 0.75, 1.0], atol=1e-12)


def test_a_still_path_gives_its_samples():
    q = np.ones((7, 2))
    assert path_frames(q, 3).shape == (3, 2) and np.all(path_frames(q, 3) == 1.0)
