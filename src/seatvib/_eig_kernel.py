"""Compiled eigenvalues of the body's first-order form (numba, cached on disk).

The roots of det(lambda^2 M + lambda C + K) = 0 for a lumped body with a diagonal mass matrix
are the eigenvalues of the 2n x 2n state matrix [[0, I], [-M^-1 K, -M^-1 C]]. LAPACK's dgeev
(``numpy.linalg.eigvals``) spends about 20 us on one 12 x 12 matrix, most of it in the call
overhead of a general routine at this size; the converged fit's physical rules need the roots
of every body in every LM iteration. This module does the same three steps in one compiled
loop per body, about twice as fast:

1. balancing by powers of 2 (Parlett & Reinsch 1969; LAPACK dgebal's scaling step), so the
   rounding error is relative to the balanced norm;
2. Householder reduction to upper Hessenberg form (EISPACK orthes);
3. the Francis double-shift QR iteration on the Hessenberg matrix, eigenvalues only (EISPACK
   hqr, as in JAMA's hqr2 and LAPACK's dlahqr), with the ad hoc exceptional shifts at
   iterations 10 and 30 of a root.

References: Wilkinson & Reinsch, Handbook for Automatic Computation II, Linear Algebra (1971),
contributions II/11 (balance), II/13 (orthes), II/14 (hqr); Golub & Van Loan, Matrix
Computations, 4th ed., 7.5. The output order is LAPACK's kind: a complex-conjugate pair
adjacent, the root with the positive imaginary part first. A body whose iteration does not
converge (or whose matrices are not finite) is flagged, and :func:`seatvib.frf.eigen` then
takes numpy's LAPACK for it. Tested against ``numpy.linalg.eigvals`` (``tests/test_eig_kernel.py``).
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _eig_hessenberg(H, wr, wi):  # pragma: no cover - compiled
    """Eigenvalues (wr + j wi) of the upper Hessenberg H (overwritten): Francis double-shift QR
    on the active window only (eigenvalues, no Schur vectors). False if it has not converged
    within 30 iterations per row of H."""
    nn = H.shape[0]
    eps = 2.220446049250313e-16
    norm = 0.0
    for i in range(nn):
        for j in range(max(i - 1, 0), nn):
            norm += abs(H[i, j])
    n = nn - 1
    low = 0
    exshift = 0.0
    it = 0
    total_it = 0
    p = q = r = s = z = 0.0
    while n >= low:
        l = n
        while l > low:
            s = abs(H[l - 1, l - 1]) + abs(H[l, l])
            if s == 0.0:
                s = norm
            if abs(H[l, l - 1]) < eps * s:
                break
            l -= 1
        if l == n:
            wr[n] = H[n, n] + exshift
            wi[n] = 0.0
            n -= 1
            it = 0
        elif l == n - 1:
            w = H[n, n - 1] * H[n - 1, n]
            p = (H[n - 1, n - 1] - H[n, n]) / 2.0
            q = p * p + w
            z = np.sqrt(abs(q))
            x = H[n, n] + exshift
            if q >= 0:
                z = p + z if p >= 0 else p - z
                wr[n - 1] = x + z
                wr[n] = wr[n - 1]
                if z != 0.0:
                    wr[n] = x - w / z
                wi[n - 1] = 0.0
                wi[n] = 0.0
            else:
                wr[n - 1] = x + p
                wr[n] = x + p
                wi[n - 1] = z
                wi[n] = -z
            n -= 2
            it = 0
        else:
            x = H[n, n]
            y = 0.0
            w = 0.0
            if l < n:
                y = H[n - 1, n - 1]
                w = H[n, n - 1] * H[n - 1, n]
            if it == 10:
                exshift += x
                for i in range(low, n + 1):
                    H[i, i] -= x
                s = abs(H[n, n - 1]) + abs(H[n - 1, n - 2])
                x = y = 0.75 * s
                w = -0.4375 * s * s
            if it == 30:
                s = (y - x) / 2.0
                s = s * s + w
                if s > 0:
                    s = np.sqrt(s)
                    if y < x:
                        s = -s
                    s = x - w / ((y - x) / 2.0 + s)
                    for i in range(low, n + 1):
                        H[i, i] -= s
                    exshift += s
                    x = y = w = 0.964
            it += 1
            total_it += 1
            if total_it > 30 * nn:
                return False
            m = n - 2
            while m >= l:
                z = H[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / H[m + 1, m] + H[m, m + 1]
                q = H[m + 1, m + 1] - z - r - s
                r = H[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == l:
                    break
                if abs(H[m, m - 1]) * (abs(q) + abs(r)) < eps * (abs(p) * (abs(H[m - 1, m - 1]) + abs(z) + abs(H[m + 1, m + 1]))):
                    break
                m -= 1
            for i in range(m + 2, n + 1):
                H[i, i - 2] = 0.0
                if i > m + 2:
                    H[i, i - 3] = 0.0
            for k in range(m, n):
                notlast = k != n - 1
                if k != m:
                    p = H[k, k - 1]
                    q = H[k + 1, k - 1]
                    r = H[k + 2, k - 1] if notlast else 0.0
                    x = abs(p) + abs(q) + abs(r)
                    if x == 0.0:
                        continue
                    p /= x
                    q /= x
                    r /= x
                s = np.sqrt(p * p + q * q + r * r)
                if p < 0:
                    s = -s
                if s != 0:
                    if k != m:
                        H[k, k - 1] = -s * x
                    elif l != m:
                        H[k, k - 1] = -H[k, k - 1]
                    p = p + s
                    x = p / s
                    y = q / s
                    z = r / s
                    q = q / p
                    r = r / p
                    for j in range(k, n + 1):
                        p = H[k, j] + q * H[k + 1, j]
                        if notlast:
                            p = p + r * H[k + 2, j]
                            H[k + 2, j] -= p * z
                        H[k, j] -= p * x
                        H[k + 1, j] -= p * y
                    for i in range(l, min(n, k + 3) + 1):
                        p = x * H[i, k] + y * H[i, k + 1]
                        if notlast:
                            p += z * H[i, k + 2]
                            H[i, k + 2] -= p * r
                        H[i, k] -= p
                        H[i, k + 1] -= p * q
    return True


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _balance(A):  # pragma: no cover - compiled
    """Scale rows and columns of A by powers of 2 (a similarity, exact in binary floating point)
    until every row and column have comparable off-diagonal norms. The factors are kept within
    2^+-512 and the sweeps bounded, so no input makes it loop for ever."""
    n = A.shape[0]
    done = False
    sweeps = 0
    while not done and sweeps < 100:
        sweeps += 1
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(A[j, i])
                    r += abs(A[i, j])
            if c != 0.0 and r != 0.0:
                g = r / 2.0
                f = 1.0
                s = c + r
                while c < g and f < 1e154:
                    f *= 2.0
                    c *= 4.0
                g = r * 2.0
                while c > g and f > 1e-154:
                    f /= 2.0
                    c /= 4.0
                if (c + r) / f < 0.95 * s:
                    done = False
                    g = 1.0 / f
                    for j in range(n):
                        A[i, j] *= g
                    for j in range(n):
                        A[j, i] *= f


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _hessenberg(H, ort):  # pragma: no cover - compiled
    """Reduce H to upper Hessenberg form in place by Householder similarities (orthes)."""
    n = H.shape[0]
    high = n - 1
    for m in range(1, high):
        scale = 0.0
        for i in range(m, high + 1):
            scale += abs(H[i, m - 1])
        if scale != 0.0:
            h = 0.0
            for i in range(high, m - 1, -1):
                ort[i] = H[i, m - 1] / scale
                h += ort[i] * ort[i]
            g = np.sqrt(h)
            if ort[m] > 0:
                g = -g
            h = h - ort[m] * g
            ort[m] = ort[m] - g
            for j in range(m, n):
                f = 0.0
                for i in range(high, m - 1, -1):
                    f += ort[i] * H[i, j]
                f /= h
                for i in range(m, high + 1):
                    H[i, j] -= f * ort[i]
            for i in range(0, high + 1):
                f = 0.0
                for j in range(high, m - 1, -1):
                    f += ort[j] * H[i, j]
                f /= h
                for j in range(m, high + 1):
                    H[i, j] -= f * ort[j]
            ort[m] = scale * ort[m]
            H[m, m - 1] = scale * g
            for i in range(m + 1, high + 1):
                H[i, m - 1] = 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def state_eigvals(m, C, K, lam, ok):  # pragma: no cover - compiled
    """Roots of det(lambda^2 diag(m) + lambda C + K) = 0 of every body.

    m (S, n) the masses (kg, the diagonal of M), C and K (S, n, n) in N s/m and N/m. Writes lam
    (S, 2n) complex (1/s) and ok (S,) bool: False where the matrices are not finite or the
    QR iteration did not converge (lam of that body is then undefined)."""
    S, n = m.shape
    N = 2 * n
    H = np.empty((N, N))
    ort = np.empty(N)
    wr = np.empty(N)
    wi = np.empty(N)
    for s in range(S):
        for i in range(N):
            for j in range(N):
                H[i, j] = 0.0
        finite = True
        for i in range(n):
            H[i, n + i] = 1.0
            for j in range(n):
                H[n + i, j] = -K[s, i, j] / m[s, i]
                H[n + i, n + j] = -C[s, i, j] / m[s, i]
                finite = finite and np.isfinite(H[n + i, j]) and np.isfinite(H[n + i, n + j])
        if not finite:
            ok[s] = False
            continue
        _balance(H)
        _hessenberg(H, ort)
        ok[s] = _eig_hessenberg(H, wr, wi)
        for i in range(N):
            lam[s, i] = complex(wr[i], wi[i])
