"""The ``seatvib`` command, in process: every verb on small files, its outputs checked against the library it
calls, every class of bad input rejected with exit 2 and a message naming the option / file / column (never a
traceback, no output written), ``--help`` with an example on every verb, ``--version``.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from seatvib import __version__, cli, comfort, roads

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "resources" / "roads" / "measured" / "profile_1.txt"
BOILEAU = ROOT / "resources" / "boileau" / "table1.csv"
WAN = ROOT / "resources" / "models" / "wan_schimmels_4dof.yaml"

VERBS = ["comfort", "road", "road classify", "road generate", "fit", "ride", "discover", "provenance", "sweep"]


def run(capsys, *argv):
    """main(argv) -> (exit status, stdout, stderr); never a traceback on stderr."""
    rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    return rc, out, err


def write_record(path, fs=200.0, seconds=10.0, amp_z=0.5, with_time=True, axes=("ax", "ay", "az"), seed=1, bom=False):
    t = np.arange(int(seconds * fs)) / fs
    rng = np.random.default_rng(seed)
    cols = {"time_s": t} if with_time else {}
    signals = {"ax": 0.2 * np.sin(2 * np.pi * 1.5 * t) + 0.05 * rng.standard_normal(t.size),
               "ay": 0.1 * rng.standard_normal(t.size),
               "az": amp_z * np.sin(2 * np.pi * 4.0 * t) + 0.1 * rng.standard_normal(t.size)}
    cols.update({a: signals[a] for a in axes})
    df = pd.DataFrame(cols)
    text = df.to_csv(index=False, float_format="%.10g")
    path.write_text(("\ufeff" if bom else "") + text, encoding="utf-8")
    return df


# ----------------------------------------------------------------- --help, --version
@pytest.mark.parametrize("verb", VERBS)
def test_help_of_every_verb_shows_an_example_and_the_exit_status(capsys, verb):
    rc, out, err = run(capsys, *verb.split(), "--help")
    assert rc == 0
    assert "example" in out and f"seatvib {verb.split()[0]}" in out.split("example")[1]
    assert "exit status" in out


def test_top_level_help_lists_every_verb_and_version(capsys):
    rc, out, _ = run(capsys, "--help")
    assert rc == 0
    for verb in ("comfort", "road", "fit", "ride", "discover", "provenance", "sweep"):
        assert verb in out
    assert run(capsys, "--version")[:2] == (0, f"seatvib {__version__}\n")
    rc, out, err = run(capsys)          # no verb: the help, as bad usage
    assert rc == 2 and "comfort" in err


# ----------------------------------------------------------------- package data
def test_packaged_resources_are_the_repository_files():
    for parts, repo in ((cli.DEFAULT_MODEL, "resources/models/paper_6dof.yaml"),
                        (cli.DEFAULT_VEHICLE, "resources/vehicles/sandero.yaml"),
                        (("schemas", "config.schema.yaml"), "workflow/schemas/config.schema.yaml")):
        p = cli.packaged(*parts)
        assert p.read_bytes() == (ROOT / repo).read_bytes()
        assert p.resolve() == (ROOT / repo).resolve()          # one file, not a copy
    with pytest.raises(FileNotFoundError, match="seatvib/data/models/nope.yaml"):
        cli.packaged("models", "nope.yaml")


# ----------------------------------------------------------------- comfort
def test_comfort_writes_the_library_table_a_figure_and_a_summary(tmp_path, capsys):
    rec = tmp_path / "rec.csv"
    df = write_record(rec)
    out = tmp_path / "c"
    rc, text, err = run(capsys, "comfort", rec, "--exposure", "4h", "--motion-sickness", "-o", out)
    assert rc == 0
    got = pd.read_csv(out / "comfort.csv")
    want = comfort.evaluate_record({"x": df["ax"], "y": df["ay"], "z": df["az"]}, fs_hz=200.0, exposure_s=14400.0,
                                   motion_sickness=True)
    assert list(got.columns) == comfort.RECORD_TABLE_COLUMNS
    np.testing.assert_allclose(got["aw_m_s2"], want["aw_m_s2"], rtol=1e-9)
    np.testing.assert_allclose(got["comfort_value_m_s2"], want["comfort_value_m_s2"], rtol=1e-9)
    assert got["comfort_reaction"].tolist() == want["comfort_reaction"].fillna("").tolist()
    assert (out / "comfort.png").stat().st_size > 10_000
    bands = pd.read_csv(out / "third_octave.csv")
    assert set(bands["axis"]) == {"x", "y", "z"} and {"band_rms", "weighted_band_rms"} <= set(bands.columns)
    comb = want[want["axis"] == "combined"].iloc[0]
    assert f"a_v = {comb['comfort_value_m_s2']:.3g} m/s²" in text
    assert "A(8) =" in text and "MSDV" in text and "Wd" in text and "Wk" in text


def test_comfort_fs_option_equals_the_time_column_and_bom_is_read(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    write_record(a, fs=256.0, bom=True)
    write_record(b, fs=256.0, with_time=False)
    assert run(capsys, "comfort", a, "-o", tmp_path / "oa")[0] == 0
    assert run(capsys, "comfort", b, "--fs", "256", "-o", tmp_path / "ob")[0] == 0
    ta, tb = pd.read_csv(tmp_path / "oa" / "comfort.csv"), pd.read_csv(tmp_path / "ob" / "comfort.csv")
    np.testing.assert_allclose(ta["aw_m_s2"], tb["aw_m_s2"], rtol=1e-6)


def test_comfort_backrest_uses_the_backrest_weightings(tmp_path, capsys):
    rec = tmp_path / "back.csv"
    write_record(rec)
    rc, _, _ = run(capsys, "comfort", rec, "--location", "backrest", "-o", tmp_path / "o")
    assert rc == 0
    t = pd.read_csv(tmp_path / "o" / "comfort.csv")
    assert dict(zip(t["axis"], t["weighting"].fillna(""))) == {"x": "Wc", "y": "Wd", "z": "Wd", "combined": ""}
    assert (t["health_zone"] == "not assessed").all()


def test_comfort_fail_above_exits_1_only_when_the_directive_value_is_exceeded(tmp_path, capsys):
    calm, rough = tmp_path / "calm.csv", tmp_path / "rough.csv"
    write_record(calm, amp_z=0.2, axes=("az",))
    write_record(rough, amp_z=3.0, axes=("az",))
    assert run(capsys, "comfort", calm, "--exposure", "8h", "--fail-above", "action", "-o", tmp_path / "a")[0] == 0
    rc, _, err = run(capsys, "comfort", rough, "--exposure", "8h", "--fail-above", "limit", "-o", tmp_path / "b")
    assert rc == 1 and "check failed" in err and "limit" in err
    a8 = pd.read_csv(tmp_path / "b" / "comfort.csv").set_index("axis").loc["combined", "a8_m_s2"]
    assert a8 > comfort.A8_LIMIT_M_S2


def test_library_warnings_are_one_line_messages(tmp_path, capsys):
    rec = tmp_path / "slow.csv"
    write_record(rec, fs=100.0, axes=("az",))
    rc, _, err = run(capsys, "comfort", rec, "-o", tmp_path / "o")
    assert rc == 0
    assert "seatvib comfort: warning:" in err and "warnings.warn" not in err


# ----------------------------------------------------------------- road
def test_road_classify_agrees_with_the_measured_road_table(tmp_path, capsys):
    out = tmp_path / "r"
    rc, text, _ = run(capsys, "road", "classify", PROFILE, "--segment", "100", "-o", out)
    assert rc == 0
    table = roads.measured_road_table([PROFILE], segment_m=100.0)
    fits = pd.read_csv(out / "fits.csv")
    iri = pd.read_csv(out / "iri.csv")
    summary = json.loads((out / "classification.json").read_text())
    np.testing.assert_allclose(iri["iri_m_per_km"], table["iri_m_per_km"], rtol=1e-9)
    assert iri["partial_segment"].tolist() == table["partial_segment"].tolist()
    row = table.iloc[0]
    assert fits["gd_n0_m3"].tolist() == pytest.approx([row["gd_n0_m3"], row["gd_n0_band_free_m3"],
                                                       row["gd_n0_line_m3"], row["gd_n0_line_free_m3"]], rel=1e-9)
    assert fits["iso_class"].tolist() == [row["iso_class"], row["iso_class_band_free"], row["iso_class_line"],
                                          row["iso_class_line_free"]]
    assert summary["borderline"] == bool(row["borderline"]) and summary["iso_class"] == row["iso_class"]
    assert (out / "psd.png").stat().st_size > 10_000
    assert ("BORDERLINE" in text) == bool(row["borderline"])
    if table["partial_segment"].any():
        assert "partial segment" in text


def test_road_generate_is_the_workflows_make_road(tmp_path, capsys):
    from seatvib import vehicle
    from seatvib.workflow.steps.ride import make_road

    veh_file = ROOT / "resources/vehicles/sandero.yaml"
    rc_cfg = {"method": "harmonic", "dx_m": 0.05, "n_min_cyc_per_m": 0.01, "n_max_cyc_per_m": 10.0, "waviness": 2.0,
              "envelope_patch_m": 0.2, "margin_m": 20.0}
    sc = {"name": "C20", "road_class": "C", "speed_kmh": 20, "duration_s": 30, "seed": 7, "coherence": "coherent"}
    make_road({"vehicle": str(veh_file)}, {"road": str(tmp_path / "wf.npz")}, {"scenario": sc, "roads": rc_cfg})
    wf = np.load(tmp_path / "wf.npz")
    veh = vehicle.load_vehicle(veh_file)
    length = max(20 / 3.6 * 30 + veh.wheelbase_m + 20.0, 3.0 / 0.01)
    for name in ("road.csv", "road.npz"):
        rc, text, _ = run(capsys, "road", "generate", "--class", "C", "--length", repr(length), "--dx", "0.05",
                          "--seed", "7", "-o", tmp_path / name)
        assert rc == 0 and "class C" in text
    got = pd.read_csv(tmp_path / "road.csv")
    assert list(got.columns) == ["x_m", "z_left_m", "z_right_m"]
    for col in ("x_m", "z_left_m", "z_right_m"):
        assert np.array_equal(got[col].to_numpy(), wf[col]), col          # exact: the CSV round-trips
        assert np.array_equal(np.load(tmp_path / "road.npz")[col], wf[col]), col


def test_road_generate_help_shows_the_defaults_it_uses():
    assert cli.ROAD_GENERATE_DEFAULTS == {k: roads.ROAD_DEFAULTS[k] for k in cli.ROAD_GENERATE_DEFAULTS}


def test_road_generate_options_reach_the_generator(tmp_path, capsys):
    rc, _, _ = run(capsys, "road", "generate", "--class", "d", "--length", "400", "--dx", "0.1", "--n-max", "5",
                   "--seed", "3", "--track-width", "1.5", "--envelope", "0", "--coherence", "independent",
                   "-o", tmp_path / "r.csv")
    assert rc == 0
    got = pd.read_csv(tmp_path / "r.csv")
    x, zl, zr = roads.road_tracks("D", 400.0, 3, dx_m=0.1, n_max=5.0, track_width_m=1.5, envelope_patch_m=0.0,
                                  coherence="independent")
    assert np.array_equal(got["z_left_m"], zl) and np.array_equal(got["z_right_m"], zr)


# ----------------------------------------------------------------- fit and ride
#: a quick converged fit for the tests: few starts, no basin hopping, a short polish (the workflow's search is
#: fit.converged of config/config.yaml; these settings make a fit of one response take seconds)
SMALL_CONVERGED = {"fit": {"converged": {"n_starts": 50, "hop_rounds": 0, "max_iter": 60, "polish_top": 2,
                                         "polish_iter": 150, "slsqp_top": 1, "n_eq15_seeds": 2}}}


def _apm_only(d: Path) -> Path:
    df = pd.read_csv(BOILEAU, comment="#")
    df[["frequency_hz", "apm_kg"]].to_csv(d / "apm.csv", index=False)
    return d / "apm.csv"


@pytest.fixture(scope="module")
def apm_fit(tmp_path_factory):
    """A quick converged fit (the default method) of the APM column only, run through the CLI."""
    import yaml

    d = tmp_path_factory.mktemp("fit")
    _apm_only(d)
    (d / "small.yaml").write_text(yaml.safe_dump(SMALL_CONVERGED))
    argv = ["fit", d / "apm.csv", "--out", d / "out", "--settings", d / "small.yaml", "--starts", "6", "--seed", "5",
            "--total-mass", "62.5", "--interval-steps", "60", "-q"]
    rc = cli.main([str(a) for a in argv])
    return rc, d


@pytest.fixture(scope="module")
def apm_ga_fit(tmp_path_factory):
    """A tiny fit of the APM column only with the paper's GA (8 x 4, no polish), run through the CLI."""
    d = tmp_path_factory.mktemp("fit_ga")
    _apm_only(d)
    argv = ["fit", d / "apm.csv", "--out", d / "out", "--method", "ga", "--ga-pop", "8", "--ga-gen", "4", "--no-polish",
            "--seed", "5", "--total-mass", "62.5", "--interval-steps", "0", "-q"]
    rc = cli.main([str(a) for a in argv])
    return rc, d


