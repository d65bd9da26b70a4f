"""The trajectory-optimisation problem of the paper's Eq. 2-4 over a whole trajectory q_1..q_T.

The decision variable is the stacked trajectory ``x = vec(X)``, ``X`` of shape (T, n), row t the VKC
state at step t (joint order = :attr:`TrajOptProblem.joint_names`). The problem is

.. math::

    \\min_{q_{1:T}} \\sum_{t=1}^{T-1} \\| W_{vel}^{1/2} \\delta q_t \\|_2^2
                 + \\sum_{t=2}^{T-1} \\| W_{acc}^{1/2} \\delta \\dot q_t \\|_2^2          (Eq. 2)

    \\text{s.t.}\\; h_{chain}(q_t) = 0 \\;\\forall t                                   (Eq. 3)
    \\quad\\;\\; |f_{task}(q_T) - g|_i \\le \\sqrt{\\xi_i}   (element-wise form of Eq. 4)
    \\quad\\;\\; q_{lo} \\le q_t \\le q_{hi},\\; |\\delta q_t| \\le v_{max},\\; |\\delta \\dot q_t| \\le a_{max},
    \\quad\\;\\; sd(q_t) \\ge margin \\text{ (swept between steps)},\\; q_1 = q_{start},

with ``δq_t = q_{t+1} - q_t`` and ``δq̇_t = q_{t+1} - 2 q_t + q_{t-1}``. The quadratic objective is
kept exactly (:meth:`TrajOptProblem.cost_matrix`); every other constraint is a :class:`ConstraintTerm`
returning its value and its sparse Jacobian w.r.t. ``x`` at a trajectory, which the sequential convex
solver (:mod:`vkc_up.motion.trajopt.solver`) linearises at each iteration and penalises in ℓ1.
Joint limits and the fixed start are variable bounds, enforced exactly.

Equality terms mean ``value == 0``; inequality terms mean ``value <= 0``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from vkc_up.errors import MotionError

__all__ = [
    "ConstraintTerm",
    "Linearization",
    "LinearBounds",
    "StateFunction",
    "StepTerm",
    "TrajOptProblem",
    "difference_matrix",
    "straight_line",
]


@dataclass(frozen=True)
class Linearization:
    """A constraint term's value and Jacobian at one trajectory.

    Attributes:
        values: shape (m,), the constraint values (``== 0`` for equalities, ``<= 0`` for inequalities).
        jac: sparse (m, T*n) Jacobian of ``values`` w.r.t. the stacked trajectory ``vec(X)``.
        labels: optional per-row description (step, link pair...) for failure reasons.
    """

    values: np.ndarray
    jac: sp.csr_matrix
    labels: tuple[str, ...] = ()


class ConstraintTerm(ABC):
    """One group of constraint rows of the problem.

    Attributes:
        name: identifies the term in violation reports ("goal", "chain", "collision", ...).
        kind: ``"eq"`` (values == 0) or ``"ineq"`` (values <= 0).
        coeff: multiplier of the ℓ1 penalty of this term's violation relative to the solver's merit
            coefficient (the authors use 10 for collision and Cartesian goals, 100 for joint terms).
        tolerance: largest violation of a row that still counts as satisfied; None = the solver's
            ``cnt_tolerance``.
    """

    name: str = "term"
    kind: str = "ineq"
    coeff: float = 1.0
    tolerance: float | None = None

    @abstractmethod
    def linearize(self, X: np.ndarray) -> Linearization:
        """Value and Jacobian at trajectory ``X`` (shape (T, n))."""

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Value only (override when cheaper than :meth:`linearize`)."""
        return self.linearize(X).values

    def violation(self, values: np.ndarray) -> np.ndarray:
        """Per-row violation: ``|h|`` for equalities, ``max(g, 0)`` for inequalities."""
        if self.kind == "eq":
            return np.abs(values)
        return np.maximum(values, 0.0)


