"""A sparse primal-dual interior-point QP solver (Mehrotra predictor-corrector) for the SQP subproblems.

Solves ``min ½ xᵀPx + qᵀx  s.t.  l <= A x <= u`` (rows with ``l == u`` are equalities, infinite bounds
are dropped) — the same data OSQP takes. Why a second solver: the trust-region subproblems of
trajopt mix a small quadratic with large ℓ1 penalty slopes (μκ up to 1e5), on which ADMM needs
thousands of iterations for even 1e-3 accuracy (measured on dumped drawer/door subproblems; see the
benchmark notes), while an interior-point method reaches 1e-8 in 15-30 Newton steps, each one sparse
LU (SuperLU via :func:`scipy.sparse.linalg.splu`) of the reduced KKT matrix

    [ P + Gᵀ W G   Aₑᵀ ]
    [ Aₑ           -δI ]      W = Z S⁻¹,

with G the inequality rows, Aₑ the equality rows and a tiny regularisation δ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["QPResult", "solve_qp_ipm"]


@dataclass
class QPResult:
    """Solution of :func:`solve_qp_ipm`: ``x``, ``status`` ("solved", "max_iter", "failed"), iterations."""

    x: np.ndarray | None
    status: str
    iterations: int


def solve_qp_ipm(P: sp.spmatrix, q: np.ndarray, A: sp.spmatrix, l: np.ndarray, u: np.ndarray, *,
                 tol: float = 1e-8, max_iter: int = 60, reg: float = 1e-10) -> QPResult:
    """Interior-point solution of ``min ½ xᵀPx + qᵀx, l <= Ax <= u`` (P symmetric PSD, full or upper).

    Args:
        P, q, A, l, u: the QP (sparse P and A).
        tol: stopping tolerance on the scaled residuals and the complementarity gap.
        max_iter: Newton iterations.
        reg: primal/dual regularisation of the KKT matrix.
    """
    P = sp.csr_matrix(P)
    if (abs(P - P.T) > 1e-12).nnz:  # upper-triangular input (OSQP style): symmetrise
        P = sp.triu(P) + sp.triu(P, 1).T
    A = sp.csr_matrix(A)
    n = P.shape[0]
    l = np.asarray(l, float)
    u = np.asarray(u, float)
    eq = np.isfinite(l) & np.isfinite(u) & (np.abs(u - l) <= 1e-12)
    up = np.isfinite(u) & ~eq
    lo = np.isfinite(l) & ~eq
    Ae = A[eq]
    be = u[eq]
    G = sp.vstack([A[up], -A[lo]], format="csr")
    h = np.concatenate([u[up], -l[lo]])
    me, mi = Ae.shape[0], G.shape[0]
    GT = G.T.tocsr()
    AeT = Ae.T.tocsr()
    x = np.zeros(n)
    y = np.zeros(me)
    s = np.maximum(h - G @ x, 1.0)
    z = np.ones(mi)
    scale = max(1.0, float(np.max(np.abs(q))) if q.size else 1.0)
    it = 0
    for it in range(1, max_iter + 1):
        rd = P @ x + q + (AeT @ y if me else 0.0) + (GT @ z if mi else 0.0)
        re = Ae @ x - be if me else np.zeros(0)
        ri = G @ x + s - h
        mu = float(s @ z) / max(mi, 1)
        if (np.max(np.abs(rd), initial=0.0) <= tol * scale and np.max(np.abs(re), initial=0.0) <= tol
                and np.max(np.abs(ri), initial=0.0) <= tol * max(1.0, float(np.max(np.abs(h), initial=1.0)))
                and mu <= tol):
            return QPResult(x, "solved", it)
        w = z / s
        H = (P + GT @ sp.diags(w) @ G + reg * sp.identity(n)).tocsc()
        if me:
            K = sp.bmat([[H, AeT], [Ae, -reg * sp.identity(me)]], format="csc")
        else:
            K = H
        try:
            lu = spla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError:
            return QPResult(None, "failed", it)

        def newton(rc):
            r1 = -rd - GT @ (w * ri - rc / s)
            rhs = np.concatenate([r1, -re]) if me else r1
            sol = lu.solve(rhs)
            dx = sol[:n]
            dy = sol[n:] if me else np.zeros(0)
            dz = w * (G @ dx + ri) - rc / s
            ds = -(rc + s * dz) / z
            return dx, dy, dz, ds

        def max_step(v, dv):
            neg = dv < 0
            return min(1.0, float(np.min(-v[neg] / dv[neg]))) if np.any(neg) else 1.0

        dx, dy, dz, ds = newton(s * z)  # affine (predictor)
        a_aff = min(max_step(s, ds), max_step(z, dz))
        mu_aff = float((s + a_aff * ds) @ (z + a_aff * dz)) / max(mi, 1)
        sigma = (mu_aff / mu) ** 3 if mu > 0 else 0.0
        dx, dy, dz, ds = newton(s * z + ds * dz - sigma * mu)  # combined (corrector)
        a = 0.99 * min(max_step(s, ds), max_step(z, dz))
        a = min(a, 1.0)
        x = x + a * dx
        y = y + a * dy
        z = z + a * dz
        s = s + a * ds
        if not (np.all(np.isfinite(x)) and np.all(s > 0) and np.all(z > 0)):
            return QPResult(None, "failed", it)
    return QPResult(x, "max_iter", it)
