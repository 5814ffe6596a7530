"""Converged fit (issue 9): parametrisation, analytic derivatives, physical constraints, seeds agree."""

import numpy as np
import pytest

from seatvib.fit import (Bounds, ConvergedSettings, EnsembleSettings, ParamMap, PhysicalConstraints, MeasuredData,
                         body_summary, check_physical, ensemble, fit_converged, global_criterion, is_physical,
                         lm_batched, objectives, read_ensemble_csv)
from seatvib.fit import _Merit, _Residuals

PAPER_BOUNDS = {"mass_kg": [0.5, 40], "stiffness_n_per_m": [1e2, 1e6], "damping_n_s_per_m": [10, 1e4],
                "log_scale": True, "overrides": {"m6": [3, 8]}}
FRACTIONS = {"m1": [0.10, 0.45], "m2": [0.07, 0.18], "m3": [0.07, 0.24], "m4": [0.05, 0.20], "m5": [0.03, 0.20],
             "m6": [0.06, 0.09]}
PHYSICAL = {"max_static_deflection_m": 0.05, "band_max_hz": 20.0, "min_damping_ratio_above_band": 0.2,
            "min_damping_ratio_in_band": 0.2, "mass_fraction_ranges": {k: {"range": v} for k, v in FRACTIONS.items()}}


@pytest.fixture(scope="module")
def pmap(paper_model):
    return ParamMap(paper_model, Bounds.from_config(paper_model, PAPER_BOUNDS), 60.98)


