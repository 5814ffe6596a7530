"""frf: the documented contracts not covered by the ldl-vs-solve comparisons of test_frf_methods.py --
which parameter sets the fast path hands to the reference (and with their loss factors), the growth
threshold, the elimination order, the modal parameters of natural_frequencies, the flop counts, the
input checks and the fallbacks when numba is missing.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from seatvib import frf
from seatvib.frf import LDL_GROWTH_LIMIT, body_frf, dense_lu_flops, ldl_plan, natural_frequencies
from seatvib.models import model_from_dict

pytest.importorskip("numba")


def _model(links, n, masses=None):
    masses = masses or [1.0] * n
    return model_from_dict({"name": "t", "masses": [{"name": f"m{i}", "value": v} for i, v in enumerate(masses)],
                            "links": [{"between": [a, b], "k": {"name": f"k{l}", "value": 1.0},
                                       "c": {"name": f"c{l}", "value": 1.0}} for l, (a, b) in enumerate(links)]})


CHAIN2 = [("seat", "m0"), ("m0", "m1")]
F3 = np.array([0.7, 3.0, 11.0])


def _chain_theta(m0=1.0, m1=1.5, k=(4e4, 1e4), c=(300.0, 80.0)):
    return np.array([m0, m1, *k, *c], dtype=float)


def _n_ref(model, theta, eta=None, f=F3):
    a = body_frf(model, theta, f, eta, method="solve")
    b = body_frf(model, theta, f, eta, method="ldl")
    np.testing.assert_allclose(b.transmissibility, a.transmissibility, rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(b.force_per_disp, a.force_per_disp, rtol=1e-9, atol=1e-300)
    return b.n_reference


# (change to the chain's parameters, loss factors or None, on the fast path?)
ROUTING = [
    ({}, None, True),
    ({"m0": 0.0}, None, False),              # masses > 0
    ({"m1": np.inf}, None, False),           # finite
    ({"k": (np.inf, 1e4)}, None, False),
    ({"c": (300.0, np.nan)}, None, False),
    ({"k": (4e4, 0.0)}, None, True),         # stiffness >= 0: a pure damper is fine
    ({"k": (4e4, 0.5)}, None, True),
    ({"k": (4e4, -1.0)}, None, False),
    ({"c": (300.0, 0.0)}, None, False),      # without a loss factor every link needs damping
    ({"c": (300.0, 0.5)}, None, True),
    ({"c": (300.0, -1.0)}, None, False),
    ({"c": (300.0, 0.0)}, [0.0, 0.1], True),   # ... which a loss factor on a stiff link can give
    ({"c": (300.0, 0.0)}, [0.1, 0.0], False),  # an undamped link with no loss factor
    ({"c": (300.0, 0.5)}, [0.1, 0.0], True),
    ({"c": (300.0, 0.0), "k": (4e4, 5.0)}, [0.0, 0.1], True),   # eta k = 0.5 N/m > 0
    ({"c": (300.0, 0.0), "k": (4e4, 0.0)}, [0.0, 0.1], False),  # neither c nor eta k
    ({}, [0.0, 0.0], True),                  # loss factors >= 0
    ({}, [0.1, -0.1], False),
    ({}, [0.1, np.nan], False),
    ({"m0": np.nan}, [0.1, 0.1], False),     # a loss factor does not excuse a bad parameter
]


@pytest.mark.parametrize("change, eta, fast", ROUTING)
def test_which_parameter_sets_stay_on_the_fast_path(change, eta, fast):
    model = _model(CHAIN2, 2)
    theta = _chain_theta(**change)
    eta_arr = None if eta is None else np.array([eta])
    with np.errstate(all="ignore"):
        n_ref = _n_ref(model, theta[None], eta_arr)
    assert n_ref == (0 if fast else F3.size)


def test_mixed_population_routes_each_set_on_its_own():
    """One bad set does not send the whole population to the reference, with or without loss factors."""
    model = _model(CHAIN2, 2)
    good = _chain_theta()
    pop = np.tile(good, (6, 1))
    pop[1, 5] = np.nan        # a NaN damping
    pop[3, 3] = np.inf        # an infinite stiffness
    pop[4, 4] = -2.0          # a negative damping
    with np.errstate(all="ignore"):
        assert _n_ref(model, pop) == 3 * F3.size
    eta = np.full((6, 2), 0.05)
    eta[2, 1] = -0.05         # a negative loss factor in one set only
    pop2 = np.tile(good, (6, 1))
    assert _n_ref(model, pop2, eta) == F3.size
    eta[5, 0] = np.inf
    with np.errstate(all="ignore"):
        assert _n_ref(model, pop2, eta) == 2 * F3.size


def test_reference_solves_keep_the_loss_factor(paper_model):
    """Sets (and growth-flagged systems) handed to the reference are solved with their loss factors."""
    pop = np.tile(paper_model.defaults, (4, 1))
    pop[1, paper_model.c_slice.start] = 0.0      # an undamped seat link ...
    eta = np.full((4, paper_model.n_links), 0.2)
    eta[1, 0] = 0.0                               # ... without loss factor: this set goes to the reference
    f = np.array([1.0, 4.5, 9.0])
    a = body_frf(paper_model, pop, f, eta, method="solve")
    b = body_frf(paper_model, pop, f, eta, method="ldl")
    assert b.n_reference == f.size
    np.testing.assert_allclose(b.transmissibility, a.transmissibility, rtol=1e-9)
    np.testing.assert_allclose(b.force_per_disp, a.force_per_disp, rtol=1e-9)
    no_eta = body_frf(paper_model, pop[1], f, method="solve")
    assert np.max(np.abs(no_eta.stht[0] - b.stht[1])) > 1e-3  # the loss factor matters here
    # the growth-flagged systems of test_frf_methods' vanishing pivot, with a loss factor
    model = _model(CHAIN2, 2)
    m1, k1, k2, c = 2.0, 3e4, 1e4, 1e-2
    w = np.sqrt((k1 + k2) / m1)
    theta = np.array([[m1, 1.0, k1, k2, c, c]])
    eta = np.array([[0.0, 1e-4]])  # adds 1 N/m to Im a_00 (2.8 from the dampers): still flagged
    fr = np.array([w / (2 * np.pi), 2.0])
    a = body_frf(model, theta, fr, eta, method="solve")
    b = body_frf(model, theta, fr, eta, method="ldl")
    assert b.n_reference == 1
    np.testing.assert_allclose(b.transmissibility, a.transmissibility, rtol=1e-10)
    np.testing.assert_allclose(b.force_per_disp, a.force_per_disp, rtol=1e-10)


def test_complex_loss_factors_go_to_the_reference(paper_model):
    pop = np.tile(paper_model.defaults, (3, 1))
    eta = np.full((3, paper_model.n_links), 0.1 + 0.02j)
    f = np.array([2.0, 5.0])
    a = body_frf(paper_model, pop, f, eta, method="solve")
    b = body_frf(paper_model, pop, f, eta, method="ldl")
    assert b.n_reference == 3 * f.size
    np.testing.assert_array_equal(b.transmissibility, a.transmissibility)
    np.testing.assert_array_equal(b.force_per_disp, a.force_per_disp)


def _chain_at_growth(ratio, w=2 * np.pi * 5.0, k=(3e4, 1e4), c=(0.2, 0.2), m1=20.0):
    """Chain parameters whose first pivot gives the element growth |a10|^2 / (|d0| max|a|) = ratio at w."""
    k1, k2 = k
    c1, c2 = c
    a10 = abs(k2 + 1j * w * c2)
    a11 = abs(k2 - w * w * m1 + 1j * w * c2)
    d0 = a10 ** 2 / (ratio * max(a10, a11))
    im = w * (c1 + c2)
    assert d0 > im and d0 < max(a10, a11)
    m0 = (k1 + k2 - np.sqrt(d0 ** 2 - im ** 2)) / w ** 2
    return np.array([m0, m1, k1, k2, c1, c2])


@pytest.mark.parametrize("factor, flagged", [(0.5, False), (0.9, False), (1.1, True), (3.0, True)])
def test_growth_limit_is_the_documented_ratio(factor, flagged):
    """A system goes to the reference iff some |a_ik|^2 / |d_k| exceeds LDL_GROWTH_LIMIT x max|a_ij|."""
    model = _model(CHAIN2, 2)
    assert ldl_plan(model).order[0] == 0
    w = 2 * np.pi * 5.0
    theta = _chain_at_growth(factor * LDL_GROWTH_LIMIT, w)
    f = np.array([w / (2 * np.pi), 0.5])
    assert _n_ref(model, theta[None], f=f) == (1 if flagged else 0)


def test_minimum_degree_order_leaves_a_hub_for_last():
    """A hub mass linked to four others: eliminating it first would fill the 4 x 4 block; min-degree does not."""
    model = _model([("seat", "m0"), ("m0", "m1"), ("m0", "m2"), ("m0", "m3"), ("m0", "m4")], 5)
    plan = ldl_plan(model)
    # leaves first; with m0 and m4 left, both of degree 1, the tie goes to the lowest index
    assert list(plan.order) == [1, 2, 3, 0, 4]
    assert plan.fill == 0 and plan.n_offdiag == 4
    chain = ldl_plan(_model([("seat", "m2"), ("m2", "m1"), ("m1", "m0")], 3))
    assert list(chain.order) == [0, 1, 2] and chain.fill == 0  # leaf first, along the chain


def test_plan_entries_are_the_lower_triangle(paper_model, wan_model):
    for model in (paper_model, wan_model):
        plan = ldl_plan(model)
        n = model.n_dof
        assert np.array_equal(plan.rows[:n], np.arange(n)) and np.array_equal(plan.cols[:n], np.arange(n))
        assert np.all(plan.rows[n:] > plan.cols[n:])
        pos = np.argsort(plan.order)
        pairs = set(zip(plan.rows.tolist(), plan.cols.tolist()))
        for i, j in model.links:
            if i >= 0 and j >= 0:
                assert (max(pos[i], pos[j]), min(pos[i], pos[j])) in pairs
        assert len(pairs) == plan.n_entries
        assert set(plan.seat.tolist()) == {int(pos[max(i, j)]) for i, j in model.links if min(i, j) < 0}


def test_a_floating_part_hanging_off_nothing_is_detected():
    """m2-m3 are linked to each other but not to the seated chain: not connected, all to the reference."""
    model = _model([("seat", "m0"), ("m0", "m1"), ("m2", "m3")], 4)
    assert not ldl_plan(model).connected
    theta = np.tile(np.r_[np.ones(4), 1e4 * np.ones(3), 10.0 * np.ones(3)], (2, 1))
    with np.errstate(all="ignore"):
        b = body_frf(model, theta, [1.0, 2.0], method="ldl")
    assert b.n_reference == 4
    assert ldl_plan(_model([("seat", "m0"), ("m0", "m1"), ("m1", "m2")], 3)).connected


# --- natural_frequencies -----------------------------------------------------------------------

def _one_dof(m, k, c):
    return model_from_dict({"name": "sdof", "masses": [{"name": "m", "value": m}],
                            "links": [{"between": ["seat", "m"], "k": {"name": "k", "value": k},
                                       "c": {"name": "c", "value": c}}]})


@pytest.mark.parametrize("zeta", [0.05, 0.5, 0.9])
def test_natural_frequency_and_damping_ratio_of_one_mass(zeta):
    """m z'' + c z' + k z = 0: eigenvalues -zeta wn +- j wn sqrt(1 - zeta^2); returned: wn / 2 pi and zeta."""
    m, k = 2.0, 8000.0
    wn = np.sqrt(k / m)
    model = _one_dof(m, k, 2 * zeta * np.sqrt(k * m))
    f, z = natural_frequencies(model, model.defaults)
    assert f.shape == z.shape == (1, 1)
    assert f[0, 0] == pytest.approx(wn / (2 * np.pi), rel=1e-10)
    assert z[0, 0] == pytest.approx(zeta, rel=1e-10)


