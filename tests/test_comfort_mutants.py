"""comfort: contracts the standard-based tests of test_comfort*.py leave open -- the IIR design from a
cold cache, the messages of the input checks, the clause 6.3 ratios of signals with closed-form
values, the empty and not-assessed cells of evaluate_record, weighted_record, the table readers'
details and the provenance of the weighting parameters.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import signal

from seatvib import comfort as cm
from seatvib.io import DataError


@pytest.fixture
def cold():
    """The IIR designs and FFT weights are cached per process: compute them afresh."""
    cm._sos_cached.cache_clear()
    cm._fft_weights.cache_clear()
    yield
    cm._sos_cached.cache_clear()
    cm._fft_weights.cache_clear()


# ----------------------------------------------------------------- designs, from a cold cache
@pytest.mark.parametrize("weighting, fs, f_hi, tol", [("Wk", 400.0, 100.0, 0.01), ("Wd", 200.0, 60.0, 0.03),
                                                       ("Wf", 20.0, 4.0, 0.005)])
def test_iir_design_from_a_cold_cache_meets_the_documented_error(cold, weighting, fs, f_hi, tol):
    f = np.geomspace(0.05 if weighting != "Wf" else 0.01, f_hi, 300)
    sos = cm.weighting_sos(fs, weighting)
    _, h = signal.sosfreqz(sos, worN=f, fs=fs)
    ref = cm.weighting_response(f, weighting)
    assert np.max(np.abs(h - ref) / np.abs(ref)) <= tol


def test_fft_weighting_of_a_sine_from_a_cold_cache(cold):
    """A steady sine at f comes out scaled by |W(f)| (r.m.s. over whole periods after settling)."""
    fs, f0 = 512.0, 8.0
    t = np.arange(int(40 * fs)) / fs
    aw = cm.weight_signal(np.sin(2 * np.pi * f0 * t), fs, weighting="Wd")
    tail = aw[int(20 * fs):]
    assert np.sqrt(np.mean(tail**2)) == pytest.approx(abs(cm.weighting_response(f0, "Wd")) / math.sqrt(2), rel=1e-4)


# ----------------------------------------------------------------- messages of the checks
def test_signal_and_value_checks_name_the_argument():
    with pytest.raises(ValueError, match=r"^aw_m_s2 must be a numeric array; got list$"):
        cm.weighted_rms(["a", "b"])
    with pytest.raises(ValueError, match=r"^aw_m_s2 must be a numeric array; got str$"):
        cm.weighted_rms("abc")
    with pytest.raises(ValueError, match=r"^aw_m_s2 contains 2 non-finite value\(s\) \(NaN or inf\); expected "
                                         r"finite m/s\^2 samples$"):
        cm.running_rms([1.0, np.nan, np.inf, 0.0], 1.0, tau_s=1.0)
    with pytest.raises(ValueError, match=r"^x contains 1 non-finite"):
        cm.third_octave_spectrum([1.0, np.nan, 0.0], 10.0)
    with pytest.raises(ValueError, match=r"^aw_m_s2 must be numeric; got 'abc'$"):
        cm.comfort_reaction("abc")
    with pytest.raises(ValueError, match=r"^aw_m_s2 is empty$"):
        cm.comfort_reaction([])
    with pytest.raises(ValueError, match=r"^vdv_m_s175 is empty$"):
        cm.vdv_for_exposure([], 1.0, 2.0)
    with pytest.raises(ValueError):
        cm.vdv_for_exposure(1.0, "one hour", 2.0)
    for bad in (0.0, -5.0):
        with pytest.raises(ValueError, match=r"^exposure_s must be a positive finite duration in s; got"):
            cm.vdv_for_exposure(1.0, 1.0, bad)
    with pytest.raises(ValueError, match=r"^freq_hz must be finite and >= 0 Hz$"):
        cm.wk_response(-1.0)
    with pytest.raises(ValueError):
        cm.weighting_response("abc", "Wd")
    with pytest.raises(ValueError, match=r"^f_lo_hz: expected a positive finite number in Hz, got -1$"):
        cm.third_octave_spectrum(np.ones(100), 100.0, f_lo_hz=-1)
    with pytest.raises(ValueError, match=r"^tau_s: expected a positive duration in s, got -1$"):
        cm.mtvv(np.ones(100), 100.0, tau_s=-1)
    with pytest.raises(ValueError, match=r"^tau_s=2 s \(200 samples\) is longer than the record \(100 samples = 1 s\); "
                                         r"MTVV needs at least one full integration window$"):
        cm.mtvv(np.ones(100), 100.0, tau_s=2)


@pytest.mark.parametrize("weighting, fs, why", [
    ("Wk", 100.0, "the 100 Hz band-limiting low-pass and the 80 Hz ISO range do not fit below Nyquist"),
    ("Wd", 199.0, "the 100 Hz band-limiting low-pass and the 80 Hz ISO range do not fit below Nyquist"),
    ("Wf", 5.0, "the weighting's range does not fit below Nyquist"),
])
def test_iir_below_its_sampling_limit_says_why(weighting, fs, why):
    lo = cm.MIN_IIR_FS_BY_WEIGHTING[weighting]
    with pytest.raises(ValueError) as info:
        cm.weighting_sos(fs, weighting)
    assert str(info.value) == (f"fs_hz={fs:g} Hz is below {lo:g} Hz, where the IIR {weighting} design is not valid "
                               f"({why}); use weight_signal(..., method='fft')")


# ----------------------------------------------------------------- clause 6.3 ratios, closed forms
def test_ratios_of_a_periodic_impulse_train():
    """One unit impulse every 0.1 s at 1 kHz for 10 s: a_w = sqrt(1/100) = 0.1, crest factor 10,
    every 1 s window holds 10 impulses so MTVV = a_w (ratio 1), VDV = (100 / 1000)^(1/4) so
    VDV / (a_w T^(1/4)) = 0.1^(1/4) / (0.1 * 10^(1/4)) = 10^(1/2) > 1.75: the basic method is not
    sufficient although the MTVV ratio is fine."""
    fs = 1000.0
    a = np.zeros(10_000)
    a[50::100] = 1.0
    r = cm.evaluation_ratios(a, fs)
    assert r["crest_factor"] == pytest.approx(10.0, rel=1e-12)
    assert r["mtvv_ratio"] == pytest.approx(1.0, rel=1e-12)
    assert r["vdv_ratio"] == pytest.approx(math.sqrt(10.0), rel=1e-12)
    assert r["basic_method_sufficient"] is False


def test_ratios_are_per_row_of_a_2d_input():
    fs = 1000.0
    sine = np.sin(2 * np.pi * 5.0 * np.arange(4000) / fs)
    spiky = np.zeros(4000)
    spiky[10::200] = 3.0
    r = cm.evaluation_ratios(np.vstack([sine, spiky]), fs)
    assert r["crest_factor"][0] == pytest.approx(math.sqrt(2), rel=1e-6)
    assert r["crest_factor"][1] == pytest.approx(math.sqrt(200.0), rel=1e-12)   # peak 3, rms 3 / sqrt(200)


def test_metrics_of_a_zero_record_are_nan_ratios():
    m = cm.comfort_metrics(np.zeros(2000), 200.0)
    assert m["aw_m_s2"] == 0.0 and m["comfort_reaction"] == "not uncomfortable"
    for key in ("crest_factor", "mtvv_ratio", "vdv_ratio"):
        assert isinstance(m[key], float) and math.isnan(m[key]), key
    assert m["basic_method_sufficient"] is False
    assert set(m) == {"aw_m_s2", "crest_factor", "mtvv_m_s2", "vdv_m_s175", "comfort_reaction", "mtvv_ratio",
                      "vdv_ratio", "basic_method_sufficient", "duration_s"}
    m2 = cm.comfort_metrics(np.zeros((2, 2000)), 200.0)
    assert m2["vdv_ratio"].dtype == np.float64 and np.all(np.isnan(m2["vdv_ratio"]))


def test_running_rms_integrates_over_one_second_by_default():
    fs = 50.0
    out = cm.running_rms(np.ones(200), fs)
    assert out.shape == (200 - 50 + 1,)
    np.testing.assert_allclose(out, 1.0)


# ----------------------------------------------------------------- health zone and warnings
def test_health_zone_is_a_str_for_scalar_input_and_an_array_otherwise():
    z = cm.health_zone(0.3, 8 * 3600.0)
    assert type(z) is str and z == "below caution zone"
    za = cm.health_zone([0.3, 0.6, 1.0], 8 * 3600.0)
    assert isinstance(za, np.ndarray) and list(za) == list(cm.HEALTH_LABELS)


def test_caution_zone_warns_outside_the_figure_range():
    with pytest.warns(UserWarning, match=r"^exposure_s outside 10 min - 24 h, the range of ISO 2631-1 Figure B.1; "
                                         r"the caution zone is extrapolated$"):
        cm.health_caution_zone(300.0)


# ----------------------------------------------------------------- evaluate_record and weighted_record
def _record(n=4000, fs=200.0, seed=3, axes=("x", "y", "z")):
    rng = np.random.default_rng(seed)
    return {ax: rng.normal(0.0, s, n) for ax, s in zip(axes, (0.3, 0.2, 0.5, 0.1, 0.1, 0.1))}, fs


def test_record_cells_left_empty_without_an_exposure():
    acc, fs = _record()
    df = cm.evaluate_record(acc, fs)
    axes = df[df["axis"] != "combined"]
    assert list(axes["health_zone"]) == ["", "", ""]            # health columns empty: no exposure given
    assert list(axes["dominant_axis"]) == ["", "", ""]
    assert axes["exposure_s"].isna().all()
    comb = df[df["axis"] == "combined"].iloc[0]
    assert comb["purpose"] == "vibration total value" and comb["dominant_axis"] == "z"
    df2 = cm.evaluate_record(acc, fs, exposure_s=3600.0)
    assert (df2["exposure_s"] == 3600.0).all()


def test_record_exposure_check_and_the_figure_range_warning():
    acc, fs = _record()
    with pytest.raises(ValueError, match=r"^exposure_s: expected a positive duration in s, got -1$"):
        cm.evaluate_record(acc, fs, exposure_s=-1)
    with pytest.warns(UserWarning, match="the caution zone is extrapolated"):
        cm.evaluate_record(acc, fs, exposure_s=86400.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cm.evaluate_record(acc, fs, exposure_s=86400.0)          # the figure's end is inside its range


def test_rotational_axes_fill_the_rad_columns_and_a_zero_axis_leaves_the_flags_empty():
    rng = np.random.default_rng(4)
    fs = 200.0
    acc = {"z": rng.normal(0, 0.5, 4000), "rx": rng.normal(0, 0.2, 4000), "x": np.zeros(4000)}
    df = cm.evaluate_record(acc, fs).set_index("axis")
    rx = df.loc["rx"]
    aw = cm.weight_signal(acc["rx"], fs, weighting="We")
    assert rx["aw_rad_s2"] == pytest.approx(np.sqrt(np.mean(aw**2)), rel=1e-12)
    assert rx["mtvv_rad_s2"] == pytest.approx(cm.mtvv(aw, fs), rel=1e-12)
    assert rx["vdv_rad_s175"] == pytest.approx(cm.vdv(aw, fs), rel=1e-12)
    assert math.isnan(rx["aw_m_s2"]) and math.isnan(rx["mtvv_m_s2"]) and math.isnan(rx["vdv_m_s175"])
    x = df.loc["x"]
    assert x["aw_m_s2"] == 0.0
    for col in ("crest_factor_exceeded", "mtvv_ratio_exceeded", "vdv_ratio_exceeded", "basic_method_sufficient"):
        assert x[col] is pd.NA, col


def test_motion_sickness_row_uses_the_chosen_method():
    rng = np.random.default_rng(5)
    fs = 200.0
    z = rng.normal(0, 0.5, 4000)
    df = cm.evaluate_record({"z": z}, fs, motion_sickness=True, method="iir")
    wf = df[df["weighting"] == "Wf"].iloc[0]
    a = cm.weight_signal(z, fs, method="iir", weighting="Wf")
    assert wf["aw_m_s2"] == pytest.approx(np.sqrt(np.mean(a**2)), rel=1e-12)
    assert wf["msdv_m_s15"] == pytest.approx(np.sqrt(np.sum(a**2) / fs), rel=1e-12)


def test_weighted_record_weights_each_axis_with_its_iso_weighting():
    acc, fs = _record(axes=("z", "x", "y"))
    out = cm.weighted_record(acc, fs)
    assert list(out) == [("x", "Wd"), ("y", "Wd"), ("z", "Wk")]          # record order, seat weightings
    for (ax, w), a in out.items():
        np.testing.assert_array_equal(a, cm.weight_signal(acc[ax], fs, weighting=w))
    t = np.arange(4000) / fs
    out2 = cm.weighted_record(acc, t_s=t, weightings={"x": "Wk"}, motion_sickness=True, method="iir")
    assert list(out2) == [("x", "Wk"), ("y", "Wd"), ("z", "Wk"), ("z", "Wf")]
    np.testing.assert_allclose(out2[("x", "Wk")], cm.weight_signal(acc["x"], fs, method="iir", weighting="Wk"),
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out2[("z", "Wf")], cm.weight_signal(acc["z"], fs, method="iir", weighting="Wf"),
                               rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match=r"^motion_sickness: the Wf evaluation needs the z axis in the record$"):
        cm.weighted_record({"x": acc["x"]}, fs, motion_sickness=True)
    back = cm.weighted_record({"x": acc["x"]}, fs, location="backrest")
    assert list(back) == [("x", "Wc")]


def test_sample_times_are_checked():
    z = np.ones(10)
    with pytest.raises(ValueError, match=r"^t_s must be a numeric array of sample times in s$"):
        cm.evaluate_record({"z": z}, t_s="abc")
    with pytest.raises(ValueError, match=r"^t_s must be uniformly increasing \(s\)"):
        cm.weighted_record({"z": z}, t_s=np.zeros(10))


def test_overall_total_value_message():
    with pytest.raises(ValueError, match=r"^tables: each table must be an evaluate_record table with one "
                                         r"'combined' row$"):
        cm.overall_vibration_total_value([pd.DataFrame({"axis": ["z"]})])


# ----------------------------------------------------------------- third-octave attributes
def test_third_octave_attributes_are_parseval_consistent():
    """A sine at a band centre: variance A^2/2; weighted mean square A^2/2 |W(f)|^2."""
    fs, n, f0 = 100.0, 4000, 10.0 ** (10 / 10)           # band 10: 10 Hz, whole periods in the record
    x = 0.7 * np.sin(2 * np.pi * f0 * np.arange(n) / fs)
    df = cm.third_octave_spectrum(x, fs, weighting="Wk")
    assert df.attrs["variance"] == pytest.approx(0.7**2 / 2, rel=1e-10)
    assert df.attrs["weighted_ms_total"] == pytest.approx(0.7**2 / 2 * abs(cm.wk_response(f0)) ** 2, rel=1e-10)


# ----------------------------------------------------------------- table readers
def test_weighting_table_reader_details(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("weighting, table, nominal_frequency_hz, factor_x1000, note\n"
                 "Wk, 3, 1, 482, a note\n"
                 "Wd, 4, 2, 890.5, \n", encoding="utf-8")
    df = cm.read_weighting_table(p)
    assert list(df["weighting"]) == ["Wk", "Wd"]                 # blanks after the commas are skipped
    assert list(df["note"]) == ["a note", ""]
    np.testing.assert_allclose(df["print_half_unit"], [0.5e-3, 0.05e-3])
    p.write_text("weighting,nominal_frequency_hz,factor_x1000\nWk,1,482\nWz,2,500\n", encoding="utf-8")
    with pytest.raises(DataError, match=r"column 'weighting' has unknown weightings in data rows \[2\]; "
                                        r"expected one of Wk, Wd, Wc, We, Wf$"):
        cm.read_weighting_table(p)


def test_wk_table_rejects_a_zero_frequency(tmp_path):
    p = tmp_path / "wk.csv"
    p.write_text("nominal_frequency_hz,wk_factor_x1000\n0,100\n1,482\n", encoding="utf-8")
    with pytest.raises(DataError, match=r"column 'nominal_frequency_hz' must be > 0"):
        cm.read_wk_table(p)


# ----------------------------------------------------------------- parameter provenance
ROLES = {"f1_hz": "high-pass corner)", "f2_hz": "low-pass corner)", "f3_hz": "numerator; inf = no zero)",
         "f4_hz": "denominator)", "f5_hz": "numerator; inf = no step)", "f6_hz": "denominator; inf = no step)",
         "k": "(gain constant K)"}


def test_weighting_parameter_sets_have_units_sources_and_roles():
    """Every parameter set has Wk's parameter names, Hz for corners and 1 for Q and K, a published source
    and, for the corners and the gain, its role (with the meaning of inf)."""
    built = cm._params(0.4, 100.0, 2.0, 2.0, 0.63, math.inf, 1.0, math.inf, 1.0)
    assert list(built) == list(cm.WK_PARAMETERS)
    assert built["q1"][0] == built["q2"][0] == 1 / math.sqrt(2)
    for name, (value, unit, source) in built.items():
        assert unit == ("Hz" if name.endswith("_hz") else "1"), name
        assert source.startswith("published: ISO 2631-1:1997 Table A.2") or source.startswith("published: ISO 8041")
        if name in ROLES:
            assert source.endswith(ROLES[name]), name
    assert built["k"][2].startswith("published: ISO 8041")


# ----------------------------------------------------------------- seeded sample (seed 2)
def test_a_single_sample_is_a_signal():
    assert cm.weighted_rms([3.0]) == 3.0
    assert cm.weighted_rms(np.array([[3.0], [-4.0]])).tolist() == [3.0, 4.0]


def test_axis_out_of_range_is_named_for_every_metric():
    a = np.ones((5, 3))
    for fn in (cm.weighted_rms, lambda x, axis: cm.evaluation_ratios(x, 10.0, tau_s=0.1, axis=axis),
               lambda x, axis: cm.vdv(x, 10.0, axis=axis)):
        with pytest.raises(ValueError, match=r"^axis=2 is out of range for aw_m_s2 with shape \(5, 3\)$"):
            fn(a, axis=2)
    with pytest.raises(ValueError, match=r"^aw_m_s2 must be a numeric array; got list$"):
        cm.vdv(["a", "b"], 10.0)


def test_crest_factor_of_exactly_nine_is_within_the_limit():
    """A record of crest factor 9.0 exactly (r.m.s. 1, one peak of 9) passes the basic-method check."""
    n = 2000
    a = np.ones(n)
    a[1::2] = -1.0
    a[np.arange(0, n, 25)[:80]] = 0.0         # 80 zeros make room for the peak's 81 in the mean square
    a[1001] = 9.0
    assert np.mean(a * a) == 1.0
    r = cm.evaluation_ratios(a, 100.0)
    assert r["crest_factor"] == 9.0
    assert r["mtvv_ratio"] <= cm.MTVV_RATIO_LIMIT and r["vdv_ratio"] <= cm.VDV_RATIO_LIMIT
    assert bool(r["basic_method_sufficient"]) is True


def test_record_messages():
    acc, fs = _record(n=400, fs=100.0, axes=("x", "z"))
    bad = dict(acc, z=np.where(np.arange(400) == 7, np.nan, acc["z"]))
    with pytest.raises(ValueError, match=r"^accel\['z'\] contains 1 non-finite value"):
        cm.evaluate_record(bad, fs_hz=fs)
    with pytest.raises(ValueError) as e:
        cm.evaluate_record(acc, fs_hz=fs, weightings={"y": "Wk"})
    assert str(e.value) == "weightings: axis 'y' is not in the record (axes x, z)"
    with pytest.raises(ValueError) as e:
        cm.evaluate_record({"x": acc["x"]}, fs_hz=fs, motion_sickness=True)
    assert str(e.value) == "motion_sickness: the Wf evaluation needs the z axis in the record"
    with pytest.raises(ValueError) as e:
        cm.evaluate_record(acc, fs_hz=fs, settle_s=3.5)
    assert str(e.value) == "settle_s=3.5 s leaves 0.5 s, shorter than the MTVV window tau_s=1 s"
    with pytest.raises(ValueError, match=r"^settle_s must be >= 0 and shorter than the record \(4 s\); got 4.0$"):
        cm.evaluate_record(acc, fs_hz=fs, settle_s=4.0)                 # exactly the record length


def test_motion_sickness_row_carries_the_exposure_and_no_health_zone():
    acc, fs = _record(n=2000, fs=200.0, axes=("x", "y", "z"))
    df = cm.evaluate_record(acc, fs_hz=fs, exposure_s=3600.0, motion_sickness=True)
    row = df[df["purpose"] == "motion sickness"].iloc[0]
    assert row["exposure_s"] == 3600.0
    assert row["health_zone"] == "not assessed" and row["comfort_reaction"] == "not assessed"
    assert row["msdv_exposure_m_s15"] == pytest.approx(row["msdv_m_s15"] * math.sqrt(3600.0 / 10.0), rel=1e-12)


def test_crest_factor_of_a_zero_record_message():
    with pytest.raises(ValueError) as e:
        cm.crest_factor(np.zeros(10))
    assert str(e.value) == "aw_m_s2 is identically zero along the time axis; crest factor is undefined"


def test_default_weighting_is_wk(cold):
    assert cm.fft_pad_s() == cm.fft_pad_s("Wk") == cm.FFT_PAD_S
    z, p, k = cm.weighting_analog_zpk()
    z2, p2, k2 = cm.weighting_analog_zpk("Wk")
    np.testing.assert_array_equal(z, z2)
    np.testing.assert_array_equal(p, p2)
    assert k == k2
    np.testing.assert_array_equal(cm.weighting_sos(400.0), cm.weighting_sos(400.0, "Wk"))


def test_caution_zone_accepts_exactly_24_hours_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cm.health_caution_zone(86400.0)
    with pytest.warns(UserWarning, match="outside 10 min - 24 h"):
        cm.health_caution_zone(86400.5)


def test_health_zone_vdv_message_and_python_str_elements():
    with pytest.raises(ValueError, match=r"^vdv must be >= 0; got a negative value$"):
        cm.health_zone(0.3, 3600.0, vdv=-1.0)
    za = cm.health_zone([0.3, 0.6, 1.0], 8 * 3600.0)
    assert za.dtype == object and all(type(s) is str for s in za)


def test_table_readers_derive_exact_frequency_and_factor(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("weighting,nominal_frequency_hz,factor_x1000\nWk,1,482\nWd,2,890.5\nWf,0.16,1006\n",
                 encoding="utf-8")
    df = cm.read_weighting_table(p)
    np.testing.assert_allclose(df["exact_frequency_hz"], [1.0, 10 ** 0.3, 10 ** -0.8], rtol=1e-14)
    np.testing.assert_allclose(df["factor"], [0.482, 0.8905, 1.006], rtol=1e-14)
    q = tmp_path / "wk.csv"
    q.write_text("nominal_frequency_hz,wk_factor_x1000\n1,482\n2,531\n", encoding="utf-8")
    wk = cm.read_wk_table(q)
    np.testing.assert_allclose(wk["wk_factor"], [0.482, 0.531], rtol=1e-14)
    q.write_text("nominal_frequency_hz,factor\n1,482\n2,531\n", encoding="utf-8")
    with pytest.raises(DataError, match=r"missing column 'wk_factor_x1000'"):
        cm.read_wk_table(q)


def test_third_octave_spectrum_defaults_and_checks():
    fs = 100.0
    x = np.random.default_rng(1).normal(size=4000)
    df = cm.third_octave_spectrum(x, fs)
    assert df["band"].iloc[0] == -10 and df["nominal_frequency_hz"].iloc[0] == 0.1      # from 0.1 Hz
    with pytest.raises(ValueError) as e:
        cm.third_octave_spectrum([1.0], fs)
    assert str(e.value) == "x must hold at least 2 samples"
    with pytest.raises(ValueError, match=r"^f_hi_hz: expected a positive finite number in Hz, got -1$"):
        cm.third_octave_spectrum(x, fs, f_hi_hz=-1)
    with pytest.raises(ValueError, match=r"^f_lo_hz / f_hi_hz: need f_lo_hz < f_hi_hz, got 5 >= 5 Hz$"):
        cm.third_octave_spectrum(x, fs, f_lo_hz=5.0, f_hi_hz=5.0)
    dw = cm.third_octave_spectrum(x, fs, weighting="Wd")
    np.testing.assert_allclose(dw["weighting_factor"],
                               np.abs(cm.weighting_response(dw["centre_frequency_hz"].to_numpy(), "Wd")), rtol=1e-14)


def test_a_line_on_a_lower_band_edge_belongs_to_that_band():
    """The documented rule lower <= f < upper: choose fs so that line 64 of 1024 lies on the 10 Hz band's lower edge."""
    n, k = 1024, 64
    x = np.random.default_rng(2).normal(size=n)
    df = cm.third_octave_spectrum(x, 142.6)
    edge = float(df.loc[df["band"] == 10, "lower_hz"].iloc[0])
    fs = edge * n / k
    for _ in range(200):
        f = np.fft.rfftfreq(n, d=1.0 / fs)
        if f[k] == edge:
            break
        fs = np.nextafter(fs, np.inf) if f[k] < edge else np.nextafter(fs, -np.inf)
    assert f[k] == edge
    df = cm.third_octave_spectrum(x, fs)
    lo, up = df["lower_hz"].to_numpy(), df["upper_hz"].to_numpy()
    expected = [int(np.sum((f > 0) & (f >= a) & (f < b))) for a, b in zip(lo, up)]
    assert df["n_lines"].tolist() == expected


