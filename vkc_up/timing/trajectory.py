"""The timed trajectory every backend returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Continuous evaluator: times (M,) -> (q, qd, qdd, qddd or None), each (M, dof).
Evaluator = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, "np.ndarray | None"]]


@dataclass
class Trajectory:
    """A time-parameterised joint trajectory, sampled at a control rate.

    Attributes:
        joint_names: Column names of ``q``, ``qd``, ``qdd``, ``qddd``.
        t: Sample times (M,), starting at 0, spaced 1 / rate_hz; the last sample is the end (at rest).
        q: Positions (M, dof).
        qd: Velocities (M, dof).
        qdd: Accelerations (M, dof).
        qddd: Jerks (M, dof) for jerk-limited (Ruckig) trajectories, else None.
        method: ``"toppra"`` or ``"ruckig"``.
        rate_hz: Control rate of the samples.
        evaluate: The backend's continuous representation: times -> (q, qd, qdd, qddd | None);
            verification resamples it at 1 kHz.
        info: Backend details (attempts made, grid sizes, limit scales, durations, compute time).
        report: The :class:`~vkc_up.timing.verify.VerificationReport` of this trajectory, set by
            :func:`vkc_up.timing.parameterize`.
    """

    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray | None
    method: str
    rate_hz: float
    evaluate: Evaluator = field(repr=False)
    info: dict[str, Any] = field(default_factory=dict)
    report: Any = None

    @property
    def duration(self) -> float:
        """End time, s."""
        return float(self.t[-1])

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def positions(self, name: str) -> np.ndarray:
        """Sampled positions of one joint by name."""
        return self.q[:, self.joint_names.index(name)]


def uniform_times(duration: float, rate_hz: float) -> np.ndarray:
    """Times 0, dt, …, duration where duration is (numerically) a multiple of dt = 1 / rate_hz."""
    n = int(round(duration * rate_hz))
    return np.arange(n + 1) / rate_hz
