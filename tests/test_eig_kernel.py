"""The compiled eigenvalues of the body's first-order form against LAPACK and the definition."""

import numpy as np
import pytest

from seatvib.fit import Bounds, ParamMap
from seatvib.frf import eigen

BOUNDS = {"mass_kg": [0.5, 40], "stiffness_n_per_m": [1e2, 1e6], "damping_n_s_per_m": [10, 1e4], "log_scale": True}


@pytest.fixture(scope="module")
def bodies(paper_model):
    """Random bodies over the paper's whole search box, and bodies with every coordinate on a bound."""
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    s = np.random.default_rng(11).uniform(size=(600, pm.U))
    s[0], s[1] = 0.0, 1.0
    s[2, ::2], s[3, 1::2] = 0.0, 1.0
    return pm.of_s(s)[0]


def _nearest_errors(a, b):
    """Per body, the largest relative distance from a root of a to the nearest root of b."""
    d = np.abs(a[:, :, None] - b[:, None, :]).min(axis=2) / np.abs(a)
    return d.max(axis=1)


def test_compiled_roots_equal_lapack(paper_model, bodies):
    got = eigen(paper_model, bodies, vectors=False, sort=False, method="auto").lam
    ref = eigen(paper_model, bodies, vectors=False, sort=False, method="numpy").lam
    assert got.shape == ref.shape == (len(bodies), 2 * paper_model.n_dof)
    # both ways round, so that no root is matched twice and none left out
    assert np.all(_nearest_errors(got, ref) < 1e-8) and np.all(_nearest_errors(ref, got) < 1e-8)
    # the sorted output (by |lambda|) is the same root by root
    gs = eigen(paper_model, bodies, vectors=False, method="auto").lam
    rs = eigen(paper_model, bodies, vectors=False, method="numpy").lam
    assert np.max(np.abs(gs - rs) / np.abs(rs)) < 1e-8


def test_compiled_roots_solve_the_characteristic_equation(paper_model, bodies):
    """Independent of LAPACK: lambda^2 M + lambda C + K is singular at every root (its smallest
    singular value is at rounding level relative to the terms' size), and the roots are as many
    as the first-order form has."""
    e = eigen(paper_model, bodies[:80], vectors=False, sort=False)
    Q = e.lam[..., None, None] ** 2 * e.M[:, None] + e.lam[..., None, None] * e.C[:, None] + e.K[:, None]
    size = (np.abs(e.lam) ** 2 * np.abs(e.M).max(axis=(1, 2))[:, None] + np.abs(e.lam) * np.abs(e.C).max(axis=(1, 2))[:, None]
            + np.abs(e.K).max(axis=(1, 2))[:, None])
    smin = np.linalg.svd(Q, compute_uv=False)[..., -1]
    assert np.max(smin / size) < 1e-9
    # a root that is not one: far from singular
    Q_off = (1.1 * e.lam[..., None, None]) ** 2 * e.M[:, None] + 1.1 * e.lam[..., None, None] * e.C[:, None] + e.K[:, None]
    assert np.median(np.linalg.svd(Q_off, compute_uv=False)[..., -1] / size) > 1e-4


def test_compiled_roots_come_in_lapack_order(paper_model, bodies):
    """A complex pair adjacent and exactly conjugate, the positive imaginary part first; real roots
    exactly real (the damping-rule derivatives copy a root's derivative to its conjugate)."""
    lam = eigen(paper_model, bodies, vectors=False, sort=False).lam
    n_pairs = 0
    for row in lam:
        i = 0
        while i < row.size:
            if row[i].imag != 0:
                assert row[i].imag > 0 and row[i + 1] == np.conj(row[i])
                n_pairs += 1
                i += 2
            else:
                i += 1
    assert n_pairs > 2 * len(lam)      # mostly oscillatory bodies: the pair logic is exercised
    assert np.sum(lam.imag == 0) > 50   # and overdamped roots too


def test_badly_scaled_body_is_balanced(paper_model):
    """Stiff links on light masses beside soft links on heavy ones (entries of the state matrix
    from 1e-3 to 1e9): the compiled roots still match LAPACK, which balances too."""
    theta = np.array([0.05, 30, 0.05, 30, 0.05, 0.85] + [1e8, 1e2, 1e8, 1e2, 1e8, 1e2, 1e8]
                     + [1e4, 10, 1e4, 10, 1e4, 10, 1e4], dtype=float)
    got = eigen(paper_model, theta, vectors=False, method="auto").lam
    ref = eigen(paper_model, theta, vectors=False, method="numpy").lam
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-8


def test_not_finite_body_is_flagged_and_goes_to_lapack(paper_model, bodies):
    from seatvib import _eig_kernel

    bad = bodies[:3].copy()
    bad[1, 8] = np.inf
    M, C, K, _, _ = paper_model.matrices(bad)
    lam = np.empty((3, 12), dtype=complex)
    ok = np.ones(3, dtype=bool)
    _eig_kernel.state_eigvals(np.ascontiguousarray(np.einsum("nii->ni", M)), C, K, lam, ok)
    assert ok.tolist() == [True, False, True]
    # the flagged body goes to LAPACK, which refuses it the same way as without the kernel
    with pytest.raises(np.linalg.LinAlgError):
        eigen(paper_model, bad, vectors=False, method="numpy")
    with pytest.raises(np.linalg.LinAlgError):
        eigen(paper_model, bad, vectors=False, method="auto")


def test_unconverged_bodies_take_lapacks_roots(paper_model, bodies, monkeypatch):
    from seatvib import _eig_kernel

    real = _eig_kernel.state_eigvals

    def flaky(m, C, K, lam, ok):
        real(m, C, K, lam, ok)
        ok[::3] = False
        lam[::3] = np.nan

    monkeypatch.setattr(_eig_kernel, "state_eigvals", flaky)
    got = eigen(paper_model, bodies[:9], vectors=False, sort=False).lam
    ref = eigen(paper_model, bodies[:9], vectors=False, sort=False, method="numpy").lam
    assert np.array_equal(got[::3], ref[::3])          # LAPACK's, bit for bit
    assert np.all(np.isfinite(got))


def test_eigen_rejects_an_unknown_method(paper_model, bodies):
    with pytest.raises(ValueError, match="method"):
        eigen(paper_model, bodies[:2], vectors=False, method="kernel")
