"""vehicle: contracts the physics tests of test_vehicle*.py leave open -- the parameter checks and their
messages, the vehicle file's sources, the free functions passing every argument on (seat suspension,
output rate, simulation options, default coherence), the right-sided road rate and the bookkeeping
of results without a seat suspension.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from seatvib import vehicle as V

ROOT = Path(__file__).resolve().parents[1]
SANDERO = ROOT / "resources" / "vehicles" / "sandero.yaml"
SUSP = V.SeatSuspension(stiffness_n_m=7000.0, damping_n_s_m=450.0, frame_mass_kg=8.0, stroke_m=0.1)


@pytest.fixture(scope="module")
def vp() -> V.VehicleParams:
    return V.load_vehicle(SANDERO)


# ----------------------------------------------------------------- parameter checks
def test_sources_are_read_from_the_file(vp):
    doc = yaml.safe_load(SANDERO.read_text(encoding="utf-8"))["parameters"]
    assert dict(vp.sources) == {k: str(v["source"]).strip() for k, v in doc.items()}


def test_kerb_mass_must_exceed_unsprung_and_seat_masses(vp):
    carried = 2 * vp.unsprung_mass_front_kg + 2 * vp.unsprung_mass_rear_kg + vp.seat_mass_kg
    with pytest.raises(ValueError) as e:
        dataclasses.replace(vp, kerb_mass_kg=carried)            # sprung mass exactly 0
    assert str(e.value) == (f"VehicleParams({vp.name}): 'kerb_mass_kg' ({carried} kg) must exceed the unsprung "
                            f"and seat masses ({carried} kg)")
    with pytest.raises(ValueError, match=r"must exceed the unsprung and seat masses \(" + f"{carried}" + r" kg\)"):
        dataclasses.replace(vp, kerb_mass_kg=carried - 1.0)


def test_seat_side_message(vp):
    with pytest.raises(ValueError, match=r"^VehicleParams\(.*\): 'seat_side' must be 'left' or 'right', got 'middle'$"):
        dataclasses.replace(vp, seat_side="middle")


@pytest.mark.parametrize("stiff", [(0.0, 2e5), (-1.0, 2e5), (3e5, 2e5)])
def test_stop_stiffnesses_must_be_positive_and_non_decreasing(vp, stiff):
    with pytest.raises(ValueError, match=r"'bumpstop_stiffness_n_m' must be positive and non-decreasing "
                                         r"\(progressive tangent stiffnesses, N/m\)"):
        dataclasses.replace(vp, bumpstop_stiffness_n_m=stiff, bumpstop_breakpoints_m=(0.0, 0.01))


def test_curve_of_non_numbers_message(vp):
    with pytest.raises(ValueError, match=r"^VehicleParams\(.*\): 'bumpstop_stiffness_n_m' must be a list of numbers, "
                                         r"got \['a', 'b'\]$"):
        dataclasses.replace(vp, bumpstop_stiffness_n_m=["a", "b"], bumpstop_breakpoints_m=(0.0, 0.01))


def test_linear_occupant_shape_message():
    with pytest.raises(ValueError, match=r"^LinearOccupant: 'M' must be a square \(n, n\) matrix matching M; "
                                         r"got shape \(2, 3\)$"):
        V.LinearOccupant(np.ones((2, 3)), np.eye(2), np.eye(2), np.ones(2), np.ones(2))


def test_seat_suspension_mapping_message():
    with pytest.raises(ValueError, match=r"^vehicle\.seat_suspension: expected a mapping with stiffness_n_m, "
                                         r"damping_n_s_m, frame_mass_kg, stroke_m; got \[1, 2\]$"):
        V.SeatSuspension.from_mapping([1, 2], where="vehicle.seat_suspension")


def test_frequencies_must_be_non_negative(vp):
    with pytest.raises(ValueError, match=r"^freq_hz: expected a 1-D array of finite frequencies >= 0 Hz$"):
        V.linear_frf(vp, [-1.0, 2.0])
    assert V.linear_frf(vp, [0.0, 2.0]).shape == (2, 4)


def test_unknown_control_output_lists_the_known_ones(vp):
    pytest.importorskip("control")
    lin = V.linearize(vp)
    with pytest.raises(ValueError) as e:
        lin.to_control(["nope"])
    assert str(e.value) == f"outputs: unknown output(s) ['nope']; expected some of {list(lin.output_names)}"


# ----------------------------------------------------------------- free functions pass everything on
def test_free_functions_use_the_seat_suspension(vp):
    system = V.VehicleSystem(vp, None, SUSP)
    f = np.array([0.5, 2.0, 8.0])
    np.testing.assert_array_equal(V.linear_frf(vp, f, seat_suspension=SUSP), system.frequency_response(f))
    st = V.static_equilibrium(vp, seat_suspension=SUSP)
    np.testing.assert_array_equal(st.q_m, system.static.q_m)
    assert st.seat_suspension_sag_m == system.static.seat_suspension_sag_m > 0   # NaN without a suspension
    assert np.isnan(V.static_equilibrium(vp).seat_suspension_sag_m)


def test_seat_psd_default_coherence_is_identical_tracks(vp):
    f = np.array([1.0, 3.0])
    g = lambda f: 1e-4 / (1.0 + f**2)  # noqa: E731
    s = V.seat_psd_linear(vp, f, 15.0, g)
    assert s.dtype == np.float64 and s.shape == (2,)
    np.testing.assert_array_equal(s, V.seat_psd_linear(vp, f, 15.0, g, coherence="identical"))


def test_coherence_outside_minus_one_one_is_refused(vp):
    with pytest.raises(ValueError, match=r"^coherence: the normalised cross-spectrum must lie in \[-1, 1\]$"):
        V.seat_psd_linear(vp, [1.0, 2.0], 15.0, lambda f: np.ones_like(f) * 1e-4, coherence=lambda f: 1.5 + 0 * f)


def _road(length=40.0, dx=0.05, seed=2):
    rng = np.random.default_rng(seed)
    x = np.arange(0.0, length + dx / 2, dx)
    k = 2 * np.pi * np.arange(1, 30) / length
    zl = sum(2e-3 / j * np.sin(kj * x + rng.uniform(0, 6.3)) for j, kj in enumerate(k, 1))
    zr = sum(2e-3 / j * np.sin(kj * x + rng.uniform(0, 6.3)) for j, kj in enumerate(k, 1))
    return x, zl, zr


def test_simulate_passes_the_seat_suspension_and_simulate_many_its_rate_and_options(vp):
    x, zl, zr = _road()
    a = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, seat_suspension=SUSP, outputs=["seat_acc_m_s2"])
    b = V.VehicleSystem(vp, None, SUSP).simulate((x, zl, zr), 10.0, 1.0, 100.0, outputs=["seat_acc_m_s2"])
    np.testing.assert_array_equal(a["seat_acc_m_s2"], b["seat_acc_m_s2"])
    many = V.simulate_many(vp, [(x, zl, zr)], 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"])
    assert many[0].fs_out_hz == 100.0 and list(many[0].signals) == ["seat_acc_m_s2"]
    assert many[0].t_s.size == 101


def test_travel_without_a_seat_suspension_is_nan_and_within_stroke(vp):
    x, zl, zr = _road()
    r = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"])
    t = r.seat_suspension_travel()
    assert set(t) == {"suspension_travel_rms_m", "suspension_travel_peak_m", "within_stroke"}
    assert np.isnan(t["suspension_travel_rms_m"]) and np.isnan(t["suspension_travel_peak_m"])
    assert t["within_stroke"] is True


def test_repr_names_the_occupant_and_the_suspension(vp):
    assert repr(V.VehicleSystem(vp)) == f"<VehicleSystem {vp.name!r}: {V.VehicleSystem(vp).nd} DoF, empty seat>"
    s = V.VehicleSystem(vp, V.RigidOccupant(70.0), SUSP)
    assert repr(s) == f"<VehicleSystem {vp.name!r}: {s.nd} DoF, RigidOccupant, seat suspension>"


# ----------------------------------------------------------------- road input
def test_road_rates_are_the_right_sided_slopes():
    """Piecewise-linear tracks: at a sample point the rate is v times the slope of the segment ahead."""
    x = np.arange(6.0)
    zl = np.array([0.0, 1.0, 3.0, 6.0, 10.0, 15.0]) * 1e-3      # slopes 1, 2, 3, 4, 5 mm/m
    zr = -zl
    road = V._Road(x, zl, zr, 2.0, 1.0, 1.0)                     # v = 2 m/s, wheelbase 1 m
    r = road.rates([0.0, 0.25])
    # t = 0: rear at x = 0 (segment 0), front at x = 1 (a sample point: segment 1)
    np.testing.assert_allclose(r[0], 2.0 * np.array([2e-3, -2e-3, 1e-3, -1e-3]))
    # t = 0.25 s: rear at 0.5 (segment 0), front at 1.5 (segment 1)
    np.testing.assert_allclose(r[1], 2.0 * np.array([2e-3, -2e-3, 1e-3, -1e-3]))
    r = road.rates([0.5])                                        # rear at x = 1, front at x = 2
    np.testing.assert_allclose(r[0], 2.0 * np.array([3e-3, -3e-3, 2e-3, -2e-3]))


# ----------------------------------------------------------------- second pass
def test_speed_duration_and_step_messages(vp):
    x, zl, zr = _road()
    with pytest.raises(ValueError, match=r"^speed_m_s: expected a positive speed in m/s, got -1$"):
        V.track_frf(vp, [1.0], -1)
    with pytest.raises(ValueError, match=r"^duration_s: expected a positive duration in s, got -1$"):
        V._Road(x, zl, zr, 10.0, -1, 2.5)
    with pytest.raises(ValueError, match=r"^z_right_m: has non-finite values$"):
        V._Road(x, zl, np.where(x > 3, np.nan, zr), 10.0, 1.0, 2.5)
    with pytest.raises(ValueError, match=r"^dt_s: the output interval 1/fs_out_hz = 0.01 s must be an integer "
                                         r"multiple of dt_s = 0.003 s$"):
        V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, dt_s=0.003, outputs=["seat_acc_m_s2"])
    with pytest.raises(ValueError, match=r"^roads: expected at least one road$"):
        V.simulate_many(vp, [], 10.0, 1.0)
    with pytest.raises(ValueError, match=r"^road: expected a mapping with 'x_m', 'z_left_m', 'z_right_m' "
                                         r"\(e.g. a road .npz\) or a tuple \(x_m, z_left_m, z_right_m\)$"):
        V.VehicleSystem(vp).simulate({"x": x}, 10.0, 1.0)


def test_a_road_exactly_long_enough_is_accepted():
    """The road must span wheelbase + v T: a road of exactly that span is enough."""
    need = 2.5 + 10.0 * 1.0
    x = np.linspace(0.0, need, 11)
    road = V._Road(x, np.zeros(11), np.zeros(11), 10.0, 1.0, 2.5)
    assert road.x[-1] - road.x[0] == need
    with pytest.raises(ValueError, match="road too short"):
        V._Road(x[:-1], np.zeros(10), np.zeros(10), 10.0, 1.0, 2.5)


def test_internal_step_respects_the_explicit_stability_rule(vp):
    """Default dt: at most DT_MAX_S and OMEGA_DT_MAX / omega_explicit (a stiffer tyre needs a shorter step)."""
    stiff = dataclasses.replace(vp, tyre_stiffness_n_m=10 * vp.tyre_stiffness_n_m)
    system = V.VehicleSystem(stiff)
    assert V.OMEGA_DT_MAX / system.omega_explicit < V.DT_MAX_S
    x, zl, zr = _road()
    r = system.simulate((x, zl, zr), 10.0, 0.5, 200.0, outputs=["seat_acc_m_s2"])
    assert r.dt_s <= V.OMEGA_DT_MAX / system.omega_explicit
    assert r.dt_s > 0.5 * V.OMEGA_DT_MAX / system.omega_explicit     # the longest step that fits, not shorter


def test_floor_velocity_output_is_the_derivative_of_the_floor_displacement(vp):
    f = np.array([0.7, 3.0, 11.0])
    system = V.VehicleSystem(vp)
    v = system.frequency_response(f, "floor_vel_m_s")
    d = system.frequency_response(f, "floor_disp_m")
    np.testing.assert_allclose(v, 2j * np.pi * f[:, None] * d, rtol=1e-9, atol=1e-14)


def test_compiled_kernels_are_built_on_first_use(vp, monkeypatch):
    """With no kernel compiled yet in the process, the numba engine builds both and matches numpy."""
    pytest.importorskip("numba")
    monkeypatch.setattr(V, "_KERNEL", None)
    monkeypatch.setattr(V, "_FIR", None)
    x, zl, zr = _road()
    a = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"], engine="numba")
    assert V._KERNEL is not None and V._FIR is not None
    b = V.simulate(vp, x, zl, zr, 10.0, 1.0, fs_out_hz=100.0, outputs=["seat_acc_m_s2"], engine="numpy")
    np.testing.assert_allclose(a["seat_acc_m_s2"], b["seat_acc_m_s2"], rtol=1e-7, atol=1e-9)