def test_measured_duration_checks():
    for bad in (0.0, -5.0, np.inf):
        with pytest.raises(ValueError) as e:
            cm.vdv_for_exposure(1.0, bad, 3600.0)
        assert str(e.value) == f"measured_s must be a positive finite duration in s; got {bad!r}"


def test_weighting_response_message_for_other_weightings():
    with pytest.raises(ValueError) as e:
        cm.weighting_response(-1.0, "Wd")
    assert str(e.value) == "freq_hz must be finite and >= 0 Hz"


# ----------------------------------------------------------------- seeded sample (seed 4)
@pytest.mark.parametrize("fs, printed_pct", [(200.0, 2.0), (256.0, 1.2), (400.0, 0.43), (500.0, 0.46),
                                             (1000.0, 0.16)])
def test_iir_wk_meets_the_measured_errors_of_the_module_doc(cold, fs, printed_pct):
    """The module doc prints the measured complex error of the IIR Wk from 0.05 Hz to min(0.3 fs, 100 Hz):
    2.0 % at 200 Hz, 1.2 % at 256 Hz, 0.43 % at 400 Hz, 0.46 % at 500 Hz, 0.16 % at 1 kHz. The design
    does at least that well (to half a unit of the printed last digit)."""
    f = np.geomspace(0.05, min(0.3 * fs, 100.0), 2000)
    _, h = signal.sosfreqz(cm.weighting_sos(fs, "Wk"), worN=f, fs=fs)
    half_unit = 0.5 * 10.0 ** -(len(str(printed_pct).split(".")[1]))
    assert 100 * np.max(np.abs(h / cm.wk_response(f) - 1)) <= printed_pct + half_unit


