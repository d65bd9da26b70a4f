"""``vkc-up view OUT``: play a run's recording in the browser (viser, offline, on localhost).

``OUT`` is a run's output folder (its ``recording.npz``, which ``vkc-up demo`` writes) or a
recording file. The command serves the viewer, prints its URL (viser takes the next free port when
``--port`` is taken) and runs until interrupted (Ctrl-C).

Examples::

    vkc-up demo && vkc-up view out/demo-arena
    vkc-up view out/demo-arena --port 8090 --time 12.5
    vkc-up view out/demo-arena --time 20 --screenshot arena.png   # headless Chromium, then exit

Exit status: 0 stopped with Ctrl-C; 2 bad input (one line): no recording there, not a recording,
viser not installed (``pip install -e ".[view]"``), no Chromium for ``--screenshot``.
"""

from __future__ import annotations

import argparse
import sys

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "play a run's recording in the browser: 3D replay, timeline, actions, joint plots"


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text[:40]!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port is 0..65535 (0: any free port), got {text[:40]}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text[:40]!r}") from None
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text[:40]}")
    return value


def recording_path(out: str):
    """The recording a ``vkc-up view`` argument names: the file, or ``recording.npz`` in the folder."""
    from pathlib import Path

    from vkc_up.pipeline import RecordStage
    from vkc_up.viz.recording import RecordingError

    path = Path(out)
    if path.is_dir():
        path = path / RecordStage.recording
    if not path.is_file():
        raise RecordingError(f"no recording at {path} (vkc-up demo writes one into its output folder)")
    return path


def run(args: argparse.Namespace) -> int:
    import time

    from vkc_up.viz.recording import read_recording
    from vkc_up.viz.viewer import RecordingViewer, require_viser

    require_viser()  # the hint before reading anything
    rec = read_recording(recording_path(args.out))
    viewer = RecordingViewer(rec, host=args.host, port=args.port, start=args.time)
    if args.screenshot:
        try:
            return _screenshot(viewer, args.screenshot)
        finally:
            viewer.close()
    print(f"viewing {rec.task} ({rec.duration:.1f} s, {len(rec.actions)} actions) at {viewer.url}  "
          "(Ctrl-C to stop)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 0
    finally:
        viewer.close()


def _screenshot(viewer, path: str) -> int:
    from PIL import Image

    from vkc_up.atomic_io import atomic_target
    from vkc_up.viz.browser import HeadlessChromium

    with HeadlessChromium(1000, 700, timeout=60.0) as browser:
        browser.open(viewer.url)
        # the client's notices (software WebGL in headless Chromium) would cover the scene
        browser.evaluate("document.head.insertAdjacentHTML('beforeend', "
                         "'<style>.mantine-Notifications-root{display:none!important}</style>')")
        img = browser.settled_screenshot(min_wait=2.0)
    with atomic_target(path) as tmp:
        Image.fromarray(img).save(tmp, format="PNG", optimize=True)
    print(f"wrote {path}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("view", help=HELP, description=__doc__.split("\n\n")[0].replace("``", ""),
                              epilog="Exit status 0 stopped, 2 bad input.")
    p.add_argument("out", metavar="OUT", help="a run's output folder (its recording.npz) or a recording file")
    p.add_argument("--port", type=_port, default=8080, help="port to serve on (default 8080; 0: any free)")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine)")
    p.add_argument("--time", type=_seconds, default=0.0, metavar="SEC", help="trajectory time shown first (default 0)")
    p.add_argument("--screenshot", default=None, metavar="PNG",
                   help="instead of serving: draw the page at --time in headless Chromium, save it, exit")
    p.set_defaults(func=run)
