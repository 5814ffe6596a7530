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


@pytest.fixture   # per test: mutmut runs only the tests that call the mutated code themselves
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
ENS = dict(n_walkers=12, n_burn=30, n_steps=60, thin=3, seed=2, n_prior=300, map_iter=60)


def test_ensemble_of_a_one_mass_body_keeps_its_mass_and_samples_k_and_c():
    """No mass is free (the one mass is the total): the draws vary k and c only (this used to fail
    with an IndexError: the free-mass index array was empty and of float dtype)."""
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    e = ensemble(model, data, b, 60.0, model.defaults, EnsembleSettings(**ENS))
    np.testing.assert_allclose(e.draws[:, 0], 60.0, rtol=0, atol=1e-9)
    assert np.all(np.isfinite(e.log_prob)) and np.std(e.draws[:, 1]) > 0 and np.std(e.draws[:, 2]) > 0


def _chain():
    return model_from_dict({"name": "chain", "stht_output": "m2",
                            "masses": [{"name": "m1", "value": 25.0}, {"name": "m2", "value": 35.0}],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 8e4},
                                       "c": {"name": "c1", "value": 1.5e3}},
                                      {"between": ["m1", "m2"], "k": {"name": "k2", "value": 4e4},
                                       "c": {"name": "c2", "value": 6e2}}]})


def _three():
    """Three masses in a chain from the seat (20 kg each)."""
    return model_from_dict({"name": "three", "stht_output": "m3",
                            "masses": [{"name": f"m{i}", "value": 20.0} for i in (1, 2, 3)],
                            "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 8e4},
                                       "c": {"name": "c1", "value": 1e3}},
                                      {"between": ["m1", "m2"], "k": {"name": "k2", "value": 4e4},
                                       "c": {"name": "c2", "value": 5e2}},
                                      {"between": ["m2", "m3"], "k": {"name": "k3", "value": 4e4},
                                       "c": {"name": "c3", "value": 5e2}}]})


@pytest.fixture   # per test: mutmut runs only the tests that call the mutated code themselves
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


# ----------------------------------------------------------------- second pass
from seatvib.fit import (GASettings, PhysicalConstraints, check_physical, fit_paper, identifiability, is_physical,  # noqa: E402,E501
                         read_measured, residual_vector)
from seatvib.io import DataError  # noqa: E402

G = 9.80665


