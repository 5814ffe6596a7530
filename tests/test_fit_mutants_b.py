"""fit: tests against the live survivors of the seed-5 mutation sample of ``seatvib.fit`` (second
half), each a behaviour the code documents or a law it must obey, on bodies small enough to run in
well under a second.

Laws used: the mirror symmetry of the mass parametrisation; posterior = prior gives no
contraction; the result does not depend on the dtype of the input; ``is_physical`` agrees with
``check_physical``; the edges of closed intervals; the stop rule "lambda exceeds 1e16" at
1e16 itself. The helpers (the one-mass and two-mass bodies, synthetic data) come from
test_fit_mutants.py.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from seatvib.fit import (Bounds, Ensemble, EnsembleSettings, ParamMap, PhysicalConstraints, check_physical,
                         identifiability, is_physical, lm_batched)
from test_fit_mutants import BOUNDS_CFG, _chain, _data, _FakeMerit, _quad, _sdof, _three


# ----------------------------------------------------------------- identifiability
def test_condition_number_of_a_jacobian_the_data_do_not_see_is_infinite(monkeypatch):
    """Residuals that do not depend on the parameters: J = 0, every direction is unseen. The
    condition number sv_max / sv_min of a zero Jacobian is inf (not 0 / 0), and so is the rel_sd of
    every free parameter (the mass of a one-mass body is not free: 0)."""
    import seatvib.fit as fit_mod

    model = _sdof()
    y = np.array([0.5, 0.1, 0.2, 0.3])
    monkeypatch.setattr(fit_mod, "residual_vector", lambda model, theta, data: -y)
    b = Bounds.from_config(model, BOUNDS_CFG)
    df = identifiability(model, model.defaults, None, b, 60.0)
    assert df.attrs["jacobian_condition_number"] == np.inf
    assert list(df["rel_sd_linearised"]) == [0.0, np.inf, np.inf]


def test_identifiability_does_not_depend_on_the_dtype_of_theta():
    """A parameter vector of integers (as a YAML file may give it) gives the same table, column
    types included, as the same values in floats."""
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    ints = np.array([60, 50000, 1200])
    got = identifiability(model, ints, data, b, 60.0)
    want = identifiability(model, ints.astype(float), data, b, 60.0)
    pd.testing.assert_frame_equal(got, want)
    assert got.attrs == want.attrs and got["value"].dtype == np.float64


# ----------------------------------------------------------------- is_physical
def _bodies():
    """The chain's defaults (every mode damped >= 0.22), lightly damped in-band modes (4.2 Hz,
    zeta 0.022; 11.5 Hz, 0.062), and a stiff top link (5.6 Hz, 0.031; 27.3 Hz, 0.015)."""
    model = _chain()
    return model, {"defaults": model.defaults, "weak": np.array([25.0, 35.0, 8e4, 4e4, 150.0, 60.0]),
                   "stiff": np.array([25.0, 35.0, 8e4, 4.0e5, 150.0, 20.0])}


@pytest.mark.parametrize("za", [None, 0.2])
@pytest.mark.parametrize("zb", [None, 0.01, 0.05, 0.2])
@pytest.mark.parametrize("band", [5.0, 20.0])
def test_is_physical_agrees_with_check_physical_for_every_combination_of_damping_rules(za, zb, band):
    """is_physical (bodies in a batch, eigenvalues only) and check_physical (one body, its table of
    modes) apply the same rules: above the band only the above-band minimum, in the band only the
    in-band one, each if set."""
    model, bodies = _bodies()
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=za,
                             min_damping_ratio_in_band=zb, band_max_hz=band)
    th = np.vstack(list(bodies.values()))
    want = [bool(check_physical(model, t, pc)["ok"].all()) for t in th]
    assert [bool(v) for v in is_physical(model, th, pc)] == want


def test_is_physical_rules_cases_that_tell_the_rules_apart():
    model, bodies = _bodies()
    # only an above-band rule: lightly damped modes in the band are allowed
    above = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2, band_max_hz=20.0)
    assert is_physical(model, bodies["weak"], above)[0]
    # both rules: the 27 Hz mode (zeta 0.015 < 0.2) fails the above-band rule although the 5.6 Hz
    # one meets the in-band 0.01
    both = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2,
                               min_damping_ratio_in_band=0.01, band_max_hz=20.0)
    assert not is_physical(model, bodies["stiff"], both)[0]
    assert not check_physical(model, bodies["stiff"], both)["ok"].all()


def test_bounds_and_mass_ranges_are_closed_intervals_with_the_same_tolerance_at_both_ends():
    """Bounds and mass ranges are met with a relative tolerance of 1e-12 for round-off, alike at
    the lower and the upper end: exactly at lower (1 - 1e-12) or upper (1 + 1e-12) is inside, one
    ulp beyond is outside."""
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    for i in (2, 5):                                               # k1, c2
        for edge, away in ((b.lower[i] * (1 - 1e-12), -np.inf), (b.upper[i] * (1 + 1e-12), np.inf)):
            th = model.defaults.copy()
            th[i] = edge
            assert is_physical(model, th, None, b)[0], (i, edge)
            th[i] = np.nextafter(edge, away)
            assert not is_physical(model, th, None, b)[0], (i, edge)
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                             mass_ranges_kg={"m1": (20.0, 30.0)})
    for edge, away in ((20.0 * (1 - 1e-12), -np.inf), (30.0 * (1 + 1e-12), np.inf)):
        th = model.defaults.copy()
        th[0] = edge
        assert is_physical(model, th, pc)[0]
        th[0] = np.nextafter(edge, away)
        assert not is_physical(model, th, pc)[0]


# ----------------------------------------------------------------- Levenberg-Marquardt
def test_lm_goes_on_at_lambda_exactly_1e16_and_stops_once_it_exceeds_it():
    """'A start stops ... when lambda exceeds 1e16': lambda = 1e16 exactly does not exceed it.

    A scripted one-dimensional merit (f = 0 at u = 0, g = -1/4, H = 1, so the step is
    1/4 / (1 + lambda) and the predicted decrease step/4 - step^2/2): at max_step = 0.24 the first
    iteration raises lambda 1e-3 -> 0.064 (three times x4) for the trust radius; six rejected
    trials double nu each time (lambda = 1e-3 2^27); the seventh trial is accepted with the gain
    ratio rho whose Nielsen factor max(1/3, 1 - (2 rho - 1)^3) takes lambda exactly to
    1e16 / 2^36; eight more rejections multiply it by 2, 4, ..., 256 = 2^36: exactly 1e16. That
    start must go on for one more (rejected) iteration: 16 in all, not 15."""
    L = 1e-3 * 2.0**27                                             # powers of two: exact
    T = 1e16 / 2.0**36
    g, H = np.array([[-0.25]]), np.array([[[1.0]]])
    calls, hit = [], []

    class Scripted(_FakeMerit):
        def __call__(self, u, with_derivatives=True):
            k = len(calls)
            calls.append(float(u[0, 0]))
            if k == 0:
                return np.zeros(1), g.copy(), H.copy()
            if k != 7:
                return np.ones(1), g.copy(), H.copy()                 # worse than f = 0: rejected
            step = u.copy()                                           # from u = 0: u + step = step exactly
            pred = -(np.einsum("si,si->s", g, step) + 0.5 * np.einsum("si,sij,sj->s", step, H, step))
            a = pred[0] * (1 + np.cbrt(1 - T / L)) / 2               # the gain ratio of the factor T / L
            for _ in range(20000):                                    # the float that gives T exactly
                lam = np.array([L])
                lam *= np.maximum(1 / 3, 1 - (2 * (np.array([a]) / pred) - 1) ** 3)
                if lam[0] == T:
                    hit.append(a)
                    break
                a = np.nextafter(a, np.inf if lam[0] < T else -np.inf)
            return np.array([-a]), g.copy(), H.copy()                 # f - ft = a exactly

    tr = lm_batched(Scripted(None, None, None), np.zeros((1, 1)), max_iter=40, max_step=0.24)
    assert hit, "no gain ratio found that puts lambda on 1e16 / 2^36"
    assert tr.converged[0] and tr.n_iter[0] == 16 and len(calls) == 17
    # the step of the last trial is 1/4 / (1 + lambda) with lambda = 1e16
    assert calls[-1] - calls[7] == pytest.approx(0.25 / (1 + 1e16), rel=1e-3)


def test_lm_iteration_counts_are_integers():
    tr = lm_batched(_quad(), np.array([[0.2, -0.3], [0.4, 0.1]]), max_iter=30)
    assert np.issubdtype(tr.n_iter.dtype, np.integer) and tr.n_iter.min() >= 1


# ----------------------------------------------------------------- Ensemble.identifiable
def _uniform_draws(model, rng, n):
    """n bodies of the chain: m1 uniform in 20-40 kg (m2 = 60 - m1), k and c log-uniform over a decade."""
    m1 = rng.uniform(20.0, 40.0, n)
    kc = model.defaults[2:] * 10.0 ** rng.uniform(-0.5, 0.5, (n, 4))
    return np.column_stack([m1, 60.0 - m1, kc])


def test_an_ensemble_whose_posterior_is_its_prior_pins_nothing(monkeypatch):
    """Posterior draws = prior draws: every ratio is exactly 1 and every quantity has as many
    posterior as prior values, also a quantity that is 0 in some draws (the effective mass of a
    mode the seat does not drive, e.g. a symmetric pair of segments moving in opposition): widths
    are of ln(value), so those draws are left out on both sides."""
    model = _chain()
    th = _uniform_draws(model, np.random.default_rng(1), 40)
    e = Ensemble(model, th, np.zeros(40), th.copy(), {}, EnsembleSettings())
    from seatvib.fit import body_summary

    dv = body_summary(model, th)
    dv.loc[::8, "meff2_kg"] = 0.0                                  # 5 of 40 draws
    monkeypatch.setattr(e, "derived", lambda which="posterior": dv.copy())
    df = e.identifiable().set_index("quantity")
    assert df.loc["meff2_kg", "n_posterior"] == 35
    assert (df["n_prior"] == df["n_posterior"]).all()
    np.testing.assert_array_equal(df["ratio"], 1.0)
    assert not df["pinned"].any()


def test_identifiable_gives_no_ratio_against_a_prior_of_zero_width():
    """A quantity held at one value in the prior (prior width 0) has no posterior / prior ratio
    (nan, as for a quantity without a prior), and is not pinned; the other parameters are
    unaffected."""
    model = _chain()
    rng = np.random.default_rng(2)
    post = _uniform_draws(model, rng, 40)
    prior = _uniform_draws(model, rng, 40)
    prior[:, 2] = 8e4                                              # k1 fixed in the prior
    e = Ensemble(model, post, np.zeros(40), prior, {}, EnsembleSettings())
    df = e.identifiable().set_index("quantity")
    assert df.loc["k1", "prior_width_ln"] == 0.0 and df.loc["k1", "posterior_width_ln"] > 0
    assert np.isnan(df.loc["k1", "ratio"]) and not df.loc["k1", "pinned"]
    r = df.loc["k2"]
    assert r["ratio"] == pytest.approx(r["posterior_width_ln"] / r["prior_width_ln"], rel=1e-12)


# ----------------------------------------------------------------- ParamMap
@pytest.mark.parametrize("s01", [(0.5, 0.25), (0.3, 0.6)])
def test_mass_map_is_mirror_symmetric_also_where_a_bound_meets_the_remaining_total(s01):
    """Stick breaking is symmetric under m -> lo + hi - m with s -> 1 - s and the total
    T -> sum(lo + hi) - T (the range [a_i, b_i] of each mass maps onto itself reversed), so
    dtheta/ds of the masses is the same at s and, for the mirrored body, at 1 - s.

    s = (0.5, 0.25) with m1 in [2, 66], m2 in [4, 29], m3 in [4, 100], T = 60 is the kink where the
    remaining total after m1 = 27 kg minus the least m3 is exactly m2's upper bound (29 kg); in
    the mirror (T = 145, m1 = 41 kg) it is the point where the remaining total minus the most m3
    is exactly m2's lower bound. The Jacobian takes the bound's side at either kind of kink, so
    the symmetry holds there too."""
    model = _three()
    lo, hi = np.array([2.0, 4.0, 4.0]), np.array([66.0, 29.0, 100.0])
    b = Bounds.from_config(model, {**BOUNDS_CFG, "overrides": {f"m{i + 1}": [lo[i], hi[i]] for i in range(3)}})
    pm, mirror = ParamMap(model, b, 60.0), ParamMap(model, b, float((lo + hi).sum()) - 60.0)
    s = np.full((1, pm.U), 0.5)
    s[0, :2] = s01
    th, jac = pm.of_s(s)
    thm, jacm = mirror.of_s(1.0 - s)
    np.testing.assert_allclose(thm[0, :3], lo + hi - th[0, :3], rtol=1e-14)
    np.testing.assert_allclose(jacm[0, :3, :2], jac[0, :3, :2], rtol=1e-12, atol=1e-12)
    if s01 == (0.5, 0.25):
        np.testing.assert_array_equal(th[0, :3], [27.0, 10.25, 22.75])
        np.testing.assert_array_equal(jac[0, :3, :2], [[50.0, 0.0], [0.0, 25.0], [-50.0, -25.0]])


def test_to_u_of_a_body_whose_masses_are_forced_round_trips():
    """Total mass = the sum of the lower mass bounds: every mass is forced onto its bound (a mass
    range of zero width); to_u still inverts the map."""
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    pm = ParamMap(model, b, 2.0)                                   # two masses of at least 1 kg each
    th = np.array([1.0, 1.0, 8e4, 4e4, 1.5e3, 6e2])
    back, _ = pm(pm.to_u(th))
    np.testing.assert_allclose(back[0], th, rtol=1e-12)


# ----------------------------------------------------------------- PhysicalConstraints
def test_mass_ranges_keep_the_log_scale_of_k_and_c():
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    nb = PhysicalConstraints(mass_ranges_kg={"m1": (10.0, 40.0)}).apply_to_bounds(model, b)
    np.testing.assert_array_equal(nb.log, [False, False, True, True, True, True])
    np.testing.assert_allclose(nb.x_upper[2:], np.log10(b.upper[2:]), rtol=1e-15)


def test_default_mode_jacobian_is_that_of_the_active_mode_constraints_only():
    """Without all_jac the Jacobian of the mode rules is that of the active constraints (c > 0, the
    test that also picks the bodies whose eigenvectors are computed, and the penalty's active set),
    zero for the others; a root exactly on its limit (c = 0) is not active. With all_jac every ruled
    root has its derivative."""
    from seatvib.frf import eigen

    model, bodies = _bodies()
    th = bodies["weak"][None]
    # the roots as the rules see them (eigenvalues only), by frequency: 0.022, 0.022, 0.062, 0.062
    zeta = eigen(model, th, vectors=False).damping_ratio[0]
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                             min_damping_ratio_in_band=float(zeta[2]), band_max_hz=20.0)
    c, dc = pc.violations(model, th, jac=True)
    c_all, dc_all = pc.violations(model, th, jac=True, all_jac=True)
    z = eigen(model, th, vectors=False, sort=False).damping_ratio[0]   # the roots in the order of c
    weak, on = z == zeta[0], z == zeta[2]
    assert weak.sum() == 2 and on.sum() == 2
    assert np.all(c[0, weak] > 0) and np.all(c[0, on] == 0.0)      # mode 1 violated, mode 2 on its limit
    assert np.any(dc_all[0, on] != 0)
    np.testing.assert_array_equal(c, c_all)
    np.testing.assert_array_equal(dc, np.where((c > 0)[..., None], dc_all, 0.0))


# ----------------------------------------------------------------- _Posterior
def _posterior(overrides):
    from seatvib.fit import _Posterior

    model = _chain()
    b = Bounds.from_config(model, {**BOUNDS_CFG, "overrides": overrides})
    return _Posterior(model, _data(model, model.defaults), b, 60.0, None, ("stht", "apm"))


def test_posterior_eliminates_the_mass_with_the_widest_range():
    """m1 in 50-60 kg, m2 in 1-59 kg, total 60 kg: m2 (the widest) is set by the sum, m1 sampled;
    then 9 in 10 prior candidates are accepted (m1 <= 59 kg), against 9 in 58 the other way
    round, and one batch of 4000 gives the 1000 draws asked for."""
    post = _posterior({"m1": [50.0, 60.0], "m2": [1.0, 59.0]})
    assert post.j == 1 and list(post.free) == [0]
    x = post.sample_prior(np.random.default_rng(3), 1000, max_tries=1)
    th = post.theta(x)
    assert th.shape == (1000, 6) and np.all((th[:, 0] >= 50.0) & (th[:, 1] >= 1.0))
    np.testing.assert_allclose(th[:, :2].sum(axis=1), 60.0, rtol=1e-12)


def test_prior_sampling_failure_quotes_the_acceptance_of_all_batches():
    """m1 in 1-1000 kg sampled, m2 = 60 - m1 in 1-2000 kg: about 58 in 999 candidates are in
    the prior, too few for 1000 draws from 3 batches of 4000. The message gives the accepted
    count and the acceptance over all 12000 candidates, both recounted from the same stream."""
    post = _posterior({"m1": [1.0, 1000.0], "m2": [1.0, 2000.0]})
    with pytest.raises(RuntimeError) as e:
        post.sample_prior(np.random.default_rng(4), 1000, max_tries=3)
    rng = np.random.default_rng(4)
    got = sum(int(post.in_prior(rng.uniform(post.x_lo, post.x_hi, size=(4000, post.x_lo.size))).sum())
              for _ in range(3))
    assert 500 < got < 1000
    m = re.fullmatch(r"prior sampling: only (\d+) of 1000 draws met the bounds and constraints \(acceptance (.+)\)",
                     str(e.value))
    assert m and int(m.group(1)) == got and m.group(2) == f"{got / 12000:.2g}"


# ----------------------------------------------------------------- _Residuals.terms
@pytest.mark.parametrize("method", ["kernel", "numpy"])
def test_merit_terms_do_not_depend_on_the_dtype_of_theta(method):
    """The same parameter values as float16, float32, long double or integers give bit for bit the
    terms of float64 (the compiled kernel is typed for float64, and numba has no float16 or long
    double: the values are converted first). The body's values are exact in float16."""
    from seatvib.fit import _Residuals

    model = _chain()
    data = _data(model, model.defaults)
    pm = ParamMap(model, Bounds.from_config(model, BOUNDS_CFG), 60.0)
    th = np.array([[25.0, 35.0, 6e4, 4e4, 1.5e3, 6e2]])
    _, Jt, _, _ = pm.full(pm.to_u(th))
    res = _Residuals(model, data)
    want = res.terms(th, Jt, method=method)
    for dt in (np.float16, np.float32, np.longdouble, np.int64):
        t = th.astype(dt)
        assert np.array_equal(t.astype(float), th), dt
        got = res.terms(t, Jt, method=method)
        assert set(got) == set(want)
        for i in want:
            for j in range(3):
                np.testing.assert_array_equal(got[i][j], want[i][j], err_msg=f"{dt.__name__} {i} {j}")


# ----------------------------------------------------------------- seed-6 sample (the code after the speed-up)
def test_distinct_best_of_no_finite_merit_is_an_empty_index():
    from seatvib.fit import _distinct_best

    out = _distinct_best(np.array([np.inf, np.nan, np.inf]), 2)
    assert out.size == 0 and out.dtype.kind == "i"
    assert np.arange(3)[out].size == 0   # usable as an index


def test_check_physical_damping_exactly_at_the_limit_is_ok(paper_model):
    """A mode whose damping ratio equals the limit bit for bit meets it; one ulp above the ratio, it does not."""
    from seatvib.frf import modes

    md = modes(paper_model, paper_model.defaults)
    osc = md[md["kind"] == "oscillatory"]
    zeta = float(osc["damping_ratio"].min())
    base = {"max_static_deflection_m": None, "band_max_hz": 1e6, "min_damping_ratio_above_band": None}
    for lim, ok in ((zeta, True), (np.nextafter(zeta, 1.0), False)):
        pc = PhysicalConstraints.from_config({**base, "min_damping_ratio_in_band": lim}, 60.98)
        chk = check_physical(paper_model, paper_model.defaults, pc)
        row = chk[chk["value"] == zeta]
        assert len(row) >= 1 and bool(row["ok"].all()) is ok


def test_bounds_log_scale_false_is_read(paper_model):
    b = Bounds.from_config(paper_model, {**BOUNDS_CFG, "log_scale": False})
    assert not b.log.any()
    assert Bounds.from_config(paper_model, BOUNDS_CFG).log.any()


def test_ga_settings_polish_false_is_read():
    from seatvib.fit import GASettings

    base = {"pop_size": 8, "n_gen": 2, "seed": 1}
    assert GASettings.from_config({**base, "polish": False}).polish is False
    assert GASettings.from_config(base).polish is True


def test_mass_fraction_range_starting_at_zero_is_refused():
    with pytest.raises(ValueError, match=r"mass_fraction_ranges\.m1: expected \[lo, hi\] with 0 < lo"):
        PhysicalConstraints.from_config({"mass_fraction_ranges": {"m1": {"range": [0.0, 0.5]}}}, 60.98)


def test_terms_refuses_a_jacobian_of_the_wrong_shape(paper_model, boileau):
    from seatvib.fit import _Residuals

    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS_CFG), 60.98)
    th, Jt = pm(pm.random(np.random.default_rng(1), 3))
    with pytest.raises(ValueError, match=r"^Jt: expected the Jacobian of ParamMap\.of_s$"):
        _Residuals(paper_model, boileau, "abs").terms(th, Jt[:, :, :-1], method="kernel")


