"""Crash and timeout isolation for LAPKT: a pool of persistent worker processes.

LAPKT segfaults on inputs it does not expect and has no time limit of its own, so its searches never
run in the caller's interpreter. A :class:`LapktWorker` is one child process running
:mod:`vkc_up.planners.lapkt_worker` as a script; it is started once (paid by the first solve) and
reused, so a solve costs one pipe round trip on top of the search. If the child dies (a signal, e.g. SIGSEGV) the solve raises :class:`LapktCrashed`; if it
overruns its time limit it is killed and the solve raises :class:`LapktTimeout`. Either way the
broken worker is discarded and its temporary folder removed; the next solve starts a fresh one.

A task can also be handed over in pieces while the caller is still grounding it
(:class:`StreamedTask`): the worker feeds each chunk of actions to LAPKT as it arrives, on the other
core, so that by the time grounding ends little loading is left. The frames are kept, so a crash of a
reused worker is replayed in a fresh one.

Each worker owns a private temporary folder (LAPKT's log, plan and captured output go there); it is
removed when the worker is closed, killed, or the interpreter exits. Workers are pooled per process
(one per concurrent caller thread); a pool inherited through ``fork`` is discarded, never shared.
"""

from __future__ import annotations

import atexit
import os
import pickle
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from typing import Any

from vkc_up import child_processes
from vkc_up.termination import signals_deferred

WORKER_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lapkt_worker.py")


class LapktCrashed(RuntimeError):
    """The LAPKT worker process died while solving (``signal`` is the signal number, if any)."""

    def __init__(self, message: str, signal_number: int | None = None) -> None:
        super().__init__(message)
        self.signal_number = signal_number


class LapktTimeout(RuntimeError):
    """The LAPKT worker overran its time limit and was killed."""


@dataclass(frozen=True)
class WorkerOptions:
    """Options of a LAPKT worker process.

    Attributes:
        memory_limit_mb: address-space limit of the child (``RLIMIT_AS``), so that an exploding
            breadth-first search ends with an error row instead of swapping the machine; ``0`` means
            no limit; a smaller limit of this process (``ulimit -v``) is kept. Default 4096.
        max_requests: the child is restarted after this many solves to bound LAPKT's leaks. Default 500.
        start_timeout_s: how long to wait for a new child to report ready. Default 60.
        huge_pages: let the child's ``malloc`` ask for transparent huge pages (glibc's
            ``glibc.malloc.hugetlb=1`` tunable; ignored where unsupported). LAPKT's set-up walks a bit set
            of every action once per atom (``compute_edeletes``: |F| x |A| tests, 37 M at m = 64), which
            is bound by TLB misses on 4 KiB pages; with huge pages it costs about a fifth less CPU.
            Default True.
    """

    memory_limit_mb: int = 4096
    max_requests: int = 500
    start_timeout_s: float = 60.0
    huge_pages: bool = True


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


#: every worker of this process not yet killed, idle or in use: all are ended at exit (an interrupted
#: solve never releases its worker, and its temporary folder must go too)
_STARTED: set[LapktWorker] = set()