def _csv(tmp_path, text, name="d.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_too_few_values_message_counts_rows_responses_and_values(tmp_path):
    p = _csv(tmp_path, "frequency_hz,stht\n1.0,1.1\n")
    with pytest.raises(DataError) as e:
        read_measured(p, use="discover")
    assert str(e.value).startswith(f"{p}: 1 data row x 1 response (stht) = 1 measured value; the discover needs "
                                   f"at least 8, i.e. at least 8 rows with these responses (")
    p = _csv(tmp_path, "frequency_hz,stht,apm_kg\n1.0,1.1,60\n2.0,1.3,62\n")
    with pytest.raises(DataError) as e:
        read_measured(p, use="discover")
    assert str(e.value).startswith(f"{p}: 2 data rows x 2 responses (stht, apm) = 4 measured values; the discover "
                                   f"needs at least 8, i.e. at least 4 rows with these responses (")


def test_measured_frequencies_must_be_positive_and_the_data_is_named_after_the_file(tmp_path):
    p = _csv(tmp_path, "frequency_hz,stht\n0.0,1.0\n1.0,1.1\n")
    with pytest.raises(DataError, match=r"column 'frequency_hz' must be positive$"):
        read_measured(p)
    p = _csv(tmp_path, "frequency_hz,stht\n0.5,1.0\n1.0,1.1\n", name="ok.csv")
    assert read_measured(p).name == str(p)


def test_from_frame_messages():
    import pandas as pd

    df = pd.DataFrame([[1.0, 1.0, 2.0]], columns=["frequency_hz", "stht", "stht"])
    with pytest.raises(DataError, match=r"^mine: duplicate column\(s\) \['stht'\]$"):
        MeasuredData.from_frame(df, "mine")
    with pytest.raises(DataError, match=r"^data: missing column 'frequency_hz'$"):
        MeasuredData.from_frame(pd.DataFrame({"stht": [1.0]}))


def test_check_physical_rows_of_a_chain():
    model = _chain()
    pc = PhysicalConstraints(max_static_deflection_m=0.05, mass_ranges_kg={"m1": (10.0, 40.0)},
                             min_damping_ratio_above_band=0.2, min_damping_ratio_in_band=0.05, band_max_hz=20.0)
    df = check_physical(model, model.defaults, pc)
    assert list(df.columns) == ["constraint", "item", "value", "limit", "unit", "ok"]
    sd = df[df["constraint"] == "static_deflection"]
    assert list(sd["item"]) == ["k1 (seat-m1)", "k2 (m1-m2)"]
    z1 = 60.0 * G / 8e4                                             # the seat link carries both masses
    np.testing.assert_allclose(sd["value"], [z1, 35.0 * G / 4e4], rtol=1e-12)
    mm = df[df["constraint"].isin(["mass_min", "mass_max"])]
    assert list(mm["constraint"]) == ["mass_min", "mass_max"] and list(mm["item"]) == ["m1", "m1"]
    assert list(mm["value"]) == [25.0, 25.0] and list(mm["limit"]) == [10.0, 40.0] and list(mm["unit"]) == ["kg", "kg"]
    inb = df[df["constraint"] == "damping_ratio_in_band"]
    from seatvib.frf import modes

    md = modes(model, model.defaults)
    osc = md[(md["kind"] == "oscillatory") & (md["natural_frequency_hz"] <= 20.0)]
    assert len(inb) == len(osc) >= 1 and set(inb["unit"]) == {"-"}
    np.testing.assert_allclose(inb["value"], osc["damping_ratio"])
    assert df["ok"].all() and not df.isna().any().any()


def test_physical_constraints_from_config_reads_every_key():
    pc = PhysicalConstraints.from_config({"band_max_hz": 30.0, "g_m_per_s2": 9.81, "max_static_deflection_m": None},
                                         60.0)
    assert pc.band_max_hz == 30.0 and pc.g == 9.81 and pc.max_static_deflection_m is None
    with pytest.raises(ValueError, match=r"^fit.physical.band_max_hz: must be positive \(or null to switch it off\), "
                                         r"got 0.0$"):
        PhysicalConstraints.from_config({"band_max_hz": 0}, 60.0)


def test_identifiability_of_a_one_mass_body_by_direct_differences():
    """One mass (fixed by the total): directions ln k and ln c; cov = s^2 (J^T J)^-1 with J the central
    differences of the normalised residuals, s^2 = |r|^2 / (n_res - 2)."""
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    th = model.defaults
    df = identifiability(model, th, data, b, 60.0)
    h = 1e-4
    cols = []
    for i in (1, 2):
        d = np.zeros(3)
        d[i] = h * th[i]
        cols.append((residual_vector(model, th + d, data) - residual_vector(model, th - d, data)) / (2 * h))
    J = np.column_stack(cols)
    r0 = residual_vector(model, th, data)
    cov = float(r0 @ r0) / (r0.size - 2) * np.linalg.inv(J.T @ J)
    np.testing.assert_allclose(df["rel_sd_linearised"].to_numpy()[1:], np.sqrt(np.diag(cov)), rtol=1e-6)
    assert df["rel_sd_linearised"].iloc[0] == 0.0                    # the mass is not free
    np.testing.assert_allclose(df["sensitivity"].to_numpy()[1:], np.linalg.norm(J, axis=0), rtol=1e-6)
    assert list(df["value"]) == list(th) and list(df["at_bound"]) == ["", "", ""]
    np.testing.assert_array_equal(df["lower_bound"], b.lower)
    np.testing.assert_array_equal(df["upper_bound"], b.upper)
    assert df.attrs["n_residuals"] == 3 * F.size


def test_body_summary_of_one_mass_is_its_closed_form():
    model = _sdof()
    th = np.array([[60.0, 5e4, 1.2e3], [60.0, 8e4, 6e2]])
    s = body_summary(model, th)
    k, c, m = th[:, 1], th[:, 2], 60.0
    np.testing.assert_allclose(s["static_stiffness_n_per_m"], k, rtol=1e-12)   # sag m g / k
    np.testing.assert_allclose(s["fu1_hz"], np.sqrt(k / m) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(s["f1_hz"], np.sqrt(k / m) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(s["zeta1"], c / (2 * np.sqrt(k * m)), rtol=1e-12)
    np.testing.assert_allclose(s["meff1_kg"], m, rtol=1e-12)
    np.testing.assert_allclose(s["max_static_deflection_m"], m * G / k, rtol=1e-12)


def test_ga_settings_accept_one_generation():
    assert GASettings.from_config({"pop_size": 2, "n_gen": 1, "seed": 0}).n_gen == 1


def test_paper_fit_parameters_frame():
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    r = fit_paper(model, data, b, 60.0, GASettings(pop_size=8, n_gen=3, seed=1, polish=False))
    df = r.parameters_frame()
    assert list(df.columns) == ["parameter", "value"] and list(df["parameter"]) == model.param_names
    np.testing.assert_array_equal(df["value"], r.theta)
    assert r.total_mass_kg == 60.0 and r.theta[0] == pytest.approx(60.0, rel=1e-12)


def test_bands_thin_the_draws_and_identifiable_columns(chain_ensemble):
    model, data, b, e = chain_ensemble
    step = max(1, len(e.draws) // 20)
    bd = e.bands(F[:3], max_draws=20)
    r = body_frf(model, e.draws[::step], F[:3])
    np.testing.assert_allclose(bd["stht_q975"], np.quantile(r.stht, 0.975, axis=0), rtol=1e-12)
    idf = e.identifiable()
    assert list(idf.columns) == ["quantity", "kind", "q025", "q500", "q975", "posterior_width_ln", "prior_width_ln",
                                 "ratio", "n_posterior", "n_prior", "pinned"]
    assert (idf["pinned"] == (idf["ratio"] <= 0.5)).all()
    c = 1.0 - float(np.median(idf["ratio"]))            # a threshold inside the spread of the ratios
    pin = e.identifiable(contraction=c)
    assert (pin["pinned"] == (pin["ratio"] <= 1.0 - c)).all() and not pin["pinned"].all()


# ----------------------------------------------------------------- constrained converged fit
@pytest.fixture   # per test: mutmut runs only the tests that call the mutated code themselves
def constrained_fit():
    """The static-deflection limit 8 mm cuts the unconstrained optimum (sag m g / k = 11.8 mm at 5e4 N/m)."""
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.008, min_damping_ratio_above_band=None)
    fit = fit_converged(model, data, b, 60.0, ConvergedSettings(seed=4, **TINY), pc)
    return model, data, b, pc, fit


def test_constrained_optima_are_feasible_and_no_worse_than_the_feasible_grid(constrained_fit):
    model, data, b, pc, fit = constrained_fit
    k_min = 60.0 * G / 0.008
    assert check_physical(model, fit.theta, pc)["ok"].all()
    for i in range(3):
        assert check_physical(model, fit.theta_star[i], pc)["ok"].all()
    k = np.geomspace(k_min, 2.5e5, 120)
    c = np.geomspace(2e2, 8e3, 120)
    K, C = np.meshgrid(k, c)
    grid = np.column_stack([np.full(K.size, 60.0), K.ravel(), C.ravel()])
    J = objectives(model, grid, data)
    for i in range(3):
        assert fit.J_star[i] <= J[:, i].min() * (1 + 1e-6), i
    # the limit is active at the J1 optimum of the data (the unconstrained k is lower)
    assert fit.theta_star[0][1] == pytest.approx(k_min, rel=1e-3)
    s = fit.summary()["physical_constraints"]
    assert s == {"max_static_deflection_m": 0.008, "band_max_hz": 20.0, "min_damping_ratio_above_band": None,
                 "min_damping_ratio_in_band": None, "penalty_weight": 30.0, "mass_ranges_kg": {}}
    for key in ("J1", "J2", "J3", "eq15"):
        th, val, feas = fit.endpoints[key]
        np.testing.assert_array_equal(feas, np.array([check_physical(model, t, pc)["ok"].all() for t in th]))


def test_constrained_ensemble_stays_feasible(constrained_fit):
    model, data, b, pc, fit = constrained_fit
    chain = _chain()
    cdata = _data(chain, chain.defaults)
    cb = Bounds.from_config(chain, BOUNDS_CFG)
    # sags 7.4 mm (k1) and 8.58 mm (k2): the 8.6 mm limit runs right past the data's best fit
    cpc = PhysicalConstraints(max_static_deflection_m=0.0086, min_damping_ratio_above_band=None)
    assert check_physical(chain, chain.defaults, cpc)["ok"].all()
    e = ensemble(chain, cdata, cb, 60.0, chain.defaults, EnsembleSettings(**ENS), cpc)
    ok = np.array([check_physical(chain, t, cpc)["ok"].all() for t in e.draws[::10]])
    assert ok.all()


def test_residual_vector_is_normalised_by_the_rms_of_the_data():
    model = _sdof()
    data = _data(model, model.defaults)
    th = model.defaults * np.array([1.0, 1.1, 0.9])
    r = body_frf(model, th, F).magnitudes()
    want = np.concatenate([(r[k][0] - data.values[k]) / np.sqrt(np.mean(data.values[k] ** 2))
                           for k in ("stht", "dpmi", "apm")])
    np.testing.assert_allclose(residual_vector(model, th, data), want, rtol=1e-12)


def test_merit_objectives_are_the_papers_sums_of_squares():
    from seatvib.fit import ParamMap, _Merit, _Residuals

    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    mer = _Merit(ParamMap(model, b, 60.0), _Residuals(model, data, "abs"), "J1")
    th = model.defaults * np.array([[1.0, 1.0, 1.2, 0.9, 1.1, 1.0], [1.0, 1.0, 0.8, 1.1, 1.0, 0.7]])
    np.testing.assert_allclose(mer.objectives(th), objectives(model, th, data), rtol=1e-10)


def test_pareto_front_is_reproducible():
    from seatvib.fit import pareto_front

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    a = pareto_front(model, data, b, 60.0, pop_size=8, n_gen=3, seed=7)
    c = pareto_front(model, data, b, 60.0, pop_size=8, n_gen=3, seed=7)
    np.testing.assert_array_equal(a[0], c[0])
    np.testing.assert_array_equal(a[1], c[1])


def test_pareto_front_starts_from_the_given_parameter_sets(sdof_fit):
    """Known optima placed in the initial population: the front reaches each single-objective optimum
    (NSGA-II keeps a non-dominated point, and nothing dominates a J_i optimum in J_i)."""
    from seatvib.fit import pareto_front

    model, data, b, fit = sdof_fit
    _, J = pareto_front(model, data, b, 60.0, pop_size=8, n_gen=2, seed=3, initial=fit.theta_star)
    for i in range(3):
        assert J[:, i].min() <= fit.J_star[i] * (1 + 1e-6), i



def test_bounds_message_names_the_bad_parameters():
    with pytest.raises(ValueError, match=r"^fit bounds: need 0 < lower < upper for \['k1', 'k2'\]$"):
        Bounds.from_config(_chain(), {**BOUNDS_CFG, "stiffness_n_per_m": [0.0, 1e5]})
    b = Bounds.from_config(_chain(), {**BOUNDS_CFG, "overrides": {"c2": [1.0, 2.0]}})
    assert b.lower[5] == 1.0 and b.upper[5] == 2.0 and list(b.log) == [False, False, True, True, True, True]


def _merit_setup(kind, scale):
    from seatvib.fit import ParamMap, _Merit, _Residuals

    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pm = ParamMap(model, b, 60.0)
    J_star = np.array([0.5, 0.7, 0.9]) * objectives(model, model.defaults, data)[0]
    mer = _Merit(pm, _Residuals(model, data, scale), kind, J_star=J_star if kind == "eq15" else None)
    u = pm.to_u(model.defaults[None] * np.array([1.0, 1.0, 1.3, 0.8, 1.2, 0.9]))
    return model, data, pm, mer, u, J_star


@pytest.mark.parametrize("kind, scale", [("eq15", "abs"), ("loglik", "log"), ("J2", "abs")])
def test_merit_value_is_its_definition_and_the_gradient_its_derivative(kind, scale):
    model, data, pm, mer, u, J_star = _merit_setup(kind, scale)
    f, g, _ = mer(u)
    theta, _ = pm(u)
    if kind == "eq15":
        want = np.log(global_criterion(objectives(model, theta, data), J_star))
    elif kind == "J2":
        want = np.log(objectives(model, theta, data)[:, 1])
    else:
        r = body_frf(model, theta, F).magnitudes()
        want = sum(0.5 * F.size * np.log(np.sum(np.log(r[k] / data.values[k]) ** 2, axis=1)) for k in data.values)
    np.testing.assert_allclose(f, want, rtol=1e-9)
    h = 1e-6
    for q in range(u.shape[1]):
        up, dn = u.copy(), u.copy()
        up[0, q] += h
        dn[0, q] -= h
        fd = (mer(up)[0] - mer(dn)[0]) / (2 * h)
        assert g[0, q] == pytest.approx(fd[0], rel=1e-5, abs=1e-7), q


def test_numpy_terms_are_the_sums_of_squared_residuals():
    from seatvib.fit import ParamMap, _Residuals

    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pm = ParamMap(model, b, 60.0)
    res = _Residuals(model, data, "abs")
    u = pm.to_u(model.defaults[None] * np.array([[1.0, 1.0, 1.3, 0.8, 1.2, 0.9]]))
    theta, Jt, _, _ = pm.full(u)
    t = res.terms(theta, Jt, method="numpy")
    r = res(theta)
    for i, k in enumerate(("stht", "dpmi", "apm")):
        np.testing.assert_array_equal(t[i][0], np.sum(r[k][0] ** 2, axis=1))
        assert t[i][1].shape == (1, pm.U) and t[i][2].shape == (1, pm.U, pm.U) and t[i][3] == F.size


def test_violations_without_rules_and_their_full_jacobian():
    model = _chain()
    off = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None)
    th = np.tile(model.defaults, (2, 1))
    c, dc = off.violations(model, th, jac=True)
    assert c.shape == (2, 0) and dc.shape == (2, 0, 6) and c.dtype == np.float64
    assert off.violations(model, th).shape == (2, 0)
    # a mode rule that is not violated: all_jac still gives its derivative (central differences), also
    # for a root damped more than twice its limit (c < -1, which once got a zero derivative)
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                             min_damping_ratio_in_band=0.2)
    th0 = model.defaults[None]
    c0, d0 = pc.violations(model, th0, jac=True, all_jac=True)
    assert np.all(c0 < 0)
    for zmin in (0.2, 0.05):   # 0.05: every root of the chain is damped more than twice the limit
        pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                                 min_damping_ratio_in_band=zmin)
        c0, d0 = pc.violations(model, th0, jac=True, all_jac=True)
        ruled = c0[0] > -1 if zmin == 0.2 else c0[0] < -1
        assert ruled.any()
        for p in range(6):
            up, dn = th0.copy(), th0.copy()
            h = 1e-6 * th0[0, p]
            up[0, p] += h
            dn[0, p] -= h
            fd = (pc.violations(model, up) - pc.violations(model, dn)) / (2 * h)
            np.testing.assert_allclose(d0[0, ruled, p], fd[0, ruled], rtol=1e-4, atol=1e-9)
        assert np.any(d0[0, ruled] != 0)


