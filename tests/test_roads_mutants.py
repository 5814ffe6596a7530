"""roads: what the mutation run found untested -- the measured-profile reader's checks and messages
(file, line, values), the IRI segmenting rule and its inputs, the tables' columns and values, the
ISO 8608 closed forms for other waviness and n0, the tyre envelope's ends, and profile_at_speed's
bounds. Closed forms and the documented rules are the references, not recorded outputs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from seatvib import roads
from seatvib.io import DataError

MEASURED = Path(__file__).resolve().parents[1] / "resources/roads/measured/profile_1.txt"


def _write(tmp_path, text, name="p.txt", encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding) if isinstance(text, str) else text)
    return p


def _points(n=20, dx=0.25, x0=0.0, z=lambda i: 0.001 * i, sep=" "):
    return "".join(f"{x0 + dx * i:.6f}{sep}{z(i):.6f}\n" for i in range(n))


def _err(tmp_path, text, **kw):
    p = _write(tmp_path, text)
    with pytest.raises(DataError) as e:
        roads.read_profile(p, **kw)
    msg = str(e.value)
    assert msg.startswith(f"{p}: ")
    return msg[len(str(p)) + 2:]


# --- read_profile -------------------------------------------------------------------------------

def test_uniform_spacing_is_required_by_default(tmp_path):
    text = "# header comment\n" + _points(20)
    text = text.replace("2.500000 ", "2.600000 ")  # point 10 (line 12) moved: steps 0.35 m and 0.15 m
    msg = _err(tmp_path, text)
    assert msg == ("line 12: distances must be uniformly spaced (median step 0.25 m; 0.35 m from line 11 to "
                   "line 12; 2 irregular step(s)); resample the profile to a constant step")
    x, z = roads.read_profile(_write(tmp_path, text, "q.txt"), uniform=False)
    assert x.size == 20 and x[10] == 2.6


def test_uniform_within_a_millionth_of_the_step(tmp_path):
    ok = _points(20).replace("2.500000 ", "2.50000005 ")      # 2e-7 of the step: float rounding
    assert roads.read_profile(_write(tmp_path, ok))[0][10] == 2.50000005
    bad = _points(20).replace("2.500000 ", "2.500001 ")       # 4e-6 of the step
    assert "must be uniformly spaced" in _err(tmp_path, bad)


def test_long_chainages_are_uniform(tmp_path):
    """Distances of a profile 250 km along a road, 0.1 m apart, are uniform despite their rounding."""
    x, z = roads.read_profile(_write(tmp_path, _points(40, dx=0.1, x0=250000.0)))
    assert x.size == 40 and x[0] == 250000.0


def test_byte_order_mark_and_bad_bytes(tmp_path):
    p = _write(tmp_path, "\ufeff" + _points(16), encoding="utf-8")
    x, z = roads.read_profile(p)
    assert x.size == 16 and x[0] == 0.0  # the first point is data, not a header
    raw = b"# mesure \xe9t\xe9 2020\n" + _points(16).encode()   # latin-1 bytes in a comment
    x, _ = roads.read_profile(_write(tmp_path, raw, "latin1.txt"))
    assert x.size == 16
    msg = _err(tmp_path, "0 1\n".encode("utf-16"))
    assert msg == "not a text file (NUL bytes: binary, or UTF-16 text - save it as UTF-8)"


def test_comments_and_one_header_line(tmp_path):
    text = "station elevation\n" + _points(8) + "## part 2 # of 2\n" + _points(8, x0=2.0) + "\n# end # really\n"
    x, z = roads.read_profile(_write(tmp_path, text))
    assert x.size == 16 and x[-1] == pytest.approx(3.75)
    msg = _err(tmp_path, "station elevation\nin m\n" + _points(20))
    assert msg == "line 2: non-numeric value in columns distance/elevation: 'in m'"


@pytest.mark.parametrize("line, shown", [("0,25 1,5", "'0.25'"), ("0,25;1,5;7", "'0.25'"), ("12,5\t3,75", "'12.5'")])
def test_decimal_commas_are_refused(tmp_path, line, shown):
    msg = _err(tmp_path, _points(3) + line + "\n" + _points(20, x0=10))
    assert msg == f"line 4: {line!r} uses a decimal comma; write numbers with '.' (e.g. {shown})"


def test_non_finite_values_name_their_column(tmp_path):
    assert _err(tmp_path, _points(3) + "inf 0.1\n") == "line 4: column 'distance' is NaN or infinite"
    assert _err(tmp_path, _points(3) + "1.0 nan\n") == "line 4: column 'elevation' is NaN or infinite"


def test_non_increasing_distance_and_the_comma_hint(tmp_path):
    msg = _err(tmp_path, "0.0 1.0\n0.5 1.0\n1.0 1.0\n1.0 2.0\n")
    assert msg == "line 4: column 'distance' must be strictly increasing (1.0 m follows 1.0 m)"
    # integers with commas: 'a,b' is read as two columns; the hint says so
    msg = _err(tmp_path, "0,5\n1,0\n2,0\n2,5\n")
    assert msg == ("line 4: column 'distance' must be strictly increasing (2.0 m follows 2.0 m); if the file "
                   "uses a decimal comma (e.g. '478,25'), write numbers with '.' ('478.25') - the comma "
                   "separates columns")


def test_at_least_min_profile_points(tmp_path):
    n = roads.MIN_PROFILE_POINTS
    assert roads.read_profile(_write(tmp_path, _points(n)))[0].size == n
    assert _err(tmp_path, _points(n - 1)) == f"too few points ({n - 1}); a profile needs at least {n}"


def test_elevation_range_is_inclusive(tmp_path):
    lo, hi = roads.PROFILE_ELEVATION_RANGE_M
    z_lo = _points(20, z=lambda i: lo + 0.001 * i)
    assert roads.read_profile(_write(tmp_path, z_lo))[1][0] == lo
    z_hi = _points(20, z=lambda i: hi - 0.001 * (19 - i))
    assert roads.read_profile(_write(tmp_path, z_hi))[1][-1] == hi
    msg = _err(tmp_path, "# elevations in mm\n" + _points(20, z=lambda i: 583000.0 + 9000.0 * (i >= 5)))
    assert msg == "line 2: elevation 583000 m is outside the physical range [-1000, 9000] m (elevations must be in m, not mm)"
    msg = _err(tmp_path, "".join(f"{i},{-2000 if i == 3 else 1}\n" for i in range(20)))
    assert msg.startswith("line 4: elevation -2000 m is outside") and msg.endswith("- the comma separates columns")


def test_step_limit_between_neighbours(tmp_path):
    dx = 0.25
    limit = roads.PROFILE_MAX_STEP_M + roads.PROFILE_MAX_GRADE * dx   # 0.625 m, exact in binary
    ok = _points(20, dx=dx, z=lambda i: limit * (i >= 7))
    assert roads.read_profile(_write(tmp_path, ok))[1][7] == limit
    bad = "# c\n" + _points(20, dx=dx, z=lambda i: 0.7 * (i >= 7) + 0.7 * (i >= 12))
    msg = _err(tmp_path, bad)
    assert msg == ("line 9: elevation changes by +0.7 m over 0.25 m from line 8; a road profile changes by at "
                   "most 0.5 m + 0.5 x the distance between points (elevations must be in m, not mm)")


# --- IRI ----------------------------------------------------------------------------------------

def _rough(x):
    return 0.004 * np.sin(2 * np.pi * x / 3.1) + 0.002 * np.sin(2 * np.pi * x / 0.9 + 1.0)


@pytest.mark.parametrize("dx, seg, x0", [(0.25, 0.25, 0.0), (0.125, 7.5, 0.0), (0.025, 100.0, 0.0),
                                         (0.05, 0.5, -50.0), (0.25, 40.0, 478000.0)])
def test_iri_segments_average_the_steps_whose_base_centre_they_hold(dx, seg, x0):
    x = x0 + dx * np.arange(int(round(230.0 / dx)) + 1)
    res = roads.iri(x, _rough(x), segment_m=seg)
    k = max(1, int(round(roads.IRI_BASE_LENGTH_M / dx)))
    np.testing.assert_allclose(res.x_step_m, x[:-k] + 0.5 * k * dx, rtol=0, atol=1e-9)
    rs = res.rectified_slope_m_per_m
    assert rs.shape == res.x_step_m.shape and np.all(rs >= 0)
    j = np.floor((np.round((res.x_step_m - x0) / dx, 6) * dx) / seg + 1e-12).astype(int)  # exact positions
    expect_starts = x0 + seg * np.unique(j)
    np.testing.assert_allclose(res.seg_start_m, expect_starts, rtol=1e-12)
    means = [1000 * rs[j == s].mean() for s in np.unique(j)]
    np.testing.assert_allclose(res.iri_m_per_km, means, rtol=1e-12)
    assert res.overall_m_per_km == pytest.approx(1000 * rs.mean(), rel=1e-12)
    np.testing.assert_allclose(res.seg_end_m, np.minimum(expect_starts + seg, x[-1]), rtol=1e-12)


def test_a_step_on_a_segment_boundary_belongs_to_the_next_segment():
    x = 0.125 * np.arange(1601)        # k = 2: the base centre of step 799 is at 100 m (exact in binary)
    res = roads.iri(x, _rough(x))
    assert res.x_step_m[799] == 100.0
    rs = res.rectified_slope_m_per_m
    assert res.iri_m_per_km[0] == pytest.approx(1000 * rs[:799].mean(), rel=1e-12)
    assert res.iri_m_per_km[1] == pytest.approx(1000 * rs[799:1599].mean(), rel=1e-12)


def test_iri_defaults_to_100_m_segments_and_drops_empty_ones():
    x = 0.05 * np.arange(5001)          # 250 m
    res = roads.iri(x, _rough(x))
    np.testing.assert_allclose(res.seg_start_m, [0.0, 100.0, 200.0])
    np.testing.assert_allclose(res.seg_end_m, [100.0, 200.0, 250.0])
    assert list(res.seg_full) == [True, True, False]
    # 100.05 m: the last 5 cm hold no step centre (they stop 12.5 cm before the end): one segment
    x = 0.05 * np.arange(2002)
    res = roads.iri(x, _rough(x))
    assert res.iri_m_per_km.size == 1 and np.isfinite(res.iri_m_per_km).all() and res.seg_end_m[0] == 100.0


def test_iri_inputs_are_checked():
    x = 0.3 * np.arange(200)            # dx = 0.3 m, the longest allowed
    assert np.isfinite(roads.iri(x, _rough(x)).overall_m_per_km)
    x = 0.31 * np.arange(200)
    with pytest.raises(ValueError, match=r"^x: sample interval 0.31 m is longer than 0.3 m allowed for IRI$"):
        roads.iri(x, _rough(x))
    with pytest.raises(ValueError, match=r"^segment_m: expected a positive finite number"):
        roads.iri(0.25 * np.arange(100), np.zeros(100), segment_m=0.0)
    # dx = 0.25: 11 m initial slope = 44 steps, so 46 samples is the shortest profile
    x = 478.0 + 0.25 * np.arange(46)
    assert np.isfinite(roads.iri(x, _rough(x)).overall_m_per_km)
    with pytest.raises(ValueError, match=r"^x: profile of 11 m is too short for IRI \(needs > 11.0 m\)$"):
        roads.iri(x[:45], _rough(x[:45]))
    with pytest.raises(ValueError, match=r"^dx_m: expected a positive finite number"):
        roads.golden_car_discrete(0.0)


def test_iri_table_columns_and_values():
    res = roads.IRIResult(seg_start_m=np.array([0.0, 100.0]), seg_end_m=np.array([100.0, 130.0]),
                          iri_m_per_km=np.array([2.5, 3.5]), overall_m_per_km=2.8, x_step_m=np.zeros(1),
                          rectified_slope_m_per_m=np.zeros(1))      # seg_full not given: all full
    t = roads.iri_table(res)
    assert list(t.columns) == roads.IRI_TABLE_COLUMNS
    assert list(t["segment"]) == [0, 1] and list(t["seg_start_m"]) == [0.0, 100.0]
    assert list(t["seg_end_m"]) == [100.0, 130.0] and list(t["seg_length_m"]) == [100.0, 30.0]
    assert t["partial_segment"].dtype == bool and not t["partial_segment"].any()
    assert list(t["iri_m_per_km"]) == [2.5, 3.5]


def test_fit_table_rows():
    r = {"gd_n0_m3": 1e-4, "iso_class": "B", "waviness": 2.2, "gd_n0_fit_m3": 1.2e-4, "iso_class_band_free": "C",
         "gd_n0_line_m3": 0.9e-4, "iso_class_line": "A", "waviness_line": 1.9, "gd_n0_line_free_m3": 0.8e-4,
         "iso_class_line_free": "D"}
    t = roads.fit_table(r)
    assert list(t.columns) == roads.FIT_TABLE_COLUMNS
    assert t.values.tolist() == [["band", True, 2.0, 1e-4, "B"], ["band", False, 2.2, 1.2e-4, "C"],
                                 ["line", True, 2.0, 0.9e-4, "A"], ["line", False, 1.9, 0.8e-4, "D"]]


def test_measured_road_table_carries_every_value(tmp_path):
    seg = 60.0
    t = roads.measured_road_table(str(MEASURED), segment_m=seg)   # one path as a string
    x, z = roads.read_profile(MEASURED)
    cls = roads.classify_profile(x, z)
    it = roads.iri_table(roads.iri(x, z, segment_m=seg))
    assert list(t.columns) == roads.MEASURED_TABLE_COLUMNS and len(t) == len(it) > 1
    assert set(t["file"]) == {MEASURED.as_posix()}
    for col in ("segment", "seg_start_m", "seg_end_m", "iri_m_per_km", "seg_length_m", "partial_segment"):
        assert list(t[col]) == list(it[col]), col
    same = {"gd_n0_m3": "gd_n0_m3", "waviness_fit": "waviness", "iso_class": "iso_class",
            "gd_n0_band_free_m3": "gd_n0_fit_m3", "iso_class_band_free": "iso_class_band_free",
            "gd_n0_line_m3": "gd_n0_line_m3", "iso_class_line": "iso_class_line",
            "gd_n0_line_free_m3": "gd_n0_line_free_m3", "waviness_line_fit": "waviness_line",
            "iso_class_line_free": "iso_class_line_free", "nearest_limit_m3": "nearest_limit_m3",
            "limit_ratio": "limit_ratio", "borderline": "borderline"}
    for col, key in same.items():
        assert set(t[col]) == {cls[key]}, col
    assert set(t["gd_n0_min_m3"]) == {cls["gd_n0_spread_m3"][0]}
    assert set(t["gd_n0_max_m3"]) == {cls["gd_n0_spread_m3"][1]}
    assert t["partial_segment"].dtype == bool
    with pytest.raises(ValueError, match=r"^paths: expected at least one profile file$"):
        roads.measured_road_table([])


# --- ISO 8608 closed forms, profile helpers ----------------------------------------------------

@pytest.mark.parametrize("w", [1.0, 1.5, 3.0])
def test_band_variance_for_any_waviness_and_reference(w):
    g0, n0, a, b = 3e-4, 0.2, 0.05, 4.0
    exact = g0 * n0 * math.log(b / a) if w == 1.0 else g0 * n0 ** w * (b ** (1 - w) - a ** (1 - w)) / (1 - w)
    assert roads.band_variance(a, b, gd_n0=g0, n0=n0, waviness=w) == pytest.approx(exact, rel=1e-12)
    n = np.geomspace(a, b, 200001)
    g = roads.iso8608_psd(n, gd_n0=g0, n0=n0, waviness=w)
    assert roads.band_variance(a, b, gd_n0=g0, n0=n0, waviness=w) == pytest.approx(np.trapezoid(g, n), rel=1e-6)


@pytest.mark.parametrize("kw, key", [({"n_min": 0.0}, "n_min"), ({"n_max": -1.0}, "n_max"),
                                     ({"waviness": 0.0}, "waviness")])
def test_band_variance_names_the_bad_argument(kw, key):
    args = {"n_min": 0.01, "n_max": 10.0, "road_class": "C", **kw}
    with pytest.raises(ValueError, match=rf"^{key}: expected a positive finite number"):
        roads.band_variance(**args)
    with pytest.raises(ValueError, match=r"^n_min / n_max: need n_min < n_max, got 1.0 >= 1.0$"):
        roads.band_variance(1.0, 1.0, "C")


def test_white_noise_filter_psd_for_another_reference_frequency():
    dx, nc, g0, n0 = 0.05, 0.02, 2e-4, 0.2
    phi, var_e, var_z = roads.white_noise_filter_params(dx, nc, gd_n0=g0, n0=n0)
    assert var_z == pytest.approx(math.pi * g0 * n0 ** 2 / (2 * nc), rel=1e-12)
    n = np.array([0.1, 1, 3])  # an integer-valued list works too
    g = roads.white_noise_filter_psd(list(n), dx, nc, gd_n0=g0, n0=n0)
    np.testing.assert_allclose(g, 2 * dx * var_e / (1 - 2 * phi * np.cos(2 * np.pi * n * dx) + phi ** 2), rtol=1e-12)
    # continuous limit well inside the band: Gd(n0) n0^2 / (n^2 + nc^2)
    assert g[0] == pytest.approx(g0 * n0 ** 2 / (0.1 ** 2 + nc ** 2), rel=1e-3)
    with pytest.raises(ValueError, match=r"^dx_m: expected a positive finite number"):
        roads.white_noise_filter_params(0.0, nc, "C")


def test_ride_lengths():
    assert roads.ride_distance_m(72.0, 10.0, 2.5) == pytest.approx(202.5)
    assert roads.ride_road_length_m(72.0, 10.0, 2.5, 20.0, 0.01) == 300.0    # at least 3 / n_min
    assert roads.ride_road_length_m(72.0, 60.0, 2.5, 20.0, 0.01) == pytest.approx(1222.5)
    assert roads.ride_road_length_m(72.0, 10.0, 2.5, 20.0, 0.5) == pytest.approx(222.5)


def test_envelope_defaults_ends_and_span():
    dx = 0.05
    x = dx * np.arange(40)
    z = np.random.default_rng(4).normal(size=40)
    env = roads.envelope_filter(x, z)                       # default 0.2 m patch: m = 5 samples
    assert np.allclose(env[2:-2], np.convolve(z, np.ones(5) / 5, mode="valid"), rtol=0, atol=1e-14)
    assert env[0] == pytest.approx((3 * z[0] + z[1] + z[2]) / 5, rel=1e-12)   # nearest sample beyond the end
    assert env[-1] == pytest.approx((3 * z[-1] + z[-2] + z[-3]) / 5, rel=1e-12)
    env = roads.envelope_filter(x[:5], z[:5], 0.2)          # a patch spanning the whole profile is fine
    assert env[2] == pytest.approx(z[:5].mean(), rel=1e-12)
    with pytest.raises(ValueError, match=r"^patch_length_m: 0.3 m spans 7 samples, more than the profile's 5$"):
        roads.envelope_filter(x[:5], z[:5], 0.3)
    with pytest.raises(ValueError, match=r"^patch_length_m: expected a length in m >= 0, got 'wide'$"):
        roads.envelope_filter(x, z, "wide")


def test_road_tracks_pass_every_setting_through():
    kw = dict(n_min=0.02, n_max=5.0, waviness=2.5, gd_n0=3e-4, method="ifft")
    x, zl, zr = roads.road_tracks(None, 200.0, 7, dx_m=0.1, coherence="independent", envelope_patch_m=0.5, **kw)
    xg, gl, gr = roads.generate_tracks(None, 200.0, 0.1, 7, coherence="independent", **kw)
    assert np.array_equal(x, xg)
    np.testing.assert_array_equal(zl, roads.envelope_filter(xg, gl, 0.5))
    np.testing.assert_array_equal(zr, roads.envelope_filter(xg, gr, 0.5))
    with pytest.raises(ValueError, match=r"^envelope_patch_m: expected a length in m >= 0, got 'x'$"):
        roads.road_tracks("C", 400.0, 1, envelope_patch_m="x")


# --- profile_at_speed ---------------------------------------------------------------------------

def test_profile_at_speed_starts_at_the_profile_start_by_default():
    x = 478.0 + 0.5 * np.arange(21)
    z = np.sin(x)
    t, zt = roads.profile_at_speed(x, z, 5.0, 10.0, 1.0)
    assert zt[0] == z[0] and zt[5] == pytest.approx(np.interp(478.0 + 2.5, x, z), rel=1e-12)
    t, zt = roads.profile_at_speed(x[:2], z[:2], 1.0, 10.0, 0.3, x_offset_m=0.2)  # two points are enough
    assert zt[0] == pytest.approx(np.interp(478.2, x[:2], z[:2]), rel=1e-12)


def test_an_exactly_long_enough_profile_reaches_its_last_sample():
    x = np.arange(0.0, 10000.0 + 1.0, 1.0)
    z = np.cos(x / 50.0)
    t, zt = roads.profile_at_speed(x, z, 25.0, 100.0, 400.01)    # t[-1] = 400 s: exactly 10 km
    assert t[-1] == 400.0 and zt[-1] == z[-1]
    with pytest.raises(ValueError, match=r"^x: profile too short: 10000 m available, 10000.5 m needed "
                                         r"\(x_offset_m 0.5 m \+ speed 25 m/s x 400 s\)$"):
        roads.profile_at_speed(x, z, 25.0, 100.0, 400.01, x_offset_m=0.5)
    xs = 478.0 + np.arange(0.0, 101.0)
    with pytest.raises(ValueError, match=r"^x: profile too short: 100 m available, 101 m needed "):
        roads.profile_at_speed(xs, np.zeros(101), 10.0, 10.0, 10.11, x_offset_m=1.0)


def test_profile_at_speed_checks():
    x = 0.5 * np.arange(21)
    z = np.zeros(21)
    msg = r"^x: expected a strictly increasing 1-D array of at least 2 distances in m$"
    for bad in (x[::-1].copy(), np.r_[x[:5], x[4:]], np.tile(x, (2, 1))):
        with pytest.raises(ValueError, match=msg):
            roads.profile_at_speed(bad, np.zeros_like(bad), 1.0, 10.0, 1.0)
    for key, kw in (("speed_m_s", dict(speed_m_s=-1.0)), ("fs_hz", dict(fs_hz=0.0)),
                    ("duration_s", dict(duration_s=0.0))):
        args = {"speed_m_s": 1.0, "fs_hz": 10.0, "duration_s": 1.0} | kw
        with pytest.raises(ValueError, match=rf"^{key}: expected a positive finite number"):
            roads.profile_at_speed(x, z, **args)
    for off in (-0.1, float("nan")):
        with pytest.raises(ValueError, match=r"^x_offset_m: expected a distance from the profile start in m >= 0, got "):
            roads.profile_at_speed(x, z, 1.0, 10.0, 1.0, x_offset_m=off)
    t, _ = roads.profile_at_speed(x, z, 1.0, 10.0, 0.1, x_offset_m=0.5)   # one sample
    assert t.tolist() == [0.0]
    with pytest.raises(ValueError, match=r"^duration_s: 0.01 s at fs_hz = 10.0 Hz gives no sample$"):
        roads.profile_at_speed(x, z, 1.0, 10.0, 0.01)


def test_road_frame_columns():
    f = roads.road_frame([0.0, 0.1], [1.0, 2.0], [3.0, 4.0])
    assert isinstance(f, pd.DataFrame) and f.values.tolist() == [[0.0, 1.0, 3.0], [0.1, 2.0, 4.0]]
    assert list(f.columns) == ["x_m", "z_left_m", "z_right_m"]


# --- second pass: generation size, band lines, Gd arguments, spacing checks, classification details

def test_generated_profile_has_the_documented_number_of_points():
    """N = ceil(length / dx) + 1 rounded up to the next 5-smooth size: 999 + 1 = 1000 = 2^3 5^3 stays."""
    x, z = roads.generate_profile("C", 99.9, 0.1, seed=1, n_min=0.05, n_max=5.0)
    assert x.size == z.size == 1000
    x, z = roads.generate_profile("C", 100.0, 0.1, seed=1, n_min=0.05, n_max=5.0)
    assert x.size == 1024                  # 1001 -> 1024 = 2^10


@pytest.mark.parametrize("n_points, lines", [(8, [1, 2, 3]), (9, [1, 2, 3, 4])])
def test_band_lines_leave_out_only_a_real_nyquist_line(n_points, lines):
    k, n = roads._band_lines(n_points, 1.0, 1e-6, 0.5)
    assert list(k) == lines
    np.testing.assert_allclose(n, np.array(lines) / n_points)


def test_gd_arguments_exactly_one():
    with pytest.raises(ValueError, match=r"^road_class / gd_n0: give one of them, not both \(got road_class='A', "
                                         r"gd_n0=1e-06\)$"):
        roads.iso8608_psd(1.0, road_class="A", gd_n0=1e-6)
    with pytest.raises(ValueError, match=r"^road_class / gd_n0: one of them is required \(road_class one of "
                                         r"A, B, C, D, E, F, G, H, or gd_n0 in m\^3\)$"):
        roads.iso8608_psd(1.0)
    with pytest.raises(ValueError, match=r"^gd_n0_m3: expected a positive finite number, got -1"):
        roads.iso8608_class(-1)
    with pytest.raises(ValueError, match=r"^n0: expected a positive finite number, got 0"):
        roads.iso8608_psd(1.0, gd_n0=1e-6, n0=0)
    with pytest.raises(ValueError):
        roads.white_noise_filter_psd("abc", 0.05, 0.01, road_class="A")
    with pytest.raises(ValueError, match=r"^gd_n0: expected a positive finite number, got -1"):
        roads.iso8608_psd(1.0, gd_n0=-1)
    with pytest.raises(ValueError, match=r"^n0: ISO 8608 class values are defined at n0 = 0.1 cycles/m"):
        roads.iso8608_psd(1.0, road_class="A", n0=0.1 * (1 + 1e-10))     # within 1e-12 only


def test_short_profile_message_states_the_minimum_length():
    with pytest.raises(ValueError) as e:
        roads.generate_profile("A", 100.0, 0.1, seed=1, n_min=0.01, n_max=5.0)
    assert str(e.value) == ("length_m: 100.0 m is shorter than 3/n_min = 300 m (n_min = 0.01 cycles/m); "
                            "lengthen the profile or raise n_min")


def _flat(n=64, dx=0.1):
    x = dx * np.arange(n)
    return x, 1e-3 * np.sin(2 * np.pi * x / 1.3)


def test_distance_checks_name_x():
    x, z = _flat()
    bad = x.copy()
    bad[5] = np.nan
    with pytest.raises(ValueError, match=r"^x: distances must be finite$"):
        roads.classify_profile(bad, z)
    bad = x.copy()
    bad[3] = bad[2]
    with pytest.raises(ValueError, match=r"^x: distances must be strictly increasing \(first failure at index 3\)$"):
        roads.classify_profile(bad, z)
    for off in (1e-6, 0.01):             # 1e-5 and 10 % of the 0.1 m step: both beyond a millionth
        bad = x.copy()
        bad[10:] += off
        with pytest.raises(ValueError, match=r"^x: sample spacing must be uniform \(median 0.1 m"):
            roads.classify_profile(bad, z)
    ok = x.copy()
    ok[10:] += 5e-9                      # 5e-8 of the step: uniform
    roads.envelope_filter(ok, z, 0.2)


def test_detrend_is_exact_for_a_polynomial_at_any_chainage():
    """A cubic of the distance is removed to rounding, also 1000 km down the road (x ~ 1e6 m)."""
    x = 1.0e6 + 0.05 * np.arange(2001)
    u = x - 1.0e6 - 50.0
    z = 0.02 + 1e-3 * u - 2e-5 * u**2 + 3e-7 * u**3
    res = roads.detrend_profile(x, z, order=3)
    assert np.max(np.abs(res)) < 1e-9


def test_classify_profile_checks_name_their_argument():
    x, z = _flat(200, 0.5)                # Nyquist 1 cycle/m
    with pytest.raises(ValueError, match=r"^n_min: expected a positive finite number, got -1"):
        roads.classify_profile(x, z, n_min=-1)
    with pytest.raises(ValueError, match=r"^n_max: expected a positive finite number, got 0"):
        roads.classify_profile(x, z, n_max=0)
    with pytest.raises(ValueError, match=r"^n_min: 1.0 cycles/m is above the Nyquist wavenumber 1 of dx = 0.5 m$"):
        roads.classify_profile(x, z, n_min=1.0, n_max=2.0)
    with pytest.raises(ValueError, match=r"^nperseg: 7 samples is too short for a PSD$"):
        roads.classify_profile(x, z, n_min=0.1, n_max=0.9, nperseg=7)


def test_eight_samples_are_enough_for_a_psd_segment():
    x, z = roads.generate_profile("C", 60.0, 0.05, seed=3, n_min=0.05, n_max=10.0)
    r = roads.classify_profile(x, z, n_min=2.0, n_max=9.0, nperseg=8, min_lines=1)
    assert r["nperseg"] == 8
    np.testing.assert_allclose(r["band_freq_cyc_per_m"], [2.5, 5.0, 7.5])   # lines k / (8 dx)


def test_too_short_record_message_gives_the_resolution():
    x, z = _flat(64, 0.1)
    with pytest.raises(ValueError, match=r"^x: record too short for the band 0.3..0.5 cycles/m "
                                         r"\(resolution 0.625 cycles/m\); need a longer profile$"):
        roads.classify_profile(x, z, n_min=0.3, n_max=0.5, nperseg=16)   # lines k / (16 dx)


def test_default_welch_segment_and_result_keys():
    x, z = roads.generate_profile("B", 1000.0, 0.05, seed=4)
    r = roads.classify_profile(x, z)
    assert r["nperseg"] == 2 ** math.ceil(math.log2(4.0 / (0.011 * 0.05))) == 8192
    assert set(r) == {"gd_n0_line_m3", "gd_n0_line_free_m3", "waviness_line", "n_lines", "line_dof", "line_log_bias",
                      "iso_class_band_free", "iso_class_line", "iso_class_line_free", "gd_n0_spread_m3", "borderline",
                      "nearest_limit_m3", "limit_ratio", "gd_n0_m3", "waviness", "gd_n0_fit_m3", "iso_class",
                      "n_min_used", "n_max_used", "n_bands", "band_freq_cyc_per_m", "band_psd_m3", "freq_cyc_per_m",
                      "psd_m3", "nperseg", "rms_m"}
    assert r["n_bands"] == r["band_freq_cyc_per_m"].size
    assert r["rms_m"] == pytest.approx(np.std(roads.detrend_profile(x, z)), rel=1e-12)
    limits = roads.class_limits_m3()
    d = np.abs(np.log(limits / r["gd_n0_m3"]))
    assert r["nearest_limit_m3"] == limits[np.argmin(d)]
    assert r["limit_ratio"] == pytest.approx(r["gd_n0_m3"] / r["nearest_limit_m3"], rel=1e-12)


@pytest.mark.parametrize("min_lines", [5, 40, 231, 300])   # 231: the top band (230 lines) is left over
def test_band_merging_rule(min_lines):
    """Bands of round(b log2(n / n0)) merged upwards until each holds >= min_lines lines; what is left at
    the top joins the last group (or is the only group). Recomputed from the returned Welch lines."""
    x, z = roads.generate_profile("C", 400.0, 0.1, seed=5, n_max=5.0)
    r = roads.classify_profile(x, z, min_lines=min_lines)
    f, p = r["freq_cyc_per_m"], r["psd_m3"]
    sel = (f >= 0.011) & (f <= min(2.83, 5.0)) & (f < 5.0) & (f > 0)
    fs_, ps_ = f[sel], p[sel]
    idx = np.round(3 * np.log2(fs_ / 0.1)).astype(int)
    groups, pending = [], []
    for b in np.unique(idx):
        pending += list(np.flatnonzero(idx == b))
        if len(pending) >= min_lines:
            groups.append(pending)
            pending = []
    if pending:
        if groups:
            groups[-1] = groups[-1] + pending
        else:
            groups.append(pending)
    np.testing.assert_allclose(r["band_freq_cyc_per_m"], [np.exp(np.mean(np.log(fs_[g]))) for g in groups], rtol=1e-12)
    np.testing.assert_allclose(r["band_psd_m3"], [np.mean(ps_[g]) for g in groups], rtol=1e-12)


def test_the_comma_hint_only_for_files_without_a_decimal_point(tmp_path):
    text = "".join(f"{0.25 * i:.2f},{0.001 * i:.3f}\n" for i in range(20)) + "5.00,20000.0\n"
    msg = _err(tmp_path, text)
    assert "outside the physical range" in msg and "decimal comma" not in msg


# --- seeded sample (seed 2): the band edges, the harmonic synthesis, the coherent mixing ----------

def test_band_edge_tolerance_is_inclusive():
    """A line at exactly n_min (1 - 1e-12) is inside the band: the lower edge's tolerance is inclusive."""
    n_points, dx = 1000, 0.1
    line = 1.0 / (n_points * dx)                                  # the first FFT line, 0.01 cycles/m
    n_min = line / (1 - 1e-12)
    while n_min * (1 - 1e-12) != line:                            # the n_min whose tolerance edge is the line
        n_min = np.nextafter(n_min, np.inf)
    assert n_min > line
    k, n = roads._band_lines(n_points, dx, n_min, 1.0)
    assert k[0] == 1 and n[0] == line


