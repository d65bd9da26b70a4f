"""Jerk-limited trajectories with Ruckig (community edition, state to state), following TOPPRA.

Ruckig's community edition plans from one kinematic state (q, q̇, q̈) to another in minimum time
under velocity, acceleration and jerk limits, with no intermediate waypoints. This backend uses it
**segment by segment between knots of a jerk-bounded TOPPRA reference**, on the control-rate grid:

1. TOPPRA (see :mod:`vkc_up.timing.toppra_backend`) times the path with reduced limits
   (``velocity_scale``, ``acceleration_scale``, default 0.85 each; the acceleration scale is lowered
   per joint further so that every reference state is one Ruckig can stop from without exceeding the
   velocity limit: v_ref + a_ref² / (2 j) ≤ v_max), plus a corner cap on the path velocity,
   |q‴(s)| ṡ³ ≤ ``corner_jerk_share`` (0.5) · j_max — the one jerk term smoothing in time cannot
   reduce — held over the distance travelled in ``corner_hold_factor`` (0.5) smoothing windows, so
   smoothing does not average faster neighbours into a corner.
2. The reference is that s(t) smoothed by a moving average in time (:func:`smoothed_reference`): it
   stays exactly on the path spline, and its jerk q⃛ = q' s⃛ + 3 q'' ṡ s̈ + q‴ ṡ³ is brought within
   ``jerk_fill`` (0.9) of every joint's limit by growing the window. TOPPRA's own output has a step in
   path acceleration at every gridpoint, which no finite jerk can follow.
3. Every ``knot_stride``-th reference sample (default 10, i.e. every 0.2 s at 50 Hz) becomes a
   Ruckig target state (position, velocity, acceleration; the last is the rest state at the path end).
   Ruckig, with ``DurationDiscretization.Discrete``, returns per knot a time-synchronised jerk-limited
   segment whose duration is a multiple of the control period, under the *full* limits. The
   trajectory is the concatenation; its continuous representation (:class:`RuckigEvaluator`) is the
   exact piecewise-cubic of the Ruckig profiles. The community edition ignores position limits, so a
   piece whose position extrema leave them (a path the planner clamped to a joint limit) is re-planned
   through every reference sample of its span.

Why knots of a smoothed reference: the community edition has no waypoints, so the path must be
handed to Ruckig as a sequence of target states. Used as an online generator (``Ruckig.update``
every cycle with the next reference sample as target) it lags its target and cuts corners of the
collision-checked path; a knot that is a full state (q, q̇, q̈) *of the path* makes each piece start
and end on it, and the jerk limits keep the piece between two nearby knots close to it. Those knot
states must be ones a jerk-limited profile can reach, hence the smoothing: TOPPRA's own output
steps its path acceleration at every gridpoint, and knots on it force detours. The stride trades
Ruckig calls against nothing measurable in duration or path distance, so it is coarse by default
(``benchmarks/timing_bench.py`` compares strides and the online generator; the figures are in
``benchmarks/README.md``).

Why those shares: q‴ ṡ³ is the only jerk term that smoothing in time cannot reduce, so it gets a
fixed share of each jerk limit at corners and the rest is left to the terms the window shapes; a
larger share or a shorter hold gives shorter trajectories until verification starts to fail and
forces retries, and the defaults sit where the recorded experiment paths (``tests/timing/data``)
all pass on the first try.

If Ruckig rejects a target (``RuckigError``), the reference cannot be smoothed within the jerk limits,
or the result fails verification, the reference is recomputed with the scales multiplied by
``shrink`` (up to ``retries`` times) before a TimingError is raised.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.limits import LimitArrays
from vkc_up.timing.path import GeometricPath
from vkc_up.timing.toppra_backend import ConstAccelEvaluator, ToppraOptions, solve_toppra
from vkc_up.timing.trajectory import Trajectory, uniform_times


@dataclass(frozen=True)
class RuckigOptions:
    """Options of the Ruckig backend.

    Attributes:
        knot_stride: Reference samples (control periods) between Ruckig targets.
        velocity_scale: Fraction of the velocity limit the TOPPRA reference may use.
        acceleration_scale: Fraction of the acceleration limit the TOPPRA reference may use.
        stop_margin: The reference keeps v_ref + a_ref²/(2j) ≤ (1 - stop_margin) · v_max per joint.
        substeps: Fine samples per control period used to smooth the reference.
        jerk_fill: The smoothed reference may use this fraction of each jerk limit.
        max_window_growth: How often the smoothing window may grow by 1.5×.
        corner_jerk_share: Share of each jerk limit the q‴ ṡ³ term may take at corners (it caps the
            reference's path velocity there, see :func:`~vkc_up.timing.toppra_backend.solve_toppra`).
        corner_hold_factor: Each corner cap holds over this many initial smoothing windows of travel.
        position_margin: A knot-to-knot piece whose position extrema leave the position limits by more
            than this is replaced by pieces to every reference sample of its span (Ruckig's community
            edition ignores position limits).
        retries: How often to retry with smaller scales after a failure.
        shrink: Factor applied to both scales on each retry.
        toppra: Options of the TOPPRA reference (its attempts are reused).
    """

    knot_stride: int = 10
    velocity_scale: float = 0.85
    acceleration_scale: float = 0.85
    stop_margin: float = 0.02
    substeps: int = 10
    jerk_fill: float = 0.9
    max_window_growth: int = 6
    corner_jerk_share: float = 0.5
    corner_hold_factor: float = 0.5
    position_margin: float = 5e-5
    retries: int = 3
    shrink: float = 0.7
    toppra: ToppraOptions = ToppraOptions()


class RuckigEvaluator:
    """Continuous representation: the concatenated Ruckig segments, evaluated at any time.

    Each Ruckig profile is a sequence of constant-jerk phases (after an optional brake
    pre-trajectory), each with its start state (p, v, a). They are flattened per DoF into global phase
    tables, so evaluation is exact and vectorised: x(τ) = p + v τ + a τ²/2 + j τ³/6 within a phase.
    :meth:`at_time_reference` evaluates through Ruckig's own ``Trajectory.at_time`` (for tests).
    """

    def __init__(self, segments: list, starts: np.ndarray, dof: int):
        self.segments = segments
        self.starts = np.asarray(starts, float)
        self.durations = np.array([s.duration for s in segments])
        self.dof = dof
        tables = [([], [], [], [], []) for _ in range(dof)]  # start time, p, v, a, j
        for seg, t0 in zip(segments, self.starts):
            for d, prof in enumerate(seg.profiles[0]):
                ts, ps, vs, as_, js = tables[d]
                now = t0
                parts = []
                brake = prof.brake
                if brake.duration > 0.0:
                    parts.append(brake)
                parts.append(prof)
                for part in parts:
                    pt, pj, pp, pv, pa = part.t, part.j, part.p, part.v, part.a  # one copy each
                    for k, dt in enumerate(pt):
                        if dt > 0.0:
                            ts.append(now)
                            ps.append(pp[k])
                            vs.append(pv[k])
                            as_.append(pa[k])
                            js.append(pj[k])
                            now += dt
                end = t0 + seg.duration
                if now < end - 1e-12:  # profile shorter than the synchronised segment: hold its end state
                    if ts and ts[-1] >= t0:
                        pe, ve, ae = _advance(ps[-1], vs[-1], as_[-1], js[-1], now - ts[-1])
                    else:
                        pe, ve, ae = prof.p[-1], prof.v[-1], prof.a[-1]  # never moved: its end state
                    ts.append(now)
                    ps.append(pe)
                    vs.append(ve)
                    as_.append(ae)
                    js.append(0.0)
        p0 = segments[0].at_time(0.0)[0]
        for d, tab in enumerate(tables):
            if not tab[0]:  # this DoF never moves: hold its start
                for col, value in zip(tab, (0.0, p0[d], 0.0, 0.0, 0.0)):
                    col.append(value)
        self._tables = [tuple(np.array(x, float) for x in tab) for tab in tables]

    @property
    def duration(self) -> float:
        return float(self.starts[-1] + self.durations[-1])

    def max_profile_jerk(self) -> np.ndarray:
        """Largest |jerk| of any phase of nonzero duration, per DoF."""
        return np.array([np.abs(tab[4]).max() if tab[4].size else 0.0 for tab in self._tables])

    def __call__(self, t: np.ndarray):
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        m = len(t)
        q = np.empty((m, self.dof))
        qd = np.empty((m, self.dof))
        qdd = np.empty((m, self.dof))
        qddd = np.empty((m, self.dof))
        for d, (ts, p, v, a, j) in enumerate(self._tables):
            k = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 1)
            tau = t - ts[k]
            q[:, d] = p[k] + tau * (v[k] + tau * (a[k] / 2.0 + tau * j[k] / 6.0))
            qd[:, d] = v[k] + tau * (a[k] + tau * j[k] / 2.0)
            qdd[:, d] = a[k] + tau * j[k]
            qddd[:, d] = j[k]
        return q, qd, qdd, qddd

    def at_time_reference(self, t: np.ndarray):
        """(q, qd, qdd) through Ruckig's ``Trajectory.at_time`` (slow; for cross-checks)."""
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        idx = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.segments) - 1)
        local = np.minimum(t - self.starts[idx], self.durations[idx])
        rows = [self.segments[i].at_time(float(x)) for i, x in zip(idx, local)]
        return tuple(np.array([r[k] for r in rows]) for k in range(3))