class LapktWorker:
    """One persistent LAPKT child process and its temporary folder."""

    def __init__(self, options: WorkerOptions | None = None) -> None:
        self.options = options or WorkerOptions()
        self.owner_pid = os.getpid()
        self.requests = 0
        env = None
        if self.options.huge_pages:
            env = dict(os.environ)
            tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":") if t]
            if not any(t.startswith("glibc.malloc.hugetlb=") for t in tunables):
                tunables.append("glibc.malloc.hugetlb=1")
            env["GLIBC_TUNABLES"] = ":".join(tunables)
        # the folder made, the child started and both recorded for the exit cleanup as one step: a
        # signal meanwhile is acted on after it, when close_all will find them
        with signals_deferred():
            self.tmpdir = tempfile.mkdtemp(prefix="vkc_up_lapkt_")
            try:
                self.proc = child_processes.spawn(
                    [sys.executable, "-u", WORKER_SCRIPT],
                    memory_limit_mb=self.options.memory_limit_mb,
                    env=env,
                    stdin=subprocess.PIPE,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL,
                    close_fds=True,
                    cwd=self.tmpdir,
                )
            except BaseException:
                shutil.rmtree(self.tmpdir, ignore_errors=True)
                raise
            _STARTED.add(self)
        self._ready = False  # the child reports ready once lapkt is imported (see ensure_ready)
        #: planner kind -> (atoms, actions) of the first task of that kind this child solved (see fits)
        self.sized: dict[str, tuple[int, int]] = {}

    def fits(self, kinds, n_atoms: int, n_actions: int) -> bool:
        """Whether this child can safely solve a task of this size with planners of these kinds.

        LAPKT keeps scratch sets in function-level ``static`` variables sized by the *first* task that
        reaches them (``BFWS_2H::rp_fl_achieved``: |F| bits, for ``bfws``; ``Serialized_Search``: |A|
        bits, for ``siw``) and never resizes them: a later, larger task in the same process reads and
        writes past their end, which corrupts the heap (the crashes of reused workers) and perturbs the
        search (node counts that depended on what the worker had solved before). So a child only takes
        tasks no larger than the first one of each such kind it solved; the worker's start-up task sizes
        the ``bfws`` one for :data:`~vkc_up.planners.lapkt_worker.WARM_UP_ATOMS` atoms (IW and BrFS keep
        no such state).
        """
        for kind in kinds:
            size = self.sized.get(kind)
            if size is None:
                continue
            if (kind == "bfws" and n_atoms > size[0]) or (kind == "siw" and n_actions > size[1]):
                return False
        return True

    def note_solved(self, kinds, n_atoms: int, n_actions: int) -> None:
        """Record the sizes LAPKT's static scratch sets now have (see :meth:`fits`)."""
        for kind in kinds:
            self.sized.setdefault(kind, (n_atoms, n_actions))

    def poll_ready(self) -> bool:
        """Whether the child has reported ready, without waiting (reads the handshake if it is there)."""
        if self._ready:
            return True
        assert self.proc.stdout is not None
        ready, _, _ = select.select([self.proc.stdout.fileno()], [], [], 0)
        if ready:
            self.ensure_ready()
        return self._ready

    def ensure_ready(self) -> None:
        """Wait for the child's start-up handshake (started in ``__init__``, so a caller can ground
        its task while the child boots).

        Raises:
            LapktCrashed: the child did not start.
        """
        if self._ready:
            return
        try:
            hello = self._receive(self.options.start_timeout_s)
        except (LapktCrashed, LapktTimeout) as exc:
            self.kill()
            raise LapktCrashed(f"the LAPKT worker failed to start: {exc}") from None
        if not hello.get("ready"):
            self.kill()
            raise LapktCrashed(f"the LAPKT worker failed to start: {hello.get('error', hello)}")
        for kind, size in hello.get("sized", {}).items():  # sized by the worker's start-up task
            self.sized.setdefault(kind, tuple(size))
        self._ready = True

    # -- protocol -------------------------------------------------------------------------------

    def _send(self, obj: Any) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        assert self.proc.stdin is not None
        self.proc.stdin.write(struct.pack(">I", len(data)) + data)
        self.proc.stdin.flush()

    def _read_exact(self, n: int, deadline: float | None) -> bytes:
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        chunks = []
        while n:
            if deadline is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise LapktTimeout("time limit reached")
                ready, _, _ = select.select([fd], [], [], remaining)
                if not ready:
                    raise LapktTimeout("time limit reached")
            chunk = os.read(fd, min(n, 1 << 20))
            if not chunk:
                raise self._crash_error()
            chunks.append(chunk)
            n -= len(chunk)
        return b"".join(chunks)

    def _receive(self, timeout_s: float | None) -> dict:
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        header = self._read_exact(4, deadline)
        return pickle.loads(self._read_exact(struct.unpack(">I", header)[0], deadline))

    def _crash_error(self) -> LapktCrashed:
        try:
            code = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait()
        tail = self._last_output_line()
        detail = f" (last output: {tail!r})" if tail else ""
        if code is not None and code < 0:
            return LapktCrashed(
                f"LAPKT crashed with signal {-code} ({_signal_name(-code)}){detail}", -code
            )
        return LapktCrashed(f"the LAPKT worker exited with code {code}{detail}")

    def _last_output_line(self) -> str:
        try:
            names = sorted(
                (f for f in os.listdir(self.tmpdir) if f.startswith("stdout_")),
                key=lambda f: os.path.getmtime(os.path.join(self.tmpdir, f)),
            )
            if not names:
                return ""
            with open(os.path.join(self.tmpdir, names[-1]), encoding="utf-8", errors="replace") as fh:
                lines = [line.strip() for line in fh.read().splitlines() if line.strip()]
            return lines[-1][:200] if lines else ""
        except OSError:
            return ""

    # -- public ---------------------------------------------------------------------------------

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def run(self, stages: list[dict], task: dict, timeout_s: float | None) -> dict:
        """Run ``stages`` (in order, stopping at the first that solves) on ``task`` in the child.

        Raises:
            LapktTimeout: the child overran ``timeout_s`` (it has been killed).
            LapktCrashed: the child died (it has been reaped; the message names the signal).
        """
        self.ensure_ready()
        self.requests += 1
        try:
            self._send({"stages": stages, "task": task, "tmpdir": self.tmpdir})
            return self._receive(timeout_s)
        except LapktTimeout:
            self.kill()
            raise
        except LapktCrashed:
            self.kill()
            raise
        except (BrokenPipeError, OSError):
            err = self._crash_error()
            self.kill()
            raise err from None

    def write_frame(self, frame: bytes) -> None:
        """Write one framed message (see :func:`frame`) without waiting for a reply.

        Raises:
            LapktCrashed: the child is gone (it has been reaped; the message names the signal).
        """
        assert self.proc.stdin is not None
        try:
            self.proc.stdin.write(frame)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            err = self._crash_error()
            self.kill()
            raise err from None

    def receive_reply(self, timeout_s: float | None) -> dict:
        """Wait for the reply to the last request (after the start-up handshake, if still unread).

        Raises:
            LapktTimeout: the child overran ``timeout_s`` (it has been killed).
            LapktCrashed: the child died (it has been reaped; the message names the signal).
        """
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        self.ensure_ready()
        try:
            remaining = None if deadline is None else max(deadline - time.monotonic(), 1e-3)
            return self._receive(remaining)
        except (LapktTimeout, LapktCrashed):
            self.kill()
            raise

    def kill(self) -> None:
        """Kill the child (if running) and remove its temporary folder."""
        child_processes.end(self.proc)
        _STARTED.discard(self)
        for stream in (self.proc.stdin, self.proc.stdout):
            try:
                if stream is not None:
                    stream.close()
            except OSError:
                pass
        shutil.rmtree(self.tmpdir, ignore_errors=True)

    def close(self) -> None:
        """Ask the child to exit, then clean up."""
        if self.proc.poll() is None:
            try:
                self._send({"cmd": "quit"})
                self.proc.wait(timeout=2)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()