# ----------------------------------------------------------------- third pass (after a fresh sample)
def test_read_measured_near_miss_fit_minimum_and_exact_count(tmp_path):
    p = _csv(tmp_path, "frequency_hz,STHT\n1,1\n2,1\n")
    with pytest.raises(DataError) as e:
        read_measured(p)
    assert str(e.value) == (f"{p}: column 'STHT' is not a known column; did you mean 'stht'? (known: frequency_hz, "
                            f"stht, dpmi_n_s_per_m, apm_kg, the short names dpmi, apm, and <column>_sd)")
    p = _csv(tmp_path, "frequency_hz,stht\n1,1\n2,1\n")
    with pytest.raises(DataError, match=r"the fit needs at least 20, i.e. at least 20 rows with these responses \(the "
                                        r"fit of a 20-parameter model has 19 free parameters \(the total mass is fixed\)"):
        read_measured(p, use="fit", n_params=20)
    rows = "".join(f"{f},1.0\n" for f in range(1, 9))
    assert read_measured(_csv(tmp_path, "frequency_hz,stht\n" + rows), use="discover").freq_hz.size == 8  # 8 = 8


def test_ensemble_csv_checks(tmp_path):
    model = _chain()
    p = _csv(tmp_path, "m1,m2,k1,k2,c1\n1,2,3,4,5\n")
    with pytest.raises(DataError, match=r"ensemble CSV lacks parameter columns \['c2'\]$"):
        read_ensemble_csv(model, p)
    p = _csv(tmp_path, "m1,m2,k1,k2,c1,c2\n1,2,3,4,5,-6\n")
    with pytest.raises(DataError, match=r": every parameter value must be positive and finite$"):
        read_ensemble_csv(model, p)


def test_converged_fit_needs_a_response():
    model = _sdof()
    b = Bounds.from_config(model, BOUNDS_CFG)
    with pytest.raises(ValueError, match=r"^empty: no response to fit$"):
        fit_converged(model, MeasuredData(F, {}, {}, "empty"), b, 60.0, ConvergedSettings(seed=1, **TINY))


def test_is_physical_checks_bounds_rules_and_ranges():
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.05, min_damping_ratio_above_band=None,
                             min_damping_ratio_in_band=0.2, mass_ranges_kg={"m1": (10.0, 40.0)})
    ok = model.defaults
    at_upper = ok.copy()
    at_upper[4] = b.upper[4]                                   # c1 on its upper bound: still inside
    out_of_bounds = ok.copy()
    out_of_bounds[5] = 5.0                                     # c2 below its 10 N s/m bound
    weak = ok.copy()
    weak[4:] = [150.0, 60.0]                                   # lightly damped modes in the band
    heavy_m1 = ok.copy()
    heavy_m1[:2] = [45.0, 15.0]                                # m1 outside its 10-40 kg range
    got = np.array([bool(x) for x in
                    np.vstack([is_physical(model, t, pc, b) for t in (ok, at_upper, out_of_bounds, weak, heavy_m1)])])
    want = [check_physical(model, t, pc)["ok"].all() and bool(np.all((t >= b.lower) & (t <= b.upper)))
            for t in (ok, at_upper, out_of_bounds, weak, heavy_m1)]
    assert list(got) == want == [True, True, False, False, False]
    np.testing.assert_array_equal(is_physical(model, np.vstack([ok, weak]), pc), [True, False])


def test_parameter_map_and_mass_ranges_reject_what_cannot_be_met():
    from seatvib.fit import ParamMap

    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    with pytest.raises(ValueError, match=r"^total mass 500.0 kg cannot be reached within mass bounds \[2, 400\] kg$"):
        ParamMap(model, b, 500.0)
    with pytest.raises(ValueError, match=r"^total mass 1.0 kg cannot be reached"):
        ParamMap(model, b, 1.0)
    pc = PhysicalConstraints(mass_ranges_kg={"m1": (10.0, 40.0)})
    nb = pc.apply_to_bounds(model, b)
    assert (nb.lower[0], nb.upper[0]) == (10.0, 40.0) and (nb.lower[1], nb.upper[1]) == (1.0, 200.0)
    with pytest.raises(ValueError, match=r"^fit.physical.mass_fraction_ranges.k1: k1 is not a mass of model 'chain'$"):
        PhysicalConstraints(mass_ranges_kg={"k1": (1.0, 2.0)}).apply_to_bounds(model, b)


def test_physical_constraints_defaults_and_mass_fraction_ranges():
    pc = PhysicalConstraints.from_config({"mass_fraction_ranges": {"m1": {"range": [0.2, 0.4]}}}, 60.0)
    assert pc.max_static_deflection_m == 0.05 and pc.band_max_hz == 20.0
    assert pc.min_damping_ratio_above_band == 0.2 and pc.min_damping_ratio_in_band is None
    assert pc.mass_ranges_kg == {"m1": (0.2 * 60.0, 0.4 * 60.0)}
    with pytest.raises(ValueError, match=r"^fit.physical.mass_fraction_ranges.m1: expected \[lo, hi\] with "
                                         r"0 < lo < hi < 1, got \[0.3, 0.3\]$"):
        PhysicalConstraints.from_config({"mass_fraction_ranges": {"m1": [0.3, 0.3]}}, 60.0)


def test_paper_fit_history_front_order_and_condition_number():
    from seatvib.fit import ParamMap, _Residuals, pareto_front

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    r = fit_paper(model, data, b, 60.0, GASettings(pop_size=8, n_gen=3, seed=1, polish=False))
    assert set(r.history) == {"J1*", "J2*", "J3*", "J"} and all(len(v) == 3 for v in r.history.values())
    _, J = pareto_front(model, data, b, 60.0, pop_size=8, n_gen=2, seed=3)
    assert np.all(np.diff(J[:, 0]) >= 0)                      # sorted by J1
    df = identifiability(model, model.defaults, data, b, 60.0)
    h = 1e-4
    cols = []
    for i in (1, 2):
        d = np.zeros(3)
        d[i] = h * model.defaults[i]
        cols.append((residual_vector(model, model.defaults + d, data)
                     - residual_vector(model, model.defaults - d, data)) / (2 * h))
    sv = np.linalg.svd(np.column_stack(cols), compute_uv=False)
    assert df.attrs["jacobian_condition_number"] == pytest.approx(sv[0] / sv[-1], rel=1e-6)
    res = _Residuals(model, data)                              # default scale: model - data
    rb = body_frf(model, model.defaults, F).magnitudes()
    np.testing.assert_allclose(res(model.defaults[None])["stht"][0][0], rb["stht"][0] - data.values["stht"], rtol=1e-9,
                               atol=1e-15)
    assert ParamMap(model, b, 60.0).U == 2


def test_body_summary_seat_sums_per_row():
    model = _chain()
    th = np.vstack([model.defaults, model.defaults * np.array([1, 1, 2.0, 1, 3.0, 1])])
    s = body_summary(model, th)
    np.testing.assert_allclose(s["seat_stiffness_n_per_m"], [8e4, 16e4])
    np.testing.assert_allclose(s["seat_damping_n_s_per_m"], [1.5e3, 4.5e3])


def test_distinct_best_counts_basins_and_takes_none_for_zero():
    from seatvib.fit import _distinct_best
    f = np.log(np.array([3.0, 1.0, 1.0005, 2.0, np.inf, 1.5]))
    # 1.0 and 1.0005 are one basin (within 1e-3 in ln); the infinite merit is never chosen
    np.testing.assert_array_equal(_distinct_best(f, 3), [1, 5, 3])
    np.testing.assert_array_equal(_distinct_best(f, 10), [1, 5, 3, 0])
    # k = 0 (config slsqp_top: 0) chooses nothing; it once chose every basin
    assert _distinct_best(f, 0).size == 0 and _distinct_best(f, 0).dtype == int