def test_metrics_of_more_records_than_samples_per_record():
    """40 short records of 20 samples (1 s at 20 Hz, one MTVV window): each row's ratios are those of
    the row alone (crest factor, MTVV / a_w, VDV / (a_w T^1/4) from the single-purpose functions)."""
    fs = 20.0
    rng = np.random.default_rng(11)
    a = rng.normal(size=(40, 20)) * np.linspace(0.5, 2.0, 40)[:, None]
    r = cm.evaluation_ratios(a, fs)
    rms = cm.weighted_rms(a)
    np.testing.assert_allclose(r["crest_factor"], cm.crest_factor(a), rtol=1e-12)
    np.testing.assert_allclose(r["mtvv_ratio"], cm.mtvv(a, fs) / rms, rtol=1e-12)
    np.testing.assert_allclose(r["vdv_ratio"], cm.vdv(a, fs) / (rms * 1.0 ** 0.25), rtol=1e-12)


def test_fft_weighting_of_more_records_than_samples_is_row_by_row():
    """The weighting is applied to each record (row) alone: 40 records of 16 samples."""
    fs = 200.0
    x = np.random.default_rng(12).normal(size=(40, 16))
    out = cm.weight_signal(x, fs)
    for i in range(x.shape[0]):
        np.testing.assert_allclose(out[i], cm.weight_signal(x[i], fs), rtol=1e-12, atol=1e-15)


