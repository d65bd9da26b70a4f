"""How ``vkc-up`` ends on SIGINT, SIGTERM and SIGHUP: as a Ctrl-C, its cleanup run to the end, one exit status.

- :func:`termination_raises` (the CLI's ``main`` runs in it): SIGINT raises ``KeyboardInterrupt`` and
  SIGTERM and SIGHUP raise :class:`Terminated` (a ``KeyboardInterrupt``), so the cleanup a Ctrl-C runs
  (``finally`` blocks, temporary folders, the children ended) runs for all three. A second signal of
  the same kind during that cleanup has the action it had before (SIGTERM, SIGHUP: the process ends at
  once, its children still through their parent-death signal).
- :func:`signals_deferred`: a signal arriving within the block is acted on when the block ends, so a
  step that must not stop half-way (a run's files moved into place, a temporary folder made and
  recorded for removal) finishes first.
- While the handlers are installed, every import that runs a module's code is deferred the same way:
  libraries wrap optional imports in ``except BaseException`` (trimesh, which yourdfpy imports) or
  turn what is raised into an ``ImportError`` (numpy's C import under ``import pybullet``), which
  would swallow the interruption (the run goes on as if no signal came) or end the run with a
  traceback; and an exception raised inside importlib's own bookkeeping (its module locks, written in
  Python) can break the import system. A signal during start-up is so acted on once the modules it
  was loading are loaded.
- A signal arriving inside a finaliser (``__del__``, a garbage-collector callback) or inside importlib's
  own code is acted on a millisecond later, when that code is done (an exception raised there would
  be printed as "Exception ignored" and lost, or break the import system).
- ``at_exit=True`` (the ``vkc-up`` program, :func:`vkc_up.cli.entry`): when the command is over, the
  three signals are ignored for the rest of the process instead of getting their default actions
  back, so the exit cleanup (``atexit``: ending the children, removing their folders) runs to its
  end and the exit status is the one the command returned; a default action there would kill the
  process half-way through that cleanup.
"""

from __future__ import annotations

import builtins
import gc
import signal
import sys
import threading
from contextlib import contextmanager
from typing import Iterator

#: the signals that end a run: raised as an interruption, deferred by :func:`signals_deferred`
TERMINATION_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Terminated(KeyboardInterrupt):
    """The process received SIGTERM or SIGHUP (``signal_number``); raised like a Ctrl-C so the same
    cleanup runs."""

    def __init__(self, signal_number: int) -> None:
        super().__init__(signal.Signals(signal_number).name)
        self.signal_number = signal_number


class _State:
    """The handlers' state (main thread only)."""

    def __init__(self) -> None:
        #: signal -> the handler it had before :func:`termination_raises` installed its own
        self.previous: dict[int, object] = {}
        #: how many :func:`signals_deferred` blocks are open
        self.depth = 0
        #: the first signal that arrived within them
        self.pending: int | None = None


_state = _State()
_real_import = builtins.__import__


def _act(signum: int) -> None:
    previous = _state.previous.get(signum)
    if previous is not None:  # a second signal of this kind has the action it had before
        signal.signal(signum, previous)
    raise KeyboardInterrupt if signum == signal.SIGINT else Terminated(signum)


def unsafe_to_raise(frame) -> bool:
    """Whether an exception raised at ``frame`` would be lost or break the interpreter's state: inside
    importlib's own code (its module locks and their weak-reference callbacks: an import by
    ``importlib.import_module`` is not deferred), a ``__del__`` or a garbage-collector callback (an
    exception there is printed as "Exception ignored" and lost)."""
    if frame is not None and frame.f_code.co_filename.startswith("<frozen importlib"):
        return True
    callbacks = {getattr(cb, "__code__", None) for cb in gc.callbacks}
    depth = 0
    while frame is not None and depth < 50:
        if frame.f_code.co_name == "__del__" or frame.f_code in callbacks:
            return True
        frame, depth = frame.f_back, depth + 1
    return False


def _retry_soon(signum: int) -> None:
    """Send ``signum`` to the main thread again in 1 ms (the code it arrived in will be done)."""
    timer = threading.Timer(1e-3, signal.pthread_kill, (threading.main_thread().ident, signum))
    timer.daemon = True
    timer.start()


def _on_signal(signum: int, frame) -> None:
    if _state.depth:
        if _state.pending is None:
            _state.pending = signum
        return
    if unsafe_to_raise(frame):
        _retry_soon(signum)
        return
    _state.pending = None
    _act(signum)


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Within the block, SIGINT, SIGTERM and SIGHUP are acted on when it ends (in the main thread; in
    another thread the block is plain). They are also blocked in the thread (``pthread_sigmask``), which
    defers them where :func:`termination_raises` is not in force (a program using vkc_up as a library)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state.depth += 1  # before the mask: a signal the handler takes in between is only noted
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, TERMINATION_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # one blocked meanwhile reaches the handler here
        signum = None
        if _state.depth == 1:  # taken while still deferred: one arriving from here on is acted on at once
            signum, _state.pending = _state.pending, None
        _state.depth -= 1
        if signum is not None:
            _act(signum)


def _loaded(module, fromlist) -> bool:
    """Whether an import of ``module`` (``None``: not in ``sys.modules``) with ``fromlist`` runs no code
    of a module: loaded, not still initialising, the names asked for there already."""
    if module is None or getattr(getattr(module, "__spec__", None), "_initializing", False):
        return False
    return all(f in module.__dict__ or f == "*" for f in fromlist or ())


def _deferring_import(name, globals=None, locals=None, fromlist=(), level=0):
    """``__import__``, deferring the termination signals while it runs a module's code (see the module
    docstring); an import of what is loaded already, the common case, goes straight through."""
    if level == 0 and _loaded(sys.modules.get(name), fromlist):
        return _real_import(name, globals, locals, fromlist, level)
    with signals_deferred():
        return _real_import(name, globals, locals, fromlist, level)


def _own_handler_applies(sig: int) -> bool:
    # ours replaces only the interpreter's defaults: an ignored SIGINT (a background job) stays
    # ignored, and a caller's own handler stays
    default = signal.default_int_handler if sig == signal.SIGINT else signal.SIG_DFL
    return signal.getsignal(sig) is default


@contextmanager
def termination_raises(*, at_exit: bool = False) -> Iterator[None]:
    """Within the block the termination signals raise (see the module docstring); imports are deferred.

    After it, the previous handlers are back (a caller calling the CLI's ``main`` in-process keeps its
    own handling), or with ``at_exit`` the signals are ignored: the process is about to exit.
    Outside the main thread (where signals cannot be handled) the block is plain.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.getsignal(sig) for sig in TERMINATION_SIGNALS if _own_handler_applies(sig)}
    _state.previous = previous
    for sig in previous:
        signal.signal(sig, _on_signal)
    import_before = builtins.__import__
    builtins.__import__ = _deferring_import
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_IGN if at_exit else handler)
        builtins.__import__ = import_before
        _state.previous, _state.pending = {}, None