def _periodogram(z):
    return np.abs(np.fft.rfft(z)) ** 2


def test_harmonic_profile_has_no_line_above_n_max_nor_at_nyquist():
    x, z = roads.generate_profile("C", 199.0, 0.05, seed=4, n_min=0.05, n_max=2.0)
    n = np.fft.rfftfreq(x.size, d=0.05)
    p = _periodogram(z)
    assert p[(n > 2.0 * (1 + 1e-9))].max() < 1e-20 * p.max()
    assert p[(n >= 0.05) & (n <= 2.0)].min() > 1e-6 * p.max()  # every line in the band carries its share
    x, z = roads.generate_profile("C", 199.0, 0.05, seed=4, n_min=0.05, n_max=10.0)   # n_max = Nyquist
    assert x.size % 2 == 0
    p = _periodogram(z)
    assert p[-1] < 1e-20 * p.max()                            # the Nyquist line stays empty


def test_harmonic_profile_is_the_documented_cosine_sum():
    """z = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k), phi_k ~ U(0, 2 pi) from the seed's generator."""
    dx, seed = 0.1, 7
    x, z = roads.generate_profile("D", 99.9, dx, seed=seed, n_min=0.05, n_max=1.0)
    N = x.size
    dn = 1.0 / (N * dx)
    k = np.arange(1, N // 2 + 1)
    nk = k * dn
    nk = nk[(nk >= 0.05 * (1 - 1e-12)) & (nk <= 1.0 * (1 + 1e-12)) & (k < N / 2)]
    amp = np.sqrt(2.0 * roads.iso8608_psd(nk, "D") * dn)
    phi = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=nk.size)
    ref = (amp[:, None] * np.cos(2 * np.pi * nk[:, None] * x[None] + phi[:, None])).sum(axis=0)
    np.testing.assert_allclose(z, ref - ref.mean(), rtol=0, atol=1e-12 * np.abs(ref).max())