@pytest.mark.parametrize("which", ["converged", "ga"])
def test_fit_on_a_subset_writes_parameters_js_and_only_its_figures(apm_fit, apm_ga_fit, which):
    from seatvib.fit import objectives, read_measured
    from seatvib.models import load_model, model_with_params_csv

    rc, d = apm_fit if which == "converged" else apm_ga_fit
    assert rc == 0
    out = d / "out"
    p = pd.read_csv(out / "parameters.csv")
    model = load_model(ROOT / "resources/models/paper_6dof.yaml")
    assert p["parameter"].tolist() == model.param_names
    assert p.loc[p["unit"] == "kg", "value"].sum() == pytest.approx(62.5, rel=1e-9)      # Eq 16, exact
    # intervals only where an ensemble was run (--interval-steps 0 for the GA run): none invented
    assert ("ci_lower" in p.columns) == (which == "converged")
    assert p["source"].str.contains("GA seed 5" if which == "ga" else "converged fit, seed 5").all()
    s = json.loads((out / "summary.json").read_text())
    assert s["method"] == which
    assert s["responses"] == ["apm"] and s["J"]["J1"] is None and s["J"]["J2"] is None
    fitted = model_with_params_csv(model, out / "parameters.csv", "fit")
    J = objectives(fitted, fitted.defaults, read_measured(d / "apm.csv"))[0]
    assert s["J"]["J3"] == pytest.approx(J[2], rel=1e-6)
    assert s["J"]["J3"] < s["J_start_model"]["J3"]
    assert (out / "apm.png").exists() and not (out / "stht.png").exists() and not (out / "dpmi.png").exists()
    assert ("intervals" in s) == (which == "converged")
    if which == "converged":
        assert sorted(s["intervals"]) == sorted(model.param_names)
        for _, row in p.iterrows():
            assert [row["ci_lower"], row["ci_upper"]] == pytest.approx(s["intervals"][row["parameter"]], rel=1e-9)
            assert row["ci_lower"] < row["ci_upper"]
        masses = p[p["unit"] == "kg"]
        assert (masses["ci_lower"] > 0).all() and (masses["ci_upper"] < 62.5).all()
    assert (out / "history.csv").exists() == (which == "ga") and (out / "convergence.csv").exists() == (which != "ga")


