"""The compiled merit kernel of the converged fit against the numpy path it replaces."""

import numpy as np
import pytest

from seatvib.fit import Bounds, ParamMap, _Residuals

BOUNDS = {"mass_kg": [0.5, 40], "stiffness_n_per_m": [1e2, 1e6], "damping_n_s_per_m": [10, 1e4], "log_scale": True}


@pytest.fixture(scope="module")
def population(paper_model):
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    s = np.random.default_rng(4).uniform(size=(40, pm.U))
    s[0] = 0.0   # every coordinate on a bound
    s[1] = 1.0
    return pm.of_s(s)


@pytest.mark.parametrize("scale", ["abs", "log"])
@pytest.mark.parametrize("keys", [None, ["stht"], ["dpmi"], ["apm"], ["stht", "apm"]])
def test_kernel_equals_numpy_terms(paper_model, boileau, population, scale, keys):
    theta, Jt = population
    res = _Residuals(paper_model, boileau, scale)
    ref = res.terms(theta, Jt, keys=keys, method="numpy")
    got = res.terms(theta, Jt, keys=keys, method="kernel")
    assert sorted(ref) == sorted(got) and len(got) == (3 if keys is None else len(keys))
    for i in ref:
        for a, b in zip(ref[i][:3], got[i][:3]):
            scale_ = np.max(np.abs(a), axis=tuple(range(1, a.ndim)), keepdims=True) if a.ndim > 1 else np.abs(a)
            assert np.all(np.abs(a - b) <= 1e-9 * scale_), np.max(np.abs(a - b) / scale_)
        assert ref[i][3] == got[i][3] == boileau.freq_hz.size


def test_kernel_gradient_is_the_derivative_of_J(paper_model, boileau, population):
    """Independent of both implementations: central differences of J through ParamMap.of_s."""
    from seatvib.fit import objectives

    theta, Jt = population
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    s = np.random.default_rng(9).uniform(0.2, 0.8, size=(1, pm.U))
    th, Js = pm.of_s(s)
    got = _Residuals(paper_model, boileau, "abs").terms(th, Js, method="kernel")
    h = 1e-6
    for a in (0, 4, 7, 18):
        e = np.zeros_like(s)
        e[0, a] = h
        Jp = objectives(paper_model, pm.of_s(s + e)[0], boileau)[0]
        Jm = objectives(paper_model, pm.of_s(s - e)[0], boileau)[0]
        for i in range(3):
            assert got[i][1][0, a] == pytest.approx((Jp[i] - Jm[i]) / (2 * h), rel=1e-5, abs=1e-9 * abs(Jp[i]))


def _roots_sorted(c, dc, L):
    """The root block of constraint values (after the L static ones) in the order of c: the two
    eigenvalue routines (compiled QR, LAPACK) list the same roots in different orders."""
    order = np.argsort(c[:, L:], axis=1, kind="stable")
    c = np.concatenate([c[:, :L], np.take_along_axis(c[:, L:], order, axis=1)], axis=1)
    dc = np.concatenate([dc[:, :L], np.take_along_axis(dc[:, L:], order[..., None], axis=1)], axis=1)
    return c, dc


PHYSICAL = {"max_static_deflection_m": 0.05, "band_max_hz": 20.0, "min_damping_ratio_above_band": 0.2,
            "min_damping_ratio_in_band": 0.2}


