"""Screenshots of a served page in headless Chromium, over the DevTools protocol.

``vkc-up view --screenshot`` and the viewer's browser test use :class:`HeadlessChromium`: it starts
Chromium headless with SwiftShader's software WebGL (``--use-angle=swiftshader``; no GPU needed),
in its own process group and a temporary profile, opens a page and captures PNG screenshots through
the DevTools websocket (the ``websockets`` package, which viser depends on). The browser is always
ended with its whole process group, and every wait is bounded.
"""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

from vkc_up.errors import VkcError

#: Where Chromium is looked for, in order (Debian's ``chromium`` package installs the first).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


class BrowserError(VkcError):
    """Chromium is missing, did not start, or did not answer in time."""


def find_chromium() -> str | None:
    """Path of a Chromium executable on ``PATH`` (``$VKC_CHROMIUM`` first), or None."""
    own = os.environ.get("VKC_CHROMIUM")
    if own:
        return own
    return next((p for p in map(shutil.which, CHROMIUM_NAMES) if p), None)


class HeadlessChromium:
    """One headless Chromium with one page.

    Args:
        width, height: window size in pixels.
        timeout: most seconds any single step (start, load, a command) may take.

    Raises:
        BrowserError: no Chromium found, or it does not start within ``timeout``.
    """

    def __init__(self, width: int = 1000, height: int = 700, timeout: float = 30.0) -> None:
        exe = find_chromium()
        if exe is None:
            raise BrowserError("no Chromium found (apt-get install chromium, or set VKC_CHROMIUM)")
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="vkc_chromium_")
        args = [exe, "--headless=new", "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--disable-background-networking", "--mute-audio",
                f"--window-size={width},{height}", f"--user-data-dir={self._profile}",
                "--remote-debugging-port=0", "about:blank"]
        self._proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True)
        self._ws = None
        self._id = 0
        #: URLs the page requested since :meth:`open` (seen while waiting for command answers).
        self.requests: list[str] = []
        try:
            self._connect()
        except BaseException:
            self.close()
            raise

    def _connect(self) -> None:
        from websockets.sync.client import connect

        port_file = Path(self._profile) / "DevToolsActivePort"
        deadline = time.monotonic() + self.timeout
        while not port_file.is_file() or not port_file.read_text().strip():
            if self._proc.poll() is not None:
                raise BrowserError(f"Chromium exited at start (status {self._proc.returncode})")
            if time.monotonic() > deadline:
                raise BrowserError(f"Chromium did not start within {self.timeout:g} s")
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=self.timeout) as r:
            pages = [p for p in json.load(r) if p.get("type") == "page"]
        if not pages:
            raise BrowserError("Chromium has no page to drive")
        self._ws = connect(pages[0]["webSocketDebuggerUrl"], max_size=None, open_timeout=self.timeout)

    def _call(self, method: str, **params) -> dict:
        self._id += 1
        self._ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        deadline = time.monotonic() + self.timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError(f"Chromium did not answer {method} within {self.timeout:g} s")
            try:
                msg = json.loads(self._ws.recv(timeout=left))
            except TimeoutError:
                continue
            if "method" in msg:  # an event: keep the page's requests
                if msg["method"] == "Network.requestWillBeSent":
                    self.requests.append(msg["params"]["request"]["url"])
                continue
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise BrowserError(f"Chromium: {method}: {msg['error'].get('message')}")
                return msg.get("result", {})

    def open(self, url: str) -> None:
        """Navigate to ``url`` and wait until its document has loaded (its scripts then keep
        drawing on their own)."""
        self._call("Network.enable")
        self.requests = []
        self._call("Page.navigate", url=url)
        deadline = time.monotonic() + self.timeout
        check = f"document.readyState === 'complete' && location.href === {json.dumps(url)}"
        while not self.evaluate(check):
            if time.monotonic() > deadline:
                raise BrowserError(f"{url} did not load within {self.timeout:g} s")
            time.sleep(0.1)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page."""
        return self._call("Runtime.evaluate", expression=expression, returnByValue=True).get("result", {}).get("value")

    def screenshot(self) -> np.ndarray:
        """The page as it is drawn now: RGB (H, W, 3) uint8."""
        from PIL import Image

        data = base64.b64decode(self._call("Page.captureScreenshot", format="png")["data"])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def settled_screenshot(self, min_wait: float = 1.0, still: float = 0.02) -> np.ndarray:
        """A screenshot once two taken 0.5 s apart (after ``min_wait`` s) differ in under ``still``
        of their pixels, or the last one when ``timeout`` runs out."""
        time.sleep(min_wait)
        deadline = time.monotonic() + self.timeout
        prev = self.screenshot()
        while time.monotonic() < deadline:
            time.sleep(0.5)
            img = self.screenshot()
            if img.shape == prev.shape and np.mean(np.any(img != prev, axis=2)) < still:
                return img
            prev = img
        return prev

    def close(self) -> None:
        """End Chromium's whole process group and remove its profile."""
        if self._ws is not None:
            try:
                self._ws.close()
            except Exception:
                pass
        if self._proc.poll() is None:
            try:
                os.killpg(self._proc.pid, signal.SIGTERM)
                self._proc.wait(timeout=5)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(self._proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self._proc.wait(timeout=5)
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