def test_sample_time_messages_and_the_uniformity_tolerance():
    with pytest.raises(ValueError) as e:
        cm.evaluate_record({"z": np.ones(1)}, t_s=[0.0])
    assert str(e.value) == "t_s must hold at least 2 finite sample times in s"
    with pytest.raises(ValueError) as e:
        cm.evaluate_record({"z": np.ones(10)}, t_s=np.where(np.arange(10) == 3, np.nan, np.arange(10) / 10.0))
    assert str(e.value) == "t_s must hold at least 2 finite sample times in s"
    fs, n = 200.0, 1000
    t = np.arange(n) / fs                        # float round-off of the steps (~1e-13 relative): uniform
    assert cm.evaluate_record({"z": np.sin(t)}, t_s=t)["evaluated_s"].iloc[0] == pytest.approx(n / fs, rel=1e-9)
    jitter = t.copy()
    jitter[500] += 3e-6 / fs                     # one step 3 ppm long, the next 3 ppm short: not uniform
    with pytest.raises(ValueError, match=r"^t_s must be uniformly increasing \(s\)"):
        cm.evaluate_record({"z": np.sin(t)}, t_s=jitter)


def test_comfort_metrics_uses_the_chosen_method():
    fs = 400.0
    x = np.random.default_rng(13).normal(0.0, 0.5, 4000)
    m = cm.comfort_metrics(x, fs, method="iir")
    aw = cm.weight_signal(x, fs, method="iir")
    assert m["aw_m_s2"] == pytest.approx(np.sqrt(np.mean(aw**2)), rel=1e-12)
    assert m["vdv_m_s175"] == pytest.approx(cm.vdv(aw, fs), rel=1e-12)
    with pytest.raises(ValueError, match=r"^fs_hz=100 Hz is below 200 Hz, where the IIR Wk design is not valid"):
        cm.comfort_metrics(x, 100.0, method="iir")           # the FFT method would only warn here