@pytest.mark.parametrize("all_jac", [False, True])
def test_violation_kernels_equal_numpy_violations(paper_model, population, all_jac):
    """The compiled static deflections with their derivatives, and the compiled derivatives of the
    damping rules (active roots, or every ruled root), against the numpy path, on a population
    with links far past and well inside the limit (both signs of the extension)."""
    from seatvib.fit import PhysicalConstraints

    theta, _ = population
    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    for margin in (0.0, 1e-3):
        L = paper_model.n_links
        c_n, d_n = _roots_sorted(*pc.violations(paper_model, theta, jac=True, margin=margin, method="numpy",
                                                all_jac=all_jac), L)
        c_k, d_k = _roots_sorted(*pc.violations(paper_model, theta, jac=True, margin=margin, method="kernel",
                                                all_jac=all_jac), L)
        assert np.any(c_n[:, :L] > 0) and np.any(c_n[:, :L] < -0.5)
        assert np.sum(np.abs(d_n[:, L:]).max(axis=2) > 0) > 20      # many roots with derivatives
        np.testing.assert_allclose(c_k, c_n, rtol=1e-10, atol=1e-12)
        sc = np.max(np.abs(d_n), axis=(1, 2), keepdims=True)
        assert np.all(np.abs(d_k - d_n) <= 1e-9 * sc)
        c_plain = pc.violations(paper_model, theta, margin=margin)
        np.testing.assert_allclose(c_k, _roots_sorted(c_plain, c_plain[..., None], L)[0], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("kind", ["J2", "eq15", "loglik"])
def test_constrained_merit_kernel_equals_numpy(paper_model, boileau, kind):
    """The whole merit under the physical rules (value, gradient, GN Hessian), and the pieces of
    the constrained LM's local model: compiled against numpy, on starts where many penalties are
    active."""
    from seatvib.fit import PhysicalConstraints, _Merit

    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u = pm.random(np.random.default_rng(6), 30)
    scale = "log" if kind == "loglik" else "abs"
    kw = {"J_star": np.array([1e-4, 2e4, 60.0])} if kind == "eq15" else {}
    got = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, constraints=pc, method="kernel", **kw)(u)
    ref = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, constraints=pc, method="numpy", **kw)(u)
    th, _ = pm(u)
    assert np.mean(np.any(pc.violations(paper_model, th) > 0, axis=1)) > 0.5
    got_lm = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, constraints=pc, method="kernel", **kw).local_model(u)
    ref_lm = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, constraints=pc, method="numpy", **kw).local_model(u)
    L = paper_model.n_links
    got_lm = got_lm[:3] + _roots_sorted(*got_lm[3:], L)
    ref_lm = ref_lm[:3] + _roots_sorted(*ref_lm[3:], L)
    assert got_lm[3].shape == (30, L + 2 * paper_model.n_dof) and got_lm[4].shape == (30, got_lm[3].shape[1], pm.U)
    for a, b in zip(ref + ref_lm, got + got_lm):
        sc = np.max(np.abs(a), axis=tuple(range(1, a.ndim)), keepdims=True) if a.ndim > 1 else np.abs(a)
        assert np.all(np.abs(a - b) <= 1e-9 * sc), np.max(np.abs(a - b) / sc)


def _piecewise_problems(S=60, U=7, Q=5, seed=3):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(S, U, U))
    A = B @ B.transpose(0, 2, 1) + 0.1 * np.eye(U)
    g = rng.normal(size=(S, U))
    r = rng.normal(0.0, 1.0, size=(S, Q))
    R = rng.normal(0.0, 1.5, size=(S, Q, U))
    return A, g, r, R


def test_lm_step_kernel_equals_numpy_and_minimises_the_piecewise_model():
    """The constrained LM step (compiled and numpy) is the minimiser of the convex piecewise
    quadratic g du + du A du / 2 + sum max(0, r + R du)^2: the same step from both paths (the
    compiled one through the LM proposal with lambda = 0 and no trust radius, so A itself), its
    gradient zero, and no better point found by a general minimiser."""
    from scipy.optimize import minimize

    from seatvib._fit_kernel import lm_propose
    from seatvib.fit import LM_ACTIVE_SET_ITER, _lm_steps

    A, g, r, R = _piecewise_problems()
    ref = _lm_steps(g, A, r, R)
    got, pred = np.empty_like(g), np.empty(len(g))
    ok = lm_propose(A, g, r, R, np.arange(len(g)), np.zeros(len(g)), 1e-2, np.inf, LM_ACTIVE_SET_ITER, got, pred)
    assert ok.all()
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)

    def model(x, s):
        return g[s] @ x + 0.5 * x @ A[s] @ x + np.sum(np.maximum(r[s] + R[s] @ x, 0.0) ** 2)

    def grad(x, s):
        return g[s] + A[s] @ x + 2 * R[s].T @ np.maximum(r[s] + R[s] @ x, 0.0)

    n_changed = 0
    for s in range(len(g)):
        assert np.max(np.abs(grad(got[s], s))) < 1e-8 * (1 + np.max(np.abs(g[s])))
        best = minimize(model, np.zeros(g.shape[1]), args=(s,), jac=grad, method="BFGS", options={"gtol": 1e-12})
        assert model(got[s], s) <= best.fun + 1e-9 * (1 + abs(best.fun))
        plain = np.linalg.solve(A[s], -g[s])
        n_changed += not np.allclose(plain, got[s])
    assert n_changed > len(g) // 2     # the hinges matter in most of these problems