def test_param_map_exact_sum_bounds_roundtrip_and_jacobian(pmap):
    rng = np.random.default_rng(0)
    u = np.vstack([pmap.random(rng, 50), rng.normal(0, 3, size=(50, pmap.U))])  # any u, also far outside
    th, jac = pmap(u)
    np.testing.assert_allclose(th[:, :6].sum(axis=1), 60.98, rtol=0, atol=1e-9)
    b = pmap.bounds
    assert np.all(th >= b.lower * (1 - 1e-12)) and np.all(th <= b.upper * (1 + 1e-12))
    np.testing.assert_allclose(pmap(pmap.to_u(th))[0], th, rtol=1e-9)
    h = 1e-6
    for k in range(pmap.U):
        up, um = u.copy(), u.copy()
        up[:, k] += h
        um[:, k] -= h
        fd = (pmap(up)[0] - pmap(um)[0]) / (2 * h)
        np.testing.assert_allclose(jac[:, :6, k], fd[:, :6], rtol=1e-5, atol=1e-6)            # kg
        np.testing.assert_allclose(jac[:, 6:, k] / th[:, 6:], fd[:, 6:] / th[:, 6:], rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("kind", ["J1", "J2", "J3", "eq15", "loglik"])
def test_merit_gradient_matches_finite_differences(kind, paper_model, boileau, pmap):
    # tight limits, so that the penalty residuals are active at some of the points
    pc = PhysicalConstraints(max_static_deflection_m=0.01, min_damping_ratio_above_band=0.3, min_damping_ratio_in_band=0.3)
    res = _Residuals(paper_model, boileau, "log" if kind == "loglik" else "abs")
    mer = _Merit(pmap, res, kind, J_star=np.array([1e-4, 1e4, 5.0]), constraints=pc)
    u = pmap.random(np.random.default_rng(3), 6)
    f, g, H = mer(u)
    assert np.all(np.linalg.eigvalsh(H) > -1e-8 * np.abs(H).max())  # the Hessian model is PSD
    h = 1e-6
    fd = np.empty_like(g)
    for k in range(pmap.U):
        up, um = u.copy(), u.copy()
        up[:, k] += h
        um[:, k] -= h
        fd[:, k] = (mer(up)[0] - mer(um)[0]) / (2 * h)
    np.testing.assert_allclose(g, fd, rtol=1e-4, atol=1e-6 * np.abs(g).max())


def test_local_model_residuals_are_the_penalty_and_their_derivatives(paper_model, boileau, pmap):
    """The constrained LM's local model: f is the penalised merit of __call__, the penalty is
    sum max(0, r)^2 of the residuals r, and R is dr/du (central differences)."""
    pc = PhysicalConstraints(max_static_deflection_m=0.01, min_damping_ratio_above_band=0.3, min_damping_ratio_in_band=0.3)
    res = _Residuals(paper_model, boileau, "abs")
    mer = _Merit(pmap, res, "J2", constraints=pc)
    u = pmap.random(np.random.default_rng(8), 6)
    f, g, H, r, R = mer.local_model(u)
    np.testing.assert_allclose(f, mer(u)[0], rtol=1e-12)
    f0 = _Merit(pmap, res, "J2")(u)[0]
    np.testing.assert_allclose(f - f0, np.sum(np.maximum(r, 0.0) ** 2, axis=1), rtol=1e-9, atol=1e-12)
    assert np.any(r > 0) and np.any((r < 0) & (np.abs(R).max(axis=2) > 0))   # active and inactive, with slopes
    h = 1e-6
    for k in range(pmap.U):
        up, um = u.copy(), u.copy()
        up[:, k] += h
        um[:, k] -= h
        fd = (mer.local_model(up)[3] - mer.local_model(um)[3]) / (2 * h)
        np.testing.assert_allclose(R[:, :, k], fd, rtol=1e-4, atol=1e-6 * np.abs(R).max())


def test_constrained_lm_beats_the_plain_hinge_model(paper_model, boileau):
    """Under the physical rules the piecewise step (hinges linearised, active or not) converges
    where the plain Gauss-Newton model of the active hinges crawls: from the same 40 random
    starts and 150 iterations, more starts converge and the median merit is lower."""
    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    bounds = pc.apply_to_bounds(paper_model, Bounds.from_config(paper_model, PAPER_BOUNDS))
    pm = ParamMap(paper_model, bounds, 60.98)
    mer = _Merit(pm, _Residuals(paper_model, boileau, "abs"), "J2", constraints=pc)

    class Plain:   # the same merit, without the split local model
        constraints = None

        def __call__(self, u):
            return mer(u)

    u0 = pm.random(np.random.default_rng(5), 40)
    split = lm_batched(mer, u0, max_iter=150)
    plain = lm_batched(Plain(), u0, max_iter=150)
    assert split.converged.mean() >= plain.converged.mean() + 0.1
    assert np.median(split.merit) < np.median(plain.merit) - 0.2


def test_lm_recovers_a_body_from_its_own_responses(paper_model):
    """Data made by the published body: from near it, LM must drive J3 to round-off (it can fail)."""
    from seatvib.frf import body_frf

    f = np.array([0.5, 0.8, 1.25, 2.0, 3.15, 5.0, 8.0, 12.5, 20.0])
    th0 = paper_model.defaults.copy()
    th0[:6] *= 60.98 / th0[:6].sum()  # Table 2 masses add to 60.67 kg; put them on the constraint
    data = MeasuredData(f, {k: v[0] for k, v in body_frf(paper_model, th0, f).magnitudes().items()})
    pm = ParamMap(paper_model, Bounds.from_config(paper_model, {**PAPER_BOUNDS, "overrides": {}}), 60.98)
    u0 = pm.to_u(th0) + np.random.default_rng(1).normal(0, 0.05, size=(8, pm.U))
    tr = lm_batched(_Merit(pm, _Residuals(paper_model, data, "abs"), "J3"), u0, max_iter=400)
    assert np.exp(tr.merit.min()) < 1e-14 * np.sum(data.values["apm"] ** 2)


def test_static_deflection_of_a_chain_is_weight_over_stiffness():
    from seatvib.models import model_from_dict

    d = {"name": "chain", "masses": [{"name": "a", "value": 3.0}, {"name": "b", "value": 2.0}],
         "links": [{"between": ["seat", "a"], "k": {"name": "k1", "value": 1000.0}, "c": {"name": "c1", "value": 1.0}},
                   {"between": ["a", "b"], "k": {"name": "k2", "value": 500.0}, "c": {"name": "c2", "value": 1.0}}]}
    m = model_from_dict(d)
    z, ext = m.static_deflection(m.defaults, g=10.0)
    np.testing.assert_allclose(np.abs(ext[0]), [50.0 / 1000.0, 20.0 / 500.0])
    np.testing.assert_allclose(z[0], [-0.05, -0.09])


def test_check_physical_published_and_wan_bodies(paper_model, wan_model):
    """The published Table 2 body sags cm, not m, but its masses are outside the anatomical ranges."""
    pc = PhysicalConstraints.from_config(PHYSICAL, 60.98)
    df = check_physical(paper_model, paper_model.defaults, pc)
    sd = df[df.constraint == "static_deflection"]
    assert len(sd) == paper_model.n_links and sd.value.max() < 0.02 and sd.ok.all()
    bad = set(df[~df.ok].item)
    assert {"m1", "m2"} <= bad  # pelvis 5.5 kg < 6.1 kg, abdomen 20 kg > 11 kg
    assert not is_physical(paper_model, paper_model.defaults, pc)
    # the GA refit's lightly damped 31.5 Hz mode is what the above-band rule rules out
    wan = check_physical(wan_model, wan_model.defaults, PhysicalConstraints(mass_ranges_kg=None))
    assert wan[wan.constraint == "damping_ratio_above_band"].ok.all()


def test_modes_above_band_rule_catches_a_sharp_mode(paper_model):
    th = paper_model.defaults.copy()
    th[paper_model.index("c3")] = 10.0  # the 35 Hz chest mode loses its damping
    th[paper_model.index("c4")] = 10.0
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2)
    df = check_physical(paper_model, th, pc)
    assert (~df.ok).any() and set(df[~df.ok].constraint) == {"damping_ratio_above_band"}
    assert not is_physical(paper_model, th, pc)
    assert np.any(pc.violations(paper_model, th) > 0)