def test_converged_fit_writes_its_convergence_and_beats_the_tiny_ga(apm_fit, apm_ga_fit):
    _, d = apm_fit
    s = json.loads((d / "out" / "summary.json").read_text())
    conv = pd.read_csv(d / "out" / "convergence.csv")
    assert conv["objective"].tolist() == ["J3", "eq15"] and conv["response"].tolist() == ["apm", "all given"]
    assert s["converged"]["n_starts"] == 6 and s["converged"]["hop_rounds"] == 0 and s["converged"]["seed"] == 5
    assert s["converged"]["polish_iter"] == 150                                 # from --settings
    j3 = conv.set_index("objective").loc["J3"]
    assert j3["n_random_starts"] == 6 and j3["n_starts"] == 6 and 1 <= j3["n_within_1pct"] <= j3["n_feasible"] <= 6
    assert s["convergence"]["J3"]["n_within_1pct"] == j3["n_within_1pct"]
    assert j3["best"] == pytest.approx(s["J_star"]["J3"], rel=1e-9) and s["J"]["J3"] <= j3["best"] * (1 + 1e-6)
    assert s["physical_constraints"] is None and "physical_ok" not in s
    ga = json.loads((apm_ga_fit[1] / "out" / "summary.json").read_text())
    assert s["J"]["J3"] < ga["J"]["J3"]     # 6 LM starts reach a lower J3 than a GA of 8 x 4 (not a ranking claim)