def test_overdamped_and_slow_modes_are_kept():
    m, k = 1.0, 0.04  # wn = 0.2 rad/s
    model = _one_dof(m, k, 2 * 0.3 * np.sqrt(k * m))
    f, z = natural_frequencies(model, model.defaults)
    assert f[0, 0] == pytest.approx(0.2 / (2 * np.pi), rel=1e-10) and z[0, 0] == pytest.approx(0.3, rel=1e-10)
    # overdamped (zeta = 2): two real roots; the slower one, with zeta = 1 for a real root
    model = _one_dof(1.0, 100.0, 2 * 2.0 * 10.0)
    f, z = natural_frequencies(model, model.defaults)
    slow = 10.0 * (2.0 - np.sqrt(3.0))
    assert f[0, 0] == pytest.approx(slow / (2 * np.pi), rel=1e-9) and z[0, 0] == pytest.approx(1.0, rel=1e-12)


def test_natural_frequencies_of_a_population_reconstruct_the_eigenvalues(paper_model):
    pop = paper_model.defaults * np.random.default_rng(2).uniform(0.7, 1.4, (3, 20))
    f, z = natural_frequencies(paper_model, pop)
    # one entry per complex pair and per real (overdamped) root: at least n = 6, NaN-padded rows
    assert f.shape == z.shape and f.shape[0] == 3 and f.shape[1] >= 6
    for p in range(3):
        fp = f[p][np.isfinite(f[p])]
        assert fp.size >= 6 and np.all(np.diff(fp) >= 0)
        M, C, K, _, _ = (a[0] for a in paper_model.matrices(pop[p]))
        lam = np.linalg.eigvals(np.block([[np.zeros((6, 6)), np.eye(6)],
                                          [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))
        wn = 2 * np.pi * f[p]
        rebuilt = -z[p] * wn + 1j * wn * np.sqrt(np.clip(1 - z[p] ** 2, 0, None))
        for r in rebuilt[np.isfinite(rebuilt)]:
            assert np.min(np.abs(lam - r)) < 1e-8 * abs(r)


# --- flop counts -------------------------------------------------------------------------------

def _kernel_flops(plan) -> int:
    """Real flops of one system, counted statement by statement over the kernel's loops (_frf_kernel)."""
    n = len(plan.order)
    fl = 0
    for e in range(plan.n_entries):          # assembly: y = Ki + w Cv (2), |a|^2 (3), max (1); pivots x -= w2 m (2)
        fl += 6 + (2 if e < n else 0)
    for k in range(n):
        fl += 6                              # 1/d: |d|^2 (3), 1/. (1), x s and -y s (2)
        for _ in range(plan.ptr[k], plan.ptr[k + 1]):
            fl += 6 + 9                      # l = a / d (complex product, 6); growth |a|^4 |1/d|^2 (8), max (1)
        fl += 8 * (plan.upd_ptr[k + 1] - plan.upd_ptr[k])   # Schur update: complex multiply-subtract
    fl += 2 * plan.seat.size                 # right-hand side: bki + w bc
    fl += 2 * 8 * plan.idx.size              # forward and back substitution: complex multiply-subtract
    fl += 6 * n                              # diagonal scaling: complex product
    fl += 4 * n + 2                          # seat force: sum m_i Y_i (complex), times -w^2
    fl += 2                                  # growth flag: G <= g2 S
    return fl


def test_flops_per_system_counts_the_kernel(paper_model, wan_model):
    models = [paper_model, wan_model, _model(CHAIN2, 2), _model([("seat", "m0")], 1),
              _model([("seat", "m0"), ("seat", "m1"), ("m0", "m1"), ("m1", "m2"), ("m0", "m2"), ("m2", "m3")], 4)]
    for model in models:
        plan = ldl_plan(model)
        assert type(plan.flops_per_system()) is int
        assert plan.flops_per_system() == _kernel_flops(plan), model.name


def _lu_flops(n: int) -> int:
    """Dense complex LU + two substitutions, operation by operation (8 per multiply-add, 6 per product)."""
    fl = 0
    for j in range(n):
        for _ in range(j + 1, n):
            fl += 6                          # multiplier a_ij * (1 / a_jj)
            fl += 8 * (n - j - 1)            # row update a_ik -= l_ij a_jk
    fl += 8 * n * (n - 1) // 2               # forward substitution
    fl += 8 * n * (n - 1) // 2 + 6 * n       # back substitution and the pivot products
    return fl


def test_dense_lu_flops_counts_the_operations():
    for n in range(1, 12):
        assert dense_lu_flops(n) == _lu_flops(n)
        assert type(dense_lu_flops(n)) is int


# --- body_frf input checks, outputs and fallbacks ----------------------------------------------

@pytest.mark.parametrize("f", [[0.0, 1.0], [-1.0, 2.0], [np.nan, 1.0], [1.0, np.inf]])
def test_frequencies_must_be_positive_and_finite(paper_model, f):
    with pytest.raises(ValueError, match=r"^freq_hz: frequencies must be positive and finite$"):
        body_frf(paper_model, paper_model.defaults, f)


def test_magnitudes_and_reference_count(paper_model):
    r = body_frf(paper_model, paper_model.defaults, [1, 5], method="solve")
    assert r.n_reference == 0
    assert r.freq_hz.dtype == np.float64 and list(r.freq_hz) == [1.0, 5.0]  # Hz as floats, whatever was given
    mags = r.magnitudes()
    assert list(mags) == ["stht", "dpmi", "apm"]
    np.testing.assert_array_equal(mags["stht"], r.stht)
    np.testing.assert_array_equal(mags["dpmi"], r.dpmi)
    np.testing.assert_array_equal(mags["apm"], r.apm)
    assert body_frf(paper_model, np.tile(paper_model.defaults, (2, 1)), [1.0], method="ldl").n_reference == 0


def test_without_numba_auto_uses_the_reference_and_ldl_says_what_to_install(paper_model, monkeypatch):
    big = np.tile(paper_model.defaults, (frf.AUTO_LDL_MIN_SETS, 1))
    monkeypatch.setattr(frf, "_NUMBA", [])
    assert frf._have_numba() is True and frf._NUMBA == [True]  # checked once, then remembered
    assert body_frf(paper_model, big, [1.0]).method == "ldl"
    monkeypatch.setattr(frf, "_NUMBA", [])
    monkeypatch.setitem(sys.modules, "numba", None)             # import numba -> ImportError
    assert frf._have_numba() is False and frf._NUMBA == [False]
    assert body_frf(paper_model, big, [1.0]).method == "solve"
    monkeypatch.setitem(sys.modules, "seatvib._frf_kernel", None)
    with pytest.raises(ImportError, match=r"body_frf\(method='ldl'\) needs numba \(pip install numba\); "
                                          r"method='solve' needs nothing extra"):
        body_frf(paper_model, big, [1.0], method="ldl")


# --- eigen, modes, modes_table, body_frf_jacobian: contracts and closed forms -----------------

def _sdof_roots(m, k, c):
    """Roots of m s^2 + c s + k = 0, negative imaginary part first."""
    return np.sort_complex(np.roots([m, c, k]).astype(complex))[::-1] if c * c >= 4 * m * k else \
        np.array([-c / (2 * m) - 1j * np.sqrt(4 * m * k - c * c) / (2 * m),
                  -c / (2 * m) + 1j * np.sqrt(4 * m * k - c * c) / (2 * m)])


@pytest.mark.parametrize("vectors", [True, False])
def test_eigen_sorts_by_modulus_negative_imag_first_and_keeps_the_matrices(paper_model, vectors):
    """Roots of det(lambda^2 M + lambda C + K) sorted by |lambda|; of a conjugate pair the one with
    negative imaginary part comes first; M, C, K are the model's matrices."""
    model = _one_dof(2.0, 8000.0, 2 * 0.1 * np.sqrt(8000.0 * 2.0))
    e = frf.eigen(model, model.defaults, vectors=vectors)
    np.testing.assert_allclose(e.lam[0], _sdof_roots(2.0, 8000.0, 2 * 0.1 * np.sqrt(16000.0)), rtol=1e-12)
    assert e.lam[0, 0].imag < 0 < e.lam[0, 1].imag
    pop = paper_model.defaults * np.random.default_rng(5).uniform(0.7, 1.4, (3, 20))
    e = frf.eigen(paper_model, pop, vectors=vectors)
    M, C, K, _, _ = paper_model.matrices(pop)
    for got, want in ((e.M, M), (e.C, C), (e.K, K)):
        np.testing.assert_array_equal(got, want)
    assert e.lam.shape == (3, 12)
    for p in range(3):
        A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M[p], K[p]), -np.linalg.solve(M[p], C[p])]])
        ref = np.linalg.eigvals(A)
        np.testing.assert_allclose(np.sort(np.abs(e.lam[p])), np.sort(np.abs(ref)), rtol=1e-10)
        assert np.all(np.diff(np.abs(e.lam[p])) >= -1e-9 * np.abs(e.lam[p, 1:]))
        for r in ref:
            assert np.min(np.abs(e.lam[p] - r)) < 1e-8 * abs(r)
    if vectors:
        np.testing.assert_allclose(np.linalg.norm(e.shape, axis=-1), 1.0, rtol=1e-12)
        # each shape solves (lambda^2 M + lambda C + K) phi = 0
        for p in range(3):
            for r in range(12):
                lam, ph = e.lam[p, r], e.shape[p, r]
                res = (lam**2 * M[p] + lam * C[p] + K[p]) @ ph
                assert np.linalg.norm(res) < 1e-8 * np.linalg.norm(lam**2 * M[p] @ ph)
    else:
        assert e.shape is None


