"""Sequential convex programming with a trust region and ℓ1 penalties (TrajOpt-style).

At iterate ``x`` every constraint term is linearised (value ``c``, Jacobian ``J``) and the convex
subproblem in the step ``d`` is

.. math::

    \\min_d\\; (x+d)ᵀ Q (x+d) + μ \\sum_{eq} κ_i |c_i + J_i d| + μ \\sum_{ineq} κ_i \\max(c_i + J_i d, 0)
    \\quad \\text{s.t.}\\; lb \\le x + d \\le ub,\\; \\|d\\|_∞ \\le Δ,

written as a sparse QP with slack variables (``c + J d = s⁺ - s⁻``, ``c + J d <= t``, all slacks >= 0,
cost ``μ κ (s⁺ + s⁻)`` and ``μ κ t``; inequality rows the iterate already satisfies are imposed as
hard linearised rows without slack) and solved by the sparse interior-point method of
:mod:`~vkc_up.motion.trajopt.qp` (default) or OSQP (``qp_solver="osqp"``). The exact merit
``φ(x) = cost(x) + μ Σ κ_i viol_i(x)`` decides acceptance: with ratio ``ρ`` of true to predicted merit
decrease, a step with ``ρ >= improve_ratio_threshold`` is taken and the box grows by ``trust_expand``;
otherwise the box shrinks by ``trust_shrink``. When the predicted improvement falls below
``min_approx_improve`` (absolute) / ``min_approx_improve_frac`` (relative), or the box below
``min_trust_box``, the inner loop ends; if some constraint is still violated by more than
``cnt_tolerance``, μ is multiplied by ``merit_coeff_increase`` (at most ``max_merit_coeff_increases``
times, the trust box reset to its initial size) and the loop restarts. The authors' settings:
IROS-2021 cnt_tol 1e-2, expand 1.5, shrink 0.5, min box 1e-3, min improve 1e-3, ≤ 500 iterations;
HEAD min box 1e-2, min improve 1e-2 (our defaults: expand 1.5, shrink 0.5, min box 1e-2, min
improve 1e-2 absolute or 0.5 % relative, cnt_tol 1e-3, initial merit coefficient 1000).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import osqp
import scipy.sparse as sp

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.problem import ConstraintTerm, LinearBounds, Linearization, TrajOptProblem
from vkc_up.motion.trajopt.qp import solve_qp_ipm

__all__ = ["SQPOptions", "TrajOptResult", "solve_sqp", "merit_report", "within_tolerance"]


@dataclass
class SQPOptions:
    """Options of the trust-region SQP.

    Attributes:
        max_iter: maximum number of convexifications (QP linearisation points) over all penalty rounds.
        max_qp_solves: maximum number of QP solves in total.
        initial_trust_box: Δ at start, in joint units (m, rad), ∞-norm on each variable.
        trust_shrink: factor on Δ after a rejected step (authors 0.5).
        trust_expand: factor on Δ after an accepted step (authors 1.5).
        min_trust_box: Δ below which the inner loop stops (authors 1e-3).
        max_trust_box: Δ never exceeds this.
        improve_ratio_threshold: minimum ratio of true to predicted merit decrease to accept a step.
        min_approx_improve: stop the inner loop when the predicted merit decrease is below this.
        min_approx_improve_frac: ... or below this fraction of the current merit.
        initial_merit_coeff: μ at start.
        merit_coeff_increase: factor on μ when constraints remain violated.
        max_merit_coeff_increases: at most this many μ increases.
        cnt_tolerance: a constraint row counts as satisfied when its violation is at most this.
        osqp_eps: OSQP absolute and relative tolerance.
        qp_solver: ``"ipm"`` (default: the sparse interior-point solver of
            :mod:`~vkc_up.motion.trajopt.qp`: these subproblems mix a small quadratic with large
            ℓ1 slopes, which an interior-point method solves accurately in a few Newton steps) or
            ``"osqp"`` (ADMM, with the ``osqp_*`` settings).
        ipm_tol: interior-point stopping tolerance.
        osqp_max_iter: OSQP iteration cap per QP.
        slack_reg: quadratic weight on the ℓ1 slack variables (conditioning of the QP).
        verbose: print one line per accepted iteration.
    """

    max_iter: int = 200
    max_qp_solves: int = 600
    initial_trust_box: float = 0.1
    trust_shrink: float = 0.5
    trust_expand: float = 1.5
    min_trust_box: float = 1e-2
    max_trust_box: float = 0.3
    improve_ratio_threshold: float = 0.25
    min_approx_improve: float = 1e-2
    min_approx_improve_frac: float = 5e-3
    initial_merit_coeff: float = 1000.0
    merit_coeff_increase: float = 10.0
    max_merit_coeff_increases: int = 4
    cnt_tolerance: float = 1e-3
    osqp_eps: float = 1e-3
    qp_solver: str = "ipm"
    ipm_tol: float = 1e-7
    slack_reg: float = 1.0
    osqp_rho: float = 1.0
    osqp_max_iter: int = 10000
    verbose: bool = False

    def __post_init__(self) -> None:
        checks = {
            "max_iter": self.max_iter >= 1, "max_qp_solves": self.max_qp_solves >= 1,
            "initial_trust_box": self.initial_trust_box > 0,
            "trust_shrink": 0 < self.trust_shrink < 1, "trust_expand": self.trust_expand >= 1,
            "min_trust_box": 0 < self.min_trust_box <= self.initial_trust_box,
            "max_trust_box": self.max_trust_box >= self.initial_trust_box,
            "improve_ratio_threshold": 0 < self.improve_ratio_threshold < 1,
            "initial_merit_coeff": self.initial_merit_coeff > 0,
            "merit_coeff_increase": self.merit_coeff_increase > 1,
            "max_merit_coeff_increases": self.max_merit_coeff_increases >= 0,
            "cnt_tolerance": self.cnt_tolerance > 0, "osqp_eps": self.osqp_eps > 0,
            "qp_solver": self.qp_solver in ("ipm", "osqp"), "ipm_tol": self.ipm_tol > 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise MotionError(f"SQPOptions: invalid value for {bad[0]} ({getattr(self, bad[0])!r})")


@dataclass
class TrajOptResult:
    """Outcome of :func:`solve_sqp`.

    Attributes:
        trajectory: (T, n) final iterate, or the best feasible iterate when the final one is
            infeasible (returned even on failure, for diagnosis only).
        joint_names: its columns.
        success: every constraint row of the returned trajectory is within ``cnt_tolerance`` (or its
            term's own ``tolerance``).
        status: "converged", "constraints_violated", "iteration_limit", "budget_limit", "qp_failed".
        reason: human-readable explanation (names the worst violated term / row on failure).
        cost: Eq. 2 objective at the final iterate.
        violations: term name -> max violation at the final iterate.
        iterations: convexifications performed; qp_solves: QPs solved.
        merit_coeff: final μ.
        time_s: wall time.
        history: merit value after every accepted step.
        best_feasible_iteration: set when the last iterate violated a constraint and the returned
            trajectory is instead the lowest-cost feasible iterate seen (0 = the initial trajectory).
    """

    trajectory: np.ndarray
    joint_names: tuple[str, ...]
    success: bool
    status: str
    reason: str
    cost: float
    violations: dict[str, float]
    iterations: int = 0
    qp_solves: int = 0
    merit_coeff: float = 0.0
    time_s: float = 0.0
    history: list[float] = field(default_factory=list)
    best_feasible_iteration: int | None = None


def _tolerances(terms: list[ConstraintTerm], cnt_tolerance: float) -> dict[str, float]:
    """Term name -> its own tolerance, or ``cnt_tolerance``."""
    return {t.name: (t.tolerance if t.tolerance is not None else cnt_tolerance) for t in terms}


def within_tolerance(terms: list[ConstraintTerm], viol: dict[str, float], cnt_tolerance: float) -> bool:
    """Every term's largest violation is within its own tolerance (or ``cnt_tolerance``)."""
    tol = _tolerances(terms, cnt_tolerance)
    return all(v <= tol.get(name, cnt_tolerance) for name, v in viol.items())


def merit_report(terms: list[ConstraintTerm], lins: list[Linearization]) -> tuple[dict[str, float], str]:
    """Max violation per term and a label for the worst row."""
    out, worst, worst_label = {}, -1.0, ""
    for term, lin in zip(terms, lins):
        v = term.violation(lin.values)
        m = float(v.max()) if v.size else 0.0
        out[term.name] = m
        if v.size and m > worst:
            worst = m
            i = int(np.argmax(v))
            worst_label = lin.labels[i] if i < len(lin.labels) else f"{term.name}[{i}]"
    return out, worst_label


class _Evaluator:
    """Evaluates cost, penalties and linearisations for one problem."""

    def __init__(self, problem: TrajOptProblem) -> None:
        self.p = problem
        self.terms = problem.all_terms()
        self.Q = problem.cost_matrix()
        self.lb, self.ub = problem.variable_bounds()
        self.shape = (problem.n_steps, problem.n_joints)

    def cost(self, x: np.ndarray) -> float:
        return float(x @ (self.Q @ x))

    def linearize(self, x: np.ndarray) -> list[Linearization]:
        X = x.reshape(self.shape)
        lins = []
        for t in self.terms:
            lin = t.linearize(X)
            if lin.values.shape[0] != lin.jac.shape[0] or lin.jac.shape[1] != x.size:
                raise MotionError(f"trajopt: term {t.name!r} returned a Jacobian of shape {lin.jac.shape} "
                                  f"for {lin.values.shape[0]} values and {x.size} variables")
            lins.append(lin)
        return lins

    def penalty(self, lins: list[Linearization], mu: float) -> float:
        return float(sum(mu * t.coeff * t.violation(l.values).sum() for t, l in zip(self.terms, lins)))

    def values(self, x: np.ndarray) -> list[np.ndarray]:
        X = x.reshape(self.shape)
        return [t.evaluate(X) for t in self.terms]

    def merit(self, x: np.ndarray, mu: float) -> float:
        """Exact merit: cost + μ Σ κ_i viol_i (values only, no Jacobians)."""
        vals = self.values(x)
        return self.cost(x) + float(sum(mu * t.coeff * t.violation(v).sum() for t, v in zip(self.terms, vals)))

    def model_merit(self, x: np.ndarray, d: np.ndarray, lins: list[Linearization], mu: float) -> float:
        total = self.cost(x + d)
        for t, l in zip(self.terms, lins):
            total += mu * t.coeff * t.violation(l.values + l.jac @ d).sum()
        return float(total)


def _split_satisfied(iq_all):
    """Inequality rows the iterate satisfies are imposed as hard linearised rows (d = 0 keeps them
    feasible); only violated rows get an ℓ1 slack. Fewer slack variables make a smaller QP.
    Returns (violated (term, linearisation) pairs, satisfied (jacobian rows, upper bounds))."""
    iq, sat = [], []
    for t, l in iq_all:
        ok = l.values <= 0.0
        if np.any(ok):
            sat.append((l.jac[np.flatnonzero(ok)], -l.values[ok]))
        if not np.all(ok):
            bad = np.flatnonzero(~ok)
            iq.append((t, Linearization(l.values[bad], l.jac[bad])))
    return iq, sat


def _eq_rows(eq, me: int, mi: int, blocks: list, lo: list, hi: list) -> np.ndarray:
    """Append the equality rows ``J d - s+ + s- = -c`` (two slacks per row); their coefficients."""
    Je = sp.vstack([l.jac for _, l in eq])
    ce = np.concatenate([l.values for _, l in eq])
    Ie = sp.identity(me)
    blocks.append(sp.hstack([Je, -Ie, Ie, sp.csr_matrix((me, mi))]))
    lo.append(-ce)
    hi.append(-ce)
    return np.concatenate([np.full(l.values.size, t.coeff) for t, l in eq])


class _Subproblem:
    """The convex QP of one convexification (x, linearisations, μ); re-solved for several boxes.

    Shrinking the trust box changes only the variable bounds, so the OSQP workspace is kept and
    warm-started from the previous solution.
    """

    def __init__(self, ev: _Evaluator, x: np.ndarray, lins: list[Linearization], mu: float,
                 opts: SQPOptions) -> None:
        self.x = x
        self.opts = opts
        N = x.size
        self.N = N
        hard, soft = [], []
        for t, l in zip(ev.terms, lins):
            if isinstance(t, LinearBounds):
                hard.append(t)
            elif l.values.size:
                soft.append((t, l))
        eq = [(t, l) for t, l in soft if t.kind == "eq"]
        iq_all = [(t, l) for t, l in soft if t.kind == "ineq"]
        iq, sat = _split_satisfied(iq_all)
        mh = sum(t.A.shape[0] for t in hard)
        ms = sum(u_.size for _, u_ in sat)
        me = sum(l.values.size for _, l in eq)
        mi = sum(l.values.size for _, l in iq)
        nz = N + 2 * me + mi
        self.nz = nz
        # cost (x+d)ᵀQ(x+d) = dᵀQd + 2xᵀQd + const -> OSQP ½ zᵀPz + qᵀz with P = 2Q. A small quadratic
        # on the slacks (slack_reg/2·s²) makes the QP strongly convex, which ADMM needs to converge
        # fast; next to the linear μκ·s it changes the ℓ1 model negligibly.
        P = sp.block_diag([2.0 * ev.Q, opts.slack_reg * sp.identity(nz - N)], format="csc")
        qv = np.zeros(nz)
        qv[:N] = 2.0 * (ev.Q @ x)
        blocks, lo, hi = [], [], []
        off = N
        if me:
            ke = _eq_rows(eq, me, mi, blocks, lo, hi)
            qv[off:off + me] = mu * ke
            qv[off + me:off + 2 * me] = mu * ke
            off += 2 * me
        if mi:
            Ji = sp.vstack([l.jac for _, l in iq])
            ci = np.concatenate([l.values for _, l in iq])
            ki = np.concatenate([np.full(l.values.size, t.coeff) for t, l in iq])
            blocks.append(sp.hstack([Ji, sp.csr_matrix((mi, 2 * me)), -sp.identity(mi)]))
            lo.append(np.full(mi, -np.inf))
            hi.append(-ci)
            qv[off:off + mi] = mu * ki
        if mh:
            Jh = sp.vstack([t.A for t in hard])
            ax = Jh @ x
            hlo = np.concatenate([t.lo for t in hard])
            hhi = np.concatenate([t.hi for t in hard])
            blocks.append(sp.hstack([Jh, sp.csr_matrix((mh, nz - N))]))
            lo.append(np.minimum(hlo, ax) - ax)
            hi.append(np.maximum(hhi, ax) - ax)
        if ms:
            blocks.append(sp.hstack([sp.vstack([j for j, _ in sat]), sp.csr_matrix((ms, nz - N))]))
            lo.append(np.full(ms, -np.inf))
            hi.append(np.concatenate([u_ for _, u_ in sat]))
        blocks.append(sp.identity(nz))  # bounds on d (limits ∩ trust box) and slacks >= 0
        self.A = sp.vstack(blocks, format="csc")
        self.P, self.q = P, qv
        self.lo_fixed = np.concatenate(lo) if lo else np.zeros(0)
        self.hi_fixed = np.concatenate(hi) if hi else np.zeros(0)
        # x is kept within its bounds, so d = 0 is always feasible
        self.lb_d = np.minimum(ev.lb - x, 0.0)
        self.ub_d = np.maximum(ev.ub - x, 0.0)
        self.solver: osqp.OSQP | None = None

    def bounds(self, box: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        dlo = np.maximum(self.lb_d, -box)
        dhi = np.minimum(self.ub_d, box)
        ns = self.nz - self.N
        lo = np.concatenate([self.lo_fixed, dlo, np.zeros(ns)])
        hi = np.concatenate([self.hi_fixed, dhi, np.full(ns, np.inf)])
        return lo, hi, dlo, dhi

    def solve(self, box: float) -> np.ndarray | None:
        """Step d for trust box ``box`` (None if the QP solver fails)."""
        opts = self.opts
        lo, hi, dlo, dhi = self.bounds(box)
        if opts.qp_solver == "ipm":
            res = solve_qp_ipm(self.P, self.q, self.A, lo, hi, tol=opts.ipm_tol)
            if opts.verbose:
                print(f"[ipm] iter {res.iterations} status {res.status}")
            if res.x is None:
                return None
            z = res.x
        else:
            if self.solver is None:
                self.solver = osqp.OSQP()
                self.solver.setup(self.P, self.q, self.A, lo, hi, verbose=False, eps_abs=opts.osqp_eps,
                                  eps_rel=opts.osqp_eps, max_iter=opts.osqp_max_iter, polishing=True,
                                  adaptive_rho=True, rho=opts.osqp_rho)
            else:
                self.solver.update(l=lo, u=hi)
            res = self.solver.solve(raise_error=False)
            if opts.verbose:
                print(f"[osqp] iter {res.info.iter} status {res.info.status} polish "
                      f"{res.info.status_polish} t {res.info.run_time:.4f}")
            if res.info.status_val not in (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE,
                                           osqp.SolverStatus.OSQP_MAX_ITER_REACHED):
                self.solver = None
                return None
            z = res.x
        d = np.asarray(z[:self.N], dtype=float)
        if not np.all(np.isfinite(d)):
            self.solver = None
            return None
        return np.clip(d, dlo, dhi)


def solve_sqp(problem: TrajOptProblem, X0: np.ndarray, options: SQPOptions | None = None,
              out_of_budget: Callable[[], bool] | None = None) -> TrajOptResult:
    """Solve ``problem`` from initial trajectory ``X0`` (shape (T, n)) by trust-region SQP.

    The first row of X0 is replaced by ``problem.q_start`` and X0 is clipped into the joint limits.
    ``out_of_budget`` (a count-based test, see :mod:`vkc_up.motion.budget`) ends the iterations
    early; the best iterate so far is returned then (it still has to pass the constraint check to
    count as success; if it does not, the lowest-cost feasible iterate seen is returned instead).

    Returns:
        TrajOptResult; ``success`` only if the returned trajectory has every constraint row within
        ``options.cnt_tolerance`` (the final iterate, or, when that one violates a constraint, the
        lowest-cost feasible iterate seen, the initial trajectory included). Never raises for a
        merely infeasible problem (that is a failure with a reason); raises MotionError for
        malformed input.
    """
    return _SQP(problem, X0, options or SQPOptions(), out_of_budget).run()


class _SQP:
    """The state of one :func:`solve_sqp` run (iterate, linearisation, merit, penalty, trust box,
    counters) and its loops: penalty rounds, convexifications, trust-region steps."""

    def __init__(self, problem: TrajOptProblem, X0: np.ndarray, opts: SQPOptions,
                 out_of_budget: Callable[[], bool] | None = None) -> None:
        self.problem, self.opts = problem, opts
        self.out_of_budget = out_of_budget
        self.t0 = time.perf_counter()
        X0 = problem.check_trajectory_shape(X0, "initial trajectory")
        ev = self.ev = _Evaluator(problem)
        self.x = np.clip(X0.ravel().copy(), ev.lb, ev.ub)
        self.mu = opts.initial_merit_coeff
        self.box = opts.initial_trust_box
        self.lins = ev.linearize(self.x)
        self.merit = ev.cost(self.x) + ev.penalty(self.lins, self.mu)
        self.history = [self.merit]
        self.iterations = self.qp_solves = 0
        self.status = ""
        self.best = _BestFeasible(ev, opts.cnt_tolerance)
        self.best.offer(self.x, self.lins, 0)

    def _out_of_time(self) -> bool:
        return self.out_of_budget is not None and self.out_of_budget()

    def run(self) -> TrajOptResult:
        opts, ev = self.opts, self.ev
        for _round in range(opts.max_merit_coeff_increases + 1):
            self._convexify()
            if self.status:
                break
            viol, _ = merit_report(ev.terms, self.lins)
            if within_tolerance(ev.terms, viol, opts.cnt_tolerance):
                self.status = "converged"
                break
            if _round < opts.max_merit_coeff_increases:
                self.mu *= opts.merit_coeff_increase
                self.box = max(self.box, opts.initial_trust_box)  # a fresh region for the new penalty
                self.merit = ev.cost(self.x) + ev.penalty(self.lins, self.mu)
        else:
            self.status = "constraints_violated"
        return self._result()

    def _convexify(self) -> None:
        """Linearise and step until the model promises too little (or a limit sets the status)."""
        opts = self.opts
        while True:
            if self.iterations >= opts.max_iter:
                self.status = "iteration_limit"
                return
            if self._out_of_time():
                self.status = "budget_limit"
                return
            self.iterations += 1
            if self._trust_region(_Subproblem(self.ev, self.x, self.lins, self.mu, opts)) or \
                    self.status:
                return

    def _trust_region(self, sub: _Subproblem) -> bool:
        """Shrink the trust box until a step improves the merit enough (taken; False) or the
        model's improvement is negligible / the box minimal (converged; True)."""
        opts, ev = self.opts, self.ev
        while self.box >= opts.min_trust_box:
            if self.qp_solves >= opts.max_qp_solves:
                self.status = "iteration_limit"
                return False
            d = sub.solve(self.box)
            self.qp_solves += 1
            if d is None:
                self.box *= opts.trust_shrink
                continue
            approx_improve = self.merit - ev.model_merit(self.x, d, self.lins, self.mu)
            if approx_improve < opts.min_approx_improve or \
                    approx_improve < opts.min_approx_improve_frac * abs(self.merit):
                return True
            exact_improve = self.merit - ev.merit(self.x + d, self.mu)
            ratio = exact_improve / approx_improve
            if exact_improve > 0 and ratio >= opts.improve_ratio_threshold:
                self._take(d, ratio)
                return False
            self.box *= opts.trust_shrink
            if self._out_of_time():
                return False
        return True

    def _take(self, d: np.ndarray, ratio: float) -> None:
        opts, ev = self.opts, self.ev
        self.x = self.x + d
        self.lins = ev.linearize(self.x)
        self.merit = ev.cost(self.x) + ev.penalty(self.lins, self.mu)
        self.history.append(self.merit)
        self.best.offer(self.x, self.lins, self.iterations)
        self.box = min(self.box * opts.trust_expand, opts.max_trust_box)
        if opts.verbose:
            print(f"[trajopt] it {self.iterations} mu {self.mu:g} box {self.box:.3g} "
                  f"merit {self.merit:.6g} cost {ev.cost(self.x):.6g} ratio {ratio:.3f}")

    def _result(self) -> TrajOptResult:
        opts, ev, status, best = self.opts, self.ev, self.status, self.best
        x = self.x
        viol, worst = merit_report(ev.terms, self.lins)
        feasible = within_tolerance(ev.terms, viol, opts.cnt_tolerance)
        best_iteration = None
        if status == "converged":
            reason = "converged; all constraints within tolerance"
        else:
            if not status:
                status = "constraints_violated"
            if feasible and status in ("iteration_limit", "budget_limit"):
                reason = f"{status.replace('_', ' ')} reached; constraints satisfied at the last iterate"
            else:
                tols = _tolerances(ev.terms, opts.cnt_tolerance)
                bad = max(viol, key=lambda k: viol[k] - tols.get(k, opts.cnt_tolerance)) if viol else ""
                reason = (f"{status.replace('_', ' ')}: constraint {bad!r} violated by "
                          f"{viol.get(bad, 0):.3g} (worst row {worst}) after {self.iterations} "
                          f"iterations, merit coefficient {self.mu:g}")
                if best.x is not None:
                    # The last iterate traded feasibility for cost; an earlier iterate met every
                    # constraint: return that one (the lowest-cost feasible iterate seen).
                    reason += (f"; returned the best feasible iterate instead (iteration "
                               f"{best.iteration}"
                               f"{', the initial trajectory' if best.iteration == 0 else ''})")
                    x, viol, feasible, best_iteration = best.x, best.viol, True, best.iteration
        X = x.reshape(ev.shape)
        success = feasible and status in ("converged", "iteration_limit", "budget_limit",
                                          "constraints_violated")
        return TrajOptResult(
            trajectory=X, joint_names=tuple(self.problem.joint_names), success=success,
            status=status, reason=reason, cost=self.problem.cost(X), violations=viol,
            iterations=self.iterations, qp_solves=self.qp_solves, merit_coeff=self.mu,
            time_s=time.perf_counter() - self.t0, history=self.history,
            best_feasible_iteration=best_iteration,
        )


class _BestFeasible:
    """The lowest-cost iterate whose every constraint row is within the tolerance (an ℓ1-penalty SQP
    may leave the feasible set when μ is too small for a cost decrease; this keeps what it had)."""

    def __init__(self, ev: _Evaluator, tol: float) -> None:
        self.ev, self.tol = ev, tol
        self.x = self.viol = self.iteration = None
        self.cost = np.inf

    def offer(self, x: np.ndarray, lins: list[Linearization], iteration: int) -> None:
        viol, _ = merit_report(self.ev.terms, lins)
        if within_tolerance(self.ev.terms, viol, self.tol):
            cost = self.ev.cost(x)
            if cost < self.cost:
                self.x, self.viol, self.iteration, self.cost = x.copy(), viol, iteration, cost
