"""Compiled kernel behind the converged fit's merit (numba, cached on disk).

For a population of parameter vectors it returns, per start and per response (STHT, DPMI, APM),
the sum of squared residuals J, its gradient and its Gauss-Newton Hessian with respect to the
search coordinates s of :class:`seatvib.fit.ParamMap` -- what ``seatvib.fit._Merit`` needs each
Levenberg-Marquardt iteration -- in one pass that never stores the (start, frequency, parameter)
Jacobian. It computes exactly what the numpy path does (``seatvib.frf.body_frf_jacobian`` and
``seatvib.fit._Residuals``, chain rule through ``ParamMap.of_s``) and is tested against it
(``tests/test_fit_kernel.py``):

    A(w) T = r(w),  A = K - w^2 M + jw C,  r = b_k + jw b_c          (seat forcing per unit z0)
    A W = e_q                                                      (adjoint of the STHT output q)
    F = sum_i r_i (1 - T_i)                                         (seat force per unit z0)
    dT_q/dm_i = w^2 T_i W_i,  dT_q/dk_l = -e_l a_l,  dT_q/dc_l = -jw e_l a_l
    dF/dm_i = -w^2 T_i^2,     dF/dk_l = e_l^2,       dF/dc_l = jw e_l^2

with e_l, a_l the extensions of link l under T (seat at 1) and under W (seat at 0). The system is
solved by Gaussian elimination without pivoting: -jA has a positive definite Hermitian part for
w > 0 (every mass reaches the seat through damped links), as in ``seatvib.frf._solve_batch_last``.

The Jacobian dtheta/ds of ``ParamMap.of_s`` is passed in its sparse form: the mass rows
``Jm`` (S, n, n-1) over the n-1 mass coordinates, and the diagonal ``dkc`` (S, 2L) of the
stiffness and damping coordinates (one coordinate per parameter).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._eig_kernel import state_eigvals


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy", inline="always")
def _frf_solve(theta, s, wf, ia, ib, seat_link, q_out, A, X, rhs, kap, Tf, Wf):  # pragma: no cover - compiled
    """One body (row s of theta) at one frequency wf (rad/s): assemble A = K - w^2 M + jw C and
    the seat forcing r, solve A T = r and A W = e_q (columns 0 and 1 of X); Tf, Wf = [seat,
    masses] of T (seat 1) and W (seat 0). Returns the seat force F = sum_i r_i (1 - T_i)."""
    n = A.shape[0]
    L = ia.size
    w2 = wf * wf
    jw = 1j * wf
    # ---- assembly: A = sum_l kappa_l D_l^T D_l - w^2 M, r_i = sum over seat links at i
    for i in range(n):
        rhs[i] = 0.0
        for j in range(n):
            A[i, j] = 0.0
        A[i, i] = -w2 * theta[s, i]
    for l in range(L):
        kap[l] = theta[s, n + l] + jw * theta[s, n + L + l]
        a_ = ia[l] - 1
        b_ = ib[l] - 1
        if a_ >= 0:
            A[a_, a_] += kap[l]
        if b_ >= 0:
            A[b_, b_] += kap[l]
        if a_ >= 0 and b_ >= 0:
            A[a_, b_] -= kap[l]
            A[b_, a_] -= kap[l]
        if seat_link[l]:
            rhs[a_ if a_ >= 0 else b_] += kap[l]
    # ---- two right-hand sides: the forcing and the adjoint of the STHT output
    for i in range(n):
        X[i, 0] = rhs[i]
        X[i, 1] = 0.0
    X[q_out, 1] = 1.0
    for c in range(n - 1):
        piv = A[c, c]
        for i in range(c + 1, n):
            li = A[i, c] / piv
            if li != 0.0:
                for j in range(c + 1, n):
                    A[i, j] -= li * A[c, j]
                X[i, 0] -= li * X[c, 0]
                X[i, 1] -= li * X[c, 1]
    for i in range(n - 1, -1, -1):
        s0 = X[i, 0]
        s1 = X[i, 1]
        for j in range(i + 1, n):
            s0 -= A[i, j] * X[j, 0]
            s1 -= A[i, j] * X[j, 1]
        X[i, 0] = s0 / A[i, i]
        X[i, 1] = s1 / A[i, i]
    Tf[0] = 1.0
    Wf[0] = 0.0
    force = 0.0 + 0.0j
    for i in range(n):
        Tf[i + 1] = X[i, 0]
        Wf[i + 1] = X[i, 1]
        force += rhs[i] * (1.0 - X[i, 0])
    return force


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def data_values(theta, w, y, use, log_scale, q_out, ia, ib, seat_link, J):  # pragma: no cover - compiled
    """J (S, 3) only: the sums of squared residuals of :func:`data_terms` without their
    derivatives (the adjoint right-hand side is solved too but not used; it costs little)."""
    S, P = theta.shape
    L = ia.size
    n = P - 2 * L
    F = w.size
    A = np.empty((n, n), dtype=np.complex128)
    X = np.empty((n, 2), dtype=np.complex128)
    Tf = np.empty(n + 1, dtype=np.complex128)
    Wf = np.empty(n + 1, dtype=np.complex128)
    kap = np.empty(L, dtype=np.complex128)
    rhs = np.empty(n, dtype=np.complex128)
    for s in range(S):
        for k in range(3):
            J[s, k] = 0.0
        for f in range(F):
            wf = w[f]
            force = _frf_solve(theta, s, wf, ia, ib, seat_link, q_out, A, X, rhs, kap, Tf, Wf)
            for k in range(3):
                if not use[k]:
                    continue
                if k == 0:
                    v = abs(X[q_out, 0])
                else:
                    v = abs(force) / (wf if k == 1 else wf * wf)
                r = np.log(v / y[k, f]) if log_scale else v - y[k, f]
                J[s, k] += r * r


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def data_terms(theta, Jm, dkc, w, y, use, log_scale, q_out, ia, ib, seat_link,
               J, G, H):  # pragma: no cover - compiled
    """theta (S, P); Jm (S, n, n-1); dkc (S, 2L); w (F,) rad/s; y (3, F) data; use (3,) bool;
    log_scale: residual ln(model/data) instead of model - data; q_out: STHT mass index;
    ia, ib (L,) link ends as indices into [seat, m_1 .. m_n] (0 = seat); seat_link (L,) bool.
    Outputs (zeroed here): J (S, 3), G (S, 3, U), H (S, 3, U, U), U = n - 1 + 2L."""
    S, P = theta.shape
    n = Jm.shape[1]
    L = ia.size
    U = n - 1 + 2 * L
    F = w.size
    A = np.empty((n, n), dtype=np.complex128)
    X = np.empty((n, 2), dtype=np.complex128)
    Tf = np.empty(n + 1, dtype=np.complex128)
    Wf = np.empty(n + 1, dtype=np.complex128)
    dT = np.empty(P, dtype=np.complex128)
    dF = np.empty(P, dtype=np.complex128)
    dv = np.empty(P)
    du = np.empty(U)
    kap = np.empty(L, dtype=np.complex128)
    rhs = np.empty(n, dtype=np.complex128)
    Jl = np.empty(3)
    Gl = np.empty((3, U))
    Hl = np.empty((3, U, U))
    for s in range(S):
        Jl[:] = 0.0
        Gl[:] = 0.0
        Hl[:] = 0.0
        for f in range(F):
            wf = w[f]
            w2 = wf * wf
            jw = 1j * wf
            force = _frf_solve(theta, s, wf, ia, ib, seat_link, q_out, A, X, rhs, kap, Tf, Wf)
            Tq = X[q_out, 0]
            for i in range(n):
                dT[i] = w2 * X[i, 0] * X[i, 1]
                dF[i] = -w2 * X[i, 0] * X[i, 0]
            for l in range(L):
                e = Tf[ia[l]] - Tf[ib[l]]
                ad = Wf[ia[l]] - Wf[ib[l]]
                dT[n + l] = -e * ad
                dT[n + L + l] = -jw * e * ad
                dF[n + l] = e * e
                dF[n + L + l] = jw * e * e
            aT = abs(Tq)
            aF = abs(force)
            for k in range(3):
                if not use[k]:
                    continue
                if k == 0:
                    v = aT
                    for p in range(P):
                        dv[p] = (Tq.real * dT[p].real + Tq.imag * dT[p].imag) / aT
                else:
                    den = wf if k == 1 else w2
                    v = aF / den
                    for p in range(P):
                        dv[p] = (force.real * dF[p].real + force.imag * dF[p].imag) / (aF * den)
                if log_scale:
                    r = np.log(v / y[k, f])
                    for p in range(P):
                        dv[p] /= v
                else:
                    r = v - y[k, f]
                # chain rule to s: masses through Jm, stiffness and damping through the diagonal
                for a in range(n - 1):
                    acc = 0.0
                    for i in range(a, n):  # m_i depends on the mass coordinates 0..i only
                        acc += dv[i] * Jm[s, i, a]
                    du[a] = acc
                for l in range(2 * L):
                    du[n - 1 + l] = dv[n + l] * dkc[s, l]
                Jl[k] += r * r
                for a in range(U):
                    Gl[k, a] += 2.0 * r * du[a]
                    ta = 2.0 * du[a]
                    for b in range(a + 1):
                        Hl[k, a, b] += ta * du[b]
        for k in range(3):
            J[s, k] = Jl[k]
            for a in range(U):
                G[s, k, a] = Gl[k, a]
                for b in range(a + 1):
                    H[s, k, a, b] = Hl[k, a, b]
                    H[s, k, b, a] = Hl[k, a, b]


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _ssn_row(A, g, r, R, n_sets, x, M, L, b, y, act):  # pragma: no cover - compiled
    """One constrained LM step (``seatvib.fit._lm_steps`` for one row, by Cholesky): minimise
    g du + du^T A du / 2 plus the linearised hinges sum_q max(0, r_q + R_q du)^2 by semi-smooth
    Newton on the active set (start: r > 0; at most ``n_sets`` active sets). A (U, U) the damped
    Hessian model, g (U,), r (Q,) the penalty residuals, R (Q, U) their derivatives; writes the
    step to x. False if a system was not positive definite."""
    U = g.shape[0]
    Q = r.shape[0]
    for q in range(Q):
        act[q] = r[q] > 0
    for _ in range(n_sets):
        for i in range(U):
            b[i] = g[i]
            for j in range(i + 1):
                M[i, j] = A[i, j]
        for q in range(Q):
            if act[q]:
                for i in range(U):
                    Ri = 2 * R[q, i]
                    b[i] += Ri * r[q]
                    for j in range(i + 1):
                        M[i, j] += Ri * R[q, j]
        # Cholesky M = L L^T (lower triangle of M used)
        for j in range(U):
            acc = M[j, j]
            for k in range(j):
                acc -= L[j, k] * L[j, k]
            if not acc > 0:
                return False
            L[j, j] = np.sqrt(acc)
            for i in range(j + 1, U):
                acc = M[i, j]
                for k in range(j):
                    acc -= L[i, k] * L[j, k]
                L[i, j] = acc / L[j, j]
        for i in range(U):
            acc = -b[i]
            for k in range(i):
                acc -= L[i, k] * y[k]
            y[i] = acc / L[i, i]
        for i in range(U - 1, -1, -1):
            acc = y[i]
            for k in range(i + 1, U):
                acc -= L[k, i] * x[k]
            x[i] = acc / L[i, i]
        same = True
        for q in range(Q):
            acc = r[q]
            for i in range(U):
                acc += R[q, i] * x[i]
            new = acc > 0
            if new != act[q]:
                same = False
            act[q] = new
        if same:
            break
    return True


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def lm_propose(H, g, r, R, idx, lam, floor, max_step, n_sets, step, pred):  # pragma: no cover - compiled
    """The constrained LM proposal of ``seatvib.fit.lm_batched`` for the live rows ``idx``.

    Per row s: Marquardt damping dd = max(diag H, floor mean(diag H)); the step of
    :func:`_ssn_row` with A = H + lam_s diag(dd), lam_s raised 4-fold (at least to 1e-8) while
    the step leaves the trust radius max|du| <= max_step (at most 40 times); then the
    predicted reduction of the piecewise model, -(g du + du H du / 2) - sum_q (max(0, r_q +
    R_q du)^2 - max(0, r_q)^2). Writes step (k, U), pred (k,) and lam[idx] in place; returns
    a flag per live row (False: a system was not positive definite; that row is to be redone).
    The same as the numpy path (tested)."""
    U = g.shape[1]
    Q = r.shape[1]
    A = np.empty((U, U))
    dd = np.empty(U)
    M = np.empty((U, U))
    L = np.empty((U, U))
    b = np.empty(U)
    y = np.empty(U)
    x = np.empty(U)
    act = np.empty(Q, dtype=np.bool_)
    ok = np.ones(idx.shape[0], dtype=np.bool_)
    for t in range(idx.shape[0]):
        s = idx[t]
        mean = 0.0
        for i in range(U):
            mean += H[s, i, i]
        mean /= U
        for i in range(U):
            dd[i] = max(H[s, i, i], floor * mean) + 1e-300
        lm = lam[s]
        for _ in range(40):
            for i in range(U):
                for j in range(i + 1):
                    A[i, j] = H[s, i, j]
                A[i, i] += lm * dd[i]
            if not _ssn_row(A, g[s], r[s], R[s], n_sets, x, M, L, b, y, act):
                ok[t] = False
                break
            big = 0.0
            for i in range(U):
                big = max(big, abs(x[i]))
            if not big > max_step:
                break
            lm = max(lm * 4.0, 1e-8)
        lam[s] = lm
        quad = 0.0
        for i in range(U):
            step[t, i] = x[i]
            acc = 0.0
            for j in range(U):
                acc += H[s, i, j] * x[j]
            quad += g[s, i] * x[i] + 0.5 * x[i] * acc
        pen = 0.0
        for q in range(Q):
            acc = r[s, q]
            for i in range(U):
                acc += R[s, q, i] * x[i]
            pen += max(acc, 0.0) ** 2 - max(r[s, q], 0.0) ** 2
        pred[t] = -quad - pen
    return ok


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def damping_terms(lam, body, M, C, K, D, dzeta):  # pragma: no cover - compiled
    """d zeta / d theta of given simple roots (zeta = -Re lambda / |lambda|).

    lam (k,) complex roots of det(lambda^2 M + lambda C + K) = 0, root r of body ``body[r]``
    with the matrices M[body[r]], C[...], K[...] ((N, n, n)); D (L, n) link incidence. A root
    right after its complex conjugate of the same body (LAPACK's order) has the same zeta and
    the same derivative, which is copied. The displacement eigenvector x by one step of inverse
    iteration, (lambda^2 M + lambda C + K) x = b (Gaussian elimination with partial pivoting),
    then d lambda = -x^T (lambda^2 dM + lambda dC + dK) x / x^T (2 lambda M + C) x (invariant to
    the scale of x). Writes dzeta (k, P), P = n masses + L stiffnesses + L dampings. The same as
    ``seatvib.frf.root_vectors`` with ``Eigen.d_lambda`` (tested)."""
    k = lam.shape[0]
    n = M.shape[1]
    L = D.shape[0]
    Q = np.empty((n, n), dtype=np.complex128)
    x = np.empty(n, dtype=np.complex128)
    Dx = np.empty(L, dtype=np.complex128)
    for r in range(k):
        lm = lam[r]
        sb = body[r]
        if r > 0 and body[r - 1] == sb and lam[r - 1] == np.conj(lm):
            for p in range(n + 2 * L):
                dzeta[r, p] = dzeta[r - 1, p]
            continue
        l2 = lm * lm
        big = 0.0
        for i in range(n):
            x[i] = 1.0 + 0.1 * i
            for j in range(n):
                Q[i, j] = l2 * M[sb, i, j] + lm * C[sb, i, j] + K[sb, i, j]
                big = max(big, abs(Q[i, j]))
        for col in range(n):
            piv = col
            for i in range(col + 1, n):
                if abs(Q[i, col]) > abs(Q[piv, col]):
                    piv = i
            if piv != col:
                for j in range(n):
                    t = Q[col, j]
                    Q[col, j] = Q[piv, j]
                    Q[piv, j] = t
                t = x[col]
                x[col] = x[piv]
                x[piv] = t
            if Q[col, col] == 0:    # lambda exact to the last bit: shift by an ulp-sized step
                Q[col, col] = 1e-14 * big
            for i in range(col + 1, n):
                f = Q[i, col] / Q[col, col]
                for j in range(col + 1, n):
                    Q[i, j] -= f * Q[col, j]
                x[i] -= f * x[col]
        for i in range(n - 1, -1, -1):
            acc = x[i]
            for j in range(i + 1, n):
                acc -= Q[i, j] * x[j]
            x[i] = acc / Q[i, i]
        den = 0.0 + 0.0j
        for i in range(n):
            acc = 0.0 + 0.0j
            for j in range(n):
                acc += (2 * lm * M[sb, i, j] + C[sb, i, j]) * x[j]
            den += x[i] * acc
        for l in range(L):
            acc = 0.0 + 0.0j
            for i in range(n):
                acc += D[l, i] * x[i]
            Dx[l] = acc * acc
        a = abs(lm)
        for p in range(n + 2 * L):
            if p < n:
                num = l2 * x[p] * x[p]
            elif p < n + L:
                num = Dx[p - n]
            else:
                num = lm * Dx[p - n - L]
            dl = -num / den
            da = (lm.real * dl.real + lm.imag * dl.imag) / a
            dzeta[r, p] = -(dl.real * a - lm.real * da) / (a * a)


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _static_ext(theta, s, D, g, K, R, Ki, DK, ext):  # pragma: no cover - compiled
    """Body s on a rigid seat under g: K = D^T diag(k) D, its inverse Ki (Cholesky: K is positive
    definite), DK = D Ki and the link extensions ext = D z, z = -g Ki m."""
    L, n = D.shape
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for l in range(L):
                acc += D[l, i] * theta[s, n + l] * D[l, j]
            K[i, j] = acc
    # Cholesky K = R^T R (R upper), then K^-1 column by column
    for i in range(n):
        for j in range(i, n):
            acc = K[i, j]
            for k in range(i):
                acc -= R[k, i] * R[k, j]
            if j == i:
                R[i, i] = np.sqrt(acc)
            else:
                R[i, j] = acc / R[i, i]
        for j in range(i):
            R[i, j] = 0.0
    for col in range(n):
        y = np.zeros(n)
        for i in range(n):       # R^T y = e_col
            acc = 1.0 if i == col else 0.0
            for k in range(i):
                acc -= R[k, i] * y[k]
            y[i] = acc / R[i, i]
        for i in range(n - 1, -1, -1):   # R x = y
            acc = y[i]
            for k in range(i + 1, n):
                acc -= R[i, k] * Ki[k, col]
            Ki[i, col] = acc / R[i, i]
    for l in range(L):
        for j in range(n):
            acc = 0.0
            for i in range(n):
                acc += D[l, i] * Ki[i, j]
            DK[l, j] = acc
        acc = 0.0
        for j in range(n):
            acc += DK[l, j] * theta[s, j]
        ext[l] = -g * acc


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def static_terms(theta, D, g, limit, margin, c, dc):  # pragma: no cover - compiled
    """Static-deflection constraints and their derivatives, the body on a rigid seat under g.

    theta (S, P) = (m_1..m_n, k_1..k_L, ...); D (L, n) link incidence (``LumpedModel.incidence``).
    K = D^T diag(k) D, z = -g K^-1 m, ext = D z (K inverted by Cholesky: K is positive
    definite). Writes c (S, L) = |ext| / limit - 1 + margin and dc (S, L, P) = dc/dtheta
    (dext/dm_i = -g D K^-1 e_i, dext/dk_l = -D K^-1 D_l^T ext_l, zero for the dampers); the same
    as ``LumpedModel.static_deflection`` and the numpy path of ``PhysicalConstraints.violations``
    (tested)."""
    S = theta.shape[0]
    L, n = D.shape
    K = np.empty((n, n))
    R = np.empty((n, n))
    Ki = np.empty((n, n))
    DK = np.empty((L, n))
    ext = np.empty(L)
    for s in range(S):
        _static_ext(theta, s, D, g, K, R, Ki, DK, ext)
        for l in range(L):
            sg = 1.0 if ext[l] > 0 else (-1.0 if ext[l] < 0 else 0.0)
            c[s, l] = abs(ext[l]) / limit - 1.0 + margin
            for p in range(dc.shape[2]):
                dc[s, l, p] = 0.0
            for i in range(n):
                dc[s, l, i] = sg * (-g * DK[l, i]) / limit
            for j in range(L):
                acc = 0.0
                for i in range(n):
                    acc += DK[l, i] * D[j, i]
                dc[s, l, n + j] = sg * (-acc * ext[j]) / limit


@nb.njit(cache=True, nogil=True, error_model="numpy")   # no fastmath: the rounding of the numpy path
def mass_map(s, total, m_lo, m_hi, rest_lo, rest_hi, theta, jac):  # pragma: no cover - compiled
    """The masses of ``seatvib.fit.ParamMap.of_s`` and their rows of dtheta/ds, in place.

    s (S, U); mass i < n - 1 = a + (b - a) s_i with a, b its bounds given the mass left
    R and the bounds of the masses after it (a = max(lo_i, R - sum hi_after), b = min(hi_i, R -
    sum lo_after)); the last mass is what is left. Writes theta[:, :n] and jac[:, :n, :] with
    the same operations in the same order as the numpy path, so the results are bit-identical
    (tested)."""
    S = s.shape[0]
    n = m_lo.shape[0]
    U = jac.shape[2]
    dR = np.empty(U)
    for r in range(S):
        R = total
        for k in range(U):
            dR[k] = 0.0
        for i in range(n - 1):
            ra = R - rest_hi[i]
            rb = R - rest_lo[i]
            a = max(m_lo[i], ra)
            b = min(m_hi[i], rb)
            fa = 1.0 if ra > m_lo[i] else 0.0
            fb = 1.0 if rb < m_hi[i] else 0.0
            si = s[r, i]
            mi = a + (b - a) * si
            for k in range(U):
                da = fa * dR[k]
                db = fb * dR[k]
                d = da + (db - da) * si
                if k == i:
                    d += b - a
                jac[r, i, k] = d
            theta[r, i] = mi
            R = R - mi
            for k in range(U):
                dR[k] = dR[k] - jac[r, i, k]
        theta[r, n - 1] = R
        for k in range(U):
            jac[r, n - 1, k] = dR[k]


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _body_matrices(theta, s, D, m1, M1, C1, K1):  # pragma: no cover - compiled
    """Body s as one-body batches: masses m1 (1, n), M1 (1, n, n) (its diagonal; the rest must be
    zero), C1 and K1 = D^T diag(c or k) D (1, n, n)."""
    L, n = D.shape
    for i in range(n):
        m1[0, i] = theta[s, i]
        M1[0, i, i] = theta[s, i]
        for j in range(n):
            kk = 0.0
            cv = 0.0
            for l in range(L):
                kk += D[l, i] * theta[s, n + l] * D[l, j]
                cv += D[l, i] * theta[s, n + L + l] * D[l, j]
            K1[0, i, j] = kk
            C1[0, i, j] = cv


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def physical_ok(theta, D, g, limit, band_hz, za, zb, ok, conv):  # pragma: no cover - compiled
    """Which bodies meet the physical rules exactly (``seatvib.fit.is_physical`` without the mass
    ranges): ok (S,) True where every link's static deflection |ext| <= ``limit`` (``limit`` <= 0:
    not checked) and every oscillatory root meets its damping rule (zeta >= ``za`` above
    ``band_hz``, >= ``zb`` at or below it; NaN: no rule). The roots only of bodies that pass the
    static check. conv (S,) False where the roots did not converge (ok is then undefined)."""
    S, P = theta.shape
    L, n = D.shape
    K = np.empty((n, n))
    Rc = np.empty((n, n))
    Ki = np.empty((n, n))
    DK = np.empty((L, n))
    ext = np.empty(L)
    m1 = np.empty((1, n))
    M1 = np.zeros((1, n, n))
    C1 = np.empty((1, n, n))
    K1 = np.empty((1, n, n))
    lam1 = np.empty((1, 2 * n), dtype=np.complex128)
    ok1 = np.empty(1, dtype=np.bool_)
    roots = not (np.isnan(za) and np.isnan(zb))
    two_pi = 2.0 * np.pi
    for s in range(S):
        conv[s] = True
        good = True
        if limit > 0:
            _static_ext(theta, s, D, g, K, Rc, Ki, DK, ext)
            for l in range(L):
                if not abs(ext[l]) <= limit:
                    good = False
        if good and roots:
            _body_matrices(theta, s, D, m1, M1, C1, K1)
            state_eigvals(m1, C1, K1, lam1, ok1)
            if not ok1[0]:           # roots undefined: the caller redoes this body by numpy
                conv[s] = False
                continue
            for q in range(2 * n):
                lm = lam1[0, q]
                a = abs(lm)
                if not abs(lm.imag) > 1e-9 * a:
                    continue
                zm = za if a / two_pi > band_hz else zb
                if -lm.real / a < zm:     # False for a NaN rule
                    good = False
        ok[s] = good


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def constraint_model(theta, Jm, dkc, ds, D, g, limit, margin, band_hz, za, zb, w_pen,
                     r, R, gpen, fpen, ok):  # pragma: no cover - compiled
    """The penalty residuals of the physical rules and their derivatives in u, in one pass.

    What ``seatvib.fit._Merit.local_model`` needs of ``PhysicalConstraints.violations``
    (``jac=True, all_jac=True``) mapped through ``ParamMap.full``: per body the static
    deflections (:func:`static_terms`; ``limit`` <= 0: none), the roots of the first-order form
    (:func:`seatvib._eig_kernel.state_eigvals`), the damping rule of every root (``za`` above
    ``band_hz``, ``zb`` at or below it; NaN: no rule; both NaN: no roots listed) and the
    derivatives of the ruled roots (:func:`damping_terms`), then the chain rule to s (``Jm``,
    ``dkc`` as in :func:`data_terms`) and u (``ds``).

    Writes r (S, Q) = w c, R (S, Q, U) = w dc/du, gpen (S, U) = 2 sum_q max(r_q, 0) w dc_q/ds (the
    penalty's gradient in s, for the curvature of s(u)) and fpen (S,) = sum_q max(r_q, 0)^2;
    ok (S,) False where the roots did not converge (r, R of that body are then undefined)."""
    S, P = theta.shape
    L, n = D.shape
    U = R.shape[2]
    static = limit > 0
    roots = not (np.isnan(za) and np.isnan(zb))
    Ls = L if static else 0
    N2 = 2 * n
    c1 = np.empty((1, L))
    dc1 = np.empty((1, L, P))
    m1 = np.empty((1, n))
    C1 = np.empty((1, n, n))
    K1 = np.empty((1, n, n))
    M1 = np.zeros((1, n, n))
    lam1 = np.empty((1, N2), dtype=np.complex128)
    ok1 = np.empty(1, dtype=np.bool_)
    lam_r = np.empty(N2, dtype=np.complex128)
    body = np.zeros(N2, dtype=np.int64)
    dz = np.empty((N2, P))
    dc = np.empty((Ls + N2, P))
    cc = np.empty(Ls + N2)
    zmin_r = np.empty(N2)
    ruled_q = np.empty(N2, dtype=np.int64)
    two_pi = 2.0 * np.pi
    for s in range(S):
        Q = 0
        if static:
            static_terms(theta[s:s + 1], D, g, limit, margin, c1, dc1)
            for l in range(L):
                cc[l] = c1[0, l]
                for p in range(P):
                    dc[l, p] = dc1[0, l, p]
            Q = L
        ok[s] = True
        if roots:
            _body_matrices(theta, s, D, m1, M1, C1, K1)
            state_eigvals(m1, C1, K1, lam1, ok1)
            if not ok1[0]:
                ok[s] = False
                continue
            k = 0
            for q in range(N2):
                lm = lam1[0, q]
                a = abs(lm)
                osc = abs(lm.imag) > 1e-9 * a
                above = a / two_pi > band_hz
                zm = za if above else zb
                for p in range(P):
                    dc[Q + q, p] = 0.0
                if osc and not np.isnan(zm):
                    zeta = -lm.real / a
                    cc[Q + q] = (zm - zeta) / zm + margin
                    lam_r[k] = lm
                    zmin_r[k] = zm
                    ruled_q[k] = Q + q
                    k += 1
                else:
                    cc[Q + q] = -1.0
            if k > 0:
                damping_terms(lam_r[:k], body[:k], M1, C1, K1, D, dz[:k])
                for t in range(k):
                    for p in range(P):
                        dc[ruled_q[t], p] = -dz[t, p] / zmin_r[t]
            Q += N2
        fp = 0.0
        for a in range(U):
            gpen[s, a] = 0.0
        for q in range(Q):
            rq = w_pen * cc[q]
            r[s, q] = rq
            rp = rq if rq > 0 else 0.0
            fp += rp * rp
            for a in range(n - 1):
                acc = 0.0
                for i in range(n):
                    acc += dc[q, i] * Jm[s, i, a]
                R[s, q, a] = w_pen * acc * ds[s, a]
                gpen[s, a] += 2.0 * rp * w_pen * acc
            for l in range(2 * L):
                v = w_pen * dc[q, n + l] * dkc[s, l]
                R[s, q, n - 1 + l] = v * ds[s, n - 1 + l]
                gpen[s, n - 1 + l] += 2.0 * rp * v
        fpen[s] = fp


@nb.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def merit_in_u(kind, which, Jo, Go, Ho, used, J_star, n_freq, ds, d2s, gpen, fpen,
               f, gu, Hu):  # pragma: no cover - compiled
    """The merit of ``seatvib.fit._Merit`` from the per-response terms of :func:`data_terms`, in u.

    kind 0: ln J_which; 1: ln of Eq 15 with ideal point J_star; 2: the log likelihood
    sum_j (n_freq / 2) ln J_j (over ``used``). Formed in s (value, gradient, Gauss-Newton
    Hessian), then mapped to u: gu = g ds, Hu = ds H ds + diag(max((g + gpen) d2s, 0)); f =
    merit + fpen (gpen, fpen: the penalty's gradient in s and value, zero without constraints).
    The same operations as ``_Merit._data_in_s`` and ``_Merit._to_u`` (tested)."""
    S, _, U = Go.shape
    g = np.empty(U)
    H = np.empty((U, U))
    for s in range(S):
        val = 0.0
        if kind == 0:
            J = Jo[s, which]
            val = np.log(J)
            for a in range(U):
                g[a] = Go[s, which, a] / J
                for b in range(U):
                    H[a, b] = Ho[s, which, a, b] / J
        else:
            for a in range(U):
                g[a] = 0.0
                for b in range(U):
                    H[a, b] = 0.0
        if kind == 1:
            O = 0.0
            for i in range(3):
                if not used[i]:
                    continue
                Js = J_star[i]
                d = (Jo[s, i] - Js) / Js
                O += d * d
                cg = 2 * d / Js
                ch = 2 * max(d, 0.0) / Js
                co = 2 / (Js * Js)
                for a in range(U):
                    g[a] += cg * Go[s, i, a]
                    for b in range(U):
                        H[a, b] += ch * Ho[s, i, a, b] + co * Go[s, i, a] * Go[s, i, b]
            O = max(O, 1e-300)
            val = np.log(O)
            for a in range(U):
                g[a] /= O
                for b in range(U):
                    H[a, b] /= O
        elif kind == 2:
            for i in range(3):
                if not used[i]:
                    continue
                J = Jo[s, i]
                val += 0.5 * n_freq * np.log(J)
                c = 0.5 * n_freq / J
                for a in range(U):
                    g[a] += c * Go[s, i, a]
                    for b in range(U):
                        H[a, b] += c * Ho[s, i, a, b]
        f[s] = val + fpen[s]
        for a in range(U):
            gu[s, a] = g[a] * ds[s, a]
            for b in range(U):
                Hu[s, a, b] = H[a, b] * ds[s, a] * ds[s, b]
            Hu[s, a, a] += max((g[a] + gpen[s, a]) * d2s[s, a], 0.0)


def link_tables(links, n: int):
    """ia, ib (indices into [seat, m_1..m_n]) and seat_link flags of a model's links."""
    ia = np.array([i + 1 for i, _ in links], dtype=np.int64)
    ib = np.array([j + 1 for _, j in links], dtype=np.int64)
    seat = np.array([(i < 0) or (j < 0) for i, j in links], dtype=np.bool_)
    return ia, ib, seat


# ----------------------------------------------------------------- the compiled LM driver
@nb.njit(cache=True, nogil=True, error_model="numpy")   # no fastmath: the rounding of the numpy path
def param_row(u, s, total, m_lo, m_hi, rest_lo, rest_hi, x_lo, x_hi, lg, sv, th, jac, Jm, dkc, ds, d2s):  # pragma: no cover - compiled
    """Row s of ``seatvib.fit.ParamMap.full`` as one-body batches, with the same operations in the
    same order (bit-identical, tested): s = (1 + sin u)/2 in ``sv`` (1, U), theta ``th`` (1, P),
    the mass rows of dtheta/ds ``Jm`` (1, n, n-1) (``jac`` (1, P, U) is scratch for
    :func:`mass_map`), the stiffness and damping diagonal ``dkc`` (1, 2L), ds/du and d2s/du2
    (1, U). ``lg`` (2L,) marks the log-scaled parameters, ``x_lo``, ``x_hi`` their bounds in x."""
    U = u.shape[1]
    n = m_lo.shape[0]
    for a in range(U):
        sn = np.sin(u[s, a])
        sv[0, a] = 0.5 * (1.0 + sn)
        ds[0, a] = 0.5 * np.cos(u[s, a])
        d2s[0, a] = -0.5 * sn
    mass_map(sv, total, m_lo, m_hi, rest_lo, rest_hi, th, jac)
    for i in range(n):
        for a in range(n - 1):
            Jm[0, i, a] = jac[0, i, a]
    for l in range(x_lo.shape[0]):
        span = x_hi[l] - x_lo[l]
        x = x_lo[l] + span * sv[0, n - 1 + l]
        t = np.exp(x) if lg[l] else x
        th[0, n + l] = t
        dkc[0, l] = (t if lg[l] else 1.0) * span


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _row_model(u, s, pmap, data, cons, merit, buf, f1, gu1, Hu1, r1, R1):  # pragma: no cover - compiled
    """The local model of ``seatvib.fit._Merit`` (``local_model`` with constraints, ``__call__``
    without) at row s of u, by the kernels it uses (:func:`param_row`, :func:`data_terms`,
    :func:`constraint_model`, :func:`merit_in_u`) on one-body batches. False where the roots
    did not converge (that body is the numpy path's)."""
    total, m_lo, m_hi, rest_lo, rest_hi, x_lo, x_hi, lg = pmap
    w, y, used, log_scale, q_out, ia, ib, seat = data
    constrained, D, g, limit, margin, band_hz, za, zb, w_pen = cons
    code, which, J_star, n_freq = merit
    sv, th, jac, Jm, dkc, ds, d2s, Jo, Go, Ho, gpen, fpen, ok1 = buf
    param_row(u, s, total, m_lo, m_hi, rest_lo, rest_hi, x_lo, x_hi, lg, sv, th, jac, Jm, dkc, ds, d2s)
    data_terms(th, Jm, dkc, w, y, used, log_scale, q_out, ia, ib, seat, Jo, Go, Ho)
    if constrained:
        constraint_model(th, Jm, dkc, ds, D, g, limit, margin, band_hz, za, zb, w_pen, r1, R1, gpen, fpen, ok1)
        if not ok1[0]:
            return False
    merit_in_u(code, which, Jo, Go, Ho, used, J_star, n_freq, ds, d2s, gpen, fpen, f1, gu1, Hu1)
    return True


@nb.njit(cache=True, nogil=True, error_model="numpy")   # no fastmath: the rounding of the numpy path
def _nielsen(lam, rho):  # pragma: no cover - compiled
    """lam * max(1/3, 1 - (2 min(rho, 2) - 1)^3), as numpy rounds it (``**`` is pow)."""
    return lam * max(1 / 3, 1 - math.pow(2 * min(rho, 2.0) - 1, 3.0))


@nb.njit(cache=True, nogil=True, error_model="numpy")
def lm_rows(u, max_iter, ftol, xtol, max_step, floor, n_sets, pmap, data, cons, merit,
            f, n_iter, conv, g, H, r, R, lam, nu, hand, hand_at=-1):  # pragma: no cover - compiled
    """``seatvib.fit.lm_batched`` for a compiled ``_Merit``, one row after the other.

    The rows of a batch do not interact, so each runs its whole Levenberg-Marquardt loop here
    with the same operations as the batched numpy loop (bit-identical, tested): the local model
    by :func:`_row_model`, the step by :func:`lm_propose`, then the same acceptance test and
    Nielsen update. ``u`` (S, U) holds the starts and is overwritten by the end points; writes
    f (S,), n_iter (S,), conv (S,). A row that needs the numpy path (roots not converged, or a
    step system not positive definite) is handed back where it stands: hand[s] = 1 before its
    first evaluation, 2 at the start of an iteration, with its state in u, f, g, H, r, R, lam,
    nu and n_iter (lam as before that iteration's proposal), so that the numpy loop goes on
    from there (``seatvib.fit._lm_loop``); 0 for a row finished here. ``hand_at`` >= 0 hands
    every row still running back at the start of that iteration (to test the hand-over)."""
    S, U = u.shape
    Q = r.shape[1]
    n = pmap[1].shape[0]
    P = n + pmap[5].shape[0]
    L2 = pmap[5].shape[0]
    buf = (np.empty((1, U)), np.empty((1, P)), np.zeros((1, P, U)), np.empty((1, n, n - 1)), np.empty((1, L2)),
           np.empty((1, U)), np.empty((1, U)), np.empty((1, 3)), np.empty((1, 3, U)), np.empty((1, 3, U, U)),
           np.zeros((1, U)), np.zeros(1), np.ones(1, dtype=np.bool_))
    ut = np.empty((1, U))
    ft = np.empty(1)
    gt = np.empty((1, U))
    Ht = np.empty((1, U, U))
    rt = np.empty((1, Q))
    Rt = np.empty((1, Q, U))
    fc = np.empty(1)
    gc = np.empty((1, U))
    Hc = np.empty((1, U, U))
    rc = np.empty((1, Q))
    Rc = np.empty((1, Q, U))
    lam1 = np.empty(1)
    idx0 = np.zeros(1, dtype=np.int64)
    step = np.empty((1, U))
    pred = np.empty(1)
    for s in range(S):
        n_iter[s] = 0
        conv[s] = False
        hand[s] = 0
        lam[s] = 1e-3
        nu[s] = 2.0
        if not _row_model(u, s, pmap, data, cons, merit, buf, fc, gc, Hc, rc, Rc):
            hand[s] = 1
            continue
        fs = fc[0]
        if not np.isfinite(fs):
            f[s] = np.inf
            continue
        lam1[0] = 1e-3
        nus = 2.0
        for it in range(max_iter):
            if it == hand_at:
                hand[s] = 2
                break
            lam0 = lam1[0]
            if not lm_propose(Hc, gc, rc, Rc, idx0, lam1, floor, max_step, n_sets, step, pred)[0]:
                lam1[0] = lam0
                hand[s] = 2
                break
            big = 0.0
            for a in range(U):
                ut[0, a] = u[s, a] + step[0, a]
                big = max(big, abs(step[0, a]))
            if not _row_model(ut, 0, pmap, data, cons, merit, buf, ft, gt, Ht, rt, Rt):
                lam1[0] = lam0
                hand[s] = 2
                break
            ftv = ft[0] if np.isfinite(ft[0]) else np.inf
            actual = fs - ftv
            rho = actual / (pred[0] if pred[0] > 0 else 1e-300)
            n_iter[s] += 1
            if actual > 0 and np.isfinite(ftv):
                small = actual < ftol or big < xtol
                fs = ftv
                for a in range(U):
                    u[s, a] = ut[0, a]
                gc, gt = gt, gc     # the trial's model is the current one now (its buffers swap)
                Hc, Ht = Ht, Hc
                rc, rt = rt, rc
                Rc, Rt = Rt, Rc
                lam1[0] = _nielsen(lam1[0], rho)
                nus = 2.0
                if small:
                    conv[s] = True
                    break
            else:
                lam1[0] = lam1[0] * nus
                nus = nus * 2.0
                if lam1[0] > 1e16:
                    conv[s] = True
                    break
        f[s] = fs
        lam[s] = lam1[0]
        nu[s] = nus
        for a in range(U):
            g[s, a] = gc[0, a]
            for b in range(U):
                H[s, a, b] = Hc[0, a, b]
        for q in range(Q):
            r[s, q] = rc[0, q]
            for a in range(U):
                R[s, q, a] = Rc[0, q, a]
