"""A sparse primal-dual interior-point QP solver (Mehrotra predictor-corrector) for the SQP subproblems.

Solves ``min ½ xᵀPx + qᵀx  s.t.  l <= A x <= u`` (rows with ``l == u`` are equalities, infinite bounds
are dropped) — the same data OSQP takes. Why a second solver: the trust-region subproblems of
trajopt mix a small quadratic with large ℓ1 penalty slopes (μκ up to 1e5), on which ADMM needs
thousands of iterations for even 1e-3 accuracy, while an interior-point method reaches 1e-8 in
15-30 Newton steps, each one sparse LU (SuperLU via :func:`scipy.sparse.linalg.splu`) of the reduced KKT matrix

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


# long: one primal-dual interior-point iteration (residuals, Newton system, step, update) reads as one algorithm
def solve_qp_ipm(P: sp.spmatrix, q: np.ndarray, A: sp.spmatrix, l: np.ndarray, u: np.ndarray, *,  # noqa: PLR0915
                 tol: float = 1e-7, max_iter: int = 60, reg: float = 1e-10) -> QPResult:
    """Interior-point solution of ``min ½ xᵀPx + qᵀx, l <= Ax <= u`` (P symmetric PSD, full or upper).

    Rows of A with a single entry are turned into variable bounds (diagonal terms in the Newton
    system); variables whose bounds coincide are eliminated.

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
    n_all = P.shape[0]
    l = np.asarray(l, float)
    u = np.asarray(u, float)
    q = np.asarray(q, float)
    # single-entry rows -> variable bounds
    nnz_row = np.diff(A.indptr)
    single = nnz_row == 1
    lb = np.full(n_all, -np.inf)
    ub = np.full(n_all, np.inf)
    if np.any(single):
        rows = np.flatnonzero(single)
        cols = A.indices[A.indptr[rows]]
        vals = A.data[A.indptr[rows]]
        lo_r = np.where(vals > 0, l[rows] / vals, u[rows] / vals)
        hi_r = np.where(vals > 0, u[rows] / vals, l[rows] / vals)
        np.maximum.at(lb, cols, lo_r)
        np.minimum.at(ub, cols, hi_r)
    if np.any(lb > ub + 1e-12):
        return QPResult(None, "failed", 0)
    general = ~single & (nnz_row > 0)
    A = A[general]
    l, u = l[general], u[general]
    # eliminate fixed variables
    fixed = np.isfinite(lb) & np.isfinite(ub) & (ub - lb <= 1e-12)
    free = ~fixed
    xf = np.where(fixed, lb, 0.0)
    Pc = P.tocsc()
    q_red = (q + Pc[:, fixed] @ xf[fixed])[free] if np.any(fixed) else q
    P = Pc[free][:, free].tocsr() if np.any(fixed) else P
    Acsc = A.tocsc()
    shift = Acsc[:, fixed] @ xf[fixed] if np.any(fixed) else np.zeros(A.shape[0])
    A = Acsc[:, free].tocsr() if np.any(fixed) else A
    l, u = l - shift, u - shift
    lb, ub = lb[free], ub[free]
    q = q_red
    n = P.shape[0]
    eq = np.isfinite(l) & np.isfinite(u) & (np.abs(u - l) <= 1e-12)
    up = np.isfinite(u) & ~eq
    lo = np.isfinite(l) & ~eq
    Ae = A[eq]
    be = u[eq]
    G = sp.vstack([A[up], -A[lo]], format="csr")
    h = np.concatenate([u[up], -l[lo]])
    L = np.flatnonzero(np.isfinite(lb))
    U = np.flatnonzero(np.isfinite(ub))
    me, mg = Ae.shape[0], G.shape[0]
    mi = mg + L.size + U.size
    GT = G.T.tocsr()
    AeT = Ae.T.tocsr()
    h_all = np.concatenate([h, -lb[L], ub[U]])

    def Gx(x):
        return np.concatenate([G @ x, -x[L], x[U]])

    def GTz(z):
        out = GT @ z[:mg] if mg else np.zeros(n)
        out = out.copy()
        np.subtract.at(out, L, z[mg:mg + L.size])
        np.add.at(out, U, z[mg + L.size:])
        return out

    x = np.clip(np.zeros(n), np.where(np.isfinite(lb), lb, -np.inf), np.where(np.isfinite(ub), ub, np.inf))
    x = np.where(np.isfinite(lb) & np.isfinite(ub), 0.5 * (lb + ub), x)
    y = np.zeros(me)
    s = np.maximum(h_all - Gx(x), 1.0)
    z = np.ones(mi)
    scale = max(1.0, float(np.max(np.abs(q))) if q.size else 1.0)
    hscale = max(1.0, float(np.max(np.abs(h_all), initial=1.0)))
    it = 0

    def finish(xr, status):
        full = xf.copy()
        full[free] = xr
        return QPResult(full, status, it)

    # Fixed sparsity of the KKT matrix K = [[P + GᵀWG + D, Aeᵀ], [Ae, -δI]] (lower+upper, CSC):
    # every Newton step only recomputes its values with one bincount.
    Pc = sp.coo_matrix(P)
    Gc = G.tocsr()
    lens = np.diff(Gc.indptr).astype(np.int64)
    rr = np.repeat(np.arange(mg), lens * lens)
    start = np.repeat(np.cumsum(lens * lens) - lens * lens, lens * lens)
    k = np.arange(rr.size) - start
    Lr = lens[rr]
    pa = Gc.indptr[rr] + k // np.maximum(Lr, 1)
    pb = Gc.indptr[rr] + k % np.maximum(Lr, 1)
    ii, jj = Gc.indices[pa], Gc.indices[pb]
    gg = Gc.data[pa] * Gc.data[pb]
    Aec = sp.coo_matrix(Ae)
    dim = n + me
    diag_idx = np.arange(n)
    ereg_idx = np.arange(n, dim)
    rows_all = np.concatenate([Pc.row, ii, diag_idx, n + Aec.row, Aec.col, ereg_idx])
    cols_all = np.concatenate([Pc.col, jj, diag_idx, Aec.col, n + Aec.row, ereg_idx])
    lin = cols_all.astype(np.int64) * dim + rows_all
    uniq, inv = np.unique(lin, return_inverse=True)
    k_rows = (uniq % dim).astype(np.int32)
    k_cols = (uniq // dim).astype(np.int64)
    k_indptr = np.searchsorted(k_cols, np.arange(dim + 1)).astype(np.int32)
    n_p, n_g = Pc.nnz, rr.size
    fixed_vals = np.concatenate([Pc.data, np.zeros(n_g), np.zeros(n), Aec.data, Aec.data,
                                 np.full(me, -reg)])
    Lw = np.zeros(n)

    for it in range(1, max_iter + 1):
        rd = P @ x + q + (AeT @ y if me else 0.0) + GTz(z)
        re = Ae @ x - be if me else np.zeros(0)
        ri = Gx(x) + s - h_all
        mu = float(s @ z) / max(mi, 1)
        if (np.max(np.abs(rd), initial=0.0) <= tol * scale and np.max(np.abs(re), initial=0.0) <= tol
                and np.max(np.abs(ri), initial=0.0) <= tol * hscale and mu <= tol):
            return finish(x, "solved")
        w = z / s
        diag = Lw.copy()
        diag[L] += w[mg:mg + L.size]
        diag[U] += w[mg + L.size:]
        vals = fixed_vals.copy()
        vals[n_p:n_p + n_g] = w[rr] * gg
        vals[n_p + n_g:n_p + n_g + n] = diag + reg
        K = sp.csc_matrix((np.bincount(inv, weights=vals, minlength=uniq.size), k_rows, k_indptr),
                          shape=(dim, dim))
        try:
            lu = spla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError:
            return QPResult(None, "failed", it)

        def newton(rc):
            r1 = -rd - GTz(w * ri - rc / s)
            rhs = np.concatenate([r1, -re]) if me else r1
            sol = lu.solve(rhs)
            dx = sol[:n]
            dy = sol[n:] if me else np.zeros(0)
            dz = w * (Gx(dx) + ri) - rc / s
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
        a = min(1.0, 0.99 * min(max_step(s, ds), max_step(z, dz)))
        x = x + a * dx
        y = y + a * dy
        z = z + a * dz
        s = s + a * ds
        if not (np.all(np.isfinite(x)) and np.all(s > 0) and np.all(z > 0)):
            return QPResult(None, "failed", it)
    return finish(x, "max_iter")