def test_eigen_mixed_real_and_complex_roots_are_sorted_by_modulus():
    """Two uncoupled masses on the seat: one overdamped (two real roots), one lightly damped."""
    model = _model([("seat", "m0"), ("seat", "m1")], 2)
    theta = np.array([1.0, 1.0, 100.0, 1e4, 40.0, 20.0])   # m0: wn 10, zeta 2; m1: wn 100, zeta 0.1
    want = np.concatenate([_sdof_roots(1.0, 100.0, 40.0), _sdof_roots(1.0, 1e4, 20.0)])
    want = want[np.argsort(np.abs(want), kind="stable")]
    for vectors in (True, False):
        lam = frf.eigen(model, theta, vectors=vectors).lam[0]
        np.testing.assert_allclose(np.abs(lam), np.abs(want), rtol=1e-10)
        assert np.all(np.diff(np.abs(lam)) >= 0)


def _proportional_chain(m=(3.0, 1.0), k=(4e4, 1e4), beta=1e-3):
    """Two-mass chain with C = beta K: its modes are the undamped ones, K phi = w^2 M phi."""
    model = _model(CHAIN2, 2)
    theta = np.array([*m, *k, *(beta * np.asarray(k))])
    import scipy.linalg
    w2, vec = scipy.linalg.eigh(np.array([[k[0] + k[1], -k[1]], [-k[1], k[1]]]), np.diag(m))
    return model, theta, np.sqrt(w2), vec, beta