def test_penalty_weight_from_config():
    assert PhysicalConstraints.from_config({}, 60.0).penalty_weight == 30.0
    assert PhysicalConstraints.from_config({"penalty_weight": 1e3}, 60.0).penalty_weight == 1e3
    with pytest.raises(ValueError, match=r"^fit\.physical\.penalty_weight: must be a positive number, got null$"):
        PhysicalConstraints.from_config({"penalty_weight": None}, 60.0)
    with pytest.raises(ValueError, match=r"^fit\.physical\.penalty_weight: must be positive"):
        PhysicalConstraints.from_config({"penalty_weight": 0}, 60.0)


def test_deal_islands_keeps_handed_over_starts_in_island_zero():
    """The distinct best random starts are dealt round robin; the given starts (origin 1) can
    only become chains of island 0, in place of its worst own chains."""
    from seatvib.fit import _deal_islands

    # 8 random starts, then 2 given starts that are the best of all
    merit = np.array([5.0, 4.0, 3.0, 2.0, 1.5, 6.0, 7.0, 8.0, 0.1, 0.2])
    origin = np.array([0] * 8 + [1, 1])
    el, islands = _deal_islands(merit, origin, 4, 8)
    assert [g.tolist() for g in islands] == [[0, 4], [1, 5], [2, 6], [3, 7]]
    # random starts by merit: 4, 3, 2, 1, 0, 5, 6, 7 -> island 0 had 4 and 0; the given ones
    # (merits 0.1, 0.2) take both of its places, and no other island sees them
    assert el[islands[0]].tolist() == [8, 9]
    assert el[islands[1]].tolist() == [3, 5]
    assert el[islands[2]].tolist() == [2, 6]
    assert el[islands[3]].tolist() == [1, 7]
    # without given starts: the distinct best of all, round robin (one basin, one chain)
    el, islands = _deal_islands(np.array([1.0, 1.0, 3.0, 2.0]), np.zeros(4, dtype=int), 2, 4)
    assert el.tolist() == [0, 3, 2] and [g.tolist() for g in islands] == [[0, 2], [1]]
    # a given start worse than island 0's own chains does not replace them
    el, islands = _deal_islands(np.array([1.0, 2.0, 3.0, 9.0]), np.array([0, 0, 0, 1]), 3, 3)
    assert el.tolist() == [0, 1, 2]


def test_check_physical_names_the_seat_on_either_side_and_scales_with_g():
    """A link written [m2, seat] is named 'k (m2-seat)'; the static deflection is in metres and
    proportional to the constraints' g; the mass rows give the range's own ends."""
    model = model_from_dict({"name": "fork", "stht_output": "m2",
                             "masses": [{"name": "m1", "value": 20.0}, {"name": "m2", "value": 30.0}],
                             "links": [{"between": ["seat", "m1"], "k": {"name": "k1", "value": 5e4},
                                        "c": {"name": "c1", "value": 1e3}},
                                       {"between": ["m2", "seat"], "k": {"name": "k2", "value": 6e4},
                                        "c": {"name": "c2", "value": 1e3}}]})
    pc = PhysicalConstraints(max_static_deflection_m=0.05, min_damping_ratio_above_band=None)
    df = check_physical(model, model.defaults, pc)
    assert list(df["item"]) == ["k1 (seat-m1)", "k2 (m2-seat)"] and set(df["unit"]) == {"m"}
    np.testing.assert_allclose(df["value"], [20.0 * G / 5e4, 30.0 * G / 6e4], rtol=1e-12)
    moon = check_physical(model, model.defaults, PhysicalConstraints(max_static_deflection_m=0.05,
                                                                      min_damping_ratio_above_band=None, g=1.62))
    np.testing.assert_allclose(moon["value"], df["value"] * 1.62 / G, rtol=1e-12)
    # a body that sags past the limit only under the stronger gravity
    heavy = PhysicalConstraints(max_static_deflection_m=0.004, min_damping_ratio_above_band=None)
    assert not check_physical(model, model.defaults, heavy)["ok"].all()
    assert check_physical(model, model.defaults, PhysicalConstraints(
        max_static_deflection_m=0.004, min_damping_ratio_above_band=None, g=1.62))["ok"].all()


def test_is_physical_at_the_ends_of_ranges_and_above_the_upper_bounds():
    """Exactly at a mass range's ends and at the bounds counts as inside; a little beyond does not."""
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                             mass_ranges_kg={"m1": (25.0, 30.0)})
    at_lo = model.defaults                                     # m1 = 25 kg, the range's lower end
    at_hi = model.defaults.copy()
    at_hi[:2] = [30.0, 30.0]
    assert is_physical(model, np.vstack([at_lo, at_hi]), pc, b).all()
    above = model.defaults.copy()
    above[3] = b.upper[3] * 1.01                               # k2 1 % above its upper bound
    assert not is_physical(model, above, None, b)[0]
    below_range = model.defaults.copy()
    below_range[:2] = [24.99, 35.01]
    assert not is_physical(model, below_range, pc)[0]


# ----------------------------------------------------------------- against survivors of the fit mutation sample
def test_search_counts_every_lm_iteration_and_stops_once_all_islands_confirm(monkeypatch):
    """n_lm_iterations is the sum of the iterations of every LM run of the search; a body with one
    basin is confirmed by both islands at once, so the search stops after stall_rounds rounds;
    islands of 4 chains copy their winners (hop_replace) without error."""
    import seatvib.fit as fit_mod
    from seatvib.fit import ParamMap, _Merit, _Residuals, _search

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    mer = _Merit(ParamMap(model, b, 60.0), _Residuals(model, data), "J3")
    counted = []
    real = fit_mod.lm_batched

    def counting(*a, **k):
        tr = real(*a, **k)
        counted.append(int(tr.n_iter.sum()))
        return tr

    monkeypatch.setattr(fit_mod, "lm_batched", counting)
    st = ConvergedSettings(n_starts=16, max_iter=40, hop_chains=8, hop_children=2, hop_rounds=9, hop_coords=1,
                           stall_rounds=3, hop_islands=2, hop_confirm=2, polish_top=2, polish_iter=60, slsqp_top=0)
    sr = _search(mer, np.random.default_rng(4), st)
    assert sr.n_lm_iterations == sum(counted) > 0
    assert sr.n_rounds == 3   # (with "more than hop_confirm islands" it would run all 9 rounds)


def test_eq15_diagnostics_name_the_ideal_point_updates(sdof_fit):
    _, _, _, fit = sdof_fit
    assert fit.diagnostics["eq15"]["ideal_point_updates"] in (0, 1, 2)
    assert all(d["n_lm_iterations"] >= d["n_starts"] for d in fit.diagnostics.values())


def test_is_physical_at_the_lower_bounds_and_the_band_edge_of_the_damping_rule():
    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    th = model.defaults.copy()
    th[4] = b.lower[4]                                          # c1 exactly on its lower bound
    assert is_physical(model, th, None, b)[0]
    # a lightly damped mode at about 25 Hz: ruled by the above-band rule (20 Hz), not by the in-band one
    stiff = np.array([25.0, 35.0, 8e4, 4.0e5, 150.0, 20.0])
    from seatvib.frf import modes

    md = modes(model, stiff)
    top = md[md["kind"] == "oscillatory"].iloc[-1]
    assert 20.0 < top["natural_frequency_hz"] < 30.0 and top["damping_ratio"] < 0.2
    above_only = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2)
    in_band_only = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=None,
                                       min_damping_ratio_in_band=0.01)
    assert not is_physical(model, stiff, above_only)[0]
    assert is_physical(model, stiff, in_band_only)[0] == bool(check_physical(model, stiff, in_band_only)["ok"].all())


def test_physical_constraints_from_config_reads_both_damping_rules():
    pc = PhysicalConstraints.from_config({"min_damping_ratio_above_band": 0.3, "min_damping_ratio_in_band": 0.1}, 60.0)
    assert pc.min_damping_ratio_above_band == 0.3 and pc.min_damping_ratio_in_band == 0.1


def test_ensemble_settings_accept_one_where_one_is_the_least():
    es = EnsembleSettings.from_config({"thin": 1, "map_iter": 1, "n_burn": 1})
    assert (es.thin, es.map_iter, es.n_burn) == (1, 1, 1)


def test_ensemble_is_reproducible_and_reports_its_autocorrelation(chain_ensemble):
    model, data, b, e = chain_ensemble
    again = ensemble(model, data, b, 60.0, model.defaults, EnsembleSettings(**ENS))
    np.testing.assert_array_equal(again.draws, e.draws)
    assert np.isfinite(e.diagnostics["autocorr_time_max_steps"]) and e.diagnostics["autocorr_time_max_steps"] > 0
    bd = e.bands(F[:3])
    np.testing.assert_allclose(bd["dpmi_n_s_per_m_q500"], np.quantile(body_frf(model, e.draws, F[:3]).dpmi, 0.5, axis=0),
                               rtol=1e-12)


