"""audit: each documented identity check, its thresholds and defaults, its errors, and the summary."""

from __future__ import annotations

import numpy as np
import pytest

from seatvib.audit import audit, audit_summary
from seatvib.fit import MeasuredData


def _data(f, name="", **values):
    return MeasuredData(np.asarray(f, float), {k: np.asarray(v, float) for k, v in values.items()}, name=name)


def _rows(df, check):
    return df[df["check"] == check].reset_index(drop=True)


def test_dpmi_is_compared_with_2_pi_f_apm_at_every_frequency():
    f = [0.5, 2.0, 8.0]
    apm = [60.0, 64.0, 30.0]
    dpmi = [2 * np.pi * 0.5 * 60.0, 2 * np.pi * 2.0 * 64.0 * 1.2, 2 * np.pi * 8.0 * 30.0 * 0.9]
    df = audit(_data(f, dpmi=dpmi, apm=apm))
    assert list(df.columns) == ["check", "frequency_hz", "expected", "observed", "rel_deviation", "flagged"]
    dp = _rows(df, "dpmi_vs_apm")
    assert list(dp["frequency_hz"]) == f
    np.testing.assert_allclose(dp["expected"], 2 * np.pi * np.array(f) * np.array(apm), rtol=1e-14)
    np.testing.assert_allclose(dp["observed"], dpmi, rtol=1e-14)
    np.testing.assert_allclose(dp["rel_deviation"], [0.0, 0.2, -0.1], atol=1e-12)
    assert list(dp["flagged"]) == [False, True, True]  # default rel_tol: 5 %


@pytest.mark.parametrize("present", [("dpmi",), ("apm",), ("stht",), ("stht", "dpmi")])
def test_only_the_checks_the_responses_allow(present):
    f = [0.5, 1.0, 4.0]
    vals = {"stht": [1.0, 1.0, 2.0], "dpmi": [190.0, 380.0, 1500.0], "apm": [60.0, 60.0, 60.0]}
    df = audit(_data(f, **{k: vals[k] for k in present}))
    expect = set()
    if "dpmi" in present and "apm" in present:
        expect.add("dpmi_vs_apm")
    if "stht" in present:
        expect.add("stht_low_freq")
    if "apm" in present:
        expect.add("apm_low_freq")
    assert set(df["check"]) == expect


def test_low_frequency_checks_use_f_at_or_below_the_limit():
    f = [0.5, 1.0, 1.5, 3.0]
    df = audit(_data(f, stht=[1.0, 1.02, 1.5, 3.0], apm=[61.0, 60.0, 55.0, 30.0]))  # default limit 1 Hz
    st = _rows(df, "stht_low_freq")
    assert list(st["frequency_hz"]) == [0.5, 1.0]
    assert list(st["expected"]) == [1.0, 1.0] and list(st["observed"]) == [1.0, 1.02]
    ap = _rows(df, "apm_low_freq")
    assert list(ap["frequency_hz"]) == [0.5, 1.0]
    df2 = audit(_data(f, stht=[1.0, 1.02, 1.5, 3.0]), low_freq_hz=1.5)
    assert list(_rows(df2, "stht_low_freq")["frequency_hz"]) == [0.5, 1.0, 1.5]


def test_without_points_below_the_limit_the_lowest_frequency_is_used():
    df = audit(_data([2.0, 3.0, 5.0], stht=[1.3, 1.6, 2.0], apm=[50.0, 40.0, 20.0]))
    assert list(_rows(df, "stht_low_freq")["frequency_hz"]) == [2.0]
    assert list(_rows(df, "apm_low_freq")["frequency_hz"]) == [2.0]
    assert bool(_rows(df, "stht_low_freq")["flagged"][0])  # 30 % off unity


def test_apm_reference_is_the_supported_mass_or_the_low_frequency_median():
    f = [0.25, 0.5, 1.0, 4.0]
    apm = [70.0, 60.0, 62.0, 20.0]
    own = _rows(audit(_data(f, apm=apm)), "apm_low_freq")
    assert list(own["expected"]) == [62.0, 62.0, 62.0]  # median of the three points at or below 1 Hz
    given = _rows(audit(_data(f, apm=apm), supported_mass_kg=65.0), "apm_low_freq")
    assert list(given["expected"]) == [65.0] * 3
    np.testing.assert_allclose(given["rel_deviation"], np.array([70.0, 60.0, 62.0]) / 65.0 - 1, rtol=1e-14)


