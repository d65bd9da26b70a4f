"""Budgets that count: the one place that says how much search an action may do.

Every seeded search of the motion layer (IK restarts and iterations, base seeding, RRT-Connect, the
closed-chain continuation, the look-ahead, trajectory optimisation) is bounded by *evaluations*, not
seconds: one evaluation is one configuration checked for collision
(:meth:`~vkc_up.motion.world.World.contacts`), one damped-least-squares iteration of the IK, or one
collision query of the trajectory optimiser. A :class:`WorkMeter` on each world counts them as they
happen; a search reads the meter where it used to read the clock. With the same seed the same
evaluations happen in the same order, so the same path is found on any machine at any load.

The wall clock is only an outer cap: a :class:`MotionBudget` with ``time_limit_s`` arms the meter's
deadline, and when it passes the meter raises :class:`MotionTimeout` (the run ends with status
``timeout``). While time is left it never changes which path is found.

This module imports nothing heavy: the pipeline's options and the command line read its defaults.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator

from vkc_up.deadline import DeadlineExceeded

#: the least a search is given when little of its budget is left (about 50 ms of work), and the
#: least one IK solve near a known configuration gets.
MIN_SEARCH = 300
MIN_IK = 120
#: how many evaluations pass between two looks at the wall clock (the cap is coarse by design).
CLOCK_EVERY = 256


class MotionTimeout(DeadlineExceeded):
    """The run's wall-clock cap (``MotionBudget.time_limit_s``) passed during motion planning."""


@dataclass(frozen=True)
class MotionBudget:
    """How much one action may search, and how a plan retries; counts, not seconds.

    Attributes:
        evaluations: work of the first attempt of one action, in evaluations (see the module
            docstring): the IK, the look-ahead and the path search share it.
        attempts: tries per action (the authors' ``nruns`` is 5); a failed attempt leaves the scene
            unchanged and the next one draws new IK seeds and samples.
        growth: attempt k of an action gets ``evaluations * growth ** (k - 1)`` (a narrow passage
            may need more samples than the first attempt had).
        backtracks: when an action fails right after a pick, how often the pick is re-planned
            (another grasp configuration) before the action counts as failed.
        time_limit_s: wall-clock cap of the whole motion planning (None: none); when it passes, the
            run stops with status ``timeout``. It never decides which path is found.
    """

    evaluations: int = 60_000
    attempts: int = 3
    growth: float = 1.5
    backtracks: int = 2
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        from vkc_up.errors import VkcError

        for name, least in (("evaluations", 1), ("attempts", 1), ("backtracks", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                raise VkcError(f"option motion.budget.{name} must be a whole number >= {least}, got {v!r}")
        for name, v in (("growth", self.growth), ("time_limit_s", self.time_limit_s)):
            if v is None and name == "time_limit_s":
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise VkcError(f"option motion.budget.{name} must be a finite number > 0, got {v!r}")

    def for_attempt(self, k: int) -> int:
        """The evaluations of attempt ``k`` (1-based)."""
        return max(1, int(round(self.evaluations * self.growth ** (k - 1))))


class WorkMeter:
    """The count of evaluations done in one world, and the run's wall-clock cap.

    A search marks the meter when it starts (:attr:`count`) and compares :meth:`since` with its
    share of the budget wherever it used to compare elapsed time.
    """

    def __init__(self) -> None:
        self.count = 0
        self._cap: tuple[float, float] | None = None  # (perf_counter deadline, limit s)
        self._next_look = CLOCK_EVERY

    def tick(self, n: int = 1) -> None:
        """Count ``n`` evaluations; raises :class:`MotionTimeout` once the cap has passed."""
        self.count += n
        if self._cap is not None and self.count >= self._next_look:
            self._next_look = self.count + CLOCK_EVERY
            at, limit = self._cap
            if time.perf_counter() >= at:
                raise MotionTimeout("motion planning", limit)

    @contextmanager
    def uncounted(self) -> Iterator[None]:
        """Work done for a report, not for a search (e.g. every colliding pair of a rejected IK
        candidate): the count is as before the block, so reporting never shifts a budget."""
        count, look = self.count, self._next_look
        try:
            yield
        finally:
            self.count, self._next_look = count, look

    def since(self, mark: int) -> int:
        """Evaluations done since ``mark`` (an earlier :attr:`count`)."""
        return self.count - mark

    def cap(self, limit_s: float | None, start: float | None = None) -> None:
        """Arm (or with None, disarm) the wall-clock cap ``limit_s`` seconds from ``start`` (now)."""
        if limit_s is None:
            self._cap = None
            return
        t = time.perf_counter() if start is None else start
        self._cap = (t + limit_s, limit_s)
        self._next_look = self.count + 1


@dataclass(frozen=True)
class Start:
    """Where an action or a search began: the meter's count (its budget counts from it) and the
    clock (its reported wall time only)."""

    meter: WorkMeter
    count: int
    time: float

    @classmethod
    def now(cls, meter: WorkMeter) -> "Start":
        return cls(meter, meter.count, time.perf_counter())

    def spent(self) -> int:
        """Evaluations done since the start."""
        return self.meter.count - self.count

    def seconds(self) -> float:
        """Wall time since the start (for reports; never for a decision)."""
        return time.perf_counter() - self.time