def test_compiled_mass_map_is_bit_identical_to_numpy(paper_model):
    """ParamMap.of_s: the compiled masses and their Jacobian rows equal the numpy path to the bit
    (the paper-bounds fits do not change with the kernel), also with tight mass ranges and s on the
    bounds."""
    from seatvib.fit import PhysicalConstraints

    b = Bounds.from_config(paper_model, BOUNDS)
    pc = PhysicalConstraints(mass_ranges_kg={"m1": (6.0, 27.0), "m6": (3.7, 5.5)})
    for bounds in (b, pc.apply_to_bounds(paper_model, b)):
        pk, pn = ParamMap(paper_model, bounds, 60.98), ParamMap(paper_model, bounds, 60.98)
        pn.method = "numpy"
        s = np.random.default_rng(7).uniform(size=(500, pk.U))
        s[:5], s[5:10] = 0.0, 1.0
        for a, c in zip(pk.of_s(s), pn.of_s(s)):
            np.testing.assert_array_equal(a, c)


@pytest.mark.parametrize("hinges", [True, False])
def test_lm_proposal_kernel_equals_numpy(hinges):
    """The compiled LM proposal (damping floor, trust radius by raising lambda, active-set step,
    piecewise predicted reduction) against its numpy twin, for a subset of live rows; lambda of
    the other rows untouched; steps big enough that the trust radius binds for some rows. Without
    hinges (no rows of r: the unconstrained merits) against the plain numpy step."""
    from seatvib.fit import LM_ACTIVE_SET_ITER, LM_DAMPING, _lm_propose
    from seatvib._fit_kernel import lm_propose

    A, g, r, R = _piecewise_problems(S=40)
    if not hinges:
        r, R = np.zeros((40, 0)), np.zeros((40, 0, g.shape[1]))
    H = A - 0.1 * np.eye(A.shape[1])              # PSD Gauss-Newton-like Hessians
    H[3] = np.diag(np.r_[np.ones(3), np.zeros(4)])  # rank-deficient: the damping floor matters
    g = 3.0 * g
    idx = np.arange(0, 40, 3)
    lam0 = np.geomspace(1e-6, 10.0, 40)
    lam_n, lam_k = lam0.copy(), lam0.copy()
    step_n, pred_n = _lm_propose(H, g, *((r, R) if hinges else (None, None)), idx, lam_n, 0.5)
    step_k, pred_k = np.empty((idx.size, g.shape[1])), np.empty(idx.size)
    ok = lm_propose(H, g, r, R, idx, lam_k, LM_DAMPING["floor"], 0.5, LM_ACTIVE_SET_ITER, step_k, pred_k)
    assert ok.all()
    np.testing.assert_allclose(step_k, step_n, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(pred_k, pred_n, rtol=1e-8, atol=1e-12)
    np.testing.assert_array_equal(lam_k, lam_n)
    assert np.any(lam_n[idx] > lam0[idx])                         # the trust radius raised some lambdas
    assert np.all(np.max(np.abs(step_n), axis=1) <= 0.5 + 1e-12)
    rest = np.setdiff1d(np.arange(40), idx)
    np.testing.assert_array_equal(lam_k[rest], lam0[rest])
    assert np.all(pred_n > 0)                                     # a descent step of a convex model


def test_lm_batched_falls_back_where_the_step_system_is_not_positive_definite(paper_model, boileau, monkeypatch):
    """A Hessian model with a negative direction (no Cholesky): the compiled proposal flags the row
    and lm_batched solves that row by numpy instead; the run goes on and stays finite."""
    import seatvib.fit as fit_mod
    from seatvib.fit import PhysicalConstraints, _Merit, lm_batched

    real, fallbacks = fit_mod._lm_propose, []

    def spy(H, g, r, R, idx, lam, max_step):
        fallbacks.append(len(idx))
        return real(H, g, r, R, idx, lam, max_step)

    monkeypatch.setattr(fit_mod, "_lm_propose", spy)

    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    mer = _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J2", constraints=pc)
    calls = []

    class Indefinite:
        constraints = pc
        method = "auto"

        def local_model(self, u):
            f, g, H, r, R = mer.local_model(u)
            H = H.copy()
            H[0] -= 1e6 * np.eye(H.shape[1])      # row 0: indefinite however lambda is chosen (small lambda)
            calls.append(len(u))
            return f, g, H, r, R

    u0 = pm.random(np.random.default_rng(2), 3)
    tr = lm_batched(Indefinite(), u0, max_iter=3)
    assert len(calls) > 1 and np.all(np.isfinite(tr.merit))
    assert fallbacks and all(k == 1 for k in fallbacks)   # row 0 alone, by the numpy proposal


@pytest.mark.parametrize("cfg", [{"max_static_deflection_m": None},
                                 {"min_damping_ratio_above_band": None, "min_damping_ratio_in_band": 0.3},
                                 {"min_damping_ratio_above_band": 0.25, "min_damping_ratio_in_band": None},
                                 {"min_damping_ratio_above_band": None, "min_damping_ratio_in_band": None}])
def test_compiled_constraint_model_equals_numpy_for_every_set_of_rules(paper_model, boileau, cfg):
    """The fused constraint pass of the LM's local model with rules switched off one by one."""
    from seatvib.fit import PhysicalConstraints, _Merit

    pc = PhysicalConstraints.from_config({**PHYSICAL, **cfg}, 60.98)
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u = pm.random(np.random.default_rng(8), 25)
    L = paper_model.n_links if pc.max_static_deflection_m is not None else 0
    out = []
    for method in ("kernel", "numpy"):
        f, g, H, r, R = _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J3", constraints=pc,
                               method=method).local_model(u)
        out.append((f, g, H) + _roots_sorted(r, R, L))
    n_q = L + (0 if pc.min_damping_ratio_above_band is None and pc.min_damping_ratio_in_band is None
               else 2 * paper_model.n_dof)
    assert out[0][3].shape == (25, n_q)
    for a, b in zip(*out):
        sc = np.max(np.abs(a), axis=tuple(range(1, a.ndim)), keepdims=True) if a.ndim > 1 else np.abs(a)
        sc = np.where(sc > 0, sc, 1.0)
        assert np.all(np.abs(a - b) <= 1e-9 * sc), np.max(np.abs(a - b) / sc)