def test_flagged_strictly_beyond_rel_tol():
    d = _data([0.5, 0.6, 0.7], stht=[1.25, 0.75, 1.2500001])
    df = audit(d, rel_tol=0.25)
    assert list(_rows(df, "stht_low_freq")["flagged"]) == [False, False, True]
    # default 5 %: 4 % passes, 6 % is flagged
    df = audit(_data([0.5, 0.6], stht=[1.04, 0.94]))
    assert list(df["flagged"]) == [False, True]


def test_a_single_point_is_audited():
    df = audit(_data([0.8], stht=[1.0], dpmi=[2 * np.pi * 0.8 * 60.0], apm=[60.0]), supported_mass_kg=60.0)
    assert len(df) == 3 and not df["flagged"].any()


@pytest.mark.parametrize("name, prefix", [("", "data"), ("subject 3", "subject 3")])
@pytest.mark.parametrize("make, match", [
    (lambda n: MeasuredData(np.array([]), {"stht": np.array([])}, name=n), "no data points to audit"),
    (lambda n: MeasuredData(np.array([1.0]), {}, name=n), "no measured response to audit"),
    (lambda n: MeasuredData(np.array([1.0, 2.0]), {"stht": np.array([1.0])}, name=n),
     r"response 'stht' must be finite with one value per frequency \(2\)"),
    (lambda n: MeasuredData(np.array([1.0, 2.0]), {"apm": np.array([60.0, np.inf])}, name=n),
     r"response 'apm' must be finite"),
    (lambda n: MeasuredData(np.array([1.0, 2.0]), {"apm": [60.0, None]}, name=n), r"response 'apm' must be finite"),
    (lambda n: MeasuredData(np.array([0.0, 2.0]), {"stht": np.array([1.0, 1.0])}, name=n),
     r"frequencies must be finite and > 0 Hz"),
    (lambda n: MeasuredData(np.array([np.nan, 2.0]), {"stht": np.array([1.0, 1.0])}, name=n),
     r"frequencies must be finite and > 0 Hz"),
    (lambda n: MeasuredData([None, 2.0], {"stht": np.array([1.0, 1.0])}, name=n),
     r"frequencies must be finite and > 0 Hz"),
])
def test_bad_data_is_refused_naming_the_data(make, match, name, prefix):
    with pytest.raises(ValueError, match=match) as e:
        audit(make(name))
    assert str(e.value).startswith(f"{prefix}: ")


@pytest.mark.parametrize("kw, key", [({"rel_tol": 0.0}, "rel_tol"), ({"rel_tol": float("nan")}, "rel_tol"),
                                     ({"low_freq_hz": -1.0}, "low_freq_hz"),
                                     ({"supported_mass_kg": 0.0}, "supported_mass_kg"),
                                     ({"supported_mass_kg": float("inf")}, "supported_mass_kg")])
def test_bad_options_are_refused_naming_the_option(kw, key):
    with pytest.raises(ValueError, match=rf"^{key}: expected a positive finite number"):
        audit(_data([0.5, 1.0], stht=[1.0, 1.0], apm=[60.0, 60.0]), **kw)


@pytest.mark.parametrize("kw, message", [
    ({"rel_tol": 0.0}, "rel_tol: expected a positive finite number, got 0.0"),
    ({"low_freq_hz": -1.0}, "low_freq_hz: expected a positive finite number in Hz, got -1.0"),
    ({"supported_mass_kg": float("inf")}, "supported_mass_kg: expected a positive finite number in kg, got inf"),
])
def test_bad_option_messages_give_the_unit_of_the_option(kw, message):
    # the whole message: a frequency limit is asked for in Hz, a supported mass in kg, a tolerance bare
    with pytest.raises(ValueError) as e:
        audit(_data([0.5, 1.0], stht=[1.0, 1.0], apm=[60.0, 60.0]), **kw)
    assert str(e.value) == message


def test_summary_lists_the_flagged_points_only():
    f = [0.5, 1.0, 2.0]
    df = audit(_data(f, stht=[1.0, 1.3, 1.0], dpmi=[2 * np.pi * 0.5 * 60, 2 * np.pi * 60, 2 * np.pi * 2 * 48],
                     apm=[60.0, 60.0, 60.0]))
    out = audit_summary(df)
    assert out == [
        {"check": "dpmi_vs_apm", "frequency_hz": 2.0, "expected": pytest.approx(2 * np.pi * 2 * 60),
         "observed": pytest.approx(2 * np.pi * 2 * 48), "rel_deviation": pytest.approx(-0.2)},
        {"check": "stht_low_freq", "frequency_hz": 1.0, "expected": 1.0, "observed": 1.3,
         "rel_deviation": pytest.approx(0.3)},
    ]
    assert all(type(v) is float for d in out for k, v in d.items() if k != "check")
    assert audit_summary(audit(_data(f, stht=[1.0, 1.0, 1.0]))) == []