def test_coherent_tracks_mix_the_two_realisations_as_documented():
    """Z_right = rho Z1 + sqrt(1 - rho^2) Z2, Z1 and Z2 the two realisations of the seed (left and the
    independent right track)."""
    kw = dict(length_m=60.0, dx_m=0.1, seed=3, n_min=0.05, n_max=5.0)
    x, zl, zr = roads.generate_tracks("C", coherence="coherent", **kw)
    _, zl2, z2 = roads.generate_tracks("C", coherence="independent", **kw)
    np.testing.assert_array_equal(zl, zl2)
    rho = roads.isotropic_rho(np.fft.rfftfreq(x.size, d=0.1), 1.45)
    ref = np.fft.irfft(rho * np.fft.rfft(zl) + np.sqrt(1 - rho**2) * np.fft.rfft(z2), n=x.size)
    np.testing.assert_allclose(zr, ref - ref.mean(), rtol=0, atol=1e-12 * np.abs(ref).max())


def test_tracks_default_band_is_the_profile_default():
    """The left track equals generate_profile with the same seed and (default) arguments."""
    x, zl, _ = roads.generate_tracks("C", 300.0, 0.05, seed=3)
    x2, z = roads.generate_profile("C", 300.0, 0.05, seed=3)
    np.testing.assert_array_equal(x, x2)
    np.testing.assert_array_equal(zl, z)