def test_measured_data_keeps_the_standard_deviations():
    import pandas as pd

    df = pd.DataFrame({"frequency_hz": [1.0, 2.0], "stht": [1.0, 1.1], "stht_sd": [0.05, 0.06]})
    d = MeasuredData.from_frame(df, "x")
    np.testing.assert_array_equal(d.sd["stht"], [0.05, 0.06])


def test_random_starts_spread_over_the_bounds():
    from seatvib.fit import ParamMap

    model = _chain()
    b = Bounds.from_config(model, BOUNDS_CFG)
    pm = ParamMap(model, b, 60.0)
    th, _ = pm(pm.random(np.random.default_rng(0), 4000))
    x = np.log(th[:, 2:])
    s = (x - np.log(b.lower[2:])) / (np.log(b.upper[2:]) - np.log(b.lower[2:]))
    # log-uniform over the bounds: the mean of s is 1/2, its quartiles 1/4 and 3/4
    np.testing.assert_allclose(s.mean(axis=0), 0.5, atol=0.03)
    np.testing.assert_allclose(np.quantile(s, [0.25, 0.75], axis=0), [[0.25] * 4, [0.75] * 4], atol=0.03)


def test_to_u_clips_a_mass_above_its_range_onto_it():
    from seatvib.fit import ParamMap

    model = _chain()
    b = Bounds.from_config(model, {**BOUNDS_CFG, "overrides": {"m1": [5.0, 30.0]}})
    pm = ParamMap(model, b, 60.0)
    th = model.defaults.copy()
    th[:2] = [45.0, 15.0]                                         # m1 above its 30 kg bound
    back, _ = pm(pm.to_u(th))
    assert back[0, 0] == pytest.approx(30.0, rel=1e-9) and back[0, :2].sum() == pytest.approx(60.0)


def test_loglik_hessian_is_the_gauss_newton_sum():
    model, data, pm, mer, u, _ = _merit_setup("loglik", "log")
    f, g, H = mer(u)
    theta, Jt, ds, d2s = pm.full(u)
    parts = mer.res.terms(theta, Jt)
    Hs = sum((0.5 * nf / Ji)[:, None, None] * Hi for Ji, gi, Hi, nf in parts.values())
    gs = sum((0.5 * nf / Ji)[:, None] * gi for Ji, gi, Hi, nf in parts.values())
    want = Hs * ds[:, :, None] * ds[:, None, :]
    idx = np.arange(u.shape[1])
    want[:, idx, idx] += np.maximum(gs * d2s, 0.0)
    np.testing.assert_allclose(H, want, rtol=1e-10)


def test_islands_copy_their_winners():
    """One island of 8 chains: each round its worst quarter restarts from copies of its best
    quarter (hop_replace); the search runs every round and keeps a finite best."""
    from seatvib.fit import ParamMap, _Merit, _Residuals, _search

    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    mer = _Merit(ParamMap(model, b, 60.0), _Residuals(model, data), "J3")
    st = ConvergedSettings(n_starts=40, max_iter=3, hop_chains=8, hop_children=1, hop_rounds=2, hop_coords=1,
                           stall_rounds=5, hop_islands=1, hop_confirm=1, polish_top=1, polish_iter=3, slsqp_top=0)
    sr = _search(mer, np.random.default_rng(0), st)
    assert sr.n_rounds == 2 and np.isfinite(sr.merit).any()
    assert np.sum(sr.origin == 2) == 2 * 8


def test_identifiable_ratio_of_a_narrow_prior():
    """A parameter whose prior is narrower than e in ln (m1 within 25-35 kg) still gets its ratio."""
    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, {**BOUNDS_CFG, "overrides": {"m1": [25.0, 35.0]}})
    e = ensemble(model, data, b, 60.0, model.defaults, EnsembleSettings(**ENS))
    row = e.identifiable().set_index("quantity").loc["m1"]
    assert 0 < row["prior_width_ln"] < 1
    assert row["ratio"] == pytest.approx(row["posterior_width_ln"] / row["prior_width_ln"], rel=1e-12)


# ----------------------------------------------------------------- against the live survivors of the seed-3 sample
class _FakeMerit:
    """A merit with a chosen value, gradient and Hessian (what lm_batched and _search call)."""

    def __init__(self, fun, grad, hess, pmap=None):
        self.fun, self.grad, self.hess, self.pmap, self.constraints = fun, grad, hess, pmap, None

    def __call__(self, u, with_derivatives=True):
        u = np.atleast_2d(u)
        return self.fun(u), self.grad(u), self.hess(u)


def _flat_search(st, rng):
    """A search of the one-mass body on a merit that LM cannot move (zero gradient; value u[0]):
    every child stays where it was put."""
    from seatvib.fit import ParamMap, _search

    model = _sdof()
    pm = ParamMap(model, Bounds.from_config(model, BOUNDS_CFG), 60.0)
    mer = _FakeMerit(lambda u: u[:, 0] + 10.0, np.zeros_like, lambda u: np.repeat(np.eye(2)[None], len(u), axis=0), pm)
    return _search(mer, rng, st)


def test_ga_polish_holds_the_bounds():
    """The GA's SLSQP polish with the stiffness bound below the data's k: the result is the best
    body on that bound (no worse than a fine grid over c with k on it), not the unbounded optimum
    clipped onto the bound afterwards."""
    from seatvib.fit import _Objective, _polish

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, {**BOUNDS_CFG, "stiffness_n_per_m": [1e3, 3e4]})
    obj = _Objective(model, data, b, 60.0, lambda J: J[:, 0])
    x0 = b.encode(np.array([60.0, 2e4, 2e3]))
    x, f = _polish(obj, x0)
    c = np.geomspace(300.0, 6e3, 4001)
    grid = np.column_stack([np.full(c.size, 60.0), np.full(c.size, 3e4), c])
    assert b.decode(x[None])[0, 1] == pytest.approx(3e4, rel=1e-6)
    assert f <= objectives(model, grid, data)[:, 0].min() * (1 + 1e-6)


def test_basin_hopping_at_infinite_temperature_always_moves_the_chain():
    """Metropolis over local minima: at an infinite temperature a chain takes every child, worse or
    better, so every Gaussian kick is a kick of the previous child. The merit here is flat for LM
    (zero gradient: every child stays where it was put), its value u[0]."""
    st = ConvergedSettings(n_starts=4, max_iter=20, hop_chains=1, hop_children=1, hop_rounds=40, hop_coords=2,
                           hop_sigma=1e-3, hop_temperature=1e12, stall_rounds=40, hop_islands=1, hop_confirm=1,
                           polish_top=1, polish_iter=1, slsqp_top=0)
    sr = _flat_search(st, np.random.default_rng(5))
    kids = sr.u[sr.origin == 2]
    assert len(kids) == 40
    prev = kids[:-1]
    near_prev = np.max(np.abs(kids[1:] - prev), axis=1) < 0.01         # a kick of the previous child
    worse = kids[:-1, 0] > np.minimum.accumulate(kids[:-1, 0])          # child i worse than an earlier one
    # a child worse than the best so far was taken, and kicked on in the next round (a greedy chain
    # would have stayed at the best and kicked that)
    assert near_prev.sum() >= 10 and (worse & near_prev).sum() >= 3


def _slsqp_setup():
    from seatvib.fit import ParamMap, _Merit, _Residuals

    model = _chain()
    data = _data(model, model.defaults)
    pm = ParamMap(model, Bounds.from_config(model, BOUNDS_CFG), 60.0)
    mer = _Merit(pm, _Residuals(model, data), "J3")
    u = pm.to_u(model.defaults[None] * np.array([1.0, 1.0, 1.3, 0.8, 1.2, 0.9]))[0]
    return mer, u


def test_slsqp_polish_is_slsqp_with_or_without_constraints(monkeypatch):
    import scipy.optimize

    from seatvib.fit import _slsqp_polish

    mer, u = _slsqp_setup()
    real, methods = scipy.optimize.minimize, []

    def spy(*a, **k):
        methods.append(k.get("method"))
        return real(*a, **k)

    monkeypatch.setattr(scipy.optimize, "minimize", spy)
    u1, f1 = _slsqp_polish(mer, u, maxiter=20)
    assert methods == ["SLSQP"] and np.isfinite(f1)


def test_slsqp_polish_returns_the_merit_of_the_point_it_returns(monkeypatch):
    """SLSQP may end a hair outside [0, 1]; the point is clipped into the box and the merit returned
    is that of the clipped point."""
    import types

    import scipy.optimize

    from seatvib.fit import _s_of_u, _slsqp_polish

    mer, u = _slsqp_setup()
    s_out = _s_of_u(u)[0].copy()
    s_out[2] = 1.3                                                      # k1 beyond its upper bound
    monkeypatch.setattr(scipy.optimize, "minimize", lambda *a, **k: types.SimpleNamespace(x=s_out.copy()))
    u1, f1 = _slsqp_polish(mer, u)
    assert u1[2] == pytest.approx(np.pi / 2)
    assert f1 == pytest.approx(float(mer(u1[None], with_derivatives=False)[0][0]), rel=1e-12)