def _advance(p: float, v: float, a: float, j: float, tau: float) -> tuple[float, float, float]:
    return (p + tau * (v + tau * (a / 2.0 + tau * j / 6.0)), v + tau * (a + tau * j / 2.0), a + tau * j)


def smoothed_reference(sol, lim: LimitArrays, rate_hz: float, opts: RuckigOptions):
    """A jerk-bounded reference on the path: TOPPRA's s(t) smoothed by a moving average.

    TOPPRA's path acceleration s̈(t) is piecewise constant, so no finite jerk follows it. The reference
    is s_w(t) = (1/w) ∫_{t-w}^{t} s(u) du (s held at its end values outside [0, T]): its s̈ is continuous
    and its s⃛ is bounded by the jumps of s̈ over w. It stays exactly on the path, q_ref = q(s_w(t)),
    with joint derivatives (primes: d/ds)

        q̇ = q' ṡ,   q̈ = q' s̈ + q'' ṡ²,   q⃛ = q' s⃛ + 3 q'' ṡ s̈ + q''' ṡ³.

    The window starts at w = 1.25 · max_j 2 a_ref,j / j_max,j (rounded up to control periods) and grows
    by 1.5× until the reference's jerk is within ``jerk_fill`` of every joint's limit. The duration grows
    by w.

    Returns:
        (knot times on the control grid, q, q̇, q̈ there, window in s), or a string saying why not.
    """
    sub = opts.substeps
    dt = 1.0 / rate_hz
    raw = ConstAccelEvaluator(sol.path, sol.gridpoints, sol.sd)
    n = max(1, math.ceil(raw.raw_duration * rate_hz - 1e-9))
    f = n / (raw.raw_duration * rate_hz)
    h = dt / sub
    tf = np.arange(n * sub + 1) * h
    s, sd, sdd = raw.path_parameter(tf / f)
    sd, sdd = sd / f, sdd / f**2
    path = sol.path
    d1_max = np.abs(path(sol.gridpoints, 1)).max(axis=0)
    a_ref = np.abs(sdd).max() * d1_max
    w_s = 1.25 * float(np.max(2.0 * np.minimum(a_ref, lim.acceleration) / lim.jerk))
    for _ in range(opts.max_window_growth + 1):
        w = max(2, math.ceil(w_s / dt)) * sub  # samples, whole control periods
        s_w = _moving_average(s, w, s[0], s[-1])
        sd_w = _moving_average(sd, w, 0.0, 0.0)
        sdd_w = _moving_average(sdd, w, 0.0, 0.0)
        sddd_w = np.gradient(sdd_w, h)
        q1 = path(s_w, 1)
        q2 = path(s_w, 2)
        q3 = path.cspl(s_w, 3)
        jerk = q1 * sddd_w[:, None] + 3.0 * q2 * (sd_w * sdd_w)[:, None] + q3 * (sd_w**3)[:, None]
        if np.all(np.abs(jerk).max(axis=0) <= opts.jerk_fill * lim.jerk):
            idx = np.arange(0, len(s_w), sub)
            qd = q1[idx] * sd_w[idx, None]
            qdd = q1[idx] * sdd_w[idx, None] + q2[idx] * (sd_w[idx] ** 2)[:, None]
            return idx * h, path(s_w[idx]), qd, qdd, w * h
        w_s *= 1.5
    return f"no smoothing window up to {w * h:.3g}s brings the reference within the jerk limits"