def test_crest_factor_checks_name_the_argument():
    with pytest.raises(ValueError, match=r"^aw_m_s2 must be a numeric array; got list$"):
        cm.crest_factor(["a", "b"])
    with pytest.raises(ValueError, match=r"^axis=2 is out of range for aw_m_s2 with shape \(2, 3\)$"):
        cm.crest_factor(np.ones((2, 3)), axis=2)


def test_every_row_reports_the_evaluated_duration_after_settling():
    acc, fs = _record(n=4000, fs=200.0)                                # 20 s
    df = cm.evaluate_record(acc, fs, settle_s=5.0, motion_sickness=True)
    assert len(df) == 5 and (df["evaluated_s"] == 15.0).all()
    with pytest.raises(ValueError) as e:
        cm.evaluate_record(acc, fs, settle_s=-1)
    assert str(e.value) == "settle_s: expected a duration in s >= 0, got -1"


def test_caution_zone_accepts_exactly_ten_minutes_without_a_warning():
    """Figure B.1 spans 10 min - 24 h: its lower end, 600 s, is inside the range."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lo, hi = cm.health_caution_zone(600.0)
    assert (lo, hi) == pytest.approx((0.45 * math.sqrt(48.0), 0.90 * math.sqrt(48.0)), rel=1e-12)
    with pytest.warns(UserWarning, match="outside 10 min - 24 h"):
        cm.health_caution_zone(599.5)


def test_weighting_table_without_table_or_note_columns_reads_them_empty(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("weighting,nominal_frequency_hz,factor_x1000\nWk,1,482\nWd,2,890.5\n", encoding="utf-8")
    df = cm.read_weighting_table(p)
    assert list(df["table"]) == ["", ""] and list(df["note"]) == ["", ""]


def test_nominal_frequencies_keep_the_shape_of_the_band_numbers():
    out = cm.third_octave_nominal_hz(np.array([[0, -10], [19, -15]]))
    assert out.shape == (2, 2)
    np.testing.assert_array_equal(out, [[1.0, 0.1], [80.0, 0.0315]])


def test_third_octave_of_a_two_sample_record():
    """[1, -1] at 10 Hz: one line at Nyquist (5 Hz, band 7: 4.47-5.62 Hz) holding the whole variance 1."""
    df = cm.third_octave_spectrum([1.0, -1.0], 10.0)
    assert df["band"].iloc[-1] == 7
    row = df.set_index("band").loc[7]
    assert row["n_lines"] == 1 and row["rms"] == pytest.approx(1.0, rel=1e-12)
    assert df["rms"].drop(df.index[-1]).eq(0.0).all()
    assert df.attrs["variance"] == pytest.approx(1.0, rel=1e-12) and df.attrs["outside_ms"] == 0.0


def test_third_octave_top_band_without_lines():
    """8 samples at 100 Hz (lines every 12.5 Hz) up to 30 Hz: the top band, 15 (28.2-35.5 Hz), holds no
    line; it is reported with 0 lines and r.m.s. 0, and the spectrum stays Parseval-consistent."""
    x = np.random.default_rng(14).normal(size=8)
    df = cm.third_octave_spectrum(x, 100.0, f_hi_hz=30.0)
    top = df.iloc[-1]
    assert top["band"] == 15 and top["n_lines"] == 0 and top["rms"] == 0.0
    assert int(df["n_lines"].sum()) == 2                                # 12.5 and 25 Hz
    assert np.sum(df["rms"] ** 2) + df.attrs["outside_ms"] == pytest.approx(np.var(x), rel=1e-12)


def test_ratios_exactly_at_their_limits_do_not_exceed_them(monkeypatch):
    """ISO 2631-1:1997 6.3.3: the basic method suffices unless a ratio *exceeds* its limit (crest
    factor 9, MTVV / a_w 1.5, VDV / (a_w T^1/4) 1.75). The limits are moved onto the z row's own
    ratios bit for bit: nothing is exceeded; one ulp lower, each is."""
    acc, fs = _record(axes=("z",))
    z = cm.evaluate_record(acc, fs).set_index("axis").loc["z"]
    cf, rm, rv = float(z["crest_factor"]), float(z["mtvv_ratio"]), float(z["vdv_ratio"])
    names = ("CREST_FACTOR_LIMIT", "MTVV_RATIO_LIMIT", "VDV_RATIO_LIMIT")
    for name, v in zip(names, (cf, rm, rv)):
        monkeypatch.setattr(cm, name, v)
    at = cm.evaluate_record(acc, fs).set_index("axis").loc["z"]
    assert not at["crest_factor_exceeded"] and not at["mtvv_ratio_exceeded"] and not at["vdv_ratio_exceeded"]
    assert at["basic_method_sufficient"]
    for i, (name, v) in enumerate(zip(names, (cf, rm, rv))):
        for other, w in zip(names, (cf, rm, rv)):
            monkeypatch.setattr(cm, other, w)
        monkeypatch.setattr(cm, name, float(np.nextafter(v, 0.0)))
        below = cm.evaluate_record(acc, fs).set_index("axis").loc["z"]
        flags = [bool(below[c]) for c in ("crest_factor_exceeded", "mtvv_ratio_exceeded", "vdv_ratio_exceeded")]
        assert flags == [j == i for j in range(3)], name
        assert not below["basic_method_sufficient"], name