def test_body_summary_does_not_depend_on_the_time_scale():
    """k -> s^2 k, c -> s c scales every eigenvalue by s: the same modes, frequencies times s, the
    same damping ratios, at any s (the oscillatory test is relative to |lambda|)."""
    model = _chain()
    th = model.defaults.copy()
    for s in (1e-6, 1e3):
        ts = th.copy()
        ts[2:4] *= s * s
        ts[4:] *= s
        a, b = body_summary(model, th), body_summary(model, ts)
        for col in ("f1_hz", "f2_hz", "fu1_hz", "fu2_hz"):
            assert b[col].iloc[0] == pytest.approx(s * a[col].iloc[0], rel=1e-6), (s, col)
        for col in ("zeta1", "zeta2", "meff1_kg", "meff2_kg"):
            assert b[col].iloc[0] == pytest.approx(a[col].iloc[0], rel=1e-6), (s, col)


def test_a_mode_exactly_at_the_band_edge_is_in_the_band():
    """band_max_hz is the highest measured frequency: a mode exactly there is one the data see, so the
    above-band damping rule does not apply to it."""
    from seatvib.frf import modes

    model = _chain()
    stiff = np.array([25.0, 35.0, 8e4, 4.0e5, 150.0, 20.0])
    md = modes(model, stiff)
    top = md[md["kind"] == "oscillatory"].iloc[-1]
    assert top["damping_ratio"] < 0.2
    edge = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2,
                               band_max_hz=float(top["natural_frequency_hz"]))
    assert check_physical(model, stiff, edge)["ok"].all()
    below = PhysicalConstraints(max_static_deflection_m=None, min_damping_ratio_above_band=0.2,
                                band_max_hz=float(top["natural_frequency_hz"]) * (1 - 1e-9))
    assert not check_physical(model, stiff, below)["ok"].all()


def test_ensemble_map_is_the_mode_of_the_posterior_it_samples(chain_ensemble):
    """The walkers start at the MAP of the log-residual likelihood that emcee samples: no local
    search on that posterior improves it."""
    from scipy.optimize import minimize

    from seatvib.fit import _Posterior

    model, data, b, e = chain_ensemble
    post = _Posterior(model, data, b, 60.0, None, e.settings.responses)
    th_map = np.array([e.diagnostics["theta_map"][p] for p in model.param_names])
    x0 = post.x(th_map)[0]
    res = minimize(lambda x: -float(post(x)[0]), x0, method="Nelder-Mead",
                   options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
    assert -res.fun <= e.diagnostics["log_like_map"] + 1e-6


def test_identifiability_residual_variance_counts_the_degrees_of_freedom():
    """s^2 = |r|^2 / (n_res - n_free): with every data row doubled, |r|^2 and J^T J double and the
    variance scales by (n - p) / (2 n - p), here with one degree of freedom (3 residuals, 2 free)."""
    from seatvib.fit import identifiability

    model = _sdof()
    f3 = np.array([2.0, 5.0, 11.0])
    th = model.defaults.copy()
    ref = body_frf(model, th * np.array([1.0, 1.1, 0.8]), f3).magnitudes()["stht"][0]
    b = Bounds.from_config(model, BOUNDS_CFG)
    one = identifiability(model, th, MeasuredData(f3, {"stht": ref}, {}, "x"), b, 60.0)
    two = identifiability(model, th, MeasuredData(np.repeat(f3, 2), {"stht": np.repeat(ref, 2)}, {}, "x"), b, 60.0)
    assert one.attrs["n_residuals"] == 3
    np.testing.assert_allclose(two["rel_sd_linearised"].to_numpy()[1:] ** 2,
                               one["rel_sd_linearised"].to_numpy()[1:] ** 2 * (3 - 2) / (6 - 2), rtol=1e-8)


def _quad(scale=1.0, centre=1.0):
    """f = scale (u - centre)^2 summed, with its exact gradient and Hessian."""
    return _FakeMerit(lambda u: scale * np.sum((u - centre) ** 2, axis=1), lambda u: 2 * scale * (u - centre),
                      lambda u: np.repeat(2 * scale * np.eye(u.shape[1])[None], len(u), axis=0))


def test_lm_stops_on_a_small_improvement_even_if_the_step_is_large():
    """A start stops when an accepted step improves the merit by less than ftol, whatever the step."""
    from seatvib.fit import lm_batched

    tr = lm_batched(_quad(scale=1e-12), np.zeros((1, 2)), max_iter=50, ftol=1e-10, xtol=1e-10)
    assert tr.converged[0] and tr.n_iter[0] == 1
    assert np.max(np.abs(tr.u[0])) > 0.1                                # a large step, taken once


def test_lm_stops_once_lambda_passes_1e16_without_progress():
    """No progress (zero gradient): every step is rejected, lambda doubles its factor each time
    (1e-3 * 2 * 4 * 8 ...) and the start stops once lambda exceeds 1e16, marked converged."""
    from seatvib.fit import lm_batched

    flat = _FakeMerit(lambda u: np.ones(len(u)), np.zeros_like, lambda u: np.repeat(np.eye(2)[None], len(u), axis=0))
    tr = lm_batched(flat, np.zeros((3, 2)), max_iter=400)
    lam, nu, k = 1e-3, 2.0, 0
    while lam <= 1e16:
        lam, nu, k = lam * nu, nu * 2, k + 1
    assert tr.converged.all() and (tr.n_iter == k).all() and k < 400


def test_lm_falls_back_to_least_squares_on_a_singular_system(monkeypatch):
    """If the batched solve fails, each step comes from lstsq: the same iterates as the solve."""
    from seatvib.fit import lm_batched

    u0 = np.array([[0.2, -0.3], [0.4, 0.1]])
    want = lm_batched(_quad(), u0, max_iter=30)

    def singular(*a, **k):
        raise np.linalg.LinAlgError("singular")

    monkeypatch.setattr(np.linalg, "solve", singular)
    got = lm_batched(_quad(), u0, max_iter=30)
    np.testing.assert_allclose(got.u, want.u, rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(got.n_iter, want.n_iter)
    np.testing.assert_allclose(got.u, 1.0, atol=1e-4)


def test_to_u_projects_masses_in_order_keeping_the_later_ones():
    """theta with a first mass above its range: to_u puts it on the range's edge and keeps every later
    mass that still fits (the remaining total is that of the projected masses)."""
    from seatvib.fit import ParamMap

    model = _three()
    b = Bounds.from_config(model, {**BOUNDS_CFG, "overrides": {"m1": [5.0, 30.0]}})
    pm = ParamMap(model, b, 60.0)
    th = np.array([45.0, 10.0, 5.0, 8e4, 4e4, 4e4, 1e3, 5e2, 5e2])   # m1 above 30 kg; the sum is 60 kg
    back, _ = pm(pm.to_u(th))
    np.testing.assert_allclose(back[0, :3], [30.0, 10.0, 20.0], rtol=1e-9)
    np.testing.assert_allclose(back[0, 3:], th[3:], rtol=1e-9)


def test_a_weak_ideal_point_is_lowered_and_eq15_searched_again(monkeypatch):
    """J_i searches cut to one LM step leave J* too high; the Eq 15 search then finds J_i below it:
    J* is lowered to the best feasible J_i found anywhere and Eq 15 searched again from the best
    feasible end points (the limit of 8 mm leaves some end points infeasible: they are no seeds)."""
    from dataclasses import replace

    import seatvib.fit as fit_mod

    real = fit_mod._search

    def weak_single_objective_searches(merit, rng, st, extra_u=None, runs=None):
        if merit.kind != "eq15":
            st = replace(st, n_starts=3, max_iter=1, hop_rounds=0, polish_top=1, polish_iter=1, slsqp_top=0)
        return real(merit, rng, st, extra_u, runs)

    monkeypatch.setattr(fit_mod, "_search", weak_single_objective_searches)
    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.008, min_damping_ratio_above_band=None)
    fit = fit_converged(model, data, b, 60.0, ConvergedSettings(seed=4, **TINY), pc)
    d = fit.diagnostics["eq15"]
    assert d["ideal_point_updates"] >= 1
    for i in range(3):
        th, Ji, feas = fit.endpoints[f"J{i + 1}"]
        assert fit.J_star[i] <= np.min(np.where(feas, Ji, np.inf))
        assert fit.J_star[i] <= np.min(np.where(fit.endpoints["eq15"][2], objectives(model, fit.endpoints["eq15"][0], data)[:, i],
                                                np.inf)) * (1 + 1e-9)
    assert check_physical(model, fit.theta, pc)["ok"].all()
    assert np.all(fit.J >= fit.J_star * (1 - 1e-9))


def test_lm_damping_follows_nielsens_update():
    """Nielsen's update (Madsen, Nielsen & Tingleff 2004, Eq. 3.16): after an accepted step with gain
    ratio rho, lambda -> lambda max(1/3, 1 - (2 rho - 1)^3) and nu = 2; after a rejected one
    lambda -> nu lambda, nu -> 2 nu. In one dimension the step is -g / (H (1 + lambda)), so lambda
    is read off every trial point of a quartic merit."""
    from seatvib.fit import lm_batched

    f = lambda u: (u - 1) ** 2 + (u - 1) ** 4                              # noqa: E731
    g = lambda u: 2 * (u - 1) + 4 * (u - 1) ** 3                           # noqa: E731
    h = lambda u: 2 + 12 * (u - 1) ** 2                                    # noqa: E731
    trials = []

    class Recording(_FakeMerit):
        def __call__(self, u, with_derivatives=True):
            trials.append(float(u[0, 0]))
            return f(u[:, 0]), g(u), h(u)[:, :, None]

    lm_batched(Recording(None, None, None), np.array([[-1.0]]), max_iter=8, max_step=10.0)
    u, lam_prev, factor, nu, checked = trials[0], None, 1.0, 2.0, 0
    for ut in trials[1:]:
        s = ut - u
        lam = -g(u) / (h(u) * s) - 1.0
        if lam_prev is not None:
            assert lam == pytest.approx(lam_prev * factor, rel=1e-6, abs=1e-10)   # 1 + lambda to ~1e-14
            checked += 1
        pred = -(g(u) * s + 0.5 * h(u) * s * s)
        actual = f(u) - f(ut)
        if actual > 0:
            rho = actual / pred
            factor, nu, u = max(1 / 3, 1 - (2 * rho - 1) ** 3), 2.0, ut
        else:
            factor, nu = nu, 2 * nu
        lam_prev = lam
    assert checked >= 5


@pytest.mark.parametrize("eps, dropped", [(1e-7, True), (1e-5, False)])
def test_identifiability_calls_a_direction_the_data_do_not_see_unidentified(monkeypatch, eps, dropped):
    """Residuals linear in (k/k0, c/c0) with J = [[1, 0], [0, eps], [0, 0], [0.5, 0]]: J^T J =
    diag(1.25, eps^2). At eps = 1e-7 (eigenvalue ratio 8e-15, below the pseudo-inverse's 1e-12
    cut) the data do not see c at all: rel_sd(c) = inf, not the zero variance of the dropped
    direction; at eps = 1e-5 it is the closed form sqrt(s^2) / eps. k is finite in both."""
    import seatvib.fit as fit_mod
    from seatvib.fit import identifiability

    model = _sdof()
    th0 = model.defaults.copy()
    Mj = np.array([[1.0, 0.0], [0.0, eps], [0.0, 0.0], [0.5, 0.0]])
    y = np.array([0.5, 0.1, 0.2, 0.3])
    monkeypatch.setattr(fit_mod, "residual_vector", lambda model, theta, data: Mj @ (theta[1:] / th0[1:]) - y)
    b = Bounds.from_config(model, BOUNDS_CFG)
    df = identifiability(model, th0, None, b, 60.0).set_index("parameter")
    r0 = Mj @ np.ones(2) - y
    s2 = float(r0 @ r0) / (4 - 2)
    assert df.loc["k1", "rel_sd_linearised"] == pytest.approx(np.sqrt(s2 / 1.25), rel=1e-6)
    if dropped:
        assert np.isinf(df.loc["c1", "rel_sd_linearised"])
    else:
        assert df.loc["c1", "rel_sd_linearised"] == pytest.approx(np.sqrt(s2) / eps, rel=1e-4)


# ----------------------------------------------------------------- against survivors of the fresh seed-5 sample (first half)
def test_distinct_best_takes_merits_more_than_tol_apart():
    """'merits differ pairwise by more than tol': a merit exactly tol above the last one chosen is the same basin."""
    from seatvib.fit import _distinct_best

    merit = np.array([0.0, 0.25, 1.0, 1.5, np.inf])
    np.testing.assert_array_equal(_distinct_best(merit, 5, tol=0.25), [0, 2, 3])


def _chain_polish_setup(scale=1.0):
    from seatvib.fit import _Objective

    model = _chain()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    obj = _Objective(model, data, b, 60.0, lambda J: scale * J[:, 2])
    x0 = b.encode(model.defaults * np.array([1.3, 0.7, 1.5, 0.6, 1.4, 0.8]))   # masses 32.5 + 24.5 = 57 kg
    x0 = obj.repair(x0)[0]
    return model, data, b, obj, x0


def test_ga_polish_reaches_the_optimum_of_the_reduced_problem():
    """The polish (SLSQP with the mass equality) against an independent reference: L-BFGS-B on the
    reduced problem (m2 = 60 kg - m1 substituted), both from the same start, tight tolerances."""
    from scipy.optimize import minimize

    from seatvib.fit import _polish

    model, data, b, obj, x0 = _chain_polish_setup()
    x, f = _polish(obj, x0)
    lo, hi = b.x_lower, b.x_upper

    def full(y):
        return np.concatenate([[y[0], 60.0 - y[0]], y[1:]])

    ref = minimize(lambda y: float(obj(full(y))[0]), np.delete(x0, 1), method="L-BFGS-B",
                   bounds=list(zip(np.delete(lo, 1), np.delete(hi, 1))),
                   options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 5000})
    assert x[:2].sum() == pytest.approx(60.0, rel=1e-12)
    assert f <= ref.fun * (1 + 1e-6)