def frame(obj: Any) -> bytes:
    """One message of the worker protocol: a 4-byte big-endian length, then the pickle."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    return struct.pack(">I", len(data)) + data


class StreamedTask:
    """A STRIPS task handed to a worker in pieces while the caller is still producing it.

    ``push`` frames a message (``{"cmd": "atoms", ...}``, ``{"cmd": "actions", ...}``: see
    :class:`vkc_up.planners.strips.StripsStream`) and writes it to the worker at once, so the worker
    loads the first actions into LAPKT on the other core while later ones are being grounded;
    :meth:`finish` sends the ``end`` message (initial state, goal), which starts the
    search, and waits for the reply. Every frame is kept: :meth:`attach` to a fresh worker replays
    them after a crash. A crash while streaming is raised by :meth:`finish`, never by :meth:`push`
    (the caller finishes grounding first).
    """

    def __init__(self, stages: list[dict]) -> None:
        self.frames: list[bytes] = [frame({"cmd": "begin", "stages": stages})]
        self.worker: LapktWorker | None = None
        self.error: LapktCrashed | None = None
        self._sent = 0
        self._ended = False

    def attach(self, worker: LapktWorker) -> None:
        """Send the task so far to ``worker`` (and everything pushed later)."""
        self.worker = worker
        self.error = None
        self._sent = 0
        worker.requests += 1
        self._flush()

    def _flush(self, wait: bool = False) -> None:
        if self.worker is None or self.error is not None:
            return
        try:
            # a child still booting (importing lapkt) is not written to: the frames wait here rather
            # than filling the pipe and stalling the caller
            if not wait and not self.worker.poll_ready():
                return
            self.worker.ensure_ready()
            while self._sent < len(self.frames):
                self.worker.write_frame(self.frames[self._sent])
                self._sent += 1
        except LapktCrashed as exc:
            self.error = exc

    def push(self, message: dict) -> None:
        """Frame ``message`` and send it (keeping it for a replay)."""
        self.frames.append(frame(message))
        self._flush()

    def finish(self, init: list[int], goal: list[int], timeout_s: float | None) -> dict:
        """Send the end of the task and wait for the reply.

        Raises:
            LapktTimeout: the worker overran ``timeout_s`` (it has been killed).
            LapktCrashed: the worker died while loading or searching.
        """
        if not self._ended:
            self.frames.append(frame({"cmd": "end", "init": list(init), "goal": list(goal)}))
            self._ended = True
        self._flush(wait=True)
        if self.error is not None:
            raise self.error
        assert self.worker is not None
        return self.worker.receive_reply(timeout_s)

    def abort(self) -> None:
        """Tell the worker to drop the partial task (no search is needed after all)."""
        if self.worker is None or self.error is not None or not self.worker.alive:
            return
        try:
            self.worker.write_frame(frame({"cmd": "abort"}))
            self.worker.receive_reply(10.0)
        except (LapktCrashed, LapktTimeout):
            pass  # the worker has been discarded


class WorkerPool:
    """Idle LAPKT workers of this process, handed out one per concurrent solve."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._idle: list[LapktWorker] = []
        self._pid = os.getpid()

    def _check_fork(self) -> None:
        if self._pid != os.getpid():  # inherited through fork: never touch the parent's children
            self._idle = []
            self._pid = os.getpid()

    def acquire(self, options: WorkerOptions | None = None) -> LapktWorker:
        options = options or WorkerOptions()
        with self._lock:
            self._check_fork()
            while self._idle:
                worker = self._idle.pop()
                if worker.alive and worker.options == options:
                    return worker
                worker.close()
        return LapktWorker(options)

    def prestart(self, options: WorkerOptions | None = None) -> None:
        """Start a worker now, idle in the pool, unless one with these options is idle already.

        A new worker takes a few tenths of a second to boot (the interpreter, ``import lapkt``, its
        warm-up task); started before the caller builds its problem, it boots on the other core
        meanwhile, and the next :meth:`acquire` with the same options takes it.
        """
        options = options or WorkerOptions()
        with self._lock:
            self._check_fork()
            if any(w.alive and w.options == options for w in self._idle):
                return
        worker = LapktWorker(options)
        with self._lock:
            self._idle.append(worker)

    def acquire_fresh(self, options: WorkerOptions | None = None) -> LapktWorker:
        """A new worker (never one that has solved a task)."""
        with self._lock:
            self._check_fork()
        return LapktWorker(options or WorkerOptions())

    def release(self, worker: LapktWorker) -> None:
        with self._lock:
            self._check_fork()
            if worker.owner_pid != os.getpid():
                return
            if worker.alive and worker.requests < worker.options.max_requests:
                self._idle.append(worker)
                return
        worker.close()

    def close_all(self) -> None:
        """Close the idle workers, then kill those still in use (an interrupted solve's)."""
        with self._lock:
            self._check_fork()
            idle, self._idle = self._idle, []
        for worker in idle:
            worker.close()
        for worker in [w for w in _STARTED if w.owner_pid == os.getpid()]:
            worker.kill()


POOL = WorkerPool()
atexit.register(POOL.close_all)
