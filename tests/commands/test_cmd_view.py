"""``vkc-up view``: every bad input is one line and exit 2 (the served page itself is tested in a
browser by tests/viz/test_viewer_browser.py)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from vkc_up.cli import main


def _error(argv, capsys) -> str:
    code = main(argv)
    _, err = capsys.readouterr()
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.startswith("vkc-up view: error:")]
    assert len(lines) == 1, err
    return lines[0]


def test_a_folder_without_a_recording(tmp_path, capsys):
    assert "no recording at" in _error(["view", str(tmp_path)], capsys)


def test_a_file_that_is_not_a_recording(tmp_path, capsys):
    text = tmp_path / "recording.npz"
    text.write_text("not a recording")
    assert "is not a vkc_up recording" in _error(["view", str(tmp_path)], capsys)
    np.savez(text, a=np.zeros(3))  # an .npz, but not ours
    assert "is not a vkc_up recording" in _error(["view", str(text)], capsys)


def test_without_viser_the_line_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "viser", None)  # import viser now raises ImportError
    assert 'pip install -e ".[view]"' in _error(["view", str(tmp_path)], capsys)


def test_a_bad_port(capsys):
    with pytest.raises(SystemExit) as e:
        main(["view", "out", "--port", "70000"])
    assert e.value.code == 2


def test_a_bad_time(capsys):
    with pytest.raises(SystemExit) as e:
        main(["view", "out", "--time", "nan"])
    assert e.value.code == 2


@pytest.mark.slow
def test_serves_until_ctrl_c(tmp_path):
    """The command prints its URL, the URL serves viser's page, and Ctrl-C ends the process."""
    import signal
    import subprocess
    import threading
    import urllib.request

    from cli_process import default_signal_actions
    from tests.viz.conftest import drive
    from vkc_up.scene.generators import drawer
    from vkc_up.motion.session import MotionSession
    from vkc_up.viz.recording import RunRecorder

    pytest.importorskip("viser")
    with MotionSession(drawer()) as s:
        traj, limits = drive(s)
        rec = RunRecorder(s, limits)
        rec.trajectory(traj, 1, "(drive)")
        rec.finish([(1, "(drive)", "ok", "")], True, "").write(tmp_path / "recording.npz")
    # SIGINT's default action, as a terminal gives it (a run of the tests in the background has it ignored)
    proc = subprocess.Popen([sys.executable, "-m", "vkc_up.cli", "view", str(tmp_path), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_signal_actions)
    watchdog = threading.Timer(90.0, proc.kill)  # a hung start fails the test, never hangs it
    watchdog.start()
    try:
        line = proc.stdout.readline()  # the command prints its first line once it serves
        assert line.startswith("viewing drawer"), line + proc.stderr.read()
        url = line.split(" at ")[1].split()[0]
        with urllib.request.urlopen(url, timeout=30) as r:
            assert r.status == 200 and b"<html" in r.read(2000)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        watchdog.cancel()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
