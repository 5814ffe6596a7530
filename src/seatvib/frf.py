"""Frequency responses of lumped body models (the paper's Eqs 7-11), vectorised.

One function, :func:`body_frf`, serves every caller: the GA (whole populations), the plots,
the passenger response to road excitation and the discrepancy workflow.

With a harmonic seat displacement Z0 e^{jwt}, Eq 7 gives the mass displacements

    Z(jw) = [K - w^2 M + jw C]^{-1} (b_k + jw b_c) Z0,

so the transmissibility of mass i is T_i = Z_i / Z0 (displacement, velocity and acceleration
transmissibility coincide, Eq 9). The force the seat exerts on the body is

    F = sum over seat links (k + jw c) (Z0 - Z_i)          (Eqs 10-11, with j*alpha read as j*w)

and DPMI = F / (jw Z0) in N s/m, APM = F / ((jw)^2 Z0) in kg.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .models import LumpedModel

if TYPE_CHECKING:
    import pandas as pd


@dataclass
class BodyResponse:
    """Complex frequency responses for a population of N parameter sets at F frequencies.

    Attributes
    ----------
    freq_hz : (F,) frequencies, Hz.
    transmissibility : (N, F, n) complex Z_i/Z0 of every mass, dimensionless.
    force_per_disp : (N, F) complex seat force per unit seat displacement, N/m, computed as
        (jw)^2 sum_i m_i T_i (equal to Eqs 10-11's seat-link sum, without its cancellation).
    stht_index : index of the head mass.

    method : how Eq 7 was solved, ``"solve"`` or ``"ldl"`` (see :func:`body_frf`).
    n_reference : number of (parameter set, frequency) systems that the ``"ldl"`` path handed to
        the reference solve (parameter sets outside its validity, element growth); 0 for "solve".

    The arrays may be non-contiguous views (``method="ldl"`` stores them frequency-major).
    """

    freq_hz: np.ndarray
    transmissibility: np.ndarray
    force_per_disp: np.ndarray
    stht_index: int
    method: str = "solve"
    n_reference: int = 0

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * self.freq_hz

    @property
    def stht_complex(self) -> np.ndarray:
        """(N, F) complex seat-to-head transmissibility."""
        return self.transmissibility[..., self.stht_index]

    @property
    def dpmi_complex(self) -> np.ndarray:
        """(N, F) complex driving-point mechanical impedance, N s/m."""
        return self.force_per_disp / (1j * self.omega)

    @property
    def apm_complex(self) -> np.ndarray:
        """(N, F) complex apparent mass, kg."""
        return self.force_per_disp / (1j * self.omega) ** 2

    @property
    def stht(self) -> np.ndarray:
        return np.abs(self.stht_complex)

    @property
    def dpmi(self) -> np.ndarray:
        return np.abs(self.dpmi_complex)

    @property
    def apm(self) -> np.ndarray:
        return np.abs(self.apm_complex)

    def magnitudes(self) -> dict[str, np.ndarray]:
        """{'stht', 'dpmi', 'apm'} magnitudes, each (N, F)."""
        return {"stht": self.stht, "dpmi": self.dpmi, "apm": self.apm}


def body_frf(model: LumpedModel, theta: np.ndarray, freq_hz: np.ndarray,
             loss_factor: np.ndarray | float | None = None, method: str = "auto") -> BodyResponse:
    """Frequency responses of ``model`` for parameter vectors ``theta`` at ``freq_hz``.

    Parameters
    ----------
    model : the lumped model (topology).
    theta : (P,) or (N, P) parameter vectors in ``model.param_names`` order, SI units.
    freq_hz : (F,) frequencies in Hz, > 0.
    loss_factor : optional structural loss factor per link (or scalar), k -> k(1 + j eta).
    method : how Eq 7 is solved; all give the same responses (to ~1e-12 relative, tested to 1e-9):

        * ``"solve"`` -- the reference: ``numpy.linalg.solve`` (LU with partial pivoting) of the
          dense n x n system at every (parameter set, frequency).
        * ``"ldl"`` -- a compiled (numba) sparse complex-symmetric L D L^T solve over the links'
          non-zeros only, population on the SIMD axis (:func:`ldl_plan`). Valid for every
          physical parameter set (masses > 0, stiffnesses and dampings >= 0, loss factors >= 0,
          every mass reaching the seat through damped links: then Im A is positive definite and no
          pivot vanishes); any parameter set outside that, and any system whose elimination shows
          element growth (:data:`LDL_GROWTH_LIMIT`), is recomputed by ``"solve"``.
        * ``"auto"`` (default) -- ``"ldl"`` for populations of at least :data:`AUTO_LDL_MIN_SETS`
          parameter sets when numba is installed, else ``"solve"`` (a single parameter set is
          cheap either way, and need not pay numba's import).

    Returns
    -------
    BodyResponse with (N, F, ...) arrays; N = 1 for a single vector.
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise ValueError("freq_hz: frequencies must be positive and finite")
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    if method not in FRF_METHODS:
        raise ValueError(f"method: expected one of {FRF_METHODS}, got {method!r}")
    if method == "auto":
        method = "ldl" if theta.shape[0] >= AUTO_LDL_MIN_SETS and _have_numba() else "solve"
    n_ref = 0
    if method == "ldl":
        T, force, n_ref = _frf_ldl(model, theta, f, loss_factor)
    else:
        T, force = _frf_solve(model, theta, f, loss_factor)
    return BodyResponse(freq_hz=f, transmissibility=T, force_per_disp=force, stht_index=model.stht_output,
                        method=method, n_reference=n_ref)


@dataclass
class BodyJacobian:
    """Complex responses and their exact derivatives w.r.t. the parameter vector.

    Attributes
    ----------
    freq_hz : (F,) frequencies, Hz.
    transmissibility : (N, F, n) complex Z_i/Z0 of every mass.
    force_per_disp : (N, F) complex seat force per unit seat displacement, N/m.
    outputs : indices of the masses whose transmissibility is differentiated.
    d_transmissibility : (N, F, len(outputs), P) complex dT_i/dtheta_p (units of 1/theta_p).
    d_force_per_disp : (N, F, P) complex dF/dtheta_p.
    """

    freq_hz: np.ndarray
    transmissibility: np.ndarray
    force_per_disp: np.ndarray
    outputs: tuple[int, ...]
    d_transmissibility: np.ndarray
    d_force_per_disp: np.ndarray


def body_frf_jacobian(model: LumpedModel, theta: np.ndarray, freq_hz: np.ndarray,
                      outputs: tuple[int, ...] | None = None) -> BodyJacobian:
    """Frequency responses of ``model`` and their analytic Jacobian, for a population.

    With A(jw) = K - w^2 M + jw C and A T = b (the seat forcing per unit z0), the derivative of
    the solution is dT/dtheta = A^{-1} (db/dtheta - dA/dtheta T). A is complex *symmetric*
    (K, M, C are), so the derivative of one output T_q needs only the adjoint solution
    W_q = A^{-1} e_q -- one more right-hand side of the same batched solve:

        dT_q/dkappa_l = -ext_l (D_l . W_q),     dT_q/dm_i = w^2 T_i W_{q,i},

    where kappa_l = k_l + jw c_l and ext_l = D_l . T + s_l is the extension of link l per unit
    seat displacement (``model.incidence()``). The seat force F = sum over seat links of
    kappa_l s_l ext_l needs no solve at all: by reciprocity (the driving-point dynamic
    stiffness of a network of elements kappa_e with extensions ext_e is stationary, so
    dF/dkappa_e = ext_e^2)

        dF/dk_l = ext_l^2,   dF/dc_l = jw ext_l^2,   dF/dm_i = -w^2 T_i^2.

    Parameters
    ----------
    model : the lumped model.
    theta : (P,) or (N, P) parameter vectors, SI units.
    freq_hz : (F,) frequencies in Hz, > 0.
    outputs : mass indices whose transmissibility derivatives are wanted (default: the
        STHT output, ``(model.stht_output,)``).

    Returns
    -------
    BodyJacobian. Checked against central differences in ``tests/test_models_frf.py``.
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise ValueError("freq_hz: frequencies must be positive and finite")
    outputs = (model.stht_output,) if outputs is None else tuple(int(q) for q in outputs)
    M, C, K, b_k, b_c = model.matrices(theta)
    N, n = b_k.shape
    w = 2 * np.pi * f
    jw = 1j * w
    # batch-last layout (n, n, N, F): the elimination below then works on contiguous slabs
    m = np.einsum("xii->ix", M)                                    # (n, N)
    A = (np.ascontiguousarray(np.transpose(K, (1, 2, 0)))[..., None]
         + jw * np.ascontiguousarray(np.transpose(C, (1, 2, 0)))[..., None])
    idx = np.arange(n)
    A[idx, idx] -= m[..., None] * w**2
    q = len(outputs)
    B = np.zeros((n, 1 + q, N, f.size), dtype=complex)
    B[:, 0] = b_k.T[..., None] + jw * b_c.T[..., None]
    for a_, o in enumerate(outputs):
        B[o, 1 + a_] = 1.0
    rhs = B[:, 0].copy()                                            # (n, N, F)
    X = _solve_batch_last(A, B)
    T = X[:, 0]                                                     # (n, N, F)
    W = X[:, 1:]                                                    # (n, q, N, F)
    # link extensions by indexing (the incidence is +-1; no BLAS call on the hot path)
    ia = np.array([i + 1 for i, _ in model.links])
    ib = np.array([j + 1 for _, j in model.links])
    Tf = np.concatenate([np.ones((1,) + T.shape[1:], dtype=complex), T])
    Wf = np.concatenate([np.zeros((1,) + W.shape[1:], dtype=complex), W])
    ext = Tf[ia] - Tf[ib]                                           # (L, N, F) per unit z0
    adj = Wf[ia] - Wf[ib]                                           # (L, q, N, F)
    force = np.sum(rhs * (1.0 - T), axis=0)                         # (N, F)
    w2 = w**2
    dT = np.concatenate([w2 * T[:, None] * W, -ext[:, None] * adj, -jw * ext[:, None] * adj], axis=0)  # (P, q, N, F)
    e2 = ext**2
    dF = np.concatenate([-w2 * T**2, e2, jw * e2], axis=0)          # (P, N, F)
    return BodyJacobian(f, np.moveaxis(T, 0, -1), force, outputs,
                        np.transpose(dT, (2, 3, 1, 0)), np.transpose(dF, (1, 2, 0)))


def _solve_batch_last(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Solve A X = B for a batch stored last: A (n, n, ...), B (n, q, ...) -> X (n, q, ...).

    Gaussian elimination without pivoting, vectorised over the batch. Safe here: A = K - w^2 M
    + jw C with C positive definite (every body is damped to the seat), so -jA has a positive
    definite Hermitian part and every leading principal submatrix is nonsingular. Several times
    faster than numpy.linalg.solve's per-matrix LAPACK calls for the small systems of a body.
    """
    A = A.copy()
    B = B.copy()
    n = A.shape[0]
    for k in range(n - 1):
        lk = A[k + 1:, k] / A[k, k]
        A[k + 1:, k + 1:] -= lk[:, None] * A[k, None, k + 1:]
        B[k + 1:] -= lk[:, None] * B[k, None]
    X = np.empty_like(B)
    for k in range(n - 1, -1, -1):
        s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k < n - 1 else B[k]
        X[k] = s / A[k, k]
    return X


@dataclass
class Eigen:
    """Roots of det(lambda^2 M + lambda C + K) = 0 for a population (body on a fixed seat).

    ``lam`` (N, 2n) complex eigenvalues, 1/s, sorted by |lambda|; ``shape`` (N, 2n, n) the
    displacement part of each eigenvector (unit norm); ``M``, ``C``, ``K`` the matrices.
    """

    lam: np.ndarray
    shape: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray

    @property
    def natural_frequency_hz(self) -> np.ndarray:
        """Undamped natural frequency |lambda| / 2 pi of every root, Hz."""
        return np.abs(self.lam) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """-Re(lambda) / |lambda|; 1 for real (overdamped) roots."""
        return -self.lam.real / np.abs(self.lam)

    def d_lambda(self, model: LumpedModel) -> np.ndarray:
        """(N, 2n, P) complex d lambda / d theta (simple roots; symmetric M, C, K).

        d lambda = -phi^T (lambda^2 dM + lambda dC + dK) phi / phi^T (2 lambda M + C) phi, with
        phi^T dM phi = phi_i^2 for m_i and phi^T dK phi = (D_l phi)^2 for k_l.
        """
        D, _ = model.incidence()
        phi = self.shape
        lam = self.lam
        den = np.einsum("xri,xrij,xrj->xr", phi, 2 * lam[..., None, None] * self.M[:, None] + self.C[:, None], phi)
        Dphi2 = np.einsum("ln,xrn->xrl", D, phi) ** 2
        num = np.concatenate([lam[..., None] ** 2 * phi**2, Dphi2, lam[..., None] * Dphi2], axis=-1)
        return -num / den[..., None]


def root_vectors(M: np.ndarray, C: np.ndarray, K: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Displacement eigenvectors of given simple roots, by one step of inverse iteration.

    ``M``, ``C``, ``K`` (k, n, n) and ``lam`` (k,) a root of det(lambda^2 M + lambda C + K) = 0
    each (e.g. from ``eigen(..., vectors=False)``). Solves (lambda^2 M + lambda C + K) x = b
    for a fixed b: the matrix is singular up to the rounding of lambda, so x is the null vector
    to about that rounding (one step of inverse iteration at the eigenvalue itself; Golub & Van
    Loan, Matrix Computations, 7.6.1). Returns (k, n) complex, unit 2-norm, sign/phase
    arbitrary. Many times cheaper than the eigenvectors of the first-order form, and
    what :meth:`Eigen.d_lambda` needs for a few active roots.
    """
    lam = np.asarray(lam)
    n = M.shape[-1]
    Q = lam[:, None, None] ** 2 * M + lam[:, None, None] * C + K
    b = np.broadcast_to(1.0 + 0.1 * np.arange(n), (lam.size, n))[..., None].astype(complex)
    try:
        x = np.linalg.solve(Q, b)[..., 0]
    except np.linalg.LinAlgError:   # lambda exact to the last bit: Q singular; shift by an ulp-sized step
        x = np.linalg.solve(Q + 1e-14 * np.abs(Q).max(axis=(1, 2))[:, None, None] * np.eye(n), b)[..., 0]
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _state_matrix(M, C, K):
    """The first-order form [[0, I], [-M^-1 K, -M^-1 C]] (N, 2n, 2n); M is diagonal (lumped masses)."""
    N, n, _ = M.shape
    minv = 1.0 / np.einsum("nii->ni", M)[:, :, None]
    Aa = np.zeros((N, 2 * n, 2 * n))
    Aa[:, :n, n:] = np.eye(n)
    Aa[:, n:, :n] = -(minv * K)
    Aa[:, n:, n:] = -(minv * C)
    return Aa


def _eig_kernel():
    """The compiled eigenvalue kernel, or None without numba."""
    try:
        from . import _eig_kernel as kern
    except ImportError:  # pragma: no cover - numba is a dependency; kept for a bare install
        return None
    return kern


def eigen(model: LumpedModel, theta: np.ndarray, vectors: bool = True, sort: bool = True,
          method: str = "auto") -> Eigen:
    """Batched eigen-analysis of the body on a fixed seat (first-order form).

    ``vectors=False``: eigenvalues only (``shape`` is then None), faster. ``sort=False`` (with
    ``vectors=False``): in LAPACK's order (a complex-conjugate pair adjacent, the root with the
    positive imaginary part first), for callers that treat every root alike. ``method`` (with
    ``vectors=False``): ``'auto'`` the compiled eigenvalues of :mod:`seatvib._eig_kernel`
    (balancing, Hessenberg, Francis QR; about twice as fast as LAPACK at this size) when numba
    is installed, ``'numpy'`` LAPACK's dgeev through ``numpy.linalg.eigvals``. Both agree to the
    rounding of the roots; a body the compiled QR does not converge on goes to LAPACK."""
    M, C, K, _, _ = model.matrices(theta)
    N, n, _ = M.shape
    if method not in ("auto", "numpy"):
        raise ValueError(f"eigen: method must be 'auto' or 'numpy', got {method!r}")
    if not vectors:
        kern = _eig_kernel() if method == "auto" else None
        if kern is not None:
            lam = np.empty((N, 2 * n), dtype=complex)
            ok = np.zeros(N, dtype=bool)
            kern.state_eigvals(np.ascontiguousarray(np.einsum("nii->ni", M)), C, K, lam, ok)
            if not ok.all():
                bad = np.flatnonzero(~ok)
                lam[bad] = eigen(model, np.atleast_2d(theta)[bad], vectors=False, sort=False, method="numpy").lam
        else:
            lam = np.linalg.eigvals(_state_matrix(M, C, K))
        if not sort:
            return Eigen(lam, None, M, C, K)
        order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, axis=1)
        return Eigen(np.take_along_axis(lam, order, axis=1), None, M, C, K)
    Aa = _state_matrix(M, C, K)
    lam, vec = np.linalg.eig(Aa)
    order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, axis=1)  # ties: negative imag first
    lam = np.take_along_axis(lam, order, axis=1)
    vec = np.take_along_axis(vec, order[:, None, :], axis=2)
    phi = np.moveaxis(vec[:, :n, :], 1, 2)  # (N, 2n, n)
    phi = phi / np.linalg.norm(phi, axis=-1, keepdims=True)
    return Eigen(lam, phi, M, C, K)


def modes(model: LumpedModel, theta: np.ndarray) -> "pd.DataFrame":
    """The modes of one body on a fixed seat, as a table.

    One row per complex-conjugate pair (an oscillatory mode) and per real root (an overdamped,
    non-oscillatory motion), sorted by natural frequency. Columns:

    ``mode`` (1-based), ``kind`` (oscillatory / overdamped), ``natural_frequency_hz``
    (|lambda|/2 pi), ``damped_frequency_hz`` (Im lambda / 2 pi), ``damping_ratio``
    (-Re lambda / |lambda|), ``dominant_segment`` (the mass label with the largest share of the
    mode's kinetic energy m_i |phi_i|^2), ``dominant_energy_share`` and one
    ``ke_share_<mass>`` column per mass.
    """
    import pandas as pd

    theta = np.asarray(theta, dtype=float)
    if theta.ndim != 1:
        raise ValueError("modes: theta must be one parameter vector (P,)")
    e = eigen(model, theta)
    lam, phi, m = e.lam[0], e.shape[0], np.diag(e.M[0])
    keep = lam.imag > -1e-9 * np.abs(lam)
    rows = []
    for lam_r, ph in zip(lam[keep], phi[keep]):
        ke = m * np.abs(ph) ** 2
        share = ke / ke.sum()
        j = int(np.argmax(share))
        real = abs(lam_r.imag) <= 1e-9 * abs(lam_r)
        row = {"kind": "overdamped" if real else "oscillatory",
               "natural_frequency_hz": abs(lam_r) / (2 * np.pi),
               "damped_frequency_hz": 0.0 if real else lam_r.imag / (2 * np.pi),
               "damping_ratio": -lam_r.real / abs(lam_r),
               "dominant_segment": model.mass_labels[j],
               "dominant_energy_share": float(share[j])}
        row.update({f"ke_share_{name}": float(s) for name, s in zip(model.mass_names, share)})
        rows.append(row)
    df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind="stable").reset_index(drop=True)
    df.insert(0, "mode", np.arange(1, len(df) + 1))
    return df


def modes_table(bodies: dict) -> "pd.DataFrame":
    """:func:`modes` of several bodies in one table: ``{name: (model, theta)}`` -> rows with a
    leading ``body`` column (the per-mass ``ke_share_*`` columns are those of each model)."""
    import pandas as pd

    parts = []
    for name, (model, theta) in bodies.items():
        df = modes(model, theta)
        df.insert(0, "body", name)
        parts.append(df)
    return pd.concat(parts, ignore_index=True)


def natural_frequencies(model: LumpedModel, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undamped natural frequencies |lambda|/2 pi (Hz) and damping ratios of the body on a fixed seat.

    Returns arrays (N, R) sorted by frequency, one entry per complex pair and per real root
    (R = n when every mode is oscillatory; rows with fewer roots are padded with NaN).
    """
    e = eigen(model, theta)
    lam = e.lam
    keep = lam.imag > -1e-9 * np.abs(lam)
    R = int(keep.sum(axis=1).max())
    freqs = np.full((lam.shape[0], R), np.nan)
    zetas = np.full((lam.shape[0], R), np.nan)
    for p in range(lam.shape[0]):
        lp = lam[p, keep[p]]
        freqs[p, : lp.size] = np.abs(lp) / (2 * np.pi)
        zetas[p, : lp.size] = -lp.real / np.abs(lp)
    return freqs, zetas


def state_space(model: LumpedModel, theta: np.ndarray):
    """First-order form x' = A x + B u, x = [z, z'], u = [z0, z0'] for one parameter vector.

    Returns (A, B) as numpy arrays; used by the time-domain passenger response and by the
    independent checks against python-control.
    """
    M, C, K, b_k, b_c = (a[0] for a in model.matrices(np.asarray(theta).reshape(1, -1)))
    n = model.n_dof
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.zeros((2 * n, 2))
    B[n:, 0] = Minv @ b_k
    B[n:, 1] = Minv @ b_c
    return A, B


# ----------------------------------------------------------------------------- FRF solvers
# (used by body_frf; the reference "solve" and the fast sparse "ldl" path)

FRF_METHODS = ("auto", "solve", "ldl")

#: ``method="auto"`` takes the compiled path from this many parameter sets on (GA populations,
#: finite-difference Jacobians); below it the reference solve is as fast and needs no numba.
AUTO_LDL_MIN_SETS = 16

#: Element-growth bound of the pivot-free L D L^T: a system in which some |a_ik|^2 / |d_k| exceeds
#: this many times max|a_ij| is recomputed by the pivoted reference solve (the factorisation's
#: rounding errors grow with this ratio). No parameter set of the paper's model within a decade
#: of the published values reaches it; lightly damped bodies on a resonance do (~0.1 % of systems).
LDL_GROWTH_LIMIT = 1e2


def _frf_solve(model: LumpedModel, theta: np.ndarray, f: np.ndarray, loss_factor=None):
    """Reference: dense ``numpy.linalg.solve`` of Eq 7 at every (parameter set, frequency).

    Returns T (N, F, n) complex and the seat force per unit seat displacement (N, F), N/m
    (:func:`_seat_force`).
    """
    M, C, K, b_k, b_c = model.matrices(theta, loss_factor=loss_factor)
    w = 2 * np.pi * f
    jw = 1j * w
    # A[n, f] = K - w^2 M + jw C  -> (N, F, n, n)
    A = K[:, None] - (w**2)[None, :, None, None] * M[:, None] + jw[None, :, None, None] * C[:, None]
    rhs = b_k[:, None, :] + jw[None, :, None] * b_c[:, None, :]
    T = np.linalg.solve(A, rhs[..., None])[..., 0]
    return T, _seat_force(M, T, w[None, :])


def _seat_force(M: np.ndarray, T: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Seat force per unit seat displacement, N/m: F = (jw)^2 sum_i m_i T_i (Newton for the body).

    Equal to Eqs 10-11's sum over the seat links (k + jw c)(1 - T_i) (sum the rows of Eq 7: the
    internal links cancel), but free of the cancellation 1 - T_i ~ 0 at low frequency, where the
    seat-link form loses digits (measured: to ~1e-9 relative for stiff bodies at 0.1 Hz).
    M (N, n, n), T (N, ..., n), w broadcastable to T[..., 0].
    """
    m = np.diagonal(M, axis1=-2, axis2=-1)
    m = m.reshape(m.shape[:1] + (1,) * (T.ndim - 2) + m.shape[1:])
    return -(w**2) * np.sum(m * T, axis=-1)


def _solve_pairs(model: LumpedModel, theta: np.ndarray, w: np.ndarray, loss_factor=None):
    """Reference solve for individual (parameter set, angular frequency) pairs: theta (S, P), w (S,)."""
    M, C, K, b_k, b_c = model.matrices(theta, loss_factor=loss_factor)
    jw = 1j * w
    A = K - (w**2)[:, None, None] * M + jw[:, None, None] * C
    rhs = b_k + jw[:, None] * b_c
    T = np.linalg.solve(A, rhs[..., None])[..., 0]
    return T, _seat_force(M, T, w)


_NUMBA: list[bool] = []


def _have_numba() -> bool:
    """numba importable (checked once per process)."""
    if not _NUMBA:
        try:
            import numba  # noqa: F401
        except ImportError:
            _NUMBA.append(False)
        else:
            _NUMBA.append(True)
    return _NUMBA[0]


@dataclass(frozen=True)
class LDLPlan:
    """Symbolic sparse L D L^T of a model's dynamic stiffness (one per topology, cached).

    Attributes
    ----------
    order : (n,) elimination order (position -> mass index), greedy minimum degree.
    rows, cols : (E,) structural entries of the lower triangle (incl. fill) in elimination
        positions, rows >= cols; entries 0..n-1 are the diagonal.
    G : (E, L) link-to-entry map: entry e of K (or C) is ``G[e] @ k`` (``@ c``).
    Bs : (L, n) seat-link selector in elimination positions (b_k = k @ Bs).
    seat : positions of the masses with a seat link.
    connected : every mass reaches the seat through links (else K and C are singular).
    ptr, idx, ent : column k of L has rows ``idx[ptr[k]:ptr[k+1]]`` stored in entries ``ent[...]``.
    upd_ptr, upd_e, upd_a, upd_b : the Schur-complement updates of step k,
        ``a[upd_e] -= l[upd_a] * u[upd_b]``.
    """

    order: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    G: np.ndarray
    Bs: np.ndarray
    seat: np.ndarray
    connected: bool
    ptr: np.ndarray
    idx: np.ndarray
    ent: np.ndarray
    upd_ptr: np.ndarray
    upd_e: np.ndarray
    upd_a: np.ndarray
    upd_b: np.ndarray

    @property
    def n_entries(self) -> int:
        return int(self.rows.size)

    @property
    def n_offdiag(self) -> int:
        return int(self.idx.size)

    @property
    def fill(self) -> int:
        """Entries of L that are structurally zero in A."""
        return int(np.count_nonzero(self.G[len(self.order):].any(axis=1) == 0))

    def flops_per_system(self) -> int:
        """Real floating-point operations of one (parameter set, frequency) solve by the kernel.

        Counted as the kernel does them (a division, a max or a comparison counts 1): assembly 6
        per entry (with the scale max|a|^2) + 2 per pivot, pivot reciprocal 6, L column 6 per entry
        + 9 for the growth test, Schur update 8, right-hand side 2 per seat mass, forward and back
        substitution 8 per L entry each, diagonal scaling 6 per mass, seat force 4 per mass + 2,
        growth flag 2.
        """
        n, E, nl, nu, ns = len(self.order), self.n_entries, self.n_offdiag, int(self.upd_e.size), int(self.seat.size)
        return 6 * E + 2 * n + 6 * n + 15 * nl + 8 * nu + 2 * ns + 16 * nl + 6 * n + 4 * n + 4


def dense_lu_flops(n: int) -> int:
    """Real flops of one dense complex n x n LU solve (what ``method="solve"`` costs per system).

    Elimination: sum_j j^2 = (n-1)n(2n-1)/6 complex multiply-adds (8 real flops each) and n(n-1)/2
    multipliers (a complex product by the pivot's reciprocal, 6 flops); forward and back
    substitution: n(n-1) multiply-adds and n pivot products. Pivot search, assembly and the seat
    force are not counted.
    """
    return 8 * (n - 1) * n * (2 * n - 1) // 6 + 6 * n * (n - 1) // 2 + 8 * n * (n - 1) + 6 * n


def ldl_plan(model: LumpedModel) -> LDLPlan:
    """The symbolic factorisation behind ``body_frf(..., method="ldl")`` (cached on the model)."""
    cache = model._cache
    if "ldl_plan" in cache:
        return cache["ldl_plan"]
    D, s = model._incidence()
    n = model.n_dof
    adj = (np.abs(D).T @ np.abs(D)) > 0
    np.fill_diagonal(adj, False)
    # greedy minimum-degree elimination order (ties: lowest mass index), with its fill
    g = adj.copy()
    left = list(range(n))
    order = []
    while left:
        deg = [int(g[i, left].sum()) for i in left]
        v = left[int(np.argmin(deg))]
        nb = [j for j in left if g[v, j]]
        for a in nb:
            for b in nb:
                if a != b:
                    g[a, b] = True
        order.append(v)
        left.remove(v)
    order = np.array(order, dtype=np.int64)
    pos = np.empty(n, dtype=np.int64)
    pos[order] = np.arange(n)
    gp = g[np.ix_(order, order)]  # filled graph in elimination positions
    nbrs = [[i for i in range(k + 1, n) if gp[i, k]] for k in range(n)]
    entries = [(k, k) for k in range(n)] + [(i, k) for k in range(n) for i in nbrs[k]]
    eidx = {e: j for j, e in enumerate(entries)}
    rows = np.array([e[0] for e in entries], dtype=np.int64)
    cols = np.array([e[1] for e in entries], dtype=np.int64)
    Dp = D[:, order]
    G = Dp[:, rows].T * Dp[:, cols].T  # (E, L): K_rc = sum_l D_lr k_l D_lc
    Bs = np.abs(Dp) * s[:, None]
    seat = np.flatnonzero(Bs.any(axis=0)).astype(np.int64)
    # connectivity of every mass to the seat through the links
    reach = np.zeros(n, dtype=bool)
    reach[np.abs(D[s > 0]).any(axis=0)] = True
    for _ in range(n):
        reach = reach | (adj[:, reach].any(axis=1))
    ptr = np.zeros(n + 1, dtype=np.int64)
    for k in range(n):
        ptr[k + 1] = ptr[k] + len(nbrs[k])
    idx = np.array([i for k in range(n) for i in nbrs[k]], dtype=np.int64)
    ent = np.array([eidx[(i, k)] for k in range(n) for i in nbrs[k]], dtype=np.int64)
    ue, ua, ub, up = [], [], [], [0]
    for k in range(n):
        for t, i in enumerate(nbrs[k]):
            for t2, j in enumerate(nbrs[k][: t + 1]):
                ue.append(eidx[(i, j)])
                ua.append(eidx[(i, k)])
                ub.append(t2)
        up.append(len(ue))
    plan = LDLPlan(order=order, rows=rows, cols=cols, G=G, Bs=Bs, seat=seat, connected=bool(reach.all()),
                   ptr=ptr, idx=idx, ent=ent, upd_ptr=np.array(up, dtype=np.int64),
                   upd_e=np.array(ue, dtype=np.int64), upd_a=np.array(ua, dtype=np.int64),
                   upd_b=np.array(ub, dtype=np.int64))
    cache["ldl_plan"] = plan
    return plan


def _ldl_valid_rows(m, k, c, eta) -> np.ndarray:
    """Parameter sets for which the pivot-free factorisation is guaranteed to exist (Im A > 0)."""
    ok = np.isfinite(m).all(1) & np.isfinite(k).all(1) & np.isfinite(c).all(1)
    ok &= (m > 0).all(1) & (k >= 0).all(1) & (c >= 0).all(1)
    if eta is None:
        ok &= (c > 0).all(1)
    else:
        ok &= np.isfinite(eta).all(1) & (eta >= 0).all(1) & ((c > 0) | (eta * k > 0)).all(1)
    return ok


def _frf_ldl(model: LumpedModel, theta: np.ndarray, f: np.ndarray, loss_factor=None):
    """Eq 7 by the compiled sparse L D L^T (see ``body_frf``).

    Returns T, force as :func:`_frf_solve` does, and the number of systems that were handed to
    the reference solve.
    """
    try:
        from ._frf_kernel import ldl_frf_kernel
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        raise ImportError("body_frf(method='ldl') needs numba (pip install numba); "
                          "method='solve' needs nothing extra") from exc
    plan = ldl_plan(model)
    m, k, c = model.split(theta)
    N, L, n = m.shape[0], k.shape[1], model.n_dof
    eta = None
    if loss_factor is not None:
        eta_in = np.asarray(loss_factor)
        if np.iscomplexobj(eta_in):
            return (*_frf_solve(model, theta, f, loss_factor), N * f.size)
        eta = np.array(np.broadcast_to(eta_in.astype(float), (N, L)))
    ok = _ldl_valid_rows(m, k, c, eta) if plan.connected else np.zeros(N, dtype=bool)
    w = 2 * np.pi * f
    F = w.size
    rows = np.flatnonzero(ok)
    Nv = rows.size
    Tb = np.empty((F, n, Nv), dtype=complex)
    fb = np.empty((F, Nv), dtype=complex)
    flag = np.zeros((F, Nv), dtype=bool)
    if Nv:
        kv, cv, mv = k[rows], c[rows], m[rows]
        G = plan.G
        Kr = np.ascontiguousarray(G @ kv.T)
        Cv = np.ascontiguousarray(G @ cv.T)
        bkr = np.ascontiguousarray(plan.Bs.T @ kv.T)
        bc = np.ascontiguousarray(plan.Bs.T @ cv.T)
        if eta is None:
            Ki = np.zeros_like(Kr)
            bki = np.zeros_like(bkr)
        else:
            hk = kv * eta[rows]
            Ki = np.ascontiguousarray(G @ hk.T)
            bki = np.ascontiguousarray(plan.Bs.T @ hk.T)
        mm = np.ascontiguousarray(mv[:, plan.order].T)
        ldl_frf_kernel(Kr, Ki, Cv, mm, bkr, bki, bc, w, plan.ptr, plan.idx, plan.ent, plan.upd_ptr,
                       plan.upd_e, plan.upd_a, plan.upd_b, plan.seat, plan.order, LDL_GROWTH_LIMIT**2,
                       Tb, fb, flag)
    if Nv == N and not flag.any():
        return Tb.transpose(2, 0, 1), fb.T, 0
    # some parameter sets or systems go to the reference solve
    T = np.empty((N, F, n), dtype=complex)
    force = np.empty((N, F), dtype=complex)
    if Nv:
        T[rows] = Tb.transpose(2, 0, 1)
        force[rows] = fb.T
        q_bad, p_bad = np.nonzero(flag)
        if q_bad.size:
            pr = rows[p_bad]
            Tp, fp = _solve_pairs(model, theta[pr], w[q_bad], None if eta is None else eta[pr])
            T[pr, q_bad] = Tp
            force[pr, q_bad] = fp
    bad = np.flatnonzero(~ok)
    if bad.size:
        Tr, fr = _frf_solve(model, theta[bad], f, None if eta is None else eta[bad])
        T[bad] = Tr
        force[bad] = fr
    return T, force, int(np.count_nonzero(flag)) + bad.size * F
