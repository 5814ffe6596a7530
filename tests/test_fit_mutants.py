"""fit: the converged fit and the ensemble on bodies small enough to check by brute force and closed
form in seconds (the runs on the paper's body in test_fit_converged.py are marked slow), and the
settings' checks and messages.

References: a grid search over (k, c) of a one-mass body for the single-objective optima; the
definitions of the ideal point (Eq 15) and of the summaries; bounds and the mass sum for every draw.
"""

from __future__ import annotations

import numpy as np
import pytest

from seatvib.fit import (Bounds, ConvergedSettings, EnsembleSettings, MeasuredData, ensemble, fit_converged,
                         global_criterion, objectives, read_ensemble_csv, body_summary)
from seatvib.frf import body_frf
from seatvib.models import model_from_dict

F = np.geomspace(0.5, 20.0, 40)
TINY = dict(n_starts=8, max_iter=60, hop_chains=2, hop_children=2, hop_rounds=2, hop_coords=2, stall_rounds=2,
            hop_confirm=2, polish_top=2, polish_iter=150, slsqp_top=1, n_eq15_seeds=2)
BOUNDS_CFG = {"mass_kg": [1.0, 200.0], "stiffness_n_per_m": [1e3, 1e7], "damping_n_s_per_m": [10.0, 1e5]}


def _sdof():
    return model_from_dict({"name": "sdof", "stht_output": "m1", "masses": [{"name": "m1", "value": 60.0}],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 5e4},
                                       "c": {"name": "c1", "value": 1.2e3}}]})


def _data(model, theta, keys=("stht", "dpmi", "apm")):
    """The body's own responses with a deterministic 3 % ripple (no parameter set fits them exactly)."""
    r = body_frf(model, theta, F).magnitudes()
    ripple = 1.0 + 0.03 * np.sin(7.0 * np.log(F))
    return MeasuredData(F, {k: r[k][0] * ripple for k in keys}, {}, "synthetic")


@pytest.fixture(scope="module")
def sdof_fit():
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    fit = fit_converged(model, data, b, 60.0, ConvergedSettings(seed=3, **TINY))
    return model, data, b, fit


def test_single_objective_optima_are_the_grid_minima(sdof_fit):
    """J_i* is no worse than the best of a 120 x 120 grid over (k, c) (the mass is the fixed total)."""
    model, data, b, fit = sdof_fit
    k = np.geomspace(1e4, 2.5e5, 120)
    c = np.geomspace(2e2, 8e3, 120)
    K, C = np.meshgrid(k, c)
    grid = np.column_stack([np.full(K.size, 60.0), K.ravel(), C.ravel()])
    J = objectives(model, grid, data)
    for i in range(3):
        assert fit.J_star[i] <= J[:, i].min() * (1 + 1e-6), i
        # theta_star attains J_star
        assert objectives(model, fit.theta_star[i], data)[0, i] == pytest.approx(fit.J_star[i], rel=1e-9)


def test_refit_is_consistent_with_its_ideal_point(sdof_fit):
    model, data, b, fit = sdof_fit
    np.testing.assert_allclose(fit.J, objectives(model, fit.theta, data)[0], rtol=1e-9)
    assert np.all(fit.J >= fit.J_star * (1 - 1e-9))
    assert fit.criterion == pytest.approx(float(global_criterion(fit.J, fit.J_star)[0]), rel=1e-9)
    assert fit.theta[0] == pytest.approx(60.0, rel=1e-12)
    np.testing.assert_allclose(fit.theta[1:], model.defaults[1:], rtol=0.1)      # the ripple moves it a little
    assert np.all((fit.theta >= b.lower) & (fit.theta <= b.upper))


def test_diagnostics_summary_and_frame(sdof_fit):
    model, data, b, fit = sdof_fit
    assert set(fit.diagnostics) == {"J1", "J2", "J3", "eq15"}
    for key, d in fit.diagnostics.items():
        assert d["n_random_starts"] == TINY["n_starts"]
        assert d["n_starts"] >= d["n_random_starts"] and 1 <= d["n_feasible"] <= d["n_starts"]
        assert 1 <= d["n_within_1pct"] <= d["n_feasible"]
        assert d["n_rounds"] <= TINY["hop_rounds"] and d["n_lm_iterations"] > 0
    assert fit.diagnostics["eq15"]["best"] == pytest.approx(fit.criterion)
    for i in range(3):
        assert fit.diagnostics[f"J{i + 1}"]["best"] == pytest.approx(fit.J_star[i])
    s = fit.summary()
    assert s["method"] == "converged" and s["model"] == "sdof" and s["physical_constraints"] is None
    assert s["J"] == {"J1": fit.J[0], "J2": fit.J[1], "J3": fit.J[2]}
    assert s["J_star"] == {"J1": fit.J_star[0], "J2": fit.J_star[1], "J3": fit.J_star[2]}
    assert s["total_mass_kg"] == pytest.approx(60.0, rel=1e-12) and s["criterion_eq15"] == fit.criterion
    assert s["single_objective_optima"]["J2*"] == dict(zip(model.param_names, fit.theta_star[1]))
    assert s["settings"] == {k: getattr(fit.settings, k) for k in ConvergedSettings.__dataclass_fields__}
    assert set(s["convergence"]) == set(fit.diagnostics)
    df = fit.parameters_frame()
    assert list(df.columns) == ["parameter", "value"] and list(df["parameter"]) == model.param_names
    np.testing.assert_array_equal(df["value"], fit.theta)
    th, val, feas = fit.endpoints["J1"]
    assert th.shape[1] == 3 and val.shape == feas.shape and np.min(val[feas]) == pytest.approx(fit.J_star[0])