def _moving_average(x: np.ndarray, w: int, before: float, after: float) -> np.ndarray:
    """Causal moving average over w samples of x, extended by ``before`` / ``after``: len(x) + w values.

    Output i averages the extended samples i + 1 … i + w, where x[0] is extended sample w.
    """
    ext = np.concatenate([np.full(w, before), x, np.full(w, after)])
    c = np.concatenate([[0.0], np.cumsum(ext)])
    out = (c[w + 1 :] - c[1:-w]) / w
    return out[: len(x) + w]


def _initial_window(lim: LimitArrays, a_scale: np.ndarray) -> float:
    """First smoothing window: 1.25 · max_j 2 a_ref,j / j_max,j (s)."""
    return 1.25 * float(np.max(2.0 * a_scale * lim.acceleration / lim.jerk))


def reference_acceleration_scales(lim: LimitArrays, vs: float, as_: float, margin: float) -> np.ndarray:
    """Per-joint acceleration scale of the TOPPRA reference: v_ref + a_ref²/(2j) ≤ (1 - margin) v_max.

    Every reference state is then one Ruckig can stop from without exceeding the velocity limit.

    Args:
        lim: The joints' limits.
        vs: Velocity scale of the reference.
        as_: Acceleration scale before the stopping bound (the result never exceeds it).
        margin: Share of the velocity limit kept free.
    """
    room = np.maximum((1.0 - margin - vs) * lim.velocity, 0.0)
    a_ok = np.sqrt(2.0 * lim.jerk * room)
    return np.minimum(as_, a_ok / lim.acceleration)