def test_physical_constraints_config_errors():
    with pytest.raises(ValueError, match="fit.physical.mass_fraction_ranges.m1"):
        PhysicalConstraints.from_config({"mass_fraction_ranges": {"m1": {"range": [0.5, 0.2]}}}, 60.98)
    with pytest.raises(ValueError, match="fit.physical.max_static_deflection_m"):
        PhysicalConstraints.from_config({"max_static_deflection_m": -1}, 60.98)
    with pytest.raises(ValueError, match="fit.converged: unknown key"):
        ConvergedSettings.from_config({"n_start": 3})
    with pytest.raises(ValueError, match=r"fit.converged.hop_replace: a fraction"):
        ConvergedSettings.from_config({"hop_replace": 1.0})
    with pytest.raises(ValueError, match=r"fit.converged.hop_replace: must be positive"):
        ConvergedSettings.from_config({"hop_replace": -0.1})
    assert ConvergedSettings.from_config({"hop_replace": 0}).hop_replace == 0.0
    with pytest.raises(ValueError, match=r"fit.converged.hop_islands: must be positive"):
        ConvergedSettings.from_config({"hop_islands": 0})


def test_body_summary_effective_masses_add_up(paper_model):
    df = body_summary(paper_model, paper_model.defaults)
    meff = df[[c for c in df.columns if c.startswith("meff")]].sum(axis=1)
    assert meff.iloc[0] == pytest.approx(paper_model.defaults[:6].sum(), rel=1e-9)
    assert df["seat_stiffness_n_per_m"].iloc[0] == pytest.approx(49340)


# ----------------------------------------------------------------- the converged fit itself
SMALL = dict(n_starts=60, max_iter=120, hop_chains=8, hop_children=4, hop_rounds=8, stall_rounds=4, hop_islands=4, hop_confirm=3,
             polish_top=8, polish_iter=600, slsqp_top=8, n_eq15_seeds=4)


@pytest.fixture(scope="module")
def wan_fits(wan_model, boileau):
    """The Wan & Schimmels topology (13 free parameters) fitted with three seeds, reduced budget."""
    b = Bounds.from_config(wan_model, {"mass_kg": [0.5, 40], "stiffness_n_per_m": [1e2, 1e6],
                                       "damping_n_s_per_m": [10, 1e4], "log_scale": True})
    pc = PhysicalConstraints(max_static_deflection_m=0.05, min_damping_ratio_above_band=0.2,
                             min_damping_ratio_in_band=0.2)
    return b, pc, [fit_converged(wan_model, boileau, b, 60.67, ConvergedSettings(seed=s, **SMALL), pc)
                   for s in (1, 2, 3)]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="at this reduced budget (8 chains in 4 islands, 8 rounds) the three seeds "
                   "do not agree within 1 %; the issue's test at the full budget is results/tables/fit_convergence.csv")
def test_seeds_agree_within_one_percent(wan_fits):
    """The issue's convergence test at a reduced size: J1*, J2*, J3* and Eq 15 agree within 1 %."""
    _, _, fits = wan_fits
    Js = np.array([f.J_star for f in fits])
    crit = np.array([f.criterion for f in fits])
    assert np.all(Js.max(axis=0) <= 1.01 * Js.min(axis=0)), Js
    # Eq 15 is a sum of squares of relative J gaps: compare it where it is not ~0
    assert crit.max() <= 1.01 * crit.min() + 1e-6, crit


@pytest.mark.slow
def test_converged_fit_is_feasible_and_consistent(wan_fits, wan_model, boileau):
    b, pc, fits = wan_fits
    for f in fits:
        assert f.theta[: wan_model.n_dof].sum() == pytest.approx(60.67, abs=1e-9)
        assert check_physical(wan_model, f.theta, pc).ok.all()
        J = objectives(wan_model, f.theta, boileau)[0]
        np.testing.assert_allclose(J, f.J, rtol=1e-10)
        assert f.criterion == pytest.approx(global_criterion(J, f.J_star)[0], rel=1e-10)
        assert np.all(f.J_star <= f.J * (1 + 1e-12))
        for key, d in f.diagnostics.items():
            assert 1 <= d["n_within_1pct"] <= d["n_feasible"] <= d["n_starts"], key
        s = f.summary()
        assert set(s["convergence"]) == {"J1", "J2", "J3", "eq15"}