class StateFunction(ABC):
    """A function of a single VKC state ``q`` (shape (n,)) with its dense Jacobian (m, n).

    Used by :class:`StepTerm` to put a per-state constraint (goal pose, joint target, chain closure)
    at chosen steps, and by the goal IK of :mod:`vkc_up.motion.trajopt.init`.
    """

    dim: int = 0

    @abstractmethod
    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(value (dim,), jacobian (dim, n))`` at state ``q``."""


class StepTerm(ConstraintTerm):
    """A :class:`StateFunction` imposed at a set of steps (e.g. the last one, or all of them).

    Args:
        name: term name for reports.
        fn: the per-state function.
        steps: step indices (0-based; negative indices count from the end, -1 = q_T).
        kind: "eq" or "ineq".
        coeff: penalty multiplier.
        tolerance: see :class:`ConstraintTerm` (None: the solver's ``cnt_tolerance``).
    """

    def __init__(self, name: str, fn: StateFunction, steps: Sequence[int], kind: str = "ineq",
                 coeff: float = 10.0, tolerance: float | None = None) -> None:
        if kind not in ("eq", "ineq"):
            raise MotionError(f"constraint term {name!r}: kind must be 'eq' or 'ineq', got {kind!r}")
        if tolerance is not None and not tolerance > 0:
            raise MotionError(f"constraint term {name!r}: tolerance must be > 0, got {tolerance!r}")
        self.tolerance = tolerance
        self.name = name
        self.fn = fn
        self.steps = tuple(int(s) for s in steps)
        self.kind = kind
        self.coeff = float(coeff)

    def _steps(self, T: int) -> list[int]:
        out = []
        for s in self.steps:
            t = s + T if s < 0 else s
            if not 0 <= t < T:
                raise MotionError(f"constraint term {self.name!r}: step {s} outside 0..{T - 1}")
            out.append(t)
        return out

    def linearize(self, X: np.ndarray) -> Linearization:
        T, n = X.shape
        vals, labels = [], []
        rows = 0
        data, ri, ci = [], [], []
        for t in self._steps(T):
            v, J = self.fn(X[t])
            m = v.shape[0]
            vals.append(v)
            data.append(np.asarray(J, dtype=float).ravel())
            ri.append(np.repeat(np.arange(m), n) + rows)
            ci.append(np.tile(np.arange(n), m) + t * n)
            rows += m
            labels.extend(f"{self.name}[step {t}][{i}]" for i in range(m))
        jac = sp.csr_matrix((np.concatenate(data), (np.concatenate(ri), np.concatenate(ci))),
                            shape=(rows, T * n))
        return Linearization(np.concatenate(vals), jac, tuple(labels))


class LinearBounds(ConstraintTerm):
    """Two-sided affine rows ``lo <= A x <= hi`` (exactly linear, so the QP model is exact).

    As a generic term its values are ``[A x - hi; lo - A x]`` (inequalities). The solver imposes
    the rows as *hard* two-sided QP constraints; a row the current iterate already violates is relaxed
    to its current value (it may not get worse) and its violation stays in the ℓ1 merit.
    """

    kind = "ineq"

    def __init__(self, name: str, A: sp.spmatrix, lo: np.ndarray, hi: np.ndarray, coeff: float = 100.0) -> None:
        self.name = name
        self.A = sp.csr_matrix(A)
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.coeff = float(coeff)
        self.kind = "ineq"

    def linearize(self, X: np.ndarray) -> Linearization:
        return Linearization(self.evaluate(X), sp.vstack([self.A, -self.A], format="csr"))

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        ax = self.A @ X.ravel()
        return np.concatenate([ax - self.hi, self.lo - ax])


def difference_matrix(T: int, n: int, order: int) -> sp.csr_matrix:
    """Finite-difference operator on ``vec(X)``: order 1 gives δq_t (T-1 rows of n), order 2 δq̇_t."""
    if order == 1:
        D = sp.diags([-np.ones(T - 1), np.ones(T - 1)], [0, 1], shape=(T - 1, T))
    elif order == 2:
        D = sp.diags([np.ones(T - 2), -2 * np.ones(T - 2), np.ones(T - 2)], [0, 1, 2], shape=(T - 2, T))
    else:  # pragma: no cover - internal
        raise ValueError(order)
    return sp.kron(D, sp.identity(n), format="csr")


def _vec(name: str, value, n: int, *, joint_names: Sequence[str], nonneg: bool = True,
         positive: bool = False) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise MotionError(f"trajopt problem: {name} has length {arr.size}, expected {n} "
                          f"(one per joint of {list(joint_names)})")
    bad = ~np.isfinite(arr) | ((arr < 0) if nonneg else False) | ((arr <= 0) if positive else False)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        need = "positive" if positive else ("non-negative and finite" if nonneg else "finite")
        raise MotionError(f"trajopt problem: {name} for joint {joint_names[i]!r} is {arr[i]!r}; "
                          f"must be {need}")
    return arr


@dataclass
class TrajOptProblem:
    """Eq. 2-4 over T steps of the VKC joints ``joint_names``.

    Attributes:
        joint_names: VKC joint names, the columns of the trajectory.
        q_start: shape (n,), q_1 (fixed; must lie within the limits).
        n_steps: T >= 2 (the authors use 30).
        lower, upper: joint limits, shape (n,) (use ±inf for none).
        w_vel, w_acc: diagonal weights of W_vel, W_acc, shape (n,) or scalars, non-negative (the authors:
            5 for every joint, 30..49 on base x, y for the velocity term).
        max_step: per-step velocity bound |δq_t| <= max_step (authors 0.5), shape (n,) or scalar, > 0.
        max_acc: per-step acceleration bound |δq̇_t| <= max_acc (authors 0.3); ``None`` disables.
        terms: constraint terms (goal, chain closure, collision...).
        vel_coeff, acc_coeff: ℓ1 penalty multipliers of the velocity / acceleration bounds (authors 100).
    """

    joint_names: Sequence[str]
    q_start: np.ndarray
    n_steps: int = 30
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    w_vel: np.ndarray | float = 5.0
    w_acc: np.ndarray | float = 5.0
    max_step: np.ndarray | float = 0.5
    max_acc: np.ndarray | float | None = 0.3
    terms: list[ConstraintTerm] = field(default_factory=list)
    vel_coeff: float = 100.0
    acc_coeff: float = 100.0

    def __post_init__(self) -> None:
        self.joint_names = tuple(self.joint_names)
        n = len(self.joint_names)
        if n == 0:
            raise MotionError("trajopt problem: no joints to plan")
        if len(set(self.joint_names)) != n:
            raise MotionError(f"trajopt problem: duplicate joint names in {list(self.joint_names)}")
        if not isinstance(self.n_steps, (int, np.integer)) or self.n_steps < 2:
            raise MotionError(f"trajopt problem: n_steps (T) must be an integer >= 2, got {self.n_steps!r}")
        self.n_steps = int(self.n_steps)
        jn = self.joint_names
        self.q_start = _vec("q_start", self.q_start, n, joint_names=jn, nonneg=False)
        self.lower = (np.full(n, -np.inf) if self.lower is None
                      else np.asarray(self.lower, dtype=float).reshape(-1))
        self.upper = (np.full(n, np.inf) if self.upper is None
                      else np.asarray(self.upper, dtype=float).reshape(-1))
        if self.lower.shape != (n,) or self.upper.shape != (n,):
            raise MotionError(f"trajopt problem: joint limits need {n} entries, got "
                              f"{self.lower.size} lower / {self.upper.size} upper")
        for i, name in enumerate(jn):
            if not self.lower[i] <= self.upper[i]:
                raise MotionError(f"trajopt problem: joint {name!r} has lower limit {self.lower[i]} "
                                  f"above upper limit {self.upper[i]}")
            if not self.lower[i] - 1e-9 <= self.q_start[i] <= self.upper[i] + 1e-9:
                raise MotionError(f"trajopt problem: start value {self.q_start[i]:.6g} of joint {name!r} "
                                  f"is outside its limits [{self.lower[i]:.6g}, {self.upper[i]:.6g}]")
        self.q_start = np.clip(self.q_start, self.lower, self.upper)
        self.w_vel = _vec("w_vel", self.w_vel, n, joint_names=jn)
        self.w_acc = _vec("w_acc", self.w_acc, n, joint_names=jn)
        self.max_step = _vec("max_step", self.max_step, n, joint_names=jn, positive=True)
        if self.max_acc is not None:
            self.max_acc = _vec("max_acc", self.max_acc, n, joint_names=jn, positive=True)
        self.terms = list(self.terms)
        names = [t.name for t in self.terms]
        if len(set(names)) != len(names):
            raise MotionError(f"trajopt problem: duplicate constraint term names {names}")

    # -- sizes -------------------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    # -- objective (Eq. 2) ------------------------------------------------------------------------
    def cost_matrix(self) -> sp.csc_matrix:
        """Q with cost(x) = xᵀ Q x, Q = D1ᵀ (I⊗W_vel) D1 + D2ᵀ (I⊗W_acc) D2 (symmetric PSD)."""
        T, n = self.n_steps, self.n_joints
        D1 = difference_matrix(T, n, 1)
        Q = D1.T @ sp.diags(np.tile(self.w_vel, T - 1)) @ D1
        if T >= 3:
            D2 = difference_matrix(T, n, 2)
            Q = Q + D2.T @ sp.diags(np.tile(self.w_acc, T - 2)) @ D2
        return sp.csc_matrix(Q)

    def cost(self, X: np.ndarray) -> float:
        """Eq. 2 at trajectory X."""
        d1 = np.diff(X, axis=0)
        c = float(np.sum(self.w_vel * d1 * d1))
        if X.shape[0] >= 3:
            d2 = np.diff(X, n=2, axis=0)
            c += float(np.sum(self.w_acc * d2 * d2))
        return c

    # -- bounds --------------------------------------------------------------------------------------
    def variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower/upper bounds on vec(X): joint limits, and q_1 pinned to q_start."""
        T = self.n_steps
        lo = np.tile(self.lower, T)
        hi = np.tile(self.upper, T)
        n = self.n_joints
        lo[:n] = self.q_start
        hi[:n] = self.q_start
        return lo, hi

    def all_terms(self) -> list[ConstraintTerm]:
        """User terms plus the linear velocity / acceleration bound terms."""
        T, n = self.n_steps, self.n_joints
        D1 = difference_matrix(T, n, 1)
        vb = np.tile(self.max_step, T - 1)
        out: list[ConstraintTerm] = [LinearBounds("velocity", D1, -vb, vb, coeff=self.vel_coeff)]
        if self.max_acc is not None and T >= 3:
            D2 = difference_matrix(T, n, 2)
            ab = np.tile(self.max_acc, T - 2)
            out.append(LinearBounds("acceleration", D2, -ab, ab, coeff=self.acc_coeff))
        return out + list(self.terms)

    def term(self, name: str) -> ConstraintTerm:
        for t in self.terms:
            if t.name == name:
                return t
        raise MotionError(f"trajopt problem: no constraint term named {name!r}")

    def check_trajectory_shape(self, X: np.ndarray, what: str = "trajectory") -> np.ndarray:
        X = np.asarray(X, dtype=float)
        if X.shape != (self.n_steps, self.n_joints):
            raise MotionError(f"trajopt: {what} has shape {X.shape}, expected "
                              f"({self.n_steps}, {self.n_joints}) (T steps x joints {list(self.joint_names)})")
        if not np.all(np.isfinite(X)):
            raise MotionError(f"trajopt: {what} contains non-finite values")
        return X


def straight_line(q_start: np.ndarray, q_goal: np.ndarray, T: int) -> np.ndarray:
    """T states linearly interpolated from q_start to q_goal (inclusive)."""
    s = np.linspace(0.0, 1.0, T)[:, None]
    return (1 - s) * np.asarray(q_start, float)[None] + s * np.asarray(q_goal, float)[None]