def test_ga_polish_does_not_depend_on_the_objective_scale():
    """The polish minimises f / f(x0): scaling the objective by 1e-8 or 1e8 gives the same point (to
    the precision of the weakly determined masses, ~2e-6)."""
    from seatvib.fit import _polish

    xs = []
    for s in (1e-8, 1.0, 1e8):
        _, _, _, obj, x0 = _chain_polish_setup(s)
        xs.append(_polish(obj, x0)[0])
    np.testing.assert_allclose(xs[0], xs[1], rtol=1e-4)
    np.testing.assert_allclose(xs[2], xs[1], rtol=1e-4)


def test_ga_history_is_the_best_objective_per_generation():
    from seatvib.fit import GASettings, fit_paper

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    res = fit_paper(model, data, b, 60.0, GASettings(pop_size=8, n_gen=5, seed=2, polish=False))
    for key, h in res.history.items():
        h = np.asarray(h, dtype=float)
        assert len(h) == 5 and np.all(np.isfinite(h)) and np.all(np.diff(h) <= 0), key
    assert res.history["J1*"][-1] == pytest.approx(res.J_star[0], rel=1e-12)


FLAT = dict(n_starts=4, max_iter=20, hop_chains=2, hop_children=2, hop_rounds=10, hop_coords=2, hop_sigma=1e-3,
            stall_rounds=40, hop_islands=1, hop_confirm=1, polish_top=1, polish_iter=1, slsqp_top=0)


def test_search_origins_are_integer_codes_and_fresh_draws_are_independent_per_coordinate():
    sr = _flat_search(ConvergedSettings(**FLAT), np.random.default_rng(5))
    assert sr.origin.dtype.kind == "i" and set(np.unique(sr.origin)) == {0, 2}
    kids = sr.u[sr.origin == 2]
    # half the children are drawn afresh in their perturbed coordinates: independently, never all equal
    assert not np.any(kids[:, 0] == kids[:, 1])


def test_search_without_rounds_reports_none():
    sr = _flat_search(ConvergedSettings(**{**FLAT, "hop_rounds": 0}), np.random.default_rng(5))
    assert sr.n_rounds == 0 and not np.any(sr.origin == 2)


def test_search_counts_the_iterations_of_the_second_stage(monkeypatch):
    """Children still short of converged after the first max_iter // 4 iterations go on; their
    iterations count too (a quadratic bowl LM cannot finish in one step under a 0.01 trust radius)."""
    import seatvib.fit as fit_mod
    from seatvib.fit import ParamMap, _search

    model = _sdof()
    pm = ParamMap(model, Bounds.from_config(model, BOUNDS_CFG), 60.0)
    bowl = _quad(scale=1.0, centre=0.3)
    bowl.pmap = pm
    real, counted, stages = fit_mod.lm_batched, [], []

    def counting(merit, u0, max_iter=400, **k):
        tr = real(merit, u0, max_iter=max_iter, max_step=0.01)
        counted.append(int(tr.n_iter.sum()))
        stages.append(max_iter)
        return tr

    monkeypatch.setattr(fit_mod, "lm_batched", counting)
    st = ConvergedSettings(**{**FLAT, "max_iter": 8, "hop_rounds": 2})
    sr = _search(bowl, np.random.default_rng(1), st)
    assert stages.count(8 - 8 // 4) >= 1                          # the second stage ran
    assert sr.n_lm_iterations == sum(counted)


def test_slsqp_polish_of_an_optimum_stays_there():
    """Started at a converged optimum, a few SLSQP steps keep the point and its merit."""
    from seatvib.fit import _slsqp_polish, lm_batched

    mer, u = _slsqp_setup()
    tr = lm_batched(mer, u[None], max_iter=400)
    u_opt, f_opt = tr.u[0], tr.merit[0]
    u1, f1 = _slsqp_polish(mer, u_opt, maxiter=5)
    assert f1 <= f_opt + 1e-9
    np.testing.assert_allclose(u1, u_opt, atol=1e-3)


def test_u_of_s_inverts_s_of_u_and_saturates_past_the_ends():
    from seatvib.fit import _s_of_u, _u_of_s

    u = np.linspace(-np.pi / 2, np.pi / 2, 7)
    np.testing.assert_allclose(_u_of_s(_s_of_u(u)[0]), u, atol=1e-7)
    # a hair outside [0, 1] (round-off of a solver) maps to the end, not to NaN
    np.testing.assert_array_equal(_u_of_s(np.array([-0.5, -1e-16, 1 + 1e-15, 1.5])),
                                  [-np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2])


def test_ensemble_reports_the_median_log_likelihood_of_its_draws(chain_ensemble):
    _, _, _, e = chain_ensemble
    assert e.diagnostics["log_like_median_draw"] == pytest.approx(float(np.median(e.log_prob)), rel=1e-12)


def test_ensemble_mode_skips_infeasible_candidates(monkeypatch):
    """The MAP candidates that break a physical constraint are not used, even with the best
    likelihood: here LM's end points are replaced by the data's own body, which sags 11.8 mm
    against a limit of 8 mm, for every other candidate."""
    import seatvib.fit as fit_mod
    from seatvib.fit import LMTrace, ParamMap

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.008, min_damping_ratio_above_band=None)
    real = fit_mod.lm_batched
    pm = ParamMap(model, b, 60.0)
    sagging = pm.to_u(model.defaults[None])[0]

    def with_infeasible(merit, u0, **k):
        tr = real(merit, u0, **k)
        u = tr.u.copy()
        u[::2] = sagging
        return LMTrace(u, tr.merit, tr.n_iter, tr.converged)

    monkeypatch.setattr(fit_mod, "lm_batched", with_infeasible)
    e = ensemble(model, data, b, 60.0, model.defaults * np.array([1.0, 1.6, 1.0]),
                 EnsembleSettings(**{**ENS, "n_walkers": 6}), pc)
    th_map = np.array([e.diagnostics["theta_map"][p] for p in model.param_names])
    assert check_physical(model, th_map, pc)["ok"].all()