def test_fit_is_reproducible_for_a_seed(apm_fit, tmp_path, capsys):
    """The same seed gives the same files, also with the local runs shared out to 2 worker processes."""
    _, d = apm_fit
    rc, _, _ = run(capsys, "fit", d / "apm.csv", "--out", tmp_path / "again", "--settings", d / "small.yaml",
                   "--starts", "6", "--seed", "5", "--total-mass", "62.5", "--interval-steps", "60", "-q",
                   "--workers", "2")
    assert rc == 0
    for f in ("parameters.csv", "convergence.csv", "summary.json"):
        assert (tmp_path / "again" / f).read_bytes() == (d / "out" / f).read_bytes(), f


def test_ga_fit_is_reproducible_for_a_seed(apm_ga_fit, tmp_path, capsys):
    _, d = apm_ga_fit
    rc, _, _ = run(capsys, "fit", d / "apm.csv", "--out", tmp_path / "again", "--method", "ga", "--ga-pop", "8",
                   "--ga-gen", "4", "--no-polish", "--seed", "5", "--total-mass", "62.5", "--interval-steps", "0", "-q")
    assert rc == 0
    assert (tmp_path / "again" / "parameters.csv").read_bytes() == (d / "out" / "parameters.csv").read_bytes()


def test_fit_with_the_physical_rules_of_a_config_meets_them(apm_fit, tmp_path, capsys):
    """--physical config/config.yaml: the body is held to fit.physical (mass ranges as fractions of the total
    mass, static sag, mode damping); physical_checks.csv lists every rule, all met, and the masses are inside."""
    import yaml

    from seatvib.fit import PhysicalConstraints, check_physical
    from seatvib.models import load_model, model_with_params_csv

    _, d = apm_fit
    rc, text, _ = run(capsys, "fit", d / "apm.csv", "--out", tmp_path / "phys", "--settings", d / "small.yaml",
                      "--starts", "6", "--seed", "5", "--total-mass", "62.5", "--physical", ROOT / "config/config.yaml",
                      "--interval-steps", "0", "-q")
    assert rc == 0 and "physical constraints: met" in text
    out = tmp_path / "phys"
    s = json.loads((out / "summary.json").read_text())
    assert s["physical_ok"] is True and s["physical_constraints"]["max_static_deflection_m"] == 0.05
    checks = pd.read_csv(out / "physical_checks.csv")
    assert checks["ok"].all() and {"static_deflection", "mass_min", "mass_max"} <= set(checks["constraint"])
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"]["physical"]
    c = PhysicalConstraints.from_config(cfg, 62.5)
    fitted = model_with_params_csv(load_model(ROOT / "resources/models/paper_6dof.yaml"), out / "parameters.csv", "f")
    assert check_physical(fitted, fitted.defaults, c)["ok"].all()            # independent of the CLI's table
    p = pd.read_csv(out / "parameters.csv").set_index("parameter")
    for name, (lo, hi) in c.mass_ranges_kg.items():                          # the bounds written are those held
        assert p.loc[name, "lower_bound"] >= lo * (1 - 1e-12) and p.loc[name, "upper_bound"] <= hi * (1 + 1e-12)
        assert lo * (1 - 1e-9) <= p.loc[name, "value"] <= hi * (1 + 1e-9)


def test_fit_defaults_are_the_workflows_settings():
    """The help says the defaults are the workflow's: the converged search of fit.converged, the GA of fit.ga."""
    import yaml

    from seatvib.fit import ConvergedSettings

    fit_cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"]
    assert ConvergedSettings.from_config(fit_cfg["converged"]) == ConvergedSettings()
    args = cli.build_parser().parse_args(["fit", "d.csv", "--out", "o", "--method", "ga"])
    ga, seed = cli._fit_settings(args)
    assert (ga.pop_size, ga.n_gen, ga.seed, ga.polish) == (fit_cfg["ga"]["pop_size"], fit_cfg["ga"]["n_gen"], 1, True)
    st, seed = cli._fit_settings(cli.build_parser().parse_args(["fit", "d.csv", "--out", "o"]))
    assert st == ConvergedSettings() and seed == 1


def test_parameters_table_writes_intervals_only_when_given(paper_model):
    from seatvib.fit import Bounds

    b = Bounds.from_config(paper_model, cli.FIT_BOUNDS)
    theta = paper_model.defaults
    plain = cli.parameters_table(paper_model, theta, b, "d.csv", 1)
    assert "ci_lower" not in plain.columns
    iv = {n: (0.9 * v, 1.1 * v) for n, v in zip(paper_model.param_names, theta)}
    with_iv = cli.parameters_table(paper_model, theta, b, "d.csv", 1, intervals=iv)
    np.testing.assert_allclose(with_iv["ci_upper"], 1.1 * theta)
    assert with_iv.set_index("parameter").loc["m6", "at_bound"] == bool(abs(theta[5] - 8.0) < 0.025)