def test_converged_fit_is_reproducible_and_fits_only_the_given_responses():
    model = _sdof()
    b = Bounds.from_config(model, BOUNDS_CFG)
    data = _data(model, model.defaults, keys=("stht",))
    a = fit_converged(model, data, b, 60.0, ConvergedSettings(seed=5, **TINY))
    c = fit_converged(model, data, b, 60.0, ConvergedSettings(seed=5, **TINY))
    np.testing.assert_array_equal(a.theta, c.theta)
    assert set(a.diagnostics) == {"J1", "eq15"}
    assert np.isnan(a.J_star[1]) and np.isnan(a.J_star[2]) and np.all(np.isnan(a.theta_star[1:]))
    assert list(a.summary()["single_objective_optima"]) == ["J1*"]


# ----------------------------------------------------------------- ensemble
# (a two-mass chain: the ensemble of a one-mass body fails, see the report -- _Posterior indexes with an
# empty float array when no mass is free)
ENS = dict(n_walkers=12, n_burn=30, n_steps=60, thin=3, seed=2, n_prior=300, map_iter=60)


def _chain():
    return model_from_dict({"name": "chain", "stht_output": "m2",
                            "masses": [{"name": "m1", "value": 25.0}, {"name": "m2", "value": 35.0}],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 8e4},
                                       "c": {"name": "c1", "value": 1.5e3}},
                                      {"between": ["m1", "m2"], "k": {"name": "k2", "value": 4e4},
                                       "c": {"name": "c2", "value": 6e2}}]})


@pytest.fixture(scope="module")
def chain_ensemble():
    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    return model, data, b, ensemble(model, data, b, 60.0, model.defaults, EnsembleSettings(**ENS))


