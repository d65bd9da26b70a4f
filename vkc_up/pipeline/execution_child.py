"""The execution world in a child process, beside the motion planning (``execution_process``).

Timing, replay, frames and the recording of a run (:func:`~vkc_up.pipeline.execution.replay_run`)
read only the planned motions, and the motion planning of one action does not wait for them; on two
cores they can run at the same time. :class:`ExecutionChild` starts this module as a child process
(:func:`~vkc_up.child_processes.spawn`: it ends with its parent on every exit path, and a Ctrl-C
reaches the parent alone, which then ends it) and sends it each action's record and motion result as
soon as they are planned (:func:`~vkc_up.pipeline.motion.plan_motions`' ``on_planned``); the child
runs the same execution code on them as the parent would, in the same order, so the outputs are the
same bytes. When an action sent is no longer what the run has (the next action's backtrack re-planned
it, a timeout ended the run in the middle of one), the child starts again from the plan's first
action. The child writes no file: the parent writes the outputs from what
it sends back (records, timed segments, frames, recording). The run's timed segments then come
without their continuous evaluators (``Trajectory.evaluate`` is None): the samples are all the
outputs need.

Messages are pickles, each preceded by its length (4 bytes, big-endian), on the child's standard
input and output; the child's own output and error streams go to ``/dev/null`` (PyBullet prints on
them), and an exception in the child is sent back and raised in the parent.
"""

from __future__ import annotations

import atexit
import copy
import dataclasses
import os
import pickle
import queue
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import traceback
from typing import TYPE_CHECKING, Any, BinaryIO

from vkc_up import child_processes
from vkc_up.errors import VkcError
from vkc_up.termination import signals_deferred

if TYPE_CHECKING:
    from vkc_up.pipeline.records import ActionRecord, TaskRun


class ExecutionProcessError(VkcError):
    """The execution child process ended before it sent its results."""