@pytest.mark.slow
def test_ensemble_draws_are_feasible_and_round_trip(wan_fits, wan_model, boileau, tmp_path):
    b, pc, fits = wan_fits
    e = ensemble(wan_model, boileau, b, 60.67, fits[0].theta,
                 EnsembleSettings(n_walkers=30, n_burn=100, n_steps=150, thin=5, n_prior=200), pc)
    assert e.draws.shape[1] == len(wan_model.params) and len(e.draws) == 30 * 150 // 5
    assert is_physical(wan_model, e.draws, pc, b).all()
    np.testing.assert_allclose(e.draws[:, :4].sum(axis=1), 60.67, atol=1e-9)
    iv = e.intervals()
    assert (iv.q025 <= iv.q500).all() and (iv.q500 <= iv.q975).all()
    p = tmp_path / "ens.csv"
    e.to_csv(p)
    np.testing.assert_allclose(read_ensemble_csv(wan_model, p), e.draws, rtol=1e-9)
    bands = e.bands(np.array([1.0, 5.0, 20.0]), segments=True)
    assert (bands.stht_q025 <= bands.stht_q975).all() and "T_m1_q500" in bands
    idf = e.identifiable()
    assert {"parameter", "combination"} == set(idf.kind) and idf.ratio.notna().any()


@pytest.mark.slow
def test_ensemble_gives_up_when_no_walker_starts_inside_the_prior(wan_fits, wan_model, boileau, monkeypatch):
    """The walkers' initial ball is drawn a bounded number of times: a posterior whose prior rejects every
    draw near the mode ends in a clear error, not an endless loop."""
    import seatvib.fit as fitmod

    b, pc, fits = wan_fits
    monkeypatch.setattr(fitmod, "ENSEMBLE_START_ROUNDS", (3, 50))
    settings = EnsembleSettings(n_walkers=30, n_burn=10, n_steps=10, thin=1, n_prior=20)
    monkeypatch.setattr(fitmod._Posterior, "in_prior", lambda self, x: np.zeros(np.atleast_2d(x).shape[0], bool))
    with pytest.raises(RuntimeError, match="only 0 of 30 walkers could be started inside the prior.*3 x 120 draws"):
        ensemble(wan_model, boileau, b, 60.67, fits[0].theta, settings, pc)
    # one draw inside every other round: it goes on past the first limit, and stops at the second
    calls = []

    def sparse(self, x):
        calls.append(1)
        return (np.arange(np.atleast_2d(x).shape[0]) == 0) & (len(calls) % 2 == 0)

    monkeypatch.setattr(fitmod._Posterior, "in_prior", sparse)
    with pytest.raises(RuntimeError, match="only 25 of 30 walkers could be started.*50 x 120 draws"):
        ensemble(wan_model, boileau, b, 60.67, fits[0].theta, settings, pc)


# ----------------------------------------------------------------- the committed six-seed fits (issue 9 item 1)
def _committed_spread(root, bounds: str):
    import pandas as pd

    df = pd.read_csv(root / "results/tables/fit_convergence.csv", dtype={"seed": str})
    rows = df[(df["bounds"] == bounds) & (df["seed"] != "max/min")]
    cols = ["J1_star_stht", "J2_star_dpmi_n2_s2_per_m2", "J3_star_apm_kg2", "criterion_eq15"]
    v = rows[cols].to_numpy(float)
    return len(rows), v.max(axis=0) / v.min(axis=0)


def test_committed_physical_fit_converged_over_six_seeds(root):
    """The body every ride uses: six independent seeds of the physical fit give J1*, J2*, J3* and
    the Eq 15 value within 1 % (issue 9 item 1; the committed table, which CI rebuilds from clean
    and diffs)."""
    n, spread = _committed_spread(root, "physical")
    assert n == 6
    assert np.all(spread <= 1.01), spread


@pytest.mark.xfail(strict=True, reason="on the paper's bounds alone the seeds still end in different basins "
                   "(J2*: 4153, a lightly damped 20 Hz spike, in seeds 1 and 3, 4666 in the others; J1*: 1.848e-5 "
                   "in seed 2 against 1.659e-5)")
def test_committed_paper_bounds_fit_converged_over_six_seeds(root):
    n, spread = _committed_spread(root, "paper")
    assert n == 6
    assert np.all(spread <= 1.01), spread