def test_modes_closed_form_of_a_proportionally_damped_chain():
    model, theta, wn, vec, beta = _proportional_chain()
    df = frf.modes(model, theta)
    assert list(df.columns) == ["mode", "kind", "natural_frequency_hz", "damped_frequency_hz", "damping_ratio",
                                "dominant_segment", "dominant_energy_share", "ke_share_m0", "ke_share_m1"]
    assert list(df.index) == [0, 1] and list(df["mode"]) == [1, 2]
    zeta = beta * wn / 2                        # C = beta K: 2 zeta wn = beta wn^2
    np.testing.assert_allclose(df["natural_frequency_hz"], wn / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(df["damping_ratio"], zeta, rtol=1e-8)
    np.testing.assert_allclose(df["damped_frequency_hz"], wn * np.sqrt(1 - zeta**2) / (2 * np.pi), rtol=1e-10)
    assert list(df["kind"]) == ["oscillatory"] * 2
    m = np.array([3.0, 1.0])
    share = m[:, None] * vec**2 / np.sum(m[:, None] * vec**2, axis=0)   # kinetic energy share m_i phi_i^2
    np.testing.assert_allclose(df[["ke_share_m0", "ke_share_m1"]].to_numpy(), share.T, rtol=1e-6)
    j = np.argmax(share, axis=0)
    assert list(df["dominant_segment"]) == [model.mass_labels[i] for i in j]
    np.testing.assert_allclose(df["dominant_energy_share"], share.max(axis=0), rtol=1e-6)


def test_modes_of_an_overdamped_mass_are_two_real_roots():
    """zeta = 2: roots -wn (2 -+ sqrt 3), both non-oscillatory, damped frequency 0, damping ratio 1."""
    df = frf.modes(_one_dof(1.0, 100.0, 40.0), [1.0, 100.0, 40.0])
    assert list(df["kind"]) == ["overdamped"] * 2
    np.testing.assert_allclose(df["natural_frequency_hz"], 10.0 * np.array([2 - np.sqrt(3.0), 2 + np.sqrt(3.0)])
                               / (2 * np.pi), rtol=1e-9)
    assert list(df["damped_frequency_hz"]) == [0.0, 0.0]
    np.testing.assert_allclose(df["damping_ratio"], 1.0, rtol=1e-12)
    assert list(df["dominant_energy_share"]) == [1.0, 1.0]


@pytest.mark.parametrize("wn", [1e-6, 1e-3, 1.0, 1e3, 1e6])
def test_modes_do_not_depend_on_the_time_scale(wn):
    """The root tests are relative to |lambda|: scaling k by s^2 and c by s scales every root by s and
    changes nothing else, so a one-mass body with zeta = 0.3 has one oscillatory mode at any wn (rad/s)."""
    zeta = 0.3
    model = _one_dof(1.0, wn**2, 2 * zeta * wn)
    f, z = natural_frequencies(model, model.defaults)
    assert f.shape == z.shape == (1, 1)
    assert f[0, 0] == pytest.approx(wn / (2 * np.pi), rel=1e-9) and z[0, 0] == pytest.approx(zeta, rel=1e-9)
    df = frf.modes(model, model.defaults)
    assert list(df["kind"]) == ["oscillatory"] and list(df["mode"]) == [1]
    assert df["natural_frequency_hz"][0] == pytest.approx(wn / (2 * np.pi), rel=1e-9)
    assert df["damped_frequency_hz"][0] == pytest.approx(wn * np.sqrt(1 - zeta**2) / (2 * np.pi), rel=1e-9)


def test_modes_wants_one_parameter_vector(paper_model):
    with pytest.raises(ValueError, match=r"^modes: theta must be one parameter vector \(P,\)$"):
        frf.modes(paper_model, np.tile(paper_model.defaults, (2, 1)))


def test_modes_table_stacks_bodies_with_a_leading_body_column():
    model, theta, _, _, _ = _proportional_chain()
    sdof = _one_dof(2.0, 8000.0, 40.0)
    df = frf.modes_table({"chain": (model, theta), "one": (sdof, sdof.defaults)})
    assert list(df.columns[:2]) == ["body", "mode"]
    assert list(df["body"]) == ["chain", "chain", "one"] and list(df["mode"]) == [1, 2, 1]
    assert list(df.index) == [0, 1, 2]


def test_natural_frequencies_width_is_the_largest_row_count(paper_model):
    """R = the most roots kept in any one row, not their total over the population."""
    model = _one_dof(2.0, 8000.0, 40.0)
    f, z = natural_frequencies(model, np.tile(model.defaults, (3, 1)))
    assert f.shape == z.shape == (3, 1)


@pytest.mark.parametrize("f", [[0.0, 1.0], [-1.0, 2.0], [np.nan, 1.0], [1.0, np.inf]])
def test_jacobian_frequencies_must_be_positive_and_finite(paper_model, f):
    with pytest.raises(ValueError, match=r"^freq_hz: frequencies must be positive and finite$"):
        frf.body_frf_jacobian(paper_model, paper_model.defaults, f)


def test_jacobian_defaults_and_echoes(paper_model):
    """Default outputs: the STHT mass; freq_hz echoed as floats; T and F those of body_frf."""
    jac = frf.body_frf_jacobian(paper_model, paper_model.defaults, [2, 5])
    assert jac.outputs == (paper_model.stht_output,)
    assert jac.freq_hz.dtype == np.float64 and list(jac.freq_hz) == [2.0, 5.0]
    ref = body_frf(paper_model, paper_model.defaults, [2.0, 5.0], method="solve")
    np.testing.assert_allclose(jac.transmissibility, ref.transmissibility, rtol=1e-10)
    np.testing.assert_allclose(jac.force_per_disp, ref.force_per_disp, rtol=1e-10)
    assert jac.d_transmissibility.shape == (1, 2, 1, paper_model.defaults.size)
    jac2 = frf.body_frf_jacobian(paper_model, paper_model.defaults, [2.0, 5.0], outputs=[0, 3])
    assert jac2.outputs == (0, 3) and jac2.d_transmissibility.shape == (1, 2, 2, paper_model.defaults.size)