def test_bodies_without_converged_roots_take_the_numpy_constraints(paper_model, boileau, monkeypatch):
    from seatvib import _fit_kernel
    from seatvib.fit import PhysicalConstraints, _Merit

    real = _fit_kernel.constraint_model

    def flaky(*args):
        real(*args)
        r, R, gpen, fpen, ok = args[-5:]
        ok[1::2] = False
        r[1::2] = R[1::2] = gpen[1::2] = fpen[1::2] = np.nan

    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u = pm.random(np.random.default_rng(9), 10)
    ref = _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J2", constraints=pc, method="numpy").local_model(u)
    monkeypatch.setattr(_fit_kernel, "constraint_model", flaky)
    got = _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J2", constraints=pc, method="kernel").local_model(u)
    for a, b in zip(ref, got):
        assert np.all(np.isfinite(b))
        # numpy's constraints (the same root order as the reference; the data part is compiled)
        sc = np.max(np.abs(a[1::2]), axis=tuple(range(1, a.ndim)), keepdims=True) if a.ndim > 1 else np.abs(a[1::2])
        assert np.all(np.abs(a[1::2] - b[1::2]) <= 1e-9 * np.where(sc > 0, sc, 1.0))


@pytest.mark.parametrize("scale", ["abs", "log"])
@pytest.mark.parametrize("keys", [None, ["stht"], ["dpmi", "apm"]])
def test_value_kernel_equals_numpy_and_the_terms(paper_model, boileau, population, scale, keys):
    """J alone (the ensemble's likelihood): compiled against numpy, and equal to the J of the
    kernel with derivatives."""
    theta, Jt = population
    res = _Residuals(paper_model, boileau, scale)
    got = res.values(theta, keys=keys, method="kernel")
    ref = res.values(theta, keys=keys, method="numpy")
    full = res.terms(theta, Jt, keys=keys, method="kernel")
    assert sorted(got) == sorted(ref) == sorted(full) and len(got) == (3 if keys is None else len(keys))
    for i in got:
        np.testing.assert_allclose(got[i], ref[i], rtol=1e-10)
        np.testing.assert_allclose(got[i], full[i][0], rtol=1e-12)


