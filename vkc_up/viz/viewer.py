"""Play a run's :class:`~vkc_up.viz.recording.Recording` in the browser with viser.

:class:`RecordingViewer` starts a `viser <https://viser.studio>`_ server on localhost: viser ships
its web client inside its wheel and serves it itself, so nothing is fetched from outside and the
page works offline. The scene holds every node of the recording with its own geometry (boxes,
cylinders, spheres, capsules and the embedded meshes), a floor grid, the base's path drawn on the
floor and a marker at every replay contact and failed action. The panel holds the controls —
time slider, play, speed, jump to an action or a marker — the current action and its status, and
two plots of the current action's robot joints against their limits: position as a fraction of the
joint's range (0 = lower, 1 = upper limit) and ``|velocity| / limit``.

viser is an optional dependency (``pip install -e ".[view]"``); :func:`require_viser` says so in
one line when it is missing.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from typing import TYPE_CHECKING

import numpy as np

from vkc_up.errors import VkcError

if TYPE_CHECKING:
    from vkc_up.viz.recording import Node, Recording

#: The line printed when viser is missing.
VIEW_HINT = 'the viewer needs viser: pip install -e ".[view]" (or pip install viser)'

#: Playback speeds offered, x real time.
SPEEDS = ("0.25", "0.5", "1", "2", "4", "8")


class ViewerError(VkcError):
    """The viewer cannot start (viser missing, port taken)."""


def require_viser():
    """The ``viser`` module; :class:`ViewerError` with :data:`VIEW_HINT` if it is not installed."""
    try:
        import viser
    except ImportError:
        raise ViewerError(VIEW_HINT) from None
    return viser


def _rgb(rgba) -> tuple[int, int, int]:
    """0..255 colour; pure white (a mesh whose colour is in a texture) a light grey, to be seen."""
    rgb = tuple(int(round(255 * float(c))) for c in rgba[:3])
    return (215, 215, 220) if rgb == (255, 255, 255) else rgb


def _wxyz(xyzw: np.ndarray) -> np.ndarray:
    return np.array([xyzw[3], xyzw[0], xyzw[1], xyzw[2]], float)


def shape_mesh(rec: Recording, node: Node):
    """The trimesh of a node drawn as a mesh (cylinders and capsules too: z-axis, as in URDF);
    None if its file cannot be read."""
    import trimesh

    if node.shape == "cylinder":
        return trimesh.creation.cylinder(radius=node.size[1], height=node.size[0], sections=24)
    if node.shape == "capsule":
        return trimesh.creation.capsule(radius=node.size[1], height=node.size[0])
    suffix, data = rec.meshes[node.mesh]
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=suffix.lstrip("."), force="mesh")
    except Exception:  # trimesh raises many types for a file it cannot read
        return None
    mesh.apply_scale(node.size)
    return mesh


@contextlib.contextmanager
def _interrupt_deferred():
    """Hold a Ctrl-C (SIGINT) back for the block, in the main thread; yields a list that holds a
    True if one came. viser starts a non-daemon server thread inside its constructor: an interrupt
    landing there would leave a server nobody can stop, and the process would never exit."""
    import signal

    hit: list[bool] = []
    if threading.current_thread() is not threading.main_thread():
        yield hit
        return
    old = signal.signal(signal.SIGINT, lambda *_: hit.append(True))
    try:
        yield hit
    finally:
        signal.signal(signal.SIGINT, old)


class RecordingViewer:
    """A viser server playing one recording (see the module docstring).

    Args:
        rec: the recording.
        host, port: where to serve (``127.0.0.1``: this machine only).
        start: trajectory time shown first, s.

    Raises:
        ViewerError: viser is missing or the port cannot be bound.
    """

    def __init__(self, rec: Recording, host: str = "127.0.0.1", port: int = 8080, start: float = 0.0) -> None:
        viser = require_viser()
        self.rec = rec
        self._lock = threading.Lock()
        self._shown = -1
        self._action = -1
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._play_loop, name="vkc-view-play", daemon=True)
        with _interrupt_deferred() as interrupted:
            try:
                with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: the command prints the URL
                    self.server = viser.ViserServer(host=host, port=port, verbose=False)
            except OSError as err:
                raise ViewerError(f"cannot serve on {host}:{port}: {err.strerror or err}") from None
            try:  # the server's thread keeps the process alive: stop it on any failure
                self.host, self.port = host, self.server.get_port()
                self.server.scene.set_up_direction("+z")
                self._build_scene()
                self._build_gui()
                self.seek(start)
                self._thread.start()
            except BaseException:
                self.close()
                raise
        if interrupted:
            self.close()
            raise KeyboardInterrupt

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    # ------------------------------------------------------------------ scene
    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.rec.poses[:, :, :3].reshape(-1, 3)
        p = p[np.isfinite(p).all(axis=1)]
        return (p.min(axis=0), p.max(axis=0)) if len(p) else (np.zeros(3), np.ones(3))

    def _build_scene(self) -> None:
        rec, scene = self.rec, self.server.scene
        lo, hi = self._bounds()
        c, ext = (lo + hi) / 2, float(max(hi[:2] - lo[:2])) + 2.0
        scene.add_grid("/floor", width=ext, height=ext, position=(float(c[0]), float(c[1]), 0.0),
                       plane_color=(235, 235, 228), plane_opacity=1.0, cell_size=0.5, section_size=1.0)
        self.handles = [self._add_node(f"/run/{k}", n) for k, n in enumerate(rec.nodes)]
        self._path("/base_path", np.arange(len(rec.t)), (150, 180, 230), 2.0)
        self.current_path = None
        for k, m in enumerate(rec.markers):
            color = (230, 40, 40) if m.kind == "failure" else (250, 150, 0)
            scene.add_icosphere(f"/markers/{k}", radius=0.06, color=color, position=m.position)
            scene.add_label(f"/markers/{k}/label", f"{m.kind} (action {m.action})", position=(0, 0, 0.1))
        cam = self.server.initial_camera
        cam.look_at = (float(c[0]), float(c[1]), 0.4)
        # from the (+x, +y) side, as the GIF's automatic camera (the arena's cabinet opens that way)
        cam.position = (float(c[0]) + 0.25 * ext, float(c[1]) + 0.45 * ext, 0.4 * ext)

    def _path(self, name: str, rows: np.ndarray, color, width: float):
        """The base's (x, y) path over the samples ``rows``, drawn just above the floor."""
        if len(rows) < 2:
            return None
        xy = self.rec.q[rows, :2].astype(float)
        pts = np.column_stack([xy, np.full(len(xy), 0.01)])
        return self.server.scene.add_line_segments(name, np.stack([pts[:-1], pts[1:]], axis=1),
                                                   colors=color, thickness=width,
                                                   thickness_units="screen")

    def _add_node(self, name: str, node: Node):
        scene, color = self.server.scene, _rgb(node.rgba)
        if node.shape == "box":
            return scene.add_box(name, color=color, dimensions=node.size)
        if node.shape == "sphere":
            return scene.add_icosphere(name, radius=node.size[0], color=color)
        mesh = shape_mesh(self.rec, node)
        if mesh is None:
            return None
        # one colour per shape, the URDF's (textures are not embedded in a recording)
        return scene.add_mesh_simple(name, np.asarray(mesh.vertices, np.float32),
                                     np.asarray(mesh.faces, np.uint32), color=color)

    # ------------------------------------------------------------------ panel
    def _build_gui(self) -> None:
        rec, gui = self.rec, self.server.gui
        outcome = "succeeded" if rec.success else f"FAILED: {rec.reason}"
        gui.add_markdown(f"**{rec.task}** — {len(rec.actions)} actions, {outcome}")
        self.label = gui.add_markdown("")
        step = 1.0 / max(1, len(rec.t) - 1) * rec.duration if len(rec.t) > 1 else 0.05
        self.slider = gui.add_slider("time (s)", min=0.0, max=max(rec.duration, step), step=step, initial_value=0.0)
        self.playing = gui.add_checkbox("play", initial_value=False)
        self.speed = gui.add_dropdown("speed (x)", SPEEDS, initial_value="1")
        labels = [f"{a.index}: {a.action}" + ("" if a.status == "ok" else f" [{a.status}]") for a in rec.actions]
        self.jump = gui.add_dropdown("jump to action", labels or ["(none)"])
        self.show_robot = gui.add_checkbox("show robot", initial_value=True)
        if rec.markers:
            self.marker = gui.add_dropdown("jump to marker", [f"{m.t:.2f} s {m.kind}: action {m.action}"
                                                            for m in rec.markers])
            self.marker.on_update(lambda _: self.seek(rec.markers[self._index(self.marker)].t))
        self.slider.on_update(lambda _: self._draw(self.slider.value))
        self.jump.on_update(lambda _: rec.actions and self.seek(rec.actions[self._index(self.jump)].t0))
        self.show_robot.on_update(lambda _: self.set_robot_visible(self.show_robot.value))
        self.plot_q = self.plot_v = None

    @staticmethod
    def _index(dropdown) -> int:
        return list(dropdown.options).index(dropdown.value)

    def _plots(self, index: int) -> None:
        """Position and velocity plots of the robot joints over action ``index`` (rebuilt per action)."""
        from viser import uplot

        rec = self.rec
        for h in (self.plot_q, self.plot_v):  # viser has no in-place series change: rebuild
            if h is not None:
                h.remove()
        rows = np.flatnonzero(rec.action == index)
        if self.current_path is not None:
            self.current_path.remove()
        self.current_path = self._path("/base_path_now", rows, (20, 60, 200), 5.0)
        if len(rows) < 2:
            self.plot_q = self.plot_v = None
            return
        t = rec.t[rows]
        span = rec.upper - rec.lower
        bounded = np.isfinite(span) & (span > 0)
        names = [n for n, b in zip(rec.joint_names, bounded) if b]
        fq = (rec.q[rows][:, bounded] - rec.lower[bounded]) / span[bounded]
        frac_q = [fq[:, j].astype(float) for j in range(fq.shape[1])]
        frac_v = [np.abs(rec.qd[rows][:, j]) / rec.velocity[j] for j in range(len(rec.joint_names))]
        palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                   "#7f7f7f", "#bcbd22", "#17becf"]

        def series(labels):
            return (uplot.Series(label="t (s)"),) + tuple(
                uplot.Series(label=n, stroke=palette[k % len(palette)], width=1.5) for k, n in enumerate(labels))

        limits = {"y": uplot.Scale(auto=False, range=(0.0, 1.05))}
        self.plot_q = self.server.gui.add_uplot(
            (t, *frac_q), series(names), title=f"action {index}: position in range (0 lower, 1 upper)",
            scales={"x": uplot.Scale(time=False), **limits}, aspect=1.4)
        self.plot_v = self.server.gui.add_uplot(
            (t, *frac_v), series(rec.joint_names), title=f"action {index}: |velocity| / limit",
            scales={"x": uplot.Scale(time=False), **limits}, aspect=1.4)

    # ------------------------------------------------------------------ state
    def seek(self, t: float) -> None:
        """Show the recording at time ``t`` (s)."""
        self.slider.value = float(np.clip(t, 0.0, self.rec.duration))
        self._draw(self.slider.value)

    def set_robot_visible(self, visible: bool) -> None:
        """Show or hide the robot's nodes (the objects it holds stay)."""
        with self._lock:
            self._shown = -1
        if self.show_robot.value != visible:
            self.show_robot.value = visible
        self._draw(self.slider.value)

    def _draw(self, t: float) -> None:
        rec = self.rec
        with self._lock:
            i = rec.sample_at(t)
            if i == self._shown:
                return
            prev = rec.poses[self._shown] if self._shown >= 0 else None
            self._shown = i
            robot = self.show_robot.value
            with self.server.atomic():
                for k, h in enumerate(self.handles):
                    if h is None:
                        continue
                    p = rec.poses[i, k]
                    if prev is not None and np.array_equal(p, prev[k], equal_nan=True):
                        continue
                    visible = bool(np.isfinite(p).all()) and (robot or rec.nodes[k].owner != "robot")
                    h.visible = visible
                    if visible:
                        h.position, h.wxyz = p[:3].astype(float), _wxyz(p[3:].astype(float))
            self._show_action(int(rec.action[i]), t)

    def _show_action(self, index: int, t: float) -> None:
        rec = self.rec
        span = next((a for a in rec.actions if a.index == index), None)
        if span is None:
            text = "start" if index == 0 else f"action {index}"
        else:
            status = span.status + (f": {span.reason}" if span.reason else "")
            text = f"**action {span.index}/{len(rec.actions)}** `{span.action}` — {status}"
        near = [m for m in rec.markers if abs(m.t - t) <= 0.5]
        if near:
            text += "\n\n" + "\n\n".join(f"⚠ {m.text}" for m in near)
        self.label.content = f"t = {t:.2f} s — {text}"
        if index != self._action:
            self._action = index
            self._plots(index)

    def _play_loop(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(0.05):
            now = time.monotonic()
            dt, last = now - last, now
            if not self.playing.value:
                continue
            t = self.slider.value + dt * float(self.speed.value)
            if t >= self.rec.duration:
                t = self.rec.duration
                self.playing.value = False
            self.seek(t)

    def close(self) -> None:
        """Stop playback and the server."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self.server.stop()