def test_eq15_search_starts_from_the_single_objective_end_points(monkeypatch):
    """Step 3 of fit_converged: the best end points of the J_i searches are given to the Eq 15 search."""
    import seatvib.fit as fit_mod

    real, given = fit_mod._search, {}

    def spy(merit, rng, st, extra_u=None, runs=None):
        given[merit.kind] = None if extra_u is None else np.array(extra_u)
        return real(merit, rng, st, extra_u, runs)

    monkeypatch.setattr(fit_mod, "_search", spy)
    model = _sdof()
    data = _data(model, model.defaults)
    fit_converged(model, data, Bounds.from_config(model, BOUNDS_CFG), 60.0, ConvergedSettings(seed=3, **TINY))
    assert given["J1"] is None and given["J2"] is None and given["J3"] is None
    assert given["eq15"] is not None and 3 <= len(given["eq15"]) <= 3 * TINY["n_eq15_seeds"]


def test_slsqp_gets_the_derivative_of_its_constraints(monkeypatch):
    """The constraint Jacobian handed to SLSQP is the derivative of the constraint function it is
    handed, for every root (central differences), including the ruled roots that are feasible now."""
    import scipy.optimize

    from seatvib.fit import ParamMap, _Merit, _Residuals, _s_of_u, _slsqp_polish
    from seatvib.frf import modes

    model = _chain()
    stiff = np.array([25.0, 35.0, 8e4, 4.0e5, 150.0, 20.0])
    start = stiff * np.array([1.0, 1.0, 1.0, 1.0, 1.0, 60.0])
    md = modes(model, start)
    top = md[md["kind"] == "oscillatory"].iloc[-1]
    assert top["natural_frequency_hz"] > 20.0 and 0.2 < top["damping_ratio"] < 0.4   # ruled, and feasible
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.05, min_damping_ratio_above_band=0.2)
    pm = ParamMap(model, b, 60.0)
    mer = _Merit(pm, _Residuals(model, _data(model, stiff)), "J1", constraints=pc)
    seen = {}

    def spy(fun, x0, **k):
        seen.update(x0=np.array(x0), cons=k["constraints"][0])
        raise ValueError("stop here")                       # _slsqp_polish returns (u, inf)

    monkeypatch.setattr(scipy.optimize, "minimize", spy)
    u = pm.to_u(start)[0]
    assert _slsqp_polish(mer, u)[1] == np.inf
    s0, c = seen["x0"], seen["cons"]
    np.testing.assert_allclose(s0, _s_of_u(u)[0], rtol=1e-12)
    jac = c["jac"](s0)
    h = 1e-6
    fd = np.column_stack([(c["fun"](s0 + h * e) - c["fun"](s0 - h * e)) / (2 * h) for e in np.eye(len(s0))])
    assert np.abs(fd).max() > 0
    np.testing.assert_allclose(jac, fd, atol=1e-5 * np.abs(fd).max())


def test_metropolis_draws_one_acceptance_number_per_chain_and_round():
    """Each chain's Metropolis test has its own uniform number (chains are independent): with 2
    children per chain the draws of size n_chains are the acceptance draws, one per round, and no
    draw is a single number shared by all chains."""
    class Spy:
        def __init__(self, g):
            self.g, self.sizes = g, []

        def uniform(self, *a, size=None, **k):
            self.sizes.append(size)
            return self.g.uniform(*a, size=size, **k)

        def __getattr__(self, name):
            return getattr(self.g, name)

    rng = Spy(np.random.default_rng(2))
    sr = _flat_search(ConvergedSettings(**{**FLAT, "hop_chains": 3, "hop_rounds": 6}), rng)
    assert sr.n_rounds == 6
    assert None not in rng.sizes and rng.sizes.count(3) == 6


def test_identifiability_share_of_a_dropped_direction_is_relative_to_the_parameter(monkeypatch):
    """A dropped direction with a 1.2 % share in m2 (of a unit change of ln m2 along the mass
    direction, whose own size is 0.61 here) makes m2 unidentified: the share is measured relative
    to the parameter's own row, not in absolute units."""
    import seatvib.fit as fit_mod
    from seatvib.fit import identifiability

    model = _chain()
    th0 = model.defaults.copy()                                  # m1 25, m2 35 kg
    c_m = th0[:2].sum() / (2 * np.sqrt(2))                       # mass direction: dm1 = -dm2 = c_m per unit
    v = np.array([0.012, np.sqrt(1 - 0.012 ** 2), 0.0, 0.0, 0.0])   # the direction the data do not see
    A = np.random.default_rng(0).normal(size=(12, 5)) @ (np.eye(5) - np.outer(v, v))
    y = np.linspace(0.1, 0.3, 12)

    def coords(theta):
        return np.concatenate([[(theta[0] - theta[1] - (th0[0] - th0[1])) / (2 * c_m)], theta[2:] / th0[2:] - 1.0])

    monkeypatch.setattr(fit_mod, "residual_vector", lambda model, theta, data: A @ coords(theta) - y)
    df = identifiability(model, th0, None, Bounds.from_config(model, BOUNDS_CFG), 60.0).set_index("parameter")
    assert np.isinf(df.loc["m2", "rel_sd_linearised"]) and np.isinf(df.loc["k1", "rel_sd_linearised"])
    assert np.isfinite(df.loc[["k2", "c1", "c2"], "rel_sd_linearised"]).all()


def test_workers_share_the_chunks_and_change_nothing():
    """The local runs of a fit shared out to a process pool give exactly the fit of one process;
    a batch in chunks is the chunks' runs put together."""
    from seatvib.fit import LMTrace, ParamMap, _LocalRuns, _Merit, _Residuals, lm_batched

    model = _sdof()
    data = _data(model, model.defaults)
    b = Bounds.from_config(model, BOUNDS_CFG)
    pc = PhysicalConstraints(max_static_deflection_m=0.008, min_damping_ratio_above_band=None)
    st = ConvergedSettings(seed=3, **{**TINY, "lm_chunks": 3, "slsqp_top": 2, "polish_top": 3})
    one = fit_converged(model, data, b, 60.0, st, pc)
    two = fit_converged(model, data, b, 60.0, st, pc, workers=2)
    np.testing.assert_array_equal(one.theta, two.theta)
    assert one.diagnostics == two.diagnostics
    mer = _Merit(ParamMap(model, b, 60.0), _Residuals(model, data), "J3", constraints=pc)
    u = mer.pmap.random(np.random.default_rng(2), 7)
    got = _LocalRuns(3)(mer, u, 20)
    parts = [lm_batched(mer, u[i], max_iter=20) for i in (slice(0, 3), slice(3, 5), slice(5, 7))]
    want = LMTrace(*(np.concatenate([getattr(p, k) for p in parts]) for k in ("u", "merit", "n_iter", "converged")))
    for k in ("u", "merit", "n_iter", "converged"):
        np.testing.assert_array_equal(getattr(got, k), getattr(want, k))
    # a spawned pool (the start method off Linux) gives the same runs
    from seatvib.fit import _worker_pool

    pool = _worker_pool(2, "spawn")
    try:
        spawned = _LocalRuns(3, pool, 2)(mer, u, 20)
    finally:
        pool.shutdown()
    for k in ("u", "merit", "n_iter", "converged"):
        np.testing.assert_array_equal(getattr(spawned, k), getattr(want, k))