def test_argument_messages_of_the_generators():
    with pytest.raises(ValueError, match=r"^waviness: expected a positive finite number, got -1$"):
        roads.generate_profile("C", 100.0, 0.1, seed=1, n_min=0.05, n_max=5.0, waviness=-1)
    with pytest.raises(ValueError) as e:
        roads.iso8608_psd(1.0, road_class="C", n0=0.2)
    assert str(e.value) == ("n0: ISO 8608 class values are defined at n0 = 0.1 cycles/m, got n0=0.2; "
                            "pass gd_n0 to use another reference frequency")
    with pytest.raises(ValueError, match=r"^n_corner: expected a positive finite number, got -1$"):
        roads.white_noise_filter_params(0.05, -1, road_class="C")
    with pytest.raises(ValueError, match=r"^track_width_m: expected a positive finite number, got -1.0$"):
        roads.isotropic_coherence([0.1], -1.0)
    with pytest.raises(ValueError) as e:
        roads.isotropic_coherence([-0.1], 1.45)
    assert str(e.value) == "n_cyc_per_m: spatial frequencies must be finite and >= 0 cycles/m"


def test_iso8608_psd_of_single_precision_frequencies_is_double():
    n32 = np.array([0.013, 0.27, 3.1], dtype=np.float32)
    g = roads.iso8608_psd(n32, "C")
    assert g.dtype == np.float64
    np.testing.assert_allclose(g, roads.iso8608_psd(n32.astype(float), "C"), rtol=1e-14, atol=0)