@pytest.mark.parametrize("cfg", [{}, {"max_static_deflection_m": None}, {"min_damping_ratio_in_band": None},
                                 {"min_damping_ratio_above_band": None, "min_damping_ratio_in_band": None}])
def test_physical_check_kernel_equals_numpy(paper_model, population, cfg):
    """is_physical compiled against numpy, on bodies that fail every rule and bodies that pass."""
    from seatvib.fit import PhysicalConstraints, is_physical

    pc = PhysicalConstraints.from_config({**PHYSICAL, "max_static_deflection_m": 0.2, **cfg}, 60.98)
    theta, _ = population
    stiff = theta.copy()
    stiff[:, 6:13] = np.maximum(stiff[:, 6:13], 3e4)     # links stiff enough for the deflection limit
    damped = stiff.copy()
    damped[:, 13:] = np.maximum(damped[:, 13:], 2e3)     # and well damped
    th = np.vstack([theta, stiff, damped])
    got = is_physical(paper_model, th, pc, method="kernel")
    ref = is_physical(paper_model, th, pc, method="numpy")
    np.testing.assert_array_equal(got, ref)
    assert 0 < got.sum() < len(th) or (pc.max_static_deflection_m is None and pc.min_damping_ratio_in_band is None
                                       and pc.min_damping_ratio_above_band is None)


def test_physical_check_of_unconverged_roots_goes_to_numpy(paper_model, population, monkeypatch):
    from seatvib import _fit_kernel
    from seatvib.fit import PhysicalConstraints, is_physical

    real = _fit_kernel.physical_ok

    def flaky(*args):
        real(*args)
        ok, conv = args[-2:]
        conv[::2] = False
        ok[::2] = ~ok[::2]        # undefined where not converged: make it wrong

    pc = PhysicalConstraints.from_config({**PHYSICAL, "max_static_deflection_m": None}, 60.98)
    theta, _ = population
    th = np.vstack([theta, theta * np.r_[np.ones(6), np.ones(7), 30 * np.ones(7)]])
    ref = is_physical(paper_model, th, pc, method="numpy")
    assert 0 < ref.sum() < len(th)
    monkeypatch.setattr(_fit_kernel, "physical_ok", flaky)
    np.testing.assert_array_equal(is_physical(paper_model, th, pc, method="kernel"), ref)


@pytest.mark.parametrize("kind", ["J1", "J3", "eq15", "loglik"])
def test_unconstrained_merit_kernel_equals_numpy(paper_model, boileau, kind):
    """The compiled merit assembly in u (responses combined, chain rule with the curvature of
    s(u)) without constraints, against numpy."""
    from seatvib.fit import _Merit

    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u = pm.random(np.random.default_rng(12), 20)
    u[0] = np.pi / 2          # on the upper bounds: ds = 0, the curvature term alone
    scale = "log" if kind == "loglik" else "abs"
    kw = {"J_star": np.array([1e-4, 2e4, 60.0])} if kind == "eq15" else {}
    got = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, method="kernel", **kw)(u)
    ref = _Merit(pm, _Residuals(paper_model, boileau, scale), kind, method="numpy", **kw)(u)
    for a, b in zip(ref, got):
        sc = np.max(np.abs(a), axis=tuple(range(1, a.ndim)), keepdims=True) if a.ndim > 1 else np.abs(a)
        assert np.all(np.abs(a - b) <= 1e-9 * np.where(sc > 0, sc, 1.0)), np.max(np.abs(a - b) / sc)
    assert np.max(np.abs(got[1][0])) < 1e-12 < np.max(np.abs(got[1][1])) and np.any(np.diagonal(got[2][0]) > 1e-6)