def test_auto_is_the_compiled_path_bit_for_bit(paper_model, boileau):
    """With numba installed, method 'auto' of the merit terms and of the constraints is the compiled path itself
    (not the numpy path, which agrees only to rounding)."""
    from seatvib.fit import _Residuals

    pm = ParamMap(paper_model, Bounds.from_config(paper_model, BOUNDS_CFG), 60.98)
    th, Jt = pm(pm.random(np.random.default_rng(3), 12))
    res = _Residuals(paper_model, boileau, "abs")
    a, k, n = (res.terms(th, Jt, method=m) for m in ("auto", "kernel", "numpy"))
    for i in k:
        assert all(np.array_equal(x, y) for x, y in zip(a[i][:3], k[i][:3]))
    assert not all(np.array_equal(x, y) for i in k for x, y in zip(n[i][:3], k[i][:3]))
    pc = PhysicalConstraints.from_config({"max_static_deflection_m": 0.05}, 60.98)
    va, vk, vn = (pc.violations(paper_model, th, jac=True, method=m) for m in ("auto", "kernel", "numpy"))
    assert np.array_equal(va[0], vk[0]) and np.array_equal(va[1], vk[1])
    assert not (np.array_equal(vn[0], vk[0]) and np.array_equal(vn[1], vk[1]))