def test_flat_profile_cannot_be_classified():
    x = 0.05 * np.arange(400)
    with pytest.raises(ValueError, match=r"^z: fewer than 2 non-empty frequency bands in the ISO band; cannot fit$"):
        roads.classify_profile(x, np.zeros(x.size))


def test_detrend_of_order_two():
    x = 0.1 * np.arange(200)
    z = 0.01 - 2e-3 * x + 4e-4 * x**2
    assert np.max(np.abs(roads.detrend_profile(x, z, order=2))) < 1e-12
    assert np.max(np.abs(roads.detrend_profile(x, z, order=1))) > 1e-3     # a grade alone leaves the bow


def test_segment_shorter_by_a_billionth_is_full():
    """A profile of 100 m (1 - 1e-9) is one full 100 m segment (the documented 1e-9 tolerance)."""
    length = 100.0 * (1 - 1e-9)
    x = np.linspace(0.0, length, 1001)
    z = 1e-3 * np.sin(2 * np.pi * x / 7.0)
    r = roads.iri(x, z, segment_m=100.0)
    assert r.seg_end_m[-1] - r.seg_start_m[0] == length
    assert list(r.seg_full) == [True]
    assert not roads.iri_table(r)["partial_segment"].any()


def test_spacing_tolerance_grows_with_the_chainage(tmp_path):
    """100 km down the road, a 1 cm step irregular by 5e-8 m (within 1e-12 of the chainage) is uniform."""
    text = "".join(f"{100000.0 + 0.01 * i + (5e-8 if i == 10 else 0.0):.8f} {0.001 * i:.6f}\n" for i in range(20))
    x, _ = roads.read_profile(_write(tmp_path, text))
    assert x.size == 20
    bad = "".join(f"{100000.0 + 0.01 * i + (5e-7 if i == 10 else 0.0):.8f} {0.001 * i:.6f}\n" for i in range(20))
    assert "must be uniformly spaced" in _err(tmp_path, bad)


@pytest.mark.parametrize("edge", ["lo", "hi"])
def test_a_class_limit_on_either_edge_of_the_spread_is_borderline(monkeypatch, edge):
    """``borderline``: a class limit within the spread min..max of the four estimates, both ends
    included. The limits are moved onto the spread's edge bit for bit (and a hair outside it)."""
    x, z = roads.read_profile(MEASURED)
    lo, hi = roads.classify_profile(x, z)["gd_n0_spread_m3"]
    assert lo < hi
    at = lo if edge == "lo" else hi
    outside = at * (1 - 1e-9) if edge == "lo" else at * (1 + 1e-9)
    monkeypatch.setattr(roads, "class_limits_m3", lambda: np.array([at, 1e3]))
    assert roads.classify_profile(x, z)["borderline"] is True
    monkeypatch.setattr(roads, "class_limits_m3", lambda: np.array([outside, 1e3]))
    assert roads.classify_profile(x, z)["borderline"] is False
