"""One deadline for a whole call: reading, building, grounding and search check the same clock.

A ``--timeout T`` is a promise about the whole command, not about the search alone: a large PDDL file
can take longer to parse, and a large task longer to ground, than the search that follows. A
:class:`Deadline` is made once where the budget is given (the CLI command) and handed on; each stage
either asks it for the time left (and passes that on as its own budget) or calls :meth:`Deadline.check`
at its own safe points, which raises :class:`DeadlineExceeded`.

Stages with no safe points of their own (a third-party parser) run under
:meth:`Deadline.interrupting`, which raises :class:`DeadlineExceeded` in the main thread through a
timer signal when the time is up. Only code that holds no state another part of the process relies on
afterwards may run under it (a parser building a fresh object, not a planner talking to a worker).

The check points in the planners are few and marked ``# deadline:``.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from contextlib import contextmanager
from typing import Iterator

from vkc_up.errors import VkcError
from vkc_up.termination import unsafe_to_raise


#: the longest budget a deadline takes, s (about 11.6 days): the clocks it arms (the interval timer,
#: the waits on child processes) overflow on far larger values, so a larger one is refused, not cut
MAX_BUDGET_S = 1e6


class DeadlineExceeded(VkcError):
    """The call's time budget ran out during ``stage``."""

    def __init__(self, stage: str, budget_s: float | None) -> None:
        self.stage = stage
        self.budget_s = budget_s
        super().__init__(f"time limit of {budget_s:.3g} s reached while {stage}")


class Deadline:
    """A point on the monotonic clock (``time.perf_counter``) a call must finish by.

    Args:
        budget_s: seconds from ``start``; None means no limit.
        start: the clock value the budget counts from (default: now).
    """

    def __init__(self, budget_s: float | None, start: float | None = None) -> None:
        if budget_s is not None and not (budget_s > 0 and math.isfinite(budget_s)):
            raise ValueError(f"a deadline needs a finite budget > 0 s, got {budget_s!r}")
        if budget_s is not None and budget_s > MAX_BUDGET_S:
            raise ValueError(f"a deadline's budget is at most {MAX_BUDGET_S:g} s, got {budget_s:g}")
        self.budget_s = budget_s
        self.start = time.perf_counter() if start is None else start
        self.at = None if budget_s is None else self.start + budget_s

    def remaining(self) -> float | None:
        """Seconds left (0 when expired), or None without a limit."""
        return None if self.at is None else max(self.at - time.perf_counter(), 0.0)

    def expired(self) -> bool:
        return self.at is not None and time.perf_counter() >= self.at

    def check(self, stage: str) -> None:
        """Raise :class:`DeadlineExceeded` naming ``stage`` (e.g. ``"grounding"``) if time is up."""
        if self.expired():
            raise DeadlineExceeded(stage, self.budget_s)

    @contextmanager
    def interrupting(self, stage: str) -> Iterator[None]:
        """Run the block with a timer that raises :class:`DeadlineExceeded` when the time is up.

        Works in the main thread only (where Python delivers signals); elsewhere, and without a limit,
        the block runs unbounded and the deadline is checked once after it. The previous SIGALRM
        handler and timer are restored.
        """
        if self.at is None or threading.current_thread() is not threading.main_thread():
            yield
            self.check(stage)
            return
        self.check(stage)

        armed = [True]

        def _expire(signum, frame):
            if not armed[0]:
                return
            if unsafe_to_raise(frame):  # a finaliser: try again just after it, not a whole tick later
                signal.setitimer(signal.ITIMER_REAL, 1e-3, 0.2)
                return
            raise DeadlineExceeded(stage, self.budget_s)

        previous = signal.signal(signal.SIGALRM, _expire)
        # repeats every 0.2 s, in case the interrupted code swallows the first exception
        signal.setitimer(signal.ITIMER_REAL, max(self.remaining() or 0.0, 1e-3), 0.2)
        try:
            yield
        finally:
            try:
                armed[0] = False
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, previous)
        self.check(stage)