def test_merit_kernel_rejects_an_unknown_kind_and_a_missing_response(paper_model, boileau):
    from seatvib.fit import MeasuredData, _Merit

    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u = pm.random(np.random.default_rng(1), 2)
    with pytest.raises(ValueError, match="unknown merit kind"):
        _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J4", method="kernel")(u)
    only = MeasuredData(boileau.freq_hz, {"apm": boileau.values["apm"]})
    with pytest.raises(KeyError, match="stht"):
        _Merit(pm, _Residuals(paper_model, only, "abs"), "J1", method="kernel")(u)


def test_a_local_run_owes_nothing_to_the_other_rows_of_its_batch(paper_model, boileau, monkeypatch):
    """With the compiled merit, LM runs of 12 starts in one batch and in two batches (5 + 7) end
    bit-identical, also where bodies take the numpy constraints (roots not converged: here every
    body with m1 > 15 kg, in every evaluation), so one process may run a search's chunks as one
    batch (``_LocalRuns``) and the result is that of the workers sharing them."""
    from seatvib import _fit_kernel
    from seatvib.fit import PhysicalConstraints, _LocalRuns, _Merit, lm_batched

    real = _fit_kernel.constraint_model

    def flaky(*args):
        real(*args)
        theta, (r, R, gpen, fpen, ok) = args[0], args[-5:]
        bad = theta[:, 0] > 15.0
        ok[bad] = False
        r[bad] = R[bad] = gpen[bad] = fpen[bad] = np.nan

    monkeypatch.setattr(_fit_kernel, "constraint_model", flaky)
    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS), 60.98)
    u0 = pm.random(np.random.default_rng(11), 12)
    assert 0 < np.sum(pm(u0)[0][:, 0] > 15.0) < 12
    for kind, cons in (("J2", pc), ("J1", None)):
        mer = _Merit(pm, _Residuals(paper_model, boileau, "abs"), kind, constraints=cons)
        # the batched loop (where the patched kernel bites) in one batch and in two
        one = lm_batched(mer, u0, max_iter=40, compiled_loop=False)
        a = lm_batched(mer, u0[:5], max_iter=40, compiled_loop=False)
        b = lm_batched(mer, u0[5:], max_iter=40, compiled_loop=False)
        np.testing.assert_array_equal(one.u, np.vstack([a.u, b.u]))
        np.testing.assert_array_equal(one.merit, np.concatenate([a.merit, b.merit]))
        np.testing.assert_array_equal(one.n_iter, np.concatenate([a.n_iter, b.n_iter]))
        # no pool: one batch by the compiled loop (which never sees the patch), the same runs as
        # the batched loop of the real kernel
        monkeypatch.setattr(_fit_kernel, "constraint_model", real)
        runs = _LocalRuns(chunks=3)(mer, u0, 40)
        np.testing.assert_array_equal(runs.u, lm_batched(mer, u0, max_iter=40, compiled_loop=False).u)
        monkeypatch.setattr(_fit_kernel, "constraint_model", flaky)


MERITS = [("J1", True), ("J2", True), ("J3", False), ("eq15", True), ("eq15", False), ("loglik", True)]


def _merit_for(paper_model, boileau, kind, constrained, method="auto"):
    from seatvib.fit import PhysicalConstraints, _Merit

    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    bounds = Bounds.from_config(paper_model, BOUNDS)
    if constrained:
        bounds = pc.apply_to_bounds(paper_model, bounds)
    pm = ParamMap(paper_model, bounds, 60.98)
    res = _Residuals(paper_model, boileau, "log" if kind == "loglik" else "abs")
    return pm, _Merit(pm, res, kind, J_star=np.array([4.5e-4, 1.0e4, 3.0]), constraints=pc if constrained else None,
                      method=method)


def _same_trace(a, b):
    for k in ("u", "merit", "n_iter", "converged"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)


@pytest.mark.parametrize("kind, constrained", MERITS)
def test_compiled_lm_loop_is_the_batched_loop_to_the_last_bit(paper_model, boileau, kind, constrained):
    """The compiled driver (each row's whole LM loop in one compiled call) against the batched
    loop with the same compiled merit: the same end points, merits, iteration counts and flags,
    bit for bit, for every kind of merit with and without the physical rules."""
    from seatvib.fit import lm_batched

    pm, mer = _merit_for(paper_model, boileau, kind, constrained)
    u0 = pm.random(np.random.default_rng(21), 16)
    a = lm_batched(mer, u0, max_iter=60)
    b = lm_batched(mer, u0, max_iter=60, compiled_loop=False)
    _same_trace(a, b)
    assert np.all(np.isfinite(a.merit)) and a.n_iter.min() > 0
    assert np.any(a.converged) or np.any(a.n_iter == 60)