def _knot_indices(n: int, stride: int) -> list[int]:
    """Every ``stride``-th reference sample after the start, and always the last one (``n``)."""
    knots = list(range(stride, n + 1, stride))
    if not knots or knots[-1] != n:
        knots.append(n)
    return knots


@dataclass(frozen=True)
class _Scales:
    """The reference's share of the limits on one try (all shrink together on a retry)."""

    velocity: float
    acceleration: float
    corner_share: float

    def shrunk(self, factor: float) -> _Scales:
        return _Scales(self.velocity * factor, self.acceleration * factor, self.corner_share * factor)

    def label(self) -> str:
        return f"scales v {self.velocity:.3g}, a {self.acceleration:.3g}"


class _KnotFollower:
    """Ruckig segments from knot to knot of a reference, inside the position limits.

    Args:
        gp: The path (its first waypoint is the start state, at rest).
        lim: The full limits Ruckig plans under.
        dt: Control period.
        margin: Position-limit margin (``RuckigOptions.position_margin``).
        reference: (knot times, q, q̇, q̈) of the reference samples.
    """

    def __init__(self, gp: GeometricPath, lim: LimitArrays, dt: float, margin: float, reference):
        from ruckig import DurationDiscretization, InputParameter, Ruckig

        self.dof = gp.dof
        self.lim = lim
        self.margin = margin
        self.tk, self.rq, self.rqd, self.rqdd = reference
        self.otg = Ruckig(self.dof, dt)
        self.inp = InputParameter(self.dof)
        self.inp.max_velocity = lim.velocity
        self.inp.max_acceleration = lim.acceleration
        self.inp.max_jerk = lim.jerk
        self.inp.duration_discretization = DurationDiscretization.Discrete
        self.state = (gp.waypoints[0].copy(), np.zeros(self.dof), np.zeros(self.dof))
        self.segments: list = []
        self.starts: list[float] = []
        self.now = 0.0

    def plan_to(self, i: int):
        """A Ruckig segment from the current state to reference sample ``i``, or why not."""
        from ruckig import Result, RuckigError
        from ruckig import Trajectory as RuckigTrajectory

        inp = self.inp
        inp.current_position, inp.current_velocity, inp.current_acceleration = self.state
        inp.target_position, inp.target_velocity, inp.target_acceleration = (
            self.rq[i], self.rqd[i], self.rqdd[i]
        )
        seg = RuckigTrajectory(self.dof)
        try:
            res = self.otg.calculate(inp, seg)
        except RuckigError as exc:
            return f"knot at reference t={self.tk[i]:.3f}s: {str(exc).strip()}"
        if res not in (Result.Working, Result.Finished):
            return f"knot at reference t={self.tk[i]:.3f}s: ruckig result {res}"
        return seg

    def leaves_limits(self, seg) -> bool:
        ext = seg.position_extrema
        lo = np.array([e.min for e in ext])
        hi = np.array([e.max for e in ext])
        m = self.margin
        return bool(np.any(lo < self.lim.lower - m) or np.any(hi > self.lim.upper + m))

    def append(self, seg) -> None:
        self.segments.append(seg)
        self.starts.append(self.now)
        self.now += seg.duration
        p, v, a = seg.at_time(seg.duration)
        self.state = (np.array(p), np.array(v), np.array(a))

    def follow(self, knots: list[int]) -> str | None:
        """Plan through ``knots`` in order; None when done, else why a knot failed."""
        prev = 0
        for i in knots:
            seg = self.plan_to(i)
            if isinstance(seg, str):
                return seg
            if i - prev <= 1 or not self.leaves_limits(seg):
                self.append(seg)
            else:
                # Ruckig (community) does not enforce position limits: near a limit, follow every
                # reference sample of this span instead, so the jerk-limited pieces stay inside.
                for j in range(prev + 1, i + 1):
                    seg = self.plan_to(j)
                    if isinstance(seg, str):
                        return seg
                    self.append(seg)
            prev = i
        return None