@pytest.mark.slow
def test_ride_writes_accelerations_comfort_and_the_papers_figures(apm_fit, tmp_path, capsys):
    _, d = apm_fit
    out = tmp_path / "ride"
    rc, text, _ = run(capsys, "ride", "--road", "C", "--speed", "70", "--duration", "14", "--seed", "2",
                      "--body", d / "out" / "parameters.csv", "--exposure", "1h", "--out", out)
    assert rc == 0
    seat = pd.read_csv(out / "seat.csv")
    seg = pd.read_csv(out / "segments.csv")
    assert {"t_s", "seat_acc_m_s2", "seat_disp_m"} <= set(seat.columns)
    assert [f"m{i}_acc_m_s2" for i in range(1, 7)] == [c for c in seg.columns if c.startswith("m")]
    assert seat["t_s"].iloc[-1] == pytest.approx(14.0, abs=0.01)
    tab = pd.read_csv(out / "transmitted.csv")
    assert tab["segment"].iloc[0] == "Seat (input)" and len(tab) == 7
    ct = pd.read_csv(out / "comfort.csv")
    want = comfort.evaluate_record({"z": seat["seat_acc_m_s2"].to_numpy()}, fs_hz=200.0, settle_s=5.0,
                                   exposure_s=3600.0)
    np.testing.assert_allclose(ct["aw_m_s2"], want["aw_m_s2"], rtol=1e-6)
    for f in ("seat.png", "transmitted.png", "transmissibility.png", "comfort.png"):
        assert (out / f).stat().st_size > 10_000, f
    s = json.loads((out / "ride_summary.json").read_text())
    assert s["speed_kmh"] == 70 and s["seed"] == 2 and "parameters.csv" in s["body"]
    assert "a_v =" in text and "A(8)" in text


@pytest.mark.slow
def test_ride_is_the_workflows_ride_for_the_same_scenario(tmp_path, capsys):
    """make_road -> ride -> passenger steps of the workflow (published body) against ``seatvib ride``."""
    from seatvib.workflow.steps.ride import make_road, passenger, ride

    veh, model = str(ROOT / "resources/vehicles/sandero.yaml"), str(ROOT / "resources/models/paper_6dof.yaml")
    sc = {"name": "D40", "road_class": "D", "speed_kmh": 40, "duration_s": 14, "seed": 11, "coherence": "coherent"}
    rc_cfg = {"method": "harmonic", "dx_m": 0.05, "n_min_cyc_per_m": 0.01, "n_max_cyc_per_m": 10.0, "waviness": 2.0,
              "envelope_patch_m": 0.2, "margin_m": 20.0}
    vc = {"file": veh, "fs_out_hz": 200.0, "nonlinear": True, "occupant": "coupled"}
    pc = {"body": "published", "settle_s": 5.0, "f_min_hz": 0.5, "f_max_hz": 50.0, "nperseg": 1024,
          "min_coherence": 0.9}
    w = tmp_path / "wf"
    make_road({"vehicle": veh}, {"road": str(w / "road.npz")}, {"scenario": sc, "roads": rc_cfg})
    ride({"road": str(w / "road.npz"), "vehicle": veh, "model": model},
         {"seat": str(w / "seat.csv"), "summary": str(w / "summary.csv")},
         {"scenario": sc, "vehicle": vc, "body": "published", "settle_s": 5.0})
    outs = {k: str(w / f"{k}.{'png' if k.startswith('figure') else 'csv'}") for k in
            ("transmitted", "spectra", "transmissibility", "h1", "figure_seat", "figure_transmitted",
             "figure_transmissibility")}
    passenger({"seat": str(w / "seat.csv"), "model": model}, outs, {"passenger": pc, "scenario": sc})
    rc, _, _ = run(capsys, "ride", "--road", "D", "--speed", "40", "--duration", "14", "--seed", "11",
                   "--out", tmp_path / "cli", "-q")
    assert rc == 0
    a, b = pd.read_csv(w / "seat.csv"), pd.read_csv(tmp_path / "cli" / "seat.csv")
    assert list(a.columns) == list(b.columns)
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    ta, tb = pd.read_csv(w / "transmitted.csv"), pd.read_csv(tmp_path / "cli" / "transmitted.csv")
    common = [c for c in tb.columns if c in ta.columns]
    pd.testing.assert_frame_equal(ta[common], tb[common])
    # the workflow's passenger step reads the seat motion back from its CSV (9 digits), the CLI keeps it in memory:
    # the maxima agree to that precision; the spread of the three H1 estimates (a difference of nearly equal
    # numbers) to 1e-3 of itself
    xa = pd.read_csv(w / "transmissibility.csv").drop(columns="scenario")
    xb = pd.read_csv(tmp_path / "cli" / "transmissibility.csv")
    assert list(xa.columns) == list(xb.columns) and xa["segment"].tolist() == xb["segment"].tolist()
    for col in xa.columns[1:]:
        if not pd.api.types.is_numeric_dtype(xa[col]):
            assert xa[col].tolist() == xb[col].tolist(), col
        else:
            rtol = 1e-3 if col.startswith("max_rel_") else 1e-6
            np.testing.assert_allclose(xb[col], xa[col], rtol=rtol, err_msg=col)


@pytest.mark.slow
def test_ride_default_body_is_the_published_model_and_says_so(tmp_path, capsys):
    rc, text, _ = run(capsys, "ride", "--road", PROFILE, "--speed", "50", "--duration", "13", "--occupant", "rigid",
                      "--out", tmp_path / "r", "-q")
    assert rc == 0
    assert "published Table 2" in text and "measured profile profile_1.txt" in text
    s = json.loads((tmp_path / "r" / "ride_summary.json").read_text())
    assert s["occupant"] == "rigid" and "published Table 2" in s["body"]