def _write(stream: BinaryIO, obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(struct.pack(">I", len(data)) + data)
    stream.flush()


def _read(stream: BinaryIO) -> Any:
    """The next message, or None at the end of the stream."""
    head = stream.read(4)
    if len(head) < 4:
        return None
    (n,) = struct.unpack(">I", head)
    data = stream.read(n)
    return None if len(data) < n else pickle.loads(data)


@dataclasses.dataclass
class FilmedFrames:
    """The frames the child rendered, written like a :class:`~vkc_up.viz.scene_view.TaskFilm`'s."""

    frames: list

    def write(self, path, fps: float = 10.0):
        from vkc_up.viz.animation import write_animation

        return write_animation(self.frames, path, fps)


class ExecutionChild:
    """The parent's side: the child started, fed and read (see the module docstring).

    Args:
        task, opts, record, robot: as for the in-process executor (``record``: make the recording).
        n_actions: actions in the plan (for the captions).
    """

    def __init__(self, task, opts, record: bool, robot, n_actions: int) -> None:
        # the child's temporary files go into a folder of the parent's, which the parent removes
        # however the child ended (SIGKILL runs no cleanup in it)
        self.owner_pid = os.getpid()  # a forked copy of this process never ends it
        with signals_deferred():  # the folder made, the child started, both recorded as one step
            self.tmpdir = tempfile.mkdtemp(prefix="vkc_up_execution_")
            _STARTED.add(self)
            self.proc = child_processes.spawn(
                [sys.executable, "-m", "vkc_up.pipeline.execution_child", self.tmpdir],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, close_fds=True)
        self.sent: list[tuple[Any, dict]] = []  # (result, the record's fields) of every action sent
        opts = dataclasses.replace(opts, progress=None, motion_progress=None)  # callbacks stay here
        self._send(("init", task, opts, record, robot, n_actions))

    def _send(self, msg: tuple) -> None:
        try:
            _write(self.proc.stdin, msg)
        except OSError:  # a broken pipe: the child is gone
            raise self._ended() from None

    def _ended(self) -> ExecutionProcessError:
        try:
            code = self.proc.wait(timeout=1.0)  # its pipe closed: it is ending, if not gone
        except subprocess.TimeoutExpired:
            code = None
        how = f"exit status {code}"
        if code is not None and code < 0:
            try:
                how = f"killed by {signal.Signals(-code).name}"
            except ValueError:
                how = f"killed by signal {-code}"
        return ExecutionProcessError(f"the execution process ended unexpectedly ({how})")

    def offer(self, actions: list[tuple[ActionRecord, Any]]) -> None:
        """The (record, motion result) of every action planned so far: those not sent yet are sent
        (timed, replayed and filmed in the child from now on); when one sent before is no longer
        what the run has (a backtrack re-planned it), the child starts again from the first."""
        same = len(self.sent) <= len(actions) and all(
            actions[k][1] is res and dataclasses.asdict(actions[k][0]) == fields
            for k, (res, fields) in enumerate(self.sent))
        if not same:
            self._send(("reset",))
            self.sent = []
        for rec, result in actions[len(self.sent):]:
            self.sent.append((result, dataclasses.asdict(rec)))
            self._send(("action", rec, result))

    def finish(self, run: TaskRun, results: list, planning_state: tuple):
        """The run's final actions offered (:meth:`offer`), then the child's results put into
        ``run`` (records, segments, end state, outcome; the progress callback called as the child's
        run called it). Returns (stage times, frames or None, recording or None), as the in-process
        execution does."""
        self.offer(list(zip(run.actions, results)))
        self._send(("finish", run.actions, len(results), planning_state))
        reply = _read(self.proc.stdout)
        if reply is None:
            raise self._ended()
        if reply[0] == "raise":
            raise reply[1]
        out = reply[1]
        for rec in out.pop("progress"):
            if run.options.progress is not None:
                run.options.progress(rec)
        frames, recording, times = out.pop("frames"), out.pop("recording"), out.pop("times")
        for name, value in out.items():
            setattr(run, name, value)
        return times, None if frames is None else FilmedFrames(frames), recording

    def close(self) -> None:
        """End the child (if still running) and remove its temporary folder."""
        if getattr(self, "proc", None) is not None:
            child_processes.end(self.proc)
        shutil.rmtree(self.tmpdir, ignore_errors=True)
        _STARTED.discard(self)


#: every child started and not yet closed: closed at exit (a run interrupted before it could close it)
_STARTED: set[ExecutionChild] = set()


@atexit.register
def _close_all() -> None:
    for child in list(_STARTED):
        if child.owner_pid == os.getpid():
            child.close()


class _Reset(Exception):
    """The parent asks for the run again from its first action."""


def _next(inbox: queue.Queue) -> tuple:
    msg = inbox.get()
    if msg is None:  # the parent is gone
        raise SystemExit(0)
    if msg[0] == "reset":
        raise _Reset
    return msg


def _run(inbox: queue.Queue, task, opts, record: bool, robot, n_actions: int) -> dict:
    """One execution of the actions the parent sends; the results it sends back."""
    from vkc_up.pipeline.execution import Executor, replay_run
    from vkc_up.pipeline.records import ActionRecord, TaskRun

    reported: list = []
    opts = dataclasses.replace(opts, progress=lambda rec: reported.append(copy.deepcopy(rec)))
    run = TaskRun(task.name, opts, None, actions=[ActionRecord(i + 1, "") for i in range(n_actions)])
    end: list = []

    def steps():
        while True:
            msg = _next(inbox)
            if msg[0] == "action":
                rec = msg[1]
                run.actions[rec.index - 1] = rec
                yield rec, msg[2]
                continue
            _, records, n_results, planning_state = msg
            run.actions[n_results:] = records[n_results:]  # the rest: as the motion planning left them
            end.append((n_results, planning_state))
            if n_results < len(records):
                yield run.actions[n_results], None
            return

    stream = steps()

    def planning_end() -> tuple:
        for _ in stream:  # what the replay did not reach (it stopped at a failure)
            pass
        return end[0]

    executor = Executor(task, opts, record=record, robot=robot)
    try:
        times, recording = replay_run(run, stream, planning_end, executor)
        frames = executor.film.frames if executor.film is not None else None
    finally:
        executor.close()
    return {"actions": run.actions, "segments": _without_evaluators(run.segments), "end_state": run.end_state,
            "success": run.success, "status": run.status, "reason": run.reason,
            "trajectory_duration_s": run.trajectory_duration_s, "times": times,
            "frames": frames, "recording": recording, "progress": reported}


def _without_evaluators(segments: list) -> list:
    """The segments with their trajectories' continuous evaluators left out: the parent writes the
    sampled trajectories only, and unpickling an evaluator (TOPPRA's spline) would import TOPPRA
    there, a good part of a second on the critical path at the end of a run."""
    return [dataclasses.replace(seg, trajectory=dataclasses.replace(seg.trajectory, evaluate=None))
            for seg in segments]


def _serve(inbox: queue.Queue) -> dict:
    _, task, opts, record, robot, n_actions = _next(inbox)
    while True:
        try:
            return _run(inbox, task, opts, record, robot, n_actions)
        except _Reset:
            continue


def _reader(stream: BinaryIO, inbox: queue.Queue) -> None:
    """Every message of ``stream`` into ``inbox`` as it comes (the parent never waits on a full
    pipe while this process renders), None at its end."""
    while True:
        msg = _read(stream)
        inbox.put(msg)
        if msg is None:
            return


def main() -> None:
    tempfile.tempdir = sys.argv[1]  # the parent's folder for this process (see ExecutionChild)
    out = os.fdopen(os.dup(1), "wb")
    quiet = os.open(os.devnull, os.O_WRONLY)
    os.dup2(quiet, 1)  # PyBullet and the libraries print here: not into the messages
    inbox: queue.Queue = queue.Queue()
    threading.Thread(target=_reader, args=(sys.stdin.buffer, inbox), daemon=True).start()
    try:
        reply: tuple = ("done", _serve(inbox))
    except SystemExit:
        return
    except BaseException as err:  # noqa: BLE001 - every failure goes back to the parent, which raises it
        try:
            pickle.dumps(err)
        except Exception:  # noqa: BLE001 - an exception that does not pickle: its text
            err = ExecutionProcessError(f"execution process: {traceback.format_exc()}")
        reply = ("raise", err)
    _write(out, reply)


if __name__ == "__main__":
    main()