@pytest.mark.parametrize("kind, constrained", [("J2", True), ("eq15", False)])
@pytest.mark.parametrize("hand_at", [0, 7])
def test_rows_handed_back_by_the_compiled_loop_go_on_where_they_stand(paper_model, boileau, kind, constrained,
                                                                         hand_at):
    """A row the compiled driver hands back (as it does where a numpy fallback is needed) goes on
    in the batched loop from its state (point, merit, model, damping, iterations so far) and ends
    exactly as if it had not been handed over."""
    from seatvib import _fit_kernel
    from seatvib.fit import _lm_compiled, lm_batched

    pm, mer = _merit_for(paper_model, boileau, kind, constrained)
    u0 = pm.random(np.random.default_rng(22), 9)
    ref = lm_batched(mer, u0, max_iter=30, compiled_loop=False)
    got = _lm_compiled(mer, _fit_kernel, u0.copy(), 30, 1e-10, 1e-10, 0.5, constrained, hand_at=hand_at)
    _same_trace(got, ref)


def test_rows_handed_back_before_their_first_step_run_in_the_batched_loop(paper_model, boileau, monkeypatch):
    """Rows whose roots do not converge at the start (hand = 1) run wholly in the batched loop."""
    from seatvib import _fit_kernel
    from seatvib.fit import lm_batched

    real, handed = _fit_kernel.lm_rows, []

    def first_rows_fail(u, *args):
        u_in = u.copy()
        real(u, *args)
        hand = args[-2]
        hand[:3] = 1
        u[:3] = u_in[:3]       # as the driver leaves a row it could not start
        handed.append(3)

    pm, mer = _merit_for(paper_model, boileau, "J1", True)
    u0 = pm.random(np.random.default_rng(23), 8)
    ref = lm_batched(mer, u0, max_iter=25, compiled_loop=False)
    monkeypatch.setattr(_fit_kernel, "lm_rows", first_rows_fail)
    _same_trace(lm_batched(mer, u0, max_iter=25), ref)
    assert handed


def test_the_compiled_parameter_map_is_bit_identical_to_numpy(paper_model):
    from seatvib import _fit_kernel as K

    for bounds in (Bounds.from_config(paper_model, BOUNDS),
                   Bounds.from_config(paper_model, {**BOUNDS, "log_scale": False})):
        pm = ParamMap(paper_model, bounds, 60.98)
        with np.errstate(over="ignore"):    # numpy's map takes exp of every coordinate, log-scaled or not
            u = pm.random(np.random.default_rng(24), 30)
            u[0] = np.pi / 2      # every coordinate on a bound
            u[1] = -np.pi / 2
            theta, Jt, ds, d2s = pm.full(u)
        n, L2 = paper_model.n_dof, 2 * paper_model.n_links
        idx = np.arange(L2)
        for s in range(len(u)):
            sv, th, jac = np.empty((1, pm.U)), np.empty((1, pm.P)), np.zeros((1, pm.P, pm.U))
            Jm, dkc, d1, d2 = np.empty((1, n, n - 1)), np.empty((1, L2)), np.empty((1, pm.U)), np.empty((1, pm.U))
            K.param_row(u, s, pm.total, pm.m_lo, pm.m_hi, pm.rest_lo, pm.rest_hi, pm.x_lo, pm.x_hi,
                        np.ascontiguousarray(pm.lg, dtype=bool), sv, th, jac, Jm, dkc, d1, d2)
            np.testing.assert_array_equal(th[0], theta[s])
            np.testing.assert_array_equal(Jm[0], Jt[s, :n, :n - 1])
            np.testing.assert_array_equal(dkc[0], Jt[s, n + idx, n - 1 + idx])
            np.testing.assert_array_equal(d1[0], ds[s])
            np.testing.assert_array_equal(d2[0], d2s[s])