def test_ensemble_draws_lie_in_the_prior_and_round_trip(chain_ensemble, tmp_path):
    model, data, b, e = chain_ensemble
    n = ENS["n_walkers"] * (ENS["n_steps"] // ENS["thin"])
    assert e.draws.shape == (n, 6) and e.log_prob.shape == (n,) and np.all(np.isfinite(e.log_prob))
    assert np.all((e.draws >= b.lower) & (e.draws <= b.upper))
    np.testing.assert_allclose(e.draws[:, :2].sum(axis=1), 60.0, rtol=1e-12)   # the mass sum is exact
    assert e.prior_draws.shape == (ENS["n_prior"], 6)
    assert np.all((e.prior_draws >= b.lower) & (e.prior_draws <= b.upper))
    np.testing.assert_allclose(e.prior_draws[:, :2].sum(axis=1), 60.0, rtol=1e-12)
    # the prior is log-uniform in k and c: its draws spread over most of the four decades of the bounds
    assert np.log10(e.prior_draws[:, 2].max() / e.prior_draws[:, 2].min()) > 3.0
    d = e.diagnostics
    assert 0 < d["acceptance_fraction"] <= 1 and d["responses"] == ["stht", "apm"]
    assert list(d["theta_map"]) == model.param_names
    assert e.param_names == model.param_names
    p = tmp_path / "ens.csv"
    e.to_csv(p)
    np.testing.assert_allclose(read_ensemble_csv(model, p), e.draws, rtol=1e-9)


def test_ensemble_tables(chain_ensemble):
    model, data, b, e = chain_ensemble
    iv = e.intervals()
    assert list(iv.columns) == ["parameter", "unit", "q025", "q500", "q975", "prior_min", "prior_max"]
    assert list(iv["unit"]) == ["kg", "kg", "N/m", "N/m", "N s/m", "N s/m"]
    np.testing.assert_allclose(iv[["q025", "q500", "q975"]].to_numpy(),
                               np.quantile(e.draws, [0.025, 0.5, 0.975], axis=0).T)
    np.testing.assert_array_equal(iv["prior_min"], e.prior_draws.min(axis=0))
    np.testing.assert_array_equal(iv["prior_max"], e.prior_draws.max(axis=0))
    bd = e.bands(F[:5])
    assert list(bd.columns[:4]) == ["frequency_hz", "stht_q025", "stht_q500", "stht_q975"]
    r = body_frf(model, e.draws, F[:5])
    np.testing.assert_allclose(bd["apm_kg_q500"], np.quantile(r.apm, 0.5, axis=0), rtol=1e-12)
    np.testing.assert_allclose(bd["stht_q975"], np.quantile(r.stht, 0.975, axis=0), rtol=1e-12)
    seg = e.bands(F[:5], segments=True, max_draws=20)
    assert {"T_m1_q025", "T_m2_q975"} <= set(seg.columns)
    dv = e.derived()
    np.testing.assert_allclose(dv.to_numpy(float), body_summary(model, e.draws).to_numpy(float), equal_nan=True)
    dp = e.derived("prior")
    assert len(dp) == ENS["n_prior"]
    idf = e.identifiable()
    assert list(idf["quantity"][:6]) == model.param_names and set(idf["kind"]) == {"parameter", "combination"}
    row = idf.set_index("quantity").loc["k1"]
    q = np.quantile(e.draws[:, 2], [0.025, 0.5, 0.975])
    assert row["posterior_width_ln"] == pytest.approx(np.log(q[2] / q[0]), rel=1e-12)
    assert row["q500"] == pytest.approx(q[1], rel=1e-12)
    qp = np.quantile(e.prior_draws[:, 2], [0.025, 0.975])
    assert row["prior_width_ln"] == pytest.approx(np.log(qp[1] / qp[0]), rel=1e-12)
    assert row["ratio"] == pytest.approx(row["posterior_width_ln"] / row["prior_width_ln"], rel=1e-12)
    assert row["pinned"] == (row["ratio"] <= 0.5)
    assert bool(e.identifiable(contraction=0.0).set_index("quantity").loc["k1", "pinned"]) == (row["ratio"] <= 1.0)


def test_ensemble_needs_enough_walkers(chain_ensemble):
    model, data, b, e = chain_ensemble
    with pytest.raises(ValueError, match=r"^fit.ensemble.n_walkers: need at least 10 walkers for 5 free parameters$"):
        ensemble(model, data, b, 60.0, model.defaults, EnsembleSettings(**{**ENS, "n_walkers": 9}))


# ----------------------------------------------------------------- settings
@pytest.mark.parametrize("cfg, msg", [
    ({"n_start": 3}, r"^fit.converged: unknown key\(s\) \['n_start'\]; known: "),
    ({"n_starts": "many"}, r"^fit.converged.n_starts: expected a int, got 'many'$"),
    ({"n_starts": 0}, r"^fit.converged.n_starts: must be positive, got 0$"),
    ({"hop_sigma": -0.1}, r"^fit.converged.hop_sigma: must be positive, got -0.1$"),
])
def test_converged_settings_messages(cfg, msg):
    with pytest.raises(ValueError, match=msg):
        ConvergedSettings.from_config(cfg)


def test_converged_settings_accept_zero_where_zero_means_none():
    s = ConvergedSettings.from_config({"seed": 0, "slsqp_top": 0, "hop_rounds": 0, "n_starts": "12"})
    assert (s.seed, s.slsqp_top, s.hop_rounds, s.n_starts) == (0, 0, 0, 12)
    assert ConvergedSettings.from_config(None) == ConvergedSettings()


@pytest.mark.parametrize("cfg, msg", [
    ({"walkers": 3}, r"^fit.ensemble: unknown key\(s\) \['walkers'\]; known: "),
    ({"responses": ["stht", "xyz"]}, r"^fit.ensemble.responses: expected a non-empty list of \['stht', 'dpmi', 'apm'\], "
                                     r"got \['stht', 'xyz'\]$"),
    ({"responses": []}, r"^fit.ensemble.responses: expected a non-empty list"),
    ({"n_steps": "x"}, r"^fit.ensemble.n_steps: expected an integer, got 'x'$"),
    ({"n_steps": 0}, r"^fit.ensemble.n_steps: must be positive, got 0$"),
    ({"seed": -1}, r"^fit.ensemble.seed: must be >= 0, got -1$"),
])
def test_ensemble_settings_messages(cfg, msg):
    with pytest.raises(ValueError, match=msg):
        EnsembleSettings.from_config(cfg)


def test_ensemble_settings_from_config():
    s = EnsembleSettings.from_config({"responses": ["apm"], "seed": 0, "n_walkers": "10"})
    assert s.responses == ("apm",) and s.seed == 0 and s.n_walkers == 10