class _RuckigTimer:
    """One :func:`parameterize_ruckig` call: tries with shrinking scales until one is accepted."""

    def __init__(self, gp, lim, rate_hz, opts: RuckigOptions, accept):
        self.gp, self.lim, self.rate_hz, self.opts, self.accept = gp, lim, rate_hz, opts, accept
        self.dt = 1.0 / rate_hz
        self.outcomes: list[str] = []

    def run(self) -> Trajectory:
        opts = self.opts
        t_start = time.perf_counter()
        scales = _Scales(opts.velocity_scale, opts.acceleration_scale, opts.corner_jerk_share)
        for retry in range(opts.retries + 1):
            if retry:
                scales = scales.shrunk(opts.shrink)
            traj = self.attempt(retry, scales)
            if traj is not None:
                traj.info["compute_s"] = time.perf_counter() - t_start
                return traj
        gp = self.gp
        raise TimingError(
            f"Ruckig could not time the path ({len(gp.waypoints)} waypoints, joints {list(gp.joint_names)})"
            f" after {opts.retries + 1} tries: " + " | ".join(self.outcomes)
        )

    def reference(self, retry: int, scales: _Scales, a_scale: np.ndarray):
        """TOPPRA under the reduced limits, trying each configured attempt; None if all fail."""
        opts, lim = self.opts, self.lim
        for attempt in opts.toppra.attempts:
            try:
                return solve_toppra(
                    self.gp, lim, attempt, opts.toppra, scales.velocity, a_scale,
                    scales.corner_share * lim.jerk,
                    hold_time=opts.corner_hold_factor * _initial_window(lim, a_scale),
                )
            except TimingError as exc:
                self.outcomes.append(f"retry {retry}: reference {exc}")
        return None

    def attempt(self, retry: int, scales: _Scales) -> Trajectory | None:
        """One try with ``scales``; None (and a line in ``outcomes``) when it fails."""
        opts, lim, gp = self.opts, self.lim, self.gp
        a_scale = reference_acceleration_scales(lim, scales.velocity, scales.acceleration, opts.stop_margin)
        if np.any(a_scale <= 1e-6):
            self.outcomes.append(f"retry {retry}: jerk limits leave no acceleration for the reference")
            return None
        t_ref = time.perf_counter()
        sol = self.reference(retry, scales, a_scale)
        if sol is None:
            return None
        ref = smoothed_reference(sol, lim, self.rate_hz, opts)
        if isinstance(ref, str):
            self.outcomes.append(f"retry {retry} ({scales.label()}): {ref}")
            return None
        tk, rq, rqd, rqdd, window = ref
        n = len(tk) - 1
        rq[-1] = gp.waypoints[-1]
        rqd[-1] = 0.0
        rqdd[-1] = 0.0
        t_ruckig, c_ruckig = time.perf_counter(), time.process_time()
        follower = _KnotFollower(gp, lim, self.dt, opts.position_margin, (tk, rq, rqd, rqdd))
        failed = follower.follow(_knot_indices(n, opts.knot_stride))
        if failed is not None:
            self.outcomes.append(f"retry {retry} ({scales.label()}): ruckig {failed}")
            return None
        t_eval, c_eval = time.perf_counter(), time.process_time()
        ev = RuckigEvaluator(follower.segments, np.array(follower.starts), gp.dof)
        traj = self.trajectory(ev, retry, scales, n * self.dt, window)
        over = ev.max_profile_jerk() > lim.jerk * (1 + 1e-9)
        if over.any():
            j = int(np.flatnonzero(over)[0])
            self.outcomes.append(
                f"retry {retry}: a Ruckig profile exceeds the jerk limit of '{gp.joint_names[j]}'"
            )
            return None
        t_verify = time.perf_counter()
        traj.info.update(
            reference_s=t_ruckig - t_ref,
            ruckig_s=t_eval - t_ruckig,
            ruckig_cpu_s=c_eval - c_ruckig,
            evaluator_s=t_verify - t_eval,
        )
        if self.accept is not None:
            report = self.accept(traj)
            if not report.ok:
                self.outcomes.append(f"retry {retry}: verification failed: " + "; ".join(report.violations))
                return None
            traj.report = report
        traj.info["verify_s"] = time.perf_counter() - t_verify
        return traj

    def trajectory(self, ev: RuckigEvaluator, retry: int, scales: _Scales, ref_duration: float,
                   window: float) -> Trajectory:
        """The control-rate samples of ``ev`` with what this try used in ``info``."""
        gp = self.gp
        t = uniform_times(ev.duration, self.rate_hz)
        q, qd, qdd, qddd = ev(t)
        return Trajectory(
            joint_names=gp.joint_names, t=t, q=q, qd=qd, qdd=qdd, qddd=qddd, method="ruckig",
            rate_hz=float(self.rate_hz), evaluate=ev,
            info={
                "reference_duration_s": ref_duration,
                "smoothing_window_s": window,
                "segments": len(ev.segments),
                "knot_stride": self.opts.knot_stride,
                "velocity_scale": scales.velocity,
                "acceleration_scale": scales.acceleration,
                "retries": retry,
                "failed_attempts": list(self.outcomes),
                "max_profile_jerk": dict(zip(gp.joint_names, ev.max_profile_jerk().tolist())),
            },
        )


def parameterize_ruckig(
    gp: GeometricPath,
    lim: LimitArrays,
    rate_hz: float,
    options: RuckigOptions | None = None,
    accept: Callable[[Trajectory], object] | None = None,
) -> Trajectory:
    """Jerk-limited trajectory along ``gp`` (see the module docstring).

    Raises:
        TimingError: The reference or Ruckig failed on every retry; the message lists why.
    """
    opts = options if options is not None else RuckigOptions()
    if opts.knot_stride < 1:
        raise TimingError(f"RuckigOptions.knot_stride must be ≥ 1, got {opts.knot_stride}")
    return _RuckigTimer(gp, lim, rate_hz, opts, accept).run()
