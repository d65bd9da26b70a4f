"""``vkc-up`` as a real child process, with what it leaves behind: processes and temporary files.

A run started by :func:`start` gets a private temporary folder (``TMPDIR``), which every process it
starts inherits in its environment; so :func:`processes_of` finds the run's descendants even after
their parent died and they were re-parented to init (an orphan), and "no temporary file left" is
exact while other processes use ``/tmp``. Shared by the regression tests of interrupted runs
(``tests/commands/test_cli_signals.py``) and the fuzz family of signals (``tests/fuzz``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def default_signal_actions() -> None:
    """In a child about to start (``preexec_fn``): SIGINT and SIGHUP to their default actions. A command
    started in the background by a shell inherits SIGINT ignored, and one under `nohup` SIGHUP ignored
    (which vkc-up then keeps ignoring, as nohup asks); these tests send both, as a terminal would."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGHUP, signal.SIG_DFL)


def start(args: list[str], tmpdir: Path, cwd: Path, *, memory_limit_bytes: int | None = None,
          stdout=subprocess.PIPE) -> subprocess.Popen:
    """Start ``vkc-up ARGS`` with ``TMPDIR=tmpdir`` in ``cwd`` (optionally under ``ulimit -v``)."""
    tmpdir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, TMPDIR=str(tmpdir), PYTHONUNBUFFERED="1")

    def limit() -> None:
        import resource

        default_signal_actions()
        if memory_limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_AS, (memory_limit_bytes, memory_limit_bytes))

    return subprocess.Popen([sys.executable, "-m", "vkc_up.cli", *args], cwd=cwd, env=env,
                            stdout=stdout, stderr=subprocess.PIPE, text=True, preexec_fn=limit)


def wait_for_handlers(proc: subprocess.Popen, timeout_s: float = 30.0) -> None:
    """Wait until ``vkc-up`` has installed its SIGTERM handler (``SigCgt`` in ``/proc/PID/status``):
    before that, Python's start-up is running and the signal has its default action."""
    bit = 1 << (signal.SIGTERM - 1)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and proc.poll() is None:
        try:
            with open(f"/proc/{proc.pid}/status") as fh:
                caught = next(int(ln.split()[1], 16) for ln in fh if ln.startswith("SigCgt:"))
        except (OSError, StopIteration):
            return
        if caught & bit:
            return
        time.sleep(0.005)


def processes_of(tmpdir: Path) -> dict[int, str]:
    """``{pid: command line}`` of every live process whose environment names ``tmpdir`` as TMPDIR."""
    marker = f"TMPDIR={tmpdir}".encode()
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as fh:
                env = fh.read().split(b"\0")
            with open(f"/proc/{entry}/stat", "rb") as fh:
                state = fh.read().rsplit(b")", 1)[1].split()[0]
            with open(f"/proc/{entry}/cmdline", "rb") as fh:
                cmd = fh.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # gone meanwhile, or not ours to read
            continue
        if marker in env and state != b"Z":  # a zombie is dead already (its parent reaps it)
            found[int(entry)] = cmd
    return found


def wait_for_child(proc: subprocess.Popen, tmpdir: Path, name: str, timeout_s: float = 60.0) -> int:
    """Wait until a descendant of ``proc`` whose command line contains ``name`` runs; its pid."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        for pid, cmd in processes_of(tmpdir).items():
            if pid != proc.pid and name in cmd:
                return pid
        if proc.poll() is not None:
            raise AssertionError(f"vkc-up exited ({proc.returncode}) before starting {name}: {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError(f"no {name} process started within {timeout_s} s")


def wait_gone(tmpdir: Path, timeout_s: float = 10.0) -> dict[int, str]:
    """Wait until no process of the run is left; returns those still there after ``timeout_s``."""
    end = time.monotonic() + timeout_s
    left = processes_of(tmpdir)
    while left and time.monotonic() < end:
        time.sleep(0.05)
        left = processes_of(tmpdir)
    return left


def kill_all(tmpdir: Path) -> None:
    """SIGKILL whatever the run left (so a failing test leaves no load behind)."""
    for pid in processes_of(tmpdir):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def temp_left(tmpdir: Path) -> list[str]:
    """The entries left in the run's temporary folder."""
    return sorted(os.listdir(tmpdir)) if tmpdir.is_dir() else []
