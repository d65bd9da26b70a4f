"""Child processes that end with the process that started them, on every exit path.

Every helper process vkc_up starts (the LAPKT worker, Fast Downward's search binary) goes through
:func:`spawn`, which starts it

- in a process group of its own, so that ending the group also ends anything the child started, and
  a Ctrl-C at the terminal (sent to the foreground group) reaches the parent alone, which then ends
  its children in order;
- with the Linux parent-death signal (``prctl(PR_SET_PDEATHSIG, SIGKILL)``, set in the child between
  ``fork`` and ``exec``), so that the kernel kills the child when the parent dies however it dies
  (SIGKILL, a crash in C code): no cleanup code of the parent has to run for that. The signal fires
  when the *thread* that forked exits; vkc_up starts its children from the thread that then waits
  for them (the pool of LAPKT workers from the main thread);
- under an address-space limit (``RLIMIT_AS``), lowered to the parent's own hard limit when that is
  smaller (a ``ulimit -v`` below the request is kept, not an error at start-up);
- registered, so that :func:`end_all` (run at interpreter exit, and by the CLI after a signal) kills
  every group still running.

The CLI turns SIGTERM and SIGHUP into an interruption like a Ctrl-C (:mod:`vkc_up.termination`), so the
cleanup a Ctrl-C runs (``finally`` blocks, temporary folders, killing the children) runs for them too.
A child starts with no signal blocked, whatever the thread that started it had blocked meanwhile.
"""

from __future__ import annotations

import atexit
import os
import signal
import subprocess
import sys
import threading
import weakref
from typing import Any

#: ``PR_SET_PDEATHSIG`` of ``<linux/prctl.h>``.
_PR_SET_PDEATHSIG = 1

_live: weakref.WeakSet[subprocess.Popen] = weakref.WeakSet()
_lock = threading.Lock()


def _libc_prctl():
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # pragma: no cover - no libc symbol
        return None


_PRCTL = _libc_prctl()  # looked up here: the child between fork and exec must not import or load


def _address_space_limit(limit_mb: int) -> int | None:
    """The ``RLIMIT_AS`` (bytes) to give a child asking for ``limit_mb`` (0: no limit of its own)."""
    import resource

    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    want = limit_mb << 20 if limit_mb > 0 else resource.RLIM_INFINITY
    if hard != resource.RLIM_INFINITY and (want == resource.RLIM_INFINITY or want > hard):
        want = hard
    return None if want == resource.RLIM_INFINITY else want


def _child_setup(parent_pid: int, limit_bytes: int | None):
    import resource

    def setup() -> None:  # runs in the child between fork and exec: no imports, no allocation-heavy work
        if _PRCTL is not None:
            _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
            if os.getppid() != parent_pid:  # the parent died before the signal was armed
                os._exit(1)
        if limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))
        # the mask survives exec: a child started within signals_deferred would otherwise keep
        # SIGINT, SIGTERM and SIGHUP blocked for its whole life
        signal.pthread_sigmask(signal.SIG_SETMASK, ())

    return setup


def spawn(cmd: list[str], *, memory_limit_mb: int = 0, **popen: Any) -> subprocess.Popen:
    """Start ``cmd`` as a child that ends with this process (see the module docstring).

    Args:
        cmd: the command line.
        memory_limit_mb: the child's address-space limit, MiB (``0``: none beyond this process's own).
        **popen: further :class:`subprocess.Popen` arguments (not ``preexec_fn`` or
            ``start_new_session``, which this sets).
    """
    setup = _child_setup(os.getpid(), _address_space_limit(memory_limit_mb))
    proc = subprocess.Popen(cmd, preexec_fn=setup, start_new_session=True, **popen)
    proc.vkc_owner_pid = os.getpid()  # type: ignore[attr-defined]  # a forked copy never ends them
    with _lock:
        _live.add(proc)
    return proc


def end(proc: subprocess.Popen, timeout_s: float = 10.0) -> int | None:
    """Kill ``proc``'s process group (if still running) and reap ``proc``; returns its exit code."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            proc.kill()
    try:
        code = proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:  # pragma: no cover - a SIGKILLed child in uninterruptible I/O
        code = None
    with _lock:
        _live.discard(proc)
    return code


def end_all() -> None:
    """Kill every child started by :func:`spawn` in this process that still runs."""
    if not _live:
        return
    with _lock:
        procs = [p for p in _live if getattr(p, "vkc_owner_pid", None) == os.getpid() and p.poll() is None]
    for proc in procs:
        end(proc)


atexit.register(end_all)