# ----------------------------------------------------------------- discover, provenance, sweep
def test_discover_runs_with_the_packaged_model_from_any_directory(tmp_path, capsys, paper_model, monkeypatch):
    from seatvib.frf import body_frf

    f = pd.read_csv(BOILEAU, comment="#")["frequency_hz"].to_numpy()
    r = body_frf(paper_model, paper_model.defaults, f).magnitudes()
    noise = np.exp(0.02 * np.random.default_rng(4).standard_normal((3, f.size)))
    pd.DataFrame({"frequency_hz": f, "stht": r["stht"][0] * noise[0], "dpmi_n_s_per_m": r["dpmi"][0] * noise[1],
                  "apm_kg": r["apm"][0] * noise[2]}).to_csv(tmp_path / "data.csv", index=False)
    pd.DataFrame({"parameter": paper_model.param_names, "value": paper_model.defaults}).to_csv(tmp_path / "base.csv",
                                                                                             index=False)
    monkeypatch.chdir(tmp_path)
    rc, out, err = run(capsys, "discover", "data.csv", "--out", "disc", "--base", "base.csv",
                       "--candidates", "seat_cushion,visceral_mode")
    assert rc == 0, err
    assert json.loads((tmp_path / "disc" / "verdict.json").read_text())["mode"] == "calibrated"


