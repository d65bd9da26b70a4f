"""Offscreen rendering of a PyBullet scene into a captioned animation (GIF or MP4).

PyBullet's TinyRenderer works in DIRECT mode (no screen, no GPU). Each frame is rendered with
``getCameraImage``, a caption (the current action) is drawn in a band along the top with Pillow, and
the frames are written with Pillow (GIF) or imageio (MP4). Files are written to a temporary name beside the target and moved
into place, so an interrupted render never leaves a half-written animation.

TinyRenderer draws on the CPU, so the cost of an animation grows with its number of frames; callers
bound that number (the pipeline renders at most a fixed count per action).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pybullet as pb

from vkc_up.atomic_io import atomic_target
from vkc_up.errors import VkcError


class RenderError(VkcError):
    """A frame cannot be rendered or an animation cannot be written."""


@dataclass
class CameraOptions:
    """A look-at camera orbiting a target point.

    Attributes:
        width, height: image size in pixels.
        target: world point the camera looks at (m).
        distance: camera distance from the target (m).
        yaw, pitch: camera orientation about the target (degrees, PyBullet's convention).
        fov: vertical field of view (degrees).
        caption_height: height of the caption band in pixels (0 = no band).
    """

    width: int = 480
    height: int = 360
    target: tuple[float, float, float] = (0.0, 0.0, 0.5)
    distance: float = 6.0
    yaw: float = 45.0
    pitch: float = -40.0
    fov: float = 60.0
    caption_height: int = 22

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16:
            raise RenderError(f"camera image must be at least 16x16 pixels, got {self.width}x{self.height}")
        if not self.distance > 0:
            raise RenderError(f"camera distance must be > 0, got {self.distance}")


def render_frame(client_id: int, camera: CameraOptions) -> np.ndarray:
    """Render one RGB frame (H, W, 3, uint8) of the PyBullet client ``client_id``."""
    view = pb.computeViewMatrixFromYawPitchRoll(
        list(camera.target), camera.distance, camera.yaw, camera.pitch, 0.0, 2,
        physicsClientId=client_id)
    proj = pb.computeProjectionMatrixFOV(camera.fov, camera.width / camera.height, 0.05, 50.0,
                                         physicsClientId=client_id)
    try:
        w, h, rgba, _, _ = pb.getCameraImage(camera.width, camera.height, view, proj,
                                             renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=client_id)
    except pb.error as err:
        raise RenderError(f"PyBullet could not render a frame: {err}") from None
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (h, w, 4))[:, :, :3].copy()


def add_caption(frame: np.ndarray, text: str, band: int = 22) -> np.ndarray:
    """Return ``frame`` with ``text`` written in a dark band along its top edge."""
    from PIL import Image, ImageDraw

    if band <= 0 or not text:
        return frame
    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, img.width, band], fill=(20, 20, 20))
    size = max(8, band - 8)
    draw.text((6, (band - size) // 2), text, fill=(255, 255, 255), font=_caption_font(size))
    return np.asarray(img)


def _caption_font(size: int):
    """Pillow's built-in font at ``size`` px (scalable since Pillow 10.1), else its fixed 11 px bitmap."""
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


class AnimationRecorder:
    """Collects captioned frames of a PyBullet client and writes them as one animation.

    Args:
        client_id: the PyBullet client to render.
        camera: camera options.
    """

    def __init__(self, client_id: int, camera: CameraOptions | None = None) -> None:
        self.client_id = client_id
        self.camera = camera or CameraOptions()
        self.frames: list[np.ndarray] = []
        self._picture: np.ndarray | None = None  # the last frame rendered, without its caption

    def capture(self, caption: str = "") -> None:
        """Render the scene as it is now and append the frame with ``caption``."""
        self._picture = render_frame(self.client_id, self.camera)
        self.frames.append(add_caption(self._picture, caption, self.camera.caption_height))

    def recaption(self, caption: str) -> bool:
        """Append the last rendered picture again with ``caption`` (for a scene that has not changed
        since); False, and nothing appended, when nothing has been rendered yet."""
        if self._picture is None:
            return False
        self.frames.append(add_caption(self._picture, caption, self.camera.caption_height))
        return True

    def write(self, path: str | os.PathLike, fps: float = 10.0) -> Path:
        """Write the collected frames to ``path`` (``.gif`` or ``.mp4``); returns the path."""
        return write_animation(self.frames, path, fps)


def _held(frames: Sequence[np.ndarray], frame_ms: float) -> tuple[list[np.ndarray], list[float]]:
    """Runs of identical consecutive frames merged: (distinct frames, each one's duration in ms)."""
    shown: list[np.ndarray] = []
    durations: list[float] = []
    for f in frames:
        if shown and (f is shown[-1] or np.array_equal(f, shown[-1])):
            durations[-1] += frame_ms
        else:
            shown.append(f)
            durations.append(frame_ms)
    return shown, durations


#: most frames the GIF's one palette is drawn from (evenly spread over the animation)
PALETTE_SAMPLES = 12


def _write_gif(path: Path, frames: Sequence[np.ndarray], durations_ms: Sequence[float]) -> None:
    """Frames as a looping GIF with one palette for all of them.

    The palette (255 colours, octree) is drawn from up to :data:`PALETTE_SAMPLES` frames spread over
    the animation and every frame is mapped onto it without dithering: a rendered scene has few
    colours, and a median-cut palette per frame (Pillow's default for RGB frames) cost most of the
    GIF's writing time for no visible difference.
    """
    from PIL import Image

    step = max(1, math.ceil(len(frames) / PALETTE_SAMPLES))
    sample = Image.fromarray(np.concatenate(list(frames[::step]), axis=0))
    palette = sample.quantize(255, method=Image.Quantize.FASTOCTREE)
    images = [Image.fromarray(np.asarray(f, np.uint8)).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=[round(d) for d in durations_ms], loop=0, optimize=False)


def write_animation(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float = 10.0) -> Path:
    """Write frames as a GIF (any imageio) or MP4 (needs imageio-ffmpeg), atomically.

    Raises:
        RenderError: no frames, a bad frame rate, an unknown suffix, or the file cannot be written.
    """
    path = Path(path)
    if not frames:
        raise RenderError(f"no frames to write to {path}")
    if not fps > 0:
        raise RenderError(f"frame rate must be > 0, got {fps}")
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise RenderError(f"animation {path}: unknown format {suffix!r}; use .gif or .mp4")
    try:
        with atomic_target(path) as tmp:
            if suffix == ".gif":
                # a run of identical frames (a held picture) is one GIF frame shown that much longer
                shown, durations = _held(frames, 1000.0 / fps)
                _write_gif(tmp, shown, durations)
            else:
                import imageio.v2 as imageio

                imageio.mimsave(tmp, list(frames), fps=fps)
    except (OSError, ValueError, RuntimeError) as err:
        raise RenderError(f"cannot write animation {path}: {err}") from None
    return path
