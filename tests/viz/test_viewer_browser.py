"""vkc_up.viz.viewer in a real browser: headless Chromium (SwiftShader WebGL) opens the page that
:class:`~vkc_up.viz.viewer.RecordingViewer` serves, and screenshots show the scene drawn, the robot
in it, and the robot elsewhere at another time of the timeline; the page requests nothing from
outside.

The robot's pixels are the difference between a screenshot with the robot shown and one with it
hidden (same camera), on the 3D canvas left of the control panel; in this recording only the robot
moves, so one screenshot without it serves both times."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.viz.browser import HeadlessChromium, find_chromium

pytest.importorskip("viser")

#: Share of the page width left of viser's control panel (the 3D canvas only).
CANVAS = 0.6


def _robot_pixels(shown: np.ndarray, hidden: np.ndarray) -> np.ndarray:
    w = int(CANVAS * shown.shape[1])
    diff = np.abs(shown[:, :w].astype(int) - hidden[:, :w].astype(int)).max(axis=2)
    return diff > 40


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None, reason="no Chromium (.ci/run installs Debian's chromium)")
def test_the_browser_draws_the_robot_where_the_timeline_puts_it(drawer_recording):
    from vkc_up.viz.viewer import RecordingViewer

    rec, _, _, _ = drawer_recording
    viewer = RecordingViewer(rec, port=0, start=0.0)
    try:
        with HeadlessChromium(800, 560, timeout=90.0) as browser:
            browser.open(viewer.url)
            start = browser.settled_screenshot(min_wait=2.0)
            viewer.seek(rec.duration)
            end = browser.settled_screenshot(min_wait=0.5)
            viewer.set_robot_visible(False)
            empty = browser.settled_screenshot(min_wait=0.5)
    finally:
        viewer.close()
    assert start.std() > 10, "the page is blank"
    # offline: the page fetched nothing but from the viewer itself (or inline data)
    assert browser.requests and all(u.startswith((viewer.url, "data:", "blob:")) for u in browser.requests), \
        browser.requests
    masks = [_robot_pixels(shot, empty) for shot in (start, end)]
    for m in masks:
        assert m.sum() > 300, f"the robot covers only {m.sum()} pixels"
    (y0, x0), (y1, x1) = (np.argwhere(m).mean(axis=0) for m in masks)
    assert np.hypot(x1 - x0, y1 - y0) > 20, "the robot is drawn in the same place at both times"