def test_provenance_and_sweep_are_routed(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.csv").write_text("a\n1\n")
    rc, _, err = run(capsys, "provenance", "x.csv")
    assert rc == 1 and "no provenance record" in err
    base = {"scenarios": [{"name": "C70", "road_class": "C", "speed_kmh": 70, "duration_s": 60, "seed": 1}],
            "paper_scenarios": {"C": "C70"}}
    import yaml

    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    rc, _, err = run(capsys, "sweep", "--roads", "D", "--speeds", "40", "--base", "base.yaml", "--no-validate",
                     "-o", "sweep.yaml")
    assert rc == 0
    names = [s["name"] for s in yaml.safe_load((tmp_path / "sweep.yaml").read_text())["scenarios"]]
    assert "D_040_s1" in names


# ----------------------------------------------------------------- bad input: exit 2, named, nothing written
def _bad_files(d: Path) -> dict[str, Path]:
    files = {}
    files["no_accel"] = d / "no_accel.csv"
    files["no_accel"].write_text("time_s,accel\n0,1\n0.1,2\n")
    files["dup"] = d / "dup.csv"
    files["dup"].write_text("time_s,az,az\n0,1,1\n0.005,2,2\n0.01,1,1\n")
    files["nan"] = d / "nan.csv"
    files["nan"].write_text("time_s,az\n0,1\n0.005,\n0.01,1\n")
    t = np.arange(400) / 200.0
    t[100:] += 0.01
    files["jitter"] = d / "jitter.csv"
    pd.DataFrame({"time_s": t, "az": np.sin(t)}).to_csv(files["jitter"], index=False)
    files["both_names"] = d / "both.csv"
    files["both_names"].write_text("time_s,az,az_m_s2\n0,1,1\n0.005,2,2\n")
    files["header_only"] = d / "header.csv"
    files["header_only"].write_text("frequency_hz,apm_kg\n")
    files["two_rows"] = d / "two.csv"
    files["two_rows"].write_text("frequency_hz,apm_kg\n1,60\n2,62\n")
    files["conflict"] = d / "conflict.csv"
    files["conflict"].write_text("frequency_hz,apm,apm_kg\n1,60,60\n2,62,62\n3,70,70\n")
    files["binary"] = d / "binary.csv"
    files["binary"].write_bytes(b"\x00\xff\xfe\x81" * 50)
    files["short_profile"] = d / "short.txt"
    files["short_profile"].write_text("\n".join(f"{0.25 * i} {0.001 * i}" for i in range(20)))
    files["body_unknown"] = d / "body_unknown.csv"
    files["body_unknown"].write_text("parameter,value\nm1,5\nk99,1\n")
    files["bounds_bad"] = d / "bounds.yaml"
    files["bounds_bad"].write_text("mass_kg: [10, 1]\n")
    files["vehicle_bad"] = d / "veh.yaml"
    files["vehicle_bad"].write_text("name: x\nparameters: {}\n")
    files["base"] = d / "base.yaml"
    files["base"].write_text("scenarios: []\n")
    files["settings_bad"] = d / "settings.yaml"
    files["settings_bad"].write_text("fit:\n  converged:\n    n_start: 5\n")
    files["physical_bad"] = d / "physical.yaml"
    files["physical_bad"].write_text("max_sag_m: 0.05\n")
    files["rec"] = d / "rec.csv"
    write_record(files["rec"], seconds=5.0)
    return files


BAD = [
    # (id, argv with {name} placeholders for the files above, words the message must contain)
    ("comfort missing file", ["comfort", "{dir}/nope.csv"], ["nope.csv", "not found"]),
    ("comfort no accel column", ["comfort", "{no_accel}"], ["no_accel.csv", "ax, ay, az", "accel"]),
    ("comfort duplicate column", ["comfort", "{dup}"], ["dup.csv", "duplicate", "az"]),
    ("comfort NaN", ["comfort", "{nan}"], ["nan.csv", "'az'", "row"]),
    ("comfort non-uniform time", ["comfort", "{jitter}"], ["jitter.csv", "'time_s'", "uniform"]),
    ("comfort two names for one axis", ["comfort", "{both_names}"], ["both.csv", "az_m_s2"]),
    ("comfort --fs with time_s", ["comfort", "{rec}", "--fs", "100"], ["--fs", "time_s"]),
    ("comfort --fs negative", ["comfort", "{rec}", "--fs", "-1"], ["--fs", "positive"]),
    ("comfort --exposure bad", ["comfort", "{rec}", "--exposure", "forever"], ["--exposure"]),
    ("comfort --exposure > 24 h", ["comfort", "{rec}", "--exposure", "30h"], ["--exposure", "24 h"]),
    ("comfort --settle too long", ["comfort", "{rec}", "--settle", "10"], ["--settle", "rec.csv"]),
    ("comfort --tau nan", ["comfort", "{rec}", "--tau", "nan"], ["--tau"]),
    ("comfort --location", ["comfort", "{rec}", "--location", "car"], ["--location", "car"]),
    ("comfort --fail-above alone", ["comfort", "{rec}", "--fail-above", "action"], ["--fail-above", "--exposure"]),
    ("comfort unreadable binary", ["comfort", "{binary}"], ["binary.csv"]),
    ("comfort directory", ["comfort", "{dir}"], ["not a file"]),
    ("road classify missing", ["road", "classify", "{dir}/nope.txt"], ["nope.txt", "not found"]),
    ("road classify too short", ["road", "classify", "{short_profile}"], ["short.txt"]),
    ("road classify --segment 0", ["road", "classify", "{short_profile}", "--segment", "0"], ["--segment"]),
    ("road generate unknown class", ["road", "generate", "--class", "Q", "-o", "{dir}/r.csv"], ["--class", "'Q'"]),
    ("road generate --length -5", ["road", "generate", "--class", "C", "--length", "-5", "-o", "{dir}/r.csv"],
     ["--length", "-5"]),
    ("road generate too short", ["road", "generate", "--class", "C", "--length", "100", "-o", "{dir}/r.csv"],
     ["--length", "--n-min"]),
    ("road generate dx vs n_max", ["road", "generate", "--class", "C", "--dx", "0.2", "-o", "{dir}/r.csv"],
     ["--dx", "--n-max"]),
    ("road generate --seed -1", ["road", "generate", "--class", "C", "--seed", "-1", "-o", "{dir}/r.csv"], ["--seed"]),
    ("road generate bad suffix", ["road", "generate", "--class", "C", "-o", "{dir}/r.txt"], ["-o", ".csv"]),
    ("road generate no class", ["road", "generate", "-o", "{dir}/r.csv"], ["--class"]),
    ("fit missing file", ["fit", "{dir}/nope.csv", "--out", "{dir}/o"], ["nope.csv", "not found"]),
    ("fit missing column", ["fit", "{rec}", "--out", "{dir}/o"], ["rec.csv", "frequency_hz"]),
    ("fit header only", ["fit", "{header_only}", "--out", "{dir}/o"], ["header.csv", "at least"]),
    ("fit two rows", ["fit", "{two_rows}", "--out", "{dir}/o"], ["two.csv", "at least 3"]),
    ("fit conflicting columns", ["fit", "{conflict}", "--out", "{dir}/o"], ["conflict.csv", "'apm'", "'apm_kg'"]),
    ("fit --ga-pop 1", ["fit", "{conflict}", "--out", "{dir}/o", "--ga-pop", "1"], ["--ga-pop", ">= 2"]),
    ("fit --ga-gen 0", ["fit", "{conflict}", "--out", "{dir}/o", "--ga-gen", "0"], ["--ga-gen"]),
    ("fit --total-mass unreachable", ["fit", str(BOILEAU), "--out", "{dir}/o", "--total-mass", "300"],
     ["--total-mass", "bounds"]),
    ("fit --bounds inverted", ["fit", str(BOILEAU), "--out", "{dir}/o", "--bounds", "{bounds_bad}"],
     ["bounds.yaml", "mass_kg"]),
    ("fit --model missing", ["fit", str(BOILEAU), "--out", "{dir}/o", "--model", "{dir}/m.yaml"], ["m.yaml"]),
    ("fit --out is a file", ["fit", str(BOILEAU), "--out", "{rec}"], ["--out", "not a directory"]),
    ("fit --method unknown", ["fit", str(BOILEAU), "--out", "{dir}/o", "--method", "de"], ["--method", "'de'"]),
    ("fit GA option with converged", ["fit", str(BOILEAU), "--out", "{dir}/o", "--ga-pop", "8"],
     ["--ga-pop", "--method ga"]),
    ("fit --no-polish with converged", ["fit", str(BOILEAU), "--out", "{dir}/o", "--no-polish"],
     ["--no-polish", "--method ga"]),
    ("fit --starts with ga", ["fit", str(BOILEAU), "--out", "{dir}/o", "--method", "ga", "--starts", "5"],
     ["--starts", "--method converged"]),
    ("fit --physical with ga", ["fit", str(BOILEAU), "--out", "{dir}/o", "--method", "ga", "--physical", "{base}"],
     ["--physical", "--method converged"]),
    ("fit --starts 0", ["fit", str(BOILEAU), "--out", "{dir}/o", "--starts", "0"], ["--starts", ">= 1"]),
    ("fit --workers 0", ["fit", str(BOILEAU), "--out", "{dir}/o", "--workers", "0"], ["--workers", ">= 1"]),
    ("fit --workers with ga", ["fit", str(BOILEAU), "--out", "{dir}/o", "--method", "ga", "--workers", "2"],
     ["--workers", "--method converged"]),
    ("fit --hop-rounds -1", ["fit", str(BOILEAU), "--out", "{dir}/o", "--hop-rounds", "-1"], ["--hop-rounds"]),
    ("fit --settings unknown key", ["fit", str(BOILEAU), "--out", "{dir}/o", "--settings", "{settings_bad}"],
     ["settings.yaml", "fit.converged", "n_start"]),
    ("fit --physical unknown key", ["fit", str(BOILEAU), "--out", "{dir}/o", "--physical", "{physical_bad}"],
     ["physical.yaml", "fit.physical", "max_sag_m"]),
    ("fit --physical without fit.physical", ["fit", str(BOILEAU), "--out", "{dir}/o", "--physical", "{base}"],
     ["base.yaml", "fit.physical"]),
    ("fit --physical for another model", ["fit", str(BOILEAU), "--out", "{dir}/o", "--model", str(WAN),
                                          "--physical", str(ROOT / "config/config.yaml")],
     ["--physical", "m5", "wan_schimmels_4dof"]),
    ("ride unknown road", ["ride", "--road", "Q", "--speed", "70", "--out", "{dir}/o"], ["--road", "'Q'"]),
    ("ride --speed 0", ["ride", "--road", "C", "--speed", "0", "--out", "{dir}/o"], ["--speed"]),
    ("ride --speed 900", ["ride", "--road", "C", "--speed", "900", "--out", "{dir}/o"], ["--speed", "250"]),
    ("ride --duration short", ["ride", "--road", "C", "--speed", "70", "--duration", "5", "--out", "{dir}/o"],
     ["--duration", "--settle"]),
    ("ride --body unknown param", ["ride", "--road", "C", "--speed", "70", "--body", "{body_unknown}", "--out",
                                   "{dir}/o"], ["body_unknown.csv", "k99"]),
    ("ride --vehicle bad", ["ride", "--road", "C", "--speed", "70", "--vehicle", "{vehicle_bad}", "--out", "{dir}/o"],
     ["veh.yaml"]),
    ("ride profile too short", ["ride", "--road", str(PROFILE), "--speed", "100", "--out", "{dir}/o"],
     ["--duration", "profile_1.txt"]),
    ("discover --ga-gen 0", ["discover", "{conflict}", "--out", "{dir}/o", "--ga-gen", "0"], ["--ga-gen"]),
    ("discover --ga-pop 1", ["discover", "{conflict}", "--out", "{dir}/o", "--ga-pop=1"], ["--ga-pop"]),
    ("discover --candidates ''", ["discover", "{conflict}", "--out", "{dir}/o", "--candidates", ""], ["--candidates"]),
    ("discover missing file", ["discover", "{dir}/nope.csv", "--out", "{dir}/o"], ["nope.csv"]),
    ("sweep --base not a mapping", ["sweep", "--roads", "C", "--speeds", "20", "--base", "{rec}"], ["--base", "rec.csv"]),
    ("sweep unknown class", ["sweep", "--roads", "Q", "--speeds", "20", "--base", "{base}", "--no-validate"],
     ["road_class", "'Q'"]),
    ("sweep bad seeds", ["sweep", "--roads", "C", "--speeds", "20", "--seeds", "x", "--base", "{base}"], ["seeds", "'x'"]),
    ("unknown verb", ["frobnicate"], ["frobnicate"]),
    ("unknown option", ["comfort", "{rec}", "--bogus"], ["--bogus"]),
]


@pytest.mark.parametrize("argv,words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_exits_2_with_a_named_message_and_writes_nothing(tmp_path, capsys, argv, words):
    files = _bad_files(tmp_path)
    before = set(tmp_path.rglob("*"))
    argv = [a.format(dir=tmp_path, **files) for a in argv]
    rc, out, err = run(capsys, *argv)
    assert rc == 2, (out, err)
    last = err.strip().splitlines()[-1]
    assert last.startswith("seatvib"), err
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert set(tmp_path.rglob("*")) == before, "bad input wrote something"


# ----------------------------------------------------------------- progress bar
def test_progress_bar_only_on_a_terminal_and_not_with_quiet(monkeypatch):
    import io

    class TTY(io.StringIO):
        def isatty(self):
            return True

    fake = TTY()
    monkeypatch.setattr(sys, "stderr", fake)
    with cli._Progress("seatvib test", ["a", "b"], quiet=False) as bar:
        bar.step("a")
        bar.step("b")
    assert "seatvib test" in fake.getvalue()
    fake2 = TTY()
    monkeypatch.setattr(sys, "stderr", fake2)
    with cli._Progress("seatvib test", ["a"], quiet=True) as bar:
        bar.step("a")
    assert fake2.getvalue() == ""
    plain = io.StringIO()          # not a terminal (a log file, a pipe)
    monkeypatch.setattr(sys, "stderr", plain)
    with cli._Progress("seatvib test", ["a"], quiet=False) as bar:
        bar.step("a")
    assert plain.getvalue() == ""


@pytest.mark.parametrize("text,seconds", [("14400", 14400.0), ("4h", 14400.0), ("240min", 14400.0), ("90 s", 90.0)])
def test_duration_option_units(text, seconds):
    assert math.isclose(cli.duration(text), seconds)


def test_fit_help_defaults_are_the_settings_defaults():
    """The help text's search defaults are ConvergedSettings' own."""
    from seatvib.fit import ConvergedSettings

    p = cli.build_parser()
    sub = next(a for a in p._actions if a.__class__.__name__ == "_SubParsersAction").choices["fit"]
    text = " ".join(sub.format_help().split())
    assert f"default {ConvergedSettings.n_starts})" in text
    assert f"at most {ConvergedSettings.hop_rounds} basin-hopping rounds" in text
    assert f"(default {ConvergedSettings.hop_rounds};" in text
